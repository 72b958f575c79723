"""The ROS install scripts that .ci/run calls: on CI (CI set) they fail when they cannot
install, so CI cannot go green by skipping the ROS tests; elsewhere they say why and exit
0. Each failure is staged, not real: a PATH without apt-get or Python, a stand-in
apt-get that fails or installs nothing, a stand-in venv whose Python cannot run pip."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
ROS1 = ROOT / "scripts" / "install-ros1-debian.sh"
ROS2 = ROOT / "scripts" / "install-ros2-pip.sh"
ON_CI = {"CI": "true"}
OFF_CI = {"CI": ""}


def _bin(tmp_path: Path, *tools: str, fakes: dict[str, str] | None = None) -> Path:
    """A PATH directory with only ``tools`` (links to the real ones) and ``fakes``
    (name -> shell script body)."""
    d = tmp_path / "bin"
    d.mkdir()
    for tool in tools:
        real = shutil.which(tool)
        assert real is not None, tool
        (d / tool).symlink_to(real)
    for name, body in (fakes or {}).items():
        (d / name).write_text(f"#!/bin/sh\n{body}\n", encoding="utf-8")
        (d / name).chmod(0o755)
    return d


def _run(script: Path, path: Path, env: dict[str, str], *, prefix: tuple[str, ...] = ()) -> subprocess.CompletedProcess[str]:
    base = {k: v for k, v in os.environ.items() if k not in ("CI", "WALLFOLLOW_ROS2_VENV")}
    return subprocess.run([*prefix, "/bin/sh", str(script)], env={**base, **env, "PATH": str(path)},
                          capture_output=True, text=True, timeout=60, stdin=subprocess.DEVNULL)  # fmt: skip


def _as_root_on_debian() -> bool:
    return os.geteuid() == 0 and Path("/etc/debian_version").is_file()


# ---------------------------------------------------------------------- ROS 1
def test_ros1_without_apt_get_fails_on_ci_and_skips_elsewhere(tmp_path: Path) -> None:
    path = _bin(tmp_path, "id")  # no apt-get, no roscore: "not a Debian system"
    ci = _run(ROS1, path, ON_CI)
    assert ci.returncode == 1 and "CI needs ROS 1" in ci.stderr, ci.stdout + ci.stderr
    dev = _run(ROS1, path, OFF_CI)
    assert dev.returncode == 0 and "skipping" in dev.stdout, dev.stdout + dev.stderr
    assert _run(ROS1, path, {"CI": "false"}).returncode == 0


def test_ros1_as_a_plain_user_fails_on_ci_and_skips_elsewhere(tmp_path: Path) -> None:
    path = _bin(tmp_path, "id", fakes={"apt-get": "echo apt-get must not run >&2; exit 100"})
    prefix: tuple[str, ...] = ()
    if os.geteuid() == 0:
        setpriv = shutil.which("setpriv")
        if setpriv is None:
            pytest.skip("running as root and setpriv (util-linux) is missing to drop to a plain user")
        prefix = (setpriv, "--reuid=65534", "--regid=65534", "--clear-groups")
    ci = _run(ROS1, path, ON_CI, prefix=prefix)
    assert ci.returncode == 1 and "CI needs ROS 1" in ci.stderr, ci.stdout + ci.stderr
    dev = _run(ROS1, path, OFF_CI, prefix=prefix)
    assert dev.returncode == 0 and "skipping" in dev.stdout, dev.stdout + dev.stderr
    assert "apt-get must not run" not in ci.stderr + dev.stderr


@pytest.mark.skipif(not _as_root_on_debian(), reason="the apt-get path runs only as root on Debian")
@pytest.mark.parametrize(
    ("apt_get", "message"),
    [
        ('[ "$1" = update ] && { echo "E: could not reach the package index" >&2; exit 100; }; exit 0',
         "apt-get update failed"),
        ('[ "$1" = install ] && { echo "E: unable to locate package" >&2; exit 100; }; exit 0',
         "apt-get install failed"),
        ("exit 0", "still does not import"),  # "installs" nothing
    ],
    ids=["update-fails", "install-fails", "installs-nothing"],
)  # fmt: skip
def test_ros1_failed_apt_get_fails_on_ci_and_off_it(tmp_path: Path, apt_get: str, message: str) -> None:
    path = _bin(tmp_path, "id", fakes={"apt-get": apt_get})
    for env in (ON_CI, OFF_CI):  # root on Debian asked to install: a failure is a failure
        out = _run(ROS1, path, env)
        assert out.returncode == 1 and message in out.stderr, out.stdout + out.stderr


# ---------------------------------------------------------------------- ROS 2
def _broken_venv(tmp_path: Path) -> Path:
    """A venv whose Python fails at everything: pip cannot install, rclpy cannot import."""
    venv = tmp_path / "ros2venv"
    (venv / "bin").mkdir(parents=True)
    (venv / "bin" / "python").write_text("#!/bin/sh\necho 'no package index here' >&2\nexit 1\n")
    (venv / "bin" / "python").chmod(0o755)
    return venv


def test_ros2_failed_pip_install_fails_on_ci_and_skips_elsewhere(tmp_path: Path) -> None:
    path = _bin(tmp_path, "dirname", "touch", fakes={"python3": f'exec {sys.executable} "$@"'})
    venv = {"WALLFOLLOW_ROS2_VENV": str(_broken_venv(tmp_path))}
    ci = _run(ROS2, path, {**ON_CI, **venv})
    assert ci.returncode == 1 and "could not install a working rclpy" in ci.stderr, ci.stdout + ci.stderr
    assert "CI needs rclpy" in ci.stderr
    dev = _run(ROS2, path, {**OFF_CI, **venv})
    assert dev.returncode == 0 and "skipping" in dev.stdout, dev.stdout + dev.stderr
    assert not (tmp_path / "ros2venv" / ".installed-ros2").exists()


def test_ros2_without_python_fails_on_ci_and_skips_elsewhere(tmp_path: Path) -> None:
    path = _bin(tmp_path, "dirname")
    venv = {"WALLFOLLOW_ROS2_VENV": str(tmp_path / "none")}
    ci = _run(ROS2, path, {**ON_CI, **venv})
    assert ci.returncode == 1 and "no Python >= 3.10" in ci.stderr, ci.stdout + ci.stderr
    dev = _run(ROS2, path, {**OFF_CI, **venv})
    assert dev.returncode == 0 and "no Python >= 3.10" in dev.stdout, dev.stdout + dev.stderr
