"""Tests for wallfollow.sim.world and world_loader: World, the YAML world format, built-in worlds."""

from __future__ import annotations

import importlib.util
import math
import pickle
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from wallfollow.errors import ConfigError
from wallfollow.sim.geometry import point_segment_distance
from wallfollow.sim.pose import Pose
from wallfollow.sim.world import START_CLEARANCE_M, World
from wallfollow.sim.world_loader import list_worlds, load_world, split_world_start, world_from_dict
from wallfollow.sim.yaml_fields import read_yaml

REPO = Path(__file__).resolve().parents[2]

ISSUE_EXAMPLE = """\
name: office
walls:                       # polylines, metres; repeat the first point to close
  - [[0, 0], [20, 0], [20, 14], [0, 14], [0, 0]]
  - [[8, 5], [12, 5], [12, 9], [8, 9], [8, 5]]
circles:                     # optional round obstacles
  - {center: [5.0, 2.0], radius: 0.25}
start: {x_m: 1.0, y_m: 0.8, yaw_deg: 0}   # optional; or yaw_rad
side: right                  # optional: which wall to follow by default
"""


def write(tmp_path: Path, text: str, name: str = "w.yaml") -> Path:
    path = tmp_path / name
    path.write_text(textwrap.dedent(text), encoding="utf-8")
    return path


# ---------------------------------------------------------------------- the format
def test_issue_example_loads(tmp_path: Path) -> None:
    path = write(tmp_path, ISSUE_EXAMPLE)
    w = load_world(path)
    assert w.name == "office"
    assert w.source == str(path)
    assert w.segments.shape == (8, 4)
    np.testing.assert_array_equal(w.segments[0], [0, 0, 20, 0])
    np.testing.assert_array_equal(w.segments[7], [8, 9, 8, 5])
    np.testing.assert_array_equal(w.circles, [[5.0, 2.0, 0.25]])
    assert w.start == Pose(1.0, 0.8, 0.0)
    assert w.side == "right"
    assert w.bounds() == (0.0, 0.0, 20.0, 14.0)
    assert len(w.polylines) == 2 and w.polylines[1].shape == (5, 2)
    # a str path works as well as a Path
    assert load_world(str(path)).segments.shape == (8, 4)


def test_optional_keys_default(tmp_path: Path) -> None:
    w = load_world(write(tmp_path, "walls:\n  - [[0, 0], [4, 0]]\n", name="plain_wall.yaml"))
    assert w.name == "plain_wall"  # the file's stem
    assert w.start is None and w.side is None and w.description == ""
    assert w.circles.shape == (0, 3)


def test_start_mapping_forms(tmp_path: Path) -> None:
    base = "walls:\n  - [[0, 0], [10, 0], [10, 10], [0, 10], [0, 0]]\n"
    w = load_world(write(tmp_path, base + "start: {x_m: 2, y_m: 1, yaw_deg: 90}\n"))
    assert w.start == pytest.approx(Pose(2.0, 1.0, math.pi / 2))
    w = load_world(write(tmp_path, base + "start: {x_m: 2, y_m: 1, yaw_rad: 0.5}\n"))
    assert w.start == Pose(2.0, 1.0, 0.5)


@pytest.mark.parametrize(
    ("text", "split"),
    [
        ("map.yaml@2,0.8,90deg", ("map.yaml", "2,0.8,90deg")),
        ("maps/a@b/map.yaml@-1,-2,0.5rad", ("maps/a@b/map.yaml", "-1,-2,0.5rad")),
        ("maps/a@b/map.yaml", ("maps/a@b/map.yaml", None)),  # an @ in a folder name
        ("scene1", ("scene1", None)),
        ("room@home.yaml", ("room@home.yaml", None)),  # no comma: part of the name
    ],
)
def test_split_world_start(text: str, split: tuple[str, str | None]) -> None:
    assert split_world_start(text) == split


def test_description_key(tmp_path: Path) -> None:
    w = load_world(write(tmp_path, "description: a wall\nwalls:\n  - [[0, 0], [4, 0]]\n"))
    assert w.description == "a wall"


