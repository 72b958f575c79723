"""The baselines' commands against a record of them: per scan on clean and hostile scans
(unknown, no-return, too-close and out-of-range beams, other lidar layouts, repeated and
unstamped scans), and per step in closed-loop episodes.

``test_baselines_equivalence.json`` holds the record. Regenerate it only after a
deliberate change to a baseline's law, and review the diff:
``PYTHONPATH=src .venv/bin/python tests/control/test_baselines_equivalence.py --write``.

The line fit's sums and the fuzzy centroid's sums add beam by beam (numpy adds
pairwise and BLAS in its own blocks), so they may round differently in the last bit: the
per-scan comparison allows ``ATOL``, the noiseless closed loops ``TRACE_ATOL``. Noise
and slip make a closed loop sensitive to its last bits (a last-bit difference grows to
about 1e-4 m in 60 s of ``scene2-noisy``), so that scenario keeps every mode exact and
allows ``NOISY_TRACE_ATOL`` on the floats.
"""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from wallfollow.control.registry import make_controller
from wallfollow.scan import LaserScan
from wallfollow.sim.lidar import Lidar, LidarParams
from wallfollow.sim.robot import RobotParams
from wallfollow.sim.simulation import Simulation
from wallfollow.sim.world_loader import load_world

RECORD = Path(__file__).with_suffix(".json")
BASELINES = ("two-beam-pd", "fuzzy", "switching", "fsm")
ATOL = 1e-12
TRACE_ATOL = 1e-9
NOISY_TRACE_ATOL = 1e-3

LAYOUTS = {
    "360x1deg": LidarParams(),
    "720-from-0": LidarParams(
        num_beams=720, angle_min_rad=0.0, angle_increment_rad=math.radians(0.5)
    ),
    "270deg": LidarParams(num_beams=271, angle_min_rad=-math.radians(135.0), range_max_m=8.0),
}


def _poses(world: Any) -> list[tuple[float, float, float]]:
    """Deterministic poses in the world's free space, in a fixed order."""
    from wallfollow.sim.simulation import world_arrays
    from wallfollow.sim.spatial_index import build_grid
    from wallfollow.sim.stepper import measure

    seg, circ = world_arrays(world)
    grid = build_grid(seg, circ)
    lo = seg[:, [0, 1]].min(axis=0)
    hi = seg[:, [0, 1]].max(axis=0)
    out = []
    for i in range(7):
        for j in range(5):
            x = lo[0] + (hi[0] - lo[0]) * (i + 0.5) / 7
            y = lo[1] + (hi[1] - lo[1]) * (j + 0.5) / 5
            yaw = math.radians(37.0 * (i * 5 + j)) - math.pi
            _, clear = measure(x, y, yaw, -1.0, seg, circ, grid, 0.0)
            if clear > 0.25:
                out.append((float(x), float(y), float(yaw)))
    return out


def _corrupt(ranges: np.ndarray, k: int, rmin: float, rmax: float) -> np.ndarray:
    """A deterministic mix of REP 117 special values; every 5th scan stays clean, every
    11th is all unknown, every 13th all no-return."""
    r = ranges.copy()
    if k % 5 == 0:
        return r
    if k % 11 == 0:
        r[:] = np.nan
        return r
    if k % 13 == 0:
        r[:] = np.inf
        return r
    code = (np.arange(r.size) * 13 + k * 7) % 17
    r[code == 0] = np.nan
    r[code == 1] = np.inf
    r[code == 2] = -np.inf
    r[code == 3] = 0.5 * rmin
    r[code == 4] = rmax + 1.0
    return r


def scan_cases() -> dict[str, list[tuple[LaserScan, bool]]]:
    """name -> scans in order, each with whether it is fed twice (a lidar slower than the loop)."""
    cases: dict[str, list[tuple[LaserScan, bool]]] = {}
    for world_name in ("scene1", "scene2", "corridor"):
        world = load_world(world_name)
        poses = _poses(world)
        for layout, lp in LAYOUTS.items():
            lidar = Lidar(lp)
            seq = []
            for k, pose in enumerate(poses):
                stamped = k % 9 != 4
                scan = lidar.scan(world, pose, stamp_s=0.1 * k if stamped else None)
                ranges = _corrupt(scan.ranges_m, k, lp.range_min_m, lp.range_max_m)
                scan = LaserScan(
                    angle_min_rad=scan.angle_min_rad,
                    angle_increment_rad=scan.angle_increment_rad,
                    ranges_m=ranges,
                    range_min_m=scan.range_min_m,
                    range_max_m=scan.range_max_m,
                    stamp_s=scan.stamp_s,
                )
                seq.append((scan, k % 4 == 1))
            cases[f"{world_name}/{layout}"] = seq
    return cases


def _controller(name: str, side: str) -> Any:
    return make_controller(name, side=side, v_max_mps=1.0, axle_m=0.3, dt_s=0.1)


