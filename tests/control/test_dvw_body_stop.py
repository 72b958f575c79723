"""The body stop of dvw_core: a return ahead of the axle within r_safe, in the path the
body sweeps, stops the robot.

The one-beam stop looks along the three front beams (0, +-18 degrees) only. In the
built-in warehouse map the paper's controller drove into a rack corner that came in
between them (paper-sim, bench noise, seed 0, contact at 62 s); every forward beam now
counts for the stop, and only a return within ``r_safe_m`` and within 0.25 m of the
heading line, which in the paper's worlds never happens (the golden trajectories and
the reproduction runs stay as they were)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from wallfollow import DVWController, DVWParams
from wallfollow.bench.engine import BENCH_RANGE_NOISE_SIGMA_M
from wallfollow.control import dvw_core as core
from wallfollow.control.dvw_params import beam_tables
from wallfollow.control.dvw_plus import DVWPlusController
from wallfollow.control.strategies import PAPER
from wallfollow.errors import ConfigError
from wallfollow.runs.episode import run
from wallfollow.runs.spec import resolve_episode
from wallfollow.scan import LaserScan

BENCHMARKS = Path(__file__).resolve().parents[2] / "benchmarks"


def _scan(extra: dict[float, float] | None = None) -> LaserScan:
    """A 360-beam 1-degree scan of a right wall 0.8 m away, open ahead, with ``extra``
    returns ``{angle_deg: range_m}``."""
    angles = np.radians(np.arange(-180.0, 180.0, 1.0))
    s = np.sin(angles)
    with np.errstate(divide="ignore"):
        ranges = np.where(s < -1e-9, 0.8 / -s, np.inf)
    ranges = np.minimum(ranges, np.inf)
    for deg, r in (extra or {}).items():
        ranges[int(round(deg)) + 180] = r
    return LaserScan(angle_min_rad=-math.pi, angle_increment_rad=math.radians(1.0), ranges_m=ranges,
                     range_min_m=0.05, range_max_m=5.0)  # fmt: skip


def test_body_blocked_reads_only_the_beams_after_start() -> None:
    ranges = [2.0, 0.25, 1.0, 0.31]
    cos = [1.0, 1.0, 1.0, 1.0]
    assert core.body_blocked(ranges, 0.05, 5.0, [0, 1, 2], cos, 1, 0.3, 0.0)
    assert not core.body_blocked(ranges, 0.05, 5.0, [0, 1, 2], cos, 2, 0.3, 0.0)
    assert not core.body_blocked(ranges, 0.05, 5.0, [0, 3, -1], cos, 1, 0.3, 0.0)  # 0.31 m, and off-view
    # REP 117: too close to measure stops; an error or a reading below range_min does not.
    assert core.body_blocked([-math.inf], 0.05, 5.0, [0], [1.0], 0, 0.3, 0.0)
    assert not core.body_blocked([math.nan, 0.01, math.inf], 0.05, 5.0, [0, 1, 2], cos, 0, 0.3, 0.0)
    # Only inside the corridor the body sweeps: 0.28 m at 60 deg lies 0.242 m off the
    # heading line (inside 0.25 m), at 70 deg 0.263 m (beside the body, passed).
    c60, c70 = math.cos(math.radians(60.0)), math.cos(math.radians(70.0))
    assert core.body_blocked([0.28], 0.05, 5.0, [0], [c60], 0, 0.3, 0.0)
    assert not core.body_blocked([0.28], 0.05, 5.0, [0], [c70], 0, 0.3, 0.0)


def test_beam_tables_list_the_front_beams_then_every_beam_ahead() -> None:
    p = DVWParams()
    t = beam_tables(p, _scan())
    n = p.n_front_beams
    assert n == 3 and list(np.degrees(np.arccos(t.front_cos[:n])).round(6)) == [18.0, 0.0, 18.0]
    ahead = t.front_idx[n:]
    m = len(t.front_idx)
    assert len(ahead) == 179 and np.all(t.front_cos[n:m] > 0.0)  # -89 .. 89 degrees
    # then the sines of the same beams, in the same order: -18, 0, 18, then -89 .. 89
    assert len(t.front_cos) == 2 * m
    assert np.degrees(np.arctan2(t.front_cos[m:], t.front_cos[:m]))[[0, 1, 2, 3, -1]].round(6).tolist() == [
        -18.0, 0.0, 18.0, -89.0, 89.0,
    ]  # fmt: skip
    assert DVWParams().to_vector()[core.P_N_FRONT] == 3.0


@pytest.mark.parametrize("angle_deg", [40.0, -60.0, 25.0])
def test_a_return_between_the_front_beams_within_r_safe_stops_and_turns(angle_deg: float) -> None:
    p = DVWParams()
    free = DVWController(p).compute_command(_scan({angle_deg: 0.35}))
    assert free.v_mps > 0.0 and free.mode == "follow"
    for ctrl in (DVWController(p), DVWPlusController(p, PAPER, dt_s=0.1)):
        cmd = ctrl.compute_command(_scan({angle_deg: 0.28}))
        assert cmd.v_mps == 0.0 and cmd.mode == "stop-turn"
        assert cmd.w_radps >= p.stop_turn_w_radps - 1e-12  # on the spot, away from the right wall


def test_a_return_behind_the_axle_does_not_stop() -> None:
    cmd = DVWController(DVWParams()).compute_command(_scan({120.0: 0.22, -100.0: 0.25}))
    assert cmd.v_mps > 0.0


def test_paper_dvw_passes_the_warehouse_rack_it_hit() -> None:
    episode = resolve_episode(
        "nav2_warehouse", "dvw", "paper-sim", seed=0, duration_s=90.0,
        range_noise_sigma_m=BENCH_RANGE_NOISE_SIGMA_M, range_noise_set_by="bench",
        stop_at_lap=False, stop_on_collision=False,
    )  # fmt: skip
    m = run(episode).metrics
    assert m["collisions"] == 0 and m["end_reason"] == "duration"
    assert m["min_clearance_m"] > 0.02


def test_the_lead_moves_the_stop_ahead_but_not_beside() -> None:
    c70 = math.cos(math.radians(70.0))
    assert not core.body_blocked([0.45], 0.05, 5.0, [0], [1.0], 0, 0.3, 0.1)
    assert core.body_blocked([0.45], 0.05, 5.0, [0], [1.0], 0, 0.3, 0.2)
    # the corridor keeps its width: 0.28 m at 70 deg lies beside the body at any lead
    assert not core.body_blocked([0.28], 0.05, 5.0, [0], [c70], 0, 0.3, 1.0)


def test_the_lead_grows_with_eq_8s_speed() -> None:
    # 0.5 m ahead at 25 deg: stops at lead 0.5 s while eq. (8) drives on (the front is
    # open), and never at lead 0; a robot slowed by a wall 0.6 m ahead is not stopped
    far = _scan({25.0: 0.5})
    assert DVWController(DVWParams()).compute_command(far).v_mps > 0.0
    lead = DVWParams(body_stop_lead_s=0.5)
    for ctrl in (DVWController(lead), DVWPlusController(lead, PAPER, dt_s=0.1)):
        assert ctrl.compute_command(far).mode == "stop-turn"
    near = _scan({25.0: 0.5, -18.0: 0.6, 0.0: 0.6, 18.0: 0.6})
    assert DVWController(lead).compute_command(near).v_mps > 0.0


@pytest.mark.parametrize("lead_s", [0.0, 0.6])
def test_the_python_pre_filter_gives_the_commands_of_the_full_loop(lead_s: float) -> None:
    # DVWController skips the body stop's loop when no beam ahead reads within reach;
    # the core run on the full tables must give the same command on every scan.
    rng = np.random.default_rng(7)
    p = DVWParams(body_stop_lead_s=lead_s)
    ctrl = DVWController(p)
    pvec, state = p.to_vector().tolist(), core.new_state()
    out = [0.0] * core.out_size(len(p.wall_beam_angles_rad))
    base = _scan()
    tables = beam_tables(p, base)
    for step in range(300):
        ranges = base.ranges_m.copy()
        k = rng.integers(0, 360, size=rng.integers(0, 6))
        ranges[k] = rng.choice([0.2, 0.3, 0.35, 0.5, 0.62, 0.7, 1.0, -math.inf, math.nan, 0.01], size=k.size)
        scan = LaserScan(angle_min_rad=-math.pi, angle_increment_rad=math.radians(1.0), ranges_m=ranges,
                         range_min_m=0.05, range_max_m=5.0)  # fmt: skip
        cmd = ctrl.compute_command(scan)
        core.dvw_step(ranges, 0.05, 5.0, *tables, pvec, state, out)
        assert (cmd.v_mps, cmd.w_radps, cmd.mode) == (out[core.O_V], out[core.O_W], core.MODE_NAMES[int(out[core.O_MODE])]), step


def test_paper_dvw_stops_in_time_on_the_paper_robot() -> None:
    # A held-out world where paper DVW touched a return that came in between the front
    # beams at speed (seed 0, contact at 297 s): the stop at r_safe fired, but the stale
    # scan, the delay and the braking carried the robot on. The profile's lead stops it
    # in time.
    world = BENCHMARKS / "heldout" / "narrow_loop.yaml"
    m = run(resolve_episode(world, "dvw", "paper-robot", seed=0, duration_s=300.0)).metrics
    assert m["collisions"] == 0 and m["end_reason"] == "duration"
    # the stop at r_safe alone, turning at once (the drive model alone also stops it in time here)
    alone = {"body_stop_lead_s": 0.0, "wheel_accel_max_mps2": None}
    assert run(resolve_episode(world, "dvw", "paper-robot", seed=0, duration_s=300.0, params=alone)).metrics["collisions"] > 0


@pytest.mark.parametrize("bad", [-0.1, 10.5, math.nan, math.inf, "0.5"])
def test_a_bad_lead_names_its_field(bad: object) -> None:
    with pytest.raises(ConfigError) as err:
        DVWParams(body_stop_lead_s=bad)  # type: ignore[arg-type]
    assert err.value.field == "body_stop_lead_s"
    assert DVWParams(body_stop_lead_s=0.5).to_vector()[core.P_BODY_LEAD] == 0.5