def test_world_arrays_are_read_only_copies() -> None:
    seg = np.array([[0.0, 0.0, 1.0, 0.0]])
    w = World(seg)
    seg[0, 0] = 99.0
    assert w.segments[0, 0] == 0.0
    assert not w.segments.flags.writeable and w.segments.flags.c_contiguous
    assert w.segments.dtype == np.float64
    with pytest.raises(ValueError):
        w.segments[0, 0] = 1.0
    assert "segments=1" in repr(w)


@pytest.mark.parametrize("name", ["office", "nav2_depot"])
def test_pickle_keeps_the_world_and_rebuilds_segment_polylines(name: str) -> None:
    """A drawn world pickles its polylines; a map's per-segment polylines are read-only
    views of its segments, rebuilt on unpickling, so the pickle is about the arrays'
    size (a worker gets a map world quickly)."""
    w = load_world(name)
    grid_bytes = sum(a.nbytes for a in w.grid)
    copy = pickle.loads(pickle.dumps(w))
    assert copy.name == w.name and copy.start == w.start and copy.side == w.side
    np.testing.assert_array_equal(copy.segments, w.segments)
    assert len(copy.polylines) == len(w.polylines)
    for a, b in zip(copy.polylines, w.polylines, strict=True):
        np.testing.assert_array_equal(a, b)
    assert all(a.tobytes() == b.tobytes() for a, b in zip(copy.grid, w.grid, strict=True))
    assert copy.pose_problem(w.start) is None
    if name == "nav2_depot":
        assert not w.polylines[0].flags.writeable
        assert len(pickle.dumps(w)) < 2 * (w.segments.nbytes + grid_bytes)


def test_distance_to_obstacles() -> None:
    w = World(np.array([[0.0, 0.0, 10.0, 0.0]]), np.array([[5.0, 5.0, 1.0]]))
    assert w.distance_to_obstacles_m(2.0, 1.5) == pytest.approx(1.5)
    assert w.distance_to_obstacles_m(5.0, 3.5) == pytest.approx(0.5)


