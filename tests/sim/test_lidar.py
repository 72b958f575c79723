"""Tests for wallfollow.sim.lidar: hand-computed geometry, kernel == numpy reference,
Hypothesis properties (range bounds, rotation/translation invariance), noise and
dropouts, parameters, and the golden scans of scene 1 (``tests/golden/make_scans.py``)."""

from __future__ import annotations

import json
import math
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from numba import njit

from wallfollow import LaserScan
from wallfollow.errors import ConfigError
from wallfollow.sim.geometry import min_distance_to_walls
from wallfollow.sim.lidar import (
    _ATAN2_ERR_RAD,
    Lidar,
    LidarParams,
    _fast_atan2,
    _fast_atan2_select,
    beam_directions,
    cast_ranges,
    cast_ranges_batch,
    cast_ranges_dirs,
    finish_ranges,
    finish_ranges_noisy,
    scan_ranges,
    sensor_origin,
    world_arrays,
)
from wallfollow.sim.lidar_reference import cast_ranges_reference, finish_ranges_reference
from wallfollow.sim.pose import Pose
from wallfollow.sim.world import World

GOLDEN = Path(__file__).resolve().parents[1] / "golden" / "scans_scene1.json"
DEG = math.pi / 180.0


def world(segments=(), circles=()) -> SimpleNamespace:
    """A minimal World: anything with ``segments`` (M, 4) and ``circles`` (K, 3)."""
    return SimpleNamespace(
        segments=np.asarray(segments, dtype=np.float64).reshape(-1, 4),
        circles=np.asarray(circles, dtype=np.float64).reshape(-1, 3),
    )


def true_ranges(w, pose, params: LidarParams | None = None) -> np.ndarray:
    return Lidar(params or LidarParams(range_min_m=0.0)).true_ranges(w, pose)


def beam(params: LidarParams, angle_rad: float) -> int:
    """Index of the beam at ``angle_rad`` (must be on a beam)."""
    k = (angle_rad - params.angle_min_rad) / params.angle_increment_rad
    k = round(k) % params.num_beams if params.is_full_circle else round(k)
    assert 0 <= k < params.num_beams
    return k


def reference(w, origin, params: LidarParams) -> np.ndarray:
    return cast_ranges_reference(
        w.segments,
        w.circles,
        *origin,
        params.angle_min_rad,
        params.angle_increment_rad,
        params.num_beams,
        params.range_max_m,
    )


# ====================================================================== geometry
def test_wall_ahead_at_known_distance() -> None:
    p = LidarParams(range_min_m=0.0)
    r = true_ranges(world([[2.0, -10.0, 2.0, 10.0]]), (0.0, 0.0, 0.0), p)
    for deg in (-60, -30, -9, 0, 5, 45, 60):
        assert r[beam(p, deg * DEG)] == pytest.approx(2.0 / math.cos(deg * DEG), abs=1e-12)
    # Beyond +-68.2 deg the hit is farther than 5 m; behind the sensor nothing at all.
    assert math.isinf(r[beam(p, 70 * DEG)])
    assert math.isinf(r[beam(p, 180 * DEG)])
    assert math.isinf(r[beam(p, -90 * DEG)])


def test_wall_at_known_angle_and_robot_yaw() -> None:
    # The line x + y = 3 is at distance 3/sqrt(2) along 45 degrees (world). The robot
    # faces +y (yaw 90 deg), so the normal is at -45 deg in the sensor frame.
    p = LidarParams(range_min_m=0.0)
    d = 3.0 / math.sqrt(2.0)
    r = true_ranges(world([[-5.0, 8.0, 8.0, -5.0]]), (0.0, 0.0, math.pi / 2), p)
    for deg in (-80, -45, -10, 0, 20):
        expected = d / math.cos((deg + 45) * DEG)
        got = r[beam(p, deg * DEG)]
        if expected <= 5.0:
            assert got == pytest.approx(expected, abs=1e-12)
        else:
            assert math.isinf(got)


def test_circle_ranges_and_tangent() -> None:
    p = LidarParams(range_min_m=0.0, num_beams=3600, angle_increment_rad=0.1 * DEG)
    r = true_ranges(world(circles=[[3.0, 0.0, 1.0]]), (0.0, 0.0, 0.0), p)
    assert r[beam(p, 0.0)] == pytest.approx(2.0, abs=1e-12)
    for deg in (-19.0, -10.0, 5.0, 19.0):
        th = deg * DEG
        expected = 3.0 * math.cos(th) - math.sqrt(1.0 - 9.0 * math.sin(th) ** 2)
        assert r[beam(p, th)] == pytest.approx(expected, abs=1e-12)
    assert math.isinf(r[beam(p, 19.6 * DEG)])  # asin(1/3) = 19.47 deg
    assert math.isinf(r[beam(p, 180.0 * DEG)])
    # Exactly tangent: the beam grazes the circle at the tangent point.
    q = LidarParams(range_min_m=0.0, num_beams=1, angle_min_rad=0.0)
    r = true_ranges(world(circles=[[3.0, 1.0, 1.0]]), (0.0, 0.0, 0.0), q)
    assert r[0] == pytest.approx(3.0, abs=1e-9)


