"""Tests for wallfollow.sim.maps: map_server grey levels, orientation, merged segments, errors."""

from __future__ import annotations

import math
import shutil
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from wallfollow.errors import ConfigError
from wallfollow.sim import maps
from wallfollow.sim.geometry import min_distance_to_walls
from wallfollow.sim.lidar import cast_ranges
from wallfollow.sim.maps import (
    OccupancyMap,
    boundary_segments,
    load_map,
    obstacle_mask,
    occupancy_values,
    read_map_image,
)
from wallfollow.sim.pose import Pose
from wallfollow.sim.world_loader import load_world

DATA = Path(__file__).resolve().parent / "data"

# tests/sim/data/tiny_map.pgm, image order (row 0 = top)
TINY_PIXELS = np.array(
    [
        [0, 254, 254, 254, 254, 205],
        [89, 90, 205, 206, 254, 49],
        [254, 254, 0, 254, 254, 254],
        [254, 254, 254, 254, 254, 254],
        [255, 254, 254, 254, 254, 50],
    ]
)
# occupied_thresh 0.65, free_thresh 0.196: 89 -> occ 0.651 occupied, 90 -> 0.647 unknown,
# 205 -> 0.19608 unknown, 206 -> 0.192 free
TINY_TRINARY = np.array(
    [
        [100, 0, 0, 0, 0, -1],
        [100, -1, -1, 0, 0, 100],
        [0, 0, 100, 0, 0, 0],
        [0, 0, 0, 0, 0, 0],
        [0, 0, 0, 0, 0, 100],
    ]
)
# negate: occ = value / 255: 49 -> 0.192 free, 50 -> 0.19608 unknown, 166+ occupied
TINY_NEGATE = np.array(
    [
        [0, 100, 100, 100, 100, 100],
        [-1, -1, 100, 100, 100, 0],
        [100, 100, 0, 100, 100, 100],
        [100, 100, 100, 100, 100, 100],
        [100, 100, 100, 100, 100, -1],
    ]
)
# the walls of tiny_map.yaml (origin (1, 2), 0.5 m cells), unknown solid: worked out by
# hand from TINY_TRINARY, outside the image counting as solid
TINY_SEGMENTS = {
    (1.0, 2.0, 3.5, 2.0),  # the bottom border under the free bottom row
    (3.5, 2.5, 4.0, 2.5),
    (2.0, 3.0, 2.5, 3.0),
    (1.0, 3.5, 2.0, 3.5),
    (3.5, 3.5, 4.0, 3.5),
    (1.5, 4.0, 2.5, 4.0),
    (1.5, 4.5, 3.5, 4.5),  # the top border above the free part of the top row
    (1.0, 2.0, 1.0, 3.5),
    (1.5, 4.0, 1.5, 4.5),  # right face of the occupied top-left pixel
    (2.0, 3.0, 2.0, 3.5),
    (2.5, 3.0, 2.5, 4.0),  # two unit edges merged
    (3.5, 2.0, 3.5, 2.5),
    (3.5, 3.5, 3.5, 4.5),
    (4.0, 2.5, 4.0, 3.5),
}


def seg_set(segments: np.ndarray) -> set[tuple[float, ...]]:
    return {tuple(round(float(v), 9) + 0.0 for v in row) for row in segments}


# ---------------------------------------------------------------------- grey levels
def test_trinary_grey_levels_either_side_of_the_thresholds() -> None:
    out = occupancy_values(TINY_PIXELS, max_value=255, has_alpha=False)
    np.testing.assert_array_equal(out, TINY_TRINARY)
    assert out.dtype == np.int8


def test_negate_swaps_black_and_white_not_the_thresholds() -> None:
    out = occupancy_values(TINY_PIXELS, max_value=255, has_alpha=False, negate=True)
    np.testing.assert_array_equal(out, TINY_NEGATE)


def test_colour_channels_are_averaged() -> None:
    rgb = np.array([[[0, 0, 0], [255, 255, 255], [0, 255, 255], [255, 255, 150], [60, 60, 150]]])
    # means: 0 -> occupied, 255 -> free, 170 (occ 0.333) -> unknown, 220 -> free, 90 -> unknown
    out = occupancy_values(rgb, max_value=255, has_alpha=False)
    np.testing.assert_array_equal(out, [[100, 0, -1, 0, -1]])


