"""wallfollow.sim.solid_cells and the lidar's cull by solid side.

``SolidCells`` rebuilds a map's walls and says which side of each is solid (checked
against the cells along every wall); ``World`` refuses cells whose walls are not its
segments. The lidar grid of such a world files the walls in four sheets by their free
side, and a scan from a free cell reads only the lines of cells whose walls can face it:
the ranges are those of the cast over the whole world, bit for bit, on random occupancy
grids and poses (in free cells, in solid cells, on cell edges, outside the map), with
the mount offset and every beam layout.
"""

from __future__ import annotations

import math
import pickle

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from wallfollow.errors import ConfigError
from wallfollow.sim.lidar import Lidar, LidarParams, cast_ranges_dirs, cast_ranges_grid
from wallfollow.sim.lidar_grid import build_lidar_grid, lidar_grid_cells
from wallfollow.sim.maps import boundary_segments, load_map
from wallfollow.sim.solid_cells import SolidCells
from wallfollow.sim.world import World
from wallfollow.sim.world_loader import load_world

LAYOUTS = (
    LidarParams(),
    LidarParams(num_beams=90, angle_min_rad=0.0, angle_increment_rad=math.radians(4)),
    LidarParams(num_beams=120, angle_min_rad=math.pi, angle_increment_rad=-math.radians(3)),
    LidarParams.from_fov(math.radians(270.0), math.radians(0.5)),
)


_MAP_YAML = (
    "image: m.pgm\nresolution: 0.5\norigin: [1.0, 2.0, {yaw}]\nnegate: 0\n"
    "occupied_thresh: 0.65\nfree_thresh: 0.196\n"
)


def _solid_at(cells: SolidCells, x: float, y: float) -> bool:
    i = math.floor((x - cells.origin_x_m) / cells.resolution_m)
    j = math.floor((y - cells.origin_y_m) / cells.resolution_m)
    h, w = cells.solid.shape
    return not (0 <= i < w and 0 <= j < h) or bool(cells.solid[j, i])


def test_boundary_sides_of_a_worked_example() -> None:
    # One solid cell in a 3 x 3 free grid: four walls around it, each with its free
    # cells outside; the outer frame has free cells inside. The cell at the top right
    # corner touches the centre at a corner only.
    solid = np.zeros((3, 3), dtype=bool)
    solid[1, 1] = True
    cells = SolidCells(solid, 1.0)
    seg = cells.boundary_segments()
    sides = dict(zip(map(tuple, seg.tolist()), cells.boundary_sides.tolist(), strict=True))
    assert sides[(0.0, 0.0, 3.0, 0.0)] == 1  # the bottom of the frame: free above
    assert sides[(0.0, 3.0, 3.0, 3.0)] == -1  # its top: free below
    assert sides[(1.0, 1.0, 2.0, 1.0)] == -1  # the cell's bottom: free below it
    assert sides[(1.0, 2.0, 2.0, 2.0)] == 1
    assert sides[(1.0, 1.0, 1.0, 2.0)] == -1  # its left side: free to the left
    assert sides[(2.0, 1.0, 2.0, 2.0)] == 1
    assert sides[(0.0, 0.0, 0.0, 3.0)] == 1  # the frame's left: free to the right
    solid[2, 2] = True  # touches (1, 1) at the corner (2, 2)
    two = SolidCells(solid, 1.0)
    mixed = dict(
        zip(map(tuple, two.boundary_segments().tolist()), two.boundary_sides.tolist(), strict=True)
    )
    # The run along y = 2 from x = 1 to 3: solid above the cell at x 2..3, below at 1..2.
    assert mixed[(1.0, 2.0, 3.0, 2.0)] == 0
    assert mixed[(2.0, 1.0, 2.0, 3.0)] == 0


