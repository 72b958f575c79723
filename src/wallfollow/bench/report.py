"""The benchmark's outputs: ``results.csv``, ``summary.md`` and the terminal summary.

``results.csv`` has one row per episode, in grid order (``EpisodeSpec.index``), so the
file is byte-identical whichever executor ran the episodes and in whatever order they
finished. Columns: the episode's identity (``world``, ``controller``, ``profile``,
``seed``), the bench settings (``duration_limit_s``, ``range_noise_sigma_m``), the
outcome (``status`` ``ok``/``failed``, ``error``, ``sim_path`` ``fast``/``plain``), then
every key of the episode's metrics dict (``wallfollow.runs.metrics``: the order of
``METRIC_KEYS``, then any further keys in the order the episodes report them). Cell
formats: floats as the shortest text that reads back to the same float, ``True`` /
``False``, an empty cell for a value that does not exist (``None``: no lap, no wall),
and nested values (``mode_fractions``, ``params``) as compact JSON with sorted keys.
Wall-clock times are *not* in the CSV; they go to ``run.json`` (see ``cli.py``).

``summary.md`` has a table per world with one row per controller (and profile, when
the grid has several): mean and spread over seeds of the episode metrics that matter
for the paper's claims. The spread is the sample standard deviation (``ddof=1``) over
the episodes that produced the value; the lap time is over completed laps only.
"""

from __future__ import annotations

import csv
import io
import json
import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..runs.metrics import METRIC_KEYS, json_safe
from .engine import EpisodeRecord

__all__ = [
    "IDENTITY_COLUMNS",
    "POOLED",
    "Stat",
    "SummaryRow",
    "csv_columns",
    "format_cell",
    "render_summary_markdown",
    "sort_records",
    "summarize",
    "write_results_csv",
    "write_summary_md",
]

#: Columns before the metrics, in this order.
IDENTITY_COLUMNS: tuple[str, ...] = (
    "world",
    "controller",
    "profile",
    "seed",
    "duration_limit_s",
    "range_noise_sigma_m",
    "status",
    "error",
    "sim_path",
)
#: Metrics keys that repeat an identity column; the spec's value is written.
_SPEC_KEYS = frozenset({"world", "controller", "profile", "seed"})


def sort_records(records: Iterable[EpisodeRecord]) -> list[EpisodeRecord]:
    """The records in grid order (``spec.index``)."""
    return sorted(records, key=lambda r: r.spec.index)


def csv_columns(records: Sequence[EpisodeRecord]) -> list[str]:
    """The column names for ``records`` (already in grid order).

    The metrics columns are ``METRIC_KEYS`` first (those any record has), then the
    remaining keys in first-seen order over the records in grid order, so the header
    depends on the results only, never on the order they arrived in.
    """
    seen: dict[str, None] = {}
    for rec in records:
        if rec.metrics:
            for key in rec.metrics:
                if key not in _SPEC_KEYS and key not in IDENTITY_COLUMNS:
                    seen.setdefault(key, None)
    ordered = [k for k in METRIC_KEYS if k in seen]
    ordered += [k for k in seen if k not in METRIC_KEYS]
    return [*IDENTITY_COLUMNS, *ordered]


def format_cell(value: Any) -> str:
    """One CSV cell: see the module docstring for the formats."""
    if value is None:
        return ""
    if isinstance(value, (bool, np.bool_)):
        return "True" if value else "False"
    if isinstance(value, (int, np.integer)):
        return str(int(value))
    if isinstance(value, (float, np.floating)):
        return repr(float(value))  # shortest round-trip text; 'nan'/'inf' stay readable
    if isinstance(value, (Mapping, list, tuple, np.ndarray)):
        return json.dumps(json_safe(value), sort_keys=True, separators=(",", ":"))
    return str(value)