def test_circle_centre_beyond_range_max_but_surface_within() -> None:
    p = LidarParams(range_min_m=0.0)
    r = true_ranges(world(circles=[[6.0, 0.0, 2.0]]), (0.0, 0.0, 0.0), p)
    assert r[beam(p, 0.0)] == pytest.approx(4.0, abs=1e-12)


def test_sensor_inside_circle_reads_zero_everywhere_and_too_close() -> None:
    w = world([[2.0, -1.0, 2.0, 1.0]], circles=[[0.1, 0.0, 0.5]])
    assert np.all(true_ranges(w, (0.0, 0.0, 0.0)) == 0.0)
    scan = Lidar().scan(w, (0.0, 0.0, 0.0))
    assert np.all(scan.ranges_m == -math.inf)
    assert not scan.valid_mask().any()


def test_sensor_inside_closed_polygon_sees_its_inner_faces() -> None:
    box = [[-1, -1, 1, -1], [1, -1, 1, 1], [1, 1, -1, 1], [-1, 1, -1, -1]]
    p = LidarParams(range_min_m=0.0)
    r = true_ranges(world(box), (0.0, 0.0, 0.0), p)
    assert r[beam(p, 0.0)] == pytest.approx(1.0)
    assert r[beam(p, 45 * DEG)] == pytest.approx(math.sqrt(2.0))
    assert r[beam(p, -180 * DEG)] == pytest.approx(1.0)


@pytest.mark.parametrize(
    "layout",
    [
        dict(angle_min_rad=-math.pi),  # the seam of the scan is behind the robot
        dict(angle_min_rad=0.0),  # the seam is straight ahead
        dict(angle_min_rad=math.pi, angle_increment_rad=-DEG),  # clockwise lidar
        dict(angle_min_rad=0.5 * DEG),  # no beam on the axes
    ],
)
def test_segment_across_the_seam(layout: dict) -> None:
    p = LidarParams(range_min_m=0.0, **layout)
    angles = p.angle_min_rad + p.angle_increment_rad * np.arange(p.num_beams)
    for yaw in (0.0, math.pi):  # the wall behind, then ahead, of the robot
        w = world([[-2.0, -1.0, -2.0, 1.0]])
        r = true_ranges(w, (0.0, 0.0, yaw), p)
        world_angle = (angles + yaw + math.pi) % (2 * math.pi) - math.pi
        facing = np.abs(np.abs(world_angle) - math.pi) < math.atan(0.5) - 1e-9
        expected = 2.0 / np.abs(np.cos(world_angle[facing]))
        np.testing.assert_allclose(r[facing], expected, atol=1e-12, rtol=0)
        assert np.all(np.isinf(r[~facing]))


def test_parallel_collinear_and_through_origin() -> None:
    p = LidarParams(range_min_m=0.0)
    ahead = beam(p, 0.0)
    # Parallel to beam 0, 1 m to the side: beam 0 never meets it.
    r = true_ranges(world([[1.0, 1.0, 4.0, 1.0]]), (0.0, 0.0, 0.0), p)
    assert math.isinf(r[ahead])
    assert r[beam(p, 45 * DEG)] == pytest.approx(math.sqrt(2.0))
    # Collinear with beam 0 (edge-on wall): beam 0 meets the near end point.
    r = true_ranges(world([[2.0, 0.0, 4.0, 0.0]]), (0.0, 0.0, 0.0), p)
    assert r[ahead] == pytest.approx(2.0, abs=1e-12)
    assert math.isinf(r[beam(p, 180 * DEG)])
    # A segment through the sensor: every non-parallel beam hits it at 0.
    r = true_ranges(world([[0.0, -1.0, 0.0, 1.0]]), (0.0, 0.0, 0.0), p)
    assert np.all(r == 0.0)
    # The sensor on the segment's line and inside it, beams along it: 0 too.
    r = true_ranges(world([[-1.0, 0.0, 1.0, 0.0]]), (0.0, 0.0, 0.0), p)
    assert np.all(r == 0.0)


def test_rays_through_end_points_hit_them() -> None:
    p = LidarParams(
        range_min_m=0.0, num_beams=8, angle_min_rad=0.0, angle_increment_rad=math.pi / 4
    )
    # Beam 1 (45 deg) passes exactly through the end point (1, 1); beam 0 crosses the
    # segment inside it; beam 2 (90 deg) misses.
    w = world([[1.0, -1.0, 1.0, 1.0]])
    r = true_ranges(w, (0.0, 0.0, 0.0), p)
    assert r[0] == pytest.approx(1.0)
    assert r[1] == pytest.approx(math.sqrt(2.0), abs=1e-12)
    assert r[7] == pytest.approx(math.sqrt(2.0), abs=1e-12)
    assert math.isinf(r[2]) and math.isinf(r[6])
    # The same with the segment's ends swapped and a far-away corner point.
    r2 = true_ranges(world([[1.0, 1.0, 1.0, -1.0]]), (0.0, 0.0, 0.0), p)
    np.testing.assert_array_equal(r, r2)


