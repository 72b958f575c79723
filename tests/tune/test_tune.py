"""wallfollow tune: objective, resumable study, outputs, CLI (real episodes on pillar)."""

from __future__ import annotations

import csv
import math
from pathlib import Path

import pytest

pytest.importorskip("optuna")

from wallfollow.bench.engine import EpisodeRecord
from wallfollow.bench.grid import EpisodeSpec
from wallfollow.cli import main
from wallfollow.errors import ConfigError
from wallfollow.runs.profiles import get_profile
from wallfollow.tune import run_tune
from wallfollow.tune.study import SEARCH_SPACES
from wallfollow.tune.trial import (
    ERROR_BOUND_M,
    FAIL_SCORE,
    TrialSpec,
    episode_score,
    run_trial_spec,
    split_trial_params,
    trial_value,
)

_SPEC = EpisodeSpec(0, "pillar", "dvw", "paper-sim", 0, 400.0)


def _rec(**m: object) -> EpisodeRecord:
    base = {"collisions": 0, "lap_completed": True, "mean_speed_mps": 0.8, "mean_abs_wall_error_m": 0.08}
    return EpisodeRecord(spec=_SPEC, metrics={**base, **m})


def test_episode_score_and_constraints() -> None:
    s, ok = episode_score(_rec().metrics, 1.0, 0.8)
    assert ok and s == pytest.approx(0.8 - 0.1)
    assert episode_score(_rec(collisions=1).metrics, 1.0, 0.8) == (FAIL_SCORE, False)
    assert episode_score(_rec(lap_completed=False).metrics, 1.0, 0.8) == (FAIL_SCORE, False)
    assert episode_score(_rec(mean_abs_wall_error_m=ERROR_BOUND_M + 0.01).metrics, 1.0, 0.8)[1] is False
    assert episode_score(None, 1.0, 0.8) == (FAIL_SCORE, False)
    # Faster and closer scores higher; normalised by v_max, so 0.48 of 0.6 = 0.8 of 1.0.
    assert episode_score(_rec(mean_speed_mps=0.48).metrics, 0.6, 0.8)[0] == pytest.approx(s)
    value, summary = trial_value([_rec(), _rec(collisions=1)], 1.0, 0.8)
    assert value == pytest.approx((0.7 - 1.0) / 2)
    assert summary["feasible"] == 0.5 and summary["collisions"] == 1.0 and summary["laps"] == 1.0


# dvw-plus's preset steers without eq. (12)'s gains, so it gets a key its strategies read.
@pytest.mark.parametrize(("controller", "key", "value"), [("dvw", "kp_d", 0.9), ("dvw-plus", "front_clip_m", 1.0)])
def test_trial_runner_applies_the_params(controller: str, key: str, value: float) -> None:
    base = run_trial_spec(TrialSpec(**{**_SPEC.__dict__, "controller": controller}))
    slow = run_trial_spec(
        TrialSpec(**{**_SPEC.__dict__, "controller": controller, "params_items": ((key, value),)})
    )
    assert base.ok and slow.ok, (base.error, slow.error)
    assert base.metrics["mean_speed_mps"] != slow.metrics["mean_speed_mps"]
    assert slow.metrics["params"][key] == value
    assert base.sim_path == ("fast" if controller == "dvw" else "plain")


def test_dvw_plus_searches_what_its_preset_reads() -> None:
    from wallfollow.control.strategies import DVW_PLUS

    space = SEARCH_SPACES["dvw-plus"]
    # eq. (12)'s gains act only through PaperPD, which the preset does not compose.
    assert not {"kp_theta", "kd_theta", "kp_d", "kd_d"} & set(space)
    preset = DVW_PLUS.to_dict()
    strategy_keys = [k for k in space if "." in k]
    assert {k.split(".")[0] for k in strategy_keys} >= {"measure", "steer", "speed"}
    for key in strategy_keys:
        point, name = key.split(".")
        assert name in preset[point], key
    # Every point of the space is a valid preset: its bounds pass the strategies' checks.
    for corner in ("low", "high"):
        values = {k: getattr(p, corner) for k, p in space.items()}
        items, strategies_json = split_trial_params("dvw-plus", values)
        assert dict(items) == {k: v for k, v in values.items() if "." not in k}
        assert strategies_json


