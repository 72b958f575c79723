"""Fault objects: each one's effect on a scan or a twist, validation, determinism, and
the simulation hooks (level 0 = no fault bit for bit, faults never shift the episode's
own random stream)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from wallfollow import LaserScan
from wallfollow.control.dvw import DVWController, DVWParams
from wallfollow.errors import ConfigError
from wallfollow.sim.faults import (
    FAULT_KINDS,
    ActuationDelay,
    BeamDropout,
    BlindSector,
    FaultInjector,
    RangeNoise,
    ScanLatency,
    SpuriousReturns,
    StaleScans,
    WheelSlip,
    fault_from_level,
    fault_names,
)
from wallfollow.sim.lidar import Lidar, LidarParams
from wallfollow.sim.robot import RobotParams
from wallfollow.sim.simulation import Simulation
from wallfollow.sim.trace import TRACE_COLUMNS
from wallfollow.sim.world_loader import load_world

N = 360


def _scan(ranges: np.ndarray | None = None, stamp_s: float | None = 0.0) -> LaserScan:
    if ranges is None:
        ranges = np.full(N, 2.0)
    return LaserScan(-math.pi, math.radians(1.0), ranges, range_min_m=0.15, range_max_m=5.0, stamp_s=stamp_s)


def _inj(*faults, seed: int = 0, dt_s: float = 0.1) -> FaultInjector:
    return FaultInjector(faults, np.random.default_rng(seed), dt_s=dt_s, axle_m=0.3)


def test_cli_names_are_the_issues() -> None:
    assert fault_names() == ("noise", "dropout", "blind-sector", "spurious", "stale", "latency", "delay", "slip")
    for kind in FAULT_KINDS.values():
        assert kind.unit and kind.description
        assert kind.default_levels[0] == 0.0 and list(kind.default_levels) == sorted(kind.default_levels)


def test_noise_changes_measurements_only_and_stays_in_range() -> None:
    ranges = np.full(N, 2.0)
    ranges[:10] = np.inf
    ranges[10:20] = np.nan
    ranges[20:30] = -np.inf
    ranges[30:40] = 0.16  # near range_min: clipped, never "too close"
    out = _inj(RangeNoise(0.5)).on_scan(_scan(ranges)).ranges_m
    assert np.isposinf(out[:10]).all() and np.isnan(out[10:20]).all() and np.isneginf(out[20:30]).all()
    meas = out[30:]
    assert ((meas >= 0.15) & (meas <= 5.0)).all()
    assert np.std(out[40:] - 2.0) == pytest.approx(0.5, rel=0.15)


def test_dropout_rate_and_no_return_value() -> None:
    out = _inj(BeamDropout(0.3), seed=4).on_scan(_scan()).ranges_m
    dropped = np.isposinf(out)
    assert (out[~dropped] == 2.0).all()
    assert dropped.mean() == pytest.approx(0.3, abs=0.08)
    assert np.isposinf(_inj(BeamDropout(1.0)).on_scan(_scan()).ranges_m).all()


def test_blind_sector_covers_exactly_its_width_on_the_wall_side() -> None:
    right = BlindSector(math.radians(30.0), side="right")
    out = _inj(right).on_scan(_scan()).ranges_m
    angles = np.degrees(-math.pi + math.radians(1.0) * np.arange(N))
    blind = np.isposinf(out)
    assert set(np.round(angles[blind]).astype(int)) == set(range(-60, -29))
    left = _inj(BlindSector(math.radians(30.0), side="left")).on_scan(_scan()).ranges_m
    assert set(np.round(angles[np.isposinf(left)]).astype(int)) == set(range(30, 61))
    assert not np.isinf(_inj(BlindSector(0.0)).on_scan(_scan()).ranges_m).any()


def test_spurious_returns_are_short_and_in_front_of_the_surface() -> None:
    ranges = np.full(N, 0.5)
    ranges[180:] = np.inf  # no return: spurious echoes within max_range_m
    out = _inj(SpuriousReturns(0.5, max_range_m=1.0), seed=2).on_scan(_scan(ranges)).ranges_m
    near = out[:180]
    changed = near != 0.5
    assert 40 < changed.sum() < 140
    assert ((near[changed] >= 0.15) & (near[changed] <= 0.5)).all()
    far = out[180:]
    hit = np.isfinite(far)
    assert 40 < hit.sum() < 140 and ((far[hit] >= 0.15) & (far[hit] <= 1.0)).all()


def test_stale_freezes_the_scan_object_during_stalls() -> None:
    inj = _inj(StaleScans(duration_s=1.0, interval_s=5.0, first_s=2.0))
    scans = [_scan(stamp_s=0.1 * k) for k in range(80)]
    got = [inj.on_step(s, 0.1 * k) for k, s in enumerate(scans)]
    for k, g in enumerate(got):
        t = 0.1 * k
        in_stall = (2.0 <= t < 3.0 - 1e-9) or (7.0 <= t < 8.0 - 1e-9)
        if in_stall:
            onset = 20 if t < 5 else 70
            assert g is scans[onset - 1], k
        else:
            assert g is scans[k], k


def test_stale_forever_and_random_phase() -> None:
    inj = _inj(StaleScans(duration_s=math.inf, interval_s=math.inf, first_s=1.0))
    scans = [_scan(stamp_s=0.1 * k) for k in range(50)]
    got = [inj.on_step(s, 0.1 * k) for k, s in enumerate(scans)]
    assert all(g is scans[9] for g in got[10:])
    a = _inj(StaleScans(1.0), seed=1)
    b = _inj(StaleScans(1.0), seed=1)
    sa = [a.on_step(s, 0.1 * k) for k, s in enumerate(scans)]
    sb = [b.on_step(s, 0.1 * k) for k, s in enumerate(scans)]
    assert [x.stamp_s for x in sa] == [x.stamp_s for x in sb]
    long = [_scan(stamp_s=0.1 * k) for k in range(1000)]
    c = _inj(StaleScans(1.0), seed=1)
    stale = sum(c.on_step(s, 0.1 * k) is not s for k, s in enumerate(long))
    assert 90 <= stale <= 100  # a 1 s stall every 10 s; the tenth may run past 100 s


def test_latency_hands_on_the_newest_scan_that_is_due() -> None:
    inj = _inj(ScanLatency(0.3))
    scans = [_scan(stamp_s=0.1 * k) for k in range(20)]
    got = [inj.on_step(s, 0.1 * k) for k, s in enumerate(scans)]
    assert all(g is scans[0] for g in got[:4])  # the first scan before it is due
    for k in range(3, 20):
        assert got[k] is scans[k - 3]


def test_delay_shifts_commands_by_whole_steps() -> None:
    inj = _inj(ActuationDelay(0.25))  # 2.5 steps -> 3 (halves up, like the robot's)
    out = [inj.on_command(float(k), -float(k)) for k in range(1, 8)]
    assert out[:3] == [(0.0, 0.0)] * 3
    assert out[3:] == [(1.0, -1.0), (2.0, -2.0), (3.0, -3.0), (4.0, -4.0)]


def test_slip_only_loses_speed() -> None:
    inj = _inj(WheelSlip(0.3), seed=3)
    for _ in range(200):
        v, w = inj.on_drive(0.5, 1.0)
        vl, vr = v - 0.15 * w, v + 0.15 * w
        assert 0.0 <= vl <= 0.5 - 0.15 + 1e-12 and 0.0 <= vr <= 0.5 + 0.15 + 1e-12


@pytest.mark.parametrize(
    ("make", "field"),
    [
        (lambda: RangeNoise(-0.1), "sigma_m"),
        (lambda: RangeNoise(math.nan), "sigma_m"),
        (lambda: BeamDropout(1.5), "prob"),
        (lambda: BlindSector(7.0), "width_rad"),
        (lambda: BlindSector(0.5, side="up"), "side"),
        (lambda: SpuriousReturns(0.1, max_range_m=0.0), "max_range_m"),
        (lambda: StaleScans(-1.0), "duration_s"),
        (lambda: StaleScans(1.0, interval_s=0.0), "interval_s"),
        (lambda: ScanLatency("0.2"), "latency_s"),
        (lambda: ActuationDelay(math.inf), "delay_s"),
        (lambda: WheelSlip(True), "sigma"),
    ],
)
def test_bad_levels_name_the_field(make, field) -> None:
    with pytest.raises(ConfigError) as err:
        make()
    assert err.value.field == field


def test_fault_from_level_errors() -> None:
    with pytest.raises(ConfigError) as err:
        fault_from_level("rain", 0.1)
    assert err.value.field == "fault" and "noise" in str(err.value)
    with pytest.raises(ConfigError) as err:
        fault_from_level("dropout", 2.0)
    assert err.value.field == "levels" and "prob" in str(err.value)
    assert fault_from_level("blind-sector", 30.0, side="left") == BlindSector(math.radians(30.0), side="left")
    with pytest.raises(ConfigError) as err:
        Simulation(load_world("scene1"), RobotParams(), Lidar(), DVWController(), rng=np.random.default_rng(0), faults=[1])
    assert err.value.field == "faults[0]"


def _sim(faults=(), seed: int = 0, world: str = "scene2") -> Simulation:
    lidar = LidarParams(noise_sigma_m=0.01, dropout_prob=0.01, rate_hz=5.5)
    robot = RobotParams(delay_s=0.2, wheel_speed_max_mps=0.8, wheel_accel_max_mps2=1.0, slip_sigma=0.01)
    return Simulation(
        load_world(world), robot, Lidar(lidar), DVWController(DVWParams(v_max_mps=0.6)),
        scan_period_s=1 / 5.5, rng=np.random.default_rng(seed), faults=faults,
    )  # fmt: skip


def _same(a, b) -> bool:
    return all(np.array_equal(getattr(a, c), getattr(b, c), equal_nan=True) for c in TRACE_COLUMNS)


def test_level_zero_faults_leave_the_trace_bit_for_bit() -> None:
    plain = _sim().run(20.0)
    zero = _sim([fault_from_level(name, 0.0) for name in fault_names()]).run(20.0)
    assert _same(plain, zero)


def test_faulted_runs_are_deterministic_and_differ_from_clean() -> None:
    faults = [RangeNoise(0.05), BeamDropout(0.2), StaleScans(0.5), ScanLatency(0.2), WheelSlip(0.1)]
    a = _sim(faults, seed=5).run(15.0)
    b = _sim(faults, seed=5).run(15.0)
    assert _same(a, b)
    assert not _same(a, _sim(seed=5).run(15.0))


def test_latency_shows_in_the_scan_stamps() -> None:
    tr = _sim([ScanLatency(0.5)]).run(10.0)
    age = tr.t_s - tr.scan_stamp_s
    assert age[10:].min() >= 0.5 - 1e-9 and age[10:].max() <= 0.5 + 1 / 5.5 + 0.1 + 1e-9


def test_a_faults_draws_do_not_depend_on_the_other_faults_parameters() -> None:
    scans = [_scan(stamp_s=0.1 * k) for k in range(5)]
    a = _inj(RangeNoise(0.1), BeamDropout(0.0), seed=9)
    b = _inj(RangeNoise(0.1), BeamDropout(0.5), seed=9)
    for s in scans:
        ra, rb = a.on_scan(s).ranges_m, b.on_scan(s).ranges_m
        kept = np.isfinite(rb)
        assert 0 < kept.sum() < N
        np.testing.assert_array_equal(ra[kept], rb[kept])


@pytest.mark.parametrize("period_s", [0.3, 1.7, 2.5])
def test_zero_latency_and_stall_are_identity_for_slow_lidars(period_s) -> None:
    def run(faults):
        return Simulation(
            load_world("corridor"), RobotParams(), Lidar(LidarParams(noise_sigma_m=0.01)), DVWController(),
            scan_period_s=period_s, rng=np.random.default_rng(2), faults=faults,
        ).run(12.0)  # fmt: skip

    assert _same(run(()), run([ScanLatency(0.0), StaleScans(0.0)]))