def test_trinary_averages_alpha_in() -> None:
    # grey + alpha counts as (3 * grey + alpha) / 4: a fully transparent white pixel is
    # 191.25 -> occ 0.25 -> unknown; an opaque one is free
    la = np.array([[[255, 0], [255, 255], [0, 255], [0, 0]]])
    out = occupancy_values(la, max_value=255, has_alpha=True)
    np.testing.assert_array_equal(out, [[-1, 0, 100, 100]])
    rgba = np.array([[[255, 255, 255, 0], [255, 255, 255, 255]]])
    np.testing.assert_array_equal(occupancy_values(rgba, max_value=255, has_alpha=True), [[-1, 0]])


def test_scale_mode() -> None:
    occ_t, free_t = 0.65, 0.196
    # 150 -> occ 0.41176: between the thresholds -> rint((0.41176 - 0.196) / 0.454 * 100) = 48
    grey = np.array([[0, 150, 254]])
    out = occupancy_values(grey, max_value=255, has_alpha=False, mode="scale")
    expected = round((1 - 150 / 255 - free_t) / (occ_t - free_t) * 100)
    np.testing.assert_array_equal(out, [[100, expected, 0]])
    # any transparency makes a cell unknown in scale mode, and alpha is not averaged in
    la = np.array([[[0, 255], [0, 254], [254, 255]]])
    np.testing.assert_array_equal(
        occupancy_values(la, max_value=255, has_alpha=True, mode="scale"), [[100, -1, 0]]
    )
    # the in-between values count as unknown (not free) for the simulator
    np.testing.assert_array_equal(obstacle_mask(out), [[True, True, False]])
    np.testing.assert_array_equal(obstacle_mask(out, unknown_is_free=True), [[True, False, False]])


def test_raw_mode() -> None:
    grey = np.array([[0, 37, 100, 101, 255]])
    out = occupancy_values(grey, max_value=255, has_alpha=False, mode="raw", negate=True)
    np.testing.assert_array_equal(out, [[0, 37, 100, -1, -1]])  # negate does not apply


def test_sixteen_bit_grey() -> None:
    grey = np.array([[0, 65535, 22937, 22938]])  # occ 0.650004 and 0.649989
    out = occupancy_values(grey, max_value=65535, has_alpha=False)
    np.testing.assert_array_equal(out, [[100, 0, 100, -1]])


def test_obstacle_mask_unknown_is_free() -> None:
    v = np.array([[-1, 0, 100]], dtype=np.int8)
    np.testing.assert_array_equal(obstacle_mask(v), [[True, False, True]])
    np.testing.assert_array_equal(obstacle_mask(v, unknown_is_free=True), [[False, False, True]])


# ---------------------------------------------------------------------- segments
def test_single_obstacle_cell() -> None:
    solid = np.zeros((3, 3), dtype=bool)
    solid[1, 1] = True
    segs = seg_set(boundary_segments(solid, 1.0))
    border = {(0, 0, 3, 0), (0, 3, 3, 3), (0, 0, 0, 3), (3, 0, 3, 3)}
    cell = {(1, 1, 2, 1), (1, 2, 2, 2), (1, 1, 1, 2), (2, 1, 2, 2)}
    assert segs == {tuple(float(v) for v in s) for s in border | cell}


def test_collinear_edges_merge_and_gaps_split() -> None:
    solid = np.ones((3, 7), dtype=bool)
    solid[1, :] = False  # a free row: one long segment above and one below
    solid[1, 3] = True  # ... broken in the middle by an obstacle cell
    segs = seg_set(boundary_segments(solid, 0.5))
    assert segs == {
        (0.0, 0.5, 1.5, 0.5),
        (2.0, 0.5, 3.5, 0.5),
        (0.0, 1.0, 1.5, 1.0),
        (2.0, 1.0, 3.5, 1.0),
        (0.0, 0.5, 0.0, 1.0),
        (1.5, 0.5, 1.5, 1.0),
        (2.0, 0.5, 2.0, 1.0),
        (3.5, 0.5, 3.5, 1.0),
    }


def test_all_solid_has_no_walls() -> None:
    assert boundary_segments(np.ones((4, 5), dtype=bool), 0.1).shape == (0, 4)


def test_origin_translation_and_yaw() -> None:
    solid = np.zeros((1, 2), dtype=bool)  # two free cells, 1 m each: a 2 m x 1 m box of walls
    segs = boundary_segments(solid, 1.0, (10.0, 20.0, math.pi / 2))
    # rotated by +90 degrees about (10, 20): local (x, y) -> world (10 - y, 20 + x)
    assert seg_set(segs) == {
        (10.0, 20.0, 10.0, 22.0),  # local bottom border
        (9.0, 20.0, 9.0, 22.0),  # local top border
        (10.0, 20.0, 9.0, 20.0),  # local left border
        (10.0, 22.0, 9.0, 22.0),  # local right border
    }


