"""Fuzzing the bag reader behind ``wallfollow replay`` with truncated and corrupted
bags: rosbag1 ``.bag``, bare ``.mcap`` and rosbag2 SQLite ``.db3``. Each must replay or
raise ``ConfigError`` naming the bag, within the time limit; never a crash from
rosbags, sqlite, lz4 or numpy, never a hang."""

from __future__ import annotations

import shutil
import tempfile
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("rosbags")

from fuzz_targets import check_bag  # noqa: E402
from hypothesis import HealthCheck, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402
from rosbags.rosbag1 import Writer as Writer1  # noqa: E402
from rosbags.rosbag2 import StoragePlugin  # noqa: E402
from rosbags.rosbag2 import Writer as Writer2  # noqa: E402
from rosbags.typesys import Stores, get_typestore  # noqa: E402

from wallfollow.errors import ConfigError  # noqa: E402
from wallfollow.runs.replay import ReplayResult  # noqa: E402

SCAN_T = "sensor_msgs/msg/LaserScan"


def _scan(store, t_ns: int, ros1: bool):
    t = store.types
    stamp = t["builtin_interfaces/msg/Time"](sec=t_ns // 10**9, nanosec=t_ns % 10**9)
    header = t["std_msgs/msg/Header"](**({"seq": 0} if ros1 else {}), stamp=stamp, frame_id="laser")
    ranges = np.full(360, 2.0, np.float32)
    ranges[180:270] = 0.8  # a right wall
    return t[SCAN_T](header=header, angle_min=-np.pi, angle_max=np.pi - np.radians(1.0),
                     angle_increment=np.radians(1.0), time_increment=0.0, scan_time=0.1, range_min=0.15,
                     range_max=5.0, ranges=ranges, intensities=np.zeros(0, np.float32))  # fmt: skip


def _templates(base: Path) -> dict[str, bytes]:
    out: dict[str, bytes] = {}
    ros1 = get_typestore(Stores.ROS1_NOETIC)
    ros2 = get_typestore(Stores.ROS2_HUMBLE)
    times = [10**9 + k * 10**8 for k in range(6)]
    with Writer1(base / "t.bag") as w:
        c = w.add_connection("/scan", SCAN_T, typestore=ros1)
        for t in times:
            w.write(c, t, ros1.serialize_ros1(_scan(ros1, t, True), SCAN_T))
    out[".bag"] = (base / "t.bag").read_bytes()
    for plugin, suffix in ((StoragePlugin.MCAP, ".mcap"), (StoragePlugin.SQLITE3, ".db3")):
        d = base / f"b{suffix[1:]}"
        with Writer2(d, version=9, storage_plugin=plugin) as w:
            c = w.add_connection("/scan", SCAN_T, typestore=ros2)
            for t in times:
                w.write(c, t, ros2.serialize_cdr(_scan(ros2, t, False), SCAN_T))
        out[suffix] = next(d.glob(f"*{suffix}")).read_bytes()
        shutil.rmtree(d)
    return out


def _assert_replayed_or_refused(out, scans_in_template: int = 6) -> None:
    """A ``ConfigError`` on the bag (``check_bag`` has checked that it names the file),
    or a replay of no more scans than the template holds, one finite command per scan
    used."""
    if isinstance(out, ConfigError):
        assert out.field == "bag", out
        return
    assert out.scans_read <= scans_in_template and out.scans_used + out.skipped == out.scans_read
    assert len(out.v_mps) == len(out.w_radps) == out.scans_used
    assert np.isfinite(out.v_mps).all() and np.isfinite(out.w_radps).all()


@pytest.fixture(scope="module")
def bags():
    with tempfile.TemporaryDirectory() as d:
        base = Path(d)
        yield base, _templates(base)


@pytest.mark.parametrize("suffix", [".bag", ".mcap", ".db3"])
def test_the_templates_replay(bags, suffix) -> None:
    base, templates = bags
    result = check_bag(templates[suffix], base / f"ok{suffix}")
    assert isinstance(result, ReplayResult) and result.scans_used == 6
    _assert_replayed_or_refused(result)


@pytest.mark.parametrize("suffix", [".bag", ".mcap", ".db3"])
def test_every_truncation_point_class(bags, suffix) -> None:
    """Cut at 0 bytes, inside the header, and at 25 evenly spaced points."""
    base, templates = bags
    data = templates[suffix]
    cuts = sorted({0, 1, 7, 13, *np.linspace(16, len(data) - 1, 25).astype(int).tolist()})
    outcomes = [check_bag(data[:cut], base / f"cut{suffix}") for cut in cuts]
    assert all(isinstance(out, ConfigError) for out in outcomes[:4])  # no header: nothing to read
    for out in outcomes:
        _assert_replayed_or_refused(out)


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
@given(
    suffix=st.sampled_from([".bag", ".mcap", ".db3"]),
    flips=st.lists(st.tuples(st.floats(0.0, 1.0, exclude_max=True), st.integers(0, 255)), min_size=1, max_size=8),
    cut=st.one_of(st.none(), st.floats(0.0, 1.0)),
    splice=st.one_of(st.none(), st.tuples(st.floats(0.0, 1.0), st.binary(min_size=1, max_size=64))),
)
def test_corrupted_bags(bags, suffix, flips, cut, splice) -> None:
    base, templates = bags
    b = bytearray(templates[suffix])
    for where, value in flips:
        b[int(where * len(b))] = value
    if splice is not None:
        at = int(splice[0] * len(b))
        b[at : at + len(splice[1])] = splice[1]
    if cut is not None:
        b = b[: int(cut * len(b))]
    _assert_replayed_or_refused(check_bag(bytes(b), base / f"fuzz{suffix}"))


@pytest.mark.parametrize("length", [2**64 - 1, 2**40])
def test_huge_record_length_in_an_mcap_is_a_config_error(bags, length) -> None:
    """Regression (found by atheris_fuzz.py bag): a corrupted MCAP record length made
    rosbags try to read that many bytes and raise MemoryError out of replay_bag."""
    base, templates = bags
    b = bytearray(templates[".mcap"])
    assert b[:8] == b"\x89MCAP0\r\n"
    b[9:17] = length.to_bytes(8, "little")  # the first record: opcode, then uint64 length
    err = check_bag(bytes(b), base / "huge.mcap")
    assert isinstance(err, ConfigError) and err.field == "bag"


@pytest.mark.parametrize("suffix", [".bag", ".mcap", ".db3"])
def test_truncated_bags_are_config_errors_not_library_errors(bags, suffix) -> None:
    """Regression (found by test_every_truncation_point_class): a .db3 cut mid-file raised
    apsw.CorruptError while reading messages."""
    base, templates = bags
    data = templates[suffix]
    for frac in (0.3, 0.5, 0.7, 0.9):
        out = check_bag(data[: int(len(data) * frac)], base / f"trunc{suffix}")
        assert isinstance(out, ConfigError) and out.field == "bag", out
        assert "cannot read the bag" in str(out)