def test_split_trial_params_sets_the_preset_strategy_fields() -> None:
    import json

    from wallfollow.control.strategies import DVW_PLUS, Strategies

    items, strategies_json = split_trial_params("dvw-plus", {"fit_range_m": 3.0, "steer.k_d_per_m2": 4.0})
    assert items == (("fit_range_m", 3.0),)
    got = Strategies.from_dict(json.loads(strategies_json))
    assert got.steer.k_d_per_m2 == 4.0 and got.steer.k_theta_per_s == DVW_PLUS.steer.k_theta_per_s
    assert got.replace(steer=DVW_PLUS.steer) == DVW_PLUS
    assert split_trial_params("dvw", {"kp_d": 0.5}) == ((("kp_d", 0.5),), "")
    with pytest.raises(ConfigError) as e:
        split_trial_params("dvw-plus", {"steer.nope": 1.0})
    assert e.value.field == "steer.nope"
    with pytest.raises(ConfigError) as e:
        split_trial_params("dvw-plus", {"nowhere.k": 1.0})
    assert e.value.field == "nowhere.k"


def test_a_strategy_key_reaches_the_dvw_plus_trial() -> None:
    spec = {**_SPEC.__dict__, "controller": "dvw-plus"}
    base = run_trial_spec(TrialSpec(**spec))
    items, strategies_json = split_trial_params("dvw-plus", {"speed.lat_accel_mps2": 0.5})
    slow = run_trial_spec(TrialSpec(**spec, params_items=items, strategies_json=strategies_json))
    assert base.ok and slow.ok, (base.error, slow.error)
    assert slow.metrics["mean_speed_mps"] < base.metrics["mean_speed_mps"]


def test_tune_writes_outputs_and_resumes(tmp_path: Path) -> None:
    out = tmp_path / "t"
    seen: list[int] = []
    r1 = run_tune(worlds=["pillar"], profile="paper-sim", controller="dvw", trials=2, out=out,
                  on_trial=lambda n, v, s: seen.append(n))  # fmt: skip
    assert r1.n_complete == 2 and r1.n_run_now == 2 and seen == [0, 1]
    for name in ("best_params.yaml", "trials.csv", "objective.png", "tune.json", "study.db"):
        assert (out / name).is_file()
    # best_params.yaml is what --params takes.
    from wallfollow.runs.spec import read_params_file

    best = read_params_file(out / "best_params.yaml")
    assert best == pytest.approx(r1.best_params)
    get_profile("paper-sim").dvw_params("right", best)
    # Resume: the study already holds 2, so only 1 more runs, with new parameters.
    r2 = run_tune(worlds=["pillar"], profile="paper-sim", controller="dvw", trials=3, out=out)
    assert r2.n_complete == 3 and r2.n_run_now == 1
    rows = list(csv.DictReader(open(out / "trials.csv", encoding="utf-8")))
    assert [r["number"] for r in rows] == ["0", "1", "2"]
    assert rows[2]["kp_theta"] not in (rows[0]["kp_theta"], rows[1]["kp_theta"])
    assert max(float(r["value"]) for r in rows) == pytest.approx(r2.best_value)
    # Another controller / worlds in the same folder is refused, not mixed in.
    with pytest.raises(ConfigError) as e:
        run_tune(worlds=["corridor"], profile="paper-sim", controller="dvw", trials=4, out=out)
    assert e.value.field == "out"


