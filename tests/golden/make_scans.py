"""Regenerate ``tests/golden/scans_scene1.json``: lidar scans at fixed poses in scene 1.

Run ``python tests/golden/make_scans.py`` from the repository root after a deliberate
change to the caster or to scene 1, and review the diff before committing it. The file
stores the world's geometry as well, so ``tests/sim/test_lidar.py`` can tell a change
of the lidar (``test_golden_scans``) from a change of scene 1
(``test_golden_world_is_the_current_scene1``).

The cases cover the paper's sensor at the start pose, an inner corner, the notch's outer
corner, a wall on the scan's seam behind the robot, a sensor too close to a wall, and
other layouts (a mounted 270-degree lidar reporting ``range_max`` for no return, a
clockwise lidar). No noise: numpy does not promise the same ``Generator`` stream across
versions, and the noise tests live in ``test_lidar.py``.
"""

from __future__ import annotations

import dataclasses
import json
import math
from pathlib import Path

from wallfollow.sim.lidar import Lidar, LidarParams
from wallfollow.sim.world_loader import load_world

OUT = Path(__file__).resolve().parent / "scans_scene1.json"

PAPER = LidarParams()
CASES: list[tuple[str, tuple[float, float, float], LidarParams]] = [
    ("start pose, paper sensor", (3.0, 0.8, 0.0), PAPER),
    ("facing the bottom-right inner corner", (18.9, 1.1, 0.3), PAPER),
    ("at the notch's outer corner (13, 7)", (13.8, 6.2, 1.9), PAPER),
    ("left wall on the seam behind the robot", (0.5, 6.0, 0.0), PAPER),
    ("10 cm from the bottom wall: too close", (10.0, 0.1, 0.05), PAPER),
    (
        "mounted 270-degree lidar, 8 m, range_max for no return",
        (9.5, 3.2, 2.0),
        LidarParams.from_fov(
            math.radians(270.0),
            math.radians(0.5),
            range_max_m=8.0,
            range_min_m=0.05,
            mount_x_m=0.15,
            mount_y_m=-0.05,
            mount_yaw_rad=0.1,
            no_return="range_max",
        ),
    ),
    (
        "clockwise lidar starting behind",
        (16.5, 9.5, -2.5),
        LidarParams(angle_min_rad=math.pi, angle_increment_rad=-math.radians(1.0)),
    ),
]


def lidar_dict(params: LidarParams) -> dict[str, object]:
    """The fields of ``params`` as a mapping ``LidarParams.from_dict`` accepts."""
    return dataclasses.asdict(params)


def to_json(data: dict[str, object]) -> str:
    """Readable, diff-friendly JSON: one segment per line, ranges eight to a line.

    JSON floats round-trip exactly; +-inf are written as ``Infinity``, which
    ``json.load`` reads back."""

    def dump(value: object) -> str:
        return json.dumps(value)

    lines = ["{", f' "world": {dump(data["world"])},', ' "segments": [']
    lines.append(",\n".join(f"  {dump(row)}" for row in data["segments"]))  # type: ignore[attr-defined]
    lines += [" ],", f' "circles": {dump(data["circles"])},', ' "cases": [']
    blocks = []
    for case in data["cases"]:  # type: ignore[attr-defined]
        r = case["ranges_m"]
        rows = ",\n".join(
            "    " + ", ".join(dump(v) for v in r[i : i + 8]) for i in range(0, len(r), 8)
        )
        blocks.append(
            "  {\n"
            f'   "label": {dump(case["label"])},\n'
            f'   "pose": {dump(case["pose"])},\n'
            f'   "lidar": {dump(case["lidar"])},\n'
            f'   "ranges_m": [\n{rows}\n   ]\n'
            "  }"
        )
    lines.append(",\n".join(blocks))
    lines += [" ]", "}"]
    text = "\n".join(lines) + "\n"
    assert json.loads(text) == json.loads(json.dumps(data))
    return text


def main() -> None:
    world = load_world("scene1")
    cases = []
    for label, pose, params in CASES:
        scan = Lidar(params).scan(world, pose)
        cases.append(
            {
                "label": label,
                "pose": list(pose),
                "lidar": lidar_dict(params),
                "ranges_m": [float(r) for r in scan.ranges_m],
            }
        )
    data = {
        "world": "scene1",
        "segments": world.segments.tolist(),
        "circles": world.circles.tolist(),
        "cases": cases,
    }
    OUT.write_text(to_json(data))
    print(f"wrote {OUT} ({len(cases)} scans)")


if __name__ == "__main__":
    main()