def _unit_edges_brute_force(solid: np.ndarray) -> set[tuple[int, int, int, int]]:
    """Every obstacle/free unit edge, by a double loop (outside counts as solid)."""
    h, w = solid.shape

    def is_solid(i: int, j: int) -> bool:
        return not (0 <= i < w and 0 <= j < h) or bool(solid[j, i])

    edges = set()
    for j in range(-1, h + 1):
        for i in range(-1, w + 1):
            if is_solid(i, j):
                continue
            if is_solid(i, j - 1):
                edges.add((i, j, i + 1, j))
            if is_solid(i, j + 1):
                edges.add((i, j + 1, i + 1, j + 1))
            if is_solid(i - 1, j):
                edges.add((i, j, i, j + 1))
            if is_solid(i + 1, j):
                edges.add((i + 1, j, i + 1, j + 1))
    return edges


def _split_unit(segs: np.ndarray) -> list[tuple[int, int, int, int]]:
    out = []
    for x0, y0, x1, y1 in np.rint(segs).astype(int):
        if y0 == y1:
            out += [(x, y0, x + 1, y0) for x in range(min(x0, x1), max(x0, x1))]
        else:
            out += [(x0, y, x0, y + 1) for y in range(min(y0, y1), max(y0, y1))]
    return out


@settings(max_examples=150, deadline=None)
@given(arrays(np.bool_, st.tuples(st.integers(1, 9), st.integers(1, 9))))
def test_merged_segments_cover_exactly_the_cell_edges(solid: np.ndarray) -> None:
    segs = boundary_segments(solid, 1.0)
    units = _split_unit(segs)
    assert len(units) == len(set(units))  # no edge twice
    assert set(units) == _unit_edges_brute_force(solid)
    # maximal merging: no two collinear segments on one line touch end to end
    ends = {}
    for x0, y0, x1, y1 in np.rint(segs).astype(int):
        horizontal = y0 == y1
        for p in ((x0, y0), (x1, y1)):
            key = (horizontal, p)
            assert key not in ends, f"collinear neighbours meet at {p}"
            ends[key] = True


def _unit_edge_segments(solid: np.ndarray, resolution_m: float, origin: tuple) -> np.ndarray:
    """Every obstacle/free unit edge as its own world-frame segment: the walls before
    any merging, placed by ``origin`` as the module places cell corners."""
    edges = np.array(sorted(_unit_edges_brute_force(solid)), dtype=np.float64).reshape(-1, 4)
    local = edges * resolution_m
    ox, oy, oyaw = origin
    c, s = math.cos(oyaw), math.sin(oyaw)
    out = np.empty_like(local)
    for k in (0, 2):
        out[:, k] = ox + c * local[:, k] - s * local[:, k + 1]
        out[:, k + 1] = oy + s * local[:, k] + c * local[:, k + 1]
    return out


_GRIDS = arrays(np.bool_, st.tuples(st.integers(1, 8), st.integers(1, 8)))
_PLACEMENTS = st.tuples(
    st.sampled_from([0.05, 0.3, 1.0]),
    st.floats(-20.0, 20.0),
    st.floats(-20.0, 20.0),
    st.floats(-math.pi, math.pi),
)
_POINTS = st.lists(
    st.tuples(st.floats(-0.5, 1.5), st.floats(-0.5, 1.5), st.floats(-4.0, 4.0)),
    min_size=1,
    max_size=4,
)


