"""The benchmark grid: order, plain data, and clear errors for bad settings."""

from __future__ import annotations

import math
import pickle

import pytest

from wallfollow.bench.grid import EpisodeSpec, build_grid, seed_list
from wallfollow.errors import ConfigError
from wallfollow.sim.pose import Pose


def test_grid_is_the_product_in_nesting_order() -> None:
    specs = build_grid(["w1", "w2"], ["dvw", "fsm"], ["paper-sim"], (0, 1, 2), duration_s=5)
    assert len(specs) == 12
    assert [s.index for s in specs] == list(range(12))
    assert [(s.world, s.controller, s.seed) for s in specs[:4]] == [
        ("w1", "dvw", 0),
        ("w1", "dvw", 1),
        ("w1", "dvw", 2),
        ("w1", "fsm", 0),
    ]
    assert specs[-1] == EpisodeSpec(11, "w2", "fsm", "paper-sim", 2, 5.0, None)
    assert all(isinstance(s.duration_s, float) for s in specs)


def test_specs_are_plain_picklable_data() -> None:
    (spec,) = build_grid(["some/dir/world.yaml"], ["dvw"], ["paper-robot"], [7], duration_s=2.5, range_noise_sigma_m=0)
    back = pickle.loads(pickle.dumps(spec))
    assert back == spec and back.range_noise_sigma_m == 0.0
    assert "some/dir/world.yaml / dvw / paper-robot / seed 7" == spec.label


def test_a_world_with_a_start_is_split_once_and_shown_as_written() -> None:
    specs = build_grid(["maps/lab.yaml@-1.5,2,90deg", "maps/lab.yaml@3,2,0.5rad", "w"], ["dvw"], ["paper-sim"], [0],
                       duration_s=1.0)  # fmt: skip
    first, second, plain = specs
    assert (first.world, first.start_text) == ("maps/lab.yaml", "-1.5,2,90deg")
    assert first.start == pytest.approx((-1.5, 2.0, math.pi / 2))
    assert isinstance(first.start, Pose) and second.start == Pose(3.0, 2.0, 0.5)
    assert first.world_label == "maps/lab.yaml@-1.5,2,90deg" and first.label.startswith("maps/lab.yaml@-1.5,2,90deg / ")
    assert (plain.world, plain.start, plain.start_text, plain.world_label) == ("w", None, None, "w")
    assert pickle.loads(pickle.dumps(first)) == first


@pytest.mark.parametrize("world", ["lab.yaml@1,2,90", "lab.yaml@1,2", "lab.yaml@1,x,0deg"])
def test_a_bad_start_after_a_world_names_worlds(world: str) -> None:
    with pytest.raises(ConfigError) as info:
        build_grid([world], ["dvw"], ["paper-sim"], [0], duration_s=1.0)
    assert info.value.field == "worlds"


def test_a_lidar_travels_as_plain_data_and_replaces_the_profiles(tmp_path) -> None:
    from wallfollow.bench.engine import bench_noise_sigma_m, resolve_spec
    from wallfollow.sim.lidar_presets import load_lidar

    path = tmp_path / "lidar.yaml"
    path.write_text("preset: sick-lms200\nmount_x_m: 0.1\n")
    specs = build_grid(["corridor"], ["dvw"], ["paper-sim", "paper-robot"], [0], duration_s=1.0, lidar=str(path))
    want = load_lidar(path)
    path.unlink()  # a worker needs no file: the spec carries the values
    for spec in specs:
        back = pickle.loads(pickle.dumps(spec))
        assert back == spec and back.lidar == str(path)
        profile = resolve_spec(back).profile
        assert profile.name == spec.profile and profile.lidar == want.__class__(
            **{**dict(spec.lidar_items), "noise_sigma_m": bench_noise_sigma_m(spec)})
        assert profile.lidar.mount_x_m == 0.1 and profile.lidar.num_beams == 361
    # a noiseless lidar gets the bench's noise, whatever the profile's own
    assert {bench_noise_sigma_m(s) for s in specs} == {0.01}
    with pytest.raises(ConfigError) as err:
        build_grid(["corridor"], ["dvw"], ["paper-sim"], [0], duration_s=1.0, lidar="velodyne")
    assert err.value.field == "lidar"


def test_seed_list() -> None:
    assert seed_list(3) == (0, 1, 2)
    assert seed_list(2, 10) == (10, 11)
    for bad in (0, -1, 1.5, True):
        with pytest.raises(ConfigError) as info:
            seed_list(bad)  # type: ignore[arg-type]
        assert info.value.field == "seeds"


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"worlds": []}, "worlds"),
        ({"worlds": ["a", "a"]}, "worlds"),
        ({"controllers": [""]}, "controllers"),
        ({"profiles": ["p", "p"]}, "profiles"),
        ({"seeds": []}, "seeds"),
        ({"seeds": [0, 0]}, "seeds"),
        ({"seeds": [-1]}, "seeds"),
        ({"duration_s": 0.0}, "duration_s"),
        ({"duration_s": float("nan")}, "duration_s"),
        ({"duration_s": "5"}, "duration_s"),
        ({"range_noise_sigma_m": -0.01}, "range_noise_sigma_m"),
        ({"range_noise_sigma_m": float("inf")}, "range_noise_sigma_m"),
    ],
)
def test_bad_settings_name_their_field(kwargs: dict, field: str) -> None:
    args = {"worlds": ["w"], "controllers": ["dvw"], "profiles": ["paper-sim"], "seeds": [0], "duration_s": 1.0}
    args.update(kwargs)
    duration = args.pop("duration_s")
    noise = args.pop("range_noise_sigma_m", None)
    with pytest.raises(ConfigError) as info:
        build_grid(**args, duration_s=duration, range_noise_sigma_m=noise)
    assert info.value.field == field
