"""The ROS 1 node through the command-line tools a ROS user has: rosparam, rostopic, rosservice.

What docs/ros.md shows: a stale private parameter on the master is named with the
``rosparam delete`` that removes it; ``rostopic pub`` scans make the node drive,
``rosservice call .../enable "data: false"`` makes it stop and then go quiet on
``cmd_vel``, ``"data: true"`` makes it drive again. Same roscore fixture and skip as
``test_ros1_e2e.py``.
"""

from __future__ import annotations

import math
import os
import signal
import subprocess
import time
from pathlib import Path
from typing import Any

import test_ros1_e2e as e2e

ROOT, SYSTEM_PYTHON = e2e.ROOT, e2e.SYSTEM_PYTHON
pytestmark = e2e.pytestmark  # skipped where test_ros1_e2e is, for the same reason
ros_env = e2e.ros_env  # its roscore fixture
SYSTEM_PATH = "/usr/bin:/bin"


def _env(ros_env: dict[str, str]) -> dict[str, str]:
    return dict(ros_env, PYTHONPATH=str(ROOT / "src"), PATH=SYSTEM_PATH)


def _run(
    args: list[str], env: dict[str, str], timeout_s: float = 30.0
) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        args, env=env, capture_output=True, text=True, timeout=timeout_s, stdin=subprocess.DEVNULL
    )


def _kill(proc: subprocess.Popen[Any]) -> None:
    for sig, wait_s in ((signal.SIGINT, 10.0), (signal.SIGKILL, 5.0)):
        try:
            os.killpg(proc.pid, sig)
            proc.wait(timeout=wait_s)
            return
        except ProcessLookupError:
            return
        except subprocess.TimeoutExpired:
            continue


def test_a_stale_parameter_on_the_master_is_named_with_its_rosparam_delete(
    ros_env: dict[str, str], tmp_path: Path
) -> None:
    env = _env(ros_env)
    assert _run(["rosparam", "set", "/wf_stale/kp_thta", "0.5"], env).returncode == 0
    out = _run([SYSTEM_PYTHON, "-m", "wallfollow.ros1", "__name:=wf_stale"], env)
    text = out.stdout + out.stderr
    assert out.returncode == 2, text
    assert "ROS parameters of /wf_stale: kp_thta: unknown parameter; valid names:" in text
    assert (
        "left over on the parameter server from an earlier start? rosparam delete /wf_stale/kp_thta"
        in text
    )
    assert "Traceback" not in text


def _scan_yaml() -> str:
    n = 360
    ranges = []
    for i in range(n):
        s = math.sin(-math.pi + i * 2.0 * math.pi / n)
        ranges.append(f"{0.9 / -s:.4f}" if s < -0.18 else ".inf")  # a wall 0.9 m to the right
    return (
        "{header: {frame_id: base_link}, angle_min: -3.14159265, angle_max: 3.12413936, "
        f"angle_increment: 0.01745329, range_min: 0.05, range_max: 5.0, ranges: [{', '.join(ranges)}]}}"
    )


def _one_twist(env: dict[str, str], timeout_s: float) -> str | None:
    """One ``/cmd_vel`` message as ``rostopic echo`` prints it, or None if none came."""
    try:
        out = _run(["rostopic", "echo", "-n", "1", "/cmd_vel"], env, timeout_s)
    except subprocess.TimeoutExpired:
        return None
    return out.stdout


def _driving_twist(env: dict[str, str], timeout_s: float) -> str | None:
    """The first ``/cmd_vel`` message with a forward speed, or the last one seen by the
    deadline. The node's watchdog sends zeros while scans are late (the publisher starting
    up, a loaded machine), so one zero message does not show that the node will not drive."""
    deadline = time.monotonic() + timeout_s
    twist = None
    while (left := deadline - time.monotonic()) > 0:
        twist = _one_twist(env, left)
        if twist is not None and "x: 0.0\n" not in twist.split("angular")[0]:
            return twist
    return twist


def test_rosservice_enable_stops_the_node_then_leaves_cmd_vel_alone(
    ros_env: dict[str, str], tmp_path: Path
) -> None:
    env = _env(ros_env)
    log = (tmp_path / "node.log").open("w")
    node = subprocess.Popen(
        [SYSTEM_PYTHON, "-m", "wallfollow.ros1", "__name:=wf_srv"],
        env=env,
        stdout=log,
        stderr=subprocess.STDOUT,
        stdin=subprocess.DEVNULL,
        start_new_session=True,
    )
    pub = subprocess.Popen(
        ["rostopic", "pub", "-r", "10", "/scan", "sensor_msgs/LaserScan", _scan_yaml()],
        env=env,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        stdin=subprocess.DEVNULL,
        start_new_session=True,
    )
    try:
        driving = _driving_twist(env, 30.0)
        assert driving is not None and "x: 0.0\n" not in driving.split("angular")[0], driving
        off = _run(["rosservice", "call", "/wf_srv/enable", "data: false"], env)
        assert off.returncode == 0 and "success: True" in off.stdout, off.stdout + off.stderr
        assert "disabled" in off.stdout
        # The zeros go out at once (3 watchdog ticks); after them nothing, scans or not.
        assert _one_twist(env, 3.0) is None
        on = _run(["rosservice", "call", "/wf_srv/enable", "data: true"], env)
        assert on.returncode == 0 and "success: True" in on.stdout and "enabled" in on.stdout
        again = _driving_twist(env, 10.0)
        assert again is not None and "x: 0.0\n" not in again.split("angular")[0], again
    finally:
        _kill(pub)
        _kill(node)
        log.close()
    node_log = (tmp_path / "node.log").read_text()
    assert "Traceback" not in node_log, node_log
    assert (
        "disabled: wall following disabled" in node_log
        and "enabled: wall following enabled" in node_log
    )