def _row(rec: EpisodeRecord, columns: Sequence[str]) -> list[str]:
    spec = rec.spec
    metrics = rec.metrics or {}
    noise = metrics.get("range_noise_sigma_m", spec.range_noise_sigma_m)
    fixed: dict[str, Any] = {
        "world": spec.world_label,
        "controller": spec.controller,
        "profile": spec.profile,
        "seed": spec.seed,
        "duration_limit_s": spec.duration_s,
        "range_noise_sigma_m": noise,
        "status": "ok" if rec.ok else "failed",
        "error": rec.error,
        "sim_path": rec.sim_path or None,
    }
    return [format_cell(fixed[c] if c in fixed else metrics.get(c)) for c in columns]


def results_csv_text(records: Iterable[EpisodeRecord]) -> str:
    """The text of ``results.csv`` for ``records`` (any order)."""
    ordered = sort_records(records)
    columns = csv_columns(ordered)
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(columns)
    for rec in ordered:
        writer.writerow(_row(rec, columns))
    return buf.getvalue()


def write_results_csv(records: Iterable[EpisodeRecord], path: str | Path) -> Path:
    """Write ``results.csv`` (one row per episode, grid order) and return its path."""
    out = Path(path)
    out.write_text(results_csv_text(records), encoding="utf-8")
    return out


# ------------------------------------------------------------------------- summary
@dataclass(frozen=True)
class Stat:
    """Mean and sample standard deviation of one metric over ``n`` episodes."""

    mean: float
    std: float
    n: int

    @classmethod
    def of(cls, values: Iterable[Any]) -> Stat:
        """The statistic over the finite numbers in ``values`` (``None`` skipped)."""
        arr = np.array([float(v) for v in values if v is not None], dtype=np.float64)
        arr = arr[np.isfinite(arr)]
        if arr.size == 0:
            return cls(math.nan, math.nan, 0)
        std = float(np.std(arr, ddof=1)) if arr.size > 1 else 0.0
        return cls(float(np.mean(arr)), std, int(arr.size))

    def text(self, digits: int) -> str:
        """``"mean ± std"`` (just the mean for one value, ``"-"`` for none)."""
        if self.n == 0:
            return "-"
        if self.n == 1:
            return f"{self.mean:.{digits}f}"
        return f"{self.mean:.{digits}f} ± {self.std:.{digits}f}"


@dataclass(frozen=True)
class SummaryRow:
    """One controller (and profile) on one world, over its seeds.

    Attributes:
        world, controller, profile: the group.
        episodes: episodes in the grid for this group; ``failed``: how many failed.
        mean_speed_mps, mean_abs_wall_error_m, median_abs_wall_error_m,
            max_wall_error_m, collisions: over the episodes that ran (each episode's
            own mean, median, maximum or count).
        min_clearance_m: the smallest clearance of any episode that ran, metres (NaN
            when none has one): the closest the body came to anything.
        max_abs_yaw_rate_radps: the largest driven |w| of any episode that ran.
        collided: episodes with at least one collision.
        stuck: episodes that ended ``"stuck"`` (too little path over the window of
            ``sim.progress``).
        laps: episodes that completed a lap; ``lap_time_s`` over those.
        distance_travelled_m: path length driven, over the episodes that ran (it
            tells apart a lap that entered every room from one that crossed the doors).
    """

    world: str
    controller: str
    profile: str
    episodes: int
    failed: int
    mean_speed_mps: Stat
    mean_abs_wall_error_m: Stat
    median_abs_wall_error_m: Stat
    max_wall_error_m: Stat
    min_clearance_m: float
    max_abs_yaw_rate_radps: float
    collisions: Stat
    collided: int
    stuck: int
    laps: int
    lap_time_s: Stat
    distance_travelled_m: Stat

    @property
    def ran(self) -> int:
        """Episodes that ran to their end."""
        return self.episodes - self.failed


def _extreme(pick: Any, values: Iterable[Any]) -> float:
    """``pick`` (``min`` or ``max``) of the finite numbers in ``values``; NaN for none."""
    finite = [float(v) for v in values if v is not None and math.isfinite(float(v))]
    return float(pick(finite)) if finite else math.nan


def _number(value: float, digits: int) -> str:
    return "-" if math.isnan(value) else f"{value:.{digits}f}"


#: The ``world`` of the pooled rows (``summarize(..., pooled=True)``).
POOLED = "all worlds, pooled"


