"""The batch lidar kernel against its hardware limit: the time of the ray-segment
intersections it cannot avoid, and the kernel's time as a fraction of it (the moonshot
target: the kernel at half the limit or better, on the room and on a map).

Run: ``.venv/bin/python benchmarks/bench_lidar_limit.py [--poses 2000] [--repeats 7]``

The limit is a micro-kernel. Before timing, every scan's candidates are worked out (the
segments within range of the sensor, each with the beam-index window of the exact
angular interval it subtends, padded by the kernel's 1e-4 rad, split at the seam of the
scan) and stored as
flat arrays in the sensor frame. The timed loop then does only what is left of a scan
once those are known: reset the ``n`` ranges, run the branch-free intersection of each
candidate segment with each beam of its window (the same arithmetic and tolerances as
``sim.lidar``'s inner loop, so LLVM vectorises it the same way), and map misses beyond
``range_max_m`` to ``inf``. What it leaves out is the per-scan work over *all* segments
(rotating them into the sensor frame, the range cull, the window's angles), which a
spatial index can shrink but not the intersections themselves. Its working set (a few
kB per scan) stays in L1/L2, so the bound is arithmetic, not memory bandwidth.

Two limits are timed: ``limit`` with those windows (the kernel's own are at least as
wide: a wall piece's window is its midpoint's angle +- the tangent of its larger half
angle), and ``padded`` the same candidates with windows one beam wider on either side,
as a kernel that pads by a beam tests them (both are checked to give the kernel's
ranges). The
limit loop still pays a loop start per candidate, which on a map of short segments (a
few beams each) is most of its time, so ``ns/test`` there is not the arithmetic's
throughput: the limit bounds this algorithm, not the hardware's peak.

The kernels are ``cast_ranges_batch`` (every segment) and, on a world that ``Lidar``
casts over its grid (more than ``CULL_MIN_ITEMS`` obstacles), ``scan_ranges_many`` over
that grid, noise-free, from the same sensor poses; ``limit/kernel`` uses the faster of
the two. Worlds: ``room-48`` (bench_lidar's room with boxes) and ``map-2200``
(bench_lidar's office cut into ~2200 short pieces, like a map_server occupancy map).
Every figure is the median over ``--repeats`` interleaved rounds of process CPU time
(each round times every kernel once, ~0.2 s a sample), and a fraction is the median of
the per-round fractions, so that it compares samples taken moments apart on a shared
machine.
"""

from __future__ import annotations

import argparse
import math
import os
import statistics
import sys
import time

import numpy as np
from bench_lidar import free_poses, map_world, room_world
from numba import njit

from wallfollow.sim.lidar import (
    EPS_T_M,
    MIN_LENGTH_M,
    Lidar,
    LidarParams,
    cast_ranges_batch,
    scan_ranges_many,
)
from wallfollow.sim.lidar_grid import lidar_grid_cells

TARGET_FRACTION = 0.5
PAPER = LidarParams()
PAD_RAD = 1e-4  # the kernel's padding of a window


@njit(cache=True)
def candidates(segments, origins, angle_min, inc, n, rmax, pad_beams):  # type: ignore[no-untyped-def]
    """Per scan, the segments in range with their beam windows: ``(K, 4)`` sensor-frame
    end points, ``(K, 2)`` inclusive beam windows and ``(P + 1,)`` offsets. A window is
    the segment's exact angular interval (``math.atan2``) padded by ``pad_beams`` beams
    and ``PAD_RAD``: 0 is the kernel's padding, 1 a beam more on either side."""
    seg_out = np.empty((origins.shape[0] * segments.shape[0] * 2 + 1, 4))
    win_out = np.empty((seg_out.shape[0], 2), dtype=np.int64)
    offsets = np.zeros(origins.shape[0] + 1, dtype=np.int64)
    k = 0
    for p in range(origins.shape[0]):
        ox, oy, yaw = origins[p, 0], origins[p, 1], origins[p, 2]
        cy, sy = math.cos(yaw), math.sin(yaw)
        for j in range(segments.shape[0]):
            dx0, dy0 = segments[j, 0] - ox, segments[j, 1] - oy
            dx1, dy1 = segments[j, 2] - ox, segments[j, 3] - oy
            ax, ay = cy * dx0 + sy * dy0, cy * dy0 - sy * dx0
            bx, by = cy * dx1 + sy * dy1, cy * dy1 - sy * dx1
            ex, ey = bx - ax, by - ay
            len2 = ex * ex + ey * ey
            if len2 <= MIN_LENGTH_M * MIN_LENGTH_M:
                continue
            tp = min(1.0, max(0.0, -(ax * ex + ay * ey) / len2))
            px, py = ax + tp * ex, ay + tp * ey
            if px * px + py * py > rmax * rmax:
                continue
            pa, pb = math.atan2(ay, ax), math.atan2(by, bx)
            delta = pb - pa
            if delta > math.pi:
                delta -= 2 * math.pi
            elif delta < -math.pi:
                delta += 2 * math.pi
            start = pa if delta >= 0 else pb
            pad = pad_beams * inc + PAD_RAD
            off = (start - angle_min) % (2 * math.pi)
            lo_f, hi_f = (off - pad) / inc, (off + abs(delta) + pad) / inc
            turn = 2 * math.pi / inc
            for m in range(-1, 2):
                lo = max(0, int(math.ceil(lo_f + m * turn)))
                hi = min(n - 1, int(math.floor(hi_f + m * turn)))
                if lo <= hi:
                    seg_out[k, 0], seg_out[k, 1], seg_out[k, 2], seg_out[k, 3] = ax, ay, bx, by
                    win_out[k, 0], win_out[k, 1] = lo, hi
                    k += 1
        offsets[p + 1] = k
    return seg_out[:k].copy(), win_out[:k].copy(), offsets


