"""The ``wallfollow`` command line: ``run``, ``worlds``, ``lidars``, ``show-world``,
``controllers``, ``replay``, ``sim-ros`` (and ``bench``, ``stress`` and ``tune``, wired in from
``wallfollow.bench.cli``, ``wallfollow.bench.stress`` and ``wallfollow.tune.cli``).

``main(argv=None) -> int`` is the entry point (``[project.scripts]``) and what the tests
call in-process. Bad input (a missing world file, a YAML with an unknown key, a start
pose in a wall, an unknown controller or profile, a ``--start`` whose yaw has no unit,
an output that exists) prints one line on stderr, ``wallfollow: error: ...``, and
returns 2; there is no traceback for anything the user can fix. A misspelt option,
subcommand or choice gets the closest valid one suggested ("did you mean --controller?").

The same thing has the same option name in every subcommand: a plural (``--worlds``,
``--controllers``, ``--profiles``) where the option takes a list, the singular where it
takes one value; ``--lidar`` in every command that simulates.

A start pose is ``X,Y,YAWdeg`` or ``X,Y,YAWrad`` wherever the command line takes one
(``--start``, or ``WORLD@X,Y,YAWdeg`` for a world), read by
``wallfollow.sim.pose.start_from_text``. A value starting with a negative number after
an option that takes a number list (``--start -7.15,-4.025,90deg``) is that option's
value, not an option of its own.
"""

from __future__ import annotations

import argparse
import difflib
import json
import re
import sys
import time
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any, NoReturn

from ._checks import positive_number
from .errors import ConfigError, WallfollowError
from .side import SIDES

__all__ = [
    "MAX_ERROR_CHARS",
    "NUMBER_BOUNDS",
    "REPLAY_OUTPUT_FILES",
    "RUN_OUTPUT_FILES",
    "check_numbers",
    "check_out_writable",
    "default_run_dir",
    "main",
]

#: Files ``wallfollow run`` may write into its output folder; ``--force`` replaces these
#: (and deletes stale ones a previous run left) and touches nothing else.
RUN_OUTPUT_FILES: tuple[str, ...] = (
    "metrics.json",
    "trace.csv",
    "trajectory.png",
    "speed.png",
    "distance_error.png",
    "run.gif",
    "run.mp4",
)

_PROGRESS_AFTER_S = 1.0


class _Parser(argparse.ArgumentParser):
    """argparse, but a usage error is one line on stderr and exit status 2, with the
    closest valid option, subcommand or choice suggested for a misspelt one."""

    #: The subcommand parsers by name (set on the top-level parser by ``build_parser``),
    #: so that an option misspelt after a subcommand is matched against that
    #: subcommand's options.
    commands: Mapping[str, argparse.ArgumentParser] = {}

    def parse_known_args(self, args: Any = None, namespace: Any = None) -> Any:
        self._argv = [str(a) for a in (sys.argv[1:] if args is None else args)]
        return super().parse_known_args(args, namespace)

    def error(self, message: str) -> NoReturn:
        self.exit(2, f"{self.prog}: error: {message}{self._suggestion(message)} (see --help)\n")

    def _command_parser(self) -> argparse.ArgumentParser:
        for token in getattr(self, "_argv", ()):
            if token in self.commands:
                return self.commands[token]
        return self

    def _suggestion(self, message: str) -> str:
        unknown = re.match(r"unrecognized arguments: (.*)", message)
        if unknown:
            options = list(self._command_parser()._option_string_actions)
            for token in unknown.group(1).split():
                if token.startswith("-"):
                    close = difflib.get_close_matches(token.split("=", 1)[0], options, n=1, cutoff=0.6)
                    if close:
                        return f"; did you mean {close[0]}?"
            return ""
        choice = re.search(r"invalid choice: '([^']*)' \(choose from (.*)\)", message)
        if choice:
            close = difflib.get_close_matches(choice.group(1), re.findall(r"'([^']*)'", choice.group(2)), n=1)
            if close:
                return f"; did you mean '{close[0]}'?"
        return ""


# ---------------------------------------------------------------------------- helpers
def _world_and_start(world_text: str, start_text: str | None) -> tuple[str, Any, str]:
    """``(world, start pose or None, the option the start came from)`` of ``--world``
    (which may be ``WORLD@X,Y,YAW``) and ``--start``."""
    from .sim.pose import start_from_text
    from .sim.world_loader import split_world_start

    world, at_start = split_world_start(world_text)
    if at_start is not None and start_text is not None:
        raise ConfigError(f"{world_text!r} has a start pose already; give it once", field="--start")
    if at_start is not None:
        return world, start_from_text(at_start, "--world"), "--world"
    return world, (start_from_text(start_text) if start_text is not None else None), "--start"


def default_run_dir(base: Path, world: str, controller: str, profile: str, seed: int) -> Path:
    """``base/WORLD-CONTROLLER-PROFILE-seedN``, or with ``-2``, ``-3`` ... appended when
    that folder already exists or is being written (never an existing one)."""
    from .runs.outdir import staging_path

    stem = f"{Path(world).stem}-{controller}-{profile}-seed{seed}"
    candidate = base / stem
    n = 2
    while candidate.exists() or staging_path(candidate).exists():
        candidate = base / f"{stem}-{n}"
        n += 1
    return candidate


def _check_new_file(path: Path, force: bool, option: str) -> None:
    if path.is_dir():
        raise ConfigError(f"{str(path)!r} is a folder, expected a file", field=option)
    if path.exists() and not force:
        raise ConfigError(f"{str(path)!r} exists; pass --force to replace it", field=option)


