"""Wall time of the default ``wallfollow bench`` grid of 002d1af, in this checkout and in 002d1af.

Run: ``.venv/bin/python benchmarks/bench_bench.py [--ref 002d1af] [--repeats 3] [--jobs J]``

The grid is pinned on the command line, so that both trees run the same episodes
whatever their defaults: 002d1af's default grid, i.e. its nine built-in worlds, its six
controllers, the ``paper-sim`` profile, seeds 0..4 and 400 s episodes (270 episodes).
``bench_vs_ref.py`` does the timing: the reference commit in a temporary ``git
worktree``, one untimed run of each tree to fill the numba caches, then alternating
timed runs; medians, and the ratio reference / current (above 1: this checkout is
faster).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

import bench_vs_ref  # noqa: E402

#: ``wallfollow bench``'s defaults at 002d1af (``bench/cli.py``, ``list_worlds``,
#: ``controller_names``).
WORLDS = (
    "corridor",
    "curved",
    "doorway",
    "map_example",
    "office",
    "pillar",
    "scene1",
    "scene2",
    "u_turn",
)
CONTROLLERS = ("dvw", "dvw-plus", "two-beam-pd", "switching", "fsm", "fuzzy")
PROFILES = ("paper-sim",)
SEEDS = 5
DURATION_S = 400.0


def grid_args(jobs: int | None) -> list[str]:
    """The ``wallfollow bench`` arguments of the pinned grid."""
    args = ["bench", "--worlds", *WORLDS, "--controllers", *CONTROLLERS, "--profiles", *PROFILES,
            "--seeds", str(SEEDS), "--duration-s", f"{DURATION_S:g}"]  # fmt: skip
    return args + (["--jobs", str(jobs)] if jobs is not None else [])


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--ref", default="002d1af", help="reference commit (default: 002d1af)")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument(
        "--jobs", type=int, default=None, help="worker processes (default: bench's, all cores)"
    )
    ns = ap.parse_args(argv)
    return bench_vs_ref.main(
        ["--ref", ns.ref, "--repeats", str(ns.repeats), "--", *grid_args(ns.jobs)]
    )


if __name__ == "__main__":
    sys.exit(main())