@njit(cache=True, error_model="numpy")
def limit_kernel(cand, win, offsets, beam_cos, beam_sin, rmax, out):  # type: ignore[no-untyped-def]
    """The intersections alone: each scan's candidates against their windows' beams."""
    n = beam_cos.shape[0]
    for p in range(offsets.shape[0] - 1):
        best_row = out[p]
        for k in range(n):
            best_row[k] = math.inf
        for c in range(offsets[p], offsets[p + 1]):
            ax, ay, bx, by = cand[c, 0], cand[c, 1], cand[c, 2], cand[c, 3]
            lo, hi = win[c, 0], win[c, 1]
            cs = beam_cos[lo : hi + 1]
            sn = beam_sin[lo : hi + 1]
            best = best_row[lo : hi + 1]
            for k in range(best.shape[0]):
                co = cs[k]
                si = sn[k]
                sa = co * ay - si * ax
                sb = co * by - si * bx
                ta = co * ax + si * ay
                tb = co * bx + si * by
                w = min(1.0, max(0.0, sa / (sa - sb)))
                t_cross = ta + w * (tb - ta)
                along = (abs(sa) <= EPS_T_M) & (abs(sb) <= EPS_T_M)
                meets = (min(sa, sb) <= EPS_T_M) & (max(sa, sb) >= -EPS_T_M)
                t = min(ta, tb) if along else t_cross
                ahead = (max(ta, tb) if along else t_cross) >= -EPS_T_M
                best[k] = min(best[k], max(t, 0.0) if meets & ahead else math.inf)
        for k in range(n):
            if best_row[k] > rmax:
                best_row[k] = math.inf


def interleaved_s(runs: dict, rounds: int, sample_s: float) -> dict:  # type: ignore[type-arg]
    """Per round, each run's process CPU seconds per call, the runs one after the other
    within a round (so their ratios compare samples taken moments apart), each sample
    about ``sample_s`` long."""
    counts = {}
    for name, run in runs.items():
        run()
        t0 = time.process_time()
        run()
        counts[name] = max(1, round(sample_s / max(time.process_time() - t0, 1e-6)))
    samples: dict = {name: [] for name in runs}  # type: ignore[type-arg]
    for _ in range(rounds):
        for name, run in runs.items():
            t0 = time.process_time()
            for _ in range(counts[name]):
                run()
            samples[name].append((time.process_time() - t0) / counts[name])
    return samples


