"""benchmarks/benchmark_table.py on a tiny synthetic result set: two seeds of ``compare`` with known scores."""

from __future__ import annotations

import importlib.util
import json
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
_SPEC = importlib.util.spec_from_file_location(
    "frictiongym_benchmarks_table", ROOT / "benchmarks" / "benchmark_table.py"
)
assert _SPEC is not None and _SPEC.loader is not None
table_script = importlib.util.module_from_spec(_SPEC)
sys.modules[_SPEC.name] = table_script  # its dataclasses look their module up there
_SPEC.loader.exec_module(table_script)

#: seed -> scenario -> PPO score (W); the references are fixed per scenario
SCORES = {0: {"ideal-80Hz": 39.0, "paper-80Hz": 3.6}, 1: {"ideal-80Hz": 38.0, "paper-80Hz": 3.7}}
BEST_CONSTANT = {"ideal-80Hz": 20.0, "paper-80Hz": 2.0}
BEST_KNOWN = {"ideal-80Hz": 40.0, "paper-80Hz": 4.0}
CLASSICAL = {"ideal-80Hz": 38.5, "paper-80Hz": 3.7}


def _agent(name: str, kind: str, score: float) -> dict:
    return {"agent": name, "kind": kind, "score_w": {"mean": score}}


def write_compare(folder: Path, seed: int) -> None:
    """A comparison folder as ``frictiongym compare`` writes it (the fields the table reads)."""
    scenarios = []
    for label, score in SCORES[seed].items():
        scenarios.append(
            {
                "label": label,
                "best_constant": {"power": BEST_CONSTANT[label]},
                "best_known": {"power": BEST_KNOWN[label]},
                "best_classical": None,
                "agents": [
                    _agent("switching", "switching", CLASSICAL[label] - 1.0),
                    _agent("clipped-optimal", "clipped-optimal", CLASSICAL[label]),
                    _agent("ppo", "ppo", score),
                ],
            }
        )
    (folder / "eval").mkdir(parents=True)
    (folder / "eval" / "results.json").write_text(json.dumps({"scenarios": scenarios}))
    summary = {
        "scenarios": [
            {"scenario": label, "run": f"/elsewhere/train/{label.split('-')[0]}"}
            | {"training_frames": 507904, "training_wall_s": 100.0 + seed}
            for label in SCORES[seed]
        ]
    }
    (folder / "summary.json").write_text(json.dumps(summary))
    for name in ("ideal", "paper"):
        train = folder / "train" / name
        train.mkdir(parents=True)
        (train / "config.yaml").write_text(f"algo: ppo\nseed: {seed}\n")
        (train / "evaluations.csv").write_text(
            "timesteps,wall_s,eval_s,score_mean_w\n0,1,1,10\n65536,2,1,30\n131072,3,1," + f"{35 + seed}\n"
        )


@pytest.fixture
def results(tmp_path: Path) -> Path:
    for seed in SCORES:
        write_compare(tmp_path / "runs" / f"compare_s{seed}", seed)
    return tmp_path / "runs"


def test_table_of_a_known_set(results: Path) -> None:
    table = table_script.build_table([results], reps=300)
    (entry,) = table["entries"]
    assert (entry["algorithm"], entry["suite"], entry["seeds"]) == ("ppo", "nominal", [0, 1])
    bk = np.array([[39 / 40, 3.6 / 4], [38 / 40, 3.7 / 4]])
    # 4 scores: int(0.25 * 4) = 1 cut at each end, so the IQM is the mean of the middle two
    middle = np.sort(bk.ravel())[1:3].mean()
    iqm = entry["best_known"]["iqm"]
    assert iqm["estimate"] == pytest.approx(middle)
    assert iqm["low"] <= middle <= iqm["high"]
    assert entry["best_known"]["mean"]["estimate"] == pytest.approx(bk.mean())
    assert entry["best_constant"]["mean"]["estimate"] == pytest.approx(np.mean([39 / 20, 3.6 / 2, 38 / 20, 3.7 / 2]))
    prof = entry["best_known"]["performance_profile"]
    # fraction of the 4 scores / best known above tau: 0.9 -> 3 of 4 (0.9 itself is not above)
    assert prof["fraction"][prof["taus"].index(0.9)] == pytest.approx(0.75)
    assert entry["best_known"]["worst"] == {"run": 0, "task": "paper-80Hz", "score": pytest.approx(0.9)}
    # vs the best classical law per scenario: ideal 39 > 38.5, 38 < 38.5 (1/2); paper 3.6 < 3.7, tie (1/4)
    poi = entry["probability_of_improvement_over_best_classical"]
    assert poi["estimate"] == pytest.approx((0.5 + 0.25) / 2)
    assert entry["frames_per_seed"] == [2 * 507904, 2 * 507904]
    assert entry["training_wall_s_total"] == pytest.approx(2 * 100.0 + 2 * 101.0)
    assert "ppo on nominal: seeds 2, 3, 4 missing" in table["missing"]
    assert "sac on nominal: no result" in table["missing"]
    ideal, paper = entry["per_scenario"]
    assert (ideal["scenario"], ideal["best_known_w"], ideal["best_constant_w"]) == ("ideal-80Hz", 40.0, 20.0)
    assert ideal["mean_best_known"] == pytest.approx(38.5 / 40) and ideal["min_best_known"] == pytest.approx(0.95)
    assert paper["min_best_constant"] == pytest.approx(3.6 / 2) and paper["seeds"] == 2
    assert table_script._scenario_order("ideal-44Hz") < table_script._scenario_order("ideal-100Hz")


