"""The documentation site builds in strict mode (every warning an error), with the CLI
reference generated from the parsers. Skipped without the ``docs`` extra."""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
from pathlib import Path

import pytest

pytest.importorskip("mkdocs")
pytest.importorskip("material")
pytest.importorskip("mkdocstrings_handlers.python")

ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.slow
def test_docs_build_strictly(tmp_path: Path) -> None:
    site = tmp_path / "site"
    env = {**os.environ, "NO_MKDOCS_2_WARNING": "1"}
    proc = subprocess.run(
        [sys.executable, "-m", "mkdocs", "build", "--strict", "--site-dir", str(site)],
        cwd=ROOT,
        env=env,
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "WARNING" not in proc.stderr, proc.stderr
    # the generated CLI reference holds every subcommand's --help, e.g. eval's --vecnormalize
    cli = (site / "cli" / "index.html").read_text(encoding="utf-8")
    from frictiongym.cli import build_parser

    (sub,) = [a for a in build_parser()._actions if isinstance(a, argparse._SubParsersAction)]
    assert len(sub.choices) >= 8
    for name in sub.choices:
        assert f"usage: frictiongym {name} " in cli, name
    assert "--vecnormalize" in cli
    # the API reference is rendered from the source (a docstring of the Scenario class)
    api = (site / "api" / "scenario" / "index.html").read_text(encoding="utf-8")
    assert "frictiongym.envs.scenario.Scenario" in api
    assert "One experiment on the damper" in api
    # the snippets came in (README's quick start, the example's class)
    assert "constraints-cpu.txt" in (site / "getting-started" / "index.html").read_text(encoding="utf-8")
    agents = (site / "agents" / "index.html").read_text(encoding="utf-8")
    assert "VelocityThreshold" in agents and "command_for_normal_force" in agents and "grip" in agents
    # the env tables are generated from the registered ids and the presets
    envs = (site / "environments" / "index.html").read_text(encoding="utf-8")
    assert "frequency 30-120 Hz" in envs and "[-200, 200] V" in envs
    assert "<code>pad_force_loss</code>" in envs