def summarize(records: Iterable[EpisodeRecord], *, pooled: bool = False) -> list[SummaryRow]:
    """One row per (world, controller, profile), in grid order.

    ``pooled=True``: one row per (controller, profile) over the episodes of every world
    (``world`` is ``POOLED``); the spread is then over worlds and seeds together.
    """
    groups: dict[tuple[str, str, str], list[EpisodeRecord]] = {}
    for rec in sort_records(records):
        s = rec.spec
        groups.setdefault((POOLED if pooled else s.world_label, s.controller, s.profile), []).append(rec)
    rows = []
    for (world, controller, profile), recs in groups.items():
        ok = [r.metrics for r in recs if r.ok and r.metrics is not None]
        laps = [m for m in ok if m.get("lap_completed")]
        rows.append(
            SummaryRow(
                world=world,
                controller=controller,
                profile=profile,
                episodes=len(recs),
                failed=len(recs) - len(ok),
                mean_speed_mps=Stat.of(m.get("mean_speed_mps") for m in ok),
                mean_abs_wall_error_m=Stat.of(m.get("mean_abs_wall_error_m") for m in ok),
                median_abs_wall_error_m=Stat.of(m.get("median_abs_wall_error_m") for m in ok),
                max_wall_error_m=Stat.of(m.get("max_wall_error_m") for m in ok),
                min_clearance_m=_extreme(min, (m.get("min_clearance_m") for m in ok)),
                max_abs_yaw_rate_radps=_extreme(max, (m.get("max_abs_yaw_rate_radps") for m in ok)),
                collisions=Stat.of(m.get("collisions") for m in ok),
                collided=sum(1 for m in ok if (m.get("collisions") or 0) > 0),
                stuck=sum(1 for m in ok if m.get("end_reason") == "stuck"),
                laps=len(laps),
                lap_time_s=Stat.of(m.get("lap_time_s") for m in laps),
                distance_travelled_m=Stat.of(m.get("distance_travelled_m") for m in ok),
            )
        )
    return rows


#: (header, cell function) of the summary tables, shared by markdown and the terminal.
def _columns(with_profile: bool) -> list[tuple[str, Any]]:
    cols: list[tuple[str, Any]] = [("controller", lambda r: r.controller)]
    if with_profile:
        cols.append(("profile", lambda r: r.profile))
    cols += [
        ("episodes", lambda r: f"{r.ran}/{r.episodes}" + (f" ({r.failed} failed)" if r.failed else "")),
        ("mean speed [m/s]", lambda r: r.mean_speed_mps.text(3)),
        ("mean wall error [m]", lambda r: r.mean_abs_wall_error_m.text(3)),
        ("median wall error [m]", lambda r: r.median_abs_wall_error_m.text(3)),
        ("max wall error [m]", lambda r: r.max_wall_error_m.text(3)),
        ("min clearance [m]", lambda r: _number(r.min_clearance_m, 3)),
        ("max abs w [rad/s]", lambda r: _number(r.max_abs_yaw_rate_radps, 2)),
        ("collisions", lambda r: "-" if r.ran == 0 else f"{r.collisions.text(1)} ({r.collided}/{r.ran})"),
        ("stuck", lambda r: "-" if r.ran == 0 else f"{r.stuck}/{r.ran}"),
        ("laps", lambda r: "-" if r.ran == 0 else f"{r.laps}/{r.ran} ({100.0 * r.laps / r.ran:.0f}%)"),
        ("lap time [s]", lambda r: r.lap_time_s.text(1)),
        ("path [m]", lambda r: r.distance_travelled_m.text(1)),
    ]
    return cols


def summary_tables(rows: Sequence[SummaryRow]) -> list[tuple[str, list[str], list[list[str]]]]:
    """``(world, headers, cell rows)`` per world, in grid order."""
    with_profile = len({r.profile for r in rows}) > 1
    cols = _columns(with_profile)
    by_world: dict[str, list[SummaryRow]] = {}
    for r in rows:
        by_world.setdefault(r.world, []).append(r)
    return [
        (world, [h for h, _ in cols], [[f(r) for _, f in cols] for r in world_rows])
        for world, world_rows in by_world.items()
    ]


