"""The benchmark grid: one ``EpisodeSpec`` per world x controller x profile x seed.

A spec is plain, picklable data (strings, ints, floats) so it crosses process and
network boundaries unchanged: the world travels as the name or path string the user
gave, and each worker loads it itself. A world written ``WORLD@X,Y,YAWdeg`` (e.g. a
map_server map, which has no start pose of its own) is split here, once, into the world
and its start ``Pose``; results show it as written. The grid's order (worlds, then controllers, then
profiles, then seeds, each in the order given) is the order of ``results.csv`` and of
the summary tables, whatever order the episodes finish in.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from .._checks import positive_number
from ..errors import ConfigError

if TYPE_CHECKING:
    from ..sim.pose import Pose

__all__ = ["EpisodeSpec", "build_grid", "seed_list"]


@dataclass(frozen=True)
class EpisodeSpec:
    """One benchmark episode, as plain data.

    Attributes:
        index: position in the grid (0-based); results are sorted by it.
        world: a built-in world name or a path to a world file, as given.
        controller: a controller name from ``wallfollow.control.registry.CONTROLLERS``.
        profile: a run profile name (``paper-sim``, ``paper-robot``).
        seed: the episode's seed; it drives the range noise (and any other randomness
            of the profile), so it only matters when the profile has noise.
        duration_s: simulated time limit of the episode, seconds (> 0).
        range_noise_sigma_m: standard deviation of the lidar's Gaussian range noise in
            metres, overriding the profile's own value; ``None`` keeps the profile's.
        start: the start pose in place of the world's (radians), or ``None``.
        start_text: ``start`` as the user wrote it (``"X,Y,YAWdeg"``), or ``None``.
        lidar: the ``--lidar`` preset name or file as given, ``""`` for the profile's
            own lidar.
        lidar_items: that lidar's ``LidarParams`` fields as ``(name, value)`` pairs
            (``sim.lidar_presets.lidar_items``), read once where the grid is built, so a
            worker rebuilds it without the file; empty for the profile's lidar.
    """

    index: int
    world: str
    controller: str
    profile: str
    seed: int
    duration_s: float
    range_noise_sigma_m: float | None = None
    start: Pose | None = None
    start_text: str | None = None
    lidar: str = ""
    lidar_items: tuple[tuple[str, Any], ...] = ()

    @property
    def world_label(self) -> str:
        """The world as the user wrote it: ``world``, or ``world@start_text``."""
        return self.world if self.start_text is None else f"{self.world}@{self.start_text}"

    @property
    def label(self) -> str:
        """``world / controller / profile / seed N``, for messages."""
        return f"{self.world_label} / {self.controller} / {self.profile} / seed {self.seed}"


def _names(values: Iterable[str], field: str) -> tuple[str, ...]:
    if isinstance(values, str):
        values = (values,)
    out = tuple(values)
    if not out:
        raise ConfigError("needs at least one entry", field=field)
    seen: set[str] = set()
    for v in out:
        if not isinstance(v, str) or not v.strip():
            raise ConfigError(f"expected a non-empty name, got {v!r}", field=field)
        if v in seen:
            # Two identical rows would look like two independent samples in the summary.
            raise ConfigError(f"{v!r} is listed twice", field=field)
        seen.add(v)
    return out


def seed_list(num_seeds: int, first_seed: int = 0) -> tuple[int, ...]:
    """``num_seeds`` consecutive seeds starting at ``first_seed`` (``--seeds N``).

    Raises:
        ConfigError: ``field="seeds"`` unless ``num_seeds`` is an int >= 1.
    """
    if isinstance(num_seeds, bool) or not isinstance(num_seeds, int) or num_seeds < 1:
        raise ConfigError(f"must be an integer >= 1, got {num_seeds!r}", field="seeds")
    if isinstance(first_seed, bool) or not isinstance(first_seed, int) or first_seed < 0:
        raise ConfigError(f"must be an integer >= 0, got {first_seed!r}", field="first_seed")
    return tuple(range(first_seed, first_seed + num_seeds))


def build_grid(
    worlds: Sequence[str],
    controllers: Sequence[str],
    profiles: Sequence[str],
    seeds: Sequence[int],
    *,
    duration_s: float,
    range_noise_sigma_m: float | None = None,
    lidar: str | None = None,
) -> tuple[EpisodeSpec, ...]:
    """Every world x controller x profile x seed episode, in that nesting order.

    ``lidar`` (a preset name or a lidar YAML file) replaces every profile's lidar; it
    is read here, once, and travels in the specs as plain data.

    Names are checked for shape only (non-empty, no duplicates); whether a world loads
    or a controller exists is found out when the episode runs, so one bad entry fails
    its own episodes and not the whole benchmark. A world ``WORLD@X,Y,YAWdeg`` (or
    ``...rad``) gives its start pose, read here by ``start_from_text``.

    Raises:
        ConfigError: naming the field (``worlds``, ``controllers``, ``profiles``,
            ``seeds``, ``duration_s``, ``range_noise_sigma_m``) for an empty list, a
            duplicate, a world's start that is not ``X,Y,YAWdeg`` or ``X,Y,YAWrad``, a
            negative or non-integer seed, a duration that is not a finite number > 0 or a
            noise sigma that is not a finite number >= 0; ``field="lidar"`` (or the lidar
            file's field) for a bad lidar.
    """
    w = _names(worlds, "worlds")
    c = _names(controllers, "controllers")
    p = _names(profiles, "profiles")
    s = tuple(seeds)
    if not s:
        raise ConfigError("needs at least one seed", field="seeds")
    for seed in s:
        if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
            raise ConfigError(f"expected integers >= 0, got {seed!r}", field="seeds")
    if len(set(s)) != len(s):
        raise ConfigError("a seed is listed twice", field="seeds")
    duration_s = positive_number(duration_s, "duration_s", types=(int, float))
    if range_noise_sigma_m is not None:
        if isinstance(range_noise_sigma_m, bool) or not isinstance(range_noise_sigma_m, (int, float)):
            raise ConfigError(f"must be a number, got {range_noise_sigma_m!r}", field="range_noise_sigma_m")
        if not (math.isfinite(range_noise_sigma_m) and range_noise_sigma_m >= 0):
            raise ConfigError(
                f"must be a finite number >= 0, got {range_noise_sigma_m!r}", field="range_noise_sigma_m"
            )
        range_noise_sigma_m = float(range_noise_sigma_m)
    from ..sim.pose import start_from_text
    from ..sim.world_loader import split_world_start

    lidar_fields: tuple[tuple[str, Any], ...] = ()
    if lidar is not None:
        from ..sim.lidar_presets import lidar_items, load_lidar

        lidar_fields = lidar_items(load_lidar(lidar))
    specs: list[EpisodeSpec] = []
    for entry in w:
        world, start_text = split_world_start(entry)
        start = start_from_text(start_text, "worlds") if start_text is not None else None
        for controller in c:
            for profile in p:
                for seed in s:
                    specs.append(
                        EpisodeSpec(
                            index=len(specs),
                            world=world,
                            controller=controller,
                            profile=profile,
                            seed=seed,
                            duration_s=float(duration_s),
                            range_noise_sigma_m=range_noise_sigma_m,
                            start=start,
                            start_text=start_text,
                            lidar=lidar or "",
                            lidar_items=lidar_fields,
                        )
                    )
    return tuple(specs)
