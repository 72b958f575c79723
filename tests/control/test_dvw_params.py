"""DVWParams: the paper's defaults, validation, dict/YAML loading, packing."""

from __future__ import annotations

import math
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from wallfollow import ConfigError, DVWParams
from wallfollow.control import dvw_core as core


def test_defaults_are_the_papers() -> None:
    p = DVWParams()
    assert p.wall_beam_angles_rad == pytest.approx([math.radians(a) for a in (0, -4.5, -6, -9, -18, -45, -60, -90)])
    assert p.front_beam_angles_rad == pytest.approx([math.radians(a) for a in (-18, 0, 18)])
    assert (p.fit_range_m, p.front_clip_m, p.r_safe_m, p.d_effect_m) == (5.0, 5.0, 0.3, 5.0)
    assert (p.v_max_mps, p.d_wall_m, p.axle_m, p.side) == (1.0, 0.8, 0.3, "right")
    assert (p.kp_theta, p.kd_theta, p.kp_d, p.kd_d) == (0.3, 0.05, 0.2, 0.35)
    assert (p.hold_steps, p.search_v_mps, p.search_w_radps) == (5, 0.2, 0.5)


def test_left_mirrors_every_angle() -> None:
    right, left = DVWParams(), DVWParams(side="left")
    assert left.robot_wall_angles_rad == tuple(-a for a in right.robot_wall_angles_rad)
    assert left.robot_front_angles_rad == tuple(-a for a in right.robot_front_angles_rad)
    assert (right.side_sign, left.side_sign) == (-1.0, 1.0)


@pytest.mark.parametrize(
    ("changes", "field"),
    [
        ({"d_wall_m": 0.3}, "d_wall_m"),  # d_wall <= r_safe
        ({"d_wall_m": 0.2}, "d_wall_m"),
        ({"d_effect_m": 0.3}, "d_effect_m"),  # d_effect <= r_safe
        ({"front_clip_m": 0.25}, "front_clip_m"),
        ({"r_safe_m": 0.0}, "r_safe_m"),
        ({"kp_theta": -0.1}, "kp_theta"),
        ({"kd_theta": -0.1}, "kd_theta"),
        ({"kp_d": -1.0}, "kp_d"),
        ({"kd_d": -1e-9}, "kd_d"),
        ({"v_max_mps": -1.0}, "v_max_mps"),
        ({"v_max_mps": 0.0}, "v_max_mps"),
        ({"search_v_mps": -0.1}, "search_v_mps"),
        ({"search_w_radps": -0.5}, "search_w_radps"),
        ({"axle_m": 0.0}, "axle_m"),
        ({"fit_range_m": 0.0}, "fit_range_m"),
        ({"side": "middle"}, "side"),
        ({"side": None}, "side"),
        ({"hold_steps": -1}, "hold_steps"),
        ({"hold_steps": 2.5}, "hold_steps"),
        ({"hold_steps": True}, "hold_steps"),
        ({"kp_theta": "0.3"}, "kp_theta"),
        ({"kp_theta": True}, "kp_theta"),
        ({"v_max_mps": math.inf}, "v_max_mps"),
        ({"d_wall_m": math.nan}, "d_wall_m"),
        ({"wall_beam_angles_rad": (0.0,)}, "wall_beam_angles_rad"),
        ({"wall_beam_angles_rad": "0, -1"}, "wall_beam_angles_rad"),
        ({"wall_beam_angles_rad": (0.0, -4.0)}, "wall_beam_angles_rad[1]"),
        ({"wall_beam_angles_rad": (0.0, None)}, "wall_beam_angles_rad[1]"),
        ({"front_beam_angles_rad": ()}, "front_beam_angles_rad"),
        ({"front_beam_angles_rad": (0.0, math.pi / 2)}, "front_beam_angles_rad[1]"),
    ],
)
def test_nonsense_is_rejected_naming_the_field(changes: dict[str, object], field: str) -> None:
    with pytest.raises(ConfigError) as err:
        DVWParams(**changes)  # type: ignore[arg-type]
    assert err.value.field == field
    assert field.split("[")[0] in str(err.value)