@settings(max_examples=120, deadline=None)
@given(_GRIDS, _PLACEMENTS, _POINTS)
def test_merged_walls_scan_and_clear_like_the_unit_edges(solid, placement, points) -> None:
    """The merged runs are the same world as the unit cell edges: lidar ranges (every
    beam, a range that reaches across the map) and clearance agree at random poses, in
    and around the map, to rounding."""
    res, ox, oy, oyaw = placement
    merged = boundary_segments(solid, res, (ox, oy, oyaw))
    units = _unit_edge_segments(solid, res, (ox, oy, oyaw))
    assert merged.shape[0] <= units.shape[0]
    none = np.zeros((0, 3))
    h, w = solid.shape
    c, s = math.cos(oyaw), math.sin(oyaw)
    rmax = 2.0 * res * (h + w + 2)
    for fx, fy, yaw in points:
        lx, ly = fx * w * res, fy * h * res  # map frame, some poses off the map
        x, y = ox + c * lx - s * ly, oy + s * lx + c * ly
        got, want = np.empty(90), np.empty(90)
        cast_ranges(merged, none, x, y, yaw, -math.pi, 2 * math.pi / 90, 90, rmax, got)
        cast_ranges(units, none, x, y, yaw, -math.pi, 2 * math.pi / 90, 90, rmax, want)
        assert np.array_equal(np.isinf(got), np.isinf(want))
        np.testing.assert_allclose(
            got[np.isfinite(got)], want[np.isfinite(want)], rtol=0, atol=1e-9
        )
        assert min_distance_to_walls(x, y, merged) == pytest.approx(
            min_distance_to_walls(x, y, units), rel=0, abs=1e-9
        )


# ---------------------------------------------------------------------- files
def test_tiny_map_exact_segments_and_orientation() -> None:
    w = load_map(DATA / "tiny_map.yaml")
    assert seg_set(w.segments) == TINY_SEGMENTS
    assert w.name == "tiny_map" and w.circles.shape == (0, 3)
    # the occupied top-left pixel is the cell x 1.0..1.5, y 4.0..4.5 (row 0 = top of the
    # map, origin = lower-left corner): its right face is a wall, its bottom face is not
    # (the pixel under it, value 89, is occupied too)
    assert (1.5, 4.0, 1.5, 4.5) in TINY_SEGMENTS
    assert w.distance_to_obstacles_m(1.75, 4.25) == pytest.approx(0.25)


def test_tiny_map_via_load_world_and_unknown_is_free() -> None:
    w = load_world(DATA / "tiny_map.yaml")
    assert seg_set(w.segments) == TINY_SEGMENTS
    w_free = load_world(DATA / "tiny_map.yaml", unknown_is_free=True)
    values = TINY_TRINARY[::-1]
    expected = seg_set(boundary_segments(values == 100, 0.5, (1.0, 2.0, 0.0)))
    assert seg_set(w_free.segments) == expected != TINY_SEGMENTS
    # the unknown pixel at the top right (205) is solid by default, so the top border
    # stops at x = 3.5 and its left face is a wall; with unknown free the border runs on
    assert (1.5, 4.5, 3.5, 4.5) in TINY_SEGMENTS and (3.5, 3.5, 3.5, 4.5) in TINY_SEGMENTS
    assert (1.5, 4.5, 4.0, 4.5) in seg_set(w_free.segments)


def test_tiny_map_negate() -> None:
    w = load_map(DATA / "tiny_map_negate.yaml")
    expected = seg_set(boundary_segments(TINY_NEGATE[::-1] != 0, 0.5, (1.0, 2.0, 0.0)))
    assert seg_set(w.segments) == expected
    # the free cells are top-left, in row 2 and at the right end of row 1 (image order)
    assert (1.0, 4.5, 1.5, 4.5) in expected


def test_p5_png_and_p2_agree(tmp_path: Path) -> None:
    from PIL import Image

    img = TINY_PIXELS.astype(np.uint8)
    Image.fromarray(img, mode="L").save(tmp_path / "m.png")
    (tmp_path / "m.pgm").write_bytes(b"P5\n6 5\n255\n" + img.tobytes())
    for name in ("m.png", "m.pgm"):
        yaml_text = (DATA / "tiny_map.yaml").read_text().replace("tiny_map.pgm", name)
        (tmp_path / f"{name}.yaml").write_text(yaml_text)
        assert seg_set(load_map(tmp_path / f"{name}.yaml").segments) == TINY_SEGMENTS
    # a palette PNG decodes to the same grey levels
    levels, index = np.unique(img, return_inverse=True)
    pal = Image.fromarray(index.reshape(img.shape).astype(np.uint8), mode="P")
    pal.putpalette([int(v) for v in levels for _ in range(3)])
    pal.save(tmp_path / "pal.png")
    px, max_value, alpha = read_map_image(tmp_path / "pal.png")
    assert not alpha
    np.testing.assert_array_equal(
        occupancy_values(px, max_value=max_value, has_alpha=alpha), TINY_TRINARY
    )
    # an opaque RGBA PNG reads lighter in trinary mode, because map_server averages the
    # alpha channel in: grey v counts as (3 v + 255) / 4, so 205 becomes free and 0, 89,
    # 49 and 50 move toward unknown
    rgba = np.dstack([img, img, img, np.full_like(img, 255)])
    Image.fromarray(rgba, mode="RGBA").save(tmp_path / "rgba.png")
    px, max_value, alpha = read_map_image(tmp_path / "rgba.png")
    assert alpha and px.shape == (5, 6, 4)
    np.testing.assert_array_equal(
        occupancy_values(px, max_value=max_value, has_alpha=alpha),
        [
            [100, 0, 0, 0, 0, 0],
            [-1, -1, 0, 0, 0, -1],
            [0, 0, 100, 0, 0, 0],
            [0, 0, 0, 0, 0, 0],
            [0, 0, 0, 0, 0, -1],
        ],
    )


