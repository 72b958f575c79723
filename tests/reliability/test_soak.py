"""Soak: DVW in scene 2 with range noise and dropouts for a long simulated time,
streamed to disk: zero collisions, no NaN that is not the documented "no wall" marker,
and traced memory that does not grow with time.

The memory check is shown to be able to fail: the same run with a sink that keeps every
chunk (as a trace held in memory would) trips it.
"""

from __future__ import annotations

import csv
import math

import numpy as np
import pytest

from wallfollow.bench.soak import run_soak
from wallfollow.sim.tracesink import TraceSink


class LeakySink(TraceSink):
    """A TraceSink that also keeps a copy of every chunk: the leak the check must see."""

    def __init__(self, *args, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        self.kept: list = []

    def write_chunk(self, columns, mode_names) -> None:
        self.kept.append({k: np.array(v) for k, v in columns.items()})
        super().write_chunk(columns, mode_names)


def _check(result, duration_s: float) -> None:
    s = result.summary
    assert result.collisions == ()
    assert result.simulated_s == pytest.approx(duration_s)
    assert s["rows"] == round(duration_s / 0.1)
    assert s["unexpected_nan"] == 0 and s["nan_with_wall"] == 0
    assert s["inf_counts"] == {}  # scene 2 is closed: a wall is always on the followed side
    assert s["min_clearance_m"] > 0.0
    assert s["max_abs_v_cmd_mps"] <= 0.6 + 1e-12
    # Memory: once settled, the traced size rises by less than 1/8 of a chunk's columns
    # per chunk (holding the trace would add a whole chunk's worth each time; the leak
    # test below measures about one chunk). 1/20 was too tight: allocator and interpreter
    # noise reached 3 kB per 42 kB chunk in about one run in four.
    assert len(result.memory_samples_bytes) >= 8
    assert result.memory_growth_bytes < result.chunk_bytes / 8, result.memory_samples_bytes
    # The file holds every row, parseable, finite where it must be.
    with result.csv_path.open() as fh:
        reader = csv.DictReader(fh)
        n = 0
        for row in reader:
            n += 1
            for name in ("x_m", "y_m", "yaw_rad", "v_cmd_mps", "w_cmd_radps", "v_mps", "w_radps", "clearance_m"):
                assert math.isfinite(float(row[name])), (n, name)
    assert n == s["rows"]


def test_soak_short(tmp_path) -> None:
    duration_s = 300.0
    result = run_soak(tmp_path / "soak.csv", duration_s=duration_s, chunk_rows=250, trace_memory=True, seed=11)
    _check(result, duration_s)
    # The run really was faulty and long: the robot lapped scene 2 (about 60 m a lap)
    # and lost the wall now and then.
    assert result.summary["mode_steps"].get("follow", 0) > 0.8 * result.summary["rows"]
    assert result.summary["mode_steps"].get("hold", 0) + result.summary["mode_steps"].get("search", 0) > 0


def test_the_memory_check_catches_a_leak(tmp_path) -> None:
    # 60 s in chunks of 50 rows: 12 samples, as many as the soak above takes, and a kept
    # chunk (8 kB) well above the few kB of noise the soak's tolerance allows for.
    result = run_soak(
        tmp_path / "leak.csv", duration_s=60.0, chunk_rows=50, trace_memory=True, seed=11,
        sink_factory=LeakySink,
    )
    assert len(result.memory_samples_bytes) >= 8
    assert result.memory_growth_bytes > result.chunk_bytes / 2  # about one chunk per chunk


@pytest.mark.slow
def test_soak_two_hours(tmp_path) -> None:
    duration_s = 7200.0
    result = run_soak(tmp_path / "soak.csv", duration_s=duration_s, chunk_rows=4096, trace_memory=True, seed=0)
    _check(result, duration_s)