# ---------------------------------------------------------------------- errors
ERROR_CASES = [
    # (yaml text, field, words in the message)
    (
        "walls: [[[0, 0], [1, 0]]]\ncolour: red\n",
        "colour",
        ["unknown key", "valid keys", "walls", "side"],
    ),
    ("walls: 3\n", "walls", ["list of polylines"]),
    ("walls:\n  - [[0, 0]]\n", "walls[0]", ["at least 2 points", "got 1"]),
    ("walls:\n  - [[0, 0], [1, 0, 2]]\n", "walls[0][1]", ["[x_m, y_m]"]),
    (
        "walls:\n  - [[0, 0], [1, 0]]\n  - [[0, 1], [1, 1], [2, 1], [.nan, 1]]\n",
        "walls[1][3]",
        ["finite"],
    ),
    ("walls:\n  - [[0, 0], [1, .inf]]\n", "walls[0][1]", ["finite"]),
    ("walls:\n  - [[0, 0], ['1', 0]]\n", "walls[0][1]", ["number", "'1'"]),
    ("walls:\n  - [[0, 0], [true, 0]]\n", "walls[0][1]", ["number"]),
    ("walls:\n  - [[0, 0], [0, 0], [1, 0]]\n", "walls[0][1]", ["repeats the previous point"]),
    ("walls:\n  - 5\n", "walls[0]", ["polyline"]),
    (
        "walls: [[[0, 0], [1, 0]]]\ncircles:\n  - {center: [1, 1], radius: -0.5}\n",
        "circles[0].radius",
        ["> 0"],
    ),
    (
        "walls: [[[0, 0], [1, 0]]]\ncircles:\n  - {center: [1, 1], radius: 0}\n",
        "circles[0].radius",
        ["> 0"],
    ),
    (
        "walls: [[[0, 0], [1, 0]]]\ncircles:\n  - {center: [1, 1]}\n",
        "circles[0].radius",
        ["missing"],
    ),
    (
        "walls: [[[0, 0], [1, 0]]]\ncircles:\n  - {center: [1, 1], radius: 1, r: 2}\n",
        "circles[0].r",
        ["unknown key", "center, radius"],
    ),
    (
        "walls: [[[0, 0], [1, 0]]]\ncircles:\n  - {center: [1], radius: 1}\n",
        "circles[0].center",
        ["[x_m, y_m]"],
    ),
    ("walls: [[[0, 0], [1, 0]]]\ncircles:\n  - [1, 1, 1]\n", "circles[0]", ["center"]),
    ("walls: [[[0, 0], [1, 0]]]\ncircles: 1\n", "circles", ["list"]),
    ("walls: [[[0, 0], [1, 0]]]\nside: middle\n", "side", ["must be 'right' or 'left'", "middle"]),
    ("walls: [[[0, 0], [1, 0]]]\nstart: [1, 2]\n", "start", ["{x_m, y_m, yaw_rad}", "yaw_deg"]),
    # a bare list does not say the yaw's unit: refused with the mapping filled in
    (
        "walls: [[[0, 0], [1, 0]]]\nstart: [2.0, 0.8, 0.5]\n",
        "start",
        ["does not say the yaw's unit", "start: {x_m: 2.0, y_m: 0.8, yaw_rad: 0.5}"],
    ),
    (
        "walls: [[[0, 0], [1, 0]]]\nstart: {x_m: 1, y_m: 2, yaw_rad: .nan}\n",
        "start.yaw_rad",
        ["finite"],
    ),
    (
        "walls: [[[0, 0], [1, 0]]]\nstart: {x_m: 1, y_m: 2, yaw_deg: '90'}\n",
        "start.yaw_deg",
        ["number"],
    ),
    (
        "walls: [[[0, 0], [1, 0]]]\nstart: {x_m: 1, y_m: 2}\n",
        "start.yaw_rad",
        ["exactly one of yaw_rad or yaw_deg"],
    ),
    (
        "walls: [[[0, 0], [1, 0]]]\nstart: {x_m: 1, y_m: 2, yaw_rad: 0, yaw_deg: 0}\n",
        "start.yaw_rad",
        ["exactly one"],
    ),
    ("walls: [[[0, 0], [1, 0]]]\nstart: {x_m: 1, yaw_rad: 0}\n", "start.y_m", ["missing"]),
    (
        "walls: [[[0, 0], [1, 0]]]\nstart: {x_m: 1, y_m: 1, yaw: 0}\n",
        "start.yaw",
        ["unknown key", "yaw_deg"],
    ),
    ("walls: [[[0, 0], [1, 0]]]\nname: ''\n", "name", ["non-empty"]),
    ("walls: []\n", "walls", ["no walls and no circles"]),
    ("name: x\n", "walls", ["missing key 'walls'"]),
    # start poses inside obstacles
    (
        "walls: [[[0, 0], [10, 0]]]\ncircles:\n  - {center: [5, 5], radius: 1}\nstart: {x_m: 5.5, y_m: 5, yaw_rad: 0}\n",
        "start",
        ["inside circles[0]"],
    ),
    (
        "walls: [[[0, 0], [10, 0]]]\nstart: {x_m: 5, y_m: 0.04, yaw_rad: 0}\n",
        "start",
        ["0.040 m from a wall", "walls[0]", "0.05"],
    ),
    (
        "walls: [[[0, 0], [10, 0]]]\ncircles:\n  - {center: [5, 5], radius: 1}\nstart: {x_m: 5, y_m: 6.03, yaw_rad: 0}\n",
        "start",
        ["circles[0]", "0.030 m"],
    ),
    (
        ISSUE_EXAMPLE.replace("x_m: 1.0, y_m: 0.8", "x_m: 10.0, y_m: 7.0"),
        "start",
        ["inside the box walls[1]", "walls[0]"],
    ),
]


@pytest.mark.parametrize(("text", "field", "words"), ERROR_CASES)
def test_bad_world_files_name_file_and_field(
    tmp_path: Path, text: str, field: str, words: list[str]
) -> None:
    path = write(tmp_path, text)
    with pytest.raises(ConfigError) as info:
        load_world(path)
    err = info.value
    assert err.source == str(path)
    assert err.field == field
    for word in words:
        assert word in err.message, (word, err.message)
    assert str(path) in str(err) and field in str(err)


def test_start_outside_every_closed_wall_is_open_space(tmp_path: Path) -> None:
    # a free-standing box with no room around it: outside it is open space
    w = load_world(
        write(
            tmp_path,
            "walls:\n  - [[0, 0], [2, 0], [2, 2], [0, 2], [0, 0]]\nstart: {x_m: 3, y_m: 1, yaw_rad: 0}\n",
        )
    )
    assert w.start == Pose(3.0, 1.0, 0.0)
    # inside a single closed polyline is inside a room, also allowed
    assert World(w.segments, polylines=w.polylines, start=(1.0, 1.0, 0.0)).start is not None


