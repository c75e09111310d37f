"""Ship a trained run as a pretrained policy: strip the optimizer state, write the model card.

    python benchmarks/ship_pretrained.py RUN NAME [--description TEXT] [--train-commit SHA]

RUN is a ``frictiongym train`` run folder (``model.zip``, ``vecnormalize.pkl``, ``config.yaml``,
``status.json``). Writes ``agents/data/pretrained/NAME/``: ``model.zip`` with the optimizer's
state dropped (checked: the stripped model predicts exactly as the trained one on 4096 random
observations), the statistics, the config, the held-out learning curve (``evaluations.csv``),
``card.json`` and ``card.md``. The card's score is the policy's measured score under the
protocol of ``frictiongym eval`` (its default episode seeds, episodes, duration and unmeasured
start), with its Student-t 95 % interval over the episodes, and its ratios to the scenario's
best constant and best known programme (the references ``frictiongym eval --optimum`` uses).
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import shlex
import shutil
import sys
import tempfile
from pathlib import Path
from typing import Any

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "benchmarks"))

from _results import cpu_model  # noqa: E402

from frictiongym.agents.pretrained import CARD_FILE, CARD_MARKDOWN, PRETRAINED_DIR, render_card  # noqa: E402
from frictiongym.agents.sb3_loader import SB3Agent, load_sb3_model  # noqa: E402
from frictiongym.envs.io import atomic_write_json, atomic_write_text, git_commit  # noqa: E402

#: Random observations on which the stripped model must act exactly as the trained one.
CHECK_OBSERVATIONS = 4096
COPIED = ("vecnormalize.pkl", "config.yaml", "evaluations.csv")
#: The code the card's commit stamp covers (``+dirty`` if it differs from HEAD); the shipped
#: folders themselves are left out, since this script writes them.
CODE = ("benchmarks", ":!benchmarks/results", "envs", "agents", ":!agents/data/pretrained", "eval", "train")


def strip_optimizer(model: Any) -> list[str]:
    """Drop the state (Adam's moments) of every optimizer the model saves; the names stripped.
    The optimizer objects stay (SB3's loader matches every saved state dict by name)."""
    names, _ = model._get_torch_save_params()
    stripped = []
    for name in names:
        if not name.endswith("optimizer"):
            continue
        obj = model
        for part in name.split("."):
            obj = getattr(obj, part)
        obj.state.clear()
        stripped.append(name)
    return stripped


def ship_model(algo: str, run: Path, dest: Path) -> dict[str, Any]:
    """The stripped model into ``dest/model.zip``, checked to predict as the trained one."""
    model = load_sb3_model(algo, run / "model.zip", device="cpu")
    rng = np.random.default_rng(0)
    obs = rng.standard_normal((CHECK_OBSERVATIONS, *model.observation_space.shape)).astype(np.float32)
    before, _ = model.predict(obs, deterministic=True)
    stripped = strip_optimizer(model)
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "model.zip"
        model.save(path)
        again = load_sb3_model(algo, path, device="cpu")
        after, _ = again.predict(obs, deterministic=True)
        if not np.array_equal(before, after):
            raise RuntimeError("the stripped model does not predict as the trained one")
        dest.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(path, dest / "model.zip")
    return {
        "model_bytes": (dest / "model.zip").stat().st_size,
        "trained_model_bytes": (run / "model.zip").stat().st_size,
        "optimizer_state_stripped": stripped,
        "identical_predictions_checked_on": CHECK_OBSERVATIONS,
    }


def versions() -> dict[str, str]:
    import gymnasium
    import numba
    import stable_baselines3
    import torch

    return {
        "python": platform.python_version(),
        "torch": torch.__version__,
        "stable_baselines3": stable_baselines3.__version__,
        "gymnasium": gymnasium.__version__,
        "numpy": np.__version__,
        "numba": numba.__version__,
    }


def measure(algo: str, dest: Path, scenario: Any) -> tuple[dict[str, Any], dict[str, Any], float]:
    """(score, protocol, eval wall s): the shipped files in ``dest`` under ``frictiongym eval``'s defaults."""
    import time

    from frictiongym.agents.cache import TuningCache
    from frictiongym.eval.evaluate import EvalSettings, evaluate_agent, scenario_reference

    settings = EvalSettings(optimum=True)
    ref = scenario_reference(scenario, cache=TuningCache(), with_optimum=True, settings=settings)
    best_constant = float(ref.best_constant["power"])
    best_known = None if ref.optimum is None else float(ref.optimum["power"])
    t0 = time.perf_counter()
    agent = SB3Agent(algo, dest)  # the shipped files, as load_pretrained loads them
    result = evaluate_agent(agent, scenario, settings, reference_power=(None, best_constant))
    wall = time.perf_counter() - t0
    score = {
        "mean_w": result.power.mean,
        "ci95_w": result.power.half_width,
        "std_w": result.power.std,
        "episodes": result.power.n,
        "per_episode_w": [float(x) for x in result.score],
        "p_dis_w": float(result.p_dis.mean()),
        "best_constant_w": best_constant,
        "ratio_best_constant": result.power.mean / best_constant,
        "best_known_w": best_known,
        "ratio_best_known": None if best_known is None else result.power.mean / best_known,
    }
    protocol = {
        k: v
        for k, v in settings.as_dict().items()
        if k in ("seeds", "episodes", "episode_duration_s", "transient_s", "confidence", "deterministic")
    }
    return score, protocol, wall


def suite_scenario(spec: str) -> Any:
    """The scenario ``LABEL`` of suite ``SUITE`` from ``SUITE:LABEL`` (e.g. ``frequency:ideal-80Hz``)."""
    from frictiongym.eval.suites import load_suite

    suite, sep, label = spec.partition(":")
    if not sep:
        raise SystemExit(f"--score-on expects SUITE:SCENARIO, e.g. frequency:ideal-80Hz, got {spec!r}")
    try:
        scenarios = {sc.label: sc for sc in load_suite(suite).scenarios}
    except ValueError as exc:
        raise SystemExit(f"--score-on: {exc}") from None
    if label not in scenarios:
        raise SystemExit(f"suite {suite!r} has no scenario {label!r}; it has {', '.join(scenarios)}")
    return scenarios[label]


def build_card(
    name: str, run: Path, description: str, train_commit: str | None, files: dict, score_on: Any = None
) -> dict[str, Any]:
    """The card of the policy shipped as ``name`` from ``run``, scored on its training scenario or,
    for a policy trained over a distribution (a generalist), on ``score_on``."""
    from frictiongym.eval.defaults import SCORE_DEFINITION
    from frictiongym.train.config import TrainConfig

    config = TrainConfig.from_yaml(run / "config.yaml")
    status = json.loads((run / "status.json").read_text())
    scenario = config.scenario if score_on is None else score_on
    score, protocol, eval_wall = measure(config.algo, PRETRAINED_DIR / name, scenario)
    return {
        "name": name,
        "description": description,
        "algorithm": config.algo,
        "scenario": scenario.to_dict(),
        **({} if score_on is None else {"training_scenario": config.scenario.to_dict()}),
        "hyperparameters": {
            "n_envs": config.n_envs,
            "policy": config.policy,
            **config.hyperparams,
            "normalize": config.normalize,
            "frame_stack": config.frame_stack,
            "source": config.hyperparams_source if hasattr(config, "hyperparams_source") else None,
        },
        "seed": config.seed,
        "frames": int(status["timesteps"]),
        "budget_frames": int(config.total_timesteps),
        "training": {
            "wall_s": float(status["wall_s"]),
            "frames_per_second": float(status["frames_per_second"]),
            "machine": f"{cpu_model() or platform.machine()}, {len(os.sched_getaffinity(0))} cores shared with other jobs",
            "commit": train_commit,
            "versions": dict(getattr(config, "versions", {}) or {}),
        },
        "commit": git_commit(ROOT, CODE, untracked=True),
        "versions": versions(),
        "score": score,
        "score_definition": SCORE_DEFINITION.split(" Best known:")[0],
        "protocol": protocol,
        "eval_wall_s": eval_wall,
        "eval_command": f"frictiongym eval --optimum --env {scenario.env_id} "
        f"--agents pretrained:{name} best-constant my_agent.py:MyAgent"
        + ("" if not scenario.overrides else " --scenario SCENARIO.yml"),
        "files": files,
        "made_by": "python " + " ".join(shlex.quote(a) for a in sys.argv),
    }


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("run", type=Path)
    p.add_argument("name")
    p.add_argument("--description", default="")
    p.add_argument("--train-commit", default=None, help="the commit the run was trained at")
    p.add_argument(
        "--score-on",
        default=None,
        metavar="SUITE:SCENARIO",
        help="score the card on this suite scenario (a policy trained over a distribution, e.g. a generalist)",
    )
    args = p.parse_args(argv)
    score_on = None if args.score_on is None else suite_scenario(args.score_on)
    if not (args.run / "config.yaml").is_file() or not (args.run / "model.zip").is_file():
        raise SystemExit(f"{args.run} is not a frictiongym train run folder (no config.yaml and model.zip)")
    import torch

    torch.set_num_threads(1)  # as in training: more threads spin-wait on a busy machine
    if not args.name.replace("-", "").replace("_", "").isalnum():
        raise SystemExit(f"name must be letters, digits, - and _, got {args.name!r}")
    from frictiongym.train.config import TrainConfig

    algo = TrainConfig.from_yaml(args.run / "config.yaml").algo
    dest = PRETRAINED_DIR / args.name
    files = ship_model(algo, args.run, dest)
    for f in COPIED:
        if (args.run / f).is_file():
            shutil.copyfile(args.run / f, dest / f)
    card = build_card(args.name, args.run, args.description, args.train_commit, files, score_on)
    atomic_write_json(dest / CARD_FILE, card)
    atomic_write_text(dest / CARD_MARKDOWN, render_card(card))
    print(json.dumps({k: card[k] for k in ("name", "frames", "score", "files")}, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
