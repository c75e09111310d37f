"""What a newcomer meets first: a training budget that says what it rounds to, one tuning cache
per user that the commands share and name, text tables aligned whatever the agent names, short
``repr`` of the result objects, user-facing text without the project tracker's numbers, and the
command lines of the README and the docs that parse (the cheap ones also run)."""

from __future__ import annotations

import re
import shlex
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from frictiongym.agents.adapters import as_agent
from frictiongym.cli import build_parser, main
from frictiongym.envs.scenario import Scenario
from frictiongym.eval.evaluate import EvalSettings, evaluate
from frictiongym.eval.report import format_table

ROOT = Path(__file__).resolve().parents[1]
IDEAL = "frictiongym/FrictionDamperIdeal-v0"
TINY_EVAL = ["--quick", "--seeds", "0", "--episodes", "1", "--episode-duration", "0.12", "--transient", "0.05"]


# ------------------------------------------------------------------ budgets that round
def test_a_budget_that_rounds_says_what_it_rounds_to() -> None:
    pytest.importorskip("stable_baselines3")
    from frictiongym.train.config import resolve_config

    scenario = Scenario.from_env_id(IDEAL)
    config = resolve_config("ppo", scenario, n_envs=4, timesteps=100)
    rollout = int(config.hyperparams["n_steps"]) * 4
    assert config.rollout_frames == rollout and config.trained_frames == rollout
    note = config.budget_note()
    assert note is not None and "100" in note and str(rollout) in note and "n_steps" in note
    exact = resolve_config("ppo", scenario, n_envs=4, timesteps=3 * rollout)
    assert exact.trained_frames == 3 * rollout and exact.budget_note() is None
    sac = resolve_config("sac", scenario, n_envs=1, timesteps=100)
    assert sac.rollout_frames is None and sac.trained_frames == 100 and sac.budget_note() is None


@pytest.mark.slow
def test_train_prints_the_rounded_budget_and_trains_it(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    pytest.importorskip("stable_baselines3")
    argv = ["train", "--env", IDEAL, "--timesteps", "100", "--n-envs", "4", "--out", str(tmp_path), "--name", "r"]
    assert main(argv) == 0
    printed = capsys.readouterr().out
    (line,) = [x for x in printed.splitlines() if "rounds up" in x]
    rounded = int(re.search(r"rounds up to (\d+)", line).group(1))  # type: ignore[union-attr]
    assert rounded > 100
    assert f"finished at {rounded} frames" in printed  # what it said is what it did


# ------------------------------------------------------------------ the tuning cache
@pytest.mark.slow
def test_the_commands_keep_the_tuning_cache_per_user_and_say_where(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    monkeypatch.delenv("FRICTIONGYM_CACHE_DIR", raising=False)
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "xdg"))
    monkeypatch.chdir(tmp_path)
    base = ["eval", "--env", IDEAL, "--agents", "best-constant", *TINY_EVAL, "--no-figures", "--no-progress"]
    assert main([*base, "--out", str(tmp_path / "a")]) == 0
    err = capsys.readouterr().err
    default = tmp_path / "xdg" / "frictiongym" / "tuning"
    assert err.count("tuning cache in") == 1 and str(default) in err
    assert list(default.glob("*.json")), "nothing cached in the per-user folder"
    assert not (tmp_path / "runs").exists()  # nothing in the working folder
    # --cache-dir moves it, --no-cache turns it off (and says nothing)
    assert main([*base, "--out", str(tmp_path / "b"), "--cache-dir", str(tmp_path / "mine")]) == 0
    assert str(tmp_path / "mine") in capsys.readouterr().err and list((tmp_path / "mine").glob("*.json"))
    assert main([*base, "--out", str(tmp_path / "c"), "--no-cache"]) == 0
    assert "tuning cache" not in capsys.readouterr().err