def test_start_checks_on_maps() -> None:
    path = DATA / "tiny_map.yaml"
    w = load_map(path, start=(2.75, 2.75, 0.0), side="left")
    assert w.start == Pose(2.75, 2.75, 0.0) and w.side == "left"
    cases = [
        (
            (1.25, 4.25, 0.0),
            "in an occupied cell (column 0, row 4 from the bottom)",
        ),  # top-left pixel
        ((1.75, 3.75, 0.0), "in an unknown cell (column 1, row 3"),  # the pixel of value 90
        ((0.5, 2.5, 0.0), "outside the map"),
    ]
    for start, words in cases:
        with pytest.raises(ConfigError) as info:
            load_map(path, start=start)
        assert info.value.field == "start" and words in info.value.message, info.value.message
        assert info.value.source == str(path)
    with pytest.raises(ConfigError) as info:
        load_map(path, start=(2.0, 2.03, 0.0))  # 0.03 m above the bottom border wall
    assert "0.030 m from the edge of an obstacle cell" in info.value.message
    # an unknown cell is fine when unknown is free
    assert load_map(path, start=(1.75, 3.75, 0.0), unknown_is_free=True).start is not None


def test_start_and_side_keys_in_map_yaml(tmp_path: Path) -> None:
    shutil.copy(DATA / "tiny_map.pgm", tmp_path)
    text = (DATA / "tiny_map.yaml").read_text()
    (tmp_path / "m.yaml").write_text(
        text + "start: {x_m: 2.75, y_m: 2.75, yaw_deg: 0}\nside: right\nname: tiny\n"
    )
    w = load_world(tmp_path / "m.yaml")
    assert w.start == Pose(2.75, 2.75, 0.0) and w.side == "right" and w.name == "tiny"
    assert load_world(tmp_path / "m.yaml", start=(3.25, 2.25, 1.0)).start == Pose(3.25, 2.25, 1.0)


MAP_OK = {
    "image": "tiny_map.pgm",
    "resolution": 0.5,
    "origin": [1.0, 2.0, 0.0],
    "negate": 0,
    "occupied_thresh": 0.65,
    "free_thresh": 0.196,
}


@pytest.mark.parametrize(
    ("change", "field", "words"),
    [
        ({"colour": 1}, "colour", ["unknown key", "occupied_thresh", "mode"]),
        ({"resolution": None}, "resolution", ["number"]),
        ({"resolution": 0}, "resolution", ["> 0"]),
        ({"resolution": float("nan")}, "resolution", ["finite"]),
        ({"origin": [0, 0]}, "origin", ["3 numbers"]),
        ({"origin": [0, "a", 0]}, "origin[1]", ["number"]),
        ({"negate": 2}, "negate", ["0 or 1"]),
        ({"occupied_thresh": 1.5}, "occupied_thresh", ["[0, 1]"]),
        ({"free_thresh": 0.7}, "free_thresh", ["smaller than occupied_thresh"]),
        ({"mode": "ternary"}, "mode", ["trinary, scale, raw"]),
        ({"image": ""}, "image", ["image file name"]),
        ({"image": "missing.pgm"}, "image", ["not found", "missing.pgm"]),
        ({"start": [1, 2]}, "start", ["{x_m, y_m, yaw_rad}"]),
        (
            {"start": [2.75, 2.75, 0.0]},
            "start",
            ["yaw's unit", "start: {x_m: 2.75, y_m: 2.75, yaw_rad: 0.0}"],
        ),
        ({"side": "up"}, "side", ["must be 'right' or 'left'"]),
    ],
)
def test_bad_map_yaml(tmp_path: Path, change: dict, field: str, words: list[str]) -> None:
    import yaml

    shutil.copy(DATA / "tiny_map.pgm", tmp_path)
    data = {**MAP_OK, **change}
    if change.get("resolution", 1) is None:
        data["resolution"] = "fine"
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump(data))
    with pytest.raises(ConfigError) as info:
        load_world(path)
    assert info.value.source == str(path)
    assert info.value.field == field
    for word in words:
        assert word in info.value.message, info.value.message


