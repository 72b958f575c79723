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