def test_markdown_and_curves(results: Path, tmp_path: Path) -> None:
    table = table_script.build_table([results], reps=100)
    text = table_script.markdown(table, "python benchmarks/benchmark_table.py runs")
    assert "| ppo | nominal | 2 | 2 |" in text and "## Missing" in text
    assert "| ideal-80Hz | 20.000 | 40.000 | 1.925 | 1.900 | 0.962 | 0.950 |" in text  # per scenario
    pytest.importorskip("matplotlib")
    paths = table_script.draw_curves([results], tmp_path / "figures")
    assert sorted(p.name for p in paths) == [
        "learning_curve_ppo_nominal_ideal-80Hz.png",  # named by the training scenario, as a sweep's
        "learning_curve_ppo_nominal_paper-80Hz.png",
        "learning_curves_nominal.png",  # every algorithm of the suite, one panel per training scenario
    ]
    assert all(p.stat().st_size > 1000 for p in paths)


def test_an_empty_folder_says_everything_is_missing(tmp_path: Path) -> None:
    table = table_script.build_table([tmp_path], reps=10)
    assert table["entries"] == [] and len(table["missing"]) == len(table_script.EXPECTED)
    with pytest.raises(ValueError, match="curves"):
        table_script.learning_curve_figure([], tmp_path / "x.png", "none")


def write_sweep(folder: Path) -> None:
    """A sweep's experiment folder as ``frictiongym sweep`` writes it: the same scores as the two
    compare seeds, one specialist trial per (seed, scenario), and an unfinished trial of seed 2."""
    trials, scenarios = [], {}
    for seed, scores in SCORES.items():
        for label, score in scores.items():
            trial_id = f"t{seed}{label[:5]}"
            run = f"{trial_id}_nominal_ppo_s{seed}/run"
            trials.append(
                {
                    "trial_id": trial_id,
                    "status": "finished",
                    "entry": "nominal",
                    "suite": "nominal",
                    "role": "specialist",
                }
                | {"algo": "ppo", "seed": seed, "scenario": label, "timesteps": 253952, "wall_s": 50.0, "run": run}
            )
            sc = scenarios.setdefault(
                label,
                {
                    "label": label,
                    "best_constant": {"power": BEST_CONSTANT[label]},
                    "best_known": {"power": BEST_KNOWN[label]},
                    "agents": [_agent("clipped-optimal", "clipped-optimal", CLASSICAL[label])],
                },
            )
            sc["agents"].append(_agent(f"ppo[{trial_id}]", "ppo", score))
            (folder / run).mkdir(parents=True)
            (folder / run / "evaluations.csv").write_text(
                "timesteps,wall_s,eval_s,score_mean_w\n0,1,1,10\n65536,2,1,30\n"
            )
    trials.append({"trial_id": "t2", "status": "unfinished", "entry": "nominal", "suite": "nominal", "algo": "ppo"})
    (folder / "sweep.json").write_text(json.dumps({"study": {"name": "benchmark"}, "trials": trials}))
    (folder / "results.json").write_text(json.dumps({"scenarios": list(scenarios.values())}))


