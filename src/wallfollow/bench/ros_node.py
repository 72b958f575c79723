"""An outside ROS controller in the benchmark: ``wallfollow bench --ros-node 'CMD'``.

Each of the node's episodes (one per world x profile x seed of the grid, under the
controller name ``ros:<script name>``, ``ros_node_name``) gets a ROS graph of its own,
so episodes cannot hear each other, nor anything else on the machine:

* ROS 1: ``roscore -p PORT`` on a free loopback port, reached through
  ``ROS_MASTER_URI=http://127.0.0.1:PORT``;
* ROS 2: a ``ROS_DOMAIN_ID`` of its own, discovery limited to this machine.

In it run ``wallfollow sim-ros --lockstep`` for the spec's episode (the bench's world,
start, profile, lidar, range noise, seed and time limit) and then ``CMD`` (through
``/bin/sh -c``, in the bench's working folder). The episode's metrics are sim-ros's
``metrics.json``, the same keys our controllers' episodes give, so its rows go into
``results.csv`` and the summary beside theirs. When the node exits before the episode
ends, the episode fails with the node's last output.

The episodes run one after another: each is a few processes already, and lockstep
keeps the score independent of how busy the machine is.
"""

from __future__ import annotations

import contextlib
import json
import os
import shlex
import signal
import socket
import subprocess
import sys
import tempfile
import time
import xmlrpc.client
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ..errors import ConfigError
from .engine import EpisodeOutcome, bench_noise_sigma_m, bench_profile
from .grid import EpisodeSpec

__all__ = ["ROS_NODE_PREFIX", "ROS_VERSIONS", "RosNodeEpisodes", "ros_node_name", "stop_process_group"]

ROS_NODE_PREFIX = "ros:"
ROS_VERSIONS = ("1", "2")
_MASTER_START_S = 30.0  # wall seconds for roscore to answer
_STOP_S = 5.0  # wall seconds a process gets after SIGINT before SIGKILL
_END_MARGIN_S = 60.0  # wall seconds beyond the lockstep worst case before giving up


def ros_node_name(command: str) -> str:
    """``ros:<name>`` of a node's command line: the stem of its first ``.py`` word
    (``'python3 my_follower.py'`` -> ``ros:my_follower``), else its last word that is
    neither an option nor a ROS remapping (``'rosrun lab3 follower _kp:=1'`` ->
    ``ros:follower``).

    Raises:
        ConfigError: ``field="ros_node"`` for an empty command or one the shell cannot split.
    """
    try:
        words = shlex.split(command)
    except ValueError as err:
        raise ConfigError(f"cannot split {command!r}: {err}", field="ros_node") from None
    if not words:
        raise ConfigError("expected the command line that starts the node", field="ros_node")
    plain = [w for w in words if not w.startswith("-") and ":=" not in w] or words
    script = next((w for w in words if w.endswith(".py")), plain[-1])
    return ROS_NODE_PREFIX + Path(script).stem


def _free_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def _roscore_up(uri: str) -> bool:
    """The master at ``uri`` answers and roscore's rosout publishes on it: roscore has
    started its core, so a SIGINT from here on stops it and them (see stop_process_group)."""
    try:
        code, _, (publishers, _, _) = xmlrpc.client.ServerProxy(uri).getSystemState(
            "/wallfollow_bench"
        )
    except (OSError, xmlrpc.client.Error):
        return False
    return code == 1 and any("/rosout" in nodes for _, nodes in publishers)


def _descendants(pid: int) -> dict[int, int]:
    """``{pid: start time}`` of every process below ``pid``, whatever its group or session,
    from /proc (empty where there is none); the start time tells a later process that got
    the same pid apart."""
    parents: dict[int, list[tuple[int, int]]] = {}
    try:
        entries = [e.name for e in os.scandir("/proc") if e.name.isdigit()]
    except OSError:
        return {}
    for name in entries:
        stat = _stat(int(name))
        if stat is not None:
            parents.setdefault(stat[0], []).append((int(name), stat[1]))
    found: dict[int, int] = {}
    todo = [pid]
    while todo:
        for child, start in parents.get(todo.pop(), []):
            if child not in found:
                found[child] = start
                todo.append(child)
    return found


