"""``Lidar.scan``'s lean path and the room kernel's first cull: scans handed out from
blocks of rows stay independent and read-only, the compiled entry ``scan`` calls gives
``scan_ranges_packed``'s ranges, and the box cull of ``cast_ranges_dirs`` keeps every
segment within reach (segments whose nearest point lies within 1e-9 m of
``range_max_m``, in every orientation), bit for bit as a cast without it."""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from wallfollow.sim.lidar import (
    _ROW_BLOCK,
    Lidar,
    LidarParams,
    _segment_cast,
    _segment_in_sensor_frame,
    beam_directions,
    cast_ranges_dirs,
    cast_ranges_grid,
    finish_ranges_drawn,
    pack_scan,
    scan_ranges_drawn,
    scan_ranges_packed,
)
from wallfollow.sim.lidar_grid import build_lidar_grid, lidar_grid_cells
from wallfollow.sim.world import World


@njit(cache=False, error_model="numpy")
def cast_without_box(segments, ox, oy, yaw, angle_min, inc, beam_cos, beam_sin, rmax, out):  # type: ignore[no-untyped-def]
    """``cast_ranges_dirs`` over segments without its box cull: the exact cull alone."""
    out[:] = math.inf
    cy, sy = math.cos(yaw), math.sin(yaw)
    inv_inc, forward = 1.0 / abs(inc), inc > 0.0
    for j in range(segments.shape[0]):
        ax, ay, bx, by = _segment_in_sensor_frame(segments, j, ox, oy, cy, sy)
        _segment_cast(
            ax, ay, bx, by, rmax * rmax, angle_min, inv_inc, forward, beam_cos, beam_sin, out
        )
    for k in range(out.shape[0]):
        if out[k] > rmax:
            out[k] = math.inf


def _world(seed: int, count: int = 60) -> World:
    rng = np.random.default_rng(seed)
    a = rng.uniform(-6.0, 6.0, (count, 2))
    b = a + rng.uniform(-2.0, 2.0, (count, 2))
    circles = np.column_stack((rng.uniform(-5.0, 5.0, (3, 2)), rng.uniform(0.1, 0.4, 3)))
    return World(segments=np.hstack((a, b)), circles=circles)


def test_box_cull_keeps_segments_at_the_range_edge() -> None:
    """Segments tangent to the range circle (nearest point at range_max_m - 1e-9 m ..
    + 1e-9 m), axis-aligned and oblique, at the corners of the box and on its sides."""
    q = LidarParams(range_max_m=4.0)
    bc, bs = beam_directions(q.angle_min_rad, q.angle_increment_rad, q.num_beams)
    rng = np.random.default_rng(3)
    layout = (q.angle_min_rad, q.angle_increment_rad, bc, bs, q.range_max_m)
    for ox, oy in ((0.0, 0.0), (123.456, -78.9), (-1e4 + 0.1, 3e3)):
        for yaw in (0.0, 0.7, -2.9):
            rows = []
            # Tangent points on every fifth beam, so that the beam meets it at range_max_m.
            for k in range(0, q.num_beams, 5):
                phi = yaw + q.angle_min_rad + k * q.angle_increment_rad
                for d in (-1e-9, -1e-12, 0.0, 1e-12, 1e-9):
                    r = q.range_max_m + d
                    px, py = ox + r * math.cos(phi), oy + r * math.sin(phi)
                    tx, ty = -math.sin(phi), math.cos(phi)
                    h = rng.uniform(0.01, 0.5)
                    rows.append((px - h * tx, py - h * ty, px + h * tx, py + h * ty))
            seg = np.array(rows)
            want, got = np.empty(q.num_beams), np.empty(q.num_beams)
            cast_without_box(seg, ox, oy, yaw, *layout, want)
            cast_ranges_dirs(seg, np.zeros((0, 3)), ox, oy, yaw, *layout, got)
            assert np.isfinite(want).sum() >= q.num_beams // 5 - 1
            np.testing.assert_array_equal(got.view(np.int64), want.view(np.int64))
            # The grid kernel's own range test (the segments are short: filed by midpoint).
            for cell in (0.3, 1.0):
                grid = build_lidar_grid(seg, np.zeros((0, 3)), cell)
                cast_ranges_grid(seg, np.zeros((0, 3)), grid, ox, oy, yaw, *layout, got)
                np.testing.assert_array_equal(got.view(np.int64), want.view(np.int64))