def _console(stderr: bool = False) -> Any:
    from rich.console import Console

    return Console(stderr=stderr, highlight=False)


class _Progress:
    """A rich progress bar over simulated time on stderr. It appears only once a run has
    taken longer than a second of wall time (short runs print nothing), and only on a
    terminal (logs stay clean)."""

    def __init__(self, total_s: float, dt_s: float, enabled: bool) -> None:
        self.total_s = total_s
        self.dt_s = dt_s
        self.enabled = enabled and sys.stderr.isatty()
        self.t0 = time.monotonic()
        self.bar: Any = None
        self.task: Any = None

    def __call__(self, step: int) -> None:
        if not self.enabled or step % 10:
            return
        sim_s = step * self.dt_s
        if self.bar is None:
            if time.monotonic() - self.t0 < _PROGRESS_AFTER_S:
                return
            from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn

            self.bar = Progress(
                TextColumn("simulating"),
                BarColumn(),
                TextColumn("{task.completed:.0f}/{task.total:.0f} s simulated"),
                TimeElapsedColumn(),
                console=_console(stderr=True),
                transient=True,
            )
            self.bar.start()
            self.task = self.bar.add_task("sim", total=self.total_s)
        self.bar.update(self.task, completed=min(sim_s, self.total_s))

    def close(self) -> None:
        if self.bar is not None:
            self.bar.stop()


# ---------------------------------------------------------------------------- run
def _add_run_parser(sub: Any) -> None:
    from .bench.options import add_lidar_option
    from .runs.profiles import PROFILES
    from .runs.spec import DEFAULT_DURATION_S

    # argparse %-formats help strings: a literal % must be doubled.
    profiles = "; ".join(f"{name}: {desc}" for name, (desc, _) in PROFILES.items()).replace("%", "%%")
    p = sub.add_parser(
        "run",
        help="simulate one episode and write metrics, trace and plots",
        description=(
            "Simulate one wall-following episode and write metrics.json, trace.csv and the "
            "plots (trajectory.png, speed.png, distance_error.png) into a new output folder. "
            "The episode ends at --duration-s, at a collision, or once the robot has completed "
            "one lap (crossed the start gate after more than 10 m), whichever comes first. "
            "With no options: the paper's scene 1 with the paper's simulation parameters."
        ),
    )
    p.add_argument("--world", default="scene1", metavar="NAME|PATH",
                   help="built-in world name (see 'wallfollow worlds'), YAML world file or ROS map_server YAML "
                        "(default: scene1, the paper's scene 1)")
    p.add_argument("--start", default=None, metavar="X,Y,YAWdeg|YAWrad",
                   help="start pose: x and y in metres, the yaw counter-clockwise from +x with its unit, "
                        "e.g. 2,0.8,90deg or -7.15,-4.025,1.5708rad (default: the world's start pose; "
                        "WORLD@X,Y,YAWdeg as --world gives one too)")
    p.add_argument("--side", default=None, choices=SIDES,
                   help="which wall to follow (default: the params file's side, else the world's, else right)")
    p.add_argument("--controller", default="dvw", metavar="NAME",
                   help="controller name, see 'wallfollow controllers' (default: dvw)")
    p.add_argument("--params", default=None, metavar="PARAMS.yaml",
                   help="dvw and dvw-plus only: YAML mapping of DVWParams keys (SI units; *_deg keys for angles) "
                        "applied on top of the profile; for dvw-plus also 'strategies', the points it changes of "
                        "its preset, as 'wallfollow tune' writes them (default: the paper's values)")
    p.add_argument("--profile", default="paper-sim", metavar="NAME", help=f"run profile (default: paper-sim). {profiles}")
    add_lidar_option(p)
    p.add_argument("--duration-s", type=float, default=DEFAULT_DURATION_S, metavar="S",
                   help=f"simulated time limit, seconds (default: {DEFAULT_DURATION_S:g})")
    p.add_argument("--seed", type=int, default=0, metavar="N",
                   help="random seed for lidar noise, dropouts and wheel slip; same seed, same run (default: 0)")
    p.add_argument("--out", default=None, metavar="DIR",
                   help="output folder (default: a new folder runs/WORLD-CONTROLLER-PROFILE-seedN, "
                        "with -2, -3, ... appended if taken)")
    p.add_argument("--force", action="store_true",
                   help="allow writing into a non-empty --out folder (replaces its run files) "
                        "and replacing an existing --record file (default: off: never overwrite)")
    p.add_argument("--animate", action="store_true",
                   help="also write run.gif, and run.mp4 when ffmpeg is on the PATH (default: off)")
    p.add_argument("--no-plots", action="store_true", help="skip the PNG plots (default: plots are written)")
    p.add_argument("--record", default=None, metavar="FILE.mcap",
                   help="also write the run as a rosbag2 (MCAP storage, ROS 2 types: /scan, /odom, "
                        "/cmd_vel, /tf, /virtual_wall) that opens in Foxglove; needs the 'record' extra (default: off)")
    p.add_argument("--unknown-is-free", action="store_true",
                   help="map_server maps: treat unknown cells as free (default: unknown is solid)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar (default: a bar for runs longer than a second)")
    p.set_defaults(func=_cmd_run)


def _write_metrics(path: Path, metrics: dict[str, Any]) -> None:
    path.write_text(json.dumps(metrics, indent=2, allow_nan=False) + "\n", encoding="utf-8")


