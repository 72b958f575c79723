"""resolve_episode and run: building a run from names, the corridor against
hand-computed numbers, determinism, the fast path, and input errors."""

from __future__ import annotations

import math
import pickle

import pytest

from wallfollow.control.dvw import DVWParams
from wallfollow.errors import ConfigError
from wallfollow.runs.episode import run
from wallfollow.runs.spec import resolve_episode


def run_episode(world, controller_name, profile, *, engine="auto", on_step=None, keep_io=False, **kwargs):
    """The one resolver, then the one runner."""
    episode = resolve_episode(world, controller_name, profile, **kwargs)
    return run(episode, engine=engine, on_step=on_step, keep_io=keep_io)


def _corridor_speed_mps() -> float:
    # corridor: right wall y = 0, left wall y = 3, start (2, 0.8) heading +x, end wall
    # 28 m ahead. Front beams (eq. 3): -18 deg hits the right wall at 0.8 / sin 18;
    # 0 deg sees nothing within 5 m (clipped to 5); +18 deg would hit the left wall at
    # 2.2 / sin 18 = 7.1 m > 5 (clipped to 5).
    s18, c18 = math.sin(math.radians(18)), math.cos(math.radians(18))
    d_o = (0.8 / s18 * c18 + 5.0 + 5.0 * c18) / 3.0
    return (d_o - 0.3) / (5.0 - 0.3) * 1.0  # eq. 8, v_max 1 m/s


def test_corridor_matches_the_hand_computed_straight_run():
    # Wall points at -18, -45, -60, -90 deg all lie on y = -0.8 (0, -5, -6, -9 deg see
    # the wall beyond 5 m, so they are invalid): a = 0, b = -0.8, d = d_w, theta = 0,
    # dv = 0. The robot drives straight at v for 10 s (100 steps).
    v = _corridor_speed_mps()
    assert v == pytest.approx(0.8027, abs=1e-4)
    m = run_episode("corridor", "dvw", "paper-sim", seed=0, duration_s=10.0).metrics
    assert m["end_reason"] == "duration" and m["steps"] == 100
    assert m["collisions"] == 0 and m["lap_completed"] is False
    assert m["mean_speed_mps"] == pytest.approx(v, abs=1e-9)
    assert m["distance_travelled_m"] == pytest.approx(10.0 * v, abs=1e-8)
    assert m["duration_s"] == pytest.approx(10.0)
    assert m["mean_abs_virtual_error_m"] == pytest.approx(0.0, abs=1e-9)
    assert m["max_wall_error_m"] == pytest.approx(0.0, abs=1e-9)
    assert m["min_clearance_m"] == pytest.approx(0.8 - 0.2, abs=1e-9)  # body radius 0.2 m
    assert m["mode_fractions"] == {"follow": 1.0}


def test_metrics_name_what_was_run():
    m = run_episode("corridor", "dvw", "paper-robot", seed=3, duration_s=1.0).metrics
    assert (m["world"], m["controller"], m["profile"], m["seed"], m["side"]) == (
        "corridor", "dvw", "paper-robot", 3, "right")
    assert m["params"]["v_max_mps"] == 0.6 and m["params"]["kp_d"] == 0.2
    assert m["profile_settings"]["lidar"]["rate_hz"] == 5.5
    assert m["start"] == [2.0, 0.8, 0.0]
    assert m["world_source"] == "builtin:corridor"


def test_same_seed_same_run_and_noise_depends_on_the_seed():
    a = run_episode("scene1", "dvw", "paper-robot", seed=1, duration_s=4.0, engine="loop")
    b = run_episode("scene1", "dvw", "paper-robot", seed=1, duration_s=4.0, engine="loop")
    c = run_episode("scene1", "dvw", "paper-robot", seed=2, duration_s=4.0, engine="loop")
    assert a.metrics == b.metrics
    assert (a.trace.x_m == b.trace.x_m).all()
    assert a.metrics["mean_abs_virtual_error_m"] != c.metrics["mean_abs_virtual_error_m"]