@st.composite
def solid_grids(draw: st.DrawFn) -> SolidCells:
    """Random occupancy grids with a free cell or more, at 0.05-0.5 m cells, an origin
    off the world's origin (or on it)."""
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    h, w = draw(st.integers(1, 40)), draw(st.integers(1, 40))
    solid = rng.random((h, w)) < draw(st.sampled_from([0.05, 0.2, 0.45]))
    if draw(st.booleans()):
        solid[rng.random((h, w)) < 0.5] = False  # sparser: free corridors
    solid[rng.integers(h), rng.integers(w)] = False  # at least one wall
    res = draw(st.sampled_from([0.05, 0.1, 0.25, 0.5]))
    ox, oy = draw(st.sampled_from([(0.0, 0.0), (-1.3, 2.05), (10.0, -7.5)]))
    return SolidCells(solid, res, ox, oy)


@settings(max_examples=60, deadline=None)
@given(solid_grids())
def test_boundary_sides_match_the_cells_along_each_wall(cells: SolidCells) -> None:
    seg = cells.boundary_segments()
    sides = cells.boundary_sides
    assert sides.shape == (seg.shape[0],)
    r = cells.resolution_m
    for (x0, y0, x1, y1), side in zip(seg, sides, strict=True):
        horizontal = y0 == y1
        assert horizontal or x0 == x1
        n = round(math.hypot(x1 - x0, y1 - y0) / r)
        free_plus = []
        for k in range(n):
            mx, my = x0 + (k + 0.5) * (x1 - x0) / n, y0 + (k + 0.5) * (y1 - y0) / n
            dx, dy = (0.0, 0.5 * r) if horizontal else (0.5 * r, 0.0)
            plus, minus = _solid_at(cells, mx + dx, my + dy), _solid_at(cells, mx - dx, my - dy)
            assert plus != minus  # a wall lies between a solid and a free cell
            free_plus.append(not plus)
        expected = 1 if all(free_plus) else -1 if not any(free_plus) else 0
        assert side == expected


def test_solid_cells_refuse_bad_values() -> None:
    with pytest.raises(ConfigError, match="solid_cells.solid"):
        SolidCells(np.zeros((0, 3), dtype=bool), 0.1)
    with pytest.raises(ConfigError, match="solid_cells.solid"):
        SolidCells(np.zeros(4, dtype=bool), 0.1)
    for bad in (0.0, -0.1, math.nan, "x"):
        with pytest.raises(ConfigError, match="solid_cells.resolution_m"):
            SolidCells(np.zeros((2, 2), dtype=bool), bad)
    with pytest.raises(ConfigError, match="solid_cells.origin_y_m"):
        SolidCells(np.zeros((2, 2), dtype=bool), 0.1, 0.0, math.inf)
    cells = SolidCells([[True, False]], 0.5)
    assert cells.solid.dtype == bool and not cells.solid.flags.writeable


def test_a_world_refuses_cells_whose_walls_are_not_its_segments() -> None:
    solid = np.zeros((4, 5), dtype=bool)
    solid[1, 2] = True
    cells = SolidCells(solid, 0.5, 1.0, 2.0)
    seg = cells.boundary_segments()
    World(segments=seg, solid_cells=cells)  # its own walls
    with pytest.raises(ConfigError, match="solid_cells: the walls of these cells"):
        World(segments=seg[::-1], solid_cells=cells)
    with pytest.raises(ConfigError, match="solid_cells: the walls of these cells"):
        World(segments=boundary_segments(solid, 0.5, (1.0, 2.0, 0.1)), solid_cells=cells)
    with pytest.raises(ConfigError, match="solid_cells: expected a SolidCells"):
        World(segments=seg, solid_cells=solid)  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="solid_cells: their walls"):
        build_lidar_grid(seg[1:], np.zeros((0, 3)), 0.5, solid_cells=cells)


