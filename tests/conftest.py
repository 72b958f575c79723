"""Test-suite root.

Its presence puts ``tests/`` on ``sys.path`` (pytest's default "prepend" import mode), so
tests in any subdirectory can ``import strategies`` (the shared Hypothesis strategies and
synthetic scans).

It also registers the Hypothesis profiles. ``ci`` is derandomized and keeps no example
database: every CI run draws the same examples, so a red CI means the code changed, not
the dice. ``dev`` (the default off CI) draws fresh examples each run and remembers the
failing ones in ``.hypothesis/``, which is how a developer finds new counterexamples.
``HYPOTHESIS_PROFILE=ci`` selects the CI profile anywhere, e.g. to reproduce a CI run.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import pytest
from hypothesis import settings

# No per-example deadline in either profile: speed is measured in benchmarks/, and on a
# shared machine a deadline fails properties whose code is right but whose core was busy.
settings.register_profile("ci", derandomize=True, database=None, print_blob=True, deadline=None)
settings.register_profile("dev", deadline=None)
_ON_CI = os.environ.get("CI", "").lower() not in ("", "0", "false")
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE") or ("ci" if _ON_CI else "dev"))


@pytest.fixture
def saved_figures(monkeypatch: pytest.MonkeyPatch) -> dict[str, Any]:
    """``{file name: matplotlib Figure}`` of every figure saved while the test runs, so a
    plot test can read back what was drawn (line data, labels) rather than file sizes."""
    from matplotlib.figure import Figure

    saved: dict[str, Any] = {}
    savefig = Figure.savefig

    def record(self: Any, fname: Any, *args: Any, **kwargs: Any) -> Any:
        saved[Path(fname).name] = self
        return savefig(self, fname, *args, **kwargs)

    monkeypatch.setattr(Figure, "savefig", record)
    return saved


@pytest.fixture
def room_map(tmp_path: Path) -> Path:
    """A map_server map with no start pose of its own: the built-in ``map_example``'s
    image and map keys (a 12 m x 8 m room, free at (2, 0.8)) in ``tmp_path/room.yaml``."""
    import shutil

    worlds = Path(__file__).resolve().parents[1] / "src" / "wallfollow" / "sim" / "worlds"
    shutil.copy(worlds / "map_example.pgm", tmp_path)
    extras = ("#", "name:", "description:", "start:", "side:")
    keys = [
        line
        for line in (worlds / "map_example.yaml").read_text(encoding="utf-8").splitlines()
        if not line.startswith(extras)
    ]
    path = tmp_path / "room.yaml"
    path.write_text("\n".join(keys) + "\n", encoding="utf-8")
    return path


def pytest_configure(config: pytest.Config) -> None:
    """On the controller of a run over several workers (pytest-xdist), compile what most
    tests run before the workers start: one control step of every controller on both
    profiles, on a built-in room and on a map (the compiled episodes, the plain loop, the
    lidar's and the grids' kernels). numba writes them to its on-disk cache and every
    worker loads them from there, instead of each worker compiling the same functions
    at the same time on a fresh clone. A run in one process compiles as it goes."""
    if hasattr(config, "workerinput") or not config.getoption("numprocesses", None):
        return
    import dataclasses

    from wallfollow.bench.engine import run_episode_spec
    from wallfollow.bench.grid import build_grid
    from wallfollow.control.registry import controller_names
    from wallfollow.runs.profiles import get_profile

    specs = build_grid(
        ["scene1", "nav2_depot"], controller_names(), ["paper-sim", "paper-robot"], [0],
        duration_s=1.0,
    )  # fmt: skip
    for spec in specs:
        try:
            run_episode_spec(dataclasses.replace(spec, duration_s=get_profile(spec.profile).dt_s))
        except Exception:  # noqa: BLE001 - the tests that run it report what is wrong
            pass