def test_nearest_of_several_and_long_segment_with_far_end_points() -> None:
    p = LidarParams(range_min_m=0.0)
    w = world([[3.0, -1.0, 3.0, 1.0], [2.0, -0.5, 2.0, 0.5], [4.0, -100.0, 4.0, 100.0]])
    r = true_ranges(w, (0.0, 0.0, 0.0), p)
    assert r[beam(p, 0.0)] == pytest.approx(2.0)
    assert r[beam(p, 15 * DEG)] == pytest.approx(3.0 / math.cos(15 * DEG))
    # Only the long wall (end points 100 m away, its middle at 4 m) is there.
    assert r[beam(p, 30 * DEG)] == pytest.approx(4.0 / math.cos(30 * DEG))


def test_zero_length_segment_and_zero_radius_circle_are_ignored() -> None:
    r = true_ranges(world([[1.0, 0.0, 1.0, 0.0]], [[2.0, 0.0, 0.0]]), (0.0, 0.0, 0.0))
    assert np.all(np.isinf(r))


def test_empty_world_reads_no_return() -> None:
    scan = Lidar().scan(world(), (0.0, 0.0, 0.0))
    assert np.all(scan.ranges_m == math.inf)
    scan = Lidar(LidarParams(no_return="range_max")).scan(world(), (0.0, 0.0, 0.0))
    assert np.all(scan.ranges_m == 5.0)


def test_partial_field_of_view() -> None:
    p = LidarParams.from_fov(270 * DEG, 0.25 * DEG, range_min_m=0.0)
    assert p.num_beams == 1081
    assert p.angle_min_rad == pytest.approx(-135 * DEG)
    assert p.angle_max_rad == pytest.approx(135 * DEG)
    assert not p.is_full_circle
    # A wall behind the robot is outside the view; a wall ahead is seen.
    w = world([[-2.0, -3.0, -2.0, 3.0], [3.0, -3.0, 3.0, 3.0]])
    r = true_ranges(w, (0.0, 0.0, 0.0), p)
    assert r[540] == pytest.approx(3.0)
    assert r[0] == pytest.approx(2.0 / math.cos(45 * DEG))  # -135 deg
    np.testing.assert_allclose(r, reference(w, (0.0, 0.0, 0.0), p), atol=1e-12, rtol=0)


# ====================================================================== range limits
def test_range_max_boundary_and_conventions() -> None:
    w = world([[5.0, -0.01, 5.0, 0.01], [-5.01, -0.01, -5.01, 0.01]])
    p = LidarParams()
    scan = Lidar(p).scan(w, (0.0, 0.0, 0.0))
    assert scan.range_at(0.0) == 5.0  # exactly at range_max: a measurement
    assert scan.range_at(math.pi) == math.inf  # just beyond: no return
    scan = Lidar(LidarParams(no_return="range_max")).scan(w, (0.0, 0.0, 0.0))
    assert scan.range_at(math.pi) == 5.0
    assert np.all(scan.ranges_m == 5.0)


def test_too_close_conventions() -> None:
    w = world([[0.1, -1.0, 0.1, 1.0], [-1.0, -0.15, 1.0, -0.15]])
    scan = Lidar().scan(w, (0.0, 0.0, 0.0))  # range_min 0.15 m
    assert scan.range_at(0.0) == -math.inf
    assert scan.range_at(-89 * DEG) == pytest.approx(0.15 / math.cos(1 * DEG))
    assert scan.range_min_m == 0.15
    assert Lidar(LidarParams(too_close="no_return")).scan(w, (0, 0, 0)).range_at(0.0) == math.inf
    q = LidarParams(too_close="no_return", no_return="range_max")
    assert Lidar(q).scan(w, (0, 0, 0)).range_at(0.0) == 5.0


def test_scan_metadata_and_stamp() -> None:
    p = LidarParams.from_fov(180 * DEG, 0.5 * DEG, range_max_m=8.0)
    scan = Lidar(p).scan(world([[1, -1, 1, 1]]), Pose(0.0, 0.0, 0.0), stamp_s=1.25)
    assert isinstance(scan, LaserScan)
    assert scan.metadata_key == (p.angle_min_rad, p.angle_increment_rad, 361)
    assert (scan.range_min_m, scan.range_max_m, scan.stamp_s) == (0.15, 8.0, 1.25)
    assert scan.range_at(0.0) == pytest.approx(1.0)


# ====================================================================== mount and pose
def test_mount_offset_is_respected() -> None:
    w = world([[3.0, -5.0, 3.0, 5.0], [-5.0, 2.0, 5.0, 2.0]], [[-2.0, -2.0, 0.5]])
    mount = dict(mount_x_m=0.2, mount_y_m=-0.1, mount_yaw_rad=math.pi / 2)
    mounted = Lidar(LidarParams(**mount))
    pose = (0.5, -0.3, 0.4)
    sensor = mounted.sensor_pose(pose)
    c, s = math.cos(0.4), math.sin(0.4)
    assert sensor.x == pytest.approx(0.5 + 0.2 * c + 0.1 * s)
    assert sensor.y == pytest.approx(-0.3 + 0.2 * s - 0.1 * c)
    assert sensor.yaw == pytest.approx(0.4 + math.pi / 2)
    np.testing.assert_array_equal(mounted.scan(w, pose).ranges_m, Lidar().scan(w, sensor).ranges_m)
    # A lidar 0.2 m forward reads a wall ahead 0.2 m closer.
    fwd = Lidar(LidarParams(mount_x_m=0.2)).scan(w, (0.0, 0.0, 0.0))
    assert fwd.range_at(0.0) == pytest.approx(2.8)


