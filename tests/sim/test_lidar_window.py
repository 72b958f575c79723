"""wallfollow.sim.lidar's beam windows leave out no beam that can hit: the kernels
(``cast_ranges_dirs``, ``cast_ranges_grid``) give bit for bit the ranges of a cast that
tests every beam against every obstacle the kernel does not skip, in the same frame with
the same formulas, on the cases where a window's edge decides: beams exactly on segment
end points (and on the 1e-9 m tolerance around them), end points at the -pi/+pi seam and
at the first and last beam, beams along a segment (grazing), circles tangent to a beam,
and a sensor all but touching a segment."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from numba import njit

from wallfollow.sim.lidar import (
    _INSIDE,
    _SKIP,
    EPS_T_M,
    LidarParams,
    _circle_beams,
    _circle_in_sensor_frame,
    _circle_window,
    _segment_beams,
    _segment_in_sensor_frame,
    _segment_window,
    beam_directions,
    cast_ranges_dirs,
    cast_ranges_grid,
)
from wallfollow.sim.lidar_grid import build_lidar_grid

DEG = math.pi / 180.0
LAYOUTS = [
    LidarParams(),
    LidarParams(angle_min_rad=0.0, range_max_m=3.0),
    LidarParams(angle_min_rad=math.pi, angle_increment_rad=-DEG),
    LidarParams.from_fov(270 * DEG, 0.25 * DEG, range_max_m=10.0),
    LidarParams(num_beams=7, angle_min_rad=-1.0, angle_increment_rad=0.85),
    LidarParams(num_beams=100, angle_min_rad=0.37, angle_increment_rad=0.0123, range_max_m=12.0),
]


@njit(cache=False, error_model="numpy")
def every_beam(segments, circles, ox, oy, yaw, angle_min, inc, beam_cos, beam_sin, rmax, out):  # type: ignore[no-untyped-def]
    """``cast_ranges_dirs`` with every beam tested against every obstacle its cull keeps
    (``_SKIP``, ``_INSIDE``), instead of the beams of the obstacle's window."""
    n = beam_cos.shape[0]
    out[:] = math.inf
    cy, sy = math.cos(yaw), math.sin(yaw)
    inv_inc, forward = 1.0 / abs(inc), inc > 0.0
    for j in range(segments.shape[0]):
        ax, ay, bx, by = _segment_in_sensor_frame(segments, j, ox, oy, cy, sy)
        kind = _segment_window(ax, ay, bx, by, rmax * rmax, angle_min, inv_inc, forward)[0]
        if kind != _SKIP:
            _segment_beams(ax, ay, bx, by, 0, n - 1, beam_cos, beam_sin, out)
    for j in range(circles.shape[0]):
        qx, qy, r = _circle_in_sensor_frame(circles, j, ox, oy, cy, sy)
        kind = _circle_window(qx, qy, r, rmax, angle_min, inv_inc, forward)[0]
        if kind == _INSIDE:
            out[:] = 0.0
        elif kind != _SKIP:
            _circle_beams(qx, qy, r, 0, n - 1, beam_cos, beam_sin, out)
    for k in range(n):
        if out[k] > rmax:
            out[k] = math.inf


def beam_angle(q: LidarParams, k: int, yaw: float) -> float:
    return yaw + q.angle_min_rad + k * q.angle_increment_rad


