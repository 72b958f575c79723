"""Soak benchmark: two hours of simulated DVW in scene 2 with range noise and dropouts,
streamed to CSV, and what streaming costs.

1. The soak itself (``wallfollow.bench.soak.run_soak``, ``paper-robot`` profile plus
   ``default_soak_faults()``), with ``tracemalloc`` sampling after every chunk: prints
   collisions, unexpected NaN, the smallest clearance, the modes, the memory rise per
   chunk once settled, and the simulated steps per wall second (tracemalloc slows Python
   down, so that rate is a lower bound).
2. Streaming vs in memory on a shorter run (``--compare-s``), ``--repeats`` times each,
   interleaved, without tracemalloc: the median wall time of ``run(episode,
   sink=TraceSink)`` against ``run(episode)`` + ``Trace.write_csv`` (the Python loop
   both times) in this process, and the ratio; then the peak traced memory of each once.

Usage: ``python benchmarks/bench_soak.py [--duration-s 7200] [--compare-s 1800] [--repeats 3]``
"""

from __future__ import annotations

import argparse
import statistics
import sys
import tempfile
import time
import tracemalloc
from pathlib import Path

from wallfollow.bench.soak import default_soak_faults, run_soak
from wallfollow.runs.episode import run
from wallfollow.runs.spec import Episode, resolve_episode
from wallfollow.sim.tracesink import TraceSink


def _episode(duration_s: float) -> Episode:
    return resolve_episode("scene2", "dvw", "paper-robot", seed=0, duration_s=duration_s,
                           faults=default_soak_faults(), stop_at_lap=False, stop_on_collision=False)  # fmt: skip


def _streamed(path: Path, duration_s: float) -> float:
    t0 = time.perf_counter()
    with TraceSink(path, overwrite=True) as sink:
        run(_episode(duration_s), sink=sink)
    return time.perf_counter() - t0


def _in_memory(path: Path, duration_s: float) -> float:
    t0 = time.perf_counter()
    run(_episode(duration_s), engine="loop").trace.write_csv(path, overwrite=True)
    return time.perf_counter() - t0


def _peak(fn, *args) -> int:
    tracemalloc.start()
    try:
        fn(*args)
        return tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--duration-s", type=float, default=7200.0, help="soak length, simulated seconds (default 7200)")
    ap.add_argument("--compare-s", type=float, default=1800.0, help="length of the streaming comparison runs (default 1800)")
    ap.add_argument("--repeats", type=int, default=3, help="repeats of each comparison run (default 3)")
    args = ap.parse_args(argv)
    with tempfile.TemporaryDirectory() as tmp:
        d = Path(tmp)
        r = run_soak(d / "soak.csv", duration_s=args.duration_s, trace_memory=True, seed=0)
        s = r.summary
        print(f"soak: scene2, paper-robot + {', '.join(map(repr, default_soak_faults()))}, seed 0")
        print(f"  simulated {r.simulated_s:.0f} s ({s['rows']} steps) in {r.wall_s:.1f} s wall with tracemalloc "
              f"({s['rows'] / r.wall_s:,.0f} steps/s, a lower bound)")
        print(f"  collisions {len(r.collisions)} {list(r.collisions)}; unexpected NaN {s['unexpected_nan']}; "
              f"min clearance {s['min_clearance_m']:.3f} m; mean |true wall error| {s['mean_abs_true_wall_error_m']:.3f} m")
        print(f"  modes {s['mode_steps']}")
        samples = r.memory_samples_bytes
        print(f"  traced memory after each of {len(samples)} chunks: {samples[0] / 1e6:.2f} .. {max(samples) / 1e6:.2f} MB; "
              f"rise once settled {r.memory_growth_bytes:,.0f} B per chunk (one chunk of columns: {r.chunk_bytes:,} B)")
        print(f"  CSV {(d / 'soak.csv').stat().st_size / 1e6:.1f} MB")

        streamed: list[float] = []
        held: list[float] = []
        for _ in range(args.repeats):
            streamed.append(_streamed(d / "a.csv", args.compare_s))
            held.append(_in_memory(d / "b.csv", args.compare_s))
        same = (d / "a.csv").read_bytes() == (d / "b.csv").read_bytes()
        ms, mh = statistics.median(streamed), statistics.median(held)
        print(f"streaming vs in memory, {args.compare_s:g} s simulated, {args.repeats} repeats, medians:")
        print(f"  in memory + write_csv (reference): {mh:.2f} s; streamed TraceSink: {ms:.2f} s; ratio {ms / mh:.2f}; "
              f"identical CSV: {same}")
        ph = _peak(_in_memory, d / "b.csv", args.compare_s)
        ps = _peak(_streamed, d / "a.csv", args.compare_s)
        print(f"  peak traced memory: in memory {ph / 1e6:.2f} MB, streamed {ps / 1e6:.2f} MB (ratio {ps / ph:.2f})")
        return 0 if not r.collisions and s["unexpected_nan"] == 0 and same else 1


if __name__ == "__main__":
    sys.exit(main())
