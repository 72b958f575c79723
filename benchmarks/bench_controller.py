"""Time DVWController.compute_command on a 360-beam scan (target: < 20 us per call).

Run: ``.venv/bin/python benchmarks/bench_controller.py [--calls N] [--repeats R]``

Each figure is the median over R repeats of the mean time of N back-to-back calls. The
machine's speed is factored out by ratios against reference operations timed in the
same process: ``np.sum`` over the 360 ranges (numpy call overhead) and a plain-Python
least-squares fit of 8 points (interpreter speed). The scene is the paper's lidar next
to a right wall 0.8 m away at 6 degrees, with a wall 3 m ahead, so the controller runs
its full path (8 wall beams, 3 front beams, fit, PD) in "follow" mode; "search" times
the no-wall path.
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import numpy as np
from _timing import time_per_call_us

from wallfollow import DVWController, DVWParams, LaserScan
from wallfollow.control import dvw_core
from wallfollow.control.dvw_params import beam_tables

TARGET_US = 20.0


def _scene() -> LaserScan:
    """The paper's lidar: right wall 0.8 m away at 6 degrees, a wall 3 m ahead."""
    n, inc = 360, math.radians(1.0)
    ang = -math.pi + inc * np.arange(n)
    phi = math.radians(6.0)
    s = np.sin(phi - ang)
    side = np.where(s > 1e-12, 0.8 / np.where(s > 1e-12, s, 1.0), np.inf)
    c = np.cos(ang)
    ahead = np.where(c > 1e-12, 3.0 / np.where(c > 1e-12, c, 1.0), np.inf)
    return LaserScan(-math.pi, inc, np.minimum(side, ahead), 0.05, 12.0)


def _python_fit(xs: list[float], ys: list[float]) -> tuple[float, float]:
    """Reference: the textbook least-squares line through 8 points in plain Python."""
    n = len(xs)
    sx, sy = sum(xs), sum(ys)
    sxy = sum(x * y for x, y in zip(xs, ys, strict=True))
    sxx = sum(x * x for x in xs)
    a = (sxy - sx * sy / n) / (sxx - sx * sx / n)
    return a, sy / n - a * sx / n


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--calls", type=int, default=2000, help="calls per repeat (default 2000)")
    parser.add_argument("--repeats", type=int, default=15, help="repeats; the median is reported (default 15)")
    args = parser.parse_args(argv)
    calls, repeats = args.calls, args.repeats

    scan = _scene()
    ctrl = DVWController(DVWParams())
    cmd = ctrl.compute_command(scan)
    assert cmd.mode == "follow", cmd.mode
    empty = LaserScan(-math.pi, math.radians(1.0), np.full(360, np.inf), 0.05, 12.0)
    searching = DVWController(DVWParams())

    pts = cmd.wall.points_xy if cmd.wall is not None else np.zeros((0, 2))
    xs = (pts[:, 0].tolist() * 8)[:8]
    ys = (pts[:, 1].tolist() * 8)[:8]
    ranges = scan.ranges_m

    rows: list[tuple[str, float]] = []
    ref_sum = time_per_call_us(lambda: np.sum(ranges), calls, repeats)
    ref_fit = time_per_call_us(lambda: _python_fit(xs, ys), calls, repeats)
    follow = time_per_call_us(lambda: ctrl.compute_command(scan), calls, repeats)
    search = time_per_call_us(lambda: searching.compute_command(empty), calls, repeats)

    # The core alone, as the controller calls it (ranges gathered into a list).
    params = DVWParams()
    tables = beam_tables(params, scan)
    pvec, state = params.to_vector().tolist(), dvw_core.new_state()
    out = [0.0] * dvw_core.out_size(len(params.wall_beam_angles_rad))
    rlist, tl = ranges.tolist(), [t.tolist() for t in tables]
    core_py = time_per_call_us(
        lambda: dvw_core.dvw_step(rlist, 0.05, 12.0, *tl, pvec, state, out), calls, repeats
    )
    rows += [
        ("reference: np.sum over 360 ranges", ref_sum),
        ("reference: plain-Python fit of 8 points", ref_fit),
        ("DVWController.compute_command (follow)", follow),
        ("DVWController.compute_command (search)", search),
        ("dvw_core.dvw_step, plain Python", core_py),
    ]
    try:
        import numba
    except ImportError:
        numba = None
    if numba is not None:
        compiled = dvw_core.compile_core(numba.njit)
        pv, st, ob = params.to_vector(), np.zeros(dvw_core.STATE_SIZE), np.zeros(len(out))
        core_nb = time_per_call_us(
            lambda: compiled.dvw_step(ranges, 0.05, 12.0, *tables, pv, st, ob), calls, repeats
        )
        rows.append(("dvw_core.dvw_step, numba (incl. Python dispatch)", core_nb))

    print(f"bench_controller: {Path(__file__).name}, Python {sys.version.split()[0]}, numpy {np.__version__}")
    print(f"median of {repeats} repeats x {calls} calls")
    for name, us in rows:
        print(f"  {name:<50} {us:8.2f} us   {us / ref_sum:6.2f} x np.sum   {us / ref_fit:6.2f} x py-fit")
    verdict = "meets" if follow < TARGET_US else "MISSES"
    print(f"compute_command {follow:.2f} us per call {verdict} the {TARGET_US:.0f} us target")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