#: The resolver's field names as ``wallfollow run`` spells them, for one-line errors
#: about values the user gave on the command line (errors inside a file keep its field).
_RUN_OPTION_OF_FIELD = {
    "controller": "--controller",
    "params": "--params",
    "seed": "--seed",
    "duration_s": "--duration-s",
    "side": "--side",
    "start": "--start",
    "lidar": "--lidar",
}


def _run_profile(name: str, lidar: str | None) -> Any:
    """The profile ``name``, with the ``--lidar`` preset or file in place of its lidar."""
    if lidar is None:
        return name
    from .runs.profiles import get_profile, with_lidar
    from .sim.lidar_presets import load_lidar

    return with_lidar(get_profile(name), load_lidar(lidar), lidar)


def _simulate(episode: Any, args: argparse.Namespace, *, keep_io: bool) -> tuple[Any, float]:
    """Run ``episode`` (with a progress bar on the Python loop); the result and its
    wall time in seconds."""
    from .runs.episode import run, uses_compiled_path

    # The compiled path runs a whole episode faster than a bar could be drawn; the
    # Python loop shows one when the run is long.
    compiled = uses_compiled_path(episode, keep_io=keep_io)
    progress = _Progress(args.duration_s, episode.profile.dt_s, enabled=not (args.no_progress or compiled))
    t0 = time.monotonic()
    try:
        result = run(episode, on_step=None if compiled else progress, keep_io=keep_io)
    finally:
        progress.close()
    return result, time.monotonic() - t0


def _cmd_run(args: argparse.Namespace) -> int:
    from .runs.spec import resolve_episode

    # Check everything the user gave before simulating anything.
    world, start, start_option = _world_and_start(args.world, args.start)
    try:
        episode = resolve_episode(
            world,
            args.controller,
            _run_profile(args.profile, args.lidar),
            seed=args.seed,
            duration_s=args.duration_s,
            side=args.side,
            start=start,
            params=args.params,
            unknown_is_free=args.unknown_is_free,
        )
    except ConfigError as err:
        if err.source is not None:
            raise
        raise err.renamed({**_RUN_OPTION_OF_FIELD, "start": start_option}) from None
    profile = episode.profile
    record = Path(args.record) if args.record else None
    if record is not None:
        if record.suffix != ".mcap":
            raise ConfigError(f"expected a file name ending in .mcap, got {args.record!r}", field="--record")
        _check_new_file(record, args.force, "--record")
        import importlib.util

        if importlib.util.find_spec("rosbags") is None:
            raise ConfigError("needs the rosbags package: pip install 'wallfollow[record]'", field="--record")
    out = Path(args.out) if args.out is not None else default_run_dir(
        Path("runs"), world, args.controller, profile.name, args.seed
    )
    from .runs.outdir import claim

    with claim(out, force=args.force, ours=RUN_OUTPUT_FILES, what="run", field="--out") as folder:
        result, wall_s = _simulate(episode, args, keep_io=record is not None)
        staging = folder.staging
        _write_metrics(staging / "metrics.json", result.metrics)
        result.trace.write_csv(staging / "trace.csv")
        staged: list[Path] = [staging / "metrics.json", staging / "trace.csv"]
        title = f"{result.metrics['world']} / {args.controller} / {profile.name}"
        if not args.no_plots or args.animate:
            from .runs import plots

            if not args.no_plots:
                staged += plots.write_plots(result.world, result.trace, staging, title=title).values()
            if args.animate:
                staged += plots.animate(result.world, result.trace, staging, body_radius_m=profile.robot.body_radius_m).values()
        folder.commit({"command": "wallfollow run", "world": args.world, "controller": args.controller,
                       "profile": profile.name, "seed": args.seed})  # fmt: skip
    written = [out / p.name for p in staged]
    if record is not None:
        from .runs.record import write_bag

        lidar = profile.lidar
        written.append(write_bag(
            record, result.trace, result.scans, result.commands, world=result.world,
            lidar_mount=(lidar.mount_x_m, lidar.mount_y_m, lidar.mount_yaw_rad),
            scan_period_s=profile.scan_period_s, force=args.force,
        ))
    _print_summary(result.metrics, written, wall_s)
    return 0


