"""Hypothesis fuzzing of the file loaders and LaserScan.from_msg (bounded: CI runs it).

Inputs: structured documents built from each loader's own keys with hostile values
(NaN, inf, huge, wrong types, deep nesting), raw bytes, byte-level mutations of valid
files, and hand-written hostile YAML (alias bombs, Python tags). The contract is in
``fuzz_targets``: a valid object or the loader's own error naming the file/field,
within the time limit.
"""

from __future__ import annotations

import math
import tempfile
import zlib
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest
import yaml
from fuzz_targets import (
    check_dvw_params_file,
    check_map_files,
    check_scan_msg,
    check_world_file,
    time_limit,
)
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from wallfollow.control.dvw import DVWParams
from wallfollow.errors import ConfigError
from wallfollow.sim.world_loader import builtin_world_path

FUZZ = settings(max_examples=120, deadline=None, suppress_health_check=[HealthCheck.too_slow])

SCALARS = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(-(10**20), 10**20),
    st.floats(allow_nan=True, allow_infinity=True),
    st.text(max_size=12),
    st.sampled_from(["right", "left", "trinary", "scale", "raw", ".inf", "nan", "1e309", "map.pgm"]),
)
VALUES = st.recursive(
    SCALARS,
    lambda inner: st.one_of(st.lists(inner, max_size=5), st.dictionaries(st.text(max_size=8), inner, max_size=4)),
    max_leaves=30,
)
POINTS = st.lists(st.one_of(st.lists(st.floats(allow_nan=True, allow_infinity=True), min_size=0, max_size=3), VALUES),
                  max_size=6)  # fmt: skip


def _dump(doc) -> bytes:
    return yaml.safe_dump(doc, allow_unicode=True).encode("utf-8")


def _mutate(data: bytes, flips: list[tuple[int, int]], cut: float | None) -> bytes:
    b = bytearray(data)
    for pos, val in flips:
        if b:
            b[pos % len(b)] = val
    if cut is not None:
        b = b[: int(len(b) * cut)]
    return bytes(b)


MUTATIONS = st.tuples(
    st.lists(st.tuples(st.integers(0, 10**6), st.integers(0, 255)), max_size=6),
    st.one_of(st.none(), st.floats(0.0, 1.0)),
)

WORLD_DOCS = st.fixed_dictionaries(
    {},
    optional={
        "walls": st.one_of(st.lists(POINTS, max_size=4), VALUES),
        "circles": st.one_of(
            st.lists(st.fixed_dictionaries({}, optional={"center": VALUES, "radius": VALUES}), max_size=3), VALUES
        ),
        "start": st.one_of(st.fixed_dictionaries({}, optional={k: VALUES for k in ("x_m", "y_m", "yaw_rad", "yaw_deg")}),
                           VALUES),  # fmt: skip
        "side": VALUES,
        "name": VALUES,
        "description": VALUES,
        "extra_key": VALUES,
    },
)


@pytest.fixture(scope="module")
def workdir():
    with tempfile.TemporaryDirectory() as d:
        yield Path(d)


# ---------------------------------------------------------------------- worlds
@FUZZ
@given(doc=WORLD_DOCS)
def test_world_documents(workdir, doc) -> None:
    check_world_file(_dump(doc), workdir / "world.yaml")


@FUZZ
@given(mutation=MUTATIONS, name=st.sampled_from(["scene1", "scene2", "pillar", "office"]))
def test_world_files_mutated(workdir, mutation, name) -> None:
    path = builtin_world_path(name)
    assert path is not None
    check_world_file(_mutate(Path(path).read_bytes(), *mutation), workdir / "world.yaml")


@FUZZ
@given(data=st.binary(max_size=400))
def test_world_raw_bytes(workdir, data) -> None:
    check_world_file(data, workdir / "world.yaml")


# ---------------------------------------------------------------------- DVW params
DVW_DOCS = st.dictionaries(
    st.one_of(st.sampled_from(DVWParams.valid_keys()), st.text(max_size=10)),
    st.one_of(VALUES, st.lists(st.floats(allow_nan=True, allow_infinity=True), max_size=10)),
    max_size=6,
)


