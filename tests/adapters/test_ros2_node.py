"""The ROS 2 node's thin rclpy layer, and what both nodes promise without ROS.

The node's decisions are tested in ``test_node_logic.py`` and ``test_ros_params.py``. Here: importing the nodes
imports no ROS, running them without ROS fails with one clear line, and (wherever rclpy
imports) the real rclpy node turns scans into twists, zeroes them when the scans stop,
and sends a zero on shutdown.
"""

from __future__ import annotations

import array
import importlib.util
import json
import os
import shutil
import subprocess
import sys
from pathlib import Path
from types import SimpleNamespace
from typing import Any

import pytest

from wallfollow.adapters.ros2 import parameter_values


def _run(code: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)


def test_importing_the_nodes_imports_no_ros() -> None:
    out = _run(
        "import sys, wallfollow, wallfollow.ros1, wallfollow.ros2, wallfollow.adapters.node_logic\n"
        "bad = sorted(m for m in sys.modules if m.split('.')[0] in "
        "('rospy', 'rclpy', 'genpy', 'rosgraph', 'sensor_msgs', 'geometry_msgs'))\n"
        "print(bad)"
    )
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "[]"


def test_import_wallfollow_does_not_import_the_adapters() -> None:
    out = _run("import sys, wallfollow; print(sorted(m for m in sys.modules if m.startswith('wallfollow.adapters')))")
    assert out.returncode == 0 and out.stdout.strip() == "[]", out.stdout + out.stderr


@pytest.mark.parametrize("module, ros", [("wallfollow.ros2", "rclpy"), ("wallfollow.ros1", "rospy")])
def test_running_a_node_without_ros_fails_with_one_clear_line(module: str, ros: str) -> None:
    if importlib.util.find_spec(ros) is not None:
        pytest.skip(f"{ros} imports in this Python, so the node would start")
    out = subprocess.run([sys.executable, "-m", module], capture_output=True, text=True, timeout=60)
    assert out.returncode == 2
    assert "cannot import ROS" in out.stderr and "Traceback" not in out.stderr
    assert "pip" in out.stderr  # says why pip cannot fix it


def test_parameter_values_unwraps_rclpy_parameters() -> None:
    params = {
        "kp_theta": SimpleNamespace(value=0.4),
        "wall_beam_angles_deg": SimpleNamespace(value=array.array("d", [0.0, -90.0])),
        "side": SimpleNamespace(value="left"),
        "use_sim_time": SimpleNamespace(value=False),
    }
    assert parameter_values(params) == {
        "kp_theta": 0.4, "wall_beam_angles_deg": [0.0, -90.0], "side": "left", "use_sim_time": False,
    }


# ---------------------------------------------------------------------- with rclpy
ROOT = Path(__file__).resolve().parents[2]
CHECK = Path(__file__).with_name("ros2_node_check.py")
LOCALHOST_ENV = {"ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST", "ROS_LOCALHOST_ONLY": "1"}


def _ros2_python() -> str | None:
    """A Python that imports rclpy: this one, or the venv of scripts/install-ros2-pip.sh."""
    if importlib.util.find_spec("rclpy") is not None:
        return sys.executable
    venv = Path(os.environ.get("WALLFOLLOW_ROS2_VENV", ROOT / ".venv" / "ros2"))
    if not venv.is_absolute():
        venv = ROOT / venv
    python = venv / "bin" / "python"
    if not python.exists():
        return None
    probe = subprocess.run([str(python), "-c", "import rclpy, sensor_msgs.msg"], capture_output=True, timeout=60)
    return str(python) if probe.returncode == 0 else None


def _netns_prefix() -> list[str]:
    """Run in a fresh network namespace (only loopback) where we may: DDS discovery then
    cannot reach any other machine, whatever the middleware's defaults."""
    unshare = shutil.which("unshare")
    if unshare is None or os.geteuid() != 0:
        return []
    ok = subprocess.run([unshare, "--net", "true"], capture_output=True, timeout=10).returncode == 0
    return [unshare, "--net", "sh", "-c", 'ip link set lo up && exec "$0" "$@"'] if ok else []


ROS2_PYTHON = _ros2_python()