def test_fast_and_loop_engines_agree():
    loop = run_episode("scene1", "dvw", "paper-robot", seed=5, duration_s=6.0, engine="loop")
    fast = run_episode("scene1", "dvw", "paper-robot", seed=5, duration_s=6.0, engine="fast")
    assert loop.trace.sim_path == "plain" and fast.trace.sim_path == "fast"
    for key in ("mean_speed_mps", "mean_abs_virtual_error_m", "distance_travelled_m", "min_clearance_m"):
        assert fast.metrics[key] == pytest.approx(loop.metrics[key], abs=1e-9)


def test_keep_io_keeps_each_distinct_scan_once():
    r = run_episode("corridor", "dvw", "paper-robot", seed=0, duration_s=2.0, keep_io=True)
    stamps = [s.stamp_s for s in r.scans]
    assert stamps == sorted(set(r.trace.scan_stamp_s.tolist()))
    assert stamps[1] == pytest.approx(1 / 5.5)  # 5.5 Hz under a 10 Hz loop: reused scans
    assert len(r.scans) < r.trace.num_steps


def test_on_step_sees_every_step():
    seen: list[int] = []
    r = run_episode("corridor", "dvw", "paper-sim", seed=0, duration_s=1.0, on_step=seen.append)
    assert seen == list(range(r.trace.num_steps))


def test_params_mapping_goes_on_top_of_the_profile():
    r = run_episode("corridor", "dvw", "paper-robot", seed=0, duration_s=3.0, params={"v_max_mps": 0.3})
    assert r.metrics["params"]["v_max_mps"] == 0.3
    assert r.metrics["max_speed_mps"] <= 0.3 + 1e-12


def test_side_comes_from_params_then_world():
    assert run_episode("corridor", "dvw", "paper-sim", seed=0, duration_s=0.5).metrics["side"] == "right"
    r = run_episode("corridor", "dvw", "paper-sim", seed=0, duration_s=0.5, params={"side": "left"})
    assert r.metrics["side"] == "left" and r.metrics["params"]["side"] == "left"
    with pytest.raises(ConfigError) as err:
        run_episode("corridor", "dvw", "paper-sim", seed=0, duration_s=0.5, side="left",
                    params=DVWParams(side="right"))
    assert err.value.field == "side"


def test_dvw_plus_reads_params_and_runs_the_loop():
    r = run_episode("corridor", "dvw-plus", "paper-robot", seed=0, duration_s=1.0, params={"kp_d": 0.25})
    assert r.trace.sim_path == "plain"
    assert r.metrics["params"]["kp_d"] == 0.25 and r.metrics["params"]["v_max_mps"] == 0.6


def test_baselines_run_and_refuse_dvw_params():
    r = run_episode("corridor", "fsm", "paper-sim", seed=0, duration_s=1.0)
    assert r.metrics["controller"] == "fsm" and r.trace.sim_path == "fast"
    with pytest.raises(ConfigError) as err:
        run_episode("corridor", "fsm", "paper-sim", seed=0, duration_s=1.0, params={"kp_d": 1.0})
    assert err.value.field == "params"
    with pytest.raises(ConfigError) as err:
        run_episode("corridor", "fsm", "paper-sim", seed=0, duration_s=1.0, keep_io=True, engine="fast")
    assert err.value.field == "engine"


@pytest.mark.parametrize(
    "kwargs,field",
    [
        ({"seed": -1}, "seed"),
        ({"duration_s": 0.0}, "duration_s"),
        ({"start": (0.05, 0.8, 0.0)}, "start"),  # inside the wall's body clearance
        ({"controller_name": "pid"}, "controller"),
        ({"profile": "paper"}, "profile"),
        ({"engine": "gpu"}, "engine"),
    ],
)
def test_bad_inputs_name_the_field(kwargs, field):
    args = {"world": "corridor", "controller_name": "dvw", "profile": "paper-sim", "seed": 0, "duration_s": 1.0}
    args.update(kwargs)
    with pytest.raises(ConfigError) as err:
        run_episode(**args)
    assert err.value.field == field


