"""results.csv, summary.md and summary.png from hand-made records.

These tests pin the formats and the statistics on records whose numbers are known;
``test_bench_cli.py`` runs the same code on real episodes.
"""

from __future__ import annotations

import csv
import io
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from wallfollow.bench.engine import EpisodeRecord
from wallfollow.bench.grid import EpisodeSpec, build_grid
from wallfollow.bench.report import (
    IDENTITY_COLUMNS,
    POOLED,
    Stat,
    format_cell,
    render_summary_markdown,
    results_csv_text,
    summarize,
)
from wallfollow.runs.metrics import METRIC_KEYS


def _metrics(speed: float, err: float, lap: float | None, collisions: int = 0, stuck: bool = False) -> dict:
    return {
        "end_reason": "lap" if lap is not None else "stuck" if stuck else "duration",
        "lap_completed": lap is not None,
        "lap_time_s": lap,
        "collisions": collisions,
        "mean_speed_mps": speed,
        "mean_abs_wall_error_m": err,
        "median_abs_wall_error_m": 0.5 * err,
        "max_wall_error_m": 2.0 * err,
        "min_clearance_m": 0.35 - err,
        "max_abs_yaw_rate_radps": 10.0 * err,
        "distance_travelled_m": 10.0 * speed,
        "mode_fractions": {"follow": 0.75, "stop-turn": 0.25},
        "world": "ignored: the spec's world is written",
        "extra_key": np.float64(0.5),
    }


@pytest.fixture
def records() -> list[EpisodeRecord]:
    specs = build_grid(["w|1", "w2"], ["dvw", "fsm"], ["paper-sim"], (0, 1, 2), duration_s=10.0)
    out = []
    for s in specs:
        if s.world == "w2" and s.controller == "fsm" and s.seed == 1:
            out.append(EpisodeRecord.failure(s, RuntimeError("controller blew up\non two lines")))
            continue
        speed = 0.5 + 0.1 * s.seed + (0.3 if s.controller == "dvw" else 0.0)
        lap = None if s.seed == 2 else 40.0 + s.seed
        stuck = s.controller == "dvw" and lap is None  # dvw's lapless seed ended stuck
        metrics = _metrics(speed, 0.1 * (s.seed + 1), lap, collisions=int(s.seed == 0), stuck=stuck)
        out.append(EpisodeRecord(s, metrics, steps=100, sim_path="plain"))
    return out


def test_format_cell() -> None:
    assert format_cell(None) == ""
    assert format_cell(True) == "True" and format_cell(np.bool_(False)) == "False"
    assert format_cell(3) == "3" and format_cell(np.int64(4)) == "4"
    assert format_cell(0.1) == "0.1" and float(format_cell(1 / 3)) == 1 / 3
    assert format_cell(np.float32(0.5)) == "0.5"
    assert format_cell(math.nan) == "nan"
    assert format_cell({"b": 1, "a": [1.5, None]}) == '{"a":[1.5,null],"b":1}'
    assert format_cell("x") == "x"


def test_csv_is_in_grid_order_whatever_the_arrival_order(records: list[EpisodeRecord]) -> None:
    text = results_csv_text(records)
    shuffled = list(records)
    np.random.default_rng(3).shuffle(shuffled)
    assert results_csv_text(shuffled) == text
    rows = list(csv.DictReader(io.StringIO(text)))
    assert len(rows) == len(records)
    header = text.splitlines()[0].split(",")
    assert tuple(header[: len(IDENTITY_COLUMNS)]) == IDENTITY_COLUMNS
    metric_cols = header[len(IDENTITY_COLUMNS) :]
    known = [k for k in METRIC_KEYS if k in metric_cols]
    assert metric_cols[: len(known)] == known  # METRIC_KEYS order first ...
    assert metric_cols[-1] == "extra_key"  # ... then the others
    assert rows[0]["world"] == "w|1" and rows[0]["seed"] == "0" and rows[0]["status"] == "ok"
    assert rows[0]["lap_completed"] == "True" and rows[2]["lap_time_s"] == ""
    assert rows[0]["mode_fractions"] == '{"follow":0.75,"stop-turn":0.25}'
    assert rows[0]["duration_limit_s"] == "10.0" and rows[0]["sim_path"] == "plain"
    failed = [r for r in rows if r["status"] == "failed"]
    assert len(failed) == 1
    assert failed[0]["world"] == "w2" and failed[0]["controller"] == "fsm" and failed[0]["seed"] == "1"
    assert failed[0]["error"] == "RuntimeError: controller blew up on two lines"
    assert failed[0]["mean_speed_mps"] == ""