def test_a_sweep_folder_gives_the_same_table_as_compare_folders(results: Path, tmp_path: Path) -> None:
    write_sweep(tmp_path / "sweeps" / "benchmark")
    from_compare = table_script.build_table([results], reps=300)["entries"][0]
    table = table_script.build_table([tmp_path / "sweeps"], reps=300)
    (entry,) = table["entries"]
    assert (entry["algorithm"], entry["suite"], entry["seeds"]) == ("ppo", "nominal", [0, 1])
    for ref in ("best_known", "best_constant"):
        assert entry[ref]["iqm"] == from_compare[ref]["iqm"]
        assert entry[ref]["scores"] == from_compare[ref]["scores"]
    assert entry["frames_per_seed"] == [2 * 253952, 2 * 253952]
    assert entry["training_wall_s_total"] == pytest.approx(4 * 50.0)
    assert "ppo on nominal: seeds 2, 3, 4 missing" in table["missing"]
    pytest.importorskip("matplotlib")
    paths = table_script.draw_curves([tmp_path / "sweeps"], tmp_path / "figures")
    assert sorted(p.name for p in paths) == [
        "learning_curve_ppo_nominal_ideal-80Hz.png",
        "learning_curve_ppo_nominal_paper-80Hz.png",
        "learning_curves_nominal.png",
    ]
    # a compare seed and a sweep seed of one training scenario join in one band
    mixed = tmp_path / "mixed"
    import shutil

    shutil.copytree(results / "compare_s0", mixed / "compare_s0")
    shutil.copytree(tmp_path / "sweeps" / "benchmark", mixed / "sweep")
    sweep = json.loads((mixed / "sweep" / "sweep.json").read_text())
    for t in sweep["trials"]:
        t["seed"] = 5 if t.get("seed") == 0 else t.get("seed")
    (mixed / "sweep" / "sweep.json").write_text(json.dumps(sweep))
    (run,) = table_script.group_runs(table_script.read_runs([mixed]))[0].values()
    assert sorted(map(str, (r.seed for r in run))) == ["0", "1", "5"]
    by_name = table_script._curves_by_name(run)
    assert {k: len(v) for k, v in by_name.items()} == {"ideal-80Hz": 3, "paper-80Hz": 3}


# ---------------------------------------------------------------------- benchmarks/tuned_vs_default.py
_TVD_SPEC = importlib.util.spec_from_file_location(
    "frictiongym_benchmarks_tuned_vs_default", ROOT / "benchmarks" / "tuned_vs_default.py"
)
assert _TVD_SPEC is not None and _TVD_SPEC.loader is not None
tvd_script = importlib.util.module_from_spec(_TVD_SPEC)
sys.modules[_TVD_SPEC.name] = tvd_script
_TVD_SPEC.loader.exec_module(tvd_script)


def write_side(folder: Path, fraction: dict[int, float]) -> Path:
    """Comparison folders of seeds 0 and 1 whose PPO scores are ``fraction[seed]`` x best known."""
    for seed in SCORES:
        root = folder / f"compare_s{seed}"
        write_compare(root, seed)
        data = json.loads((root / "eval" / "results.json").read_text())
        for sc in data["scenarios"]:
            sc["agents"][-1]["score_w"]["mean"] = fraction[seed] * BEST_KNOWN[sc["label"]]
        (root / "eval" / "results.json").write_text(json.dumps(data))
    return folder


def test_tuned_versus_default_verdicts(tmp_path: Path) -> None:
    """Intervals of both sides over seeds x scenarios; "beats" needs separated IQM intervals."""
    low = tvd_script._runs(write_side(tmp_path / "low", {0: 0.95, 1: 0.96}))
    high = tvd_script._runs(write_side(tmp_path / "high", {0: 0.99, 1: 0.995}))
    result = tvd_script.compare_sides(low, high, reps=300)
    assert result["scenarios"] == ["ideal-80Hz", "paper-80Hz"]
    assert result["best_known"]["tuned"]["iqm"]["estimate"] == pytest.approx((0.99 + 0.995) / 2)
    assert result["best_known"]["default"]["mean"]["estimate"] == pytest.approx(0.955)
    assert result["best_known"]["probability_tuned_improves"]["estimate"] == pytest.approx(1.0)
    assert result["best_known"]["tuned"]["per_scenario_iqm"]["ideal-80Hz"]["estimate"] == pytest.approx(0.9925)
    assert result["verdict"] == "tuned beats default"
    assert tvd_script.compare_sides(high, low, reps=300)["verdict"] == "default beats tuned"
    assert tvd_script.compare_sides(low, low, reps=300)["verdict"] == "no clear difference"