# ---------------------------------------------------------------------------- sim-ros
def _add_sim_ros_parser(sub: Any) -> None:
    from .adapters.sim_bridge import DEFAULT_LOCKSTEP_TIMEOUT_S, DEFAULT_WAIT_NODE_S
    from .bench.options import add_lidar_option
    from .runs.profiles import PROFILES
    from .runs.spec import DEFAULT_DURATION_S

    p = sub.add_parser(
        "sim-ros",
        help="simulate a robot on a ROS graph for your own node, then write metrics, trace and plots",
        description=(
            "Simulate the robot in a world for a ROS node: publish /scan, /odom, /tf, /tf_static, /clock "
            "(and /map for a map_server map), drive the newest /cmd_vel, and when the episode ends "
            "(--duration-s, a lap, a collision or Ctrl-C) write metrics.json, trace.csv and the plots "
            "as 'wallfollow run' does. ROS 1 needs a running roscore (ROS_MASTER_URI); ROS 2 runs in "
            "ROS_DOMAIN_ID."
        ),
    )
    p.add_argument("--ros", required=True, choices=("1", "2"), help="ROS version: 1 (rospy) or 2 (rclpy)")
    p.add_argument("--world", default="scene1", metavar="NAME|PATH",
                   help="built-in world name, YAML world file or ROS map_server YAML (default: scene1); "
                        "WORLD@X,Y,YAWdeg gives a start pose")
    p.add_argument("--start", default=None, metavar="X,Y,YAWdeg|YAWrad",
                   help="start pose, e.g. 2,0.8,90deg (default: the world's)")
    p.add_argument("--side", default=None, choices=SIDES,
                   help="the wall the metrics measure against (default: the world's, else right)")
    p.add_argument("--profile", default="paper-sim", choices=tuple(PROFILES),
                   help="run profile: lidar, robot, control period (default: paper-sim)")
    add_lidar_option(p)
    p.add_argument("--mount", default=None, metavar="X,Y,YAWdeg|YAWrad",
                   help="the lidar's pose on the robot (base_link -> laser), e.g. 0.1,0,0deg "
                        "(default: the lidar's own, at the axle centre for the built-in ones)")
    p.add_argument("--range-noise-m", type=float, default=None, metavar="SIGMA",
                   help="lidar range noise sigma in metres in place of the profile's (default: the profile's)")
    p.add_argument("--duration-s", type=float, default=DEFAULT_DURATION_S, metavar="S",
                   help=f"simulated time limit, seconds (default: {DEFAULT_DURATION_S:g})")
    p.add_argument("--seed", type=int, default=0, metavar="N", help="random seed (default: 0)")
    p.add_argument("--lockstep", action="store_true",
                   help="advance one control period per scan answered on /cmd_vel (or per --lockstep-timeout-s) "
                        "instead of in real time: deterministic, and as fast as the node answers (default: real time)")
    p.add_argument("--lockstep-timeout-s", type=float, default=DEFAULT_LOCKSTEP_TIMEOUT_S, metavar="S",
                   help=f"lockstep: wall seconds to wait for the node's answer to a scan (default: {DEFAULT_LOCKSTEP_TIMEOUT_S:g})")
    p.add_argument("--wait-node-s", type=float, default=DEFAULT_WAIT_NODE_S, metavar="S",
                   help=f"lockstep: wall seconds to wait for a node to subscribe to /scan (default: {DEFAULT_WAIT_NODE_S:g})")
    p.add_argument("--controller-name", default="ros", metavar="NAME",
                   help="the controller's name in metrics.json (default: ros)")
    p.add_argument("--ros-path", default=None, metavar="DIR",
                   help="ROS 1: the directory holding rospy when this Python does not import it "
                        "(default: /usr/lib/python3/dist-packages, Debian's)")
    p.add_argument("--out", default=None, metavar="DIR",
                   help="output folder (default: a new folder runs/WORLD-NAME-PROFILE-seedN)")
    p.add_argument("--force", action="store_true", help="allow writing into a non-empty --out folder (default: off)")
    p.add_argument("--no-plots", action="store_true", help="skip the PNG plots (default: plots are written)")
    p.add_argument("--unknown-is-free", action="store_true",
                   help="map_server maps: treat unknown cells as free (default: unknown is solid)")
    p.set_defaults(func=_cmd_sim_ros)


def _cmd_sim_ros(args: argparse.Namespace) -> int:
    import dataclasses

    from .runs.profiles import get_profile
    from .runs.spec import resolve_episode
    from .sim.pose import start_from_text

    world, start, start_option = _world_and_start(args.world, args.start)
    profile = get_profile(_run_profile(args.profile, args.lidar))
    if args.mount is not None:
        mount = start_from_text(args.mount, "--mount")
        lidar = dataclasses.replace(profile.lidar, mount_x_m=mount.x, mount_y_m=mount.y, mount_yaw_rad=mount.yaw)
        profile = dataclasses.replace(profile, lidar=lidar)
    timeout_s = positive_number(args.lockstep_timeout_s, "--lockstep-timeout-s")
    wait_node_s = positive_number(args.wait_node_s, "--wait-node-s")
    try:
        episode = resolve_episode(
            world, None, profile, seed=args.seed, duration_s=args.duration_s, side=args.side, start=start,
            range_noise_sigma_m=args.range_noise_m, range_noise_set_by="--range-noise-m",
            unknown_is_free=args.unknown_is_free,
        )  # fmt: skip
    except ConfigError as err:
        if err.source is not None:
            raise
        raise err.renamed({**_RUN_OPTION_OF_FIELD, "start": start_option, "range_noise_sigma_m": "--range-noise-m"}) from None
    out = Path(args.out) if args.out is not None else default_run_dir(
        Path("runs"), world, args.controller_name, episode.profile.name, args.seed
    )
    from .runs.outdir import claim

    with claim(out, force=args.force, ours=RUN_OUTPUT_FILES, what="sim-ros", field="--out") as folder:
        return _sim_ros_into(folder, out, episode, args, timeout_s=timeout_s, wait_node_s=wait_node_s)


