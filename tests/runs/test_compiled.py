"""The compiled episode path gives the plain loop's trace, for the same inputs and seed."""

from __future__ import annotations

import inspect
import math

import numpy as np
import pytest

from wallfollow.control.dvw import DVWController, DVWParams
from wallfollow.errors import ConfigError
from wallfollow.runs import compiled
from wallfollow.sim.lidar import Lidar, LidarParams
from wallfollow.sim.robot import RobotParams
from wallfollow.sim.simulation import Simulation
from wallfollow.sim.trace import TRACE_COLUMNS, Trace
from wallfollow.sim.world import World
from wallfollow.sim.world_loader import load_world

PAPER_LIDAR = LidarParams(rate_hz=10.0)  # the paper's sensor, scanned every 0.1 s step
NOISY_LIDAR = LidarParams(noise_sigma_m=0.02, dropout_prob=0.02, rate_hz=5.5)
NOISY_ROBOT = RobotParams(wheel_speed_max_mps=0.8, wheel_accel_max_mps2=1.0, delay_s=0.2, slip_sigma=0.02)


def plain(world, robot, lidar, dvw, *, duration_s, seed, **kw) -> Trace:
    return Simulation(
        world,
        robot,
        Lidar(lidar),
        DVWController(dvw),
        dt_s=kw.pop("dt_s", 0.1),
        scan_period_s=kw.pop("scan_period_s", lidar.scan_period_s),
        rng=np.random.default_rng(seed),
        side=dvw.side,
        d_wall_m=dvw.d_wall_m,
        **kw,
    ).run(duration_s)


def assert_same(a: Trace, b: Trace, atol: float = 1e-9) -> None:
    assert len(a) == len(b)
    for name in TRACE_COLUMNS:
        x, y = getattr(a, name), getattr(b, name)
        assert x.dtype == y.dtype, name
        np.testing.assert_allclose(x, y, rtol=0, atol=atol, equal_nan=True, err_msg=name)
    assert a.mode_names == b.mode_names
    assert a.end_reason == b.end_reason
    assert (a.lap_time_s is None) == (b.lap_time_s is None)
    if a.lap_time_s is not None:
        assert a.lap_time_s == pytest.approx(b.lap_time_s, abs=atol)
    assert len(a.collisions) == len(b.collisions)
    for ca, cb in zip(a.collisions, b.collisions, strict=True):
        assert ca == pytest.approx(cb, abs=atol)
    assert tuple(a.final_pose) == pytest.approx(tuple(b.final_pose), abs=atol)
    assert (a.side, tuple(a.start), a.dt_s, a.d_wall_m) == (b.side, tuple(b.start), b.dt_s, b.d_wall_m)


def test_paper_sim_episode_matches_the_plain_loop():
    world = load_world("scene1")
    dvw = DVWParams(side=world.side or "right")
    args = (world, RobotParams(), PAPER_LIDAR, dvw)
    f = compiled.run_fast(*args, duration_s=30.0, seed=0)
    p = plain(*args, duration_s=30.0, seed=0)
    assert f.sim_path == "fast" and p.sim_path == "plain"
    assert len(f) == 300
    assert_same(f, p)


def test_noisy_delayed_episode_with_obstacles_matches_the_plain_loop():
    # Range noise, dropouts, slip (numba's Generator must draw numpy's numbers), a
    # 0.2 s delay, wheel limits, a 5.5 Hz lidar under a 10 Hz loop, circles in the world.
    world = load_world("scene2")
    dvw = DVWParams(v_max_mps=0.6, side=world.side or "right")
    args = (world, NOISY_ROBOT, NOISY_LIDAR, dvw)
    f = compiled.run_fast(*args, duration_s=30.0, seed=7)
    p = plain(*args, duration_s=30.0, seed=7)
    assert_same(f, p)
    assert np.unique(p.scan_stamp_s).size < len(p)  # scans were reused


def test_a_generator_argument_advances_exactly_as_in_the_plain_loop():
    world = load_world("scene1")
    dvw = DVWParams()
    rng_f = np.random.default_rng(4)
    rng_p = np.random.default_rng(4)
    compiled.run_fast(world, NOISY_ROBOT, NOISY_LIDAR, dvw, duration_s=5.0, seed=rng_f)
    Simulation(
        world, NOISY_ROBOT, Lidar(NOISY_LIDAR), DVWController(dvw), scan_period_s=NOISY_LIDAR.scan_period_s, rng=rng_p
    ).run(5.0)
    assert rng_f.bit_generator.state == rng_p.bit_generator.state


