"""Ablation of the dvw-plus strategies on the TRAIN worlds (docs/beyond.md).

Runs, on the train worlds x both profiles x seeds, the paper's DVW, dvw-plus, dvw-plus
with one strategy put back to the paper's ("- X"; points where the preset is the
paper's are skipped), dvw-plus with its steering gains scheduled with the speed,
without the probe's lookahead, with the probe and gain of a late drive on every drive
(without the delay-aware lead and gain), with the ideal drive's lateral limit on every
drive (without the delay-aware lateral limit), without the outer-corner rule and without
the end-on rule of its measure, without the target's turn round an obstacle it cannot
pass, without its pass room (``room_m`` 0: a gap of twice the half width is passed,
0.12 m from each side) and without its column rule (``apart_m`` 0: an obstacle reaching
onto the track from beyond it reads as a wall across the way), the earlier preset
(eq. 12 on the fitted line), and
the paper with one strategy of dvw-plus ("+ X"), all with the paper's DVWParams (no
tuning), through the bench's process pool, 600 s episodes (a lap ends one earlier),
the bench's range noise. Prints one table per profile (means over episodes) and the
plain-loop rate of paper DVW and dvw-plus measured in this process (median of repeats).

    python benchmarks/bench_ablation.py [--seeds 2] [--jobs 2] [--worlds W ...]

``--worlds`` runs the same variants on other worlds (built-in names or world files),
e.g. the first held-out set's ``narrow_loop`` and ``office_doors``, where the
outer-corner and end-on rules act (the train worlds hardly make them act), or the
second set's ``parking_garage``, ``retail_store`` and ``hospital_ward``, where the
target's pass and turn-round rules do, or the third set's ``station_concourse`` and
``library_stacks``, where columns 0.7-0.9 m off the wall leave gaps too narrow to pass
with 0.25 m of clearance (the pass room and the column rule).
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time

from wallfollow.bench.executors import make_executor, map_episodes
from wallfollow.bench.grid import build_grid
from wallfollow.control.strategies import (
    DVW_PLUS,
    PAPER,
    ClearanceSpeed,
    FittedLine,
    FixedGainPD,
    NearestSurface,
    PaperPD,
    PassClearance,
    SpeedScheduledPD,
    Strategies,
)
from wallfollow.tune.trial import TrialSpec, run_trial_spec

TRAIN = ("scene1", "corridor", "u_turn", "pillar", "curved")
PROFILES = ("paper-sim", "paper-robot")
POINTS = ("fit", "measure", "target", "speed", "derivative", "steer", "lost_wall")


def variants() -> dict[str, Strategies]:
    out = {"paper": PAPER, "dvw-plus": DVW_PLUS}
    changed = [p for p in POINTS if getattr(DVW_PLUS, p) != getattr(PAPER, p)]
    for p in changed:
        out[f"dvw-plus - {p}"] = DVW_PLUS.replace(**{p: getattr(PAPER, p)})
    preset = DVW_PLUS.to_dict()
    steer = {k: v for k, v in preset["steer"].items() if k not in ("kind", "v_ref_mps")}
    out["dvw-plus + speed schedule"] = DVW_PLUS.replace(steer=SpeedScheduledPD(**steer))
    measure = {k: v for k, v in preset["measure"].items() if k != "kind"}
    centre = NearestSurface(**{**measure, "lookahead_m": 0.0, "lookahead_s": 0.0})
    out["dvw-plus - lookahead (probe at the axle)"] = DVW_PLUS.replace(measure=centre)
    # The probe and gain of a 0.2 s late drive (paper-robot's) on every drive: what the
    # delay-aware lead (measure.delay_lead) and gain (steer.delay_soften_per_s) buy.
    slow_probe = NearestSurface(**{**measure, "lookahead_s": 0.6, "delay_lead": 0.0})
    soft_gain = FixedGainPD(**{**steer, "k_d_per_m2": 2.0, "delay_soften_per_s": 0.0})
    out["dvw-plus - delay-aware probe and gain (0.6 s, 2/m^2 on every drive)"] = DVW_PLUS.replace(
        measure=slow_probe, steer=soft_gain
    )
    no_corner = NearestSurface(**{**measure, "edge_reach_d_wall": 0.0})
    out["dvw-plus - outer-corner rule"] = DVW_PLUS.replace(measure=no_corner)
    line_only = NearestSurface(**{**measure, "end_on_deg": 90.0})
    out["dvw-plus - end-on rule (extended line always)"] = DVW_PLUS.replace(measure=line_only)
    target = {k: v for k, v in preset["target"].items() if k != "kind"}
    no_round = PassClearance(**{**target, "round_width_m": 0.0})
    out["dvw-plus - turn round (pass rule only)"] = DVW_PLUS.replace(target=no_round)
    no_room = PassClearance(**{**target, "room_m": 0.0})
    out["dvw-plus - pass room (a gap of twice the half width is passed)"] = DVW_PLUS.replace(target=no_room)
    no_apart = PassClearance(**{**target, "apart_m": 0.0})
    out["dvw-plus - column rule (only an obstacle beyond the track is turned round)"] = DVW_PLUS.replace(
        target=no_apart
    )
    speed = {k: v for k, v in preset["speed"].items() if k != "kind"}
    ideal_lat = ClearanceSpeed(**{**speed, "lat_delay_soften_per_s": 0.0})
    out["dvw-plus - delay-aware lateral limit (1.2 m/s^2 on every drive)"] = DVW_PLUS.replace(speed=ideal_lat)
    out["earlier preset (eq. 12 on the fitted line)"] = DVW_PLUS.replace(measure=FittedLine(), steer=PaperPD())
    for p in changed:
        out[f"paper + {p}"] = PAPER.replace(**{p: getattr(DVW_PLUS, p)})
    out["paper + measure + steer"] = PAPER.replace(measure=DVW_PLUS.measure, steer=DVW_PLUS.steer)
    return out


def plain_rate(strategies: Strategies, repeats: int = 3) -> float:
    """Median control steps per second of one scene1 paper-sim episode, plain loop:
    the paper's ``DVWController`` for ``PAPER``, else ``DVWPlusController``."""
    import numpy as np

    from wallfollow.control.dvw import DVWController
    from wallfollow.control.dvw_plus import DVWPlusController
    from wallfollow.runs.profiles import get_profile
    from wallfollow.sim import Lidar, Simulation
    from wallfollow.sim.world_loader import load_world

    prof = get_profile("paper-sim")
    rates = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        world = load_world("scene1")
        side = world.side or "right"
        params = prof.dvw_params(side)
        ctrl = DVWController(params) if strategies.is_paper else DVWPlusController(params, strategies, dt_s=prof.dt_s)
        sim = Simulation(
            world, prof.robot, Lidar(prof.lidar), ctrl, dt_s=prof.dt_s, scan_period_s=prof.scan_period_s,
            rng=np.random.default_rng(0), start=world.start, side=side, d_wall_m=params.d_wall_m,
        )  # fmt: skip
        trace = sim.run(60.0)
        rates.append(len(trace.t_s) / (time.perf_counter() - t0))
    return statistics.median(rates)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=2)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--json", default=None, help="also write the table rows here")
    ap.add_argument("--worlds", nargs="+", default=list(TRAIN), help="default: the train worlds")
    args = ap.parse_args(argv)
    grid = build_grid(args.worlds, ["dvw"], PROFILES, list(range(args.seeds)), duration_s=600.0)
    specs = []
    names = []
    for name, strat in variants().items():
        js = json.dumps(strat.to_dict(), sort_keys=True)
        for g in grid:
            specs.append(TrialSpec(index=len(specs), world=g.world, controller="dvw", profile=g.profile,
                                   seed=g.seed, duration_s=g.duration_s, strategies_json=js))
            names.append(name)
    run_trial_spec(TrialSpec(**{**specs[0].__dict__, "duration_s": 0.1}))  # compile numba before forking
    t0 = time.perf_counter()
    with make_executor(jobs=args.jobs) as ex:
        records = sorted(map_episodes(specs, ex, runner=run_trial_spec), key=lambda r: r.spec.index)
    wall = time.perf_counter() - t0
    rows = []
    for prof in PROFILES:
        which = "train worlds" if list(args.worlds) == list(TRAIN) else "worlds"
        print(f"\n{prof}: {which} {' '.join(args.worlds)}, {args.seeds} seeds, paper gains")
        print("| variant | mean speed (m/s) | mean true wall error (m) | min clearance (m) | collisions | laps |")
        print("| --- | --- | --- | --- | --- | --- |")
        for name in variants():
            recs = [r for r, n in zip(records, names, strict=True) if n == name and r.spec.profile == prof]
            bad = [r for r in recs if not r.ok]
            if bad:
                print(f"| {name} | failed: {bad[0].error} | | | |")
                continue
            sp = statistics.fmean(r.metrics["mean_speed_mps"] for r in recs)
            er = statistics.fmean(r.metrics["mean_abs_wall_error_m"] for r in recs)
            co = sum(int(r.metrics["collisions"]) for r in recs)
            la = sum(bool(r.metrics["lap_completed"]) for r in recs)
            cl = min(r.metrics["min_clearance_m"] for r in recs)
            rows.append({"profile": prof, "variant": name, "speed": sp, "error": er, "clearance": cl,
                         "collisions": co, "laps": la, "n": len(recs)})  # fmt: skip
            print(f"| {name} | {sp:.3f} | {er:.3f} | {cl:.3f} | {co} | {la}/{len(recs)} |")
    steps = sum(r.steps for r in records)
    print(f"\n{len(records)} episodes, {steps} steps in {wall:.1f} s wall ({steps / wall:,.0f} steps/s on {args.jobs} jobs)")
    rp = plain_rate(PAPER)
    rq = plain_rate(DVW_PLUS)
    print(f"plain loop, scene1 paper-sim, 60 s, median of 3: paper DVW {rp:,.0f} steps/s, dvw-plus {rq:,.0f} steps/s (ratio {rq / rp:.2f})")
    if args.json:
        with open(args.json, "w", encoding="utf-8") as fh:
            json.dump(rows, fh, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