def test_the_cache_help_names_the_default_folder(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    from frictiongym.agents.cache import user_cache_dir

    monkeypatch.delenv("FRICTIONGYM_CACHE_DIR", raising=False)
    monkeypatch.setenv("XDG_CACHE_HOME", "/var/cache/someone")
    assert user_cache_dir() == Path("/var/cache/someone/frictiongym/tuning")
    monkeypatch.setenv("FRICTIONGYM_CACHE_DIR", "/elsewhere")
    assert user_cache_dir() == Path("/elsewhere")
    monkeypatch.delenv("FRICTIONGYM_CACHE_DIR")
    for command in ("eval", "compare"):
        with pytest.raises(SystemExit):
            build_parser().parse_args([command, "--help"])
        text = " ".join(capsys.readouterr().out.split())
        assert "per-user cache folder, here /var/cache/someone/frictiongym/tuning" in text, command


# ------------------------------------------------------------------ tables and reprs
@pytest.fixture(scope="module")
def labelled_result():
    long = "a custom law with a label much longer than the column"
    agents = [
        "constant:20",
        as_agent(lambda obs: np.array([0.3], np.float32), name=long),
        lambda obs: np.array([0.5], np.float32),
        lambda obs: np.array([0.6], np.float32),
    ]
    settings = EvalSettings(seeds=(0,), episodes=2, episode_duration=0.12, transient=0.05, quick=True)
    return long, evaluate(agents, [Scenario.from_env_id(IDEAL)], settings)


def test_tables_align_with_long_and_custom_agent_names(labelled_result) -> None:
    long, result = labelled_result
    names = [a.agent for a in result.scenarios[0].agents]
    assert names == ["constant:20", long, "<lambda>", "<lambda> (2)"]  # the label given; two lambdas told apart
    lines = format_table(result).splitlines()
    head = next(i for i, line in enumerate(lines) if line.lstrip().startswith("agent"))
    rows = lines[head + 2 : head + 2 + len(names)]
    assert [r.split("  ")[1].strip() for r in rows] == names
    # every row as wide as the header, each column starting where its header does
    assert {len(r) for r in rows} == {len(lines[head])}
    start = lines[head].index("score (W)") + len("score (W)")
    assert all(r[start - 1] != " " and r[start] == " " for r in rows)


def test_result_objects_have_a_short_repr(labelled_result) -> None:
    long, result = labelled_result
    for obj in (result, result.scenarios[0], result.scenarios[0].agents[1]):
        text = repr(obj)
        assert len(text) < 400, text
        assert "array(" not in text
    assert long in repr(result) and "ideal-80Hz" in repr(result)


# ------------------------------------------------------------------ text a user reads
#: What a user reads: the package (docstrings, help, shipped YAML), the docs, README, pyproject.
USER_FACING = ("envs", "agents", "eval", "train", "cli", "docs", "examples")
USER_FILES = ("README.md", "pyproject.toml", "mkdocs.yml", "CITATION.cff", "__init__.py", "__main__.py")
TRACKER = re.compile(r"\bissues? #?\d+", re.IGNORECASE)


def test_user_facing_text_cites_no_tracker_numbers() -> None:
    files = [ROOT / f for f in USER_FILES]
    for folder in USER_FACING:
        files += [p for p in (ROOT / folder).rglob("*") if p.suffix in (".py", ".yml", ".md", ".ipynb", ".csv")]
    hits = []
    for path in files:
        for n, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1):
            # an upstream project's tracker is a real reference (numba issue #6845)
            if TRACKER.search(re.sub(r"\b(numba|sb3|gymnasium|ray) issue #?\d+", "", line, flags=re.IGNORECASE)):
                hits.append(f"{path.relative_to(ROOT)}:{n}: {line.strip()}")
    assert not hits, "\n".join(hits)


def _command_lines(text: str) -> list[str]:
    """The ``frictiongym ...`` lines of the fenced code blocks (continuations joined, comments cut)."""
    lines: list[str] = []
    for block in re.findall(r"```[a-z]*\n(.*?)```", text, flags=re.DOTALL):
        joined = re.sub(r"\\\n\s*", " ", block)
        for line in joined.splitlines():
            line = line.strip().removeprefix("$ ")
            if line.startswith("frictiongym ") or line.startswith("python -m frictiongym "):
                lines.append(re.sub(r"\s+#.*$", "", line))
    return lines


DOC_PAGES = ("README.md", *(str(p.relative_to(ROOT)) for p in sorted((ROOT / "docs").glob("*.md"))))


def test_every_command_line_of_the_readme_and_docs_parses() -> None:
    commands = [(page, c) for page in DOC_PAGES for c in _command_lines((ROOT / page).read_text(encoding="utf-8"))]
    assert len(commands) > 20
    bad = []
    for page, line in commands:
        argv = shlex.split(line)
        argv = argv[3:] if argv[0] == "python" else argv[1:]
        try:
            build_parser().parse_args(argv)
        except SystemExit as exc:
            if exc.code != 0:  # --help and --version exit 0
                bad.append(f"{page}: {line}")
    assert not bad, "\n".join(bad)


@pytest.mark.slow
def test_the_cheap_command_lines_of_the_readme_run(tmp_path: Path) -> None:
    """Those that need no training and no tuning: simulate, the help of every command."""
    readme = _command_lines((ROOT / "README.md").read_text(encoding="utf-8"))
    cheap = [c for c in readme if c.split()[1] == "simulate" or c.endswith("--help")]
    assert any("simulate" in c for c in cheap) and any("--help" in c for c in cheap)
    for line in cheap:
        argv = shlex.split(line)
        argv = [sys.executable, "-m", "frictiongym", *(argv[3:] if argv[0] == "python" else argv[1:])]
        proc = subprocess.run(argv, cwd=tmp_path, capture_output=True, text=True, timeout=300)
        assert proc.returncode == 0, (line, proc.stderr[-2000:])
        assert proc.stdout.strip(), line