def _md_escape(text: str) -> str:
    return text.replace("|", "\\|")


def render_summary_markdown(
    records: Iterable[EpisodeRecord], *, settings: Mapping[str, Any] | None = None
) -> str:
    """The text of ``summary.md``.

    ``settings`` (name -> value) is listed above the tables, e.g. the seeds, the
    duration limit and the range noise the grid ran with.
    """
    from ..sim.progress import STUCK_MIN_PATH_M, STUCK_WINDOW_S

    recs = sort_records(records)
    lines = ["# wallfollow bench: summary", ""]
    if settings:
        for key, value in settings.items():
            lines.append(f"- {key}: {value}")
        lines.append("")
    lines += [
        "Each cell is the mean ± sample standard deviation over the seeds that ran "
        "(one value: no spread). Wall errors are against the true nearest wall on the "
        "followed side; the max is each episode's largest |error|. Collisions: mean "
        "count per episode (episodes with any). Stuck: episodes ended for making less than "
        f"{STUCK_MIN_PATH_M:g} m of path in {STUCK_WINDOW_S:g} s. Lap time: over completed laps only. Path: "
        "distance driven (a lap ends the episode, so controllers that take different "
        "routes, e.g. into rooms or past their doors, show different paths). "
        f"\"{POOLED}\": every episode of every world, so its spread is over worlds "
        "and seeds.",
        "",
    ]
    tables = summary_tables(summarize(recs))
    if len(tables) > 1:
        tables = summary_tables(summarize(recs, pooled=True)) + tables
    for world, headers, cells in tables:
        lines += [f"## {_md_escape(world)}", ""]
        lines.append("| " + " | ".join(headers) + " |")
        lines.append("|" + "|".join(" --- " if i == 0 else " ---: " for i in range(len(headers))) + "|")
        for row in cells:
            lines.append("| " + " | ".join(_md_escape(c) for c in row) + " |")
        lines.append("")
    failed = [r for r in recs if not r.ok]
    if failed:
        lines += [f"## Failed episodes ({len(failed)})", ""]
        for r in failed:
            lines.append(f"- {_md_escape(r.spec.label)}: {_md_escape(r.error or '')}")
        lines.append("")
    return "\n".join(lines)


def write_summary_md(
    records: Iterable[EpisodeRecord], path: str | Path, *, settings: Mapping[str, Any] | None = None
) -> Path:
    """Write ``summary.md`` and return its path."""
    out = Path(path)
    out.write_text(render_summary_markdown(records, settings=settings), encoding="utf-8")
    return out


def failures_text(records: Iterable[EpisodeRecord]) -> str:
    """Every failed episode with its full traceback (for ``failures.txt``)."""
    parts = []
    for r in sort_records(records):
        if not r.ok:
            parts.append(f"=== {r.spec.label}\n{r.error}\n\n{r.traceback or ''}".rstrip() + "\n")
    return "\n".join(parts)


def summary_console() -> Any:
    """A rich ``Console`` on stdout; 140 columns wide when stdout is a file or a pipe
    (no terminal width to fit there, and the tables then keep each row on one line)."""
    from rich.console import Console

    con = Console()
    return con if con.is_terminal else Console(width=140)


def print_summary(records: Iterable[EpisodeRecord], console: Any | None = None) -> None:
    """Print the summary tables (and the failed episodes) with rich."""
    from rich.markup import escape
    from rich.table import Table

    con = console if console is not None else summary_console()
    recs = sort_records(records)
    tables = summary_tables(summarize(recs))
    if len(tables) > 1:
        tables += summary_tables(summarize(recs, pooled=True))  # last: what stays on screen
    for world, headers, cells in tables:
        table = Table(title=escape(world), title_justify="left")
        for i, h in enumerate(headers):
            table.add_column(escape(h), justify="left" if i == 0 else "right")
        for row in cells:
            table.add_row(*(escape(c) for c in row))
        con.print(table)
    for r in recs:
        if not r.ok:
            con.print(f"[red]failed[/red] {escape(r.spec.label)}: {escape(r.error or '')}", highlight=False)