def test_maps_carry_their_solid_cells_unless_rotated(tmp_path) -> None:
    world = load_world("nav2_depot")
    assert isinstance(world.solid_cells, SolidCells)
    assert world.lidar_grid[0][6] == 4.0  # four sheets
    again = pickle.loads(pickle.dumps(world))
    assert np.array_equal(again.solid_cells.solid, world.solid_cells.solid)
    image = tmp_path / "m.pgm"
    image.write_bytes(b"P5\n4 3\n255\n" + bytes([254, 254, 0, 254] * 3))
    flat = tmp_path / "flat.yaml"
    flat.write_text(_MAP_YAML.format(yaw=0.0))
    turned = tmp_path / "turned.yaml"
    turned.write_text(_MAP_YAML.format(yaw=0.3))
    assert load_map(flat).solid_cells is not None
    assert load_map(turned).solid_cells is None
    assert build_lidar_grid(load_map(turned).segments, np.zeros((0, 3)), 0.5)[0][6] == 1.0


def _cast_both(world: World, grid, ox: float, oy: float, yaw: float, q: LidarParams):
    lidar = Lidar(q)
    bc, bs = np.array(lidar.beam_cos), np.array(lidar.beam_sin)
    seg, circ = np.array(world.segments), np.array(world.circles)
    args = (ox, oy, yaw, q.angle_min_rad, q.angle_increment_rad, bc, bs, q.range_max_m)
    whole, culled = np.empty(q.num_beams), np.empty(q.num_beams)
    cast_ranges_dirs(seg, circ, *args, whole)
    cast_ranges_grid(seg, circ, grid, *args, culled)
    return whole, culled


@settings(max_examples=80, deadline=None)
@given(
    solid_grids(),
    st.sampled_from(LAYOUTS),
    st.sampled_from([0.3, 1.0, 5.0]),
    st.sampled_from(["free", "any", "on edges"]),
    st.integers(0, 2**32 - 1),
)
def test_the_cull_by_solid_side_keeps_every_range(
    cells: SolidCells, q: LidarParams, rmax: float, where: str, seed: int
) -> None:
    world = World(segments=cells.boundary_segments(), solid_cells=cells)
    grid = build_lidar_grid(
        world.segments, world.circles, 2.0 * cells.resolution_m, solid_cells=cells
    )
    assert lidar_grid_cells(grid) > 1 or grid[0][6] == 1.0
    q = LidarParams(
        num_beams=q.num_beams, angle_min_rad=q.angle_min_rad,
        angle_increment_rad=q.angle_increment_rad, range_max_m=rmax,
    )  # fmt: skip
    rng = np.random.default_rng(seed)
    h, w = cells.solid.shape
    r = cells.resolution_m
    free = np.argwhere(~cells.solid)
    for _ in range(6):
        if where == "free" and free.size:
            j, i = free[rng.integers(len(free))]
            u = rng.uniform(0.0, 1.0, 2)
        else:
            i, j = rng.integers(-1, w + 1), rng.integers(-1, h + 1)
            u = rng.uniform(0.0, 1.0, 2)
            if where == "on edges":
                u = rng.integers(0, 2, 2).astype(float)  # corners and edges of cells
        ox = cells.origin_x_m + (i + u[0]) * r
        oy = cells.origin_y_m + (j + u[1]) * r
        yaw = rng.choice([0.0, math.pi / 2, rng.uniform(-math.pi, math.pi)])
        whole, culled = _cast_both(world, grid, ox, oy, yaw, q)
        assert whole.tobytes() == culled.tobytes()


def test_the_cull_keeps_the_ranges_of_a_real_map_along_a_path() -> None:
    world = load_world("nav2_warehouse")
    plain = build_lidar_grid(world.segments, world.circles)
    assert world.lidar_grid[0][6] == 4.0 and plain[0][6] == 1.0
    rng = np.random.default_rng(5)
    lo, hi = world.bounds()[:2], world.bounds()[2:]
    q = LidarParams(range_max_m=8.0)
    checked = 0
    while checked < 40:
        x, y = rng.uniform(lo, hi)
        if world.distance_to_obstacles_m(x, y) < 0.05:
            continue
        checked += 1
        yaw = rng.uniform(-math.pi, math.pi)
        whole, culled = _cast_both(world, world.lidar_grid, x, y, yaw, q)
        assert whole.tobytes() == culled.tobytes()
        _, plain_cast = _cast_both(world, plain, x, y, yaw, q)
        assert plain_cast.tobytes() == whole.tobytes()