def test_pose_forms() -> None:
    w = world([[2.0, -1.0, 2.0, 1.0]])
    lidar = Lidar()
    a = lidar.scan(w, (0.0, 0.0, 0.0)).ranges_m
    np.testing.assert_array_equal(a, lidar.scan(w, Pose(0.0, 0.0, 0.0)).ranges_m)
    np.testing.assert_array_equal(a, lidar.scan(w, SimpleNamespace(x=0, y=0, yaw=0)).ranges_m)
    with pytest.raises(ValueError):
        lidar.scan(w, (0.0, 0.0))
    with pytest.raises(ValueError):
        lidar.scan(w, (math.nan, 0.0, 0.0))


def test_bad_world_is_a_clear_error() -> None:
    lidar = Lidar()
    with pytest.raises(ValueError, match="World"):
        lidar.scan(object(), (0, 0, 0))
    with pytest.raises(ValueError, match=r"\(M, 4\)"):
        lidar.scan(SimpleNamespace(segments=np.zeros((2, 3))), (0, 0, 0))
    with pytest.raises(ValueError, match=r"\(K, 3\)"):
        lidar.scan(SimpleNamespace(segments=np.zeros((1, 4)), circles=np.zeros(4)), (0, 0, 0))
    with pytest.raises(ValueError, match="finite"):
        lidar.scan(world([[0, 0, math.nan, 1]]), (0, 0, 0))
    seg, circ = world_arrays(SimpleNamespace(segments=[[0, 0, 1, 1]]))
    assert seg.shape == (1, 4) and circ.shape == (0, 3) and seg.flags.c_contiguous
    real = World(segments=np.array([[0.0, 0.0, 1.0, 1.0]]), circles=np.array([[3.0, 3.0, 1.0]]))
    seg, circ = world_arrays(real)
    assert seg is real.segments and circ is real.circles  # validated already: no copies


# ====================================================================== kernel API
def test_kernel_variants_agree_bit_for_bit() -> None:
    rng = np.random.default_rng(5)
    w = random_world(rng, 40, 6)
    p = LidarParams()
    bc, bs = beam_directions(p.angle_min_rad, p.angle_increment_rad, p.num_beams)
    origins = np.column_stack((rng.uniform(-3, 3, (20, 2)), rng.uniform(-4, 4, 20)))
    batch = np.empty((20, p.num_beams))
    cast_ranges_batch(
        w.segments, w.circles, origins, p.angle_min_rad, p.angle_increment_rad, bc, bs, 5.0, batch
    )
    one = np.empty(p.num_beams)
    two = np.empty(p.num_beams)
    for i, (x, y, yaw) in enumerate(origins):
        cast_ranges_dirs(
            w.segments,
            w.circles,
            x,
            y,
            yaw,
            p.angle_min_rad,
            p.angle_increment_rad,
            bc,
            bs,
            5.0,
            one,
        )
        cast_ranges(
            w.segments, w.circles, x, y, yaw, p.angle_min_rad, p.angle_increment_rad, 360, 5.0, two
        )
        np.testing.assert_array_equal(one, batch[i])
        np.testing.assert_array_equal(one, two)


@njit(cache=False)
def _compiled_caller(segments, circles, ox, oy, yaw, out):  # type: ignore[no-untyped-def]
    # The beam count as a run-time int: a literal 360 would make numba compile the kernel
    # (and beam_directions) once more, for the constant.
    cast_ranges(segments, circles, ox, oy, yaw, -math.pi, math.pi / 180.0, out.shape[0], 5.0, out)
    return out.min()


def test_kernel_callable_from_other_compiled_code() -> None:
    w = world([[2.0, -1.0, 2.0, 1.0]])
    out = np.empty(360)
    assert _compiled_caller(w.segments, w.circles, 0.0, 0.0, 0.0, out) == pytest.approx(2.0)


@pytest.mark.parametrize("noisy", [True, False])
def test_scan_ranges_matches_lidar_scan(noisy: bool) -> None:
    rng_world = np.random.default_rng(11)
    w = random_world(rng_world, 30, 4)
    noise = dict(noise_sigma_m=0.02, dropout_prob=0.05) if noisy else {}
    p = LidarParams(mount_x_m=0.1, mount_yaw_rad=0.2, range_max_m=6.0, **noise)
    lidar = Lidar(p)
    pose = (0.3, -0.2, 1.0)
    expected = lidar.scan(w, pose, np.random.default_rng(3)).ranges_m
    scratch, out = np.empty(p.num_beams), np.empty(p.num_beams)
    # Writeable directions, as compiled callers hold them: one numba signature fewer.
    bc, bs = np.array(lidar.beam_cos), np.array(lidar.beam_sin)
    scan_ranges(
        w.segments, w.circles, *pose, p.mount_x_m, p.mount_y_m, p.mount_yaw_rad,
        p.angle_min_rad, p.angle_increment_rad, bc, bs,
        p.range_min_m, p.range_max_m, p.noise_sigma_m, p.dropout_prob,
        p.no_return_value, p.too_close_value, np.random.default_rng(3), scratch, out,
    )  # fmt: skip
    np.testing.assert_array_equal(out, expected)
    assert tuple(sensor_origin(*pose, 0.1, 0.0, 0.2)) == tuple(lidar.sensor_pose(pose))


