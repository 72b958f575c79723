"""``wallfollow sim-ros`` and ``wallfollow bench --ros-node`` on real ROS 1 and ROS 2,
with an outside node written as a lab assignment would be (``lab_wall_follower_ros*.py``:
topic-only, knows nothing of wallfollow).

ROS 1: sim-ros runs on this Python (the simulator's numba is here) and finds Debian's
rospy itself; the node runs on the system Python. ROS 2: both run on the Python that
imports rclpy (``.venv/ros2`` of ``scripts/install-ros2-pip.sh``, with the simulator).
Skipped, with the reason shown, where that ROS is missing; CI installs both first, and
fails on these skips.
"""

from __future__ import annotations

import csv
import json
import os
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
import xmlrpc.client
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest

from wallfollow.bench.ros_node import stop_process_group
from wallfollow.cli import main

ROOT = Path(__file__).resolve().parents[2]
SYSTEM_PYTHON = "/usr/bin/python3"
LAB1 = Path(__file__).with_name("lab_wall_follower_ros1.py")
LAB2 = Path(__file__).with_name("lab_wall_follower_ros2.py")
SIM_ENV = {"PYTHONPATH": os.pathsep.join(p for p in (str(ROOT / "src"), os.environ.get("PYTHONPATH")) if p)}
LOCALHOST_ENV = {"ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST", "ROS_LOCALHOST_ONLY": "1"}


def _ros1_ready() -> bool:
    probe = "import rospy, nav_msgs.msg, tf2_msgs.msg, rosgraph_msgs.msg, sensor_msgs.msg, geometry_msgs.msg"
    if shutil.which("roscore") is None or not os.path.exists(SYSTEM_PYTHON):
        return False
    return subprocess.run([SYSTEM_PYTHON, "-c", probe], capture_output=True, timeout=30).returncode == 0


def _ros2_python() -> str | None:
    """A Python that imports rclpy and the simulator: this one, or the venv of
    scripts/install-ros2-pip.sh."""
    probe = "import rclpy, nav_msgs.msg, rosgraph_msgs.msg, numba"
    venv = Path(os.environ.get("WALLFOLLOW_ROS2_VENV", ROOT / ".venv" / "ros2"))
    venv = venv if venv.is_absolute() else ROOT / venv
    for python in (sys.executable, str(venv / "bin" / "python")):
        if os.path.exists(python) and subprocess.run([python, "-c", probe], capture_output=True, timeout=60).returncode == 0:
            return python
    return None


ROS1 = pytest.mark.skipif(
    not _ros1_ready(),
    reason="ROS 1 not available: /usr/bin/python3 cannot import rospy and the messages sim-ros publishes, "
    "or roscore is not on PATH (install with scripts/install-ros1-debian.sh)",
)
ROS2_PYTHON = _ros2_python()
ROS2 = pytest.mark.skipif(
    ROS2_PYTHON is None,
    reason="no Python here imports rclpy with nav_msgs and the simulator: run scripts/install-ros2-pip.sh",
)


def _free_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def _popen(cmd: list[str], env: dict[str, str], log: Path, cwd: Path) -> subprocess.Popen[Any]:
    with log.open("w") as out:
        return subprocess.Popen(cmd, env=env, stdout=out, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL,
                                start_new_session=True, cwd=cwd)  # fmt: skip


def _ros_env(tmp: Path) -> dict[str, str]:
    env = {k: v for k, v in os.environ.items() if not k.startswith("ROS")}
    return dict(env, ROS_HOME=str(tmp / "ros_home"), ROS_LOG_DIR=str(tmp / "ros_log"))


def _results(out: Path) -> dict[str, dict[str, str]]:
    with (out / "results.csv").open() as f:
        return {row["controller"]: row for row in csv.DictReader(f)}


def _check_run(out: Path, name: str, steps: int) -> dict[str, Any]:
    m = json.loads((out / "metrics.json").read_text())
    assert m["controller"] == name and m["steps"] == steps and m["end_reason"] == "duration", m
    assert m["interrupted"] is False and m["collisions"] == 0
    assert m["distance_travelled_m"] > 3.0 and m["mean_abs_wall_error_m"] < 0.3, m  # it moved, along the wall
    rows = (out / "trace.csv").read_text().splitlines()
    assert len(rows) == steps + 1
    for png in ("trajectory.png", "speed.png", "distance_error.png"):
        assert (out / png).stat().st_size > 0
    return m


def _running(pid: int) -> bool:
    """``pid`` is a process that has not exited (a zombie has)."""
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return False
    return stat[stat.rindex(")") + 2] != "Z"


