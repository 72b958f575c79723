"""The baselines' shared helpers: REP 117 mapping, sectors, lane ahead, side-wall fit."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from strategies import LIDARS, segments_scan, straight_wall_scan

from wallfollow import LaserScan
from wallfollow.control.baselines.common import (
    P_PERIOD,
    BaselineParams,
    CachedController,
    canonical_angles,
    finish_command,
    fit_side_wall,
    front_clearance,
    nearest_known,
    sector_indices,
    sector_min,
    sector_trig,
    step_time,
    wall_side_ranges,
    wall_side_view,
    window_indices,
)
from wallfollow.errors import ConfigError

CALLS: list[float] = []


class _ProbeParams(BaselineParams):
    def to_vector(self):  # type: ignore[no-untyped-def]
        return np.array(self.common_vector(1.0))


def _probe_step(view, stamp_s, tables, params, state, out):  # type: ignore[no-untyped-def]
    CALLS.append(step_time(stamp_s, state, params[P_PERIOD]))
    finish_command(0.5, 0.25, 0, math.nan, params, out)


class _Probe(CachedController):
    """Counts how often the law runs and with which step time."""

    mode_names = ("probe",)
    kernel = staticmethod(_probe_step)

    def __init__(self, side: str = "right") -> None:
        super().__init__(_ProbeParams(side=side))

    def kernel_tables(self, angle_min_rad, angle_increment_rad, num_beams):  # type: ignore[no-untyped-def]
        return ()


class _View:
    """A scan's wall-side view with its canonical angles, as the kernels read it."""

    def __init__(self, scan: LaserScan, side: str = "right") -> None:
        self.ranges = wall_side_ranges(scan, 5.0)
        mirror = 1.0 if side == "right" else -1.0
        self.angles = canonical_angles(scan.angle_min_rad, scan.angle_increment_rad, scan.num_beams, mirror)

    def sector_min(self, lo: float, hi: float) -> float:
        return sector_min(self.ranges, sector_indices(self.angles, lo, hi))

    def nearest_known(self, centre: float, half: float) -> float:
        return nearest_known(self.ranges, window_indices(self.angles, centre, half))

    def front_clearance(self, half_width: float) -> float:
        trig = sector_trig(self.angles, -0.5 * math.pi + 1e-9, 0.5 * math.pi - 1e-9)
        return front_clearance(self.ranges, *trig, half_width, 5.0)

    def fit(self, lo: float, hi: float, max_range: float):  # type: ignore[no-untyped-def]
        return fit_side_wall(self.ranges, *sector_trig(self.angles, lo, hi), min(max_range, 5.0), 3)


def test_rep117_mapping() -> None:
    r = np.array([1.0, math.inf, -math.inf, math.nan, 0.01, 40.0, 7.0, 0.5])
    scan = LaserScan(0.0, 0.1, r, range_min_m=0.05, range_max_m=30.0)
    out = wall_side_ranges(scan, cap_m=5.0)
    expected = [1.0, 5.0, 0.05, math.nan, math.nan, math.nan, 5.0, 0.5]
    np.testing.assert_array_equal(out, expected)
    looped = np.empty(r.size)
    wall_side_view(r, 0.05, 30.0, 5.0, looped)  # the compiled path's loop: the same map
    np.testing.assert_array_equal(looped, expected)


def test_view_angles_are_mirrored_for_a_left_wall() -> None:
    scan = straight_wall_scan(0.8, 0.0, "right", range_max_m=5.0)
    right = _View(scan, "right")
    left = _View(scan, "left")
    np.testing.assert_allclose(left.angles, -right.angles)
    # The wall is on the right: canonical -90 deg reads 0.8 for the right follower
    # and nothing (cap) for the left one.
    assert right.sector_min(-math.pi / 2 - 0.01, -math.pi / 2 + 0.01) == pytest.approx(0.8)
    assert left.sector_min(-math.pi / 2 - 0.01, -math.pi / 2 + 0.01) == 5.0


def test_sector_min_skips_unknown_and_reads_nan_when_all_unknown() -> None:
    r = np.full(360, math.nan)
    r[10] = 2.0
    scan = LaserScan(-math.pi, math.radians(1.0), r, 0.05, 5.0)
    view = _View(scan)
    assert view.sector_min(-math.pi, -math.pi + math.radians(20)) == 2.0
    assert math.isnan(view.sector_min(0.0, 1.0))
    assert math.isnan(view.nearest_known(0.0, 0.1))


