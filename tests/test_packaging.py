"""The distribution: a built wheel holds every module and data file and imports outside the checkout.

Offline: the wheel is built with the setuptools of this venv (``--no-build-isolation``, the
``test`` extra installs it) and nothing is fetched from a package index (``--no-index``)."""

from __future__ import annotations

import os
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

pytestmark = pytest.mark.slow  # builds a wheel; its copy compiles the kernels cold

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def wheel(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("wheel")
    # the build backend of pyproject's build-system (setuptools) is the venv's: no index needed
    proc = subprocess.run(
        [sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation", "--no-index", "-q"]
        + ["-w", str(out), str(ROOT)],
        capture_output=True,
        text=True,
        timeout=300,
    )
    if proc.returncode != 0:
        pytest.fail(f"pip wheel failed: {proc.stderr[-2000:]}")
    (whl,) = out.glob("frictiongym-*.whl")
    return whl


def test_wheel_contains_every_source_module_and_data_file(wheel: Path) -> None:
    names = set(zipfile.ZipFile(wheel).namelist())
    mapping = {
        "cli": "frictiongym/cli",
        "envs": "frictiongym/envs",
        "agents": "frictiongym/agents",
        "train": "frictiongym/train",
        "eval": "frictiongym/eval",
    }
    expected = []
    for folder, pkg in mapping.items():
        for path in (ROOT / folder).rglob("*"):
            if path.suffix in {".py", ".yml", ".csv"} and "__pycache__" not in path.parts:
                expected.append(f"{pkg}/{path.relative_to(ROOT / folder).as_posix()}")
    expected += ["frictiongym/__init__.py", "frictiongym/__main__.py", "frictiongym/py.typed"]  # the root package
    missing = sorted(e for e in expected if e not in names)
    assert not missing, f"not in the wheel: {missing}"
    assert not any(
        n.split("/")[0] in {"cli", "envs", "agents", "train", "eval", "tests", "benchmarks"} for n in names
    ), "generic top-level module"


def test_wheel_contains_the_pretrained_policies(wheel: Path) -> None:
    """Every file of every shipped policy (model, statistics, config, card) is package data."""
    names = set(zipfile.ZipFile(wheel).namelist())
    shipped = ROOT / "agents" / "data" / "pretrained"
    policies = sorted(p for p in shipped.iterdir() if (p / "card.json").is_file())
    assert len(policies) >= 2, "no pretrained policies in the checkout"
    expected = [
        f"frictiongym/agents/{f.relative_to(ROOT / 'agents').as_posix()}"
        for p in policies
        for f in p.iterdir()
        if f.is_file()
    ]
    for p in policies:
        for required in ("model.zip", "vecnormalize.pkl", "config.yaml", "card.json", "card.md"):
            assert f"frictiongym/agents/data/pretrained/{p.name}/{required}" in expected
    missing = sorted(e for e in expected if e not in names)
    assert not missing, f"not in the wheel: {missing}"


def test_wheel_imports_and_runs_outside_the_checkout(wheel: Path, tmp_path: Path) -> None:
    target = tmp_path / "site"
    subprocess.run(
        [sys.executable, "-m", "pip", "install", "--no-deps", "--no-index", "-q", "--target", str(target), str(wheel)],
        check=True,
        capture_output=True,
        timeout=300,
    )
    code = (
        "import frictiongym, gymnasium as gym; import frictiongym.envs.core as c; assert 'site' in c.__file__;"
        "e = gym.make('frictiongym/FrictionDamper-v0'); e.reset(seed=0); e.step(e.action_space.sample());"
        "from frictiongym.cli import main; raise SystemExit(main(['simulate', '--cycles', '2', '--settle', '0.05', '--json']))"
    )
    env = {**os.environ, "PYTHONPATH": str(target)}
    proc = subprocess.run(
        [sys.executable, "-c", code], cwd=tmp_path, env=env, capture_output=True, text=True, timeout=300
    )
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert '"p_dis_w"' in proc.stdout


def test_training_without_the_train_extra_is_a_one_line_error(tmp_path: Path) -> None:
    """In a fresh process where torch cannot be imported (as in the core install)."""
    code = (
        "import sys, importlib.abc\n"
        "class NoTorch(importlib.abc.MetaPathFinder):\n"
        "    def find_spec(self, name, path=None, target=None):\n"
        "        if name.split('.')[0] == 'torch':\n"
        "            raise ModuleNotFoundError(f\"No module named '{name}'\", name=name)\n"
        "sys.meta_path.insert(0, NoTorch())\n"
        "from frictiongym.cli import main\n"
        "raise SystemExit(main(['train', '--timesteps', '10', '--out', sys.argv[1]]))\n"
    )
    proc = subprocess.run([sys.executable, "-c", code, str(tmp_path)], capture_output=True, text=True, timeout=300)
    err = proc.stderr.strip()
    assert proc.returncode == 2, err
    assert len(err.splitlines()) == 1 and "frictiongym[train]" in err and "torch" in err
