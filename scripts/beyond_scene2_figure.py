"""The scene-2 diagnosis figure of docs/beyond.md: why dvw-plus missed two laps.

Re-runs the failing held-out episodes exactly as ``benchmarks/beyond_eval.py`` ran
them (scene 2, the bench's range noise, 600 s) with the strategies as they were then
(``blocked_turn_w_radps = 0``, ``approach_v_mps = 0``: the code before the fix, bit for
bit) and as they are now, prints what each did, and draws docs/img/beyond-scene2.png.

    python scripts/beyond_scene2_figure.py
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from wallfollow.bench.engine import resolve_spec
from wallfollow.control import strategies as st
from wallfollow.runs.episode import run
from wallfollow.runs.spec import read_params_file
from wallfollow.sim import load_world
from wallfollow.tune.trial import TrialSpec

ROOT = Path(__file__).resolve().parents[1]
BEFORE = st.DVW_PLUS.replace(
    speed=st.ClearanceSpeed(blocked_turn_w_radps=0.0), lost_wall=st.ArcRecovery(approach_v_mps=0.0)
)
AFTER = st.DVW_PLUS


def episode(profile: str, seed: int, strategies: st.Strategies, params: dict) -> tuple:
    spec = TrialSpec(index=0, world="scene2", controller="dvw-plus", profile=profile, seed=seed, duration_s=600.0)
    result = run(resolve_spec(spec, params=params, strategies=strategies))
    trace, metrics = result.trace, result.metrics
    modes = {trace.mode_names[k]: int(c) for k, c in zip(*np.unique(trace.mode, return_counts=True), strict=True)}
    print(f"{profile} seed {seed} {'before' if strategies is BEFORE else 'after '}: lap {metrics['lap_completed']}, "
          f"{metrics['mean_speed_mps']:.3f} m/s, true error {metrics['mean_abs_wall_error_m']:.3f} m, "
          f"collisions {metrics['collisions']}, steps per mode {modes}")  # fmt: skip
    return trace, metrics


def draw_world(ax, world) -> None:  # type: ignore[no-untyped-def]
    for x0, y0, x1, y1 in world.segments:
        ax.plot([x0, x1], [y0, y1], color="k", lw=1.2)
    for cx, cy, r in world.circles:
        ax.add_patch(plt.Circle((cx, cy), r, color="k", fill=False, lw=1.2))
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")


def main() -> None:
    world = load_world("scene2")
    tuned = read_params_file(ROOT / "docs" / "tuned" / "dvw-plus-paper-robot.yaml")
    a_before, _ = episode("paper-sim", 0, BEFORE, {})
    a_after, _ = episode("paper-sim", 0, AFTER, {})
    b_before, _ = episode("paper-robot", 2, BEFORE, tuned)
    b_after, _ = episode("paper-robot", 2, AFTER, tuned)

    fig, axes = plt.subplots(2, 2, figsize=(12, 9))
    ax = axes[0, 0]
    draw_world(ax, world)
    ax.plot(a_after.x_m, a_after.y_m, color="tab:green", lw=1, label=f"after the fix: lap in {a_after.lap_time_s:.0f} s")
    t_stuck = float(a_before.t_s[np.flatnonzero(a_before.v_cmd_mps > 0.05)[-1]])
    ax.plot(a_before.x_m, a_before.y_m, color="tab:red", lw=1.5, label=f"before: stopped for good at {t_stuck:.0f} s")
    ax.plot(a_before.x_m[-1], a_before.y_m[-1], "rx", ms=12, mew=2)
    ax.set_title("(a) paper-sim, preset dvw-plus, seed 0: the pillar at the left wall")
    ax.legend(loc="upper right", fontsize=8)

    ax = axes[0, 1]
    sel = (a_before.t_s > 55.0) & (a_before.t_s < 90.0)
    t = a_before.t_s[sel]
    stop = np.array([a_before.mode_names[m] == "stop-turn" for m in a_before.mode[sel]])
    ax.fill_between(t, 0, 1.05, where=stop, color="tab:red", alpha=0.12, step="post", label="stop-turn (v = 0)")
    ax.plot(t, a_before.v_cmd_mps[sel], label="v command (m/s)")
    ax.plot(t, np.abs(a_before.w_cmd_radps[sel]), label="|w| command (rad/s)")
    ax.plot(t, np.minimum(a_before.d_front_m[sel], 1.05), label="corridor clearance free (m, cut at 1)")
    ax.axhline(0.3, color="k", ls=":", lw=0.8)
    ax.text(t[0] + 0.3, 0.32, "r_safe", fontsize=8)
    ax.set_ylim(0, 1.05)
    ax.set_xlabel("t (s)")
    ax.set_title("(b) before: blocked (free < r_safe) with |w| < 0.05 rad/s")
    ax.legend(loc="upper right", fontsize=8)

    ax = axes[1, 0]
    draw_world(ax, world)
    ax.plot(b_after.x_m, b_after.y_m, color="tab:green", lw=1, label=f"after the fix: lap in {b_after.lap_time_s:.0f} s")
    not_turning = np.flatnonzero(b_before.mode != b_before.mode_names.index("turn-in-place"))
    t_turn = float(b_before.t_s[not_turning[-1] + 1])
    ax.plot(b_before.x_m, b_before.y_m, color="tab:red", lw=1.5, label=f"before: turning in place from {t_turn:.0f} s on")
    ax.plot(b_before.x_m[-1], b_before.y_m[-1], "rx", ms=12, mew=2)
    ax.set_title("(c) paper-robot, tuned dvw-plus (fit range 1.52 m), seed 2")
    ax.legend(loc="upper right", fontsize=8)

    ax = axes[1, 1]
    fit_range = float(tuned["fit_range_m"])
    body_m = float(resolve_spec(TrialSpec(index=0, world="scene2", controller="dvw-plus", profile="paper-robot",
                                          seed=0, duration_s=1.0)).profile.robot.body_radius_m)  # fmt: skip
    for tr, name, colour in ((b_before, "before", "tab:red"), (b_after, "after", "tab:green")):
        # Centre distance to the nearest surface in any direction = rim clearance + body radius.
        ax.plot(tr.t_s, tr.clearance_m + body_m, color=colour, lw=1, label=f"{name}: nearest surface (m)")
    ax.axhline(fit_range, color="k", ls="--", lw=0.8)
    ax.text(2, fit_range + 0.03, "fit range: no wall point beyond this", fontsize=8)
    ax.set_xlim(0, 300)
    ax.set_xlabel("t (s)")
    ax.set_title("(d) before: lost beyond the fit range, turning on the spot cannot help")
    ax.legend(loc="upper left", fontsize=8)
    fig.tight_layout()
    out = ROOT / "docs" / "img" / "beyond-scene2.png"
    fig.savefig(out, dpi=90)
    print("wrote", out)


if __name__ == "__main__":
    main()
