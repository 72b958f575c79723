"""The benchmark on real episodes: a tiny grid (2 worlds x 2 controllers x 2 seeds x 5 s).

Serial, a two-process pool and a Dask LocalCluster must write byte-identical
``results.csv``; a failing episode is reported and the rest complete; ``wallfollow
bench`` works in-process through ``main``.
"""

from __future__ import annotations

import csv
import io
import json
import math
from collections.abc import Iterator
from pathlib import Path
from types import MappingProxyType

import pytest

from wallfollow import Command
from wallfollow.bench.engine import BENCH_RANGE_NOISE_SIGMA_M, bench_noise_sigma_m, resolve_spec
from wallfollow.bench.executors import (
    DaskEpisodeExecutor,
    ProcessPoolEpisodeExecutor,
    SerialExecutor,
    map_episodes,
)
from wallfollow.bench.grid import EpisodeSpec, build_grid
from wallfollow.bench.report import results_csv_text
from wallfollow.cli import main
from wallfollow.control import registry
from wallfollow.runs.profiles import get_profile
from wallfollow.sim.world_loader import list_worlds

WORLDS = tuple(name for name, _ in list_worlds())[:2]
CONTROLLERS = ("dvw", "two-beam-pd")
DURATION_S = 5.0


def _tiny_grid() -> tuple[EpisodeSpec, ...]:
    return build_grid(WORLDS, CONTROLLERS, ["paper-sim"], [0, 1], duration_s=DURATION_S)


@pytest.fixture(scope="module")
def serial_csv() -> str:
    return results_csv_text(map_episodes(_tiny_grid(), SerialExecutor()))


@pytest.fixture(scope="module")
def dask_executor() -> Iterator[DaskEpisodeExecutor]:
    pytest.importorskip("distributed")
    with DaskEpisodeExecutor.local(2) as ex:
        yield ex


def _rows(text: str) -> list[dict[str, str]]:
    return list(csv.DictReader(io.StringIO(text)))


def test_tiny_grid_runs_real_episodes(serial_csv: str) -> None:
    assert len(WORLDS) == 2
    rows = _rows(serial_csv)
    assert len(rows) == 8 and all(r["status"] == "ok" for r in rows)
    assert [(r["world"], r["controller"], r["seed"]) for r in rows[:3]] == [
        (WORLDS[0], "dvw", "0"),
        (WORLDS[0], "dvw", "1"),
        (WORLDS[0], "two-beam-pd", "0"),
    ]
    for r in rows:
        assert float(r["range_noise_sigma_m"]) == BENCH_RANGE_NOISE_SIGMA_M
        assert float(r["duration_s"]) <= DURATION_S + 1e-9
        assert int(r["steps"]) > 0 and float(r["mean_speed_mps"]) > 0.0
    # The fast path for dvw and the baselines alike.
    assert {r["sim_path"] for r in rows} == {"fast"}
    # Range noise is on, so the two seeds are two different episodes.
    by_seed = {r["seed"]: r for r in rows if r["world"] == WORLDS[0] and r["controller"] == "dvw"}
    assert by_seed["0"]["mean_abs_wall_error_m"] != by_seed["1"]["mean_abs_wall_error_m"]


def test_process_pool_gives_the_same_results(serial_csv: str) -> None:
    records = list(map_episodes(_tiny_grid(), ProcessPoolEpisodeExecutor(2)))
    assert results_csv_text(records) == serial_csv


def test_dask_local_cluster_gives_the_same_results(serial_csv: str, dask_executor: DaskEpisodeExecutor) -> None:
    info = dask_executor.client.scheduler_info()
    addresses = [info["address"], *info["workers"]]
    assert len(addresses) == 3 and all(a.startswith("tcp://127.0.0.1:") for a in addresses)  # loopback only
    records = list(map_episodes(_tiny_grid(), dask_executor))
    assert results_csv_text(records) == serial_csv