def test_collision_episode_matches_the_plain_loop():
    # A body wider than r_safe: DVW's speed law does not stop it before it touches.
    world = load_world("scene1")
    robot = RobotParams(body_radius_m=0.75)
    dvw = DVWParams()
    f = compiled.run_fast(world, robot, PAPER_LIDAR, dvw, duration_s=120.0, seed=0)
    p = plain(world, robot, PAPER_LIDAR, dvw, duration_s=120.0, seed=0)
    assert p.end_reason == "collision" and len(p.collisions) == 1
    assert_same(f, p)
    assert np.all(f.clearance_m >= 0.0)


def test_left_wall_and_no_stopping_match_the_plain_loop():
    world = load_world("scene1")
    robot = RobotParams(body_radius_m=0.75)
    dvw = DVWParams(side="left")
    start = (3.0, 11.2, 0.0)  # along the top-left wall, keeping it on the left
    kw = dict(duration_s=40.0, seed=1, start=start, stop_on_collision=False, stop_at_lap=False)
    f = compiled.run_fast(world, robot, PAPER_LIDAR, dvw, **kw)
    p = plain(world, robot, PAPER_LIDAR, dvw, **kw)
    # Pushed against the wall after its contacts, it makes too little path: both paths
    # end it as stuck at the same step, 30 s after its last half-metre.
    assert p.side == "left" and p.collisions and p.end_reason == "stuck" and 300 < len(p) < 400
    assert_same(f, p)


@pytest.mark.parametrize("stop_turn_w_radps", [0.0, 0.5])
def test_the_stop_turn_and_the_stuck_end_match_the_plain_loop(stop_turn_w_radps):
    # The corner of tests/control/test_dvw_stop_turn.py: without the stop turn the
    # robot stands still and both paths end it stuck at one step; with it, it leaves.
    world = World(np.array([[-20.0, 0.0, 0.0, 0.0], [0.0, 0.0, 0.0, 20.0]]), name="corner")
    dvw = DVWParams(stop_turn_w_radps=stop_turn_w_radps)
    kw = dict(duration_s=60.0, seed=0, start=(-0.27, 1.7, np.radians(-42.0)), stop_at_lap=False)
    f = compiled.run_fast(world, RobotParams(), PAPER_LIDAR, dvw, **kw)
    p = plain(world, RobotParams(), PAPER_LIDAR, dvw, **kw)
    assert p.end_reason == ("stuck" if stop_turn_w_radps == 0.0 else "duration")
    assert_same(f, p)


def test_the_stop_brake_matches_the_plain_loop():
    # A post in the path at speed, on a delayed drive with a wheel acceleration limit:
    # the stop brakes on the wheel difference its drive model predicts, then turns away.
    world = World(np.array([[-1.0, 0.0, 20.0, 0.0]]), circles=np.array([[4.0, 0.8, 0.08]]), name="post")
    drive = {"drive_delay_s": NOISY_ROBOT.delay_s, "wheel_speed_max_mps": NOISY_ROBOT.wheel_speed_max_mps,
             "wheel_accel_max_mps2": NOISY_ROBOT.wheel_accel_max_mps2}  # fmt: skip
    dvw = DVWParams(v_max_mps=0.6, body_stop_lead_s=0.58, **drive)
    kw = dict(duration_s=15.0, seed=3, start=(0.0, 0.8, 0.0), stop_at_lap=False)
    f = compiled.run_fast(world, NOISY_ROBOT, NOISY_LIDAR, dvw, **kw)
    p = plain(world, NOISY_ROBOT, NOISY_LIDAR, dvw, **kw)
    first = np.flatnonzero((p.v_cmd_mps[1:] == 0.0) & (p.v_cmd_mps[:-1] > 0.0)) + 1
    assert first.size and (p.w_cmd_radps[first] < dvw.stop_turn_w_radps - 1e-9).any()  # braking, not yet turning
    assert_same(f, p)


