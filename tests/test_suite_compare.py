"""``frictiongym compare --suite``: generalists trained on the suite's train: scenarios, evaluated
with per-scenario references on every suite scenario they can act in (tiny budget)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
import yaml

from frictiongym.cli import main
from frictiongym.eval.suites import load_suite, suite_from_dict

IDEAL = "frictiongym/FrictionDamperIdeal-v0"
PAPER = "frictiongym/FrictionDamper-v0"
SUITE = {
    "name": "tiny",
    "version": 1,
    "sweeps": [{"base": {"env_id": IDEAL, "episode_duration": 0.05}, "vary": {"frequency": [40, 90]}}],
    "scenarios": [{"env_id": PAPER, "episode_duration": 0.05}],
    "train": [{"env_id": IDEAL, "randomize": {"frequency": [30, 100]}, "reward_normalization": "analytic"}],
}


@pytest.mark.slow
def test_quick_suite_compare_trains_the_generalist_and_reports_every_scenario(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    suite_file = tmp_path / "tiny.yml"
    suite_file.write_text(yaml.safe_dump(SUITE))
    args = ["compare", "--suite", str(suite_file), "--quick", "--timesteps", "1024", "--n-envs", "4"]
    args += ["--agents", "best-constant", "switching", "--out", str(tmp_path), "--name", "s", "--quiet"]
    assert main(args) == 0
    out = capsys.readouterr().out
    root = tmp_path / "s"
    summary = json.loads((root / "summary.json").read_text())
    (policy,) = summary["policies"]
    assert policy["frames"] == 1024 and policy["training_scenario"]["randomize"] == {"frequency": [30.0, 100.0]}
    # the ideal-actuator generalist acts in the two ideal scenarios, not in the paper preset's
    rows = summary["rows"]
    assert sorted(r["scenario"] for r in rows) == ["ideal-40Hz", "ideal-90Hz"]
    assert all(r["ratio_best_constant"] > 0 and r["ratio_optimum"] is not None for r in rows)
    assert (root / "train" / "0_FrictionDamperIdeal-v0" / "model.zip").is_file()
    for rel in ("eval/results.csv", "eval/suite.csv", "report.md"):
        assert (root / rel).is_file(), rel
    assert "suite tiny v1: 3 scenarios" in out
    assert "compare --suite" in (root / "report.md").read_text()


def test_suite_compare_needs_a_train_section(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    bare = {k: v for k, v in SUITE.items() if k != "train"}
    path = tmp_path / "bare.yml"
    path.write_text(yaml.safe_dump(bare))
    out = tmp_path / "out"
    assert main(["compare", "--suite", str(path), "--quick", "--quiet", "--out", str(out)]) == 2
    assert "suite tiny has no train: section" in capsys.readouterr().err
    assert not out.exists(), "a rejected command creates no folder"


def test_train_entries_need_a_registered_id() -> None:
    with pytest.raises(ValueError, match=r"train\[0\]: a training scenario needs an env_id"):
        suite_from_dict({**SUITE, "train": [{"preset": "ideal"}]}, "x.yml")


def test_the_frequency_suite_trains_one_generalist_per_actuator_over_its_range() -> None:
    suite = load_suite("frequency")
    freqs = [s.params.frequency for s in suite.scenarios]
    assert [t.env_id for t in suite.train] == [IDEAL, PAPER]
    for t in suite.train:
        lo, hi = dict((k, (lo, hi)) for k, lo, hi in t.randomize)["frequency"]
        # the suite's range with a margin of about 1.4x at both ends
        assert min(freqs) / lo == pytest.approx(1.4, rel=0.03) and hi / max(freqs) == pytest.approx(1.4, rel=0.03)
    # the ideal preset's sharp resonance gets a quarter of its episodes
    assert [t.randomize_resonance for t in suite.train] == [0.25, 0.0]


def test_train_each_makes_the_scenarios_the_training_set() -> None:
    suite = suite_from_dict({**SUITE, "train": "each"}, "x.yml")
    assert suite.train_each and suite.train == suite.scenarios
    assert suite.as_dict()["train"] == "each"
    with pytest.raises(ValueError, match="train must be a list .or the word each"):
        suite_from_dict({**SUITE, "train": "all"}, "x.yml")
    with pytest.raises(ValueError, match="train: each needs an env_id in every scenario"):
        suite_from_dict({**SUITE, "scenarios": [{"preset": "ideal"}], "train": "each"}, "x.yml")


@pytest.mark.slow
def test_quick_specialists_one_per_scenario_share_one_row(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    """train: each with a frame stack: one policy per scenario, each evaluated on its own scenario
    only, all under the label ppo-stack2."""
    suite = {k: v for k, v in SUITE.items() if k != "scenarios"} | {"train": "each"}
    suite_file = tmp_path / "each.yml"
    suite_file.write_text(yaml.safe_dump(suite))
    args = ["compare", "--suite", str(suite_file), "--quick", "--timesteps", "512", "--n-envs", "4"]
    args += ["--frame-stack", "2", "--agents", "best-constant", "--out", str(tmp_path), "--name", "e", "--quiet"]
    assert main(args) == 0
    summary = json.loads((tmp_path / "e" / "summary.json").read_text())
    trained_on = [p["training_scenario"]["params"]["frequency"] for p in summary["policies"]]
    assert trained_on == [40.0, 90.0] and {p["frame_stack"] for p in summary["policies"]} == {2}
    assert (
        summary["command"]
        == f"frictiongym compare --suite {suite_file} --frame-stack 2 --timesteps 512 --n-envs 4 --seed 0 --quick --agents best-constant"
    )
    assert [(r["policy"], r["scenario"]) for r in summary["rows"]] == [
        ("ppo-stack2", "ideal-40Hz"),
        ("ppo-stack2", "ideal-90Hz"),
    ]
    # each row is its own specialist: the models differ
    runs = [Path(p["run"]) / "model.zip" for p in summary["policies"]]
    assert runs[0].read_bytes() != runs[1].read_bytes()
    # --resume on the same folder reuses the finished trainings (no new model) and evaluates again
    stamps = [r.stat().st_mtime_ns for r in runs]
    (tmp_path / "e" / "summary.json").unlink()
    assert main([*args, "--resume"]) == 0
    assert [r.stat().st_mtime_ns for r in runs] == stamps
    again = json.loads((tmp_path / "e" / "summary.json").read_text())
    assert [r["p_dis_w"] for r in again["rows"]] == [r["p_dis_w"] for r in summary["rows"]]
    # ... but not with other settings
    other = [a if a != "512" else "1024" for a in args]
    capsys.readouterr()
    assert main([*other, "--resume"]) == 2
    assert "was trained with other settings (total_timesteps)" in capsys.readouterr().err


def test_frame_stack_is_refused_without_suite(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    assert main(["compare", "--frame-stack", "4", "--quick", "--quiet", "--out", str(tmp_path / "o")]) == 2
    assert "--algo, --frame-stack and --resume apply to --suite" in capsys.readouterr().err


def test_suite_argument_names_a_packaged_suite_by_name(tmp_path: Path) -> None:
    from frictiongym.eval.suites import suite_argument

    assert suite_argument(load_suite("broadband")) == "broadband"
    path = tmp_path / "mine.yml"
    path.write_text(yaml.safe_dump(SUITE))
    assert suite_argument(load_suite(path)) == str(path)


def test_the_broadband_specialists_train_with_the_long_horizon_files(tmp_path: Path) -> None:
    from frictiongym.train.suite_compare import suite_training_configs

    suite = load_suite("broadband")
    (config, *_) = suite_training_configs(suite, "ppo")
    assert config.hyperparams["gamma"] == 0.995 and config.hyperparams["gae_lambda"] == 0.95
    assert config.hyperparams_source.endswith("ppo_long_horizon.yml[frictiongym/FrictionDamperIdeal-v0]")
    (lstm, *_) = suite_training_configs(suite, "ppo_lstm")
    assert lstm.hyperparams["gamma"] == 0.995 and lstm.policy == "MlpLstmPolicy"
    # a file of the user's wins over the suite's
    own = tmp_path / "own.yml"
    own.write_text(yaml.safe_dump({IDEAL: {"n_envs": 4, "n_timesteps": 1000, "gamma": 0.9}}))
    (mine, *_) = suite_training_configs(suite, "ppo", hyperparams=own)
    assert mine.hyperparams["gamma"] == 0.9