def test_lists_become_tuples_and_ints_floats() -> None:
    p = DVWParams(wall_beam_angles_rad=[0, -1], v_max_mps=2)  # type: ignore[arg-type]
    assert p.wall_beam_angles_rad == (0.0, -1.0)
    assert isinstance(p.v_max_mps, float)
    assert hash(p) == hash(DVWParams(wall_beam_angles_rad=(0.0, -1.0), v_max_mps=2.0))


# ---------------------------------------------------------------------- from_dict
def test_from_dict_accepts_degrees() -> None:
    p = DVWParams.from_dict({"wall_beam_angles_deg": [0, -45, -90], "front_beam_angles_deg": [0], "side": "left"})
    assert p.wall_beam_angles_rad == pytest.approx((0.0, -math.pi / 4, -math.pi / 2))
    assert p.front_beam_angles_rad == (0.0,)
    assert p.side == "left"


def test_from_dict_unknown_key_lists_the_valid_ones() -> None:
    with pytest.raises(ConfigError) as err:
        DVWParams.from_dict({"kp_thetaa": 0.3}, source="params.yaml")
    assert err.value.source == "params.yaml"
    assert err.value.field == "kp_thetaa"
    assert "kp_theta" in err.value.message and "wall_beam_angles_deg" in err.value.message
    assert str(err.value).startswith("params.yaml: kp_thetaa: ")


def test_from_dict_rejects_both_degrees_and_radians() -> None:
    with pytest.raises(ConfigError) as err:
        DVWParams.from_dict({"front_beam_angles_deg": [0], "front_beam_angles_rad": [0.0]})
    assert err.value.field == "front_beam_angles_deg"


@pytest.mark.parametrize(
    ("mapping", "field"),
    [
        ({"wall_beam_angles_deg": [0, -200]}, "wall_beam_angles_deg[1]"),
        ({"wall_beam_angles_deg": [0, "x"]}, "wall_beam_angles_deg[1]"),
        ({"wall_beam_angles_deg": 5}, "wall_beam_angles_deg"),
        ({"front_beam_angles_deg": [90]}, "front_beam_angles_deg[0]"),
        ({"kd_d": [1]}, "kd_d"),
        ({"side": 1}, "side"),
        ({3: 1.0}, "3"),
    ],
)
def test_from_dict_names_the_key_the_user_wrote(mapping: dict[object, object], field: str) -> None:
    with pytest.raises(ConfigError) as err:
        DVWParams.from_dict(mapping, source="cfg.yaml")  # type: ignore[arg-type]
    assert err.value.field == field
    assert err.value.source == "cfg.yaml"


def test_from_dict_rejects_a_non_mapping() -> None:
    with pytest.raises(ConfigError) as err:
        DVWParams.from_dict([("kp_d", 1.0)], source="x.yaml")  # type: ignore[arg-type]
    assert err.value.source == "x.yaml"


def test_to_dict_round_trips() -> None:
    p = DVWParams(side="left", kp_d=0.25, hold_steps=3, wall_beam_angles_rad=(0.0, -0.5, -1.5))
    d = p.to_dict()
    assert d["wall_beam_angles_rad"] == [0.0, -0.5, -1.5]
    assert DVWParams.from_dict(d) == p
    assert set(d) == {name for name in DVWParams.valid_keys() if not name.endswith("_deg")}


params_strategy = st.builds(
    DVWParams,
    wall_beam_angles_rad=st.lists(st.floats(-math.pi, math.pi), min_size=2, max_size=10).map(tuple),
    front_beam_angles_rad=st.lists(st.floats(-1.5, 1.5), min_size=1, max_size=5).map(tuple),
    r_safe_m=st.floats(0.01, 0.5),
    d_wall_m=st.floats(0.6, 3.0),
    kp_theta=st.floats(0.0, 2.0),
    side=st.sampled_from(["right", "left"]),
    hold_steps=st.integers(0, 50),
)


@settings(max_examples=100)
@given(params_strategy)
def test_dict_round_trip_property(p: DVWParams) -> None:
    assert DVWParams.from_dict(p.to_dict()) == p


def test_replace_validates_and_accepts_degrees() -> None:
    p = DVWParams().replace(kp_d=0.5, front_beam_angles_deg=[-10, 10])
    assert p.kp_d == 0.5
    assert p.front_beam_angles_rad == pytest.approx((math.radians(-10), math.radians(10)))
    assert DVWParams().replace() == DVWParams()
    with pytest.raises(ConfigError) as err:
        DVWParams().replace(d_wall_m=0.1)
    assert err.value.field == "d_wall_m"
    with pytest.raises(ConfigError) as err:
        DVWParams().replace(speed=1.0)
    assert err.value.field == "speed"


