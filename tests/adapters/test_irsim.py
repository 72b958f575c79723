"""The DVW controller inside IR-SIM: the lidar dict conversion, a hand-written IR-SIM
world with a wall, and our worlds run in both simulators."""

from __future__ import annotations

import importlib.util
import math
import os

import numpy as np
import pytest

os.environ.setdefault("MPLBACKEND", "Agg")
# find_spec, not importorskip: importing irsim prints a line per GUI backend it cannot
# load; the adapter's import_irsim() imports it quietly when a test first needs it.
if importlib.util.find_spec("irsim") is None:
    pytest.skip("ir-sim is not installed (pip install -e '.[irsim]')", allow_module_level=True)

from wallfollow import DVWParams  # noqa: E402
from wallfollow.adapters.irsim import (  # noqa: E402
    import_irsim,
    irsim_world,
    run_dvw,
    scan_from_irsim,
    write_irsim_world,
)
from wallfollow.errors import ConfigError, ScanError  # noqa: E402
from wallfollow.runs.episode import run  # noqa: E402
from wallfollow.runs.spec import resolve_episode  # noqa: E402
from wallfollow.sim.world_loader import load_world  # noqa: E402


def _dict(n, angle_range, ranges, rmin=0.1, rmax=5.0, valid=None):
    d = {
        "angle_min": -angle_range / 2, "angle_max": angle_range / 2,
        "angle_increment": angle_range / (n - 1), "range_min": rmin, "range_max": rmax,
        "ranges": np.asarray(ranges, dtype=float), "intensities": None,
    }
    if valid is not None:
        d["valid"] = np.asarray(valid, dtype=bool)
    return d


def test_misses_and_blind_zone_become_rep117():
    ranges = [5.0, 2.0, 0.1, 5.0, 3.0]
    scan = scan_from_irsim(_dict(5, math.pi, ranges, valid=[False, True, False, True, True]), stamp_s=1.5)
    # a miss reads range_max -> +inf; blind zone reads range_min -> -inf; a valid hit
    # at exactly range_max stays a measurement
    assert scan.ranges_m.tolist() == [math.inf, 2.0, -math.inf, 5.0, 3.0]
    assert scan.angle_min_rad == -math.pi / 2 and scan.angle_increment_rad == pytest.approx(math.pi / 4)
    assert scan.stamp_s == 1.5 and scan.num_beams == 5
    # without "valid" (older IR-SIM), range_max is a miss
    old = scan_from_irsim(_dict(5, math.pi, ranges))
    assert old.ranges_m.tolist() == [math.inf, 2.0, 0.1, math.inf, 3.0]


def test_full_circle_drops_the_duplicate_beam():
    n = 361
    ranges = np.linspace(1.0, 2.0, n)
    scan = scan_from_irsim(_dict(n, 2 * math.pi, ranges, valid=np.ones(n)))
    assert scan.num_beams == 360 and scan.is_full_circle
    assert scan.angle_increment_rad == pytest.approx(math.radians(1.0))
    assert scan.beam_index(math.radians(-90.0)) == 90
    assert scan.range_at(math.radians(179.0)) == pytest.approx(ranges[359])


@pytest.mark.parametrize(("data", "field"), [
    ({**_dict(5, math.pi, np.ones(5)), "angle_increment": 0.5}, "angle_increment"),
    (_dict(2, math.pi, np.ones(2)) | {"ranges": np.ones(1)}, "ranges"),
    ({k: v for k, v in _dict(5, math.pi, np.ones(5)).items() if k != "range_max"}, "range_max"),
    (_dict(5, math.pi, np.ones(5), valid=np.ones(4)), "valid"),
])
def test_bad_lidar_data_names_the_field(data, field):
    with pytest.raises(ScanError) as err:
        scan_from_irsim(data)
    assert err.value.field == field


# A hand-written IR-SIM world: an L of walls, the long one along y = 0, a corner at x = 14
# going up; the robot starts 1.5 m from the wall, heading along it.
L_WORLD = """
world:
  height: 14
  width: 20
  offset: [-2, -2]
  step_time: 0.1
  collision_mode: stop
robot:
  - kinematics: {name: diff}
    shape: {name: circle, radius: 0.2}
    state: [0.0, 1.5, 0.0]
    vel_max: [1.0, 20.0]
    vel_min: [-1.0, -20.0]
    sensors:
      - type: lidar2d
        range_min: 0.15
        range_max: 5.0
        angle_range: 3.141592653589793
        number: 181
obstacle:
  - shape: {name: linestring, vertices: [[-2.0, 0.0], [14.0, 0.0], [14.0, 12.0]]}
    state: [0, 0, 0]
"""