def _stat(pid: int) -> tuple[int, int] | None:
    """(parent pid, start time) of a running ``pid``; None once it has exited."""
    try:
        text = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return None
    fields = text[text.rindex(")") + 2 :].split()  # after "pid (name) "
    return None if fields[0] == "Z" else (int(fields[1]), int(fields[19]))


def stop_process_group(proc: subprocess.Popen[Any] | None, wait_s: float = _STOP_S) -> None:
    """SIGINT to ``proc``'s process group, ``wait_s`` for it to end, then SIGKILL to the
    group; and SIGKILL to each process ``proc`` started that is still running, in whatever
    session. roscore (roslaunch) starts rosmaster and rosout each in a session of its own and
    stops them on SIGINT, but not when the SIGINT comes while it is still starting them: then
    it outlives ``wait_s``, and once it is killed they are nobody's children."""
    if proc is None:
        return
    started = _descendants(proc.pid)
    try:
        os.killpg(proc.pid, signal.SIGINT)
        proc.wait(timeout=wait_s)
    except ProcessLookupError:
        pass
    except subprocess.TimeoutExpired:
        with contextlib.suppress(ProcessLookupError):
            os.kill(proc.pid, signal.SIGSTOP)  # it starts no more children while they are listed
        started.update(_descendants(proc.pid))
    with contextlib.suppress(ProcessLookupError):
        os.killpg(proc.pid, signal.SIGKILL)  # the group's survivors, the leader too
    with contextlib.suppress(subprocess.TimeoutExpired):
        proc.wait(timeout=wait_s)
    for pid, start in started.items():
        stat = _stat(pid)
        if stat is not None and stat[1] == start:
            with contextlib.suppress(ProcessLookupError):
                os.kill(pid, signal.SIGKILL)


def _tail(path: Path, chars: int = 1500) -> str:
    text = path.read_text(errors="replace") if path.exists() else ""
    return text[-chars:].strip()