def test_missing_world_fails_its_episodes_and_the_rest_complete(tmp_path: Path) -> None:
    missing = str(tmp_path / "nowhere.yaml")
    specs = build_grid([WORLDS[0], missing], ["dvw"], ["paper-sim"], [0, 1], duration_s=2.0)
    records = sorted(map_episodes(specs, ProcessPoolEpisodeExecutor(2)), key=lambda r: r.spec.index)
    assert [r.ok for r in records] == [True, True, False, False]
    for r in records[2:]:
        assert r.spec.world == missing and r.spec.controller == "dvw"
        assert "nowhere.yaml" in (r.error or "")


class _Exploding:
    """A controller that raises on its 5th step."""

    def __init__(self) -> None:
        self.steps = 0

    def reset(self) -> None:
        self.steps = 0

    def compute_command(self, scan: object) -> Command:
        self.steps += 1
        if self.steps == 5:
            raise ZeroDivisionError("the controller divided by zero")
        return Command.from_v_w(0.2, 0.0, 0.3, "follow")


def test_a_controller_that_raises_is_reported(monkeypatch: pytest.MonkeyPatch) -> None:
    spec = registry.ControllerSpec("explodes", "raises on step 5", lambda **_: _Exploding())
    monkeypatch.setattr(registry, "CONTROLLERS", MappingProxyType({**registry.CONTROLLERS, "explodes": spec}))
    specs = build_grid([WORLDS[0]], ["explodes", "dvw"], ["paper-sim"], [0], duration_s=2.0)
    records = sorted(map_episodes(specs, SerialExecutor()), key=lambda r: r.spec.index)
    assert not records[0].ok and records[1].ok
    assert records[0].error == "ZeroDivisionError: the controller divided by zero"
    assert records[0].spec.controller == "explodes" and records[0].spec.seed == 0


def test_bench_noise() -> None:
    def spec(profile: str, sigma: float | None) -> EpisodeSpec:
        return EpisodeSpec(0, "corridor", "dvw", profile, 0, 1.0, sigma)

    assert bench_noise_sigma_m(spec("paper-sim", None)) == BENCH_RANGE_NOISE_SIGMA_M
    assert bench_noise_sigma_m(spec("paper-robot", None)) == 0.02  # keeps its own
    assert bench_noise_sigma_m(spec("paper-sim", 0.0)) == 0.0
    robot = resolve_spec(spec("paper-robot", 0.05)).profile
    assert robot.lidar.noise_sigma_m == 0.05 and robot.name == "paper-robot"
    assert resolve_spec(spec("paper-robot", None)).profile.description == get_profile("paper-robot").description
    assert resolve_spec(spec("paper-sim", None)).profile.description.endswith("; range noise sigma 0.01 m (bench)")


# ------------------------------------------------------------------------- the CLI
def _bench_args(out: Path, *extra: str) -> list[str]:
    return [
        "bench",
        "--worlds", *WORLDS,
        "--controllers", *CONTROLLERS,
        "--seeds", "2",
        "--duration-s", str(DURATION_S),
        "--out", str(out),
        "--no-progress",
        *extra,
    ]  # fmt: skip


