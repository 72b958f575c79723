"""The dvw-plus probe and distance gain in a small room, on an ideal and on a late drive.

In a 6 m x 4.5 m room with a cabinet 0.5 m off one wall and a round tank 0.5 m off
another, no wall is long enough for a loop whose error settles over about 4 m of path
(a gain of 2 per m^2), and a probe 0.8 m ahead at 1 m/s turns early toward the tank
(it sees the rim turned by ``atan(L / R)`` on top of its distance) and cuts it: with
the 0.6 s probe and the gain of 2 on every drive, paper-sim holds 0.139 m here. The
ideal drive takes a short probe and a stiff gain; the paper-robot drive, 0.2 s late,
the 0.6 s probe and the soft gain, since the stiff one weaves there.
"""

from __future__ import annotations

import numpy as np

from wallfollow.control.strategies import DVW_PLUS, FixedGainPD, NearestSurface
from wallfollow.runs.episode import run
from wallfollow.runs.spec import resolve_episode
from wallfollow.sim import World

#: The preset with the 0.6 s probe and the gain of 2 on every drive, whatever its delay.
_SLOW_EVERYWHERE = DVW_PLUS.replace(measure=NearestSurface(), steer=FixedGainPD())
#: The preset with the gain of 4 on every drive, whatever its delay.
_STIFF_EVERYWHERE = DVW_PLUS.replace(steer=FixedGainPD(k_d_per_m2=4.0))


def _room() -> World:
    outer = [(0, 0), (6, 0), (6, 4.5), (0, 4.5), (0, 0)]
    cabinet = [(2.0, 0.5), (3.2, 0.5), (3.2, 1.3), (2.0, 1.3), (2.0, 0.5)]
    rows = []
    for poly in (outer, cabinet):
        rows += [(*a, *b) for a, b in zip(poly[:-1], poly[1:], strict=True)]
    tank = np.array([[5.0, 2.6, 0.5]])
    return World(np.array(rows, dtype=np.float64), circles=tank, name="small_room")


def _lap(profile: str, strategies: object) -> dict:
    episode = resolve_episode(
        _room(), "dvw-plus", profile, start=(1.0, 0.8, 0.0), side="right", duration_s=60.0,
        strategies=strategies, range_noise_sigma_m=0.0,
    )  # fmt: skip
    return run(episode).metrics


def test_the_ideal_drive_holds_a_small_room_with_the_short_probe_and_stiff_gain() -> None:
    m = _lap("paper-sim", DVW_PLUS)
    assert m["lap_completed"] and m["collisions"] == 0
    assert m["mean_abs_wall_error_m"] < 0.1  # 0.082 m
    assert _lap("paper-sim", _SLOW_EVERYWHERE)["mean_abs_wall_error_m"] > 0.12  # 0.139 m


def test_the_late_drive_takes_the_soft_gain() -> None:
    m = _lap("paper-robot", DVW_PLUS)
    assert m["lap_completed"] and m["collisions"] == 0
    assert m["mean_abs_wall_error_m"] < 0.08  # 0.072 m
    stiff = _lap("paper-robot", _STIFF_EVERYWHERE)["mean_abs_wall_error_m"]
    assert stiff > m["mean_abs_wall_error_m"] + 0.01  # 0.087 m: it weaves
