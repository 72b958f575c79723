"""Fuzz targets shared by the Hypothesis tests (``test_fuzz_*.py``, bounded, in CI) and
the atheris scripts (``atheris_fuzz.py``, open-ended, by hand).

Each ``check_*`` takes raw input, feeds it to one loader and enforces the contract of
``docs/reliability.md``: the loader returns a valid object, or raises *its own*
exception type (``ConfigError`` for files, naming the file; ``ScanError`` for messages,
naming the field), within ``TIME_LIMIT_S`` seconds. Anything else (a ``TypeError`` or
``IndexError`` from numpy, a ``RecursionError``, a hang) is a bug: the target lets it
propagate (a hang as ``FuzzTimeout``) so the fuzzer reports the input.
"""

from __future__ import annotations

import contextlib
import math
import signal
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np

from wallfollow.errors import ConfigError, ScanError

TIME_LIMIT_S = 10.0


class FuzzTimeout(Exception):
    """The loader ran longer than ``TIME_LIMIT_S``: a hang as far as a user is concerned."""


@contextlib.contextmanager
def time_limit(seconds: float = TIME_LIMIT_S) -> Iterator[None]:
    """Raise ``FuzzTimeout`` in this (main) thread after ``seconds`` of wall time."""

    def _alarm(signum: int, frame: Any) -> None:
        raise FuzzTimeout(f"no answer within {seconds} s")

    old = signal.signal(signal.SIGALRM, _alarm)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0.0)
        signal.signal(signal.SIGALRM, old)


def _names_file(err: ConfigError, path: Path) -> None:
    assert err.source is not None and str(path) in err.source, f"error does not name the file: {err!r}"
    assert str(path) in str(err), f"message does not name the file: {err}"


def check_world_file(data: bytes, path: Path) -> Any:
    """``load_world`` on a YAML world file with content ``data``."""
    from wallfollow.sim.world import World
    from wallfollow.sim.world_loader import load_world

    path.write_bytes(data)
    with time_limit():
        try:
            world = load_world(path)
        except ConfigError as err:
            _names_file(err, path)
            return err
    assert isinstance(world, World)
    assert np.isfinite(world.segments).all() and np.isfinite(world.circles).all()
    return world


def check_map_files(yaml_data: bytes, image_data: bytes, yaml_path: Path, image_name: str) -> Any:
    """``load_world`` on a map_server YAML (``yaml_data``) beside an image file."""
    from wallfollow.sim.world import World
    from wallfollow.sim.world_loader import load_world

    yaml_path.write_bytes(yaml_data)
    (yaml_path.parent / image_name).write_bytes(image_data)
    with time_limit():
        try:
            world = load_world(yaml_path)
        except ConfigError as err:
            _names_file(err, yaml_path)
            return err
    assert isinstance(world, World) and np.isfinite(world.segments).all()
    return world


def check_dvw_params_file(data: bytes, path: Path) -> Any:
    """``DVWParams.from_yaml`` on a file with content ``data``."""
    from wallfollow.control.dvw import DVWParams

    path.write_bytes(data)
    with time_limit():
        try:
            params = DVWParams.from_yaml(path)
        except ConfigError as err:
            _names_file(err, path)
            return err
    assert isinstance(params, DVWParams)
    assert all(math.isfinite(a) for a in params.wall_beam_angles_rad)
    return params


def check_scan_msg(msg: Any) -> Any:
    """``LaserScan.from_msg`` on any object or mapping."""
    from wallfollow import LaserScan

    with time_limit():
        try:
            scan = LaserScan.from_msg(msg)
        except ScanError as err:
            assert err.field, f"ScanError without a field: {err!r}"
            return err
    assert isinstance(scan, LaserScan) and scan.ranges_m.ndim == 1 and scan.ranges_m.size >= 1
    return scan


def check_bag(data: bytes, path: Path) -> Any:
    """``replay_bag`` (and so the bag reader) on a bag file with content ``data``."""
    from wallfollow.runs.replay import ReplayResult, replay_bag

    path.write_bytes(data)
    with time_limit():
        try:
            result = replay_bag(path)
        except ConfigError as err:
            _names_file(err, path)
            return err
    assert isinstance(result, ReplayResult)
    return result