@pytest.mark.parametrize(
    "key", ["resolution", "origin", "negate", "occupied_thresh", "free_thresh"]
)
def test_missing_map_key(tmp_path: Path, key: str) -> None:
    import yaml

    data = {k: v for k, v in MAP_OK.items() if k != key}
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump(data))
    with pytest.raises(ConfigError) as info:
        load_world(path)
    assert info.value.field == key and "missing key" in info.value.message


def test_oversized_image_is_refused_from_its_header(tmp_path: Path) -> None:
    # 8000 x 6000 = 48 million pixels, but only the header is there: the refusal must
    # come before any decoding
    (tmp_path / "big.pgm").write_bytes(b"P5\n8000 6000\n255\n")
    text = (DATA / "tiny_map.yaml").read_text().replace("tiny_map.pgm", "big.pgm")
    (tmp_path / "big.yaml").write_text(text)
    with pytest.raises(ConfigError) as info:
        load_world(tmp_path / "big.yaml")
    assert "48000000 pixels" in info.value.message and info.value.field == "image"


def test_pixel_limit_is_configurable(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(maps, "MAX_MAP_PIXELS", 29)
    with pytest.raises(ConfigError) as info:
        load_map(DATA / "tiny_map.yaml")
    assert "at most 29" in info.value.message


def test_decompression_bomb_guard(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    from PIL import Image

    monkeypatch.setattr(Image, "MAX_IMAGE_PIXELS", 10)  # PIL's own guard, below ours
    with pytest.raises(ConfigError) as info:
        read_map_image(DATA / "tiny_map.pgm")
    assert "too large" in info.value.message


@pytest.mark.parametrize(
    ("content", "words"),
    [
        (b"this is not an image\n", ["not a PGM, PNG or BMP"]),
        (b"P5\n10 10\n255\n\x00\x01\x02", ["cannot decode"]),
    ],
)
def test_broken_images(tmp_path: Path, content: bytes, words: list[str]) -> None:
    (tmp_path / "m.pgm").write_bytes(content)
    (tmp_path / "m.yaml").write_text(
        (DATA / "tiny_map.yaml").read_text().replace("tiny_map.pgm", "m.pgm")
    )
    with pytest.raises(ConfigError) as info:
        load_world(tmp_path / "m.yaml")
    assert info.value.field == "image"
    for word in words:
        assert word in info.value.message, info.value.message


def test_no_free_cells(tmp_path: Path) -> None:
    (tmp_path / "m.pgm").write_bytes(b"P5\n2 2\n255\n" + bytes([0, 0, 205, 0]))
    (tmp_path / "m.yaml").write_text(
        (DATA / "tiny_map.yaml").read_text().replace("tiny_map.pgm", "m.pgm")
    )
    with pytest.raises(ConfigError) as info:
        load_world(tmp_path / "m.yaml")
    assert "no free cells" in info.value.message


def test_occupancy_map_cell_of_with_yaw() -> None:
    grid = OccupancyMap(np.zeros((2, 3), dtype=np.int8), 1.0, Pose(0.0, 0.0, math.pi / 2))
    # local (x, y) = (2.5, 0.5) -> world (-0.5, 2.5)
    assert grid.cell_of(-0.5, 2.5) == (2, 0)
    assert grid.cell_of(0.5, 0.5) is None
    assert grid.segments().shape[0] == 4


def test_map_example_builtin() -> None:
    w = load_world("map_example")
    assert w.source == "builtin:map_example"
    assert w.bounds() == pytest.approx((0.0, 0.0, 12.0, 8.0))
    # the room's four inner faces and the box's four faces are single merged segments
    segs = seg_set(w.segments)
    for s in [
        (0, 0, 12, 0),
        (0, 8, 12, 8),
        (0, 0, 0, 8),
        (12, 0, 12, 8),
        (5, 3, 7, 3),
        (5, 4, 7, 4),
    ]:
        assert tuple(float(v) for v in s) in segs
    assert w.start is not None and w.pose_problem(w.start) is None
