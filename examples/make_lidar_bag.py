"""Write a bag of simulated scans from a lidar unlike the paper's, for ``wallfollow replay``.

    python examples/make_lidar_bag.py OUT [--format rosbag1|rosbag2-sqlite|rosbag2-mcap]
        [--world office] [--fov-deg 270] [--resolution-deg 0.25] [--range-max-m 30]
        [--zeros] [--dropout 0.02] [--noise-m 0.01] [--duration-s 30]

The DVW controller drives the robot in the simulator (closed loop, ``paper-sim``
robot) while a lidar with the given field of view, resolution and range scans at
10 Hz, with range noise and dropouts (missing echoes, e.g. from dark or shiny
surfaces) from a seeded generator; every scan goes to ``/scan`` as ``sensor_msgs/LaserScan`` with intensities,
"no return" published as ``+inf`` (REP 117) or, with ``--zeros``, as 0 m like many
drivers do. OUT gets ``.bag`` for rosbag1 and is a folder for rosbag2. Needs the
``sim`` and ``replay`` extras.
"""

from __future__ import annotations

import argparse
import math
import sys
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from wallfollow import DVWController
from wallfollow.runs.episode import ObservedController
from wallfollow.runs.profiles import get_profile
from wallfollow.sim.lidar import Lidar, LidarParams
from wallfollow.sim.simulation import Simulation
from wallfollow.sim.world_loader import load_world


def simulate(world: str, fov_deg: float, resolution_deg: float, range_max_m: float, duration_s: float,
             dropout: float, noise_m: float) -> list:
    """The scans the controller saw in a closed-loop run with this lidar."""
    prof = get_profile("paper-sim")
    lidar = LidarParams.from_fov(math.radians(fov_deg), math.radians(resolution_deg),
                                 range_min_m=0.05, range_max_m=range_max_m, rate_hz=10.0,
                                 dropout_prob=dropout, noise_sigma_m=noise_m)
    ctrl = ObservedController(DVWController(prof.dvw_params("right")), keep_io=True)
    Simulation(load_world(world), prof.robot, Lidar(lidar), ctrl, dt_s=0.1, scan_period_s=0.1,
               rng=np.random.default_rng(0), side="right").run(duration_s)
    return ctrl.scans


def write(out: Path, fmt: str, scans: list, zeros: bool) -> Path:
    from rosbags.typesys import Stores, get_typestore

    ros1 = fmt == "rosbag1"
    store = get_typestore(Stores.ROS1_NOETIC if ros1 else Stores.ROS2_HUMBLE)
    t = store.types
    kind = "sensor_msgs/msg/LaserScan"

    def message(scan) -> bytes:
        ns = int(round(scan.stamp_s * 1e9))
        stamp = t["builtin_interfaces/msg/Time"](sec=ns // 10**9, nanosec=ns % 10**9)
        header = (t["std_msgs/msg/Header"](seq=0, stamp=stamp, frame_id="laser") if ros1
                  else t["std_msgs/msg/Header"](stamp=stamp, frame_id="laser"))
        r = np.asarray(scan.ranges_m, dtype=np.float32)
        hit = np.isfinite(r)
        msg = t[kind](
            header=header, angle_min=scan.angle_min_rad, angle_max=scan.angle_max_rad,
            angle_increment=scan.angle_increment_rad, time_increment=0.0, scan_time=0.1,
            range_min=scan.range_min_m, range_max=scan.range_max_m,
            ranges=np.where(hit, r, np.float32(0.0)) if zeros else r,
            # a reflectivity-like intensity: strong up close, none without a return
            intensities=np.where(hit, 4000.0 / (1.0 + np.nan_to_num(r, posinf=0.0)), 0.0).astype(np.float32),
        )
        return store.serialize_ros1(msg, kind) if ros1 else store.serialize_cdr(msg, kind)

    if ros1:
        from rosbags.rosbag1 import Writer

        path = out.with_suffix(".bag")
        with Writer(path) as writer:
            conn = writer.add_connection("/scan", kind, typestore=store)
            for scan in scans:
                writer.write(conn, int(round(scan.stamp_s * 1e9)), message(scan))
        return path
    from rosbags.rosbag2 import StoragePlugin, Writer

    plugin = StoragePlugin.SQLITE3 if fmt == "rosbag2-sqlite" else StoragePlugin.MCAP
    with Writer(out, version=9, storage_plugin=plugin) as writer:
        conn = writer.add_connection("/scan", kind, typestore=store)
        for scan in scans:
            writer.write(conn, int(round(scan.stamp_s * 1e9)), message(scan))
    return out


def main(argv: Sequence[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("out", help="output: NAME(.bag) for rosbag1, a new folder for rosbag2")
    p.add_argument("--format", default="rosbag1", choices=("rosbag1", "rosbag2-sqlite", "rosbag2-mcap"))
    p.add_argument("--world", default="office", help="built-in world (default: office)")
    p.add_argument("--fov-deg", type=float, default=270.0, help="field of view, degrees (default: 270)")
    p.add_argument("--resolution-deg", type=float, default=0.25, help="beam spacing, degrees (default: 0.25)")
    p.add_argument("--range-max-m", type=float, default=30.0, help="maximum range, metres (default: 30)")
    p.add_argument("--zeros", action="store_true", help="publish no return as 0 m instead of +inf")
    p.add_argument("--dropout", type=float, default=0.02, help="probability of a missing echo per beam (default: 0.02)")
    p.add_argument("--noise-m", type=float, default=0.01, help="range noise sigma, metres (default: 0.01)")
    p.add_argument("--duration-s", type=float, default=30.0, help="simulated seconds (default: 30)")
    args = p.parse_args(argv)
    out = Path(args.out)
    if out.exists() or out.with_suffix(".bag").exists() and args.format == "rosbag1":
        p.error(f"{out} exists; choose a new name")
    scans = simulate(args.world, args.fov_deg, args.resolution_deg, args.range_max_m, args.duration_s,
                     args.dropout, args.noise_m)
    path = write(out, args.format, scans, args.zeros)
    print(f"wrote {len(scans)} scans to {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