def test_nearest_known_reads_the_beam_or_its_nearest_known_neighbour() -> None:
    scan = straight_wall_scan(0.8, 0.0, range_max_m=5.0)
    view = _View(scan)
    assert view.nearest_known(-math.pi / 2, math.radians(1.0)) == 0.8
    r = scan.ranges_m.copy()
    i = scan.beam_index(-math.pi / 2)
    assert i is not None
    r[i] = math.nan
    r[i - 1] = math.nan
    view = _View(LaserScan(scan.angle_min_rad, scan.angle_increment_rad, r, 0.0, 5.0))
    expected = 0.8 / math.cos(math.radians(1.0))
    assert view.nearest_known(-math.pi / 2, math.radians(1.0)) == pytest.approx(expected)
    assert math.isnan(view.nearest_known(-math.pi / 2, math.radians(0.5)))


@pytest.mark.parametrize("lidar", list(LIDARS))
def test_front_clearance_finds_the_wall_ahead_in_the_lane(lidar: str) -> None:
    # A wall across the path 2 m ahead, a side wall at 0.3 m (outside a 0.25 m lane).
    scan = segments_scan([[2.0, -3.0, 2.0, 3.0], [-3.0, -0.3, 1.9, -0.3]], lidar, range_max_m=30.0)
    assert _View(scan).front_clearance(0.25) == pytest.approx(2.0, abs=1e-9)
    # Nothing ahead within the cap: the cap.
    open_scan = segments_scan([[-3.0, -0.8, 3.0, -0.8]], lidar, range_max_m=30.0)
    assert _View(open_scan).front_clearance(0.25) == 5.0


def test_front_clearance_unknown_front_is_blocked() -> None:
    scan = LaserScan(-math.pi, math.radians(1.0), np.full(360, math.nan), 0.05, 5.0)
    assert _View(scan).front_clearance(0.25) == 0.0


@settings(max_examples=100, deadline=None)
@given(st.floats(0.3, 2.0), st.floats(-0.8, 0.8), st.sampled_from(["paper", "270-quarter-degree", "clockwise"]))
def test_fit_side_wall_recovers_distance_and_angle(distance: float, angle: float, lidar: str) -> None:
    scan = straight_wall_scan(distance, angle, "right", lidar, range_max_m=30.0)
    ok, wall_d, wall_angle, _, residual = _View(scan).fit(-math.radians(150), -math.radians(30), 30.0)
    assert ok
    assert wall_d == pytest.approx(distance, abs=1e-9)
    assert wall_angle == pytest.approx(angle, abs=1e-9)
    assert residual < 1e-6  # from the scatter eigenvalue: sqrt of a rounding error


def test_fit_side_wall_needs_points() -> None:
    scan = straight_wall_scan(0.8, 0.0, "right", range_max_m=5.0)
    assert not _View(scan).fit(math.radians(30), math.radians(150), 5.0)[0]  # left: empty


def test_same_scan_returns_the_cached_command_and_dt_from_stamps() -> None:
    probe = _Probe()
    CALLS.clear()
    lid = LIDARS["paper"]
    r = straight_wall_scan(0.8, 0.0).ranges_m
    s1 = LaserScan(lid.angle_min_rad, lid.increment_rad, r, 0.0, 30.0, stamp_s=1.0)
    s2 = LaserScan(lid.angle_min_rad, lid.increment_rad, r, 0.0, 30.0, stamp_s=1.25)
    c1 = probe.compute_command(s1)
    assert probe.compute_command(s1) is c1
    probe.compute_command(s2)
    assert pytest.approx(0.25) == CALLS[1] and CALLS == [0.1, CALLS[1]]
    probe.reset()
    probe.compute_command(s2)
    assert CALLS[-1] == 0.1
    # Canonical w is mirrored into the command, the wheel speeds use the axle.
    cmd = _Probe("left").compute_command(s1)
    assert cmd.w_radps == -0.25
    assert cmd.v_right_mps - cmd.v_left_mps == pytest.approx(-0.25 * 0.3)


def test_side_is_checked_and_a_right_wall_is_the_canonical_frame() -> None:
    scan = straight_wall_scan(0.8, 0.0, "right", range_max_m=5.0)
    raw = (scan.angles_rad() + math.pi) % (2.0 * math.pi) - math.pi
    np.testing.assert_array_equal(_View(scan, "right").angles, raw)  # mirror +1
    np.testing.assert_array_equal(_View(scan, "left").angles, -raw)  # mirror -1
    for bad in ("both", "RIGHT", None, -1.0):
        with pytest.raises(ConfigError) as info:
            BaselineParams(side=bad)  # type: ignore[arg-type]
        assert info.value.field == "side"