# roslaunch (roscore) starts rosmaster and rosout each in a session of its own, and a SIGINT
# while it is still starting them is not acted on: the leader ignores SIGINT, or exits
# without its child, and the child is in no process group of the leader's.
_LEADER = """
import signal, subprocess, sys, time
if sys.argv[1] == "ignores":
    signal.signal(signal.SIGINT, signal.SIG_IGN)
child = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(120)"], start_new_session=True)
print(child.pid, flush=True)
try:
    time.sleep(120)
except KeyboardInterrupt:
    pass
"""


@pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="no /proc on this system")
@pytest.mark.parametrize("sigint", ["ignores", "exits"])
def test_stop_process_group_ends_the_children_in_sessions_of_their_own(sigint: str) -> None:
    leader = subprocess.Popen([sys.executable, "-c", _LEADER, sigint], stdout=subprocess.PIPE,
                              stdin=subprocess.DEVNULL, start_new_session=True, text=True)  # fmt: skip
    assert leader.stdout is not None
    child = int(leader.stdout.readline())
    try:
        stop_process_group(leader, wait_s=1.0)
        assert leader.poll() is not None
        deadline = time.monotonic() + 5.0  # init reaps the killed child
        while _running(child) and time.monotonic() < deadline:
            time.sleep(0.05)
        assert not _running(child), f"{sigint}: the leader's child {child} is still running"
    finally:
        if _running(child):
            os.kill(child, signal.SIGKILL)
        leader.kill()
        leader.wait()
        leader.stdout.close()


# ---------------------------------------------------------------------- ROS 1
@pytest.fixture(scope="module")
def master(tmp_path_factory: pytest.TempPathFactory) -> Iterator[dict[str, str]]:
    """A roscore on a free loopback port; yields the environment that reaches it."""
    tmp = tmp_path_factory.mktemp("roscore")
    uri = f"http://127.0.0.1:{_free_port()}"
    env = dict(_ros_env(tmp), ROS_MASTER_URI=uri, ROS_IP="127.0.0.1")
    core = _popen(["roscore", "-p", uri.rsplit(":", 1)[1]], env, tmp / "roscore.log", tmp)
    try:
        deadline = time.monotonic() + 30.0
        while True:
            try:
                if xmlrpc.client.ServerProxy(uri).getSystemState("/test")[0] == 1:
                    break
            except OSError:
                pass
            assert core.poll() is None and time.monotonic() < deadline, (tmp / "roscore.log").read_text()
            time.sleep(0.1)
        yield env
    finally:
        stop_process_group(core)


@ROS1
def test_sim_ros_ros1_lockstep_drives_a_lab_node_and_writes_the_run_files(
    master: dict[str, str], tmp_path: Path
) -> None:
    out = tmp_path / "run"
    sim = _popen([sys.executable, "-m", "wallfollow.cli", "sim-ros", "--ros", "1", "--world", "scene1", "--lockstep",
                  "--duration-s", "20", "--mount", "0.05,0,0deg", "--controller-name", "lab", "--out", str(out)],
                 dict(master, **SIM_ENV), tmp_path / "sim.log", tmp_path)  # fmt: skip
    node = _popen([SYSTEM_PYTHON, str(LAB1)], master, tmp_path / "node.log", tmp_path)
    master_api = xmlrpc.client.ServerProxy(master["ROS_MASTER_URI"])
    try:
        published = {"/scan", "/odom", "/tf", "/tf_static", "/clock"}
        topics: dict[str, list[str]] = {}
        # A guard against a hang, not a speed claim: a cold, busy machine starts slowly.
        deadline = time.monotonic() + 180.0
        while sim.poll() is None and not published <= set(topics) and time.monotonic() < deadline:
            topics = {t: nodes for t, nodes in master_api.getSystemState("/test")[2][0]}
            time.sleep(0.05)
        use_sim_time = master_api.getParam("/test", "/use_sim_time")
        assert sim.wait(timeout=60.0) == 0, (tmp_path / "sim.log").read_text()[-3000:]
    finally:
        stop_process_group(sim)
        stop_process_group(node)
    assert published <= set(topics) and all(topics[t] == ["/wallfollow_sim"] for t in published), topics
    assert use_sim_time == [1, "Parameter [/use_sim_time]", True]
    m = _check_run(out, "lab", 200)
    assert m["profile_settings"]["lidar"]["mount_x_m"] == 0.05


@ROS1
def test_bench_scores_a_ros1_node_beside_our_controllers(tmp_path: Path) -> None:
    out = tmp_path / "bench"
    rc = main(["bench", "--worlds", "scene1", "--controllers", "dvw", "--seeds", "1", "--duration-s", "10",
               "--jobs", "1", "--no-progress", "--out", str(out), "--ros", "1",
               "--ros-node", f"{SYSTEM_PYTHON} {LAB1}"])  # fmt: skip
    assert rc == 0
    rows = _results(out)
    assert set(rows) == {"dvw", "ros:lab_wall_follower_ros1"}
    lab = rows["ros:lab_wall_follower_ros1"]
    assert lab["status"] == "ok" and lab["sim_path"] == "ros1" and lab["steps"] == "100", lab
    assert float(lab["distance_travelled_m"]) > 3.0 and lab["range_noise_sigma_m"] == rows["dvw"]["range_noise_sigma_m"]
    assert "ros:lab_wall_follower_ros1" in (out / "summary.md").read_text()
    assert "--ros-node" in json.loads((out / "run.json").read_text())["command"]