@FUZZ
@given(doc=st.one_of(DVW_DOCS, VALUES))
def test_dvw_params_documents(workdir, doc) -> None:
    check_dvw_params_file(_dump(doc), workdir / "params.yaml")


@FUZZ
@given(data=st.binary(max_size=300), mutation=MUTATIONS)
def test_dvw_params_bytes(workdir, data, mutation) -> None:
    check_dvw_params_file(data, workdir / "params.yaml")
    valid = _dump({"kp_theta": 0.3, "wall_beam_angles_deg": [0, -4.5, -6, -9, -18, -45, -60, -90], "side": "left"})
    check_dvw_params_file(_mutate(valid, *mutation), workdir / "params.yaml")


# ---------------------------------------------------------------------- hostile YAML
ALIAS_BOMB = b"""\
a: &a [0, 0]
b: &b [*a, *a, *a, *a, *a, *a, *a, *a, *a]
c: &c [*b, *b, *b, *b, *b, *b, *b, *b, *b]
d: &d [*c, *c, *c, *c, *c, *c, *c, *c, *c]
e: &e [*d, *d, *d, *d, *d, *d, *d, *d, *d]
f: &f [*e, *e, *e, *e, *e, *e, *e, *e, *e]
g: &g [*f, *f, *f, *f, *f, *f, *f, *f, *f]
h: &h [*g, *g, *g, *g, *g, *g, *g, *g, *g]
i: &i [*h, *h, *h, *h, *h, *h, *h, *h, *h]
"""


@pytest.mark.parametrize("key", ["walls", "name", "start", "side", "circles", "kp_theta", "wall_beam_angles_deg"])
def test_alias_bombs_are_refused_quickly(workdir, key) -> None:
    """A billion-laughs document (9^8 leaves through aliases) under any key: the error
    message must not try to print the whole expansion."""
    text = ALIAS_BOMB + f"{key}: *i\n".encode()
    err = check_world_file(text, workdir / "bomb.yaml")
    assert isinstance(err, ConfigError) and len(str(err)) < 2000
    err = check_dvw_params_file(text, workdir / "bomb_params.yaml")
    assert isinstance(err, ConfigError) and len(str(err)) < 2000


PYTHON_TAGS = [
    b"walls: !!python/object/apply:os.system ['touch {marker}']\n",
    b"!!python/object/new:os.system ['touch {marker}']\n",
    b"kp_theta: !!python/name:os.system\n",
]


@pytest.mark.parametrize("template", PYTHON_TAGS)
def test_python_tags_are_refused_and_never_run(workdir, template) -> None:
    marker = workdir / "pwned"
    text = template.replace(b"{marker}", str(marker).encode())
    for check, name in ((check_world_file, "tag_world.yaml"), (check_dvw_params_file, "tag_params.yaml")):
        err = check(text, workdir / name)
        assert isinstance(err, ConfigError)
    assert not marker.exists()


def test_only_safe_yaml_loaders_in_the_tree() -> None:
    """Every ``yaml.load`` call in src passes a SafeLoader subclass; nothing uses
    ``unsafe_load``, ``full_load``, ``FullLoader``, ``UnsafeLoader`` or a bare ``Loader``."""
    import re

    src = Path(__file__).resolve().parents[2] / "src"
    bad = re.compile(r"yaml\.(unsafe_load|full_load|load_all|FullLoader|UnsafeLoader|Loader\b)|Loader=yaml\.Loader")
    calls = re.compile(r"yaml\.load\((?P<args>[^)]*)\)")
    offenders = []
    for path in src.rglob("*.py"):
        text = path.read_text(encoding="utf-8")
        offenders += [f"{path}: {m.group(0)}" for m in bad.finditer(text)]
        for m in calls.finditer(text):
            loader = re.search(r"Loader\s*=\s*([\w.]+)", m.group("args"))
            if loader is None:
                offenders.append(f"{path}: yaml.load without a Loader")
                continue
            name = loader.group(1).split(".")[-1]
            cls = getattr(yaml, name, None)
            if cls is None:  # a local class: it must say it subclasses SafeLoader
                if not re.search(rf"class {name}\(yaml\.(Safe|CSafe)Loader\)", text):
                    offenders.append(f"{path}: {name} is not a SafeLoader subclass")
            elif not issubclass(cls, yaml.SafeLoader):
                offenders.append(f"{path}: {name}")
    assert offenders == []