def test_cli_bench_writes_results_and_summary(
    tmp_path: Path, serial_csv: str, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "bench"
    assert main(_bench_args(out, "--jobs", "1")) == 0
    printed = capsys.readouterr().out
    assert (out / "results.csv").read_text() == serial_csv
    md = (out / "summary.md").read_text()
    for world in WORLDS:
        assert f"## {world}" in md and world in printed
    assert md.count("| controller | episodes | mean speed [m/s] |") == 3  # pooled + 2 worlds
    for c in CONTROLLERS:
        assert md.count(f"\n| {c} | 2/2 | ") == 2
        assert md.count(f"\n| {c} | 4/4 | ") == 1
    assert "Failed episodes" not in md and not (out / "failures.txt").exists()
    assert (out / "summary.png").read_bytes()[:4] == b"\x89PNG"
    info = json.loads((out / "run.json").read_text())
    total_steps = sum(int(r["steps"]) for r in _rows(serial_csv))
    assert info["episodes"] == 8 and info["failed"] == 0 and info["simulated_steps"] == total_steps
    assert info["steps_per_s"] > 0 and math.isfinite(info["wall_time_s"])
    assert "steps/s" in printed
    assert info["command"].startswith("wallfollow bench --worlds")


def test_cli_bench_never_overwrites_without_force(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "bench"
    out.mkdir()
    (out / "notes.txt").write_text("mine")
    args = _bench_args(out, "--jobs", "1", "--seeds", "1", "--duration-s", "1")
    assert main(args) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "--force" in err and "--out" in err
    assert sorted(p.name for p in out.iterdir()) == ["notes.txt"]
    assert main([*args, "--force"]) == 0
    assert (out / "notes.txt").read_text() == "mine"  # --force replaces only the bench files
    assert (out / "results.csv").exists()


@pytest.mark.parametrize(
    ("extra", "needle"),
    [
        (["--controllers", "dvw", "nope"], "unknown controller 'nope'"),
        (["--profiles", "paper-moon"], "unknown profile 'paper-moon'"),
        (["--worlds", "no-such-world"], "no-such-world"),
        (["--seeds", "0"], "--seeds"),
        (["--duration-s", "-1"], "--duration-s"),
        (["--range-noise-m", "-0.1"], "--range-noise-m"),
        (["--jobs", "0"], "--jobs"),
        (["--scheduler", "somewhere:8786"], "--scheduler"),
    ],
)
def test_cli_bench_bad_input_is_one_line_and_exit_2(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], extra: list[str], needle: str
) -> None:
    out = tmp_path / "bench"
    assert main([*_bench_args(out, "--jobs", "1"), *extra]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("wallfollow: error:") and err.count("\n") == 0 and needle in err
    assert not out.exists()


def test_cli_bench_reports_failed_episodes(tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]) -> None:
    spec = registry.ControllerSpec("explodes", "raises on step 5", lambda **_: _Exploding())
    monkeypatch.setattr(registry, "CONTROLLERS", MappingProxyType({**registry.CONTROLLERS, "explodes": spec}))
    out = tmp_path / "bench"
    args = ["bench", "--worlds", WORLDS[0], "--controllers", "explodes", "dvw", "--seeds", "1",
            "--duration-s", "2", "--jobs", "1", "--out", str(out), "--no-progress"]  # fmt: skip
    assert main(args) == 1
    captured = capsys.readouterr()
    assert f"{WORLDS[0]} / explodes / paper-sim / seed 0" in captured.err + captured.out
    rows = _rows((out / "results.csv").read_text())
    assert [r["status"] for r in rows] == ["failed", "ok"]
    assert "ZeroDivisionError" in (out / "failures.txt").read_text()
    assert "## Failed episodes (1)" in (out / "summary.md").read_text()


def test_bench_numbers_do_not_depend_on_the_sim_path() -> None:
    """DVW runs on the compiled path in the bench; the plain loop gives the same metrics."""
    from wallfollow.bench.engine import run_episode_spec
    from wallfollow.runs.episode import run

    spec = EpisodeSpec(0, WORLDS[0], "dvw", "paper-sim", 3, 20.0, None)
    fast = run_episode_spec(spec)
    loop = run(resolve_spec(spec), engine="loop")
    assert fast.sim_path == "fast" and loop.trace.sim_path == "plain"
    assert fast.steps == len(loop.trace.t_s)
    expected = {**loop.metrics, "range_noise_sigma_m": BENCH_RANGE_NOISE_SIGMA_M}
    assert list(fast.metrics) == list(expected)
    for key, value in expected.items():
        # The simulator pins fast == plain to 1e-9 (floating-point order may differ).
        if isinstance(value, float):
            assert fast.metrics[key] == pytest.approx(value, rel=1e-9, abs=1e-9), key
        else:
            assert fast.metrics[key] == value, key


def test_cli_bench_on_a_running_scheduler(
    tmp_path: Path, serial_csv: str, dask_executor: DaskEpisodeExecutor
) -> None:
    """``--scheduler tcp://...`` connects to an existing cluster (here the module's
    LocalCluster, through its address) and gives the same results."""
    address = dask_executor.client.scheduler.address
    out = tmp_path / "bench"
    assert main(_bench_args(out, "--scheduler", address)) == 0
    assert (out / "results.csv").read_text() == serial_csv
    info = json.loads((out / "run.json").read_text())
    assert info["executor"] == f"Dask scheduler {address}, 2 workers"