@settings(max_examples=150, deadline=None)
@given(
    box=st.tuples(
        st.floats(1.0, 8.0), st.floats(1.0, 8.0), st.floats(0.5, 3.0), st.floats(0.5, 3.0)
    ),
    px=st.floats(0.1, 19.9),
    py=st.floats(0.1, 19.9),
)
def test_start_inside_a_box_in_a_room_is_refused_exactly_there(box, px, py) -> None:
    bx, by, bw, bh = box
    room = [[0, 0], [20, 0], [20, 20], [0, 20], [0, 0]]
    rect = [[bx, by], [bx + bw, by], [bx + bw, by + bh], [bx, by + bh], [bx, by]]
    w = world_from_dict({"walls": [room, rect]})
    inside = bx < px < bx + bw and by < py < by + bh
    edge_d = min(
        point_segment_distance(px, py, w.segments).min(),
        px,
        py,
        20 - px,
        20 - py,
    )
    problem = w.pose_problem((px, py, 0.0))
    if edge_d < START_CLEARANCE_M - 1e-9:
        assert problem is not None and "from a wall" in problem
    elif edge_d > START_CLEARANCE_M + 1e-9:
        assert (problem is not None) == inside
        if inside:
            assert "inside the box walls[1]" in problem
    # the segments are exactly the polylines' consecutive point pairs
    np.testing.assert_array_equal(w.segments[4], [bx, by, bx + bw, by])


def test_start_clearance_boundary() -> None:
    seg = np.array([[0.0, 0.0, 10.0, 0.0]])
    assert World(seg, start=(5.0, START_CLEARANCE_M + 1e-9, 0.0)).start is not None
    with pytest.raises(ConfigError):
        World(seg, start=(5.0, START_CLEARANCE_M - 1e-9, 0.0))


_MANY_SEGMENTS = np.random.default_rng(3).uniform(0.0, 10.0, (1500, 4))


@settings(max_examples=200, deadline=None)
@given(
    k=st.integers(0, _MANY_SEGMENTS.shape[0] - 1),
    t=st.floats(0.0, 1.0),
    offset=st.tuples(st.floats(-0.3, 0.3), st.floats(-0.3, 0.3)),
    clearance=st.floats(0.01, 0.3),
)
def test_pose_problem_in_a_large_world_is_the_pass_over_every_segment(
    k, t, offset, clearance
) -> None:
    """In a world of many segments the start check asks the grid first; what it says
    is what a pass over every segment says (a pose near a segment, clearances either side
    of its distance), and it names the nearest wall."""
    w = World(_MANY_SEGMENTS)
    x0, y0, x1, y1 = _MANY_SEGMENTS[k]
    px, py = x0 + t * (x1 - x0) + offset[0], y0 + t * (y1 - y0) + offset[1]
    d = point_segment_distance(px, py, _MANY_SEGMENTS)
    problem = w.pose_problem((px, py, 0.0), clearance_m=clearance)
    if d.min() < clearance:
        assert problem is not None and f"walls[{int(np.argmin(d))}])" in problem
        assert f"{d.min():.3f} m from a wall" in problem
    else:
        assert problem is None


def test_yaml_syntax_error_names_line(tmp_path: Path) -> None:
    path = write(tmp_path, "walls:\n  - [[0, 0], [1, 0]]\nside: [right\n")
    with pytest.raises(ConfigError) as info:
        load_world(path)
    assert info.value.source == str(path)
    assert "YAML syntax error at line" in info.value.message
    assert "line 4" in info.value.message or "line 3" in info.value.message


def test_duplicate_keys_are_refused(tmp_path: Path) -> None:
    path = write(tmp_path, "walls:\n  - [[0, 0], [1, 0]]\nside: right\nside: left\n")
    with pytest.raises(ConfigError) as info:
        load_world(path)
    assert (
        info.value.field == "side"
        and "twice" in info.value.message
        and "line 4" in info.value.message
    )