def test_fast_atan2_error_bound() -> None:
    @njit(cache=False)
    def many(y, x):  # type: ignore[no-untyped-def]
        out = np.empty(y.size)
        for i in range(y.size):
            out[i] = _fast_atan2(y[i], x[i])
        return out

    theta = np.linspace(-math.pi, math.pi, 200_001)
    radius = np.random.default_rng(0).uniform(1e-3, 1e3, theta.size)
    y, x = radius * np.sin(theta), radius * np.cos(theta)
    err = (many(y, x) - np.arctan2(y, x) + math.pi) % (2 * math.pi) - math.pi
    assert np.abs(err).max() < _ATAN2_ERR_RAD
    assert many(np.zeros(1), np.zeros(1))[0] == 0.0


def test_the_select_atan2_is_the_branch_atan2() -> None:
    """The vectorised windows pass uses ``_fast_atan2_select``, the one-segment code
    ``_fast_atan2``: the same floats, so both pick the same beams."""

    @njit(cache=False)
    def both(y, x):  # type: ignore[no-untyped-def]
        a, b = np.empty(y.size), np.empty(y.size)
        for i in range(y.size):
            a[i] = _fast_atan2(y[i], x[i])
            b[i] = _fast_atan2_select(y[i], x[i])
        return a, b

    rng = np.random.default_rng(1)
    axis = np.array([0.0, -0.0, 1.0, -1.0, 1e-300, -1e-300])
    y = np.concatenate((rng.normal(0.0, 5.0, 50_000), np.repeat(axis, axis.size)))
    x = np.concatenate((rng.normal(0.0, 5.0, 50_000), np.tile(axis, axis.size)))
    a, b = both(y, x)
    assert a.tobytes() == b.tobytes()


# ====================================================================== Hypothesis
coord = st.floats(-8.0, 8.0, allow_nan=False, allow_infinity=False)


@st.composite
def worlds(draw, max_segments: int = 25, max_circles: int = 4) -> SimpleNamespace:  # type: ignore[no-untyped-def]
    segs = draw(st.lists(st.tuples(coord, coord, coord, coord), max_size=max_segments))
    circs = draw(
        st.lists(
            st.tuples(coord, coord, st.floats(0.05, 2.0, allow_nan=False)), max_size=max_circles
        )
    )
    return world(segs, circs)


layouts = st.sampled_from(
    [
        LidarParams(range_min_m=0.0),
        LidarParams(range_min_m=0.0, angle_min_rad=0.0, range_max_m=3.0),
        LidarParams(range_min_m=0.0, angle_min_rad=math.pi, angle_increment_rad=-DEG),
        LidarParams.from_fov(270 * DEG, 0.25 * DEG, range_min_m=0.0, range_max_m=10.0),
        LidarParams(range_min_m=0.0, num_beams=7, angle_min_rad=-1.0, angle_increment_rad=0.85),
    ]
)
poses = st.tuples(coord, coord, st.floats(-7.0, 7.0, allow_nan=False))


def random_world(rng: np.random.Generator, m: int, k: int) -> SimpleNamespace:
    circles = np.column_stack((rng.uniform(-6, 6, (k, 2)), rng.uniform(0.1, 1.0, k)))
    return world(rng.uniform(-6, 6, (m, 4)), circles)


def assert_same_ranges(  # type: ignore[no-untyped-def]
    a: np.ndarray, b: np.ndarray, tol: float, range_max: float, w=None, origin=None, params=None
) -> None:
    """``a == b`` within ``tol`` where both are hits, and the same no-hit pattern, except
    where the range function is discontinuous or ill-conditioned (``ill_conditioned``):
    a hit within 1e-9 of range_max may be a miss in the other; so may a beam nearly
    tangent to a circle (``t = p - sqrt(h)`` amplifies rounding), and there, as on a
    beam grazing a segment (the hit moves by rounding / sine), the ranges may differ by
    up to 1e-5 m; beams on the 1e-9 m end-point tolerance are not compared."""
    skip = tangent = grazing = np.zeros(a.shape, dtype=bool)
    if w is not None:
        skip, tangent, grazing = ill_conditioned(w, origin, params)
    fa, fb = np.isfinite(a), np.isfinite(b)
    only = (fa ^ fb) & ~tangent & ~skip
    edge = np.where(fa, a, b)[only]
    assert np.all(np.abs(edge - range_max) <= 1e-9), (np.flatnonzero(only), a[only], b[only])
    both = fa & fb & ~skip
    tols = np.where(tangent | grazing, max(tol, 1e-5), tol)
    with np.errstate(invalid="ignore"):
        bad = both & (np.abs(a - b) > tols)
    assert not bad.any(), (np.flatnonzero(bad), a[bad], b[bad])