def _command_row(cmd: Any) -> list[Any]:
    half = 0.5 * cmd.w_radps * 0.3  # Command.from_v_w with the 0.3 m axle
    assert (cmd.v_left_mps, cmd.v_right_mps) == (cmd.v_mps - half, cmd.v_mps + half)
    return [cmd.v_mps, cmd.w_radps, cmd.d_front_m, cmd.mode]


def scan_commands(name: str, side: str, seq: list[tuple[LaserScan, bool]]) -> list[list[Any]]:
    ctrl = _controller(name, side)
    ctrl.reset()
    rows = []
    for scan, twice in seq:
        rows.append(_command_row(ctrl.compute_command(scan)))
        if twice:
            rows.append(_command_row(ctrl.compute_command(scan)))
    return rows


NOISY_LIDAR = LidarParams(noise_sigma_m=0.02, dropout_prob=0.02, rate_hz=5.5)
NOISY_ROBOT = RobotParams(
    wheel_speed_max_mps=0.8, wheel_accel_max_mps2=1.0, delay_s=0.2, slip_sigma=0.02
)
SCENARIOS = {
    "scene1-right": ("scene1", "right", RobotParams(), LidarParams(rate_hz=10.0), None),
    "scene2-noisy": ("scene2", "right", NOISY_ROBOT, NOISY_LIDAR, None),
    "scene1-left": ("scene1", "left", RobotParams(), NOISY_LIDAR, (3.0, 11.2, 0.0)),
}
TRACE_FIELDS = ("x_m", "y_m", "v_cmd_mps", "w_cmd_radps", "d_front_m")
#: The record keeps every ``TRACE_EVERY``-th step of the float columns (every mode).
TRACE_EVERY = 4


def scenario_trace(name: str, scenario: str) -> Any:
    world_name, side, robot, lp, start = SCENARIOS[scenario]
    world = load_world(world_name)
    sim = Simulation(
        world, robot, Lidar(lp), _controller(name, side), scan_period_s=lp.scan_period_s,
        rng=np.random.default_rng(3), start=start, side=side, stop_at_lap=False, stop_on_collision=False,
    )  # fmt: skip
    return sim.run(60.0)


def scenario_record(name: str, scenario: str) -> dict[str, Any]:
    tr = scenario_trace(name, scenario)
    rec: dict[str, Any] = {f: getattr(tr, f)[::TRACE_EVERY].tolist() for f in TRACE_FIELDS}
    rec["mode"] = " ".join(tr.mode_names[int(c)] for c in tr.mode)
    rec["end_reason"] = tr.end_reason
    return rec


def _record() -> dict[str, Any]:
    cases = scan_cases()
    scans = {
        f"{name}/{side}/{case}": scan_commands(name, side, seq)
        for name in BASELINES
        for side in ("right", "left")
        for case, seq in cases.items()
    }
    traces = {f"{name}/{sc}": scenario_record(name, sc) for name in BASELINES for sc in SCENARIOS}
    return {"scans": scans, "traces": traces}


@pytest.fixture(scope="module")
def record() -> dict[str, Any]:
    return json.loads(RECORD.read_text())


@pytest.fixture(scope="module")
def cases() -> dict[str, list[tuple[LaserScan, bool]]]:
    return scan_cases()


def _assert_rows(got: list[list[Any]], want: list[list[Any]], atol: float, what: str) -> None:
    assert len(got) == len(want), what
    g = np.array([r[:3] for r in got], dtype=float)
    w = np.array([r[:3] for r in want], dtype=float)
    np.testing.assert_allclose(g, w, rtol=0, atol=atol, equal_nan=True, err_msg=what)
    assert [r[3] for r in got] == [r[3] for r in want], what


@pytest.mark.parametrize("side", ["right", "left"])
@pytest.mark.parametrize("name", BASELINES)
def test_commands_per_scan_match_the_record(name, side, record, cases):
    for case, seq in cases.items():
        key = f"{name}/{side}/{case}"
        _assert_rows(scan_commands(name, side, seq), record["scans"][key], ATOL, key)


@pytest.mark.parametrize("scenario", list(SCENARIOS))
@pytest.mark.parametrize("name", BASELINES)
def test_closed_loop_traces_match_the_record(name, scenario, record):
    want = record["traces"][f"{name}/{scenario}"]
    got = scenario_record(name, scenario)
    assert got["end_reason"] == want["end_reason"]
    assert got["mode"] == want["mode"]
    atol = NOISY_TRACE_ATOL if scenario == "scene2-noisy" else TRACE_ATOL
    for f in TRACE_FIELDS:
        np.testing.assert_allclose(got[f], want[f], rtol=0, atol=atol, equal_nan=True, err_msg=f)


if __name__ == "__main__":
    if sys.argv[1:] != ["--write"]:
        raise SystemExit(f"usage: {sys.argv[0]} --write")
    RECORD.write_text(json.dumps(_record(), separators=(",", ":")) + "\n")
    print(f"wrote {RECORD}")