@pytest.mark.parametrize(
    ("text", "words"),
    [
        ("", ["empty"]),
        ("- 1\n- 2\n", ["expected a mapping", "walls"]),
        ("just text\n", ["expected a mapping"]),
    ],
)
def test_empty_or_not_a_mapping(tmp_path: Path, text: str, words: list[str]) -> None:
    path = write(tmp_path, text)
    with pytest.raises(ConfigError) as info:
        load_world(path)
    assert info.value.source == str(path)
    for word in words:
        assert word in info.value.message


def test_missing_file_and_directory(tmp_path: Path) -> None:
    missing = tmp_path / "nope.yaml"
    with pytest.raises(ConfigError) as info:
        load_world(missing)
    assert info.value.source == str(missing) and "not found" in info.value.message
    with pytest.raises(ConfigError) as info:
        read_yaml(tmp_path)
    assert "directory" in info.value.message


def test_unknown_name_lists_builtins() -> None:
    with pytest.raises(ConfigError) as info:
        load_world("scene9")
    msg = info.value.message
    assert "scene9" in msg and "scene1" in msg and "office" in msg


def test_not_utf8(tmp_path: Path) -> None:
    path = tmp_path / "bin.yaml"
    path.write_bytes(b"walls: \xff\xfe\n")
    with pytest.raises(ConfigError) as info:
        load_world(path)
    assert "UTF-8" in info.value.message


def test_world_constructor_validates() -> None:
    with pytest.raises(ConfigError) as info:
        World(np.zeros((3, 3)))
    assert info.value.field == "segments"
    with pytest.raises(ConfigError) as info:
        World(np.array([[0.0, 0.0, np.nan, 1.0]]))
    assert info.value.field == "segments[0][2]"
    with pytest.raises(ConfigError) as info:
        World(np.array([[0.0, 0.0, 1.0, 1.0]]), np.array([[0.0, 0.0, -1.0]]))
    assert info.value.field == "circles[0]"
    with pytest.raises(ConfigError) as info:
        World(np.array([[0.0, 0.0, 1.0, 1.0]]), side="up")
    assert info.value.field == "side"
    with pytest.raises(ConfigError) as info:
        World(np.array([[0.0, 0.0, 1.0, 1.0]]), start=(0.0, math.inf, 0.0))
    assert info.value.field == "start"


def test_overrides(tmp_path: Path) -> None:
    path = write(tmp_path, ISSUE_EXAMPLE)
    w = load_world(path, start=(2.0, 12.0, math.pi), side="left")
    assert w.start == Pose(2.0, 12.0, math.pi) and w.side == "left"
    assert w.name == "office" and w.segments.shape == (8, 4)
    with pytest.raises(ConfigError) as info:
        load_world(path, start=(10.0, 7.0, 0.0))
    assert info.value.field == "start" and "inside the box" in info.value.message
    with pytest.raises(ConfigError) as info:
        load_world(path, side="both")
    assert info.value.field == "side"
    with pytest.raises(ConfigError) as info:
        load_world(path, start=(1.0, 2.0))
    assert info.value.field == "start"


def test_world_from_dict_in_memory() -> None:
    w = world_from_dict({"walls": [[[0, 0], [3, 4]]]})
    assert w.source is None and w.name == "world"
    np.testing.assert_array_equal(w.segments, [[0, 0, 3, 4]])
    with pytest.raises(ConfigError) as info:
        world_from_dict({"walls": [[[0, 0]]]})
    assert info.value.source is None and info.value.field == "walls[0]"


def test_file_beats_builtin_name(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)
    write(tmp_path, "walls:\n  - [[0, 0], [4, 0]]\n", name="scene1")
    assert load_world("scene1").segments.shape == (1, 4)


# ---------------------------------------------------------------------- built-in worlds
REQUIRED_WORLDS = [
    "scene1",
    "scene2",
    "corridor",
    "u_turn",
    "doorway",
    "pillar",
    "curved",
    "office",
]
ALL_WORLDS = [*REQUIRED_WORLDS, "map_example"]


def test_list_worlds() -> None:
    listed = list_worlds()
    names = [n for n, _ in listed]
    assert names == sorted(names)
    assert set(ALL_WORLDS) <= set(names)
    for name, desc in listed:
        assert desc and "\n" not in desc, name
        assert load_world(name).description.startswith(desc)


