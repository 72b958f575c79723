"""Coverage-guided fuzzing of the loaders with atheris (``pip install 'wallfollow[fuzz]'``).

    python tests/fuzz/atheris_fuzz.py TARGET [libFuzzer options, e.g. -runs=20000 -max_total_time=60]

TARGET is one of ``world`` (YAML world file), ``map`` (map_server YAML + image),
``dvw`` (``DVWParams.from_yaml``), ``scan`` (``LaserScan.from_msg`` on a mapping built
from the bytes) or ``bag`` (``replay_bag`` on a mutated rosbag1 / MCAP / SQLite bag).
The contract is ``fuzz_targets``'s: a valid result or the loader's own error within the
time limit; anything else is reported by libFuzzer as a crash with the input saved.
Not run by the test suite (the Hypothesis tests beside it are the CI version).
"""

from __future__ import annotations

import sys
import tempfile
from pathlib import Path

import atheris
import numpy as np

# Instrument our loaders (and PyYAML, which does the parsing) for coverage feedback;
# numpy stays uninstrumented: it is not what is under test and slows every run.
with atheris.instrument_imports(include=["wallfollow", "yaml", "fuzz_targets"]):
    import fuzz_targets

    import wallfollow.control.dvw
    import wallfollow.runs.replay
    import wallfollow.scan
    import wallfollow.sim.maps
    import wallfollow.sim.world
    import wallfollow.sim.world_loader
    import wallfollow.sim.yaml_fields  # noqa: F401

WORK = Path(tempfile.mkdtemp(prefix="wallfollow-fuzz-"))
_BAGS: dict[str, bytes] = {}


def _world(data: bytes) -> None:
    fuzz_targets.check_world_file(data, WORK / "world.yaml")


def _dvw(data: bytes) -> None:
    fuzz_targets.check_dvw_params_file(data, WORK / "params.yaml")


def _map(data: bytes) -> None:
    fdp = atheris.FuzzedDataProvider(data)
    yaml_part = fdp.ConsumeBytes(fdp.ConsumeIntInRange(0, 400))
    fuzz_targets.check_map_files(yaml_part, fdp.ConsumeBytes(fdp.remaining_bytes()), WORK / "map.yaml", "map.pgm")


def _scan(data: bytes) -> None:
    fdp = atheris.FuzzedDataProvider(data)
    msg: dict = {}
    for key in ("angle_min", "angle_max", "angle_increment", "range_min", "range_max", "stamp_s"):
        kind = fdp.ConsumeIntInRange(0, 3)
        if kind == 1:
            msg[key] = fdp.ConsumeRegularFloat() if fdp.ConsumeBool() else fdp.ConsumeFloat()
        elif kind == 2:
            msg[key] = fdp.ConsumeUnicodeNoSurrogates(4)
        elif kind == 3:
            msg[key] = fdp.ConsumeInt(8)
    n = fdp.ConsumeIntInRange(0, 64)
    msg["ranges"] = [fdp.ConsumeFloat() for _ in range(n)] if fdp.ConsumeBool() else np.array(
        [fdp.ConsumeFloat() for _ in range(n)])  # fmt: skip
    if fdp.ConsumeBool():
        msg["intensities"] = [fdp.ConsumeFloat() for _ in range(fdp.ConsumeIntInRange(0, 64))]
    fuzz_targets.check_scan_msg(msg)


def _bag(data: bytes) -> None:
    if not _BAGS:
        import test_fuzz_bags

        _BAGS.update(test_fuzz_bags._templates(WORK))
    fdp = atheris.FuzzedDataProvider(data)
    suffix = (".bag", ".mcap", ".db3")[fdp.ConsumeIntInRange(0, 2)]
    b = bytearray(_BAGS[suffix])
    for _ in range(fdp.ConsumeIntInRange(0, 8)):
        b[fdp.ConsumeIntInRange(0, len(b) - 1)] = fdp.ConsumeIntInRange(0, 255)
    if fdp.ConsumeBool():
        b = b[: fdp.ConsumeIntInRange(0, len(b))]
    fuzz_targets.check_bag(bytes(b), WORK / f"fuzz{suffix}")


TARGETS = {"world": _world, "map": _map, "dvw": _dvw, "scan": _scan, "bag": _bag}


def main() -> None:
    if len(sys.argv) < 2 or sys.argv[1] not in TARGETS:
        sys.exit(f"usage: {sys.argv[0]} {{{'|'.join(TARGETS)}}} [libFuzzer options]")
    target = TARGETS[sys.argv[1]]
    atheris.Setup([sys.argv[0], *sys.argv[2:]], target)
    atheris.Fuzz()


if __name__ == "__main__":
    main()
