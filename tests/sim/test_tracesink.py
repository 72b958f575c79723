"""TraceSink: the streamed CSV equals Trace.write_csv's, chunking keeps only the tail,
aggregates match the full trace, and nothing is overwritten without asking."""

from __future__ import annotations

import numpy as np
import pytest

from wallfollow.control.dvw import DVWController, DVWParams
from wallfollow.sim.faults import BeamDropout
from wallfollow.sim.lidar import Lidar, LidarParams
from wallfollow.sim.robot import RobotParams
from wallfollow.sim.simulation import Simulation
from wallfollow.sim.trace import TRACE_COLUMNS
from wallfollow.sim.tracesink import TraceSink
from wallfollow.sim.world_loader import load_world


def _sim(seed: int = 1) -> Simulation:
    return Simulation(
        load_world("scene2"), RobotParams(), Lidar(LidarParams(noise_sigma_m=0.01)),
        DVWController(DVWParams()), rng=np.random.default_rng(seed), faults=[BeamDropout(0.6)],
        stop_at_lap=False,
    )  # fmt: skip


@pytest.mark.parametrize("chunk_rows", [1, 7, 64, 10_000])
def test_streamed_csv_equals_the_whole_trace(tmp_path, chunk_rows) -> None:
    full = _sim().run(25.0)
    full.write_csv(tmp_path / "full.csv")
    with TraceSink(tmp_path / "sink.csv", chunk_rows=chunk_rows) as sink:
        tail = _sim().run(25.0, sink=sink)
    assert (tmp_path / "sink.csv").read_text() == (tmp_path / "full.csv").read_text()
    n = len(full)
    assert sink.rows == n
    assert 1 <= len(tail) <= min(chunk_rows, n)
    for name in TRACE_COLUMNS:
        np.testing.assert_array_equal(getattr(tail, name), getattr(full, name)[n - len(tail) :])
    assert tail.collisions == full.collisions and tail.end_reason == full.end_reason
    assert tail.final_pose == full.final_pose
    s = sink.summary()
    assert s["min_clearance_m"] == pytest.approx(float(full.clearance_m.min()))
    assert s["max_abs_v_cmd_mps"] == pytest.approx(float(np.abs(full.v_cmd_mps).max()))
    no_wall = full.wall_n == 0
    assert s["nan_counts"].get("wall_d_m", 0) == int(no_wall.sum())
    assert s["unexpected_nan"] == 0
    assert sum(s["mode_steps"].values()) == n
    err = full.true_wall_error_m[np.isfinite(full.true_wall_error_m)]
    assert s["mean_abs_true_wall_error_m"] == pytest.approx(float(np.abs(err).mean()))


def test_sink_never_overwrites(tmp_path) -> None:
    path = tmp_path / "t.csv"
    path.write_text("mine")
    with pytest.raises(FileExistsError):
        TraceSink(path)
    assert path.read_text() == "mine"
    with TraceSink(path, overwrite=True):
        pass
    assert path.read_text().startswith("t_s,")
    with pytest.raises(ValueError):
        TraceSink(tmp_path / "u.csv", chunk_rows=0)


def test_unexpected_nan_is_counted(tmp_path) -> None:
    with TraceSink(tmp_path / "n.csv") as sink:
        cols = {name: np.zeros(3) for name in TRACE_COLUMNS}
        cols["wall_n"] = np.array([3, 0, 3])
        cols["wall_d_m"] = np.array([np.nan, np.nan, 1.0])  # row 0 had a wall: a bug
        cols["x_m"] = np.array([0.0, np.nan, 0.0])
        sink.write_chunk(cols, ("follow",))
    assert sink.nan_with_wall == 1 and sink.unexpected_nan == 2
