"""wallfollow.sim.lidar.cast_ranges_grid: the cast over what the lidar grid files in reach
gives the ranges of the cast over the whole world (``cast_ranges_dirs``) bit for bit, on
random worlds, cell sizes and poses, and on the measure-zero cases: beams through segment
end points, segments on cell borders, beams along segments, a sensor on a segment or
inside a circle; the scan functions and ``Lidar`` that take the grid see the same."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from wallfollow.sim.lidar import (
    Lidar,
    LidarParams,
    cast_ranges_dirs,
    cast_ranges_grid,
    scan_ranges,
    scan_ranges_drawn,
    scan_ranges_many,
)
from wallfollow.sim.lidar_grid import CULL_MIN_ITEMS, build_lidar_grid, lidar_grid_cells
from wallfollow.sim.world import World

LAYOUTS = {
    "paper": LidarParams(),
    "seam ahead": LidarParams(num_beams=90, angle_min_rad=0.0, angle_increment_rad=math.radians(4)),
    "clockwise": LidarParams(
        num_beams=120, angle_min_rad=math.pi, angle_increment_rad=-math.radians(3)
    ),
    "270 deg": LidarParams.from_fov(math.radians(270.0), math.radians(0.5)),
}
LIDAR_PAPER = LAYOUTS["paper"]


def _casts(seg, circ, grid, ox, oy, yaw, q: LidarParams, rmax: float):
    lidar = Lidar(q)
    # Writeable directions, as the compiled callers pass them: numba compiles a kernel per
    # argument type (read-only arrays are another type), and this is the one they use.
    bc, bs = np.array(lidar.beam_cos), np.array(lidar.beam_sin)
    args = (ox, oy, yaw, q.angle_min_rad, q.angle_increment_rad, bc, bs)
    whole = np.empty(q.num_beams)
    culled = np.empty(q.num_beams)
    cast_ranges_dirs(seg, circ, *args, rmax, whole)
    cast_ranges_grid(seg, circ, grid, *args, rmax, culled)
    return whole, culled


@st.composite
def worlds(draw: st.DrawFn) -> tuple[np.ndarray, np.ndarray, float]:
    """Random segments (axis-aligned map runs, or any direction; some of zero length),
    a frame from the origin, circles inside it, so that the grid's cell borders lie at
    ``i * cell``, some segments with end points or midpoints on those borders, and the
    cell size."""
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    cell = draw(st.sampled_from([0.05, 0.25, 0.5, 1.0, 2.5]))
    n = draw(st.integers(1, 80))
    a = rng.uniform(0.0, 12.0, (n, 2))
    on_border = draw(st.sampled_from(["no", "end points", "midpoints"]))
    if on_border == "end points":
        a = np.round(a / cell) * cell  # end points on cell borders and corners
    length = rng.exponential(draw(st.sampled_from([0.05, 0.5, 3.0])), n)
    if draw(st.booleans()):
        angle = rng.integers(0, 4, n) * (math.pi / 2)
    else:
        angle = rng.uniform(0.0, 2.0 * math.pi, n)
    length[rng.random(n) < 0.05] = 0.0
    half = 0.5 * np.column_stack((length * np.cos(angle), length * np.sin(angle)))
    if on_border == "midpoints":
        a = np.round(a / cell) * cell + half  # the cell of the midpoint is on a border
    b = np.clip(a + 2.0 * half, 0.0, 12.0)
    a = np.clip(a, 0.0, 12.0)
    frame = np.array([[0.0, 0.0, 12.0, 0.0], [0.0, 0.0, 0.0, 12.0]])
    seg = np.vstack((frame, np.column_stack((a, b))))
    k = draw(st.integers(0, 4))
    r = rng.uniform(0.05, 1.5, k)
    circ = np.column_stack((rng.uniform(r, 12.0 - r, (2, k)).T, r))
    return np.ascontiguousarray(seg), np.ascontiguousarray(circ.reshape(-1, 3)), cell


@settings(max_examples=200, deadline=None)
@given(
    w=worlds(),
    x=st.floats(-3.0, 15.0),
    y=st.floats(-3.0, 15.0),
    yaw=st.floats(-4.0, 4.0),
    rmax=st.floats(0.3, 20.0),
    layout=st.sampled_from(sorted(LAYOUTS)),
)
def test_grid_cast_equals_the_cast_over_the_world(w, x, y, yaw, rmax, layout) -> None:
    seg, circ, cell = w
    grid = build_lidar_grid(seg, circ, cell)
    assert grid[0][0] == 0.0 and grid[0][1] == 0.0  # the borders the worlds aim at
    whole, culled = _casts(seg, circ, grid, x, y, yaw, LAYOUTS[layout], rmax)
    assert whole.tobytes() == culled.tobytes()


@settings(max_examples=200, deadline=None)
@given(
    w=worlds(),
    x=st.floats(0.5, 11.5),
    y=st.floats(0.5, 11.5),
    yaw=st.floats(-4.0, 4.0),
    beam=st.integers(0, 359),
    dist=st.floats(0.0, 6.0),
    kind=st.sampled_from(["end point", "along", "border point", "on the sensor"]),
    extent=st.floats(-2.0, 2.0),
)
def test_grazing_beams_see_what_the_cast_over_the_world_sees(
    w, x, y, yaw, beam, dist, kind, extent
) -> None:
    """A segment placed on beam ``beam``: an end point on the beam (at ``dist``), a
    segment along it, an end point on a cell corner that the beam passes through, or a
    segment through the sensor."""
    seg, circ, cell = w
    q = LIDAR_PAPER
    theta = yaw + q.angle_min_rad + beam * q.angle_increment_rad
    ux, uy = math.cos(theta), math.sin(theta)
    if kind == "border point":
        # Move the sensor so that the beam runs through the nearest cell corner.
        px = round((x + dist * ux) / cell) * cell
        py = round((y + dist * uy) / cell) * cell
        x, y = px - dist * ux, py - dist * uy
    else:
        px, py = x + dist * ux, y + dist * uy
    if kind == "along":
        extra = [px, py, px + extent * ux, py + extent * uy]
    elif kind == "on the sensor":
        extra = [x - extent * uy, y + extent * ux, x + extent * uy, y - extent * ux]
    else:
        extra = [px, py, px - extent * uy, py + extent * ux]
    seg = np.ascontiguousarray(np.vstack((seg, [extra])))
    grid = build_lidar_grid(seg, circ, cell)
    whole, culled = _casts(seg, circ, grid, x, y, yaw, q, 5.0)
    assert whole.tobytes() == culled.tobytes()


def test_a_hit_at_zero_is_positive_zero_on_both_casts() -> None:
    """A sensor on a segment's end point (and inside a circle): every order of the
    obstacles gives +0.0, so the cull may cast them in any order."""
    seg = np.array(
        [[0.0, 0.0, 1.0, 0.0], [0.0, 0.0, 0.0, 1.0]] + [[5.0, i, 5.5, i] for i in range(20)]
    )
    circ = np.array([[3.0, 3.0, 0.5]])
    grid = build_lidar_grid(seg, circ, 0.5)
    assert lidar_grid_cells(grid) > 1
    for ox, oy in ((0.0, 0.0), (3.0, 3.0)):
        whole, culled = _casts(seg, circ, grid, ox, oy, 0.3, LIDAR_PAPER, 5.0)
        assert whole.tobytes() == culled.tobytes()
        assert not np.signbit(whole).any()
        assert (whole == 0.0).any()


def _big_world(seed: int = 3) -> World:
    rng = np.random.default_rng(seed)
    a = rng.uniform(0.0, 20.0, (CULL_MIN_ITEMS + 200, 2))
    seg = np.hstack((a, a + rng.uniform(-0.2, 0.2, a.shape)))
    return World(segments=seg, circles=np.array([[10.0, 10.0, 0.4], [4.0, 15.0, 1.0]]))


def test_the_scan_functions_over_the_grid_equal_those_over_the_world() -> None:
    world = _big_world()
    seg, circ = np.array(world.segments), np.array(world.circles)
    grid = world.lidar_grid
    assert lidar_grid_cells(grid) > 1
    q = LidarParams(noise_sigma_m=0.01, dropout_prob=0.05, mount_x_m=0.1, range_max_m=6.0)
    lidar = Lidar(q)
    poses = np.random.default_rng(4).uniform((0.0, 0.0, -3.0), (20.0, 20.0, 3.0), (30, 3))
    settings_ = lidar.settings.copy()
    bc, bs = lidar.beam_cos.copy(), lidar.beam_sin.copy()
    rng = np.random.default_rng(9)
    normals = rng.standard_normal((30, q.num_beams))
    uniforms = rng.random((30, q.num_beams))
    many = [np.empty((30, q.num_beams)) for _ in range(2)]
    scan_ranges_many(seg, circ, poses, settings_, bc, bs, normals, uniforms, many[0])
    scan_ranges_many(seg, circ, poses, settings_, bc, bs, normals, uniforms, many[1], grid)
    assert many[0].tobytes() == many[1].tobytes()
    for p, (x, y, yaw) in enumerate(poses):
        one = np.empty(q.num_beams)
        scan_ranges_drawn(
            seg, circ, x, y, yaw, settings_, bc, bs, normals[p], uniforms[p], one, grid
        )
        assert one.tobytes() == many[0][p].tobytes()
        outs, states = [], []
        for g in (None, grid):
            gen = np.random.default_rng(p)
            true_m, out = np.empty(q.num_beams), np.empty(q.num_beams)
            fixed = (x, y, yaw, q.mount_x_m, q.mount_y_m, q.mount_yaw_rad, q.angle_min_rad,
                     q.angle_increment_rad, bc, bs, q.range_min_m, q.range_max_m,
                     q.noise_sigma_m, q.dropout_prob, q.no_return_value, q.too_close_value,
                     gen, true_m, out)  # fmt: skip
            if g is None:
                scan_ranges(seg, circ, *fixed)
            else:
                scan_ranges(seg, circ, *fixed, g)
            outs.append(out.tobytes())
            states.append(gen.bit_generator.state["state"])
        assert outs[0] == outs[1] and states[0] == states[1]


class _Arrays:
    """A world that is not a ``World``: ``Lidar`` casts it whole."""

    def __init__(self, world: World) -> None:
        self.segments = np.array(world.segments)
        self.circles = np.array(world.circles)


def test_lidar_casts_a_big_world_over_its_grid_with_the_same_scans() -> None:
    world = _big_world(7)
    assert world.lidar_grid is world.lidar_grid  # built once
    plain = _Arrays(world)
    lidar = Lidar(LidarParams(noise_sigma_m=0.02, dropout_prob=0.02, range_max_m=8.0))
    poses = np.random.default_rng(8).uniform((0.0, 0.0, -3.0), (20.0, 20.0, 3.0), (25, 3))
    for pose in poses:
        a = lidar.scan(world, pose, np.random.default_rng(1)).ranges_m
        b = lidar.scan(plain, pose, np.random.default_rng(1)).ranges_m
        assert a.tobytes() == b.tobytes()
        assert lidar.true_ranges(world, pose).tobytes() == lidar.true_ranges(plain, pose).tobytes()
    rows = lidar.scan_many(world, poses, np.random.default_rng(2))
    rows_plain = lidar.scan_many(plain, poses, np.random.default_rng(2))
    assert rows.tobytes() == rows_plain.tobytes()
