"""Scans per second of the simulated lidar (target: >= 100,000 on one core for 360 beams in
a world of ~50 segments; >= 5,000 with 1000 segments).

Run: ``.venv/bin/python benchmarks/bench_lidar.py [--repeats 7] [--quick] [--json PATH]``

The sensor is the paper's (360 beams, 1 degree, full circle, 5 m). The worlds are

* ``room-M``: a 20 m x 14 m room with boxes on a jittered grid (and, for a segment count
  that is not 4 + 4k, a few free-standing wall pieces), M = 10, 50, 200, 1000 segments;
  the more segments, the smaller and denser the boxes;
* the built-in worlds ``scene1``, ``scene2`` and ``office`` when they load.

Each world is scanned from the same set of poses in free space (at least 0.3 m from any
obstacle, uniform heading). Figures, each the median over ``--repeats`` runs:

* **kernel**: ``cast_ranges_batch`` (true ranges, one compiled loop over the poses, one
  thread): what the compiled episode path pays per scan;
* **+noise**: a compiled loop over ``scan_ranges`` with 1 cm noise and 1 % dropouts
  (mount offset, noise, classification: the whole sensor model);
* **Lidar.scan**: the Python API, one call per scan (``LaserScan`` construction and
  argument checks included);
* **numpy ref**: ``cast_ranges_reference`` (every beam against every segment, numpy),
  the reference timed in the same process: ``kernel / numpy ref`` factors out most of
  the machine's speed;
* **IR-SIM**: when ``ir-sim`` is installed, ``Lidar2D.step`` of IR-SIM on the same world
  (its obstacles built from the same polylines and circles), timed in this process, with
  the ratio ``kernel / IR-SIM`` and the largest range difference between the two on
  beams both call a hit (IR-SIM spaces its beams as ``angle_range / (n - 1)``, so ours
  are configured to the same layout for that check).

A second table is the Python API on a 48-segment room (``room-48``) and on ``map-2200``,
the office world's walls cut into ~2200 pieces of ~8 cm (what a map_server occupancy
map turns into: many short segments): ``Lidar.scan`` per call against ``Lidar.scan_many``
per scan (targets: per call <= 2x the batch cost per scan; the noisy path pays no
per-call generator check), without and with noise (1 cm, 1 % dropouts), and IR-SIM's
``Lidar2D.step`` per call in the same process (targets on the room: per call >= 150x
IR-SIM, batch >= 500x; on the map: per call >= 300x). Its five figures are timed in
interleaved rounds (``--repeats``, at least 5; 5 with ``--quick``): each round times every
figure once, each sample is about 0.2 s of process CPU time (0.05 s with ``--quick``),
and a ratio is the median of the per-round ratios, so that a ratio compares samples taken
moments apart on a shared machine and the time other jobs hold the core is not counted.
``--api-only`` runs only this table.

numba is compiled (or loaded from its on-disk cache) before any timing.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import json
import math
import os
import statistics
import sys
import tempfile
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from numba import njit

from wallfollow.sim.geometry import min_distance_to_walls, point_in_polygon
from wallfollow.sim.lidar import (
    Lidar,
    LidarParams,
    cast_ranges_batch,
    scan_ranges,
)
from wallfollow.sim.lidar_reference import cast_ranges_reference
from wallfollow.sim.world import World
from wallfollow.sim.world_loader import load_world

TARGET_50 = 100_000.0
TARGET_1000 = 5_000.0
ROOM_W_M, ROOM_H_M = 20.0, 14.0
PAPER = LidarParams()


# ---------------------------------------------------------------------- worlds and poses
def room_world(num_segments: int, seed: int = 0) -> World:
    """The ``room-M`` world: room walls, ``(M - 4) // 4`` boxes, the rest wall pieces."""
    rng = np.random.default_rng(seed)
    room = np.array([[0, 0], [ROOM_W_M, 0], [ROOM_W_M, ROOM_H_M], [0, ROOM_H_M], [0, 0]], float)
    polylines = [room]
    boxes = (num_segments - 4) // 4
    pieces = num_segments - 4 - 4 * boxes
    cells = boxes + pieces
    if cells:
        cols = max(1, math.ceil(math.sqrt(cells * ROOM_W_M / ROOM_H_M)))
        rows = math.ceil(cells / cols)
        cw, ch = ROOM_W_M / cols, ROOM_H_M / rows
        order = rng.permutation(rows * cols)[:cells]
        for i, cell in enumerate(order):
            cx = (cell % cols + 0.5) * cw + rng.uniform(-0.15, 0.15) * cw
            cy = (cell // cols + 0.5) * ch + rng.uniform(-0.15, 0.15) * ch
            hx = 0.5 * rng.uniform(0.25, 0.45) * cw
            hy = 0.5 * rng.uniform(0.25, 0.45) * ch
            if i < boxes:
                polylines.append(
                    np.array(
                        [
                            [cx - hx, cy - hy],
                            [cx + hx, cy - hy],
                            [cx + hx, cy + hy],
                            [cx - hx, cy + hy],
                            [cx - hx, cy - hy],
                        ]
                    )  # fmt: skip
                )
            else:
                a = rng.uniform(0.0, math.pi)
                d = np.array([math.cos(a) * hx, math.sin(a) * hy])
                polylines.append(np.array([[cx, cy] - d, [cx, cy] + d]))
    segments = np.vstack([np.hstack((p[:-1], p[1:])) for p in polylines])
    assert segments.shape[0] == num_segments
    return World(segments=segments, name=f"room-{num_segments}", polylines=tuple(polylines))


def map_world(num_segments: int = 2200) -> World:
    """``map-N``: the office world's walls cut into about ``num_segments`` equal pieces
    per wall length (each wall at least one), kept as the same polylines."""
    office = load_world("office")
    seg = office.segments
    lengths = np.hypot(seg[:, 2] - seg[:, 0], seg[:, 3] - seg[:, 1])
    piece_m = lengths.sum() / num_segments
    chains = []
    for (x0, y0, x1, y1), length in zip(seg, lengths, strict=True):
        k = max(1, round(length / piece_m))
        w = np.linspace(0.0, 1.0, k + 1)[:, None]
        chains.append(np.hstack((x0 + w * (x1 - x0), y0 + w * (y1 - y0))))
    pieces = np.vstack([np.hstack((c[:-1], c[1:])) for c in chains])
    return World(segments=pieces, name=f"map-{pieces.shape[0]}", polylines=tuple(chains))


def free_poses(world: World, count: int, seed: int = 1) -> np.ndarray:
    """``(count, 3)`` poses at least 0.3 m from any obstacle, not inside a closed box."""
    rng = np.random.default_rng(seed)
    x0, y0, x1, y1 = world.bounds()
    closed = [p for p in world.polylines if len(p) >= 4 and np.allclose(p[0], p[-1])]
    out = []
    while len(out) < count:
        x, y = rng.uniform(x0, x1), rng.uniform(y0, y1)
        if min_distance_to_walls(x, y, world.segments, world.circles) < 0.3:
            continue
        if sum(point_in_polygon(x, y, p) for p in closed) != 1 and closed:
            continue  # outside the room, or inside a box standing in it
        if world.circles.shape[0] and np.any(
            np.hypot(world.circles[:, 0] - x, world.circles[:, 1] - y) < world.circles[:, 2]
        ):
            continue
        out.append((x, y, rng.uniform(-math.pi, math.pi)))
    return np.array(out)


# ---------------------------------------------------------------------- timing
def median_rate(run: Callable[[], int], repeats: int) -> float:
    """Median over ``repeats`` of scans / CPU seconds of ``run()`` (returns its scans);
    process CPU time, which leaves out the time other jobs on a shared machine take."""
    run()  # warm up
    rates = []
    for _ in range(repeats):
        t0 = time.process_time()
        n = run()
        rates.append(n / (time.process_time() - t0))
    return statistics.median(rates)


@njit(cache=True)
def _noisy_batch(segments, circles, poses, p, bc, bs, rng, scratch, out):  # type: ignore[no-untyped-def]
    """``scan_ranges`` over the poses; ``p`` packs the lidar's floats (see ``_pack``)."""
    for i in range(poses.shape[0]):
        scan_ranges(
            segments, circles, poses[i, 0], poses[i, 1], poses[i, 2],
            p[0], p[1], p[2], p[3], p[4], bc, bs, p[5], p[6], p[7], p[8], p[9], p[10],
            rng, scratch, out,
        )  # fmt: skip
    return poses.shape[0]


def _pack(q: LidarParams) -> np.ndarray:
    return np.array(
        [q.mount_x_m, q.mount_y_m, q.mount_yaw_rad, q.angle_min_rad, q.angle_increment_rad,
         q.range_min_m, q.range_max_m, q.noise_sigma_m, q.dropout_prob,
         q.no_return_value, q.too_close_value]
    )  # fmt: skip


@dataclass
class Row:
    world: str
    segments: int
    circles: int
    kernel: float
    noisy: float
    api: float | None
    reference: float
    irsim: float | None = None
    irsim_max_diff_m: float | None = None
    notes: list[str] = field(default_factory=list)


def measure(world: World, poses: np.ndarray, repeats: int, quick: bool, api: bool) -> Row:
    seg, circ = world.segments, world.circles
    lidar = Lidar(PAPER)
    q = PAPER
    n = q.num_beams
    out = np.empty((poses.shape[0], n))

    def kernel() -> int:
        cast_ranges_batch(
            seg, circ, poses, q.angle_min_rad, q.angle_increment_rad,
            lidar.beam_cos, lidar.beam_sin, q.range_max_m, out,
        )  # fmt: skip
        return poses.shape[0]

    noisy_q = LidarParams(mount_x_m=0.1, noise_sigma_m=0.01, dropout_prob=0.01)
    packed = _pack(noisy_q)
    rng = np.random.default_rng(0)
    scratch, one = np.empty(n), np.empty(n)

    def noisy() -> int:
        return _noisy_batch(
            seg, circ, poses, packed, lidar.beam_cos, lidar.beam_sin, rng, scratch, one
        )

    few = poses[: max(20, poses.shape[0] // (10 if quick else 50))]

    def reference() -> int:
        for x, y, yaw in few:
            cast_ranges_reference(
                seg, circ, x, y, yaw, q.angle_min_rad, q.angle_increment_rad, n, q.range_max_m
            )
        return few.shape[0]

    calls = poses[: min(poses.shape[0], 500 if quick else 3000)]

    def python_api() -> int:
        for pose in calls:
            lidar.scan(world, pose)
        return calls.shape[0]

    # Correctness first: the kernel's ranges are the reference's.
    kernel()
    for i in range(0, poses.shape[0], max(1, poses.shape[0] // 20)):
        x, y, yaw = poses[i]
        ref = cast_ranges_reference(
            seg, circ, x, y, yaw, q.angle_min_rad, q.angle_increment_rad, n, q.range_max_m
        )
        both = np.isfinite(ref) & np.isfinite(out[i])
        assert np.array_equal(np.isfinite(ref), np.isfinite(out[i])), world.name
        assert np.abs(ref[both] - out[i][both]).max(initial=0.0) < 1e-6, world.name
    return Row(
        world=world.name,
        segments=int(seg.shape[0]),
        circles=int(circ.shape[0]),
        kernel=median_rate(kernel, repeats),
        noisy=median_rate(noisy, repeats),
        api=median_rate(python_api, max(3, repeats // 2)) if api else None,
        reference=median_rate(reference, max(3, repeats // 2)),
    )


# ---------------------------------------------------------------------- IR-SIM
def irsim_available() -> bool:
    try:
        with contextlib.redirect_stderr(io.StringIO()), contextlib.redirect_stdout(io.StringIO()):
            import irsim  # noqa: F401
    except Exception:  # not installed, or broken: the benchmark runs without it
        return False
    return True


def irsim_lidar(world: World, tmp: Path):  # type: ignore[no-untyped-def]
    """An IR-SIM environment holding ``world``; returns its robot's ``Lidar2D``."""
    import yaml

    with contextlib.redirect_stderr(io.StringIO()), contextlib.redirect_stdout(io.StringIO()):
        import irsim

    x0, y0, x1, y1 = world.bounds()
    polylines = world.polylines or tuple(s.reshape(2, 2) for s in world.segments)
    obstacles = [
        {"shape": {"name": "linestring", "vertices": p.tolist()}, "state": [0, 0, 0]}
        for p in polylines
    ] + [
        {"shape": {"name": "circle", "radius": float(r)}, "state": [float(cx), float(cy), 0]}
        for cx, cy, r in world.circles
    ]
    config = {
        "world": {
            "height": float(y1 - y0) + 2,
            "width": float(x1 - x0) + 2,
            "offset": [float(x0) - 1, float(y0) - 1],
            "step_time": 0.1,
            "collision_mode": "unobstructed",
        },
        "robot": [
            {
                "kinematics": {"name": "diff"},
                "shape": {"name": "circle", "radius": 0.05},
                "state": [float(x0) + 0.5, float(y0) + 0.5, 0],
                "sensors": [
                    {
                        "type": "lidar2d",
                        "range_min": PAPER.range_min_m,
                        "range_max": PAPER.range_max_m,
                        # IR-SIM spaces n beams over angle_range / (n - 1).
                        "angle_range": PAPER.angle_increment_rad * (PAPER.num_beams - 1),
                        "number": PAPER.num_beams,
                    }
                ],
            }
        ],
        "obstacle": obstacles,
    }
    path = tmp / f"{world.name}.yaml"
    path.write_text(yaml.safe_dump(config))
    with contextlib.redirect_stderr(io.StringIO()), contextlib.redirect_stdout(io.StringIO()):
        env = irsim.make(str(path), display=False, disable_all_plot=True, log_level="ERROR")
    return env.robot.sensors[0]


def measure_irsim(world: World, poses: np.ndarray, repeats: int, row: Row, tmp: Path) -> None:
    try:
        lid = irsim_lidar(world, tmp)
    except Exception as err:  # an IR-SIM version we do not know how to drive
        row.notes.append(f"IR-SIM failed: {type(err).__name__}: {err}")
        return
    few = poses[:40]
    states = [np.array([[x], [y], [yaw]]) for x, y, yaw in few]

    def run() -> int:
        for st in states:
            lid.step(st)
        return len(states)

    row.irsim = median_rate(run, max(3, repeats // 2))
    # Same beam layout on our side, then compare the hits.
    ours = Lidar(
        LidarParams(
            angle_min_rad=float(lid.angle_min),
            angle_increment_rad=float(lid.angle_inc),
            range_min_m=0.0,
        )
    )
    worst = 0.0
    for st, pose in zip(states, few, strict=True):
        lid.step(st)
        theirs = np.asarray(lid.get_scan()["ranges"], dtype=float)
        valid = np.asarray(lid.get_scan()["valid"], dtype=bool)
        mine = ours.true_ranges(world, pose)
        both = valid & np.isfinite(mine)
        if both.any():
            worst = max(worst, float(np.abs(theirs[both] - mine[both]).max()))
    row.irsim_max_diff_m = worst


# ---------------------------------------------------------------------- the Python API
TARGET_CALL_OVER_BATCH = 2.0
TARGET_IRSIM_CALL = 150.0
TARGET_IRSIM_BATCH = 500.0
TARGET_IRSIM_CALL_MAP = 300.0
NOISY = LidarParams(noise_sigma_m=0.01, dropout_prob=0.01)


@dataclass
class ApiRow:
    """Medians over interleaved rounds: microseconds per scan, and the per-round ratios
    (each round times every figure once, so a ratio compares samples taken moments apart)."""

    world: str
    segments: int
    rounds: int
    call_us: float
    batch_us: float
    noisy_call_us: float
    noisy_batch_us: float
    call_over_batch: float
    noisy_call_over_batch: float
    irsim_us: float | None = None
    irsim_over_call: float | None = None
    irsim_over_batch: float | None = None


def calibrated(fn: Callable[[], None], sample_s: float) -> int:
    """How many calls of ``fn`` take about ``sample_s`` of CPU time (after a warm-up call)."""
    fn()
    calls = 1
    while True:
        t0 = time.process_time()
        for _ in range(calls):
            fn()
        spent = time.process_time() - t0
        if spent >= 0.25 * sample_s:
            return max(1, round(calls * sample_s / spent))
        calls *= 4


def interleaved_us(
    figures: dict[str, tuple[Callable[[], None], int]], rounds: int, sample_s: float
) -> dict[str, list[float]]:
    """Per round, each figure's microseconds per scan: its ``fn`` (which makes ``scans``
    scans) called back to back for about ``sample_s`` of process CPU time, the figures
    one after the other within the round. CPU time, because the machine is shared: it
    leaves out the time another job holds the core."""
    counts = {name: calibrated(fn, sample_s) for name, (fn, _) in figures.items()}
    samples: dict[str, list[float]] = {name: [] for name in figures}
    for _ in range(rounds):
        for name, (fn, scans) in figures.items():
            calls = counts[name]
            t0 = time.process_time()
            for _ in range(calls):
                fn()
            samples[name].append((time.process_time() - t0) / (calls * scans) * 1e6)
    return samples


def measure_api(
    world: World, poses: np.ndarray, irsim_poses: np.ndarray | None, rounds: int,
    sample_s: float, tmp: Path,
) -> ApiRow:  # fmt: skip
    """Microseconds per scan: ``Lidar.scan`` one call at a time (a tuple pose, a stamp,
    as the simulation loop calls it), ``Lidar.scan_many`` over ``poses`` (into one reused
    ``out``), both without and with noise, and IR-SIM's ``Lidar2D.step`` per call over
    ``irsim_poses`` (None: IR-SIM is not run); all interleaved, round by round."""
    figures: dict[str, tuple[Callable[[], None], int]] = {}
    rows = [tuple(p) for p in poses.tolist()]
    for tag, params in (("", PAPER), ("noisy ", NOISY)):
        lidar = Lidar(params)
        rng = np.random.default_rng(0)
        buf = np.empty((poses.shape[0], params.num_beams))  # reused, as a scanning loop would

        def calls(lidar: Lidar = lidar, rng: np.random.Generator = rng) -> None:
            for pose in rows:
                lidar.scan(world, pose, rng, stamp_s=0.5)

        def batch(
            lidar: Lidar = lidar, rng: np.random.Generator = rng, buf: np.ndarray = buf
        ) -> None:
            lidar.scan_many(world, poses, rng, out=buf)

        figures[tag + "scan"] = (calls, len(rows))
        figures[tag + "many"] = (batch, len(rows))
    if irsim_poses is not None:
        lid = irsim_lidar(world, tmp)
        states = [np.array([[x], [y], [yaw]]) for x, y, yaw in irsim_poses]

        def irsim() -> None:
            for st in states:
                lid.step(st)

        figures["irsim"] = (irsim, len(states))
    us = interleaved_us(figures, rounds, sample_s)
    med = {name: statistics.median(v) for name, v in us.items()}

    def ratio(a: str, b: str) -> float:
        return statistics.median(x / y for x, y in zip(us[a], us[b], strict=True))

    row = ApiRow(
        world.name, world.num_segments, rounds, med["scan"], med["many"], med["noisy scan"],
        med["noisy many"], ratio("scan", "many"), ratio("noisy scan", "noisy many"),
    )  # fmt: skip
    if "irsim" in us:
        row.irsim_us = med["irsim"]
        row.irsim_over_call = ratio("irsim", "scan")
        row.irsim_over_batch = ratio("irsim", "many")
    return row


def print_api(rows: list[ApiRow]) -> bool:
    print("Python API: microseconds of CPU time per scan and ratios, medians over "
          f"{rows[0].rounds} interleaved rounds; IR-SIM's Lidar2D.step per call")  # fmt: skip
    head = (f"{'world':<10} {'seg':>5} {'scan':>8} {'scan_many':>10} {'x':>5} {'noisy scan':>11} "
            f"{'noisy many':>11} {'x':>5} {'IR-SIM':>9} {'call x IR':>9} {'batch x IR':>10}")  # fmt: skip
    print(head)
    print("-" * len(head))
    ok = True
    for r in rows:
        ok &= r.call_over_batch <= TARGET_CALL_OVER_BATCH
        ok &= r.noisy_call_over_batch <= TARGET_CALL_OVER_BATCH
        ir = call_x = batch_x = "-"
        if r.irsim_us is not None and r.irsim_over_call is not None:
            ir, call_x, batch_x = (f"{r.irsim_us:,.0f}", f"{r.irsim_over_call:,.0f}",
                                   f"{r.irsim_over_batch:,.0f}")  # fmt: skip
            if r.world.startswith("map-"):
                ok &= r.irsim_over_call >= TARGET_IRSIM_CALL_MAP
            else:
                ok &= r.irsim_over_call >= TARGET_IRSIM_CALL
                ok &= (r.irsim_over_batch or 0.0) >= TARGET_IRSIM_BATCH
        print(f"{r.world:<10} {r.segments:>5} {r.call_us:8.2f} {r.batch_us:10.2f} "
              f"{r.call_over_batch:5.2f} {r.noisy_call_us:11.2f} {r.noisy_batch_us:11.2f} "
              f"{r.noisy_call_over_batch:5.2f} {ir:>9} {call_x:>9} {batch_x:>10}")  # fmt: skip
    print(f"targets: scan <= {TARGET_CALL_OVER_BATCH:g}x scan_many per scan; vs IR-SIM per call >= "
          f"{TARGET_IRSIM_CALL:g}x and batch >= {TARGET_IRSIM_BATCH:g}x on the room, per call >= "
          f"{TARGET_IRSIM_CALL_MAP:g}x on the map: {'met' if ok else 'NOT met'}")  # fmt: skip
    return ok


def api_table(
    args: argparse.Namespace, rounds: int, sample_s: float, use_irsim: bool
) -> tuple[bool, list[ApiRow]]:
    """The second table (room-48 and map-2200): whether its targets are met, its rows."""
    api_rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for w in (room_world(48), map_world()):
            poses = free_poses(w, 100 if args.quick else 400)
            few = poses[: 10 if w.name.startswith("map-") or args.quick else 40]
            api_rows.append(
                measure_api(w, poses, few if use_irsim else None, rounds, sample_s, Path(tmp))
            )
    return print_api(api_rows), api_rows


# ---------------------------------------------------------------------- main
def fmt(rate: float | None) -> str:
    return "-" if rate is None else f"{rate:,.0f}"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=7)
    ap.add_argument("--poses", type=int, default=4000, help="poses per world (kernel)")
    ap.add_argument("--quick", action="store_true", help="fewer poses and repeats")
    ap.add_argument("--no-irsim", action="store_true", help="skip IR-SIM even if installed")
    ap.add_argument("--json", type=Path, help="also write the figures to this JSON file")
    ap.add_argument("--api-only", action="store_true", help="only the Python API table")
    args = ap.parse_args(argv)
    repeats = 3 if args.quick else args.repeats
    count = 400 if args.quick else args.poses
    rounds = 5 if args.quick else max(args.repeats, 5)
    sample_s = 0.05 if args.quick else 0.2
    use_irsim = not args.no_irsim and irsim_available()
    if args.api_only:
        ok_api, api_rows = api_table(args, rounds, sample_s, use_irsim)
        if args.json:
            args.json.write_text(
                json.dumps({"api": [r.__dict__ for r in api_rows]}, indent=1) + "\n"
            )
        return 0 if ok_api else 1

    worlds = [room_world(m) for m in (10, 50, 200, 1000)]
    for name in ("scene1", "scene2", "office"):
        try:
            worlds.append(load_world(name))
        except Exception as err:  # built-in worlds are another module's; report, go on
            print(f"(skipping {name}: {err})", file=sys.stderr)
    rows: list[Row] = []
    with tempfile.TemporaryDirectory() as tmp:
        for w in worlds:
            poses = free_poses(w, count)
            api = w.name in ("room-50", "scene1")
            row = measure(w, poses, repeats, args.quick, api)
            if use_irsim and w.name in ("room-50", "room-200", "scene1", "scene2"):
                measure_irsim(w, poses, repeats, row, Path(tmp))
            rows.append(row)

    print(
        f"lidar: {PAPER.num_beams} beams, {math.degrees(PAPER.angle_increment_rad):g} deg, "
        f"range_max {PAPER.range_max_m:g} m; medians of {repeats} runs, one thread; "
        f"pid {os.getpid()}"
    )
    head = (
        f"{'world':<10} {'seg':>5} {'circ':>4} {'kernel/s':>11} {'+noise/s':>11} "
        f"{'Lidar.scan/s':>12} {'numpy ref/s':>11} {'x ref':>6} {'IR-SIM/s':>9} "
        f"{'x IR-SIM':>8} {'IR-SIM diff':>11}"
    )
    print(head)
    print("-" * len(head))
    for r in rows:
        ratio_ir = "-" if r.irsim is None else f"{r.kernel / r.irsim:,.0f}"
        diff = "-" if r.irsim_max_diff_m is None else f"{r.irsim_max_diff_m:.1e} m"
        print(
            f"{r.world:<10} {r.segments:>5} {r.circles:>4} {fmt(r.kernel):>11} "
            f"{fmt(r.noisy):>11} {fmt(r.api):>12} {fmt(r.reference):>11} "
            f"{r.kernel / r.reference:>6,.0f} {fmt(r.irsim):>9} {ratio_ir:>8} {diff:>11}"
        )
        for note in r.notes:
            print(f"  {r.world}: {note}")
    if not use_irsim:
        print("IR-SIM: not installed (pip install ir-sim) or --no-irsim; no comparison")
    by_name = {r.world: r for r in rows}
    ok50 = by_name["room-50"].kernel >= TARGET_50
    ok1000 = by_name["room-1000"].kernel >= TARGET_1000
    print(
        f"target >= {TARGET_50:,.0f} scans/s at ~50 segments: "
        f"{'met' if ok50 else 'NOT met'} ({fmt(by_name['room-50'].kernel)}); "
        f">= {TARGET_1000:,.0f} at 1000: {'met' if ok1000 else 'NOT met'} "
        f"({fmt(by_name['room-1000'].kernel)})"
    )
    ok_api, api_rows = api_table(args, rounds, sample_s, use_irsim)
    if args.json:
        figures = {"kernel": [r.__dict__ for r in rows], "api": [r.__dict__ for r in api_rows]}
        args.json.write_text(json.dumps(figures, indent=1) + "\n")
    return 0 if ok50 and ok1000 and ok_api else 1


if __name__ == "__main__":
    sys.exit(main())