def _sim_ros_into(
    folder: Any, out: Path, episode: Any, args: argparse.Namespace, *, timeout_s: float, wait_node_s: float
) -> int:
    """Run the bridge of ``episode`` and write its files into ``folder`` (claimed ``out``)."""
    from .adapters.sim_bridge import BridgeEpisode, run_bridge

    sim = BridgeEpisode(episode, controller=args.controller_name)

    def log(line: str) -> None:
        print(line, file=sys.stderr, flush=True)

    try:
        if args.ros == "1":
            from .adapters.sim_bridge_ros1 import Ros1Transport

            transport: Any = Ros1Transport(ros_path=args.ros_path, scan_period_s=sim.scan_period_s)
        else:
            from .adapters.sim_bridge_ros2 import Ros2Transport

            transport = Ros2Transport(scan_period_s=sim.scan_period_s, log=log)
    except ImportError as err:
        raise ConfigError(str(err), field="--ros") from None
    t0 = time.monotonic()
    try:
        result = run_bridge(sim, transport, lockstep=args.lockstep, timeout_s=timeout_s, wait_node_s=wait_node_s, log=log)
    finally:
        transport.close()
    wall_s = time.monotonic() - t0
    staging = folder.staging
    staged: list[Path] = [staging / "metrics.json", staging / "trace.csv"]
    _write_metrics(staging / "metrics.json", result.metrics)
    result.trace.write_csv(staging / "trace.csv")
    if not args.no_plots:
        from .runs import plots

        title = f"{result.metrics['world']} / {args.controller_name} / {episode.profile.name}"
        staged += plots.write_plots(result.world, result.trace, staging, title=title).values()
    folder.commit({"command": "wallfollow sim-ros", "world": args.world, "controller": args.controller_name,
                   "profile": episode.profile.name, "seed": args.seed})  # fmt: skip
    _print_summary(result.metrics, [out / p.name for p in staged], wall_s)
    return 130 if result.metrics["interrupted"] else 0


def _fmt(value: Any, unit: str = "", digits: int = 3) -> str:
    if value is None:
        return "-"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, float):
        return f"{value:.{digits}f}{unit}"
    return f"{value}{unit}"


def _print_summary(m: dict[str, Any], written: Sequence[Path], wall_s: float) -> None:
    from rich.table import Table

    table = Table(title=f"{m['world']} / {m['controller']} / {m['profile']} / seed {m['seed']} ({m['side']} wall)")
    table.add_column("metric")
    table.add_column("value", justify="right")
    rows = [
        ("end reason", _fmt(m["end_reason"])),
        ("lap completed", _fmt(m["lap_completed"])),
        ("lap time", _fmt(m["lap_time_s"], " s", 1)),
        ("collisions", _fmt(m["collisions"])),
        ("simulated time", _fmt(m["duration_s"], " s", 1)),
        ("distance travelled", _fmt(m["distance_travelled_m"], " m", 2)),
        ("mean speed", _fmt(m["mean_speed_mps"], " m/s")),
        ("speed range (5th-95th pct)", f"{_fmt(m['p05_speed_mps'])} - {_fmt(m['p95_speed_mps'])} m/s"),
        ("mean |virtual error| (paper)", _fmt(m["mean_abs_virtual_error_m"], " m")),
        ("virtual error range", f"{_fmt(m['min_virtual_error_m'])} .. {_fmt(m['max_virtual_error_m'])} m"),
        ("mean |true wall error|", _fmt(m["mean_abs_wall_error_m"], " m")),
        ("rms / max true wall error", f"{_fmt(m['rms_wall_error_m'])} / {_fmt(m['max_wall_error_m'])} m"),
        ("min clearance", _fmt(m["min_clearance_m"], " m")),
        ("wall time", f"{wall_s:.2f} s"),
    ]
    for key, value in rows:
        table.add_row(key, value)
    console = _console()
    console.print(table)
    console.print("wrote:")
    for path in written:
        console.print(f"  {path}", soft_wrap=True)


# ---------------------------------------------------------------------------- worlds
def _cmd_worlds(args: argparse.Namespace) -> int:
    from .sim.world_loader import list_worlds

    worlds = list_worlds()
    width = max((len(n) for n, _ in worlds), default=0)
    for name, description in worlds:
        print(f"{name:<{width}}  {description}")
    return 0


def _cmd_lidars(args: argparse.Namespace) -> int:
    from .sim.lidar_presets import LIDAR_PRESETS

    width = max((len(n) for n in LIDAR_PRESETS), default=0)
    for name, preset in LIDAR_PRESETS.items():
        print(f"{name:<{width}}  {preset.description}")
    return 0


def _cmd_controllers(args: argparse.Namespace) -> int:
    from .control.registry import CONTROLLERS

    width = max((len(n) for n in CONTROLLERS), default=0)
    for name, spec in CONTROLLERS.items():
        print(f"{name:<{width}}  {spec.description}")
    return 0


def _cmd_show_world(args: argparse.Namespace) -> int:
    from .sim.world_loader import load_world

    world_name, start, _ = _world_and_start(args.world, args.start)
    out = Path(args.out) if args.out else Path(f"{Path(world_name).stem}.png")
    if out.suffix.lower() != ".png":
        raise ConfigError(f"expected a file name ending in .png, got {str(out)!r}", field="--out")
    _check_new_file(out, args.force, "--out")
    world = load_world(world_name, unknown_is_free=args.unknown_is_free, start=start)
    from .runs.plots import plot_world

    out.parent.mkdir(parents=True, exist_ok=True)
    print(plot_world(world, out))
    return 0


# ---------------------------------------------------------------------------- replay
#: Files ``wallfollow replay`` writes into its output folder (``--force`` replaces them).
REPLAY_OUTPUT_FILES: tuple[str, ...] = ("replay.csv", "replay.png", "summary.json")


