"""The top-level API: ``wallfollow.__all__`` matches the documented list, and importing
``wallfollow`` pulls in numpy only (the simulator's and the CLI's dependencies stay
optional)."""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
from pathlib import Path

import wallfollow

DOC = Path(__file__).resolve().parents[1] / "docs" / "controller.md"


def _documented_names() -> list[str]:
    """The bullet list of `names` under "## Public API" in docs/controller.md."""
    text = DOC.read_text(encoding="utf-8")
    section = text.split("## Public API", 1)[1].split("\n## ", 1)[0]
    return re.findall(r"^- `([A-Za-z_][A-Za-z0-9_]*)`", section, flags=re.MULTILINE)


def test_all_is_the_documented_list() -> None:
    documented = _documented_names()
    assert documented, "no names found under '## Public API' in docs/controller.md"
    assert sorted(wallfollow.__all__) == sorted(documented)
    assert len(set(wallfollow.__all__)) == len(wallfollow.__all__)


def test_every_exported_name_exists() -> None:
    for name in wallfollow.__all__:
        assert hasattr(wallfollow, name), name
    for name in ("LaserScan", "DVWParams", "DVWController", "Command", "VirtualWall"):
        assert name in wallfollow.__all__


def test_import_needs_numpy_only() -> None:
    # What `import wallfollow` itself adds to sys.modules, in a child started with -S: no
    # site hooks (.pth files run at start-up, like the ros-* wheels' one that imports its
    # bootstrapper in every interpreter), this interpreter's path standing in for site's.
    path = [str(Path(wallfollow.__file__).resolve().parents[1]), *(p for p in sys.path if p)]
    code = (
        "import json, sys; before = set(sys.modules); import wallfollow; "
        "print(json.dumps(sorted({m.split('.')[0] for m in set(sys.modules) - before})))"
    )
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(path)}
    out = subprocess.run([sys.executable, "-S", "-c", code], env=env, capture_output=True, text=True,
                         check=True).stdout  # fmt: skip
    top_level = set(json.loads(out))
    assert {"wallfollow", "numpy"} <= top_level  # the import did happen, here
    for heavy in ("yaml", "matplotlib", "numba", "PIL", "rich", "hypothesis", "dask", "rosbags",
                  "gymnasium", "irsim", "shapely"):
        assert heavy not in top_level, f"import wallfollow imported {heavy}"
    third_party = {
        m for m in top_level
        if m not in sys.stdlib_module_names and not m.startswith("_") and m not in ("wallfollow", "numpy")
    }  # fmt: skip
    assert not third_party, f"import wallfollow imported {sorted(third_party)}"
