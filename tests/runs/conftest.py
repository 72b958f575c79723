"""Fixtures for the runs tests: hand-built traces (straight-line motion along +x)."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
import pytest


def _col(value: Any, n: int) -> np.ndarray:
    a = np.asarray(value, dtype=np.float64)
    return np.full(n, float(a)) if a.ndim == 0 else a.astype(np.float64)


def make_trace(
    n: int,
    *,
    dt: float = 0.1,
    v: Any = 0.5,
    v_cmd: Any = None,
    w: Any = 0.0,
    virtual_error: Any = 0.0,
    true_wall_error: Any = 0.0,
    clearance: Any = 0.5,
    mode: Sequence[int] | None = None,
    mode_names: tuple[str, ...] = ("follow",),
    collisions: tuple[tuple[float, float, float], ...] = (),
    end_reason: str = "duration",
    lap_time_s: float | None = None,
    d_wall: float = 0.8,
) -> Any:
    """A ``Trace`` of ``n`` steps: the robot drives along +x at the given speeds."""
    from wallfollow.sim.pose import Pose
    from wallfollow.sim.trace import Trace

    t = np.arange(n) * dt
    speed = _col(v, n)
    s = np.concatenate(([0.0], np.cumsum(np.abs(speed) * dt)[:-1])) if n else np.zeros(0)
    err = _col(virtual_error, n)
    true_err = _col(true_wall_error, n)
    wall_d = err + d_wall
    has = np.isfinite(err)
    x_end = float(s[-1] + speed[-1] * dt) if n else 0.0
    return Trace(
        t_s=t,
        x_m=s.copy(),
        y_m=np.zeros(n),
        yaw_rad=np.zeros(n),
        v_cmd_mps=_col(speed if v_cmd is None else v_cmd, n),
        w_cmd_radps=_col(w, n),
        v_mps=speed,
        w_radps=_col(w, n),
        s_m=s,
        d_front_m=np.full(n, 5.0),
        wall_d_m=wall_d,
        wall_theta_rad=np.where(has, 0.0, np.nan),
        wall_a=np.where(has, 0.0, np.nan),
        wall_b_m=np.where(has, -wall_d, np.nan),
        wall_n=np.where(has, 8, 0).astype(np.int64),
        virtual_error_m=err,
        true_wall_dist_m=true_err + d_wall,
        true_wall_error_m=true_err,
        clearance_m=_col(clearance, n),
        mode=np.zeros(n, dtype=np.int64) if mode is None else np.asarray(mode, dtype=np.int64),
        mode_names=mode_names,
        scan_stamp_s=t.copy(),
        collisions=collisions,
        end_reason=end_reason,
        lap_time_s=lap_time_s,
        final_pose=Pose(x_end, 0.0, 0.0),
        dt_s=dt,
        side="right",
        start=Pose(0.0, 0.0, 0.0),
    )


@pytest.fixture
def trace_builder() -> Any:
    """``make_trace``: build a hand-made ``Trace`` of ``n`` steps."""
    return make_trace