def _add_replay_parser(sub: Any) -> None:
    from .runs.profiles import PROFILES

    p = sub.add_parser(
        "replay",
        help="run the scans of a rosbag1/rosbag2/MCAP bag through the controller, open loop",
        description=(
            "Read every sensor_msgs/LaserScan on --topic from a bag (rosbag1 .bag, rosbag2 folder "
            "with SQLite or MCAP storage, .db3 or bare .mcap file; needs the 'replay' extra), run "
            "each scan through the DVW controller open loop, and write replay.csv (stamp_s, v_mps, "
            "w_radps, mode, n_wall_points, d_m, theta_rad, d_o_m, t_s: seconds since the first scan, "
            "replay.png's time axis), replay.png and summary.json "
            "into --out. Ranges follow REP 117; see --zero-range for readings of 0 m."
        ),
    )
    p.add_argument("bag", metavar="BAG", help="a .bag file, a rosbag2 folder, a .db3 or a .mcap file")
    p.add_argument("--topic", default="/scan", help="the LaserScan topic (default: /scan)")
    p.add_argument("--side", default=None, choices=SIDES,
                   help="which wall to follow (default: the params file's side, else right)")
    p.add_argument("--params", default=None, metavar="PARAMS.yaml",
                   help="YAML mapping of DVWParams keys applied on top of the profile (default: none)")
    p.add_argument("--profile", default="paper-sim", choices=tuple(PROFILES),
                   help="where v_max and the axle come from (default: paper-sim: 1 m/s, 0.3 m)")
    p.add_argument("--control-period-s", type=float, default=None, metavar="S",
                   help="run the controller every S seconds on the newest scan, as the simulator does "
                        "(default: once per scan)")
    p.add_argument("--zero-range", default="error", choices=("error", "no-return"),
                   help="what a range of exactly 0 m is: 'error' (NaN: unknown, never makes the robot faster) "
                        "or 'no-return' (+inf: nothing within range, for drivers that publish 0 for no echo) "
                        "(default: error)")
    p.add_argument("--out", required=True, metavar="DIR", help="output folder (must be new or empty, or --force)")
    p.add_argument("--force", action="store_true",
                   help="write into a non-empty --out, replacing its replay files (default: off)")
    p.add_argument("--no-plot", action="store_true", help="skip replay.png (default: written)")
    p.set_defaults(func=_cmd_replay)


def _cmd_replay(args: argparse.Namespace) -> int:
    from .runs.profiles import get_profile
    from .runs.replay import replay_bag
    from .runs.spec import read_params_file

    profile = get_profile(args.profile)
    user = read_params_file(args.params) if args.params is not None else {}
    side = args.side or user.get("side") or "right"
    params = profile.dvw_params(side, {k: v for k, v in user.items() if k != "side"}, source=args.params)
    out = Path(args.out)
    from .runs.outdir import claim

    with claim(out, force=args.force, ours=REPLAY_OUTPUT_FILES, what="replay", field="--out") as folder:
        result = replay_bag(args.bag, params, topic=args.topic, control_period_s=args.control_period_s,
                            zero_range=args.zero_range)
        staging = folder.staging
        staged = [result.write_csv(staging / "replay.csv")]
        summary = result.summary()
        summary["side"] = side
        summary["profile"] = profile.name
        summary["control_period_s"] = args.control_period_s
        _write_metrics(staging / "summary.json", summary)
        staged.append(staging / "summary.json")
        if not args.no_plot:
            from .runs.plots import plot_replay

            staged.append(plot_replay(result, staging / "replay.png", title=f"replay of {Path(args.bag).name} {result.topic}"))
        folder.commit({"command": "wallfollow replay", "bag": args.bag, "topic": args.topic})
    written = [out / p.name for p in staged]
    _print_replay_summary(summary, written)
    return 0


def _print_replay_summary(s: dict[str, Any], written: Sequence[Path]) -> None:
    scan = s["scan"]
    rd = s["readings"]
    lines = [
        f"{s['bag']} {s['topic']}: {s['scans_used']} of {s['scans_read']} scans used"
        + (f", {s['scans_skipped']} skipped" if s["scans_skipped"] else ""),
        f"  lidar: {scan['num_beams']} beams, {scan['fov_deg']:.1f} deg field of view, "
        f"{scan['resolution_deg']:.3f} deg apart, range {scan['range_min_m']:g}-{scan['range_max_m']:g} m"
        + (", intensities" if scan["has_intensities"] else "")
        + (f", layout changed {scan['layout_changes']} times" if scan["layout_changes"] else ""),
        f"  readings: {rd['inf']} +inf, {rd['-inf']} -inf, {rd['nan']} NaN, "
        f"{rd['out_of_range']} outside the range limits; {s['zero_ranges']} were 0 m, "
        f"read as {'NaN (error)' if s['zero_range'] == 'error' else '+inf (no return)'}",
        f"  {s['steps']} control steps over {s['duration_s']:.2f} s ({s['side']} wall, profile {s['profile']})",
        "  modes: " + ", ".join(f"{m} {n}" for m, n in s["modes"].items()),
        f"  mean v {_fmt(s['mean_v_mps'], ' m/s')}, max v {_fmt(s['max_v_mps'], ' m/s')}, "
        f"mean |w| {_fmt(s['mean_abs_w_radps'], ' rad/s')}",
        f"  a virtual wall (fitted or held) in {_fmt(None if s['wall_fraction'] is None else 100 * s['wall_fraction'], ' %', 1)} of the steps, "
        f"mean N {_fmt(s['mean_n_wall_points'], '', 2)}, mean |d - d_w| {_fmt(s['mean_abs_virtual_error_m'], ' m')}",
    ]
    if s["zero_ranges"] and s["zero_range"] == "error":
        lines.append("  note: if this lidar's driver publishes 0 for no echo, pass --zero-range no-return")
    for reason in s["skip_reasons"]:
        lines.append(f"  skipped: {reason}")
    if s["scan_gaps"]:
        lines.append(
            f"  warning: {s['scan_gaps']} scan gaps at or above the ROS node's derived scan timeout "
            f"(max(0.5 s, 2.5 scan periods)), the longest {s['max_scan_gap_s']:.3f} s: a node fed this "
            "lidar would stop the robot there; set its scan_timeout_s above that to ride them out"
        )
        for gap in s["first_scan_gaps"]:
            lines.append(f"  gap: {gap['gap_s']:.3f} s after t={gap['t_s']:.3f} s (timeout {gap['timeout_s']:.3f} s)")
    lines.append("wrote:")
    lines += [f"  {p}" for p in written]
    print("\n".join(lines))


