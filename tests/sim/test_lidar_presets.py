"""Lidar presets and lidar description files (``--lidar PRESET|FILE.yaml``)."""

from __future__ import annotations

import math
import pickle

import pytest

from wallfollow.errors import ConfigError
from wallfollow.runs.profiles import get_profile, with_lidar
from wallfollow.sim.lidar import LidarParams
from wallfollow.sim.lidar_presets import LIDAR_PRESETS, lidar_items, lidar_names, load_lidar


def test_the_paper_profiles_keep_their_lidars_and_the_presets_name_them() -> None:
    assert load_lidar("paper") == get_profile("paper-sim").lidar
    assert load_lidar("rplidar-a1") == get_profile("paper-robot").lidar
    sim = get_profile("paper-sim").lidar
    assert (sim.num_beams, sim.range_max_m, sim.noise_sigma_m, sim.rate_hz) == (360, 5.0, 0.0, 10.0)
    robot = get_profile("paper-robot").lidar
    assert (
        robot.range_min_m,
        robot.range_max_m,
        robot.rate_hz,
        robot.noise_sigma_m,
        robot.dropout_prob,
    ) == (0.15, 12.0, 5.5, 0.02, 0.01)


@pytest.mark.parametrize(
    ("name", "fov_deg", "beams", "range_min_m", "range_max_m", "rate_hz"),
    [
        ("hokuyo-ust-10lx", 270.0, 1081, 0.06, 10.0, 40.0),
        ("sick-lms111", 270.0, 541, 0.5, 20.0, 50.0),
        ("sick-lms200", 180.0, 361, 0.15, 80.0, 32.0),
    ],
)
def test_partial_view_presets_are_centred_ahead(
    name, fov_deg, beams, range_min_m, range_max_m, rate_hz
) -> None:
    lidar = load_lidar(name)
    assert lidar.num_beams == beams
    assert math.degrees(lidar.angle_min_rad) == pytest.approx(-fov_deg / 2)
    assert math.degrees(lidar.angle_max_rad) == pytest.approx(fov_deg / 2)
    assert (lidar.range_min_m, lidar.range_max_m, lidar.rate_hz) == (
        range_min_m,
        range_max_m,
        rate_hz,
    )
    assert name in lidar_names() and LIDAR_PRESETS[name].description


def test_items_are_plain_data_that_rebuild_the_lidar() -> None:
    for name in lidar_names():
        lidar = load_lidar(name)
        items = lidar_items(lidar)
        assert pickle.loads(pickle.dumps(items)) == items and hash(items)
        assert LidarParams(**dict(items)) == lidar


def test_a_file_with_units_in_its_keys(tmp_path) -> None:
    path = tmp_path / "lms.yaml"
    path.write_text(
        "fov_deg: 190\nnum_beams: 191\nrange_min_m: 0.05\nrange_max_m: 25\nrate_hz: 15\n"
        "noise_sigma_m: 0.01\ndropout_prob: 0.02\nmount_x_m: 0.2\nmount_yaw_deg: 90\n"
    )
    lidar = load_lidar(path)
    assert lidar.num_beams == 191 and math.degrees(lidar.angle_increment_rad) == pytest.approx(1.0)
    assert math.degrees(lidar.angle_min_rad) == pytest.approx(-95.0)
    assert (lidar.range_min_m, lidar.range_max_m, lidar.rate_hz) == (0.05, 25.0, 15.0)
    assert (lidar.noise_sigma_m, lidar.dropout_prob, lidar.mount_x_m) == (0.01, 0.02, 0.2)
    assert lidar.mount_yaw_rad == pytest.approx(math.pi / 2)
    full = tmp_path / "full.yaml"
    full.write_text("fov_deg: 360\nnum_beams: 720\n")
    assert math.degrees(load_lidar(full).angle_increment_rad) == pytest.approx(0.5)


def test_a_file_may_start_from_a_preset(tmp_path) -> None:
    path = tmp_path / "mounted.yaml"
    path.write_text("preset: hokuyo-ust-10lx\nmount_x_m: 0.12\nmount_yaw_deg: -2\n")
    lidar = load_lidar(path)
    base = load_lidar("hokuyo-ust-10lx")
    assert lidar.num_beams == base.num_beams and lidar.range_max_m == base.range_max_m
    assert lidar.mount_x_m == 0.12 and lidar.mount_yaw_rad == pytest.approx(math.radians(-2.0))
    layout = tmp_path / "narrow.yaml"
    layout.write_text("preset: sick-lms200\nfov_deg: 90\nresolution_deg: 1\n")
    narrow = load_lidar(layout)
    assert narrow.num_beams == 91 and narrow.range_max_m == 80.0


@pytest.mark.parametrize(
    ("text", "field"),
    [
        ("fov_deg: 180\nnum_beams: 181\ncolour: red\n", "colour"),
        ("fov_deg: 180\nresolution_deg: 1\nnum_beams: 181\n", "num_beams"),
        ("fov_deg: 180\n", "resolution_deg"),
        ("fov_deg: 180\nnum_beams: 1\n", "num_beams"),
        ("range_max_m: -1\n", "range_max_m"),
        ("rate_hz: 0\n", "rate_hz"),
        ("preset: velodyne\n", "preset"),
        ("- 1\n- 2\n", None),
    ],
)
def test_a_bad_file_names_the_file_and_the_field(tmp_path, text, field) -> None:
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    with pytest.raises(ConfigError) as err:
        load_lidar(path)
    assert err.value.source == str(path) and err.value.field == field


def test_an_unknown_name_lists_the_presets(tmp_path) -> None:
    with pytest.raises(ConfigError) as err:
        load_lidar("hokuyo")
    assert err.value.field == "lidar" and "hokuyo-ust-10lx" in err.value.message
    with pytest.raises(ConfigError):
        load_lidar(tmp_path / "none.yaml")


def test_with_lidar_keeps_the_profile_and_says_which_lidar() -> None:
    profile = with_lidar(get_profile("paper-robot"), load_lidar("sick-lms200"), "sick-lms200")
    assert profile.name == "paper-robot" and profile.lidar == load_lidar("sick-lms200")
    assert profile.description.endswith("; lidar sick-lms200")
    assert profile.scan_period_s == pytest.approx(1 / 32)
    assert profile.to_dict()["lidar"]["num_beams"] == 361
