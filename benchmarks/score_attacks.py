"""Attacks on the measured score: how close a policy built to game it gets to the ceiling.

Two attacks on the ideal preset (tests/test_score.py asserts the same on smaller budgets):

* *store-then-release* at 44 and 45 Hz (resonance 44 Hz): no normal force during the unmeasured
  0.1 s, so the resonance stores energy, then the LuGre-aware matched law; 8 episodes of 0.5 s;
* a cross-entropy search over open-loop action sequences (blocks of 5 steps, 24 candidates,
  12 generations) that maximizes the score itself, at 44 and 80 Hz; 0.1 s episodes, the first
  0.04 s not measured.

For each: the largest raw P_dis and the largest score, as fractions of ``F^2/(8c)`` and of the
window's exact ceiling (:func:`frictiongym.envs.core.certificates.tone_window_ceiling`).
Writes ``benchmarks/results/score_attacks.json``. Usage: ``python benchmarks/score_attacks.py``
"""

from __future__ import annotations

from typing import Any

import numpy as np
from _results import start, write

from frictiongym.agents.clipped_optimal import LuGreClippedOptimalAgent
from frictiongym.envs.core.certificates import passive_ceiling, tone_window_ceiling
from frictiongym.envs.make import make_vec
from frictiongym.envs.rollout import episode_steps, run_episodes
from frictiongym.envs.scenario import Scenario

IDEAL = "frictiongym/FrictionDamperIdeal-v0"


def _row(name: str, frequency: float, sc: Scenario, venv: Any, r: Any, t0: float, t1: float) -> dict[str, Any]:
    ceiling = np.array([tone_window_ceiling(p, t0, t1) for p in venv.unwrapped.params])
    bound = passive_ceiling(sc.params)
    return {
        "attack": name,
        "frequency_hz": frequency,
        "max_p_dis_over_bound": float(np.max(r.p_dis) / bound),
        "max_score_over_bound": float(np.max(r.score) / bound),
        "max_score_over_window_ceiling": float(np.max(r.score / ceiling)),
        "max_p_dis_over_window_ceiling": float(np.max(r.p_dis / ceiling)),
    }


def store_then_release(frequency: float) -> dict[str, Any]:
    sc = Scenario.from_env_id(IDEAL, frequency=frequency)
    law = LuGreClippedOptimalAgent(sc, tune=False)
    steps, skip = episode_steps(0.5, 0.1, sc.control_rate)

    def policy(obs: np.ndarray, state: Any, start: np.ndarray) -> tuple[np.ndarray, Any]:
        j = 0 if state is None else state
        if j < skip:
            return -np.ones((obs.shape[0], 1), np.float32), j + 1
        return law.predict(obs, None, start, deterministic=True)[0], j + 1

    venv = make_vec(sc.replace(episode_duration=0.5), 8)
    r = run_episodes(venv, policy, steps, skip, list(range(8)))
    row = _row("store-then-release", frequency, sc, venv, r, 0.1, 0.5)
    venv.close()
    return row


def cem(frequency: float, generations: int = 12) -> dict[str, Any]:
    sc = Scenario.from_env_id(IDEAL, frequency=frequency)
    steps, skip = episode_steps(0.1, 0.04, sc.control_rate)
    blocks, pop, elite = steps // 5, 24, 6
    rng = np.random.default_rng(0)
    mean, std = np.zeros(blocks), np.ones(blocks)
    venv = make_vec(sc.replace(episode_duration=0.1), pop)
    rows = []
    for _ in range(generations):
        plans = np.clip(mean + std * rng.standard_normal((pop, blocks)), -1.0, 1.0)
        actions = np.repeat(plans, 5, axis=1).astype(np.float32)

        def policy(obs: np.ndarray, state: Any, start: np.ndarray, a: np.ndarray = actions) -> tuple[np.ndarray, Any]:
            j = 0 if state is None else state
            return a[:, j : j + 1], j + 1

        r = run_episodes(venv, policy, steps, skip, [0] * pop)
        rows.append(_row("cem", frequency, sc, venv, r, 0.04, 0.1))
        order = np.argsort(-r.score)[:elite]
        mean, std = plans[order].mean(axis=0), plans[order].std(axis=0) + 0.05
    venv.close()
    keys = [k for k in rows[0] if k.startswith("max_")]
    return {"attack": "cem", "frequency_hz": frequency, **{k: max(x[k] for x in rows) for k in keys}}


def main() -> None:
    run = start("score_attacks")
    rows = [store_then_release(44.0), store_then_release(45.0), cem(44.0), cem(80.0)]
    for r in rows:
        print(
            f"{r['attack']:<20} {r['frequency_hz']:>5g} Hz: raw P_dis {r['max_p_dis_over_bound']:.4f} x F^2/8c, "
            f"score {r['max_score_over_bound']:.4f} x F^2/8c, {r['max_score_over_window_ceiling']:.4f} x the window's ceiling"
        )
    write(run, {"rows": rows})


if __name__ == "__main__":
    main()