# ---------------------------------------------------------------------------- main
def _version() -> str:
    """The installed distribution's version, as pip reports it."""
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("wallfollow")
    except PackageNotFoundError:  # a source tree on PYTHONPATH, never installed
        return "unknown (not installed)"


def build_parser() -> argparse.ArgumentParser:
    """The ``wallfollow`` argument parser with every subcommand."""
    parser = _Parser(
        prog="wallfollow",
        description="Dynamic-virtual-wall wall following: simulate, plot and benchmark wall-following controllers.",
    )
    parser.add_argument("--version", action="version", version=f"%(prog)s {_version()}",
                        help="print the installed version of wallfollow and exit")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    sub.required = True
    parser.commands = sub.choices
    _add_run_parser(sub)
    w = sub.add_parser("worlds", help="list the built-in worlds with a line each",
                       description="List the built-in worlds (name and a one-line description).")
    w.set_defaults(func=_cmd_worlds)
    s = sub.add_parser("show-world", help="draw a world and its start pose to a PNG",
                       description="Draw a world (walls, obstacles, start pose and heading) to a PNG.")
    s.add_argument("world", metavar="NAME|PATH", help="built-in world name, YAML world file or map_server YAML")
    s.add_argument("--out", default=None, metavar="FILE.png", help="output image (default: NAME.png in the current folder)")
    s.add_argument("--start", default=None, metavar="X,Y,YAWdeg|YAWrad",
                   help="start pose to draw: x and y in metres, the yaw with its unit, e.g. 2,0.8,90deg "
                        "(default: the world's)")
    s.add_argument("--unknown-is-free", action="store_true", help="map_server maps: unknown cells are free (default: unknown is solid)")
    s.add_argument("--force", action="store_true", help="replace an existing output image (default: off: never overwrite)")
    s.set_defaults(func=_cmd_show_world)
    lid = sub.add_parser("lidars", help="list the lidar presets with a line each",
                         description="List the lidar presets accepted by --lidar (name and a one-line summary; "
                                     "datasheet values and sources in docs/lidar.md).")
    lid.set_defaults(func=_cmd_lidars)
    c = sub.add_parser("controllers", help="list the controllers with a line each",
                       description="List the controller names accepted by --controller.")
    c.set_defaults(func=_cmd_controllers)
    from .bench.cli import add_bench_parser

    add_bench_parser(sub)
    from .bench.stress import add_stress_parser

    add_stress_parser(sub)
    from .tune.cli import add_tune_parser

    add_tune_parser(sub)
    _add_replay_parser(sub)
    _add_sim_ros_parser(sub)
    return parser


#: Options whose value is a list of numbers, so may start with a minus sign.
_NUMBER_LIST_OPTIONS = frozenset({"--start", "--mount"})
_NEGATIVE_NUMBER = re.compile(r"-\.?[0-9]")


def _keep_number_lists(argv: Sequence[str]) -> list[str]:
    """``argv`` with ``--start -7.15,-4.025,90deg`` joined into ``--start=-7.15,...``.

    argparse reads a word that starts with ``-`` as an option unless it is one plain
    negative number, so a number list like a start pose with a negative x would need
    ``=``. A word that starts with a negative number right after an option of
    ``_NUMBER_LIST_OPTIONS`` is taken as that option's value; everything else, and
    everything after ``--``, is left to argparse as it is.
    """
    out: list[str] = []
    for word in argv:
        if out and out[-1] in _NUMBER_LIST_OPTIONS and _NEGATIVE_NUMBER.match(word) and "--" not in out:
            out[-1] = f"{out[-1]}={word}"
        else:
            out.append(word)
    return out


#: The range of every numeric option, by its argparse ``dest``: what one machine can
#: run (docs/reliability.md). ``(option, low, high, low_inclusive)``.
NUMBER_BOUNDS: Mapping[str, tuple[str, float, float, bool]] = {
    "duration_s": ("--duration-s", 0.0, 1.0e5, False),
    "seeds": ("--seeds", 1, 10_000, True),
    "jobs": ("--jobs", 1, 256, True),
    "levels": ("--levels", 0.0, 1.0e4, True),
    "control_period_s": ("--control-period-s", 1.0e-3, 10.0, True),
    "range_noise_m": ("--range-noise-m", 0.0, 10.0, True),
    "trials": ("--trials", 1, 100_000, True),
    "seed": ("--seed", 0, 2**63 - 1, True),
    "sampler_seed": ("--sampler-seed", 0, 2**63 - 1, True),
}
#: The most values ``--levels`` takes.
MAX_LEVELS = 100
#: The longest error line printed, characters (under 300).
MAX_ERROR_CHARS = 299


