"""DVW on a 5 m lidar's no-return readings: ``range_max`` (IR-SIM and many drivers) and
+inf. Eq. (1) keeps a wall beam only when ``r < fit_range_m`` (5 m), so a reading of
exactly 5.0 m is no wall point, whichever way the lidar spells "nothing there"."""

from __future__ import annotations

import math

import numpy as np
import pytest
import strategies

from wallfollow import DVWController, DVWParams, LaserScan

RANGE_MAX_M = 5.0
# The corridor start in robot frame: right wall 0.8 m away (y = -0.8), left wall 2.2 m
# away (y = +2.2), both running 60 m ahead and 5 m behind, parallel to the heading.
CORRIDOR_SEGMENTS = [[-5.0, -0.8, 60.0, -0.8], [-5.0, 2.2, 60.0, 2.2]]


def _corridor_scan(no_return: float) -> LaserScan:
    return strategies.segments_scan(
        CORRIDOR_SEGMENTS, "paper", range_min_m=0.15, range_max_m=RANGE_MAX_M, no_return=no_return
    )


def _numbers(scan: LaserScan) -> tuple[float, ...]:
    cmd = DVWController(DVWParams(side="right")).compute_command(scan)
    assert cmd.wall is not None
    return (cmd.wall.num_points, cmd.wall.angle_rad, cmd.wall.distance_m, cmd.v_mps, cmd.w_radps)


def test_the_corridor_scan_has_no_returns_on_wall_beams() -> None:
    # The 0, -4.5, -6 and -9 degree beams reach the right wall beyond 5 m (0.8 / sin 9deg
    # = 5.11 m): the scan itself must carry exactly those as no-return readings.
    scan = _corridor_scan(RANGE_MAX_M)
    for deg in (0.0, -4.5, -6.0, -9.0):
        assert scan.ranges_m[scan.beam_index(math.radians(deg))] == RANGE_MAX_M
    for deg in (-18.0, -45.0, -60.0, -90.0):
        r = scan.ranges_m[scan.beam_index(math.radians(deg))]
        assert r == pytest.approx(0.8 / math.sin(math.radians(-deg)))


@pytest.mark.parametrize("no_return", [RANGE_MAX_M, math.inf], ids=["range_max", "inf"])
def test_no_return_readings_are_not_wall_points(no_return: float) -> None:
    n, theta_rad, d_m, v_mps, w_radps = _numbers(_corridor_scan(no_return))
    # Only the -18, -45, -60 and -90 degree beams hit the wall inside 5 m; the line fit
    # through them is the wall itself: parallel, 0.8 m, the set distance, so no turn.
    assert n == 4
    assert theta_rad == pytest.approx(0.0, abs=1e-12)
    assert d_m == pytest.approx(0.8, abs=1e-12)
    assert w_radps == pytest.approx(0.0, abs=1e-12)
    assert v_mps > 0.0


def test_range_max_and_inf_no_returns_give_the_same_command() -> None:
    assert _numbers(_corridor_scan(RANGE_MAX_M)) == _numbers(_corridor_scan(math.inf))


def test_a_real_return_at_exactly_the_fit_range_is_not_a_wall_point() -> None:
    # An 8 m lidar: 5.0 m is a measurement there, but eq. (1) wants r < 5 m. Put the
    # -90 degree beam's reading at exactly 5.0 on a wall 0.8 m away elsewhere: the fit
    # uses the other beams only and still finds the wall.
    scan = _corridor_scan(math.inf)
    ranges = np.array(scan.ranges_m, dtype=np.float64)
    ranges[scan.beam_index(math.radians(-90.0))] = 5.0
    long_scan = LaserScan(scan.angle_min_rad, scan.angle_increment_rad, ranges, 0.15, 8.0)
    n, theta_rad, d_m, _, _ = _numbers(long_scan)
    assert n == 3
    assert theta_rad == pytest.approx(0.0, abs=1e-12)
    assert d_m == pytest.approx(0.8, abs=1e-12)
