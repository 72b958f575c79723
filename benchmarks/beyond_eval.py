"""The held-out evaluation of docs/beyond.md: every controller on the TEST worlds.

Rows: the paper's DVW, DVW with the parameters ``wallfollow tune`` found on the train
worlds (per profile), dvw-plus with the paper's gains, dvw-plus with its tuned
parameters, and the four baselines; on the test worlds x both profiles x seeds, with
the bench's range noise, through the bench's process pool. Prints the pooled table,
the per-world table and the issue's bar, and writes every episode's metrics as JSON.

    python benchmarks/beyond_eval.py --tuned docs/tuned [--seeds 3] [--jobs 2] [--json out.json]

``--tuned DIR`` reads ``DIR/<controller>-<profile>.yaml`` (``docs/tuned``) or
``DIR/tune-<controller>-<profile>/best_params.yaml`` (``wallfollow tune --out`` folders).
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from pathlib import Path
from typing import Any

from wallfollow.bench.engine import run_spec
from wallfollow.bench.executors import make_executor, map_episodes
from wallfollow.bench.grid import EpisodeSpec
from wallfollow.runs.spec import read_params_file
from wallfollow.tune.trial import TrialSpec, episode_score, run_trial_spec

TEST = ("scene2", "doorway", "office", "map_example")
PROFILES = ("paper-sim", "paper-robot")
BASELINES = ("two-beam-pd", "switching", "fsm", "fuzzy")
V_MAX = {"paper-sim": 1.0, "paper-robot": 0.6}


def _run(spec: Any) -> Any:
    return run_trial_spec(spec) if isinstance(spec, TrialSpec) else run_spec(spec)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--tuned", required=True, type=Path)
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--duration-s", type=float, default=600.0)
    ap.add_argument("--json", default=None)
    args = ap.parse_args(argv)
    rows: list[tuple[str, str, dict[str, Any] | None]] = [
        ("dvw (paper)", "dvw", None), ("dvw tuned", "dvw", {}), ("dvw-plus", "dvw-plus", None),
        ("dvw-plus tuned", "dvw-plus", {}), *((b, b, None) for b in BASELINES),
    ]  # fmt: skip
    specs: list[Any] = []
    label: list[str] = []
    for world in TEST:
        for name, ctrl, tuned in rows:
            for prof in PROFILES:
                items: tuple[tuple[str, Any], ...] = ()
                if tuned is not None:
                    path = args.tuned / f"{ctrl}-{prof}.yaml"  # docs/tuned layout
                    if not path.exists():
                        path = args.tuned / f"tune-{ctrl}-{prof}" / "best_params.yaml"  # tune --out layout
                    items = tuple(sorted(read_params_file(path).items()))
                for seed in range(args.seeds):
                    base = dict(index=len(specs), world=world, controller=ctrl, profile=prof, seed=seed,
                                duration_s=args.duration_s)  # fmt: skip
                    if ctrl in ("dvw", "dvw-plus"):
                        specs.append(TrialSpec(**base, params_items=items))
                    else:
                        specs.append(EpisodeSpec(**base))
                    label.append(name)
    _run(TrialSpec(index=0, world="pillar", controller="dvw", profile="paper-sim", seed=0, duration_s=0.1))
    t0 = time.perf_counter()
    with make_executor(jobs=args.jobs) as ex:
        recs = sorted(map_episodes(specs, ex, runner=_run), key=lambda r: r.spec.index)
    wall = time.perf_counter() - t0
    failed = [r for r in recs if not r.ok]
    for r in failed:
        print(f"FAILED {r.spec.label}: {r.error}", file=sys.stderr)
    out: list[dict[str, Any]] = []
    for r, name in zip(recs, label, strict=True):
        if r.ok:
            m = r.metrics
            out.append({"row": name, "world": r.spec.world, "profile": r.spec.profile, "seed": r.spec.seed,
                        **{k: m[k] for k in ("mean_speed_mps", "mean_abs_wall_error_m", "mean_abs_virtual_error_m",
                                             "collisions", "lap_completed", "lap_time_s", "min_clearance_m")}})  # fmt: skip

    def pool(name: str, prof: str, world: str | None = None) -> dict[str, float]:
        es = [e for e in out if e["row"] == name and e["profile"] == prof and (world is None or e["world"] == world)]
        sc = [episode_score(e, V_MAX[prof], 0.8)[0] for e in es]
        return {
            "n": len(es),
            "coll_eps": sum(e["collisions"] > 0 for e in es),
            "laps": sum(bool(e["lap_completed"]) for e in es) / max(len(es), 1),
            "speed": statistics.fmean(e["mean_speed_mps"] for e in es),
            "err": statistics.fmean(e["mean_abs_wall_error_m"] for e in es),
            "verr": statistics.fmean(v) if (v := [e["mean_abs_virtual_error_m"] for e in es
                                                   if e["mean_abs_virtual_error_m"] is not None]) else float("nan"),
            "clear": min(e["min_clearance_m"] for e in es),
            "score": statistics.fmean(sc),
        }

    names = [n for n, _, _ in rows]
    for prof in PROFILES:
        print(f"\n### {prof}: test worlds {', '.join(TEST)}; {args.seeds} seeds each\n")
        print("| controller | episodes | episodes with a collision | laps | mean speed (m/s) | mean true wall error (m) | mean virtual error (m) | min clearance (m) | objective |")
        print("| --- | --- | --- | --- | --- | --- | --- | --- | --- |")
        for n in names:
            p = pool(n, prof)
            print(f"| {n} | {p['n']} | {p['coll_eps']} | {p['laps']:.0%} | {p['speed']:.3f} | {p['err']:.3f} | {p['verr']:.3f} | {p['clear']:.3f} | {p['score']:+.3f} |")
        paper = pool("dvw (paper)", prof)
        plus = pool("dvw-plus", prof)
        best_b = max(BASELINES, key=lambda b: pool(b, prof)["score"])
        print(f"\nbest baseline by the objective: {best_b}")
        print(f"bar (dvw-plus vs paper dvw): collisions {plus['coll_eps']} episodes (target 0); laps {plus['laps']:.0%} vs "
              f"{paper['laps']:.0%}; error ratio {plus['err'] / paper['err']:.3f} (target <= 0.8); speed {plus['speed']:.3f} vs {paper['speed']:.3f}")
        print(f"\nper world ({prof}): speed m/s / true error m / collision episodes / laps")
        print("| controller | " + " | ".join(TEST) + " |")
        print("| --- |" + " --- |" * len(TEST))
        for n in names:
            cells = []
            for w in TEST:
                p = pool(n, prof, w)
                cells.append(f"{p['speed']:.2f} / {p['err']:.3f} / {p['coll_eps']} / {p['laps']:.0%}")
            print(f"| {n} | " + " | ".join(cells) + " |")
    steps = sum(r.steps for r in recs)
    print(f"\n{len(recs)} episodes ({len(failed)} failed), {steps} steps, {wall:.0f} s wall on {args.jobs} jobs")
    if args.json:
        Path(args.json).write_text(json.dumps(out, indent=1), encoding="utf-8")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