def _running_with(text: str) -> list[str]:
    """The command lines of the running processes that contain ``text``."""
    found = []
    for entry in os.scandir("/proc"):
        try:
            cmdline = Path(entry.path, "cmdline").read_bytes().replace(b"\0", b" ").decode()
        except (OSError, NotADirectoryError):
            continue
        if text in cmdline and entry.name.isdigit() and _running(int(entry.name)):
            found.append(cmdline)
    return found


def test_bench_reports_a_node_that_exits_at_once_as_a_failed_episode(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """The node is gone before sim-ros sees it: that episode fails with the node's
    words, the rest of the bench runs, and the episode's roscore (rosmaster, rosout)
    is gone with it although it had only just started."""
    if not _ros1_ready():
        pytest.skip("ROS 1 not available: roscore is not on PATH (install with scripts/install-ros1-debian.sh)")
    # The episode's folder, and so its ROS log folder on roscore's processes' command lines.
    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path))
    gone = tmp_path / "gone.py"
    gone.write_text("print('no lidar here')\nraise SystemExit(3)\n")
    out = tmp_path / "bench"
    rc = main(["bench", "--worlds", "scene1", "--controllers", "dvw", "--seeds", "1", "--duration-s", "1",
               "--jobs", "1", "--no-progress", "--out", str(out), "--ros-node", f"{sys.executable} {gone}"])  # fmt: skip
    assert rc == 1
    rows = _results(out)
    assert rows["dvw"]["status"] == "ok"
    bad = rows["ros:gone"]
    assert bad["status"] == "failed" and "the node exited with status 3" in bad["error"] and "no lidar here" in bad["error"]
    assert _running_with(f"{tmp_path}{os.sep}wallfollow-ros-node-") == []


# ---------------------------------------------------------------------- ROS 2
# The ROS 2 tests pick their ROS_DOMAIN_ID from a process id; in one xdist group they run one
# after another, so two of them never share a domain (test_ros2_node.py's node test too).
ROS2_DOMAIN = pytest.mark.xdist_group("ros2_domain")


def _ros2_env(tmp: Path) -> dict[str, str]:
    return dict(_ros_env(tmp), ROS_DOMAIN_ID=str(101 - os.getpid() % 50), **LOCALHOST_ENV)


@ROS2
@ROS2_DOMAIN
def test_sim_ros_ros2_lockstep_drives_a_lab_node_and_writes_the_run_files(tmp_path: Path) -> None:
    assert ROS2_PYTHON is not None
    env = _ros2_env(tmp_path)
    out = tmp_path / "run"
    sim = _popen([ROS2_PYTHON, "-m", "wallfollow.cli", "sim-ros", "--ros", "2", "--world", "scene1", "--lockstep",
                  "--duration-s", "20", "--controller-name", "lab", "--out", str(out)],
                 dict(env, **SIM_ENV), tmp_path / "sim.log", tmp_path)  # fmt: skip
    node = _popen([ROS2_PYTHON, str(LAB2)], env, tmp_path / "node.log", tmp_path)
    try:
        assert sim.wait(timeout=60.0) == 0, (tmp_path / "sim.log").read_text()[-3000:]
    finally:
        stop_process_group(sim)
        stop_process_group(node)
    _check_run(out, "lab", 200)


@ROS2
@ROS2_DOMAIN
def test_bench_scores_a_ros2_node_beside_our_controllers(tmp_path: Path) -> None:
    assert ROS2_PYTHON is not None
    out = tmp_path / "bench"
    cmd = [ROS2_PYTHON, "-m", "wallfollow.cli", "bench", "--worlds", "scene1", "--controllers", "dvw", "--seeds", "1",
           "--duration-s", "10", "--jobs", "1", "--no-progress", "--out", str(out), "--ros", "2",
           "--ros-node", f"{ROS2_PYTHON} {LAB2}"]  # fmt: skip
    done = subprocess.run(cmd, env=dict(_ros2_env(tmp_path), **SIM_ENV), capture_output=True, text=True, timeout=120,
                          stdin=subprocess.DEVNULL, cwd=tmp_path)  # fmt: skip
    assert done.returncode == 0, done.stdout[-3000:] + done.stderr[-3000:]
    lab = _results(out)["ros:lab_wall_follower_ros2"]
    assert lab["status"] == "ok" and lab["sim_path"] == "ros2" and lab["steps"] == "100", lab
    assert float(lab["distance_travelled_m"]) > 3.0