# ---------------------------------------------------------------------- map_server maps
def _pgm(width: int, height: int, maxval: int, body: bytes) -> bytes:
    return f"P5\n{width} {height}\n{maxval}\n".encode() + body


def _png_header(width: int, height: int) -> bytes:
    """A PNG signature and IHDR chunk claiming ``width x height`` (8-bit grey), with a
    valid CRC, followed by a tiny IDAT: a decompression-bomb-like header."""

    def chunk(kind: bytes, data: bytes) -> bytes:
        return len(data).to_bytes(4, "big") + kind + data + zlib.crc32(kind + data).to_bytes(4, "big")

    ihdr = width.to_bytes(4, "big") + height.to_bytes(4, "big") + bytes([8, 0, 0, 0, 0])
    return b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) + chunk(b"IDAT", zlib.compress(b"\0" * 64)) + chunk(b"IEND", b"")


MAP_DOCS = st.fixed_dictionaries(
    {"image": st.one_of(st.just("map.pgm"), VALUES)},
    optional={
        "resolution": st.one_of(st.floats(allow_nan=True, allow_infinity=True), VALUES),
        "origin": st.one_of(st.lists(st.floats(allow_nan=True, allow_infinity=True), max_size=4), VALUES),
        "negate": st.one_of(st.integers(-2, 2), VALUES),
        "occupied_thresh": st.one_of(st.floats(-1, 2), VALUES),
        "free_thresh": st.one_of(st.floats(-1, 2), VALUES),
        "mode": VALUES,
        "start": VALUES,
        "side": VALUES,
        "name": VALUES,
    },
)
IMAGES = st.one_of(
    st.builds(_pgm, st.integers(0, 40), st.integers(0, 40), st.sampled_from([0, 1, 255, 256, 65535, 70000]),
              st.binary(max_size=2000)),  # fmt: skip
    st.builds(_png_header, st.integers(0, 2**31 - 1), st.integers(0, 2**31 - 1)),
    st.binary(max_size=200),
)


@FUZZ
@given(doc=MAP_DOCS, image=IMAGES)
def test_map_server_maps(workdir, doc, image) -> None:
    check_map_files(_dump(doc), image, workdir / "map.yaml", "map.pgm")


def _valid_map_yaml() -> bytes:
    return _dump({"image": "map.pgm", "resolution": 0.05, "origin": [0.0, 0.0, 0.0], "negate": 0,
                  "occupied_thresh": 0.65, "free_thresh": 0.196})  # fmt: skip


@pytest.mark.parametrize(("width", "height"), [(100_000, 100_000), (2**31 - 1, 2**31 - 1), (40_000_001, 1)])
def test_decompression_bomb_header_is_refused_before_decoding(workdir, width, height) -> None:
    """A PNG claiming 10^10 pixels (a few hundred bytes on disk) is refused from its
    header: quickly, without allocating the image (tracemalloc peak stays small)."""
    import tracemalloc

    tracemalloc.start()
    try:
        with time_limit(5.0):
            err = check_map_files(_valid_map_yaml(), _png_header(width, height), workdir / "bomb.yaml", "map.pgm")
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert isinstance(err, ConfigError) and err.field == "image"
    assert "pixels" in str(err) or "too large" in str(err)
    assert peak < 50_000_000