def clearance(w, origin) -> float:  # type: ignore[no-untyped-def]
    """Distance in metres from the sensor to the nearest segment or circle surface."""
    return min_distance_to_walls(origin[0], origin[1], w.segments, w.circles)


def ill_conditioned(w, origin, params: LidarParams):  # type: ignore[no-untyped-def]
    """Beam masks ``(skip, tangent, grazing)``: beams whose line passes an end point at
    0.25e-9..4e-9 m (on the caster's 1e-9 m tolerance, where rounding decides), beams
    within a relative 1e-5 of a circle's tangent, beams at less than 1e-4 rad to a
    segment. Hypothesis finds all three: it tries the module's own constants."""
    n = params.num_beams
    ang = origin[2] + params.angle_min_rad + params.angle_increment_rad * np.arange(n)
    c, s = np.cos(ang), np.sin(ang)
    qx = w.circles[:, 0:1] - origin[0]
    qy = w.circles[:, 1:2] - origin[1]
    r = w.circles[:, 2:3]
    tangent = (np.abs(np.abs(qx * s - qy * c) - r) <= 1e-5 * (1.0 + r)).any(axis=0)
    ends = np.vstack((w.segments[:, 0:2], w.segments[:, 2:4]))
    ex = ends[:, 0:1] - origin[0]
    ey = ends[:, 1:2] - origin[1]
    side = np.abs(c * ey - s * ex)
    skip = ((side >= 0.25e-9) & (side <= 4e-9)).any(axis=0)
    dx = (w.segments[:, 2] - w.segments[:, 0])[:, None]
    dy = (w.segments[:, 3] - w.segments[:, 1])[:, None]
    with np.errstate(invalid="ignore", divide="ignore"):
        sine = np.abs(c * dy - s * dx) / np.hypot(dx, dy)
    grazing = (sine < 1e-4).any(axis=0)
    return skip, tangent, grazing


@settings(max_examples=150, deadline=None)
@given(w=worlds(), pose=poses, params=layouts)
def test_kernel_agrees_with_numpy_reference(w, pose, params: LidarParams) -> None:
    lidar = Lidar(params)
    origin = tuple(lidar.sensor_pose(pose))
    # Not right at the 1e-9 m touching tolerance, where the two frames' rounding differs.
    assume(not 0.5e-9 <= clearance(w, origin) <= 2e-9)
    fast = lidar.true_ranges(w, pose)
    ref = reference(w, origin, params)
    assert_same_ranges(fast, ref, 1e-6, params.range_max_m, w, origin, params)


def test_kernel_agrees_with_reference_on_dense_random_worlds() -> None:
    rng = np.random.default_rng(2024)
    for params in (LidarParams(range_min_m=0.0), LidarParams.from_fov(4.0, 0.004, range_max_m=8.0)):
        lidar = Lidar(params)
        for _ in range(60):
            w = random_world(rng, int(rng.integers(1, 120)), int(rng.integers(0, 8)))
            pose = (*rng.uniform(-5, 5, 2), rng.uniform(-4, 4))
            ref = reference(w, tuple(lidar.sensor_pose(pose)), params)
            assert_same_ranges(lidar.true_ranges(w, pose), ref, 1e-6, params.range_max_m)


@settings(max_examples=100, deadline=None)
@given(
    w=worlds(),
    pose=poses,
    params=st.sampled_from(
        [
            LidarParams(),
            LidarParams(no_return="range_max", too_close="no_return", range_min_m=0.5),
            LidarParams(noise_sigma_m=0.3, dropout_prob=0.2, range_min_m=0.3),
            LidarParams(noise_sigma_m=0.05, no_return="range_max", range_max_m=2.0),
        ]
    ),
    seed=st.integers(0, 2**32 - 1),
)
def test_every_range_is_a_measurement_or_a_flag(w, pose, params: LidarParams, seed: int) -> None:
    scan = Lidar(params).scan(w, pose, np.random.default_rng(seed))
    r = scan.ranges_m
    flags = {params.no_return_value, params.too_close_value}
    measured = (r >= params.range_min_m) & (r <= params.range_max_m)
    assert np.all(measured | np.isin(r, list(flags)))
    assert not np.isnan(r).any()


@settings(max_examples=150, deadline=None)
@given(
    w=worlds(),
    pose=poses,
    params=layouts,
    angle=st.floats(-math.pi, math.pi, allow_nan=False),
    shift=st.tuples(st.floats(-50.0, 50.0), st.floats(-50.0, 50.0)),
    pivot=st.tuples(coord, coord),
)
def test_moving_world_and_pose_together_leaves_ranges_unchanged(
    w, pose, params: LidarParams, angle: float, shift, pivot
) -> None:
    c, s = math.cos(angle), math.sin(angle)

    def move(x, y):  # type: ignore[no-untyped-def]
        dx, dy = x - pivot[0], y - pivot[1]
        return pivot[0] + c * dx - s * dy + shift[0], pivot[1] + s * dx + c * dy + shift[1]

    seg = w.segments.copy()
    seg[:, 0], seg[:, 1] = move(w.segments[:, 0], w.segments[:, 1])
    seg[:, 2], seg[:, 3] = move(w.segments[:, 2], w.segments[:, 3])
    circ = w.circles.copy()
    circ[:, 0], circ[:, 1] = move(w.circles[:, 0], w.circles[:, 1])
    moved_pose = (*move(pose[0], pose[1]), pose[2] + angle)
    lidar = Lidar(params)
    origin = tuple(lidar.sensor_pose(pose))
    # A sensor touching an obstacle (unit-tested above) sits on the tolerance boundaries.
    assume(clearance(w, origin) > 1e-6)
    before = lidar.true_ranges(w, pose)
    after = lidar.true_ranges(world(seg, circ), moved_pose)
    assert_same_ranges(before, after, 1e-9, params.range_max_m, w, origin, params)