def test_a_turn_rate_limit_matches_the_plain_loop():
    world = load_world("scene1")
    dvw = DVWParams(w_max_radps=0.3, stop_turn_w_radps=0.3)
    f = compiled.run_fast(world, RobotParams(), PAPER_LIDAR, dvw, duration_s=40.0, seed=0)
    p = plain(world, RobotParams(), PAPER_LIDAR, dvw, duration_s=40.0, seed=0)
    assert np.abs(p.w_cmd_radps).max() == pytest.approx(0.3)  # the limit binds
    assert_same(f, p)


def test_run_fast_many_is_ordered_and_independent_of_jobs(monkeypatch):
    monkeypatch.setattr(compiled, "MIN_TASK_STEPS", 1)  # a task per episode: the pool runs
    world = load_world("scene1")
    eps = [
        compiled.FastEpisode(world, RobotParams(), NOISY_LIDAR, DVWParams(), duration_s=3.0, seed=s)
        for s in range(4)
    ]
    serial = compiled.run_fast_many(eps, jobs=1)
    pooled = compiled.run_fast_many(eps, jobs=2)
    assert len(serial) == len(pooled) == 4
    for a, b, ep in zip(serial, pooled, eps, strict=True):
        assert_same(a, b, atol=0.0)
        assert_same(a, ep.run(), atol=0.0)
    assert not np.array_equal(serial[0].x_m, serial[1].x_m)  # the seeds matter
    assert compiled.run_fast_many([], jobs=2) == []


def test_bad_arguments_name_the_field():
    world = load_world("scene1")
    args = (world, RobotParams(), PAPER_LIDAR, DVWParams(side="right"))
    with pytest.raises(ConfigError) as err:
        compiled.run_fast(*args, duration_s=1.0, seed=0, side="left")
    assert err.value.field == "side"
    for bad_seed in (-1, 1.5, True, "x"):
        with pytest.raises(ConfigError) as err:
            compiled.run_fast(*args, duration_s=1.0, seed=bad_seed)
        assert err.value.field == "seed"
    with pytest.raises(ConfigError) as err:
        compiled.run_fast(*args, duration_s=0.0, seed=0)
    assert err.value.field == "duration_s"
    with pytest.raises(ConfigError) as err:
        compiled.run_fast(*args, duration_s=1.0, seed=0, start=(0.05, 0.05, 0.0))
    assert err.value.field == "start"
    with pytest.raises(ConfigError) as err:
        compiled.run_fast_many([], jobs=0)
    assert err.value.field == "jobs"
    with pytest.raises(TypeError):
        compiled.run_fast(world, RobotParams(), PAPER_LIDAR, {"side": "right"}, duration_s=1.0, seed=0)


def test_the_cache_key_carries_a_fingerprint_of_the_sources_and_the_controller():
    episode = compiled.compiled_episode()
    fp = compiled._FINGERPRINTS["dvw"]
    assert isinstance(fp, int) and 0 <= fp < 2**63
    # numba hashes closure values into the cache index key.
    assert sorted(map(repr, (c.cell_contents for c in episode.py_func.__closure__))) == sorted([repr(fp), "'dvw'"])
    rebuilt = compiled._build(fp + 1, "fsm").py_func.__closure__
    assert {c.cell_contents for c in rebuilt} == {fp + 1, "fsm"}
    # Each controller's own sources are in its key, and only there.
    from wallfollow.control.baselines import common, fsm, fuzzy

    assert inspect.getfile(fuzzy) in compiled.source_files("fuzzy")
    assert inspect.getfile(common) in compiled.source_files("fsm")
    assert inspect.getfile(fuzzy) not in compiled.source_files("fsm")
    assert inspect.getfile(fsm) not in compiled.source_files("dvw")


def test_the_fingerprint_covers_every_source_file_of_the_episode(tmp_path, monkeypatch):
    from wallfollow.control import dvw_core
    from wallfollow.sim import geometry, lap, lidar, robot, stepper, trace

    files = set(compiled.source_files("dvw"))
    for mod in (geometry, robot, lap, stepper, trace, lidar, dvw_core, compiled):
        assert inspect.getfile(mod) in files, mod.__name__
    # Editing any of the files changes the fingerprint.
    paths = [tmp_path / "a.py", tmp_path / "b.py"]
    for p in paths:
        p.write_text("x = 1\n")
    monkeypatch.setattr(compiled, "SOURCE_FILES", tuple(str(p) for p in paths))
    before = compiled._fingerprint()
    paths[1].write_text("x = 2\n")
    assert compiled._fingerprint() != before