def test_a_valid_map_loads(workdir) -> None:
    body = np.full((20, 30), 254, np.uint8)
    body[0, :] = body[-1, :] = body[:, 0] = body[:, -1] = 0
    world = check_map_files(_valid_map_yaml(), _pgm(30, 20, 255, body.tobytes()), workdir / "ok.yaml", "map.pgm")
    assert not isinstance(world, ConfigError) and world.segments.shape[0] >= 4


# ---------------------------------------------------------------------- LaserScan.from_msg
NUMBERS = st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.integers(-(10**30), 10**30), VALUES)
RANGES = st.one_of(
    st.lists(st.floats(allow_nan=True, allow_infinity=True), max_size=50),
    st.builds(lambda n, v: np.full(n, v), st.integers(0, 50), st.floats(allow_nan=True, allow_infinity=True)),
    st.builds(lambda shape: np.zeros(shape), st.lists(st.integers(0, 3), min_size=0, max_size=3).map(tuple)),
    VALUES,
)
STAMPS = st.one_of(
    VALUES,
    st.fixed_dictionaries({}, optional={"stamp": st.one_of(VALUES, st.fixed_dictionaries(
        {}, optional={k: NUMBERS for k in ("sec", "nanosec", "secs", "nsecs")}))}),
)  # fmt: skip
MSG_FIELDS = st.fixed_dictionaries(
    {},
    optional={
        "angle_min": NUMBERS,
        "angle_max": NUMBERS,
        "angle_increment": NUMBERS,
        "range_min": NUMBERS,
        "range_max": NUMBERS,
        "ranges": RANGES,
        "intensities": RANGES,
        "header": STAMPS,
        "stamp_s": NUMBERS,
    },
)


def _as_object(fields: dict):
    ns = SimpleNamespace(**{k: v for k, v in fields.items() if k != "header"})
    header = fields.get("header")
    if isinstance(header, dict):
        ns.header = SimpleNamespace(**{k: SimpleNamespace(**v) if isinstance(v, dict) else v for k, v in header.items()})
    elif header is not None:
        ns.header = header
    return ns


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(fields=MSG_FIELDS, as_object=st.booleans())
def test_scan_messages(fields, as_object) -> None:
    check_scan_msg(_as_object(fields) if as_object else fields)


@settings(max_examples=200, deadline=None)
@given(
    n=st.integers(1, 400),
    inc=st.floats(-0.1, 0.1).filter(lambda v: v != 0.0),
    angle_min=st.floats(-7.0, 7.0),
    rmin=st.floats(0.0, 1.0),
    rmax=st.one_of(st.floats(1.0, 100.0), st.just(math.inf)),
    angle_max_offset=st.floats(-1.0, 1.0),
)
def test_scan_messages_near_valid(n, inc, angle_min, rmin, rmax, angle_max_offset) -> None:
    """Almost-right messages: the angle_max check and the full-circle limit decide."""
    msg = {"angle_min": angle_min, "angle_increment": inc, "range_min": rmin, "range_max": rmax,
           "ranges": [1.0] * n, "angle_max": angle_min + (n - 1) * inc + angle_max_offset}  # fmt: skip
    check_scan_msg(msg)


def test_non_messages() -> None:
    for msg in (None, 3, "scan", b"\x00", [], [1, 2], object(), {"ranges": None}):
        check_scan_msg(msg)


@pytest.mark.parametrize("ranges", [{}, {"a": 1}, [""], ["1.0", "x"], [[1.0, 2.0], [3.0]], [{"r": 1}]])
def test_from_msg_bad_ranges_is_a_scan_error(ranges) -> None:
    """Regression (found by test_scan_messages): ranges that numpy cannot turn into
    floats raised a bare TypeError/ValueError from np.asarray instead of a ScanError."""
    from wallfollow import LaserScan
    from wallfollow.errors import ScanError

    with pytest.raises(ScanError) as err:
        LaserScan.from_msg({"angle_min": 0.0, "angle_increment": 0.01, "range_min": 0.0, "range_max": 5.0,
                            "ranges": ranges})  # fmt: skip
    assert err.value.field in ("ranges", "ranges_m")
