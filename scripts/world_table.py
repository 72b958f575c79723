"""Print the table of built-in worlds that docs/worlds.md shows.

    python scripts/world_table.py

Columns: name, wall segments (M), circles (K), start pose, default side, description.
tests/sim/test_world.py checks that docs/worlds.md holds exactly this table.
"""

from __future__ import annotations

import math

from wallfollow.sim.world_loader import list_worlds, load_world


def world_table() -> str:
    """The Markdown table, one row per built-in world, sorted by name."""
    rows = [
        "| world | wall segments | circles | start (x m, y m, yaw deg) | side | description |",
        "| --- | ---: | ---: | --- | --- | --- |",
    ]
    for name, description in list_worlds():
        w = load_world(name)
        assert w.start is not None
        start = f"{w.start.x:g}, {w.start.y:g}, {math.degrees(w.start.yaw):g}"
        rows.append(
            f"| `{name}` | {w.num_segments} | {w.circles.shape[0]} | {start} | {w.side} | {description} |"
        )
    return "\n".join(rows) + "\n"


if __name__ == "__main__":
    print(world_table(), end="")