def test_tuned_versus_default_says_what_an_unfinished_side_leaves_out(tmp_path: Path) -> None:
    """A tuned seed not yet scored on the paper preset: the comparison runs on the ideal preset
    alone and names the scenario left out and the seed that lacks it."""
    low = tvd_script._runs(write_side(tmp_path / "low", {0: 0.95, 1: 0.96}))
    high = tvd_script._runs(write_side(tmp_path / "high", {0: 0.99, 1: 0.995}))
    for attr in ("score", "best_constant", "best_known", "best_classical"):
        getattr(high[1], attr).pop("paper-80Hz")
    result = tvd_script.compare_sides(low, high, reps=100)
    assert result["scenarios"] == ["ideal-80Hz"]
    assert result["scenarios_left_out"] == {"paper-80Hz": {"default": [], "tuned": [high[1].seed]}}
    assert result["per_run_best_known"]["tuned"][1] == {"seed": high[1].seed, "ideal-80Hz": pytest.approx(0.995)}
    assert result["per_run_best_known"]["tuned"][0]["paper-80Hz"] == pytest.approx(0.99)
    text = tvd_script.markdown(dict(result, reps=100), "cmd")
    assert f"Left out: paper-80Hz, not scored by the tuned seeds {high[1].seed}." in text


def test_tuned_versus_default_writes_its_result_and_table(tmp_path: Path) -> None:
    write_side(tmp_path / "a", {0: 0.95, 1: 0.96})
    write_side(tmp_path / "b", {0: 0.96, 1: 0.95})
    out = tmp_path / "out"
    argv = ["compare", str(tmp_path / "a"), str(tmp_path / "b"), "--reps", "100", "--out", str(out)]
    assert tvd_script.main(argv) == 0
    record = json.loads((out / "tuned_vs_default.json").read_text())
    assert record["command"].startswith("python benchmarks/tuned_vs_default.py compare")
    assert record["result"]["verdict"] == "no clear difference"
    assert record["result"]["best_known"]["probability_tuned_improves"]["estimate"] == pytest.approx(0.5)
    assert "| tuned | 0, 1 |" in (out / "tuned_vs_default.md").read_text()