def test_box_cull_on_random_worlds() -> None:
    q = LidarParams(range_max_m=3.0)
    bc, bs = beam_directions(q.angle_min_rad, q.angle_increment_rad, q.num_beams)
    layout = (q.angle_min_rad, q.angle_increment_rad, bc, bs, q.range_max_m)
    rng = np.random.default_rng(4)
    for seed in range(5):
        seg = _world(seed).segments
        for ox, oy, yaw in rng.uniform(-6.0, 6.0, (20, 3)):
            want, got = np.empty(q.num_beams), np.empty(q.num_beams)
            cast_without_box(seg, ox, oy, yaw, *layout, want)
            cast_ranges_dirs(seg, np.zeros((0, 3)), ox, oy, yaw, *layout, got)
            np.testing.assert_array_equal(got.view(np.int64), want.view(np.int64))


def test_scans_from_one_block_are_independent_and_read_only() -> None:
    world = _world(1)
    lidar = Lidar(LidarParams(noise_sigma_m=0.01, dropout_prob=0.05))
    poses = np.random.default_rng(2).uniform(-4.0, 4.0, (3 * _ROW_BLOCK + 1, 3))
    rng = np.random.default_rng(7)
    scans = [lidar.scan(world, tuple(p), rng, stamp_s=float(i)) for i, p in enumerate(poses)]
    expected = lidar.scan_many(world, poses, np.random.default_rng(7))
    for i, scan in enumerate(scans):
        np.testing.assert_array_equal(scan.ranges_m, expected[i])
        assert scan.stamp_s == float(i)
        assert not scan.ranges_m.flags.writeable
    assert len({id(s.ranges_m) for s in scans}) == len(scans)
    # No two scans share memory: a later scan never changes an earlier one.
    for a, b in zip(scans, scans[1:], strict=False):
        assert not np.shares_memory(a.ranges_m, b.ranges_m)


def test_scan_calls_the_packed_entry_with_its_ranges() -> None:
    world = _world(5, count=200)  # over CULL_MIN_ITEMS: the grid variant
    assert lidar_grid_cells(world.lidar_grid) > 1
    for params in (LidarParams(), LidarParams(mount_x_m=0.1, noise_sigma_m=0.02)):
        lidar = Lidar(params)
        for w in (_world(6), world):
            scan = lidar.scan(w, (0.3, -0.2, 1.1), np.random.default_rng(9))
            normals = np.random.default_rng(9).standard_normal(params.num_beams)
            draws = normals if params.noise_sigma_m else np.empty(0)
            packed = pack_scan(w.segments, w.circles, lidar.settings, lidar.beam_cos,
                               lidar.beam_sin)  # fmt: skip
            got = np.empty(params.num_beams)
            grid = w.lidar_grid if w is world else None
            scan_ranges_packed(packed, 0.3, -0.2, 1.1, draws, got, grid)
            np.testing.assert_array_equal(scan.ranges_m, got)


def test_in_place_finish_is_the_two_array_finish() -> None:
    """``scan_ranges_drawn`` classifies its ranges in place; ``finish_ranges_drawn``
    from a separate array, and in place, gives the same."""
    world = _world(8)
    q = LidarParams(range_min_m=0.3, noise_sigma_m=0.05, dropout_prob=0.2, too_close="-inf")
    lidar = Lidar(q)
    rng = np.random.default_rng(10)
    normals, uniforms = rng.standard_normal(q.num_beams), rng.random(q.num_beams)
    got = np.empty(q.num_beams)
    seg, circ = world.segments.copy(), world.circles.copy()
    settings, bc, bs = lidar.settings.copy(), lidar.beam_cos.copy(), lidar.beam_sin.copy()
    scan_ranges_drawn(seg, circ, 0.1, 0.2, 0.3, settings, bc, bs, normals, uniforms, got)
    true_m = lidar.true_ranges(world, (0.1, 0.2, 0.3))
    finish = (q.range_min_m, q.range_max_m, q.noise_sigma_m, q.dropout_prob, q.no_return_value,
              q.too_close_value, normals, uniforms)  # fmt: skip
    apart = np.empty(q.num_beams)
    finish_ranges_drawn(true_m, *finish, apart)
    finish_ranges_drawn(true_m, *finish, true_m)
    np.testing.assert_array_equal(got, apart)
    np.testing.assert_array_equal(true_m, apart)
    assert np.isneginf(got).any() or (true_m >= q.range_min_m).all()
