"""Draw the strategy figures of docs/controller.md into docs/img/strategy-*.png.

    python scripts/strategy_figures.py
"""

from __future__ import annotations

import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from wallfollow import DVWController, DVWParams, LaserScan
from wallfollow.control import strategies as st
from wallfollow.control.dvw_plus import DVWPlusController
from wallfollow.runs.episode import run
from wallfollow.runs.spec import resolve_episode

IMG = Path(__file__).resolve().parents[1] / "docs" / "img"


def wall_scan(d: float, tilt: float, stamp: float, box_m: float | None = None) -> LaserScan:
    ang = np.deg2rad(np.arange(-180.0, 180.0))
    nx, ny = math.sin(tilt), -math.cos(tilt)
    with np.errstate(divide="ignore", invalid="ignore"):
        proj = np.cos(ang) * nx + np.sin(ang) * ny
        r = np.where(proj > 1e-9, d / proj, np.inf)
    if box_m is not None:  # a wall across the way, box_m ahead
        with np.errstate(divide="ignore", invalid="ignore"):
            rb = np.where(np.cos(ang) > 1e-9, box_m / np.cos(ang), np.inf)
        r = np.minimum(r, rb)
    r = np.where(r <= 5.0, r, np.inf)
    return LaserScan(float(ang[0]), float(np.deg2rad(1.0)), r, 0.05, 5.0, stamp_s=stamp)


def fig_fit() -> None:
    xs = [0.0, 0.3, 0.6, 1.0, 1.5, 2.0, 2.6, 0.8]
    ys = [-0.8] * 7 + [-0.3]
    fig, ax = plt.subplots(figsize=(5, 2.8), dpi=80)
    ax.plot(xs[:-1], ys[:-1], "ko", ms=4, label="wall points")
    ax.plot(xs[-1:], ys[-1:], "rx", ms=7, label="stray point (obstacle edge)")
    grid = np.linspace(-0.2, 2.8, 10)
    for fit, name, style in (
        (st.LeastSquaresFit().fit(xs, ys, -1.0), "OLS (paper)", "C0-"),
        (st.TotalLeastSquaresFit(huber_delta_m=0.0).fit(xs, ys, -1.0), "TLS", "C1--"),
        (st.TotalLeastSquaresFit().fit(xs, ys, -1.0), "TLS + Huber", "C2-"),
    ):
        ax.plot(grid, fit.slope * grid + fit.intercept_m, style, label=f"{name}: d={fit.distance_m:.3f} m")
    ax.set_xlabel("x ahead (m)")
    ax.set_ylabel("y (m)")
    ax.legend(fontsize=7, loc="upper left")
    ax.set_title("fit strategies, one stray point", fontsize=9)
    fig.tight_layout()
    fig.savefig(IMG / "strategy-fit.png")
    plt.close(fig)


def fig_speed() -> None:
    dist = np.linspace(0.3, 5.0, 60)
    paper, clear = [], []
    for b in dist:
        paper.append(DVWController(DVWParams()).compute_command(wall_scan(0.8, 0.0, 0.0, b)).v_mps)
        c = DVWPlusController(DVWParams(), st.PAPER.replace(speed=st.ClearanceSpeed(accel_mps2=100.0)), dt_s=0.1)
        clear.append(c.compute_command(wall_scan(0.8, 0.0, 0.0, b)).v_mps)
    fig, ax = plt.subplots(figsize=(5, 2.8), dpi=80)
    ax.plot(dist, paper, label="paper eq. (8) on d_o (eq. 3)")
    ax.plot(dist, clear, label="ClearanceSpeed (corridor, TTC, stopping distance)")
    ax.axhline(0.803, color="grey", ls=":", lw=1)
    ax.text(0.35, 0.82, "paper's straight-wall ceiling 0.803", fontsize=7, color="grey")
    ax.set_xlabel("wall across the way, distance ahead (m); followed wall at 0.8 m")
    ax.set_ylabel("v (m/s), v_max = 1")
    ax.legend(fontsize=7, loc="lower right")
    fig.tight_layout()
    fig.savefig(IMG / "strategy-speed.png")
    plt.close(fig)


def fig_derivative() -> None:
    def run(strategies: st.Strategies | None, period: float, n: int) -> tuple[list[float], list[float]]:
        ctrl = DVWController(DVWParams()) if strategies is None else DVWPlusController(DVWParams(), strategies, dt_s=0.1)
        rep = round(period / 0.1)
        t, w = [], []
        for k in range(n):
            tk = k * period
            scan = wall_scan(0.6 + 0.2 * tk, 0.1 * tk, round(tk, 9))
            for j in range(rep):
                t.append(tk + 0.1 * j)
                w.append(ctrl.compute_command(scan).w_radps)
        return t, w

    rate = st.PAPER.replace(derivative=st.FilteredRate(tau_s=0.0))
    fig, ax = plt.subplots(figsize=(5, 2.8), dpi=80)
    for strat, name, c in ((None, "paper (change per step)", "C0"), (rate, "FilteredRate (per second)", "C1")):
        t, w = run(strat, 0.1, 16)
        ax.plot(t, w, color=c, lw=1.5, label=f"{name}, 10 Hz scans")
        t, w = run(strat, 0.2, 8)
        ax.step(t, w, where="post", color=c, ls="--", lw=1, label=f"{name}, 5 Hz scans")
    ax.set_xlabel("t (s): wall drifting away at 0.2 m/s, turning 0.1 rad/s")
    ax.set_ylabel("w (rad/s)")
    ax.legend(fontsize=6)
    fig.tight_layout()
    fig.savefig(IMG / "strategy-derivative.png")
    plt.close(fig)


def composed_trace(world_name: str, strategies: st.Strategies, *, duration_s: float):  # type: ignore[no-untyped-def]
    """A dvw-plus episode with ``strategies``: paper-sim, seed 0, the world's start and side."""
    return run(resolve_episode(world_name, "dvw-plus", "paper-sim", strategies=strategies, duration_s=duration_s)).trace


def fig_lost_wall() -> None:
    fig, ax = plt.subplots(figsize=(5, 3.4), dpi=80)
    res = run(resolve_episode("pillar", "dvw", "paper-sim", seed=0))
    world = res.world
    for seg in np.asarray(world.segments):
        ax.plot(seg[[0, 2]], seg[[1, 3]], "k-", lw=1)
    for ctrl, c in (("dvw", "C0"), ("dvw-plus", "C1")):
        tr = run(resolve_episode("pillar", ctrl, "paper-sim", seed=0), engine="loop").trace
        ax.plot(tr.x_m, tr.y_m, color=c, lw=1.2, label=ctrl)
    tr = composed_trace("pillar", st.DVW_PLUS.replace(lost_wall=st.HoldThenSearch()), duration_s=400.0)
    ax.plot(tr.x_m, tr.y_m, color="C2", lw=1, ls="--", label="dvw-plus with the paper's hold-then-search")
    ax.set_aspect("equal")
    ax.set_xlim(4.5, 13.5)
    ax.set_ylim(3.5, 10.5)
    ax.legend(fontsize=7, loc="upper right")
    ax.set_title("pillar world: 4 outer corners", fontsize=9)
    fig.tight_layout()
    fig.savefig(IMG / "strategy-lost-wall.png")
    plt.close(fig)


if __name__ == "__main__":
    fig_fit()
    fig_speed()
    fig_derivative()
    fig_lost_wall()
    print("wrote", *sorted(str(p) for p in IMG.glob("strategy-*.png")))