@st.composite
def scenes(draw):  # type: ignore[no-untyped-def]
    """A layout, a sensor pose and obstacles placed on the beams: end points on beams
    (exactly, or a few 1e-9 m beside), on the seam's beams, segments along a beam, circles
    tangent to a beam, and free segments."""
    q = draw(st.sampled_from(LAYOUTS))
    n = q.num_beams
    ox = draw(st.floats(-50.0, 50.0))
    oy = draw(st.floats(-50.0, 50.0))
    yaw = draw(st.floats(-7.0, 7.0))
    beam_k = st.one_of(st.integers(0, n - 1), st.sampled_from([0, 1, n - 2, n - 1]))
    dist = st.floats(1e-8, 1.2 * q.range_max_m)
    side = st.sampled_from([0.0, 0.0, EPS_T_M, -EPS_T_M, 0.5 * EPS_T_M, 2 * EPS_T_M, 1e-12])
    # Angles around the -pi/+pi seam (of the world frame and of the sensor frame).
    seam = st.sampled_from([math.pi, -math.pi, math.pi - 1e-12, -math.pi + 1e-12])

    def on_beam(k: int, r: float, perp: float, extra: float = 0.0) -> tuple[float, float]:
        a = beam_angle(q, k, yaw) + extra
        c, s = math.cos(a), math.sin(a)
        return ox + r * c - perp * s, oy + r * s + perp * c

    segs, circs = [], []
    for _ in range(draw(st.integers(1, 6))):
        kind = draw(st.sampled_from(["ends", "ends", "along", "seam", "free", "touch"]))
        if kind == "ends":  # both end points on (or beside) beams
            a = on_beam(draw(beam_k), draw(dist), draw(side))
            b = on_beam(draw(beam_k), draw(dist), draw(side))
        elif kind == "along":  # a segment along a beam: the beam grazes it
            k, r0, r1 = draw(beam_k), draw(dist), draw(dist)
            a = on_beam(k, r0, draw(side))
            b = on_beam(k, r1, draw(side))
        elif kind == "seam":  # an end point at the seam, in the world or the sensor frame
            r0 = draw(dist)
            ang = draw(seam) - (yaw if draw(st.booleans()) else 0.0)
            a = (ox + r0 * math.cos(ang), oy + r0 * math.sin(ang))
            b = on_beam(draw(beam_k), draw(dist), draw(side))
        elif kind == "touch":  # the sensor all but on the segment
            k, perp = draw(beam_k), draw(st.sampled_from([4 * EPS_T_M, 3.9 * EPS_T_M, 1e-7]))
            a = on_beam(k, draw(dist), perp)
            b = on_beam(k, -draw(dist), perp)
        else:
            a = (ox + draw(st.floats(-8.0, 8.0)), oy + draw(st.floats(-8.0, 8.0)))
            b = on_beam(draw(beam_k), draw(dist), 0.0, draw(st.floats(-0.02, 0.02)))
        segs.append((*a, *b))
    for _ in range(draw(st.integers(0, 2))):  # tangent to a beam, or around the sensor
        r = draw(st.floats(0.01, 2.0))
        centre = on_beam(draw(beam_k), draw(dist) + r, r * (1.0 + draw(side)))
        circs.append((*centre, r))
    return q, (ox, oy, yaw), np.array(segs).reshape(-1, 4), np.array(circs).reshape(-1, 3)


def casts(q: LidarParams, origin, seg, circ):  # type: ignore[no-untyped-def]
    bc, bs = beam_directions(q.angle_min_rad, q.angle_increment_rad, q.num_beams)
    layout = (q.angle_min_rad, q.angle_increment_rad, bc, bs, q.range_max_m)
    want, got = np.empty(q.num_beams), np.empty(q.num_beams)
    every_beam(seg, circ, *origin, *layout, want)
    cast_ranges_dirs(seg, circ, *origin, *layout, got)
    return want, got, layout


@settings(max_examples=400, deadline=None)
@given(scene=scenes())
def test_windows_keep_every_beam_that_hits(scene) -> None:  # type: ignore[no-untyped-def]
    q, origin, seg, circ = scene
    want, got, layout = casts(q, origin, seg, circ)
    np.testing.assert_array_equal(got.view(np.int64), want.view(np.int64))
    # The grid cast decides the same windows in its own pass, on what its cells file.
    grid = build_lidar_grid(seg, circ, 0.5)
    cast_ranges_grid(seg, circ, grid, *origin, *layout, got)
    np.testing.assert_array_equal(got.view(np.int64), want.view(np.int64))


def test_windows_on_random_worlds_and_every_layout() -> None:
    rng = np.random.default_rng(13)
    for q in LAYOUTS:
        for _ in range(40):
            m = int(rng.integers(1, 60))
            seg = rng.uniform(-6.0, 6.0, (m, 4))
            # Short pieces, like an occupancy map's, next to long walls.
            seg[: m // 2, 2:] = seg[: m // 2, :2] + rng.uniform(-0.08, 0.08, (m // 2, 2))
            circ = np.column_stack((rng.uniform(-6, 6, (3, 2)), rng.uniform(0.05, 1.0, 3)))
            origin = (*rng.uniform(-5.0, 5.0, 2), rng.uniform(-4.0, 4.0))
            want, got, _ = casts(q, origin, seg, circ)
            np.testing.assert_array_equal(got.view(np.int64), want.view(np.int64))