def test_tuning_summary_picks_the_best_finished_trial(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """A trial the scheduler stopped early is never the best, whatever its score (one stopped at
    the budget is, ASHA's stop at max_t); the held-out
    study of the best one loads as a study and carries its entry on both scenarios."""
    import yaml

    from frictiongym.train.sweep import study_from_dict

    trials = [
        {"trial_id": "a", "status": "finished", "score_w": 38.0, "overrides": '{"gamma": 0.98}', "run": "a/run"},
        {"trial_id": "b", "status": "stopped", "score_w": 39.0, "overrides": '{"gamma": 0.9}', "run": "b/run"},
        {"trial_id": "c", "status": "stopped", "score_w": 38.5, "overrides": '{"gamma": 0.99}', "run": "c/run"},
        {"trial_id": "d", "status": "error", "score_w": None, "overrides": '{"gamma": 0.95}', "run": ""},
    ]
    for t, frames in zip(trials, (150000, 50000, 151552, 0), strict=True):
        t.update(scenario="ideal-80Hz", timesteps=frames, wall_s=10.0)
    study = {"name": "tune_ppo", "search": {"num_samples": 3}, "timesteps": 150000, "seeds": [100]}
    (tmp_path / "sweep.json").write_text(json.dumps({"study": study, "trials": trials, "wall_s": 30.0}))
    entry = {"n_envs": 32, "policy": "MlpPolicy", "gamma": 0.99, "learning_rate": 0.001}
    monkeypatch.setattr(tvd_script, "best_entry", lambda run: dict(entry, run=str(run)))
    summary = tvd_script.tuning_summary(tmp_path, {"ideal-80Hz": 40.0})
    assert summary["best"]["trial_id"] == "c" and summary["trained_to_budget"] == 2
    assert summary["status_counts"] == {"error": 1, "finished": 1, "stopped": 2}
    assert summary["best_hyperparams"]["run"] == str(tmp_path / "c" / "run")
    assert summary["trials"][1]["ratio_best_known"] == pytest.approx(39.0 / 40.0)
    text = tvd_script.heldout_study_text(entry, "test")
    held = study_from_dict(yaml.safe_load(text))
    assert held.name == "heldout_ppo_tuned" and held.seeds == (0, 1, 2, 3, 4) and len(held.trials()) == 10
    assert {e: z["gamma"] for e, z in held.zoo["ppo"].items()} == {
        "frictiongym/FrictionDamperIdeal-v0": 0.99,
        "frictiongym/FrictionDamper-v0": 0.99,
    }
    assert [t.frames for t in held.trials()] == [500000] * 10
    # an off-policy search's held-out study: the benchmark's nominal budget and evaluation period
    sac = study_from_dict(yaml.safe_load(tvd_script.heldout_study_text(entry, "test", "sac")))
    assert sac.name == "heldout_sac_tuned" and [t.frames for t in sac.trials()] == [200000] * 10
    assert {t.algo for t in sac.trials()} == {"sac"} and sac.eval_freq == 10000
    with pytest.raises(ValueError, match="algo must be one of"):
        tvd_script.heldout_study("a2c")


def test_missing_names_the_scenarios_an_entry_lacks(results: Path, tmp_path: Path) -> None:
    """An entry scored on part of its suite (TD3 on the ideal preset only) has those cells missing."""
    runs = table_script.read_runs([results])
    td3 = []
    for run in runs:
        copy = table_script.Run("td3", run.suite, run.seed, run.source, {}, {}, {}, {}, run.frames, run.wall_s)
        for attr in ("score", "best_constant", "best_known", "best_classical"):
            getattr(copy, attr)["ideal-80Hz"] = getattr(run, attr)["ideal-80Hz"]
        td3.append(copy)
    groups, _ = table_script.group_runs(runs + td3)
    missing = table_script.missing_entries(groups)
    assert "td3 on nominal: seeds 2, 3, 4 missing" in missing
    assert "td3 on nominal: paper-80Hz missing for seeds 0, 1" in missing
    assert not any(m.startswith("ppo on nominal: ") and "80Hz" in m for m in missing)


def test_the_archive_rebuilds_the_same_table_without_the_models(results: Path, tmp_path: Path) -> None:
    write_sweep(tmp_path / "sweeps" / "benchmark")
    for root in (results / "compare_s0", tmp_path / "sweeps" / "benchmark"):
        (root / "model.zip").write_bytes(b"not archived")
    folders = [results, tmp_path / "sweeps"]
    copied = table_script.archive(folders, tmp_path / "archive")
    assert copied and not any(p.name == "model.zip" for p in copied)
    original = table_script.build_table(folders, reps=200)
    rebuilt = table_script.build_table([tmp_path / "archive"], reps=200)
    assert rebuilt["entries"] and [e["best_known"]["scores"] for e in rebuilt["entries"]] == [
        e["best_known"]["scores"] for e in original["entries"]
    ]
    assert rebuilt["missing"] == original["missing"]
    assert len(table_script.draw_curves([tmp_path / "archive"], tmp_path / "fig")) == len(
        table_script.draw_curves(folders, tmp_path / "fig0")
    )
    # the archive named among the folders it is archived into (adding new runs to it) keeps its files
    again = table_script.archive([tmp_path / "archive", results], tmp_path / "archive")
    assert set(again) >= set(copied)
    assert table_script.build_table([tmp_path / "archive"], reps=200)["entries"] == rebuilt["entries"]


def test_the_generalists_of_one_suite_form_one_entry(tmp_path: Path) -> None:
    """``compare --suite``: one generalist per actuator, each scored on its actuator's scenarios."""
    root = tmp_path / "runs" / "gen_s1"
    members = {"ppo-generalist-0": ["ideal-80Hz", "ideal-120Hz"], "ppo-generalist-1": ["paper-80Hz"]}
    scenarios = [
        {
            "label": label,
            "best_constant": {"power": 10.0},
            "best_known": {"power": 20.0},
            "best_classical": None,
            "agents": [_agent("clipped-optimal", "clipped-optimal", 18.0), _agent(name, "ppo", 19.0)],
        }
        for name, labels in members.items()
        for label in labels
    ]
    (root / "eval").mkdir(parents=True)
    (root / "eval" / "results.json").write_text(json.dumps({"scenarios": scenarios}))
    policies = [{"label": name, "frames": 4_005_888, "training_wall_s": 500.0} for name in members]
    (root / "summary.json").write_text(json.dumps({"suite": "frequency", "rows": [], "policies": policies}))
    for i in range(len(members)):
        (root / "train" / f"{i}_run").mkdir(parents=True)
        (root / "train" / f"{i}_run" / "config.yaml").write_text("algo: ppo\nseed: 1\n")
    table = table_script.build_table([tmp_path / "runs"], reps=50)
    (entry,) = table["entries"]
    assert (entry["algorithm"], entry["suite"], entry["seeds"]) == ("ppo", "frequency", [1])
    assert sorted(entry["scenarios"]) == ["ideal-120Hz", "ideal-80Hz", "paper-80Hz"]
    assert entry["best_known"]["mean"]["estimate"] == pytest.approx(19.0 / 20.0)
    assert "ppo on frequency: seeds 0, 2, 3, 4 missing" in table["missing"]


def test_a_folder_that_does_not_exist_is_refused(tmp_path: Path) -> None:
    with pytest.raises(SystemExit, match="no such folder"):
        table_script.main([str(tmp_path / "nope"), "--out", str(tmp_path / "out")])
    assert not (tmp_path / "out").exists()


def test_the_targets_name_every_pair_that_misses(results: Path) -> None:
    """The PPO targets on a known set: the per-pair thresholds (0.99 x best constant, 1.00 x where
    it is below 0.95 F^2/(8c)), the IQM target and the nominal one, with every miss listed."""

    def run(seed: int, scores: dict[str, float]) -> object:
        r = table_script.Run("ppo", "frequency", seed, Path("x"), dict(scores), {}, {}, {}, 1, 1.0)
        r.best_constant.update({"lo": 10.0, "hi": 20.0})  # ceilings 100 W and 20.5 W
        r.best_known.update({"lo": 20.0, "hi": 20.2})
        r.ceiling.update({"lo": 100.0, "hi": 20.5})
        return r

    # seed 0: lo 19.9/10 passes 1.00 and 19.9/20 = 0.995 >= 0.97; hi 19.9/20 = 0.995 >= 0.99
    # seed 1: lo 9.95/10 = 0.995 < 1.00 (room: 10 < 95) and 0.4975 < 0.97; hi 19.7/20 = 0.985 < 0.99
    runs = [run(0, {"lo": 19.9, "hi": 19.9}), run(1, {"lo": 9.95, "hi": 19.7})]
    groups, _ = table_script.group_runs(runs + table_script.read_runs([results]))
    entries = [{"algorithm": "ppo", "suite": "frequency", "seeds": [0, 1], "best_known": {"iqm": {"estimate": 0.97}}}]
    bc, bk, iqm, nominal = table_script.target_checks(groups, entries)
    assert not bc["met"] and [(m["seed"], m["scenario"], m["threshold"]) for m in bc["misses"]] == [
        (1, "hi", 0.99),
        (1, "lo", 1.00),
    ]
    assert bc["worst"] == pytest.approx(0.985)
    assert [(m["seed"], m["scenario"]) for m in bk["misses"]] == [(1, "lo")] and bk["worst"] == pytest.approx(0.4975)
    assert not iqm["met"] and iqm["worst"] == pytest.approx(0.97)
    # the fixture's nominal PPO: 39/40, 3.6/4, 38/40, 3.7/4, all below 0.99
    assert not nominal["met"] and len(nominal["misses"]) == 4 and nominal["worst"] == pytest.approx(0.9)
    text = table_script.markdown({**table_script.build_table([results], reps=20)}, "cmd")
    assert "## Targets" in text and "  - paper-80Hz: seeds 0, 1 of 2 at 0.900-0.925 (< 0.99)" in text


def test_the_best_constant_is_measured_as_the_agents_are(results: Path) -> None:
    """Where the evaluation ran the best-constant agent, / BC is over its measured score (the
    agents' episodes and window); without one, over the steady-state power, said in the notes."""
    path = results / "compare_s0" / "eval" / "results.json"
    data = json.loads(path.read_text())
    for sc in data["scenarios"]:
        sc["agents"].append(_agent("best-constant", "best-constant", BEST_CONSTANT[sc["label"]] * 0.98))
    path.write_text(json.dumps(data))
    runs = {r.seed: r for r in table_script.read_runs([results])}
    assert runs[0].best_constant == {k: pytest.approx(v * 0.98) for k, v in BEST_CONSTANT.items()}
    assert runs[1].best_constant == BEST_CONSTANT and runs[1].steady_best_constant == set(BEST_CONSTANT)
    table = table_script.build_table([results], reps=20)
    assert table["entries"][0]["best_constant"]["scores"][0][0] == pytest.approx(39.0 / (20.0 * 0.98))
    assert any("no best-constant agent was evaluated" in n for n in table["notes"])
