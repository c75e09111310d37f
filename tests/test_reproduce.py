"""The "Reproduce" lines of ``frictiongym compare``'s report run as printed (issue 12.6): on
the smallest budget the CLI takes, the ``compare`` line holds the whole budget as flags the CLI
parses, and each ``eval`` line re-evaluates the same agents, the trained model read from its
run folder, to the same powers as the comparison's own evaluation."""

from __future__ import annotations

import json
import re
import shlex
from pathlib import Path

import pytest

from frictiongym.cli import main

pytest.importorskip("stable_baselines3")

TINY = ["--quick", "--timesteps", "2048", "--n-envs", "4", "--agents", "best-constant", "switching"]


def _reproduce_lines(report: str) -> list[list[str]]:
    block = re.search(r"## Reproduce\n.*?```\n(.*?)```", report, re.DOTALL)
    assert block is not None, report
    return [shlex.split(line) for line in block.group(1).splitlines() if line.strip()]


def _powers(results_json: Path) -> dict[str, float]:
    """Agent (the trained model as ``ppo``) -> mean score (W), full precision."""
    (scenario,) = json.loads(results_json.read_text())["scenarios"]
    return {
        a["agent"].split(":")[0] if a["agent"].startswith("ppo") else a["agent"]: a["score_w"]["mean"]
        for a in scenario["agents"]
    }


@pytest.mark.slow
def test_report_reproduce_lines_run_as_printed(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "runs"
    argv = ["compare", *TINY, "--scenarios", "ideal", "--out", str(out), "--name", "c", "--quiet", "--no-figures"]
    assert main(argv) == 0
    root = out / "c"
    lines = _reproduce_lines((root / "report.md").read_text())
    assert [line[:2] for line in lines] == [["frictiongym", "compare"], ["frictiongym", "eval"]]
    compare_line, eval_line = lines
    # the budget used is in the line, and nothing in it is left for a default to decide
    flags = " ".join(compare_line)
    for part in (
        "--scenarios ideal",
        "--seed 0",
        "--quick",
        "--timesteps 2048",
        "--n-envs 4",
        "--agents best-constant switching",
        f"--out {out}",
    ):
        assert part in flags, (part, flags)
    assert f"ppo:{root / 'train' / 'ideal'}" in eval_line and "--optimum" in eval_line and "--quick" in eval_line
    original = _powers(root / "eval" / "results.json")
    assert set(original) == {"best-constant", "switching", "ppo"}

    # the eval line: the same agents, the same figures (a deterministic evaluation of the same model)
    capsys.readouterr()
    assert main(eval_line[1:]) == 0, capsys.readouterr().err
    again = _powers(root / "reproduce" / "ideal" / "results.json")
    assert again == pytest.approx(original, rel=1e-12)

    # the compare line parses as the CLI's own flags (running it again would retrain: that the
    # same seed gives the same model is tests/test_train.py::test_same_seed_gives_the_same_model)
    from frictiongym.cli import build_parser

    parsed = build_parser().parse_args(compare_line[1:])
    assert (parsed.timesteps, parsed.n_envs, parsed.quick, parsed.scenarios) == ("2048", "4", True, ["ideal"])
