"""The package's imports follow the layer order written in docs/architecture.md.

Every ``import`` in src/wallfollow is read with ``ast``: at module level, inside
functions and under ``TYPE_CHECKING`` alike, since each is a dependency of the module
that writes it. A module may import from its own part (``sim`` from ``sim``) and from
any part of a lower layer, never from a part of its own layer or above; and the module
graph has no cycle. No module reaches into another's private (``_name``) names.
"""

from __future__ import annotations

import ast
import re
from collections.abc import Iterator
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "src" / "wallfollow"
ARCHITECTURE = ROOT / "docs" / "architecture.md"
_LAYER_LINE = re.compile(r"^layer (\d+)\s+(.+)$")


def layer_of_part() -> dict[str, int]:
    """``{part: layer}`` from the ``layer N  part part ...`` lines of docs/architecture.md."""
    layers: dict[str, int] = {}
    for line in ARCHITECTURE.read_text(encoding="utf-8").splitlines():
        m = _LAYER_LINE.match(line.strip())
        if m:
            for part in m.group(2).split():
                assert part not in layers, f"{part} is in two layers of docs/architecture.md"
                layers[part] = int(m.group(1))
    return layers


def module_name(path: Path) -> str:
    rel = path.relative_to(PACKAGE.parent).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def modules() -> dict[str, Path]:
    return {module_name(p): p for p in sorted(PACKAGE.rglob("*.py"))}


def imported(name: str, path: Path, known: set[str]) -> Iterator[tuple[str, int]]:
    """``(module, line)`` for each module of the package that ``path`` imports."""
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"), filename=str(path))):
        if isinstance(node, ast.Import):
            targets = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[: len(base) - (node.level - 1)]
                stem = ".".join(base + ([node.module] if node.module else []))
            else:
                stem = node.module or ""
            # ``from . import x`` may name a submodule; otherwise the module itself.
            targets = [f"{stem}.{a.name}" if f"{stem}.{a.name}" in known else stem for a in node.names]
        else:
            continue
        for target in targets:
            while target and target not in known:
                target = target.rpartition(".")[0]
            if target and target != name:
                yield target, node.lineno


def part_of(module: str) -> str:
    """``wallfollow.sim.lidar`` -> ``sim``; ``wallfollow`` itself -> ``__init__``."""
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else "__init__"


def graph() -> dict[str, set[str]]:
    mods = modules()
    known = set(mods)
    return {name: {t for t, _ in imported(name, path, known)} for name, path in mods.items()}


def test_the_layer_list_covers_every_part():
    layers = layer_of_part()
    parts = {part_of(m) for m in modules()}
    assert parts <= set(layers), f"parts without a layer in docs/architecture.md: {sorted(parts - set(layers))}"
    assert {"control", "sim", "runs"} <= set(layers)


def test_imports_point_down_the_layers():
    layers = layer_of_part()
    mods = modules()
    known = set(mods)
    wrong = []
    for name, path in mods.items():
        here = part_of(name)
        for target, line in imported(name, path, known):
            there = part_of(target)
            if there != here and layers[there] >= layers[here]:
                wrong.append(f"{path.relative_to(ROOT)}:{line}: {here} (layer {layers[here]}) imports {target} "
                             f"({there}, layer {layers[there]})")
    assert not wrong, "imports against the layer order:\n" + "\n".join(wrong)


def test_no_import_cycle():
    g = graph()
    state: dict[str, int] = {}  # 1 on the stack, 2 done
    stack: list[str] = []
    cycles: list[list[str]] = []

    def visit(node: str) -> None:
        state[node] = 1
        stack.append(node)
        for nxt in sorted(g[node]):
            if state.get(nxt) == 1:
                cycles.append(stack[stack.index(nxt) :] + [nxt])
            elif nxt not in state:
                visit(nxt)
        stack.pop()
        state[node] = 2

    for node in sorted(g):
        if node not in state:
            visit(node)
    assert not cycles, "import cycles:\n" + "\n".join(" -> ".join(c) for c in cycles)


def _label(path: Path) -> str:
    return str(path.relative_to(ROOT)) if path.is_relative_to(ROOT) else str(path)


def private_uses(name: str, path: Path, known: set[str]) -> Iterator[str]:
    """``file:line: what`` for each private name of another module that ``path`` uses:
    ``from m import _x`` or ``m._x`` on a module ``m`` of the package."""
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
    aliases: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom):
            base = package.split(".")[: len(package.split(".")) - (node.level - 1)] if node.level else []
            stem = ".".join(base + ([node.module] if node.module else []))
            for a in node.names:
                if a.name.startswith("_") and not a.name.startswith("__"):
                    yield f"{_label(path)}:{node.lineno}: from {stem} import {a.name}"
                elif f"{stem}.{a.name}" in known:
                    aliases.add(a.asname or a.name)
        elif isinstance(node, ast.Import):
            for a in node.names:
                if a.name in known and a.asname:
                    aliases.add(a.asname)
    for node in ast.walk(tree):
        if (isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name) and node.value.id in aliases
                and node.attr.startswith("_") and not node.attr.startswith("__")):
            yield f"{_label(path)}:{node.lineno}: {node.value.id}.{node.attr}"


def test_no_private_name_is_used_across_modules():
    mods = modules()
    known = set(mods)
    found = [use for name, path in mods.items() for use in private_uses(name, path, known)]
    assert not found, "private names used across modules:\n" + "\n".join(found)


@pytest.mark.parametrize(
    "source",
    ["from .robot import _helper\n", "from . import robot\nrobot._helper()\n"],
)
def test_the_private_name_check_sees_both_spellings(tmp_path, source):
    path = tmp_path / "probe.py"
    path.write_text(source, encoding="utf-8")
    uses = list(private_uses("wallfollow.sim.probe", path, set(modules())))
    assert len(uses) == 1 and "_helper" in uses[0]


@pytest.mark.parametrize(
    "source,expected",
    [
        ("from ..control import dvw\n", {"wallfollow.control.dvw"}),
        ("from ..control.dvw import DVWParams\n", {"wallfollow.control.dvw"}),
        ("import wallfollow.scan\n", {"wallfollow.scan"}),
        ("def f():\n    from . import robot\n", {"wallfollow.sim.robot"}),
        ("from .. import errors\n", {"wallfollow.errors"}),
    ],
)
def test_the_reader_resolves_relative_and_lazy_imports(tmp_path, source, expected):
    path = tmp_path / "probe.py"
    path.write_text(source, encoding="utf-8")
    known = set(modules())
    assert {t for t, _ in imported("wallfollow.sim.probe", path, known)} == expected