def test_stat() -> None:
    s = Stat.of([1.0, 2.0, None, math.nan, 3.0])
    assert (s.mean, s.n) == (2.0, 3) and s.std == pytest.approx(1.0)
    assert s.text(2) == "2.00 ± 1.00"
    assert Stat.of([4.0]).text(1) == "4.0"
    assert Stat.of([None]).text(1) == "-"


def test_summary_statistics(records: list[EpisodeRecord]) -> None:
    rows = summarize(records)
    assert [(r.world, r.controller) for r in rows] == [("w|1", "dvw"), ("w|1", "fsm"), ("w2", "dvw"), ("w2", "fsm")]
    dvw = rows[0]
    assert (dvw.episodes, dvw.failed, dvw.ran) == (3, 0, 3)
    assert dvw.mean_speed_mps.mean == pytest.approx(0.9)
    assert dvw.mean_speed_mps.std == pytest.approx(0.1)
    assert dvw.max_wall_error_m.mean == pytest.approx(0.4)
    assert dvw.median_abs_wall_error_m.mean == pytest.approx(0.1)
    # The closest approach and the fastest turn of any seed, not their means.
    assert dvw.min_clearance_m == pytest.approx(0.05) and dvw.max_abs_yaw_rate_radps == pytest.approx(3.0)
    assert dvw.laps == 2 and dvw.lap_time_s.mean == pytest.approx(40.5)  # completed laps only
    assert dvw.collided == 1 and dvw.collisions.mean == pytest.approx(1 / 3)
    assert dvw.stuck == 1 and rows[1].stuck == 0
    broken = rows[3]
    assert (broken.episodes, broken.failed, broken.laps) == (3, 1, 1)
    assert broken.mean_speed_mps.n == 2 and broken.mean_speed_mps.mean == pytest.approx(0.6)


def test_summary_markdown(records: list[EpisodeRecord]) -> None:
    md = render_summary_markdown(records, settings={"seeds": "3 (0..2)"})
    assert "- seeds: 3 (0..2)" in md
    assert md.count("\n## ") == 4  # pooled, two worlds, the failures
    pooled = md.index(f"## {POOLED}")
    assert pooled < md.index("## w\\|1")
    assert "| dvw | 6/6 | 0.900 ± 0.089 |" in md[pooled:]  # both worlds' seeds together
    assert "## w\\|1" in md  # a pipe in a world path cannot break the table
    lines = md.splitlines()
    head = lines.index("## w2")
    assert lines[head + 2].startswith(
        "| controller | episodes | mean speed [m/s] | mean wall error [m] | median wall error [m] | max wall error [m]"
        " | min clearance [m] | max abs w [rad/s] |"
    )
    assert lines[head + 4].startswith(
        "| dvw | 3/3 | 0.900 ± 0.100 | 0.200 ± 0.100 | 0.100 ± 0.050 | 0.400 ± 0.200 | 0.050 | 3.00"
        " | 0.3 ± 0.6 (1/3) | 1/3 | 2/3 (67%) | 40.5 ± 0.7 | 9.0 ± 1.0 |"
    )
    assert lines[head + 5].startswith("| fsm | 2/3 (1 failed) | 0.600 ± 0.141 |")
    assert "- w2 / fsm / paper-sim / seed 1: RuntimeError: controller blew up on two lines" in md
    assert "profile |" not in md  # one profile: no profile column


def test_profile_column_with_several_profiles(records: list[EpisodeRecord]) -> None:
    other = [
        EpisodeRecord(
            EpisodeSpec(index=100, world="w2", controller="dvw", profile="paper-robot", seed=0, duration_s=10.0),
            _metrics(0.3, 0.2, None),
        )
    ]
    md = render_summary_markdown(records + other)
    assert "| controller | profile | episodes |" in md
    assert "| dvw | paper-robot | 1/1 | 0.300 |" in md


def test_plot_summary_writes_a_png(records: list[EpisodeRecord], tmp_path: Path) -> None:
    from wallfollow.bench.plots import plot_summary

    out = plot_summary(records, tmp_path / "summary.png")
    data = out.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 10_000


def test_import_needs_numpy_only() -> None:
    code = (
        "import sys, wallfollow.bench, wallfollow.bench.report, wallfollow.bench.plots, wallfollow.bench.cli; "
        "heavy = [m for m in ('matplotlib', 'rich', 'distributed', 'dask', 'yaml', 'numba') if m in sys.modules]; "
        "print(heavy)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"
