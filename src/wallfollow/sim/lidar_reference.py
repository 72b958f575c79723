"""The plain numpy lidar the compiled kernels of ``wallfollow.sim.lidar`` are checked against.

``cast_ranges_reference`` casts every beam against every segment and circle in the world
frame, with no culling and no angular windows, so it shares none of the kernel's speed
tricks and only its tolerances (``EPS_T_M``, ``EPS_TANGENT``, ``MIN_LENGTH_M``).
``finish_ranges_reference`` turns true ranges into reported ones with numpy's vectorised
draws, in the same order as the compiled ``finish_ranges_noisy``. The tests compare the
two paths beam for beam and the lidar benchmark times them; the simulator never calls
this module.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from .lidar import EPS_T_M, EPS_TANGENT, MIN_LENGTH_M, LidarParams

__all__ = ["cast_ranges_reference", "finish_ranges_reference"]


def cast_ranges_reference(
    segments: npt.ArrayLike,
    circles: npt.ArrayLike | None,
    ox_m: float,
    oy_m: float,
    yaw_rad: float,
    angle_min_rad: float,
    angle_increment_rad: float,
    num_beams: int,
    range_max_m: float,
) -> npt.NDArray[np.float64]:
    """The plain numpy caster: every beam against every segment and circle, in the world
    frame, no culling. Same semantics as ``cast_ranges_dirs`` (including the
    tolerances of the measure-zero cases); returns the ``(num_beams,)`` true ranges,
    ``inf`` where nothing is hit within ``range_max_m``."""
    seg = np.asarray(segments, dtype=np.float64).reshape(-1, 4)
    circ = np.asarray(() if circles is None else circles, dtype=np.float64).reshape(-1, 3)
    angles = yaw_rad + angle_min_rad + angle_increment_rad * np.arange(num_beams)
    dx = np.cos(angles)[None, :]  # (1, n)
    dy = np.sin(angles)[None, :]
    best = np.full(num_beams, np.inf)
    with np.errstate(divide="ignore", invalid="ignore"):
        if seg.shape[0]:
            x0 = (seg[:, 0] - ox_m)[:, None]  # (M, 1), world frame about the origin
            y0 = (seg[:, 1] - oy_m)[:, None]
            x1 = (seg[:, 2] - ox_m)[:, None]
            y1 = (seg[:, 3] - oy_m)[:, None]
            s0 = dx * y0 - dy * x0  # (M, n) signed distances of the ends from each beam
            s1 = dx * y1 - dy * x1
            t0 = dx * x0 + dy * y0  # and their positions along it
            t1 = dx * x1 + dy * y1
            w = np.clip(s0 / (s0 - s1), 0.0, 1.0)
            t_cross = t0 + w * (t1 - t0)
            along = (np.abs(s0) <= EPS_T_M) & (np.abs(s1) <= EPS_T_M)
            meets = (np.minimum(s0, s1) <= EPS_T_M) & (np.maximum(s0, s1) >= -EPS_T_M)
            t = np.where(along, np.minimum(t0, t1), t_cross)
            ahead = np.where(along, np.maximum(t0, t1), t_cross) >= -EPS_T_M
            length = np.hypot(x1 - x0, y1 - y0)
            hit = meets & ahead & (length > MIN_LENGTH_M)
            best = np.minimum(best, np.where(hit, np.maximum(t, 0.0), np.inf).min(axis=0))
        if circ.shape[0]:
            qx = (circ[:, 0] - ox_m)[:, None]
            qy = (circ[:, 1] - oy_m)[:, None]
            r = circ[:, 2][:, None]
            along = qx * dx + qy * dy
            perp = qx * dy - qy * dx
            h2 = r * r - perp * perp
            t = along - np.sqrt(np.maximum(h2, 0.0))
            hit = (h2 >= -EPS_TANGENT * r * r) & (t >= -EPS_T_M) & (r > 0.0)
            t = np.where(hit, np.maximum(t, 0.0), np.inf)
            inside = (np.hypot(qx, qy) < r - EPS_T_M) & (r > 0.0)
            t = np.where(inside, 0.0, t)
            best = np.minimum(best, t.min(axis=0))
    return np.where(best <= range_max_m, best, np.inf)


def finish_ranges_reference(
    true_m: npt.ArrayLike,
    params: LidarParams,
    rng: np.random.Generator | None = None,
) -> npt.NDArray[np.float64]:
    """Numpy version of ``finish_ranges_noisy`` (vectorised draws in the same order)."""
    r = np.asarray(true_m, dtype=np.float64)
    hit = (r >= params.range_min_m) & (r <= params.range_max_m)
    out = np.where(
        r > params.range_max_m,
        params.no_return_value,
        np.where(r < params.range_min_m, params.too_close_value, r),
    )
    if params.is_noisy and rng is None:
        raise ValueError("this lidar is noisy (noise_sigma_m or dropout_prob > 0): pass an rng")
    if params.noise_sigma_m > 0.0:
        z = rng.standard_normal(r.size)  # type: ignore[union-attr]
        noisy = np.clip(r + params.noise_sigma_m * z, params.range_min_m, params.range_max_m)
        out = np.where(hit, noisy, out)
    if params.dropout_prob > 0.0:
        u = rng.random(r.size)  # type: ignore[union-attr]
        out = np.where(u < params.dropout_prob, params.no_return_value, out)
    return out
