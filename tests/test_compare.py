"""``frictiongym compare`` end to end on a tiny budget: every promised file, the table, the
report's headline and figures; bad flags as one-line errors."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest

from frictiongym.cli import main
from frictiongym.train.compare import ScenarioOutcome

pytestmark = pytest.mark.slow  # trains and evaluates

TINY = ["--quick", "--timesteps", "2048", "--n-envs", "4", "--agents", "best-constant", "switching", "open-loop"]


def test_quick_compare_writes_report_table_and_figures(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    assert main(["compare", *TINY, "--scenarios", "ideal", "--out", str(tmp_path), "--name", "c", "--quiet"]) == 0
    out = capsys.readouterr().out
    root = tmp_path / "c"
    # the evaluation table with PPO and the baselines, and the headline line
    assert "ideal-80Hz" in out and "best-constant" in out and "switching" in out
    assert re.search(r"^\s+ppo\s+\d", out, re.MULTILINE)  # the trained model's row
    assert re.search(
        r"PPO on ideal-80Hz: \d+\.\d{3}x the best known programme, \d+\.\d{3}x the bound F\^2/8c, \d+\.\d{3}x the best constant, "
        r"\d+\.\d{3}x the best classical law \(switching\)",
        out,
    )
    for rel in (
        "report.md",
        "summary.json",
        "eval/results.csv",
        "eval/episodes.csv",
        "eval/results.json",
        "train/ideal/model.zip",
        "train/ideal/vecnormalize.pkl",
        "train/ideal/config.yaml",
        "figures/learning_curve_ideal.png",
    ):
        assert (root / rel).is_file() and (root / rel).stat().st_size > 0, rel
    pngs = sorted(p.name for p in (root / "eval" / "figures").glob("*.png"))
    assert pngs == [
        "bars_ideal-80Hz.png",
        "loops_ideal-80Hz.png",
        "power_vs_normal_force_ideal-80Hz.png",
        "time_ideal-80Hz.png",
    ]
    for p in [*(root / "eval" / "figures").glob("*.png"), root / "figures" / "learning_curve_ideal.png"]:
        assert p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    report = (root / "report.md").read_text()
    # every figure the report links exists, and every figure is linked
    links = re.findall(r"!\[[^\]]*\]\(([^)]+)\)", report)
    assert sorted(links) == sorted(p.relative_to(root).as_posix() for p in root.rglob("*.png"))
    summary = json.loads((root / "summary.json").read_text())
    (h,) = summary["scenarios"]
    results = {
        r["agent"]: r for r in json.loads((root / "eval" / "results.json").read_text())["scenarios"][0]["agents"]
    }
    ppo = results["ppo"]
    assert h["run"] == str(root / "train" / "ideal")  # where the evaluated model lives
    # the headline ratios are the evaluation's own figures
    assert h["ppo_score_w"] == pytest.approx(ppo["score_w"]["mean"], rel=1e-12)
    assert h["ppo_p_dis_w"] == pytest.approx(ppo["p_dis_w"], rel=1e-12)
    assert h["ratio_best_constant"] == pytest.approx(ppo["ratio_best_constant"]["mean"], rel=1e-12)
    assert h["ratio_best_classical"] == pytest.approx(
        ppo["score_w"]["mean"] / results["switching"]["score_w"]["mean"], rel=1e-12
    )
    assert h["ratio_open_loop"] == pytest.approx(
        ppo["score_w"]["mean"] / results["open-loop"]["score_w"]["mean"], rel=1e-12
    )
    assert h["training_frames"] == 2048 and h["best_classical"] == "switching"
    assert f"| {h['scenario']} | {h['ppo_score_w']:.3f}" in report and "--quick smoke budget" in report


@pytest.mark.parametrize(
    ("flags", "expected"),
    [
        (["--scenarios", "moon"], "--scenarios expects distinct names among ideal, paper"),
        (["--agents", "bogus"], "unknown agent 'bogus'"),
        (["--agents", "ppo:somewhere"], "--agents takes baselines only"),
        (["--timesteps", "-3"], "--timesteps expects a positive integer"),
        (["--hyperparams", "/nonexistent.yml"], "does not exist"),
    ],
)
def test_bad_flags_give_one_line_errors(
    capsys: pytest.CaptureFixture[str], tmp_path: Path, flags: list[str], expected: str
) -> None:
    assert main(["compare", "--quick", "--out", str(tmp_path), *flags]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and err.startswith("frictiongym compare: error: ") and expected in err, err
    assert not any(tmp_path.iterdir()), "a rejected command creates no folder"


def test_best_classical_is_the_best_of_the_classical_laws() -> None:
    class Law:
        def __init__(self, agent: str, mean: float) -> None:
            self.agent = agent
            self.power = type("P", (), {"mean": mean})()

    class Eval:
        agents = [
            Law("best-constant", 50.0),
            Law("switching", 30.0),
            Law("clipped-optimal", 31.0),
            Law("open-loop", 40.0),
        ]

    outcome = ScenarioOutcome("ideal", "frictiongym/FrictionDamperIdeal-v0", training=None, evaluation=Eval())  # type: ignore[arg-type]
    assert outcome.best_classical().agent == "clipped-optimal"
    assert outcome.agent("open-loop").power.mean == 40.0 and outcome.ppo is None