def test_an_open_world_without_walls_nearby_runs():
    world = World(segments=np.array([[-50.0, -50.0, 50.0, -50.0]]), start=(0.0, 0.0, 0.0))
    dvw = DVWParams()
    f = compiled.run_fast(world, RobotParams(), PAPER_LIDAR, dvw, duration_s=3.0, seed=0)
    p = plain(world, RobotParams(), PAPER_LIDAR, dvw, duration_s=3.0, seed=0)
    assert_same(f, p)
    assert set(f.mode_name) == {"no-wall"}
    assert f.true_wall_dist_m[0] == 50.0  # the far wall at y = -50 is on the right
    assert f.virtual_error_m[0] != f.virtual_error_m[0]  # NaN: no wall in the command


@pytest.mark.parametrize("name", ["scene1_paper_sim", "scene2_robot_limits"])
def test_fast_path_matches_the_golden_trajectory(name):
    from golden.make_trajectories import setup
    from sim.test_simulation import assert_matches_golden

    world, sc, dvw = setup(name)
    trace = compiled.run_fast(world, sc.robot, sc.lidar, dvw, duration_s=sc.duration_s, seed=sc.seed, dt_s=sc.dt_s)
    assert_matches_golden(trace, name)


BASELINES = ("two-beam-pd", "fuzzy", "switching", "fsm")


@pytest.mark.parametrize("name", BASELINES)
@pytest.mark.parametrize(
    ("world", "side", "start", "profile"),
    [("scene2", "right", None, "paper-robot"), ("scene1", "left", (3.0, 11.2, 0.0), "paper-sim")],
)
def test_a_compiled_baseline_episode_is_the_plain_loops(name, world, side, start, profile):
    # Both sides; paper-robot has range noise, dropouts, slip, a delay and a lidar slower
    # than the loop (the same-scan cache). The controller runs the same kernel on both
    # paths, so the traces are equal bit for bit (atol 0), wall columns and modes too.
    from wallfollow.runs.episode import run
    from wallfollow.runs.spec import resolve_episode

    ep = resolve_episode(world, name, profile, seed=5, duration_s=40.0, side=side, start=start, stop_on_collision=False)
    assert ep.compiles
    fast = run(ep, engine="fast")
    loop = run(ep, engine="loop")
    assert fast.trace.sim_path == "fast" and loop.trace.sim_path == "plain"
    assert_same(fast.trace, loop.trace, atol=0.0)
    assert np.all(np.isnan(fast.trace.wall_d_m)) and np.all(fast.trace.wall_n == 0)
    assert fast.metrics == loop.metrics


def test_faults_keep_a_baseline_on_the_loop():
    from wallfollow.runs.episode import run, uses_compiled_path
    from wallfollow.runs.spec import resolve_episode
    from wallfollow.sim.faults import BeamDropout

    ep = resolve_episode("scene1", "fsm", "paper-sim", duration_s=1.0, faults=[BeamDropout(0.1)])
    assert not ep.compiles and not uses_compiled_path(ep)
    with pytest.raises(ConfigError) as err:
        run(ep, engine="fast")
    assert err.value.field == "engine" and "fsm" in str(err.value)


def test_the_kept_beam_tables_are_a_fresh_lookups_own_copy():
    from wallfollow.control.dvw import beam_tables
    from wallfollow.scan import LaserScan

    lidar = LidarParams.from_fov(math.radians(270.0), math.radians(0.5))
    probe = LaserScan(
        angle_min_rad=lidar.angle_min_rad,
        angle_increment_rad=lidar.angle_increment_rad,
        ranges_m=np.zeros(lidar.num_beams),
        range_min_m=lidar.range_min_m,
        range_max_m=lidar.range_max_m,
    )
    for side in ("right", "left"):
        params = DVWParams(side=side)
        first = compiled._tables(params, lidar)
        for got, want in zip(first, beam_tables(params, probe), strict=True):
            np.testing.assert_array_equal(got, want)
        first[0][:] = -7  # a controller's copy: the next episode's tables are not changed
        again = compiled._tables(params, lidar)
        np.testing.assert_array_equal(again[0], beam_tables(params, probe)[0])
