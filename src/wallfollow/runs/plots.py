"""Plots of an episode: the paper's Fig. 9, 10 and 12, and an optional animation.

This is the only module that imports matplotlib, and it does so inside the functions,
so ``import wallfollow.runs.plots`` costs nothing. Figures are built as plain
``matplotlib.figure.Figure`` objects on the Agg canvas: no pyplot, no global state, no
display needed.

* ``trajectory.png``: the walls, the robot's path coloured by speed (colourbar in m/s),
  the start pose, collisions, and a few of the virtual walls the controller fitted,
  drawn in the world frame at the pose where each was fitted.
* ``speed.png``: driven and commanded speed vs time.
* ``distance_error.png``: the virtual error ``d - d_w`` (the paper's curve) and the
  error against the true nearest wall vs time.
* ``replay.png`` (``wallfollow replay``): the commands and the virtual-wall state of an
  open-loop bag replay over time.
* ``run.gif`` (and ``run.mp4`` when ffmpeg is on the PATH): the run, sub-sampled to at
  most ``max_frames`` frames.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

__all__ = [
    "VIRTUAL_WALL_SPAN_M",
    "animate",
    "plot_distance_error",
    "plot_replay",
    "plot_speed",
    "plot_trajectory",
    "plot_world",
    "virtual_wall_world_xy",
    "write_plots",
]

#: Where along a fitted virtual wall it is drawn, metres: from 0.5 m behind to 2 m ahead
#: of the foot of the perpendicular from the robot (the point at distance ``d``).
VIRTUAL_WALL_SPAN_M = (-0.5, 2.0)
_DPI = 100


def _figure(width_in: float, height_in: float) -> Any:
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width_in, height_in), dpi=_DPI, layout="constrained")
    FigureCanvasAgg(fig)
    return fig


def _draw_world(ax: Any, world: Any) -> None:
    from matplotlib.collections import LineCollection
    from matplotlib.patches import Circle

    segments = np.asarray(world.segments, dtype=np.float64).reshape(-1, 4)
    if segments.size:
        ax.add_collection(LineCollection(segments.reshape(-1, 2, 2), colors="0.15", linewidths=1.6, zorder=2))
    for cx, cy, r in np.asarray(world.circles, dtype=np.float64).reshape(-1, 3):
        ax.add_patch(Circle((cx, cy), r, facecolor="0.55", edgecolor="0.15", linewidth=1.2, zorder=2))
    xmin, ymin, xmax, ymax = world.bounds()
    pad = 0.05 * max(xmax - xmin, ymax - ymin, 1.0)
    ax.set_xlim(xmin - pad, xmax + pad)
    ax.set_ylim(ymin - pad, ymax + pad)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.grid(True, linewidth=0.3, alpha=0.5)


def _draw_start(ax: Any, start: Any, *, label: str = "start") -> None:
    """The start pose: a dot, and an arrow along its heading labelled ``LABEL heading``.
    The arrow is 8 % of the axes' larger span (at least 0.8 m), so that it shows on a
    40 m map as on a 10 m room."""
    if start is None:
        return
    from matplotlib.patches import FancyArrow

    x, y, yaw = (float(v) for v in start)
    ax.plot([x], [y], marker="o", color="tab:green", markersize=7, zorder=5, label=label, linestyle="none")
    (x0, x1), (y0, y1) = ax.get_xlim(), ax.get_ylim()
    length_m = max(0.8, 0.08 * max(abs(x1 - x0), abs(y1 - y0)))
    ax.add_patch(FancyArrow(
        x, y, length_m * math.cos(yaw), length_m * math.sin(yaw), width=0.06 * length_m,
        head_width=0.3 * length_m, head_length=0.3 * length_m, length_includes_head=True,
        color="tab:green", zorder=5, label=f"{label} heading",
    ))  # fmt: skip


def virtual_wall_world_xy(
    x_m: float, y_m: float, yaw_rad: float, slope: float, intercept_m: float,
    span_m: tuple[float, float] = VIRTUAL_WALL_SPAN_M,
) -> npt.NDArray[np.float64]:
    """The virtual wall ``y = slope * x + intercept_m`` (robot frame, eq. 4) fitted at
    the pose ``(x_m, y_m, yaw_rad)``, as a ``(2, 2)`` array of world-frame end points
    (metres): the stretch ``span_m`` along the line (forward = robot-frame +x) around
    the foot of the perpendicular from the robot, so that steep and flat walls are drawn
    equally long."""
    k = 1.0 + slope * slope
    fx, fy = -slope * intercept_m / k, intercept_m / k
    ux, uy = 1.0 / math.sqrt(k), slope / math.sqrt(k)
    ts = np.asarray(span_m, dtype=np.float64)
    xs, ys = fx + ts * ux, fy + ts * uy
    c, s = math.cos(yaw_rad), math.sin(yaw_rad)
    return np.column_stack((x_m + c * xs - s * ys, y_m + s * xs + c * ys))


def _wall_rows(trace: Any, count: int) -> npt.NDArray[np.int64]:
    """Up to ``count`` rows with a virtual wall, evenly spread over the path length."""
    a = np.asarray(trace.wall_a, dtype=np.float64)
    b = np.asarray(trace.wall_b_m, dtype=np.float64)
    rows = np.flatnonzero(np.isfinite(a) & np.isfinite(b))
    if rows.size == 0 or count <= 0:
        return rows[:0]
    s = np.asarray(trace.s_m, dtype=np.float64)[rows]
    targets = np.linspace(s[0], s[-1], count + 2)[1:-1] if s[-1] > s[0] else s[:1]
    picked = np.unique(rows[np.searchsorted(s, targets).clip(0, rows.size - 1)])
    return picked


def plot_world(world: Any, path: str | Path, *, start: Any = None, title: str | None = None) -> Path:
    """Draw ``world`` with its start pose (``start`` overrides ``world.start``) to
    ``path`` (PNG) and return the path."""
    fig = _figure(7.0, 5.5)
    ax = fig.add_subplot()
    _draw_world(ax, world)
    pose = start if start is not None else world.start
    _draw_start(ax, pose)
    side = getattr(world, "side", None)
    ax.set_title(title or f"{world.name}" + (f" (follow the {side} wall)" if side else ""))
    if pose is not None:
        ax.legend(loc="best", fontsize=8)
    path = Path(path)
    fig.savefig(path)
    return path


def plot_trajectory(world: Any, trace: Any, path: str | Path, *, title: str | None = None, virtual_walls: int = 10) -> Path:
    """The paper's trajectory figure (Fig. 9a/10a): walls, the path coloured by speed,
    start and collisions marked, ``virtual_walls`` fitted walls drawn along the way."""
    from matplotlib.collections import LineCollection

    fig = _figure(7.5, 5.8)
    ax = fig.add_subplot()
    _draw_world(ax, world)
    x = np.asarray(trace.x_m, dtype=np.float64)
    y = np.asarray(trace.y_m, dtype=np.float64)
    speed = np.abs(np.asarray(trace.v_mps, dtype=np.float64))
    fx, fy = float(trace.final_pose[0]), float(trace.final_pose[1])
    px, py = np.append(x, fx), np.append(y, fy)
    pieces = np.stack((np.column_stack((px[:-1], py[:-1])), np.column_stack((px[1:], py[1:]))), axis=1)
    vmax = max(float(np.max(speed)) if speed.size else 0.0, 1e-3)
    lc = LineCollection(pieces, cmap="viridis", linewidths=2.2, zorder=3)
    lc.set_array(speed)
    lc.set_clim(0.0, vmax)
    ax.add_collection(lc)
    fig.colorbar(lc, ax=ax, label="speed (m/s)", shrink=0.85)

    a = np.asarray(trace.wall_a, dtype=np.float64)
    b = np.asarray(trace.wall_b_m, dtype=np.float64)
    yaw = np.asarray(trace.yaw_rad, dtype=np.float64)
    for n, k in enumerate(_wall_rows(trace, virtual_walls)):
        line = virtual_wall_world_xy(x[k], y[k], yaw[k], a[k], b[k])
        ax.plot(line[:, 0], line[:, 1], color="tab:orange", linewidth=1.4, linestyle="--", zorder=4,
                label="virtual wall" if n == 0 else None)
        ax.plot([x[k]], [y[k]], marker=".", color="tab:orange", zorder=4)
    _draw_start(ax, trace.start)
    if trace.collisions:
        cx = [c[1] for c in trace.collisions]
        cy = [c[2] for c in trace.collisions]
        ax.plot(cx, cy, marker="X", color="tab:red", markersize=11, linestyle="none", zorder=6, label="collision")
    ax.set_title(title or "trajectory")
    ax.legend(loc="best", fontsize=8)
    path = Path(path)
    fig.savefig(path)
    return path


def _mark_collisions(ax: Any, trace: Any) -> None:
    for n, c in enumerate(trace.collisions):
        ax.axvline(c[0], color="tab:red", linewidth=1.0, label="collision" if n == 0 else None)


def plot_speed(trace: Any, path: str | Path, *, title: str | None = None) -> Path:
    """Speed vs time (Fig. 9b/10b/12a): driven ``|v|`` and the commanded ``v``."""
    fig = _figure(7.5, 3.4)
    ax = fig.add_subplot()
    t = np.asarray(trace.t_s, dtype=np.float64)
    speed = np.abs(np.asarray(trace.v_mps, dtype=np.float64))
    ax.step(t, np.asarray(trace.v_cmd_mps, dtype=np.float64), where="post", color="0.6",
            linewidth=1.0, linestyle="--", label="commanded")
    ax.step(t, speed, where="post", color="tab:blue", linewidth=1.4, label="driven")
    ax.axhline(float(np.mean(speed)), color="tab:blue", linewidth=0.8, linestyle=":",
               label=f"mean {np.mean(speed):.2f} m/s")
    _mark_collisions(ax, trace)
    ax.set_xlabel("time (s)")
    ax.set_ylabel("speed (m/s)")
    ax.set_ylim(bottom=min(0.0, float(np.min(speed)) - 0.05))
    ax.grid(True, linewidth=0.3, alpha=0.5)
    ax.set_title(title or "speed")
    ax.legend(loc="lower right", fontsize=8)
    path = Path(path)
    fig.savefig(path)
    return path


def plot_distance_error(trace: Any, path: str | Path, *, title: str | None = None) -> Path:
    """Distance error vs time (Fig. 9c/10c/12b): ``d - d_w`` against the virtual wall
    (gaps where there was none) and against the true nearest wall on the followed side."""
    fig = _figure(7.5, 3.4)
    ax = fig.add_subplot()
    t = np.asarray(trace.t_s, dtype=np.float64)
    virtual = np.asarray(trace.virtual_error_m, dtype=np.float64)
    true_err = np.asarray(trace.true_wall_error_m, dtype=np.float64)
    ok = np.isfinite(virtual)
    mean_v = float(np.mean(np.abs(virtual[ok]))) if ok.any() else math.nan
    ok_t = np.isfinite(true_err)
    mean_t = float(np.mean(np.abs(true_err[ok_t]))) if ok_t.any() else math.nan
    ax.plot(t, true_err, color="0.45", linewidth=1.0, label=f"true wall (mean |e| {mean_t:.2f} m)")
    ax.plot(t, virtual, color="tab:orange", linewidth=1.4, label=f"virtual wall (mean |e| {mean_v:.2f} m)")
    ax.axhline(0.0, color="k", linewidth=0.6)
    _mark_collisions(ax, trace)
    ax.set_xlabel("time (s)")
    ax.set_ylabel("distance error d - d_w (m)")
    ax.grid(True, linewidth=0.3, alpha=0.5)
    ax.set_title(title or "distance error")
    ax.legend(loc="upper right", fontsize=8)
    path = Path(path)
    fig.savefig(path)
    return path


def write_plots(world: Any, trace: Any, out_dir: str | Path, *, title: str | None = None) -> dict[str, Path]:
    """Write ``trajectory.png``, ``speed.png`` and ``distance_error.png`` into
    ``out_dir``; return ``{file name: path}``."""
    out = Path(out_dir)
    prefix = f"{title}: " if title else ""
    paths = {
        "trajectory.png": plot_trajectory(world, trace, out / "trajectory.png", title=f"{prefix}trajectory"),
        "speed.png": plot_speed(trace, out / "speed.png", title=f"{prefix}speed"),
        "distance_error.png": plot_distance_error(trace, out / "distance_error.png", title=f"{prefix}distance error"),
    }
    return paths


def animate(
    world: Any,
    trace: Any,
    out_dir: str | Path,
    *,
    body_radius_m: float = 0.2,
    max_frames: int = 100,
    fps: float = 10.0,
    mp4: bool | None = None,
) -> dict[str, Path]:
    """Write ``run.gif`` (matplotlib's Pillow writer) and, when ffmpeg is available
    (``mp4=None``) or asked for (``mp4=True``), ``run.mp4`` into ``out_dir``.

    Frames are every ``ceil(T / max_frames)``-th control step, shown at ``fps`` frames
    per second: the path so far, the robot body (``body_radius_m``) with its heading,
    and the virtual wall of that step.
    """
    from matplotlib import animation
    from matplotlib.patches import Circle

    out = Path(out_dir)
    x = np.asarray(trace.x_m, dtype=np.float64)
    y = np.asarray(trace.y_m, dtype=np.float64)
    yaw = np.asarray(trace.yaw_rad, dtype=np.float64)
    a = np.asarray(trace.wall_a, dtype=np.float64)
    b = np.asarray(trace.wall_b_m, dtype=np.float64)
    t = np.asarray(trace.t_s, dtype=np.float64)
    stride = max(1, math.ceil(x.size / max(1, max_frames)))
    frames = list(range(0, x.size, stride))

    fig = _figure(6.0, 4.6)
    ax = fig.add_subplot()
    _draw_world(ax, world)
    (path_line,) = ax.plot([], [], color="tab:blue", linewidth=1.5)
    body = Circle((x[0], y[0]), body_radius_m, facecolor="tab:blue", alpha=0.35, edgecolor="tab:blue")
    ax.add_patch(body)
    (heading,) = ax.plot([], [], color="tab:blue", linewidth=1.5)
    (wall_line,) = ax.plot([], [], color="tab:orange", linewidth=1.6, linestyle="--")
    label = ax.set_title("")

    def draw(k: int) -> tuple[Any, ...]:
        path_line.set_data(x[: k + 1], y[: k + 1])
        body.center = (x[k], y[k])
        heading.set_data([x[k], x[k] + 2 * body_radius_m * math.cos(yaw[k])],
                         [y[k], y[k] + 2 * body_radius_m * math.sin(yaw[k])])
        if math.isfinite(a[k]) and math.isfinite(b[k]):
            line = virtual_wall_world_xy(x[k], y[k], yaw[k], a[k], b[k])
            wall_line.set_data(line[:, 0], line[:, 1])
        else:
            wall_line.set_data([], [])
        label.set_text(f"t = {t[k]:5.1f} s")
        return path_line, body, heading, wall_line, label

    # Lay the figure out once: the artists that move never change its margins, and
    # re-running constrained layout for every frame would triple the cost.
    draw(frames[0])
    fig.canvas.draw()
    fig.set_layout_engine("none")

    # The writers are driven frame by frame (rather than through FuncAnimation.save,
    # which renders every frame twice).
    writers: list[tuple[str, Any, float]] = [("run.gif", animation.PillowWriter(fps=fps), 80.0)]
    want_mp4 = animation.writers.is_available("ffmpeg") if mp4 is None else mp4
    if want_mp4:
        writers.append(("run.mp4", animation.FFMpegWriter(fps=fps), 100.0))
    written: dict[str, Path] = {}
    for name, writer, dpi in writers:
        with writer.saving(fig, out / name, dpi):
            for k in frames:
                draw(k)
                writer.grab_frame()
        written[name] = out / name
    return written


def plot_replay(result: Any, path: str | Path, *, title: str | None = None) -> Path:
    """``replay.png``: an open-loop replay (``runs.replay.ReplayResult``) over the scan
    stamps: the command ``v`` and ``w``; the virtual wall's ``d`` against ``d_w`` with
    ``d_o``; ``theta``; ``N`` with the modes as coloured bands."""
    fig = _figure(8.0, 8.0)
    axes = fig.subplots(4, 1, sharex=True)
    t = np.asarray(result.t_s, dtype=np.float64)  # replay.csv's t_s column
    ax = axes[0]
    ax.step(t, result.v_mps, where="post", color="tab:blue", linewidth=1.2, label="v (m/s)")
    ax.set_ylabel("v (m/s)")
    ax2 = ax.twinx()
    ax2.step(t, result.w_radps, where="post", color="tab:red", linewidth=0.9, alpha=0.8, label="w (rad/s)")
    ax2.set_ylabel("w (rad/s)", color="tab:red")
    ax.set_title(title or "replay: commands and virtual wall")
    ax = axes[1]
    ax.plot(t, result.d_m, color="tab:orange", linewidth=1.2, label="d (virtual wall)")
    ax.axhline(result.d_wall_m, color="k", linewidth=0.7, linestyle="--", label=f"d_w = {result.d_wall_m:g} m")
    ax.plot(t, result.d_o_m, color="0.5", linewidth=0.9, label="d_o (front)")
    ax.set_ylabel("distance (m)")
    ax.legend(loc="upper right", fontsize=8)
    ax = axes[2]
    ax.plot(t, np.degrees(np.asarray(result.theta_rad, dtype=np.float64)), color="tab:green", linewidth=1.1)
    ax.axhline(0.0, color="k", linewidth=0.6)
    ax.set_ylabel("theta (deg)")
    ax = axes[3]
    ax.step(t, result.n_wall_points, where="post", color="k", linewidth=1.0, label="N")
    ax.set_ylabel("N (wall points)")
    names = sorted(set(result.mode))
    colours = {"follow": "tab:green", "stop-turn": "tab:red", "hold": "tab:orange",
               "search": "tab:purple", "no-wall": "tab:gray"}
    if t.size:
        step = float(np.median(np.diff(t))) if t.size > 1 else 0.1
        ends = np.append(t[1:], t[-1] + step)
        modes = list(result.mode)
        k0 = 0
        for k in range(1, len(modes) + 1):
            if k == len(modes) or modes[k] != modes[k0]:
                ax.axvspan(t[k0], ends[k - 1], color=colours.get(modes[k0], "tab:cyan"), alpha=0.18, linewidth=0)
                k0 = k
    from matplotlib.patches import Patch

    handles = [Patch(color=colours.get(m, "tab:cyan"), alpha=0.35, label=m) for m in names]
    ax.legend(handles=handles, loc="upper right", fontsize=8, ncol=max(1, len(handles)))
    ax.set_xlabel("t_s: time since the first scan (s)")
    for a in axes:
        a.grid(True, linewidth=0.3, alpha=0.5)
    path = Path(path)
    fig.savefig(path)
    return path