def test_an_interrupted_trial_is_not_counted(tmp_path: Path) -> None:
    out = tmp_path / "t"

    def interrupt(number: int, value: float, summary: dict[str, float]) -> None:
        if number == 1:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        run_tune(worlds=["pillar"], profile="paper-sim", controller="dvw-plus", trials=3, out=out, on_trial=interrupt)
    r = run_tune(worlds=["pillar"], profile="paper-sim", controller="dvw-plus", trials=2, out=out)
    assert r.n_complete == 2 and r.n_run_now == 1  # trial 1 was lost, trial 2 replaced it
    # dvw-plus's best: DVWParams keys and its strategies in one file that --params runs.
    from wallfollow.runs.spec import read_params_file, resolve_episode

    best_file = out / "best_params.yaml"
    assert set(read_params_file(best_file)) == {"fit_range_m", "front_clip_m", "strategies"}
    episode = resolve_episode("pillar", "dvw-plus", "paper-sim", params=best_file)
    assert episode.strategies.steer.k_d_per_m2 == pytest.approx(r.best_params["steer.k_d_per_m2"])
    assert episode.dvw_params.fit_range_m == pytest.approx(r.best_params["fit_range_m"])
    states = [row["state"] for row in csv.DictReader(open(out / "trials.csv", encoding="utf-8"))]
    assert states == ["COMPLETE", "FAIL", "COMPLETE"]
    assert math.isfinite(r.best_value)


def test_cli_tune(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "cli"
    assert main(["tune", "--worlds", "pillar", "--trials", "1", "--jobs", "1", "--out", str(out)]) == 0
    assert "trial    0" in capsys.readouterr().out
    assert main(["tune", "--worlds", "nowhere", "--trials", "1", "--out", str(out)]) == 2
    assert main(["tune", "--worlds", "pillar", "--trials", "0", "--jobs", "1", "--out", str(tmp_path / "z")]) == 2
    assert "trials" in capsys.readouterr().err


def test_cli_tune_with_a_lidar(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    import json

    lidar = tmp_path / "lidar.yaml"
    lidar.write_text("preset: hokuyo-ust-10lx\nmount_x_m: 0.05\n")
    out = tmp_path / "t"
    argv = ["tune", "--worlds", "pillar", "--trials", "1", "--jobs", "1", "--out", str(out), "--lidar", str(lidar)]
    assert main(argv) == 0
    settings = json.loads((out / "tune.json").read_text())["settings"]
    assert settings["lidar"]["name"] == str(lidar)
    assert settings["lidar"]["params"]["num_beams"] == 1081 and settings["lidar"]["params"]["mount_x_m"] == 0.05
    assert f"--lidar {lidar}" in (out / "best_params.yaml").read_text()
    # The study goes on with its lidar only: another one is refused, not mixed in.
    capsys.readouterr()
    assert main([*argv[:-1], "sick-lms111"]) == 2
    assert "other settings" in capsys.readouterr().err
    assert main([*argv[:-2], "--lidar", "nope"]) == 2
    assert "--lidar" in capsys.readouterr().err


def test_cli_tune_out_refuses_a_folder_without_our_study(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    user = tmp_path / "user"
    user.mkdir()
    (user / "notes.txt").write_text("mine\n", encoding="utf-8")
    argv = ["tune", "--worlds", "pillar", "--trials", "1", "--jobs", "1", "--out", str(user)]
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--out:" in err[0] and "pass --force" in err[0]
    assert sorted(p.name for p in user.iterdir()) == ["notes.txt"]
    # A file merely named study.db is not our study either.
    (user / "study.db").write_text("not a database\n", encoding="utf-8")
    assert main(argv) == 2
    assert "pass --force" in capsys.readouterr().err
    (user / "study.db").unlink()

    assert main([*argv, "--force"]) == 0
    assert (user / "notes.txt").read_text(encoding="utf-8") == "mine\n"
    assert (user / "study.db").is_file() and (user / "best_params.yaml").is_file()
    # Now it holds our study: the same command resumes without --force (no new trial needed).
    capsys.readouterr()
    assert main(argv) == 0
    assert "1 finished trials (0 run now)" in capsys.readouterr().out
    # Our study with other settings is still refused, as before.
    assert main([*argv[:-2], "--seeds", "2", "--out", str(user)]) == 2
    assert "other settings" in capsys.readouterr().err