def test_dvw_follows_a_wall_in_an_irsim_world(tmp_path):
    path = tmp_path / "l_world.yaml"
    path.write_text(L_WORLD)
    # A 180-degree IR-SIM lidar (181 beams, both ends included) and the paper's right wall.
    right = run_dvw(path, DVWParams(side="right"), steps=350)
    assert not right.collided and len(right.t_s) == 350
    x, y = right.x_m, right.y_m
    # distance to the L (the wall y = 0 before the corner, x = 14 after it)
    dist = np.where(x < 14.0 - y, y, 14.0 - x)
    settled = (x > 5.0) & (x < 9.0) & (y < 3.0)  # before DVW starts to turn for the corner
    assert settled.sum() > 20
    assert np.abs(dist[settled] - 0.8).max() < 0.05  # converged onto d_w = 0.8 m
    # ... and went round the inside corner and up the second wall
    up = (y > 5.0) & (y < 10.0)
    assert up.sum() > 20
    assert np.abs(dist[up] - 0.8).max() < 0.1
    assert np.min(np.hypot(x - 14.0, y - 0.0)) > 0.2 + 0.3  # never near the corner itself
    # a wall in view all along until the second wall ends at y = 12 m
    assert set(np.array(right.mode)[y < 11.0]) <= {"follow", "stop-turn", "hold"}


# Worlds of segments only: IR-SIM sees the same geometry, so both simulators must drive
# the same path until forward Euler (IR-SIM) and exact arcs (ours) drift apart.
@pytest.mark.parametrize(("name", "steps", "max_dev_m"), [("scene1", 200, 0.01), ("corridor", 300, 0.01), ("office", 200, 0.01)])
def test_our_worlds_drive_the_same_path_in_irsim(name, steps, max_dev_m, tmp_path):
    world = load_world(name)
    ep = run_dvw(write_irsim_world(world, tmp_path / f"{name}.yaml"), steps=steps)
    tr = run(resolve_episode(name, "dvw", "paper-sim", seed=0, duration_s=steps * 0.1), engine="loop").trace
    n = min(len(ep.x_m), tr.num_steps)
    assert n >= steps - 1 and not ep.collided and tr.end_reason != "collision"
    dev = np.hypot(ep.x_m[:n] - tr.x_m[:n], ep.y_m[:n] - tr.y_m[:n])
    assert dev.max() < max_dev_m, f"paths part by {dev.max():.3f} m"


def test_scene2_with_round_obstacles_agrees_on_the_numbers(tmp_path):
    # IR-SIM draws circles as polygons, so the scans differ by millimetres near the
    # pillars and the two paths part there; the episode statistics must still agree.
    ep = run_dvw(write_irsim_world(load_world("scene2"), tmp_path / "s2.yaml"), steps=600)
    tr = run(resolve_episode("scene2", "dvw", "paper-sim", seed=0, duration_s=60.0), engine="loop").trace
    assert not ep.collided and tr.end_reason != "collision"
    speed_irsim = ep.path_length_m / (len(ep.t_s) * 0.1)
    speed_ours = float(np.mean(np.abs(tr.v_mps)))
    assert speed_irsim == pytest.approx(speed_ours, rel=0.05)
    err_irsim = float(np.nanmean(np.abs(ep.wall_d_m - 0.8)))
    err_ours = float(np.nanmean(np.abs(tr.virtual_error_m)))
    assert err_irsim == pytest.approx(err_ours, abs=0.02)


def test_converted_world_and_its_real_scan(tmp_path):
    world = load_world("corridor")
    data = irsim_world(world)
    assert len(data["obstacle"]) == len(world.polylines)
    assert data["robot"][0]["state"] == list(world.start)
    path = write_irsim_world(world, tmp_path / "c.yaml")
    with pytest.raises(ConfigError):
        write_irsim_world(world, path)
    irsim = import_irsim()
    env = irsim.make(str(path), headless=True, log_level="WARNING")
    scan = scan_from_irsim(env.get_lidar_scan())
    env.end(0)
    # the corridor start: walls at y = 0 and y = 3, robot at y = start.y heading +x
    x0, y0, yaw0 = world.start
    assert scan.num_beams == 360 and yaw0 == 0.0
    assert scan.range_at(math.radians(-90.0)) == pytest.approx(y0, abs=1e-9)
    assert scan.range_at(math.radians(90.0)) == pytest.approx(3.0 - y0, abs=1e-9)


def test_run_dvw_input_errors(tmp_path):
    with pytest.raises(ConfigError) as err:
        run_dvw(tmp_path / "none.yaml", steps=10)
    assert err.value.field == "world_file"
    with pytest.raises(ConfigError):
        run_dvw(tmp_path / "none.yaml", steps=0)