def measure(world, poses: np.ndarray, lidar: Lidar, rounds: int, sample_s: float) -> dict:  # type: ignore[no-untyped-def, type-arg]
    """Candidates and beam tests per scan, and the per-round CPU seconds of the kernels
    and of the limit with the kernel's windows and with windows a beam wider, over ``poses``."""
    q = PAPER
    bc, bs = np.array(lidar.beam_cos), np.array(lidar.beam_sin)
    seg = np.array(world.segments)
    circ = np.array(world.circles)
    out = np.empty((poses.shape[0], q.num_beams))
    ref = np.empty_like(out)
    layout = (q.angle_min_rad, q.angle_increment_rad)
    cast_ranges_batch(seg, circ, poses, *layout, bc, bs, q.range_max_m, ref)
    cands = {}
    for tag, pad_beams in (("limit", 0.0), ("padded", 1.0)):
        cand, win, offsets = candidates(seg, poses, *layout, q.num_beams, q.range_max_m, pad_beams)
        limit_kernel(cand, win, offsets, bc, bs, q.range_max_m, out)
        # The micro-kernel does the kernel's intersections: the same ranges.
        assert np.array_equal(np.isfinite(out), np.isfinite(ref)), (world.name, tag)
        both = np.isfinite(ref)
        assert np.abs(out[both] - ref[both]).max(initial=0.0) < 1e-9, (world.name, tag)
        cands[tag] = (cand, win, offsets)
    runs = {
        "kernel": lambda: cast_ranges_batch(seg, circ, poses, *layout, bc, bs, q.range_max_m, ref),
        "limit": lambda: limit_kernel(*cands["limit"], bc, bs, q.range_max_m, out),
        "padded": lambda: limit_kernel(*cands["padded"], bc, bs, q.range_max_m, out),
    }
    # The grid Lidar casts with: the world's lidar grid, for more than CULL_MIN_ITEMS obstacles.
    if lidar_grid_cells(world.lidar_grid) > 1:
        grid = world.lidar_grid
        settings = lidar.settings.copy()
        none = np.empty((poses.shape[0], 0))
        runs["grid"] = lambda: scan_ranges_many(
            seg, circ, poses, settings, bc, bs, none, none, ref, grid
        )
    samples = interleaved_s(runs, rounds, sample_s)
    cand, win, _ = cands["limit"]
    return {
        "cand": cand.shape[0],
        "tests": int((win[:, 1] - win[:, 0] + 1).sum()),
        "padded_tests": int((cands["padded"][1][:, 1] - cands["padded"][1][:, 0] + 1).sum()),
        "samples": samples,
    }


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--poses", type=int, default=2000)
    ap.add_argument("--repeats", type=int, default=7, help="interleaved rounds")
    args = ap.parse_args(argv)
    q = PAPER
    lidar = Lidar(q)
    print(f"bench_lidar_limit: {q.num_beams} beams, range_max {q.range_max_m:g} m, {args.poses} poses, "
          f"medians of {args.repeats} interleaved rounds of CPU time; {os.cpu_count()} CPUs, "
          f"load {os.getloadavg()[0]:.1f}")  # fmt: skip
    head = (f"{'world':<9} {'seg':>5} {'cand/scan':>9} {'tests/scan':>10} {'padded':>6} "
            f"{'kernel us':>9} {'grid us':>8} {'limit us':>8} {'padded us':>9} {'ns/test':>7} "
            f"{'limit/kernel':>12} {'padded/kernel':>13}")  # fmt: skip
    print(head)
    print("-" * len(head))
    ok = True
    for world in (room_world(48), map_world()):
        poses = free_poses(world, args.poses)
        m = measure(world, poses, lidar, args.repeats, 0.2)
        p = poses.shape[0]
        s = m["samples"]
        # The kernel Lidar runs: over the grid where it has one (more than CULL_MIN_ITEMS).
        best = [min(ks) for ks in zip(s["kernel"], s.get("grid", s["kernel"]), strict=True)]

        def med(name: str, s: dict = s, p: int = p) -> float:  # type: ignore[type-arg]
            return statistics.median(s[name]) / p * 1e6

        frac = statistics.median(a / b for a, b in zip(s["limit"], best, strict=True))
        padded = statistics.median(a / b for a, b in zip(s["padded"], best, strict=True))
        ok &= frac >= TARGET_FRACTION
        grid_us = f"{med('grid'):8.2f}" if "grid" in s else f"{'-':>8}"
        print(f"{world.name:<9} {world.num_segments:>5} {m['cand'] / p:9.1f} {m['tests'] / p:10.0f} "
              f"{m['padded_tests'] / p:6.0f} {med('kernel'):9.2f} {grid_us} {med('limit'):8.2f} "
              f"{med('padded'):9.2f} {med('limit') * p * 1e3 / m['tests']:7.2f} {frac:12.0%} "
              f"{padded:13.0%}")  # fmt: skip
    print(f"target: the kernel at >= {TARGET_FRACTION:.0%} of the limit on both worlds "
          f"(limit / the faster of kernel and grid): {'met' if ok else 'NOT met'}")  # fmt: skip
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