def _followed_wall(w: World) -> tuple[int, int, float]:
    """(polyline index, segment index within it, distance) of the wall nearest the start."""
    assert w.start is not None
    best = (-1, -1, math.inf)
    for i, poly in enumerate(w.polylines):
        segs = np.hstack((poly[:-1], poly[1:]))
        d = point_segment_distance(w.start.x, w.start.y, segs)
        j = int(np.argmin(d))
        if d[j] < best[2]:
            best = (i, j, float(d[j]))
    return best


def _turns_deg(poly: np.ndarray, reverse: bool) -> np.ndarray:
    """Signed turn (degrees, left positive) at every vertex of a closed polyline."""
    p = poly[::-1] if reverse else poly
    d = np.diff(p, axis=0)
    heading = np.arctan2(d[:, 1], d[:, 0])
    turn = np.diff(np.concatenate((heading, heading[:1])))
    return np.degrees((turn + math.pi) % (2 * math.pi) - math.pi)


@pytest.mark.parametrize("name", ALL_WORLDS)
def test_builtin_start_is_next_to_a_wall_heading_along_it(name: str) -> None:
    w = load_world(name)
    assert w.source == f"builtin:{name}" and w.name == name
    assert w.start is not None and w.side == "right"
    assert w.pose_problem(w.start) is None
    i, j, dist = _followed_wall(w)
    assert dist == pytest.approx(0.8, abs=1e-6)
    x0, y0, x1, y1 = w.polylines[i][j].tolist() + w.polylines[i][j + 1].tolist()
    wall_dir = math.atan2(y1 - y0, x1 - x0)
    cos_angle = math.cos(w.start.yaw - wall_dir)
    assert abs(cos_angle) == pytest.approx(1.0, abs=1e-9)  # heading along the wall
    # the wall is on the robot's right: the start is to the left of the wall direction
    # when heading with it, to its right when heading against it
    cross = (x1 - x0) * (w.start.y - y0) - (y1 - y0) * (w.start.x - x0)
    assert (cross > 0) == (cos_angle > 0)


# name -> (inner corners, outer corners, loop length in metres) of the followed loop
LOOPS = {
    "scene1": (6, 2, 74.0),
    "corridor": (4, 0, 66.0),
    "u_turn": (6, 2, 64.4),
    "doorway": (8, 4, 80.8),
    "pillar": (0, 4, 20.0),
    "office": (24, 20, 189.4),
}


def _followed_loop(w: World) -> tuple[np.ndarray, bool]:
    """The closed polyline followed from the start, and whether to walk it reversed so
    that the robot's heading runs with it."""
    i, j, _ = _followed_wall(w)
    poly = w.polylines[i]
    assert np.array_equal(poly[0], poly[-1]), "the followed wall is a closed loop"
    d = poly[j + 1] - poly[j]
    return poly, math.cos(w.start.yaw - math.atan2(d[1], d[0])) < 0


@pytest.mark.parametrize("name", sorted(LOOPS))
def test_closed_loop_corners_and_length(name: str) -> None:
    w = load_world(name)
    poly, reverse = _followed_loop(w)
    turns = _turns_deg(poly, reverse)
    inner, outer, length = LOOPS[name]
    # right-wall following: the robot turns left at inner corners, right at outer ones
    assert int((turns > 30).sum()) == inner
    assert int((turns < -30).sum()) == outer
    assert float(np.hypot(*np.diff(poly, axis=0).T).sum()) == pytest.approx(length)


def test_scene1_requirements() -> None:
    inner, outer, length = LOOPS["scene1"]
    assert inner >= 4 and outer >= 2 and length >= 60.0
    w = load_world("scene1")
    # the start is on a long straight wall (>= 10 m) with >= 2 m of it behind the robot
    i, j, _ = _followed_wall(w)
    a, b = w.polylines[i][j], w.polylines[i][j + 1]
    assert np.hypot(*(b - a)) >= 10.0
    assert np.hypot(w.start.x - a[0], w.start.y - a[1] - 0.8) >= 2.0