# ====================================================================== noise and dropouts
NOISY = LidarParams(noise_sigma_m=0.05, dropout_prob=0.1)
ROOM = world([[-3, -2, 3, -2], [3, -2, 3, 2], [3, 2, -3, 2], [-3, 2, -3, -2]], [[1.0, 0.5, 0.3]])


def test_noisy_lidar_needs_an_rng() -> None:
    with pytest.raises(ValueError, match="rng"):
        Lidar(NOISY).scan(ROOM, (0, 0, 0))
    with pytest.raises(TypeError, match="Generator"):
        Lidar(NOISY).scan(ROOM, (0, 0, 0), np.random.RandomState(0))  # type: ignore[arg-type]


def test_noise_reproducible_with_the_same_seed_and_absent_without() -> None:
    lidar = Lidar(NOISY)
    a = lidar.scan(ROOM, (0, 0, 0.3), np.random.default_rng(7)).ranges_m
    b = lidar.scan(ROOM, (0, 0, 0.3), np.random.default_rng(7)).ranges_m
    c = lidar.scan(ROOM, (0, 0, 0.3), np.random.default_rng(8)).ranges_m
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a, c)
    clean = Lidar(LidarParams()).scan(ROOM, (0, 0, 0.3)).ranges_m
    assert not np.array_equal(a, clean)
    # A noise-free lidar ignores (and does not advance) a generator passed in.
    rng = np.random.default_rng(7)
    np.testing.assert_array_equal(Lidar().scan(ROOM, (0, 0, 0.3), rng).ranges_m, clean)
    assert rng.random() == np.random.default_rng(7).random()


def test_noise_statistics_clipping_and_dropouts() -> None:
    p = LidarParams(noise_sigma_m=0.05, range_min_m=0.15)
    lidar = Lidar(p)
    rng = np.random.default_rng(1)
    true_m = lidar.true_ranges(ROOM, (0, 0, 0))
    errs = np.concatenate([lidar.scan(ROOM, (0, 0, 0), rng).ranges_m - true_m for _ in range(50)])
    assert np.isfinite(errs).all()  # every beam of the room hits something
    assert abs(errs.mean()) < 0.003 and abs(errs.std() / 0.05 - 1.0) < 0.03
    # A hit near range_max with huge noise stays a measurement, clipped.
    wide = Lidar(LidarParams(noise_sigma_m=10.0))
    r = wide.scan(ROOM, (0, 0, 0), rng).ranges_m
    assert np.all((r >= 0.15) & (r <= 5.0))
    assert np.any(r == 5.0) and np.any(r == 0.15)
    # Dropouts read "no return" at about the configured rate.
    drop = Lidar(LidarParams(dropout_prob=0.25, no_return="range_max"))
    r = np.concatenate([drop.scan(ROOM, (0, 0, 0), rng).ranges_m for _ in range(40)])
    clean = np.tile(Lidar().scan(ROOM, (0, 0, 0)).ranges_m, 40)
    dropped = r != clean
    assert np.all(r[dropped] == 5.0)
    assert abs(dropped.mean() - 0.25) < 0.02


def test_numba_draws_equal_numpy_draws() -> None:
    # finish_ranges_noisy (compiled) and finish_ranges_reference (numpy, vectorised
    # draws) agree bit for bit: numba's Generator methods draw what numpy's draw.
    true_m = Lidar().true_ranges(ROOM, (0.5, 0.2, 1.0))
    true_m[::17] = math.inf
    true_m[5] = 0.1
    for p in (NOISY, LidarParams(noise_sigma_m=0.2), LidarParams(dropout_prob=0.5), LidarParams()):
        for bitgen in (np.random.PCG64, np.random.Philox, np.random.SFC64):
            fast_rng, ref_rng = np.random.Generator(bitgen(9)), np.random.Generator(bitgen(9))
            out = np.empty_like(true_m)
            finish_ranges_noisy(
                true_m, p.range_min_m, p.range_max_m, p.noise_sigma_m, p.dropout_prob,
                p.no_return_value, p.too_close_value, fast_rng, out,
            )  # fmt: skip
            np.testing.assert_array_equal(out, finish_ranges_reference(true_m, p, ref_rng))
            assert fast_rng.random() == ref_rng.random()  # both advanced alike
    plain = np.empty_like(true_m)
    finish_ranges(true_m, 0.15, 5.0, math.inf, -math.inf, plain)
    np.testing.assert_array_equal(plain, finish_ranges_reference(true_m, LidarParams()))


