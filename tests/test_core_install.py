"""What a user gets from the core install and the repository (issue 12): tables without
matplotlib, ``python -m frictiongym``, the licence and the citation file."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[1]
#: matplotlib made unimportable, as in the core install
NO_MATPLOTLIB = (
    "import sys\n"
    "sys.modules['matplotlib'] = None\n"
    "from frictiongym.cli import main\n"
    "raise SystemExit(main(sys.argv[1:]))\n"
)


def _without_matplotlib(argv: list[str], cwd: Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-c", NO_MATPLOTLIB, *argv], capture_output=True, text=True, timeout=600, cwd=cwd
    )


@pytest.mark.slow
def test_eval_without_matplotlib_writes_tables_and_says_so(
    tmp_path: Path, ideal_id: str, tiny_eval_flags: list[str]
) -> None:
    out = tmp_path / "eval"
    proc = _without_matplotlib(
        ["eval", "--env", ideal_id, "--agents", "constant:50", *tiny_eval_flags, "--no-cache", "--out", str(out)],
        tmp_path,
    )
    assert proc.returncode == 0, proc.stderr
    notes = [line for line in proc.stderr.splitlines() if "need matplotlib" in line]
    assert len(notes) == 1 and "frictiongym[plot]" in notes[0]
    # the tables, and the claim that marks the folder as holding an evaluation's results
    assert {p.name for p in out.iterdir()} == {"results.csv", "episodes.csv", "results.json", ".frictiongym-eval"}
    assert "constant:50" in proc.stdout


@pytest.mark.slow
def test_paper_without_matplotlib_writes_tables_and_says_so(tmp_path: Path) -> None:
    out = tmp_path / "paper"
    proc = _without_matplotlib(["paper", "--quick", "--out", str(out)], tmp_path)
    assert proc.returncode == 0, proc.stderr
    notes = [line for line in proc.stderr.splitlines() if "need matplotlib" in line]
    assert len(notes) == 1 and "frictiongym[plot]" in notes[0]
    names = {p.name for p in out.iterdir()}
    assert {"paper.json", "sweep_table3.csv", "comparison_table2.csv"} <= names
    assert not any(n.endswith(".png") for n in names)


@pytest.mark.slow
def test_python_dash_m_runs_the_cli(tmp_path: Path) -> None:
    proc = subprocess.run(
        [sys.executable, "-m", "frictiongym", "--version"], capture_output=True, text=True, timeout=120, cwd=tmp_path
    )
    assert proc.returncode == 0 and proc.stdout.strip().startswith("frictiongym ")
    proc = subprocess.run(
        [sys.executable, "-m", "frictiongym", "eval", "--agents", "nope"],
        capture_output=True,
        text=True,
        timeout=120,
        cwd=tmp_path,
    )
    assert proc.returncode == 2 and len(proc.stderr.strip().splitlines()) == 1


def test_license_and_citation_match_the_package() -> None:
    pyproject = (ROOT / "pyproject.toml").read_text()  # (tomllib is Python 3.11+)
    assert re.search(r'^license = \{ text = "MIT" \}$', pyproject, re.M)
    project = {"version": re.search(r'^version = "([^"]+)"$', pyproject, re.M).group(1)}  # type: ignore[union-attr]
    assert (ROOT / "LICENSE").read_text().startswith("MIT License")
    cff = yaml.safe_load((ROOT / "CITATION.cff").read_text())
    assert cff["cff-version"] == "1.2.0" and cff["version"] == project["version"] and cff["license"] == "MIT"
    (paper,) = cff["references"]
    assert paper["title"].startswith("Determination of normal force for optimal energy dissipation")
    assert [a["family-names"] for a in paper["authors"]] == ["Buaka", "Masson", "Micheau"]
    assert "doi" not in paper  # the source text gives none: never invented
    changelog = (ROOT / "CHANGELOG.md").read_text()
    # a released version has its section; a development version (X.Y.Z.devN) is the Unreleased one
    released = not re.search(r"\.dev\d+$", project["version"])
    assert "## [Unreleased]" in changelog and (f"## [{project['version']}]" in changelog or not released)
    assert "## [0.1.0]" in changelog


@pytest.mark.parametrize("command", ["eval", "paper"])
def test_no_figures_flag_stays_silent(command: str) -> None:
    from frictiongym.cli.commands.options import figures_possible

    assert figures_possible(command, wanted=False) is False