def test_scene2_is_scene1_plus_obstacles_at_the_wall() -> None:
    s1, s2 = load_world("scene1"), load_world("scene2")
    np.testing.assert_array_equal(s1.polylines[0], s2.polylines[0])
    outline = s1.segments
    obstacles: list[np.ndarray] = [p for p in s2.polylines[1:]]
    obstacles += [
        np.column_stack((c[0] + c[2] * np.cos(t), c[1] + c[2] * np.sin(t)))
        for c in s2.circles
        for t in [np.linspace(0, 2 * math.pi, 721)]
    ]
    assert len(obstacles) >= 5
    for pts in obstacles:
        dist = np.array([point_segment_distance(x, y, outline).min() for x, y in pts])
        assert dist.min() <= 0.25 + 1e-6  # attached, or a gap the 0.4 m robot cannot pass
        assert dist.max() > 0.6  # reaches into the path of a 0.2 m body held at 0.8 m


def test_curved_is_made_of_short_segments() -> None:
    w = load_world("curved")
    poly, reverse = _followed_loop(w)
    lengths = np.hypot(*np.diff(poly, axis=0).T)
    turns = _turns_deg(poly, reverse)
    assert int((lengths <= 0.5).sum()) >= 100
    gentle = (np.abs(turns) > 0.1) & (np.abs(turns) < 10.0)
    assert int(gentle.sum()) >= 100
    # the wave bends both ways, the semicircle turns through 180 degrees in total
    assert (turns[gentle] > 0).any() and (turns[gentle] < 0).any()
    assert lengths.sum() >= 60.0


def test_generated_worlds_are_up_to_date() -> None:
    spec = importlib.util.spec_from_file_location(
        "make_worlds", REPO / "scripts" / "make_worlds.py"
    )
    assert spec is not None and spec.loader is not None
    mod = importlib.util.module_from_spec(spec)
    sys.modules["make_worlds"] = mod
    try:
        spec.loader.exec_module(mod)
        for name, content in mod.outputs().items():
            path = REPO / "src" / "wallfollow" / "sim" / "worlds" / name
            assert path.read_bytes() == content, (
                f"{name} is stale: run python scripts/make_worlds.py"
            )
    finally:
        sys.modules.pop("make_worlds", None)


def _ray_hit_m(px: float, py: float, dx: float, dy: float, segs: np.ndarray) -> float:
    """Distance along the unit ray from (px, py) to the first segment it crosses."""
    ex, ey = segs[:, 2] - segs[:, 0], segs[:, 3] - segs[:, 1]
    wx, wy = segs[:, 0] - px, segs[:, 1] - py
    den = dx * ey - dy * ex
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (wx * ey - wy * ex) / den
        u = (wx * dy - wy * dx) / den
    hit = (np.abs(den) > 1e-12) & (t > 1e-9) & (u >= -1e-9) & (u <= 1 + 1e-9)
    return float(t[hit].min()) if hit.any() else math.inf


@pytest.mark.parametrize("name", [*sorted(LOOPS), "curved"])
def test_passages_and_doors_are_wide_enough(name: str) -> None:
    """Straight across from every wall piece of the loop (along its inward normal) the
    next wall is >= 2 m away (passages), and >= 1.2 m from the short jamb faces (doors):
    room for a 0.2 m body holding 0.8 m from the wall."""
    w = load_world(name)
    poly, reverse = _followed_loop(w)
    walk = poly[::-1] if reverse else poly  # in the robot's direction: the free side is left
    for (x0, y0), (x1, y1) in zip(walk[:-1], walk[1:], strict=True):
        length = math.hypot(x1 - x0, y1 - y0)
        nx, ny = -(y1 - y0) / length, (x1 - x0) / length
        ts = np.linspace(0.05, 0.95, 19) if length >= 1.0 else [0.5]
        across = min(
            _ray_hit_m(
                x0 + t * (x1 - x0) + 1e-6 * nx, y0 + t * (y1 - y0) + 1e-6 * ny, nx, ny, w.segments
            )
            for t in ts
        )
        assert across >= (2.0 if length >= 1.0 else 1.2), (name, (x0, y0), (x1, y1), across)


def test_docs_world_table_is_current() -> None:
    spec = importlib.util.spec_from_file_location(
        "world_table", REPO / "scripts" / "world_table.py"
    )
    assert spec is not None and spec.loader is not None
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    doc = (REPO / "docs" / "worlds.md").read_text(encoding="utf-8")
    start, end = "<!-- world-table:start -->\n", "<!-- world-table:end -->"
    table = doc[doc.index(start) + len(start) : doc.index(end)]
    assert table == mod.world_table(), (
        "docs/worlds.md is stale: paste python scripts/world_table.py"
    )
