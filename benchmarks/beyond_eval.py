"""The held-out evaluation of docs/beyond.md: every controller on worlds no one tuned on.

Rows: the paper's DVW, DVW with the parameters ``wallfollow tune`` found on the train
worlds (per profile), dvw-plus with the paper's gains, dvw-plus with its tuned
parameters, and the four baselines; on the held-out worlds x both profiles x seeds,
with the bench's range noise, through the bench's process pool. Prints, per profile,
the table pooled over every held-out world, one table per held-out set, the per-world
table and the bar dvw-plus has to clear, and writes every episode's metrics as JSON.

    python benchmarks/beyond_eval.py --tuned docs/tuned [--heldout benchmarks/heldout ...] \
        [--seeds 3] [--jobs 2] [--json out.json]

Two held-out sets: ``test``, the test worlds of docs/beyond.md's split, and ``frozen``,
every ``*.yaml`` world in ``--heldout DIR`` (benchmarks/heldout, frozen before dvw-plus
was redesigned); ``--heldout ''`` leaves the second set out.
``--heldout DIR`` may be given more than once (``--heldout benchmarks/heldout --heldout
benchmarks/heldout2``): each folder is then its own set, ``frozen:NAME`` after the
folder's name, with its own table, and the pooled table and the bar cover every set.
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
#: What dvw-plus has to clear on the pooled held-out worlds (issue 12): the largest
#: mean abs true wall error, the smallest mean speed and the smallest clearance.
BAR = {"paper-sim": (0.05, 0.90, 0.25), "paper-robot": (0.08, 0.55, 0.0)}


def _median(values: list[float]) -> float:
    return statistics.median(values) if values else float("nan")


def _run(spec: Any) -> Any:
    return run_trial_spec(spec) if isinstance(spec, TrialSpec) else run_spec(spec)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--tuned", required=True, type=Path)
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--duration-s", type=float, default=600.0)
    ap.add_argument("--heldout", action="append", default=None, metavar="DIR")
    ap.add_argument("--json", default=None)
    args = ap.parse_args(argv)
    sets: dict[str, tuple[str, ...]] = {"test": TEST}
    dirs = args.heldout if args.heldout is not None else ["benchmarks/heldout"]
    if "" in dirs and len(dirs) > 1:
        ap.error("--heldout '' leaves the frozen sets out; it cannot be given with a folder")
    dirs = [d for d in dirs if d]
    if len({Path(d).resolve() for d in dirs}) < len(dirs):
        ap.error(f"--heldout: a folder is given twice: {' '.join(dirs)}")
    # one folder keeps the set's plain name; several are told apart by their folder names
    keys = ["frozen"] if len(dirs) == 1 else [f"frozen:{Path(d).name}" for d in dirs]
    if len(set(keys)) < len(keys):
        keys = [f"frozen:{d}" for d in dirs]
    for key, d in zip(keys, dirs, strict=True):
        frozen = tuple(str(p) for p in sorted(Path(d).glob("*.yaml")))
        if not frozen:
            ap.error(f"--heldout {d}: no *.yaml world in it")
        sets[key] = frozen
    worlds = tuple(w for ws in sets.values() for w in ws)
    rows: list[tuple[str, str, dict[str, Any] | None]] = [
        ("dvw (paper)", "dvw", None), ("dvw tuned", "dvw", {}), ("dvw-plus", "dvw-plus", None),
        ("dvw-plus tuned", "dvw-plus", {}), *((b, b, None) for b in BASELINES),
    ]  # fmt: skip
    specs: list[Any] = []
    label: list[str] = []
    for world in worlds:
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
                        **{k: m.get(k) for k in ("mean_speed_mps", "mean_abs_wall_error_m", "median_abs_wall_error_m",
                                                 "mean_abs_virtual_error_m", "collisions", "lap_completed", "lap_time_s",
                                                 "min_clearance_m", "max_abs_yaw_rate_radps", "end_reason")}})  # fmt: skip

    def pool(name: str, prof: str, in_worlds: tuple[str, ...]) -> dict[str, float]:
        es = [e for e in out if e["row"] == name and e["profile"] == prof and e["world"] in in_worlds]
        sc = [episode_score(e, V_MAX[prof], 0.8)[0] for e in es]
        return {
            "n": len(es),
            "coll_eps": sum(e["collisions"] > 0 for e in es),
            "stuck": sum(e["end_reason"] == "stuck" for e in es),
            "laps": sum(bool(e["lap_completed"]) for e in es) / max(len(es), 1),
            "speed": statistics.fmean(e["mean_speed_mps"] for e in es),
            "err": statistics.fmean(e["mean_abs_wall_error_m"] for e in es),
            "median": _median([e["median_abs_wall_error_m"] for e in es if e["median_abs_wall_error_m"] is not None]),
            "clear": min(e["min_clearance_m"] for e in es),
            "max_w": max(e["max_abs_yaw_rate_radps"] for e in es),
            "score": statistics.fmean(sc),
        }

    def table(prof: str, title: str, in_worlds: tuple[str, ...]) -> None:
        print(f"\n#### {prof}: {title}; {args.seeds} seeds each\n")
        print("| controller | episodes | episodes with a collision | stuck | laps | mean speed (m/s) | mean true wall error (m) "
              "| median true wall error (m) | min clearance (m) | max abs w (rad/s) | objective |")
        print("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |")
        for n in names:
            p = pool(n, prof, in_worlds)
            print(f"| {n} | {p['n']} | {p['coll_eps']} | {p['stuck']} | {p['laps']:.0%} | {p['speed']:.3f} | {p['err']:.3f} "
                  f"| {p['median']:.3f} | {p['clear']:.3f} | {p['max_w']:.2f} | {p['score']:+.3f} |")

    names = [n for n, _, _ in rows]
    for prof in PROFILES:
        table(prof, "every held-out world (" + " + ".join(f"{len(ws)} {k}" for k, ws in sets.items()) + ")", worlds)
        for key, ws in sets.items() if len(sets) > 1 else ():
            table(prof, f"held-out set `{key}`", ws)
        plus = pool("dvw-plus", prof, worlds)
        errs = {b: pool(b, prof, worlds)["err"] for b in BASELINES}
        best_b = min(errs, key=errs.__getitem__)
        max_err, min_speed, min_clear = BAR[prof]
        checks = {
            "no collision": plus["coll_eps"] == 0,
            "every lap": plus["laps"] == 1.0,
            "never stuck": plus["stuck"] == 0,
            f"error <= {max_err} m": plus["err"] <= max_err,
            f"error <= best baseline's ({best_b}, {errs[best_b]:.3f} m)": plus["err"] <= errs[best_b],
            f"speed >= {min_speed} m/s": plus["speed"] >= min_speed,
            f"clearance >= {min_clear} m": plus["clear"] >= min_clear,
        }
        print(f"\nbar for dvw-plus on {prof} (pooled): error {plus['err']:.3f} m, speed {plus['speed']:.3f} m/s, "
              f"clearance {plus['clear']:.3f} m")
        for what, ok in checks.items():
            print(f"- {'PASS' if ok else 'FAIL'} {what}")
        print(f"\nper world ({prof}): speed m/s / true error m / collision episodes / laps")
        print("| controller | " + " | ".join(Path(w).stem for w in worlds) + " |")
        print("| --- |" + " --- |" * len(worlds))
        for n in names:
            cells = []
            for w in worlds:
                p = pool(n, prof, (w,))
                cells.append(f"{p['speed']:.2f} / {p['err']:.3f} / {p['coll_eps']} / {p['laps']:.0%}")
            print(f"| {n} | " + " | ".join(cells) + " |")
    steps = sum(r.steps for r in recs)
    print(f"\n{len(recs)} episodes ({len(failed)} failed), {steps} steps, {wall:.0f} s wall on {args.jobs} jobs")
    if args.json:
        Path(args.json).write_text(json.dumps(out, indent=1), encoding="utf-8")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