def test_result_pickles():
    r = run_episode("corridor", "dvw", "paper-sim", seed=0, duration_s=0.5, keep_io=True)
    back = pickle.loads(pickle.dumps(r))
    assert back.metrics == r.metrics and len(back.scans) == len(r.scans)


def test_an_episode_is_checked_once_and_frozen():
    ep = resolve_episode("corridor", "dvw", "paper-sim", seed=2, duration_s=3.0)
    assert (ep.side, ep.controller, ep.seed, ep.duration_s, ep.d_wall_m) == ("right", "dvw", 2, 3.0, 0.8)
    assert ep.compiles and ep.strategies is None and ep.faults == ()
    with pytest.raises(AttributeError):
        ep.seed = 3  # type: ignore[misc]
    assert not resolve_episode("corridor", "dvw-plus", "paper-sim").compiles
    assert resolve_episode("corridor", None, "paper-sim").controller is None


def test_range_noise_replaces_the_profiles_own():
    ep = resolve_episode("corridor", "dvw", "paper-robot", range_noise_sigma_m=0.05)
    assert ep.profile.lidar.noise_sigma_m == 0.05 and ep.profile.name == "paper-robot"
    assert resolve_episode("corridor", "dvw", "paper-robot").profile.lidar.noise_sigma_m == 0.02
    with pytest.raises(ConfigError) as err:
        resolve_episode("corridor", "dvw", "paper-robot", range_noise_sigma_m=-0.1)
    assert err.value.field == "range_noise_sigma_m"


def test_strategies_reach_dvw_plus_only():
    from wallfollow.control.strategies import DVW_PLUS, PAPER

    assert resolve_episode("corridor", "dvw-plus", "paper-sim").strategies == DVW_PLUS
    ep = resolve_episode("corridor", "dvw-plus", "paper-sim", strategies=PAPER.to_dict())
    assert ep.strategies == PAPER
    with pytest.raises(ConfigError) as err:
        resolve_episode("corridor", "dvw", "paper-sim", strategies=DVW_PLUS)
    assert err.value.field == "strategies"
    with pytest.raises(ConfigError) as err:
        resolve_episode("corridor", None, "paper-sim", params={"kp_d": 1.0})
    assert err.value.field == "controller"


def test_a_params_file_holds_dvw_plus_strategies(tmp_path):
    from wallfollow.control.strategies import DVW_PLUS

    path = tmp_path / "best.yaml"
    path.write_text("fit_range_m: 1.8\nstrategies:\n  steer: {kind: fixed, k_d_per_m2: 2.5}\n", encoding="utf-8")
    ep = resolve_episode("corridor", "dvw-plus", "paper-sim", params=path)
    assert ep.dvw_params.fit_range_m == 1.8
    assert ep.strategies.steer.k_d_per_m2 == 2.5
    # The points the file does not name stay dvw-plus's, not the paper's.
    assert ep.strategies.measure == DVW_PLUS.measure and ep.strategies.speed == DVW_PLUS.speed
    path.write_text("strategies:\n  steer: {kind: fixed, k_d_per_m2: -1}\n", encoding="utf-8")
    with pytest.raises(ConfigError) as err:
        resolve_episode("corridor", "dvw-plus", "paper-sim", params=path)
    assert (err.value.source, err.value.field) == (str(path), "strategies.steer.k_d_per_m2")
    with pytest.raises(ConfigError) as err:
        resolve_episode("corridor", "dvw", "paper-sim", params=path)
    assert (err.value.source, err.value.field) == (str(path), "strategies")
    with pytest.raises(ConfigError) as err:
        resolve_episode("corridor", "dvw-plus", "paper-sim", params=path, strategies=DVW_PLUS)
    assert err.value.field == "strategies"
    path.write_text("strategies: 3\n", encoding="utf-8")
    with pytest.raises(ConfigError) as err:
        resolve_episode("corridor", "dvw-plus", "paper-sim", params=path)
    assert (err.value.source, err.value.field) == (str(path), "strategies")


def test_the_runner_refuses_an_episode_without_a_controller():
    with pytest.raises(ConfigError) as err:
        run(resolve_episode("corridor", None, "paper-sim", duration_s=1.0))
    assert err.value.field == "controller"