def check_numbers(args: argparse.Namespace) -> None:
    """Refuse a numeric option outside ``NUMBER_BOUNDS`` (NaN and infinity included)
    before anything runs."""
    for dest, (option, low, high, low_ok) in NUMBER_BOUNDS.items():
        value = getattr(args, dest, None)
        if value is None:
            continue
        values = value if isinstance(value, list) else [value]
        if len(values) > MAX_LEVELS:
            raise ConfigError(f"at most {MAX_LEVELS} values, got {len(values)}", field=option)
        for v in values:
            above_low = v >= low if low_ok else v > low
            if not (above_low and v <= high):  # also refuses NaN
                bracket = "[" if low_ok else "("
                raise ConfigError(f"must be in {bracket}{low:g}, {high:g}], got {_number(v)}", field=option)


def _number(value: float) -> str:
    return str(value) if isinstance(value, int) else f"{value:g}"


def check_out_writable(args: argparse.Namespace) -> None:
    """``--out``'s nearest existing folder must be one we may write into, so that a run
    never simulates for an hour and then fails to write."""
    out = getattr(args, "out", None)
    if not isinstance(out, str):
        return
    import os

    path = Path(out).absolute()
    while not path.exists() and path != path.parent:
        path = path.parent
    if path.exists() and not path.is_dir() and path != Path(out).absolute():
        raise ConfigError(f"{str(path)!r} is a file, so {out!r} cannot be made", field="--out")
    target = path if path.is_dir() else path.parent
    if not os.access(target, os.W_OK | os.X_OK):
        raise ConfigError(f"cannot write into {str(target)!r}", field="--out")


#: Libraries whose own exceptions come from what they were given to read (a file, an
#: image, a bag, a study database): one line and exit status 2, never a traceback.
_INPUT_LIBRARIES = frozenset({"yaml", "PIL", "sqlite3", "sqlalchemy", "optuna", "rosbags", "apsw", "mcap"})
#: Libraries that raise built-in ``ValueError`` / ``TypeError`` for values they were
#: handed (a plot of huge numbers, an array of the wrong shape).
_VALUE_LIBRARIES = frozenset({"numpy", "matplotlib", "PIL"})


def _library_of(exc: BaseException) -> str | None:
    """The input library an exception comes from: its type's package, or for a built-in
    ``ValueError``/``TypeError`` the package of the innermost frame that raised it."""
    package = type(exc).__module__.split(".")[0]
    if package in _INPUT_LIBRARIES:
        return package
    if isinstance(exc, (ValueError, TypeError)):
        tb = exc.__traceback__
        while tb is not None and tb.tb_next is not None:
            tb = tb.tb_next
        if tb is not None:
            frame_package = str(tb.tb_frame.f_globals.get("__name__", "")).split(".")[0]
            if frame_package in _VALUE_LIBRARIES:
                return frame_package
    return None


def _input_error_line(exc: BaseException) -> str | None:
    """One line for an exception the input caused, or ``None`` for a bug."""
    if isinstance(exc, WallfollowError):
        return " ".join(str(exc).split())  # ConfigError / ScanError: "source: field: message"
    if isinstance(exc, OSError) and _library_of(exc) is None:  # e.g. an output folder we may not write to
        where = f"{exc.filename}: " if exc.filename else ""
        return f"{where}{exc.strerror or exc}"
    if isinstance(exc, RecursionError):
        return "the input is nested too deeply to read"
    if isinstance(exc, MemoryError):
        return "the input needs more memory than this machine has; make it smaller"
    if isinstance(exc, OverflowError):
        return f"a number in the input is too large: {exc}"
    library = _library_of(exc)
    if library is not None:
        return f"{library} could not use the input: {type(exc).__name__}: {exc}"
    return None


def _error(line: str) -> int:
    text = f"wallfollow: error: {' '.join(line.split())}"
    if len(text) > MAX_ERROR_CHARS:
        text = text[: MAX_ERROR_CHARS - 3] + "..."
    print(text, file=sys.stderr)
    return 2


def main(argv: Sequence[str] | None = None) -> int:
    """Run ``wallfollow`` with ``argv`` (default ``sys.argv[1:]``); return the exit code.

    Every error the input causes is one line on stderr and exit status 2: the
    package's own ``ConfigError``/``ScanError``, an ``OSError``, a ``RecursionError``,
    ``MemoryError`` or ``OverflowError``, and the exceptions of the libraries that read
    or draw the input (``_INPUT_LIBRARIES``, and ``ValueError``/``TypeError`` raised
    inside ``_VALUE_LIBRARIES``). Anything else is a bug and shows its traceback. An
    interrupt (SIGINT, Ctrl-C) anywhere prints one line and returns 130.
    """
    try:
        return _main(argv)
    except KeyboardInterrupt:
        print("wallfollow: interrupted", file=sys.stderr)
        return 130


def _main(argv: Sequence[str] | None) -> int:
    parser = build_parser()
    try:
        args = parser.parse_args(_keep_number_lists(sys.argv[1:] if argv is None else argv))
    except SystemExit as exc:  # --help (0) or a usage error (2), already printed
        return int(exc.code or 0)
    try:
        check_numbers(args)
        check_out_writable(args)
        return int(args.func(args))
    except Exception as exc:
        line = _input_error_line(exc)
        if line is None:
            raise
        return _error(line)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