# ---------------------------------------------------------------------- YAML
def test_from_yaml(tmp_path: Path) -> None:
    path = tmp_path / "dvw.yaml"
    path.write_text("side: left\nv_max_mps: 0.6\nwall_beam_angles_deg: [0, -4.5, -6, -9, -18, -45, -60, -90]\n")
    p = DVWParams.from_yaml(path)
    assert p == DVWParams(side="left", v_max_mps=0.6)


def test_yaml_round_trip(tmp_path: Path) -> None:
    import yaml

    p = DVWParams(side="left", kd_theta=0.07)
    path = tmp_path / "out.yaml"
    path.write_text(yaml.safe_dump(p.to_dict()))
    assert DVWParams.from_yaml(path) == p


def test_empty_yaml_gives_the_defaults(tmp_path: Path) -> None:
    path = tmp_path / "empty.yaml"
    path.write_text("# nothing set\n")
    assert DVWParams.from_yaml(path) == DVWParams()


@pytest.mark.parametrize(
    ("text", "field"),
    [
        ("kp_d: [1\n", None),  # invalid YAML
        ("- 1\n- 2\n", None),  # not a mapping
        ("speed: 3\n", "speed"),
        ("d_wall_m: 0.1\n", "d_wall_m"),
        ("kp_d: !!python/object:os.system {}\n", None),  # the safe loader refuses it
    ],
)
def test_bad_yaml_names_file_and_field(tmp_path: Path, text: str, field: str | None) -> None:
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    with pytest.raises(ConfigError) as err:
        DVWParams.from_yaml(path)
    assert err.value.source == str(path)
    assert err.value.field == field


def test_missing_yaml_file(tmp_path: Path) -> None:
    with pytest.raises(ConfigError) as err:
        DVWParams.from_yaml(tmp_path / "nope.yaml")
    assert err.value.source == str(tmp_path / "nope.yaml")


# ---------------------------------------------------------------------- packing
def test_to_vector_layout() -> None:
    p = DVWParams(side="left", kp_theta=0.31, hold_steps=7, search_w_radps=0.4)
    vec = p.to_vector()
    assert vec.shape == (core.P_SIZE,) and vec.dtype.name == "float64"
    assert vec[core.P_SIDE] == 1.0
    assert vec[core.P_KP_THETA] == 0.31
    assert vec[core.P_HOLD_STEPS] == 7.0
    assert vec[core.P_SEARCH_W] == 0.4
    assert vec[core.P_R_SAFE] == 0.3 and vec[core.P_D_EFFECT] == 5.0 and vec[core.P_AXLE] == 0.3
    assert DVWParams().to_vector()[core.P_SIDE] == -1.0
    assert len(core.PARAM_NAMES) == core.P_SIZE


def test_params_have_their_own_module_re_exported_where_users_import_them() -> None:
    import wallfollow
    from wallfollow.control import dvw, dvw_params

    assert wallfollow.DVWParams is dvw.DVWParams is dvw_params.DVWParams
    assert dvw.beam_tables is dvw_params.beam_tables and dvw.BeamTables is dvw_params.BeamTables


def test_the_two_dvw_controllers_do_not_import_each_other() -> None:
    import ast
    from pathlib import Path

    import wallfollow.control as control

    def imported(module: str) -> set[str]:
        tree = ast.parse((Path(control.__file__).parent / f"{module}.py").read_text(encoding="utf-8"))
        out: set[str] = set()
        for node in ast.walk(tree):
            if isinstance(node, ast.ImportFrom):
                out.add((node.module or "").rsplit(".", 1)[-1])
                out.update(a.name for a in node.names)
            elif isinstance(node, ast.Import):
                out.update(a.name.rsplit(".", 1)[-1] for a in node.names)
        return out

    assert "dvw_plus" not in imported("dvw") and "strategies" not in imported("dvw")
    assert "dvw" not in imported("dvw_plus")
    assert not {"dvw", "dvw_plus", "strategies"} & imported("dvw_params")
