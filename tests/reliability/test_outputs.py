"""Output folders under concurrency, kills and interrupts (``wallfollow.runs.outdir``).

The command-line cases start ``wallfollow`` in a subprocess, on small grids (three
short episodes of a Python-loop controller), and kill or interrupt it once its journal
holds a finished episode: a second writer of the same folder fails at once; a
``kill -9`` leaves no folder that looks finished and no worker process; ``--resume``
then writes the ``results.csv`` of an uninterrupted run; a ``--force`` rerun that is
killed keeps the old results; SIGINT is one line and exit status 130 for run, bench,
stress and tune.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import psutil
import pytest

import wallfollow
from wallfollow.bench.executors import SerialExecutor, map_episodes
from wallfollow.bench.grid import build_grid
from wallfollow.bench.journal import JOURNAL
from wallfollow.bench.report import results_csv_text
from wallfollow.cli import main
from wallfollow.errors import ConfigError
from wallfollow.runs.outdir import MARKER, claim, finished_run, lock_path, staging_path

SRC = str(Path(wallfollow.__file__).resolve().parents[1])
WORLD = "corridor"
CONTROLLER = "dvw-plus"  # runs on the Python loop: slow enough to interrupt mid-run
SEEDS = 3
DURATION_S = 30.0
BENCH = ["bench", "--worlds", WORLD, "--controllers", CONTROLLER, "--seeds", str(SEEDS),
         "--duration-s", f"{DURATION_S:g}", "--no-progress"]  # fmt: skip


@pytest.fixture(scope="module")
def reference_csv() -> str:
    """``results.csv`` of the grid, run uninterrupted in this process."""
    grid = build_grid([WORLD], [CONTROLLER], ["paper-sim"], list(range(SEEDS)), duration_s=DURATION_S)
    return results_csv_text(map_episodes(grid, SerialExecutor()))


def _start(args: list[str], cwd: Path) -> subprocess.Popen[str]:
    code = "import sys; from wallfollow.cli import main; sys.exit(main())"
    return subprocess.Popen(
        [sys.executable, "-X", "faulthandler", "-c", code, *args],  # a crash shows where
        cwd=cwd,
        env={**os.environ, "PYTHONPATH": SRC},
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )


def _wait_for(condition, proc: subprocess.Popen[str], timeout_s: float = 120.0) -> None:
    t_end = time.monotonic() + timeout_s
    while not condition():
        if proc.poll() is not None:
            pytest.fail(f"finished before the condition held: {proc.communicate()}")
        if time.monotonic() > t_end:
            proc.kill()
            pytest.fail("timed out")
        time.sleep(0.02)


def _journal_lines(out: Path) -> int:
    try:
        return len((staging_path(out) / JOURNAL).read_text(encoding="utf-8").splitlines())
    except FileNotFoundError:
        return 0


def _one_episode_done(out: Path):
    return lambda: _journal_lines(out) >= 2  # the header and one episode


def test_a_second_writer_fails_at_once_and_an_interrupt_keeps_the_episodes_for_resume(
    tmp_path: Path, reference_csv: str, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "bench"
    proc = _start([*BENCH, "--jobs", "1", "--out", str(out)], tmp_path)
    _wait_for(_one_episode_done(out), proc)

    t0 = time.monotonic()
    assert main([*BENCH, "--jobs", "1", "--out", str(out)]) == 2
    assert time.monotonic() - t0 < 10.0
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "being written by another wallfollow process" in err and str(out) in err

    proc.send_signal(signal.SIGINT)
    _, stderr = proc.communicate(timeout=60)
    assert proc.returncode == 130
    lines = stderr.strip().splitlines()
    assert len(lines) == 2 and lines[0].startswith("wallfollow bench: 3 episodes"), stderr
    assert lines[1].startswith("wallfollow bench: interrupted;") and "--resume" in lines[1]
    assert not out.exists() and _journal_lines(out) >= 2

    assert main([*BENCH, "--jobs", "1", "--out", str(out)]) == 2  # the unfinished run is not thrown away
    assert "--resume" in capsys.readouterr().err
    assert main([*BENCH, "--jobs", "1", "--out", str(out), "--resume"]) == 0
    assert (out / "results.csv").read_text() == reference_csv
    assert finished_run(out) is not None
    assert not staging_path(out).exists() and not lock_path(out).exists()


def test_kill_9_leaves_no_finished_folder_nor_workers_and_resume_gives_the_same_results(
    tmp_path: Path, reference_csv: str
) -> None:
    out = tmp_path / "bench"
    proc = _start([*BENCH, "--jobs", "2", "--out", str(out)], tmp_path)
    _wait_for(_one_episode_done(out), proc)
    workers = psutil.Process(proc.pid).children(recursive=True)
    assert workers  # the pool's processes
    proc.kill()
    proc.wait(timeout=30)
    _, alive = psutil.wait_procs(workers, timeout=10)
    assert not alive, f"workers outlived their parent: {alive}"

    assert not out.exists() and finished_run(staging_path(out)) is None
    resumed = _start([*BENCH, "--jobs", "2", "--out", str(out), "--resume"], tmp_path)
    _, stderr = resumed.communicate(timeout=300)
    assert resumed.returncode == 0, stderr
    assert "kept from the unfinished run" in stderr
    assert (out / "results.csv").read_text() == reference_csv
    assert sorted(p.name for p in out.iterdir()) == [MARKER, "results.csv", "run.json", "summary.md", "summary.png"]


def test_a_killed_force_rerun_keeps_the_old_results(tmp_path: Path, reference_csv: str) -> None:
    out = tmp_path / "bench"
    old = [*BENCH[:5], "--seeds", "1", *BENCH[7:], "--jobs", "1", "--out", str(out)]
    assert main(old) == 0
    (out / "notes.txt").write_text("mine")
    before = {p.name: p.read_bytes() for p in out.iterdir()}

    proc = _start([*BENCH, "--jobs", "1", "--out", str(out), "--force"], tmp_path)
    _wait_for(_one_episode_done(out), proc)
    proc.kill()
    proc.wait(timeout=30)
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before  # the old, finished run

    assert main([*BENCH, "--jobs", "1", "--out", str(out), "--force", "--resume"]) == 0
    assert (out / "results.csv").read_text() == reference_csv
    assert (out / "notes.txt").read_text() == "mine"
    assert finished_run(out)["command"].startswith("wallfollow bench --worlds corridor")


@pytest.mark.parametrize(
    ("args", "started"),
    [
        (["run", "--world", WORLD, "--controller", CONTROLLER, "--duration-s", "3000", "--no-plots"], "staging"),
        (["stress", "--world", WORLD, "--controllers", CONTROLLER, "--fault", "noise", "--levels", "0", "0.1",
          "--seeds", "2", "--duration-s", "30", "--jobs", "1", "--no-progress"], "journal"),
        (["tune", "--worlds", WORLD, "--trials", "50", "--duration-s", "30", "--jobs", "1"], "study"),
    ],
    ids=["run", "stress", "tune"],
)  # fmt: skip
def test_sigint_is_one_line_and_exit_130(tmp_path: Path, args: list[str], started: str) -> None:
    if args[0] == "tune":
        pytest.importorskip("optuna")
    out = tmp_path / "out"
    proc = _start([*args, "--out", str(out), *(["--no-progress"] if args[0] == "run" else [])], tmp_path)
    condition = {
        "staging": lambda: staging_path(out).is_dir(),
        "journal": _one_episode_done(out),
        "study": lambda: (out / "study.db").is_file(),
    }[started]
    _wait_for(condition, proc)
    time.sleep(0.2)
    proc.send_signal(signal.SIGINT)
    _, stderr = proc.communicate(timeout=60)
    assert proc.returncode == 130, stderr
    lines = [line for line in stderr.strip().splitlines() if not line.startswith("wallfollow stress: noise,")]
    assert len(lines) == 1 and "interrupted" in lines[0] and "Traceback" not in stderr, stderr
    assert finished_run(out) is None
    assert not lock_path(out).exists()
    if args[0] == "stress":  # its finished episodes are kept: the resumed sweep is the uninterrupted one
        assert main([*args, "--out", str(out), "--resume"]) == 0
        assert main([*args, "--out", str(tmp_path / "whole")]) == 0
        assert (out / "episodes.csv").read_text() == (tmp_path / "whole" / "episodes.csv").read_text()
        assert (out / "stress.csv").read_text() == (tmp_path / "whole" / "stress.csv").read_text()


# ------------------------------------------------------------------- the folder itself
def test_a_claimed_folder_refuses_a_second_claim(tmp_path: Path) -> None:
    out = tmp_path / "o"
    with claim(out, force=False, ours=("a.txt",), what="test") as folder:
        with pytest.raises(ConfigError, match="being written by another wallfollow process"):
            claim(out, force=True, ours=("a.txt",), what="test")
        (folder.staging / "a.txt").write_text("new")
        folder.commit({"command": "test"})
    assert (out / "a.txt").read_text() == "new" and finished_run(out)["command"] == "test"
    with claim(out, force=True, ours=("a.txt",), what="test"):  # free again
        pass


def test_force_keeps_the_users_files_and_drops_the_commands_stale_ones(tmp_path: Path) -> None:
    out = tmp_path / "o"
    out.mkdir()
    (out / "a.txt").write_text("old")
    (out / "b.txt").write_text("stale")
    (out / "notes.txt").write_text("mine")
    with pytest.raises(ConfigError, match="not empty; pass --force"):
        claim(out, force=False, ours=("a.txt", "b.txt"), what="test")
    with claim(out, force=True, ours=("a.txt", "b.txt"), what="test") as folder:
        (folder.staging / "a.txt").write_text("new")
        assert (out / "a.txt").read_text() == "old"  # untouched until the commit
        folder.commit({"command": "test"})
    assert sorted(p.name for p in out.iterdir()) == [MARKER, "a.txt", "notes.txt"]
    assert (out / "a.txt").read_text() == "new" and (out / "notes.txt").read_text() == "mine"


def test_an_unfinished_run_is_discarded_only_when_the_command_cannot_resume(tmp_path: Path) -> None:
    out = tmp_path / "o"
    with claim(out, force=False, ours=(), what="test", resume=False) as folder:
        (folder.staging / "journal").write_text("x")
    assert not out.exists() and (staging_path(out) / "journal").exists()  # kept for --resume
    with pytest.raises(ConfigError, match="unfinished run"):
        claim(out, force=False, ours=(), what="test", resume=False)
    with claim(out, force=False, ours=(), what="test", resume=True) as folder:
        assert folder.resumed and (folder.staging / "journal").exists()
    with claim(out, force=False, ours=(), what="test") as folder:  # a command without --resume
        assert not folder.resumed and not any(folder.staging.iterdir())
    assert not staging_path(out).exists()  # not committed: its staging goes with it


def test_a_commit_killed_between_its_renames_is_repaired_by_the_next_claim(tmp_path: Path) -> None:
    out = tmp_path / "o"
    aside = tmp_path / ".o.replaced"
    aside.mkdir()  # the old folder, renamed aside; the new one not yet in place
    (aside / "a.txt").write_text("old")
    (aside / "notes.txt").write_text("mine")
    with claim(out, force=True, ours=("a.txt",), what="test"):
        assert (out / "a.txt").read_text() == "old" and not aside.exists()
    # ... and when the new folder was in place already, the user's files join it.
    aside.mkdir()
    (aside / "notes2.txt").write_text("mine too")
    with claim(out, force=True, ours=("a.txt",), what="test"):
        assert (out / "notes2.txt").read_text() == "mine too" and not aside.exists()
    assert (out / "notes.txt").read_text() == "mine"


def test_resume_of_a_finished_run_is_refused(tmp_path: Path) -> None:
    out = tmp_path / "o"
    with claim(out, force=False, ours=("a.txt",), what="test", resume=False) as folder:
        (folder.staging / "a.txt").write_text("x")
        folder.commit({"command": "test"})
    with pytest.raises(ConfigError, match="holds a finished run; nothing to resume"):
        claim(out, force=False, ours=("a.txt",), what="test", resume=True)
