"""``summary.png``: mean speed against mean true wall error, one point per episode.

One panel per world, one colour per controller (the same colour in every panel), a
filled circle for an episode without collision and a cross for one with. Upper left is
better: fast and close to the wall distance. matplotlib is imported inside the
function and drawn on an Agg canvas (no global backend switch, no display needed).
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from pathlib import Path

from .engine import EpisodeRecord
from .grid import EpisodeSpec
from .report import sort_records

__all__ = ["plot_summary"]


def _number(value: object) -> float:
    if value is None or isinstance(value, bool):
        return math.nan
    try:
        return float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        return math.nan


def plot_summary(records: Iterable[EpisodeRecord], path: str | Path, *, dpi: int = 120) -> Path:
    """Draw ``summary.png`` for ``records`` and return its path.

    Episodes that failed or have no wall error (no wall ever seen) are left out of the
    scatter; the panel title counts them.
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    recs = sort_records(records)
    spec_of_world: dict[str, EpisodeSpec] = {}
    for r in recs:
        spec_of_world.setdefault(r.spec.world_label, r.spec)
    worlds = list(spec_of_world)
    controllers = list(dict.fromkeys(r.spec.controller for r in recs))
    profiles = list(dict.fromkeys(r.spec.profile for r in recs))
    n = max(1, len(worlds))
    ncols = min(n, 3)
    nrows = math.ceil(n / ncols)
    fig = Figure(figsize=(4.6 * ncols, 3.8 * nrows + 0.6), layout="constrained")
    FigureCanvasAgg(fig)
    axes = fig.subplots(nrows, ncols, squeeze=False)
    colours = {c: f"C{i % 10}" for i, c in enumerate(controllers)}
    profile_markers = ("o", "s", "^", "D")
    for k, ax in enumerate(axes.flat):
        if k >= len(worlds):
            ax.set_visible(False)
            continue
        world = worlds[k]
        left_out = 0
        top_mps = 0.0
        for rec in recs:
            if rec.spec.world_label != world:
                continue
            m = rec.metrics or {}
            x = _number(m.get("mean_abs_wall_error_m"))
            y = _number(m.get("mean_speed_mps"))
            if not (rec.ok and math.isfinite(x) and math.isfinite(y)):
                left_out += 1
                continue
            top_mps = max(top_mps, y)
            collided = (_number(m.get("collisions")) or 0.0) > 0.0
            marker = "x" if collided else profile_markers[profiles.index(rec.spec.profile) % 4]
            ax.scatter(
                [x],
                [y],
                color=colours[rec.spec.controller],
                marker=marker,
                s=36 if collided else 26,
                alpha=0.85,
                linewidths=1.5 if collided else 0.0,
            )
        name = spec_of_world[world].world
        title = Path(name).stem if ("/" in name or name.endswith((".yaml", ".yml"))) else name
        if spec_of_world[world].start_text is not None:
            title += f"@{spec_of_world[world].start_text}"
        ax.set_title(title + (f" ({left_out} not shown)" if left_out else ""), fontsize=10)
        ax.set_xlabel("mean |true wall error| [m]")
        ax.set_ylabel("mean speed [m/s]")
        ax.set_xlim(left=0.0)
        ax.set_ylim(0.0, 1.08 * top_mps if top_mps > 0.0 else 1.0)  # headroom above the fastest
        ax.grid(True, alpha=0.3)
    handles = [
        axes.flat[0].scatter([], [], color=colours[c], marker="o", label=c) for c in controllers
    ]
    handles.append(axes.flat[0].scatter([], [], color="0.3", marker="x", label="collided"))
    if len(profiles) > 1:
        for i, p in enumerate(profiles):
            handles.append(
                axes.flat[0].scatter([], [], color="0.3", marker=profile_markers[i % 4], label=p)
            )
    fig.legend(handles=handles, loc="outside lower center", ncols=min(len(handles), 7), fontsize=9)
    fig.suptitle("wallfollow bench: speed vs wall error, one point per episode", fontsize=11)
    out = Path(path)
    fig.savefig(out, dpi=dpi)
    return out
