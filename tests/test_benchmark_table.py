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
    summary = {"scenarios": [{"training_frames": 507904, "training_wall_s": 100.0 + seed} for _ in SCORES[seed]]}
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


def test_markdown_and_curves(results: Path, tmp_path: Path) -> None:
    table = table_script.build_table([results], reps=100)
    text = table_script.markdown(table, "python benchmarks/benchmark_table.py runs")
    assert "| ppo | nominal | 2 | 2 |" in text and "## Missing" in text
    pytest.importorskip("matplotlib")
    paths = table_script.draw_curves([results], tmp_path / "figures")
    assert sorted(p.name for p in paths) == [
        "learning_curve_ppo_nominal_ideal.png",
        "learning_curve_ppo_nominal_paper.png",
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
    ]