# ====================================================================== parameters
def test_defaults_are_the_paper_sensor() -> None:
    p = LidarParams.paper_sensor()
    assert p == LidarParams()
    assert (p.num_beams, p.range_max_m, p.rate_hz) == (360, 5.0, 5.5)
    assert p.angle_increment_rad == pytest.approx(DEG)
    assert p.is_full_circle and p.scan_period_s == pytest.approx(1 / 5.5)
    assert (p.no_return_value, p.too_close_value) == (math.inf, -math.inf)
    assert LidarParams.paper_sensor(range_max_m=8.0).range_max_m == 8.0
    assert LidarParams.from_fov(2 * math.pi, DEG).num_beams == 360


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        (dict(num_beams=0), "num_beams"),
        (dict(num_beams=2.5), "num_beams"),
        (dict(num_beams=True), "num_beams"),
        (dict(angle_increment_rad=0.0), "angle_increment_rad"),
        (dict(num_beams=361), "angle_increment_rad"),
        (dict(angle_min_rad=math.nan), "angle_min_rad"),
        (dict(range_min_m=-0.1), "range_min_m"),
        (dict(range_max_m=0.1), "range_max_m"),
        (dict(range_max_m=math.inf), "range_max_m"),
        (dict(mount_x_m="front"), "mount_x_m"),
        (dict(noise_sigma_m=-0.01), "noise_sigma_m"),
        (dict(dropout_prob=1.5), "dropout_prob"),
        (dict(no_return="zero"), "no_return"),
        (dict(too_close="0"), "too_close"),
        (dict(rate_hz=0.0), "rate_hz"),
    ],
)
def test_bad_params_name_the_field(kwargs: dict, field: str) -> None:
    with pytest.raises(ConfigError) as err:
        LidarParams(**kwargs)
    assert err.value.field == field


def test_params_are_frozen() -> None:
    with pytest.raises(AttributeError):
        LidarParams().range_max_m = 3.0  # type: ignore[misc]


def test_from_fov_errors() -> None:
    with pytest.raises(ConfigError, match="whole number") as err:
        LidarParams.from_fov(math.radians(100), math.radians(0.7))
    assert err.value.field == "resolution_rad"
    with pytest.raises(ConfigError) as err:
        LidarParams.from_fov(7.0, 0.1)
    assert err.value.field == "fov_rad"


def test_from_dict_degrees_fov_and_errors() -> None:
    p = LidarParams.from_dict(
        {"angle_min_deg": -90, "angle_increment_deg": 0.5, "num_beams": 361, "mount_yaw_deg": 180}
    )
    assert p.angle_min_rad == pytest.approx(-math.pi / 2)
    assert p.mount_yaw_rad == pytest.approx(math.pi)
    q = LidarParams.from_dict({"fov_deg": 270, "resolution_deg": 0.25, "range_max_m": 30})
    assert q.num_beams == 1081 and q.range_max_m == 30.0
    assert LidarParams.from_dict({}) == LidarParams()
    cases = [
        ({"range_max": 5}, "range_max"),
        ({"angle_min_deg": 0, "angle_min_rad": 0}, "angle_min_deg"),
        ({"fov_deg": 270}, "resolution_deg"),
        ({"fov_deg": 270, "resolution_deg": 1, "num_beams": 271}, "num_beams"),
        ({"fov_deg": 100, "resolution_deg": 0.7}, "resolution_deg"),
        ({"resolution_deg": 1}, "resolution_deg"),
        ({"mount_yaw_deg": "left"}, "mount_yaw_deg"),
        ({"no_return": "nan"}, "no_return"),
    ]
    for data, field in cases:
        with pytest.raises(ConfigError) as err:
            LidarParams.from_dict(data, source="robot.yaml")
        assert (err.value.source, err.value.field) == ("robot.yaml", field), data
    with pytest.raises(ConfigError):
        LidarParams.from_dict([1, 2])  # type: ignore[arg-type]


# ====================================================================== golden scans
def _golden() -> dict:
    with GOLDEN.open() as f:
        return json.load(f)


def test_golden_world_is_the_current_scene1() -> None:
    from wallfollow.sim.world_loader import load_world

    data = _golden()
    w = load_world(data["world"])
    msg = "scene1 changed: regenerate with `python tests/golden/make_scans.py` and review the diff"
    np.testing.assert_array_equal(w.segments, np.array(data["segments"]).reshape(-1, 4), msg)
    np.testing.assert_array_equal(w.circles, np.array(data["circles"]).reshape(-1, 3), msg)


def test_golden_scans() -> None:
    data = _golden()
    w = world(data["segments"], data["circles"])
    assert len(data["cases"]) >= 5
    for case in data["cases"]:
        params = LidarParams.from_dict(case["lidar"])
        got = Lidar(params).scan(w, case["pose"]).ranges_m
        want = np.array(case["ranges_m"], dtype=np.float64)
        np.testing.assert_array_equal(np.isinf(got), np.isinf(want), case["label"])
        np.testing.assert_allclose(got, want, atol=1e-9, rtol=0, err_msg=case["label"])