@dataclass(frozen=True)
class RosNodeEpisodes:
    """Runs an outside node's episodes: ``runner(spec) -> EpisodeOutcome`` (see the
    module docstring), for ``engine.run_spec_with``.

    Attributes:
        command: the command line that starts the node.
        ros: ``"1"`` or ``"2"``.
        ros_path: ROS 1: where sim-ros finds rospy (``sim-ros --ros-path``), or None.
        lockstep_timeout_s: sim-ros's ``--lockstep-timeout-s``.
    """

    command: str
    ros: str
    ros_path: str | None = None
    lockstep_timeout_s: float = 1.0

    def __post_init__(self) -> None:
        ros_node_name(self.command)
        if self.ros not in ROS_VERSIONS:
            raise ConfigError(f"expected 1 or 2, got {self.ros!r}", field="ros")

    def sim_command(self, spec: EpisodeSpec, out: Path) -> list[str]:
        """The ``wallfollow sim-ros`` command line of ``spec``'s episode."""
        cmd = [sys.executable, "-m", "wallfollow.cli", "sim-ros", "--ros", self.ros, "--lockstep",
               "--world", spec.world, "--profile", spec.profile, "--seed", str(spec.seed),
               "--duration-s", repr(spec.duration_s), "--range-noise-m", repr(bench_noise_sigma_m(spec)),
               "--lockstep-timeout-s", repr(self.lockstep_timeout_s), "--controller-name", spec.controller,
               "--out", str(out), "--no-plots"]  # fmt: skip
        if spec.start is not None:
            cmd += ["--start", f"{spec.start.x!r},{spec.start.y!r},{spec.start.yaw!r}rad"]
        if spec.lidar:
            cmd += ["--lidar", spec.lidar]
        if self.ros_path is not None:
            cmd += ["--ros-path", self.ros_path]
        return cmd

    def __call__(self, spec: EpisodeSpec) -> EpisodeOutcome:
        with tempfile.TemporaryDirectory(prefix="wallfollow-ros-node-") as tmp_name:
            tmp = Path(tmp_name)
            env = {k: v for k, v in os.environ.items() if not k.startswith("ROS")}
            env.update(ROS_HOME=str(tmp / "ros_home"), ROS_LOG_DIR=str(tmp / "ros_log"))
            core = None
            procs: list[subprocess.Popen[Any]] = []  # sim-ros and the node, once started
            try:
                if self.ros == "1":
                    uri = f"http://127.0.0.1:{_free_port()}"
                    env.update(ROS_MASTER_URI=uri, ROS_IP="127.0.0.1")
                    with (tmp / "roscore.log").open("w") as log:
                        core = subprocess.Popen(
                            ["roscore", "-p", uri.rsplit(":", 1)[1]], env=env, stdout=log,
                            stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL, start_new_session=True,
                        )  # fmt: skip
                    deadline = time.monotonic() + _MASTER_START_S
                    while not _roscore_up(uri):
                        if core.poll() is not None or time.monotonic() > deadline:
                            raise RuntimeError(
                                f"roscore did not start: {_tail(tmp / 'roscore.log')}"
                            )
                        time.sleep(0.1)
                else:
                    env.update(
                        ROS_DOMAIN_ID=str(1 + (os.getpid() + spec.index) % 100),
                        ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST",
                        ROS_LOCALHOST_ONLY="1",
                    )
                return self._episode(spec, tmp, env, procs)
            finally:
                for proc in reversed(procs):
                    stop_process_group(proc)
                stop_process_group(core)

    def _episode(
        self, spec: EpisodeSpec, tmp: Path, env: dict[str, str], procs: list[subprocess.Popen[Any]]
    ) -> EpisodeOutcome:
        # sim-ros imports the wallfollow this bench runs, wherever that is installed.
        package_root = str(Path(__file__).resolve().parents[2])
        sim_env = dict(
            env, PYTHONPATH=os.pathsep.join(p for p in (package_root, env.get("PYTHONPATH")) if p)
        )
        out = tmp / "run"
        with (tmp / "sim.log").open("w") as sim_log, (tmp / "node.log").open("w") as node_log:
            sim = subprocess.Popen(
                self.sim_command(spec, out), env=sim_env, stdout=sim_log, stderr=subprocess.STDOUT,
                stdin=subprocess.DEVNULL, start_new_session=True,
            )  # fmt: skip
            procs.append(sim)
            node = subprocess.Popen(
                ["/bin/sh", "-c", self.command], env=env, stdout=node_log,
                stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL, start_new_session=True,
            )  # fmt: skip
            procs.append(node)
            dt_s = bench_profile(spec).dt_s
            deadline = (
                time.monotonic() + _END_MARGIN_S + spec.duration_s / dt_s * self.lockstep_timeout_s
            )
            while sim.poll() is None:
                if node.poll() is not None:
                    raise RuntimeError(
                        f"the node exited with status {node.returncode} before the episode ended: "
                        f"{_tail(tmp / 'node.log')}"
                    )
                if time.monotonic() > deadline:
                    raise RuntimeError(f"sim-ros did not finish in time: {_tail(tmp / 'sim.log')}")
                time.sleep(0.1)
        if sim.returncode != 0 or not (out / "metrics.json").exists():
            raise RuntimeError(
                f"sim-ros failed (status {sim.returncode}): {_tail(tmp / 'sim.log')}"
            )
        metrics = json.loads((out / "metrics.json").read_text())
        metrics["range_noise_sigma_m"] = bench_noise_sigma_m(spec)
        return EpisodeOutcome(
            metrics=metrics, steps=int(metrics["steps"]), sim_path=f"ros{self.ros}"
        )
