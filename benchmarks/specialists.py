"""Specialists at the generalists' hard points: what a policy of one frequency learns there.

Trains one PPO policy per variant on one fixed scenario with the frequency suite's observation
and reward options (``ppo_long_horizon.yml`` with the variant's changes), and evaluates each as
``frictiongym eval --optimum`` does on the ``frequency`` suite's scenario (3 seeds x 2 episodes
of 0.5 s from rest, the first 0.1 s not measured): its score (the dissipated power less any drop
of stored energy over the measured window, :func:`frictiongym.envs.rollout.window_score`)
against the best constant and the best known programme (the packaged table), with the
best-constant agent measured the same way.

- **Ideal preset at 44 Hz** (the undamped resonance of Table 1 is 44.1 Hz), the discount
  horizon and the episode length. There the best constant is within a few 0.1 % of the
  best known programme, so a policy below 1.0x has not learnt to let the mode ring up: lowering
  the normal force pays only after the amplitude has grown, over the ring-up of the lightly
  damped mode (``2m/c`` = 64 ms, Table 1; the best-constant agent is still 1 % short of its
  steady power after 0.1 s), which gamma 0.995 at 2 kHz (a 0.1 s horizon) discounts.
- **Paper preset at 20 Hz** (below its resonance of 28.2 Hz), where the [64, 64] generalist
  stays below the best constant: a specialist of the same net.

Writes ``benchmarks/results/specialists.json``::

    python benchmarks/specialists.py                  # 1M frames per variant, about 5 min on 2 cores
    python benchmarks/specialists.py --frames 200000
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

from _results import result_path, start, write

IDEAL, PAPER = "frictiongym/FrictionDamperIdeal-v0", "frictiongym/FrictionDamper-v0"

#: (label, env id, frequency in Hz, hyperparameter overrides, training episode duration in s)
VARIANTS: tuple[tuple[str, str, float, dict[str, float], float], ...] = (
    ("ideal 44 Hz, gamma 0.995, 0.25 s", IDEAL, 44.0, {}, 0.25),
    ("ideal 44 Hz, gamma 0.995, 1.0 s", IDEAL, 44.0, {}, 1.0),
    ("ideal 44 Hz, gamma 0.998, 0.5 s", IDEAL, 44.0, {"gamma": 0.998}, 0.5),
    ("ideal 44 Hz, gamma 0.999, 0.5 s", IDEAL, 44.0, {"gamma": 0.999, "gae_lambda": 0.98}, 0.5),
    ("paper 20 Hz, gamma 0.995, 0.25 s", PAPER, 20.0, {}, 0.25),
)
#: the frequency suite's observation and reward options (eval/suites/frequency.yml)
OPTIONS: dict[str, Any] = {"obs_range": "adaptive", "obs_frequency": True, "reward_normalization": "viscous"}
#: the packaged file whose other settings every variant keeps (net [64, 64], lr 1e-3, 32 envs)
BASE_FILE = "ppo_long_horizon.yml"


def run_variant(
    label: str, env_id: str, frequency: float, overrides: dict[str, float], episode_s: float, frames: int, folder: Path
) -> dict[str, Any]:
    from frictiongym.envs.scenario import Scenario
    from frictiongym.eval.evaluate import EvalSettings, evaluate
    from frictiongym.eval.suites import load_suite
    from frictiongym.train.config import resolve_config, resolve_hyperparams_file
    from frictiongym.train.trainer import train

    scenario = Scenario.from_env_id(env_id, params={"frequency": frequency}, episode_duration=episode_s, **OPTIONS)
    config = resolve_config(
        "ppo",
        scenario,
        timesteps=frames,
        seed=0,
        hyperparams_file=resolve_hyperparams_file(BASE_FILE),
        eval_freq=0,
    )
    config = dataclasses.replace(config, hyperparams={**config.hyperparams, **overrides})
    name = label.replace(" ", "_").replace(",", "").replace(".", "p")
    t0 = time.perf_counter()
    train(config, out=folder, name=name, quiet=True)
    wall = time.perf_counter() - t0
    # the frequency suite's scenario (its best known programme is packaged)
    (target,) = [
        sc for sc in load_suite("frequency").scenarios if sc.env_id == env_id and sc.params.frequency == frequency
    ]
    # the best-constant agent measured as the policy is: from rest, after the same 0.1 s
    result = evaluate(["best-constant", f"ppo:{folder / name}"], [target], EvalSettings(optimum=True))
    (row,) = result.scenarios
    constant, agent = row.agents
    ratio = agent.ratio_best_constant.mean
    print(
        f"{label:34s} {agent.power.mean:8.3f} W  {ratio:.3f}x the best constant, "
        f"{agent.ratio_optimum.mean:.3f}x the best known (the best-constant agent "
        f"{constant.ratio_best_constant.mean:.3f}x)  ({wall:.0f} s training)",
        flush=True,
    )
    return {
        "variant": label,
        "env_id": env_id,
        "frequency_hz": frequency,
        "hyperparameters": {k: config.hyperparams[k] for k in ("gamma", "gae_lambda")},
        "training_episode_s": episode_s,
        "frames": frames,
        "training_wall_s": wall,
        "scenario": target.label,
        "score_w": agent.power.mean,  # the score (window_score); p_dis_w is the raw dissipated power
        "p_dis_w": float(agent.p_dis.mean()),
        "best_constant_w": row.best_constant["power"],
        "best_known_w": float(row.optimum["power"]),
        "ratio_best_constant": ratio,
        "ratio_best_known": agent.ratio_optimum.mean,
        "best_constant_agent_ratio": constant.ratio_best_constant.mean,
        "best_constant_agent_ratio_best_known": constant.ratio_optimum.mean,
        "f_n_mean_n": float(agent.f_n_mean.mean()),
    }


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--frames", type=int, default=1_000_000, help="training frames per variant (default 1M)")
    p.add_argument("--out", type=Path, default=result_path("specialists"))
    args = p.parse_args(argv)
    run = start(args.out.stem, None if argv is None else [sys.argv[0], *argv])
    with tempfile.TemporaryDirectory() as tmp:
        rows = [run_variant(*v, args.frames, Path(tmp)) for v in VARIANTS]
    print("wrote", write(run, {"base_file": BASE_FILE, "options": OPTIONS, "variants": rows}, path=args.out))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