@pytest.mark.skipif(
    ROS2_PYTHON is None,
    reason="no Python here imports rclpy (it is not in the dev venv): source a ROS 2 install, or run "
    "scripts/install-ros2-pip.sh to get PyPI's ros-* wheels in .venv/ros2; the node's logic is "
    "covered by test_node_logic.py either way",
)
@pytest.mark.xdist_group("ros2_domain")  # its ROS_DOMAIN_ID is test_sim_ros.py's ROS 2 tests' too
def test_rclpy_node_follows_zeroes_on_timeout_and_on_shutdown(tmp_path: Path) -> None:
    env = dict(os.environ, ROS_LOG_DIR=str(tmp_path / "log"), ROS_HOME=str(tmp_path), **LOCALHOST_ENV)
    env["ROS_DOMAIN_ID"] = str(1 + os.getpid() % 100)  # no crosstalk with a parallel run
    out = subprocess.run(
        [*_netns_prefix(), str(ROS2_PYTHON), str(CHECK)], env=env, capture_output=True, text=True,
        timeout=90, stdin=subprocess.DEVNULL, cwd=tmp_path,
    )
    assert out.returncode == 0, out.stdout[-3000:] + out.stderr[-3000:]
    res = json.loads(out.stdout.strip().splitlines()[-1])
    cmds = res["cmds"]

    def zero(c: list[Any]) -> bool:
        return c[1] == 0.0 and c[2] == 0.0

    # Scans in -> twists out: a wall 0.9 m to the right, 0.1 m too far -> forward, turning right.
    drive = [c for c in cmds if c[3] == "drive" and not zero(c)]
    assert len(drive) >= 10, cmds[:20]
    assert all(0.0 < c[1] <= 1.0 and c[2] < 0.0 for c in drive)
    assert res["markers"].get("virtual_wall", 0) >= 10 and res["markers"].get("wall_points", 0) >= 10
    diag = res["drive_diagnostic"]
    assert diag["mode"] == "follow" and int(diag["N"]) >= 2 and abs(float(diag["d_m"]) - 0.9) < 1e-3, diag
    # Scans stop -> zero within 0.5 s of the 0.5 s timeout, and zero until they return.
    t_last = res["last_scan_t"]
    silence = [c for c in cmds if c[3] == "silence" and c[0] > t_last]
    zeros = [c for c in silence if zero(c)]
    assert zeros and zeros[0][0] - t_last <= 0.5 + 0.5, silence[:5]
    assert all(zero(c) for c in silence if c[0] >= zeros[0][0])
    assert "timeout" in res["silence_modes"]
    assert any(not zero(c) for c in cmds if c[3] == "resume")
    # SIGINT -> a zero twist is the node's last word, and it exits cleanly.
    assert res["node_rc"] == 0, res["node_output"]
    assert cmds[-1][3] == "shutdown" and zero(cmds[-1]), cmds[-5:]
    assert "Traceback" not in res["node_output"], res["node_output"]
    # A misspelt parameter: status 2 and one line naming it.
    assert res["bad_rc"] == 2, res["bad_output"]
    assert "kp_thta: unknown parameter; valid names:" in res["bad_output"] and "Traceback" not in res["bad_output"]


def test_the_ros2_launch_file_runs_the_packaged_node_with_its_params(monkeypatch: pytest.MonkeyPatch) -> None:
    """``launch`` and ``launch_ros`` are not on PyPI, so stand-ins record what the launch file asks for."""
    import runpy
    import types

    class Rec:
        def __init__(self, *args: Any, **kwargs: Any) -> None:
            self.args, self.kwargs = args, kwargs

    class LaunchConfiguration(Rec):
        pass

    package = ROOT / "ros" / "wallfollow_ros2"
    modules = {name: types.ModuleType(name) for name in (
        "launch", "launch.actions", "launch.substitutions", "launch_ros", "launch_ros.actions",
        "ament_index_python", "ament_index_python.packages")}
    modules["launch"].LaunchDescription = Rec  # type: ignore[attr-defined]
    modules["launch.actions"].DeclareLaunchArgument = Rec  # type: ignore[attr-defined]
    modules["launch.substitutions"].LaunchConfiguration = LaunchConfiguration  # type: ignore[attr-defined]
    modules["launch_ros.actions"].Node = Rec  # type: ignore[attr-defined]
    # The source tree stands in for the installed share/ directory (same layout).
    modules["ament_index_python.packages"].get_package_share_directory = (  # type: ignore[attr-defined]
        lambda name: str(package) if name == "wallfollow_ros2" else pytest.fail(name))
    for name, mod in modules.items():
        monkeypatch.setitem(sys.modules, name, mod)
    desc = runpy.run_path(str(package / "launch" / "wallfollow.launch.py"))["generate_launch_description"]()
    (entities,) = desc.args
    declared = {e.args[0]: e.kwargs["default_value"] for e in entities if "default_value" in e.kwargs}
    assert Path(declared["params_file"]) == package / "config" / "params.yaml"
    assert Path(declared["params_file"]).exists()
    (node,) = [e for e in entities if "executable" in e.kwargs]
    kw = node.kwargs
    assert (kw["package"], kw["executable"], kw["name"]) == ("wallfollow_ros2", "wallfollow_node", "wallfollow")
    (params,) = kw["parameters"]
    assert isinstance(params, LaunchConfiguration) and params.args == ("params_file",)
    assert [(a, b.args) for a, b in kw["remappings"]] == [("scan", ("scan",)), ("cmd_vel", ("cmd_vel",))]
    # setup.py installs that executable as the node's entry point.
    assert "wallfollow_node = wallfollow.ros2:main" in (package / "setup.py").read_text()
