"""The measured score cannot be gamed: no action sequence scores above the window's own ceiling.

The score of an episode is ``(D - max(0, E(t0) - E(T))) / (T - t0)`` (:func:`frictiongym.envs.rollout.window_score`):
the contact dissipation of the measured window less any drop of stored energy across it. Over
a window the energy identity and ``f v - c v^2 <= f^2 / (4c)`` bound it by
``(1 / (4c)) int_{t0}^{T} F^2 cos^2(w t + phase) dt / (T - t0)``, which over whole periods is
``F^2 / (8c)``. The attacks: *store-then-release* (no normal force during the unmeasured start,
so the resonance builds up energy, then the LuGre-aware matched law, which spends it in the
window: its raw P_dis is above ``F^2/(8c)``) and a cross-entropy search over open-loop action
sequences that maximizes the score itself, on resonance and off it.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from frictiongym.agents.clipped_optimal import LuGreClippedOptimalAgent
from frictiongym.envs.core.certificates import tone_window_ceiling
from frictiongym.envs.make import make_vec
from frictiongym.envs.rollout import episode_steps, run_episodes, window_score
from frictiongym.envs.scenario import Scenario

IDEAL = "frictiongym/FrictionDamperIdeal-v0"


def window_ceilings(venv, t0: float, t1: float) -> np.ndarray:
    """Per copy: the exact ceiling (W) of the window [t0, t1] of its episode's tone."""
    return np.array([tone_window_ceiling(p, t0, t1) for p in venv.unwrapped.params])


def test_the_window_ceiling_is_the_bound_over_whole_periods():
    from frictiongym.envs.core.params import ideal_params

    p = ideal_params(frequency=80.0).replace(phase=0.3)
    assert tone_window_ceiling(p, 0.1, 0.1 + 32 / 80.0) == pytest.approx(p.amplitude**2 / (8 * p.damping), rel=1e-12)
    with pytest.raises(ValueError, match="window"):
        tone_window_ceiling(p, 0.2, 0.1)


def test_window_score_charges_a_drop_and_credits_no_rise():
    got = window_score(np.array([1.0, 1.0, 1.0]), np.array([0.5, 0.2, 0.2]), np.array([0.2, 0.2, 0.9]), 0.5)
    assert got.tolist() == pytest.approx([(1.0 - 0.3) / 0.5, 2.0, 2.0])
    with pytest.raises(ValueError, match="window"):
        window_score(np.ones(1), np.ones(1), np.ones(1), 0.0)


@pytest.mark.parametrize("frequency", [44.0, 45.0])
def test_store_then_release_scores_below_the_ceiling(frequency):
    sc = Scenario.from_env_id(IDEAL, params={"frequency": frequency}, full_state=False)
    law = LuGreClippedOptimalAgent(sc, tune=False)  # the matched gains
    duration, transient = 0.5, 0.1
    steps, skip = episode_steps(duration, transient, sc.control_rate)

    def store_then_release(obs, state, start):
        j = 0 if state is None else state
        if j < skip:  # no normal force while nothing is measured: the resonance stores energy
            return -np.ones((obs.shape[0], 1), np.float32), j + 1
        return law.predict(obs, None, start, deterministic=True)[0], j + 1

    venv = make_vec(sc.replace(episode_duration=duration), 4)
    r = run_episodes(venv, store_then_release, steps, skip, [0, 1, 2, 3])
    ceiling = window_ceilings(venv, transient, duration)
    venv.close()
    # the attack is real: the raw dissipation over the window is above F^2/(8c) ...
    bound = sc.params.amplitude**2 / (8 * sc.params.damping)
    assert np.all(r.p_dis > 1.03 * bound)
    assert np.all(r.stored_energy_drop > 0)
    # ... and the score charges what came out of storage
    assert np.all(r.score <= ceiling * (1 + 1e-9)), (r.score, ceiling)


def test_store_then_release_through_evaluate():
    # the same attack as a user would run it (an agent), scored by evaluate: the headline
    # (power, ratios) is the score, at most the bound; the raw P_dis is reported beside it
    from frictiongym.agents.base import CommandAgent
    from frictiongym.eval.evaluate import EvalSettings, evaluate

    sc = Scenario.from_env_id(IDEAL, params={"frequency": 44.0})

    class StoreThenRelease(CommandAgent):
        name = "store-then-release"

        def __init__(self, scenario: Scenario) -> None:
            super().__init__(scenario)
            self.law = LuGreClippedOptimalAgent(scenario, tune=False)

        def initial_state(self, obs):
            return np.zeros(obs.shape[0], dtype=np.int64)

        def commands(self, obs, state):
            u = np.where(state < 200, self.params.u_min, self.law.commands(obs, None)[0])
            return u, state + 1

    settings = EvalSettings(seeds=(0,), episodes=2, quick=True)
    res = evaluate([StoreThenRelease(sc)], [sc], settings).scenarios[0].agents[0]
    assert res.ratio_bound is not None
    assert float(res.p_dis.mean()) > res.power.mean  # the charged drop
    assert np.all(res.score <= res.p_dis)
    assert res.ratio_bound.mean <= 1.0 + 1.0 / (2 * math.pi * 44.0 * 0.4)  # window ceiling, not whole periods


@pytest.mark.parametrize("frequency", [44.0, 80.0])
def test_a_score_maximizing_search_stays_below_the_ceiling(frequency):
    # cross-entropy search over open-loop action sequences (blocks of 5 steps) for the highest score
    sc = Scenario.from_env_id(IDEAL, params={"frequency": frequency})
    duration, transient = 0.1, 0.04
    steps, skip = episode_steps(duration, transient, sc.control_rate)
    blocks, pop, elite = steps // 5, 24, 6
    rng = np.random.default_rng(0)
    mean, std = np.zeros(blocks), np.ones(blocks)
    venv = make_vec(sc.replace(episode_duration=duration), pop)
    best = -math.inf
    for _ in range(6):
        plans = np.clip(mean + std * rng.standard_normal((pop, blocks)), -1.0, 1.0)
        actions = np.repeat(plans, 5, axis=1).astype(np.float32)

        def policy(obs, state, start, actions=actions):
            j = 0 if state is None else state
            return actions[:, j : j + 1], j + 1

        r = run_episodes(venv, policy, steps, skip, [0] * pop)
        ceiling = window_ceilings(venv, transient, duration)
        assert np.all(r.score <= ceiling * (1 + 1e-9)), (r.score.max(), ceiling.max())
        order = np.argsort(-r.score)[:elite]
        mean, std = plans[order].mean(axis=0), plans[order].std(axis=0) + 0.05
        best = max(best, float(r.score.max()))
    venv.close()
    assert best > 0.0


def test_the_score_is_p_dis_in_a_steady_state():
    # a constant command in the default evaluation window: nothing stored is spent, so the score
    # is the dissipated power up to the one-sided end-point fluctuation
    from frictiongym.eval.evaluate import EvalSettings, evaluate

    sc = Scenario.from_env_id(IDEAL, params={"frequency": 80.0})
    res = evaluate(["constant:60"], [sc], EvalSettings(seeds=(0, 1), episodes=2)).scenarios[0].agents[0]
    assert np.allclose(res.score, res.p_dis, rtol=2e-3)
    assert np.all(res.score <= res.p_dis)


def test_evaluations_are_ranked_by_the_score():
    pytest.importorskip("stable_baselines3")
    from frictiongym.train.callbacks import selection_score

    # a row whose P_dis was bought with stored energy ranks by what it scored
    assert selection_score({"score_mean_w": 30.0, "p_dis_mean_w": 40.0}) == 30.0
    assert selection_score({"p_dis_mean_w": 40.0}) == 40.0  # an evaluations.csv written before 0.3


def test_held_out_evaluations_measure_an_event_whole_as_the_evaluation_does() -> None:
    """The held-out evaluation during training leaves out the first half of an episode, except
    on an event (pulse, burst), which it measures from t = 0, as the evaluation does: on every
    broadband scenario the two agree on whether the start is measured."""
    from frictiongym.eval.evaluate import EvalSettings, unmeasured_start
    from frictiongym.eval.suites import load_suite
    from frictiongym.train.callbacks import held_out_unmeasured_steps

    scenarios = load_suite("broadband").scenarios
    assert {s.label for s in scenarios if s.is_event} == {"pulse-400N-4ms", "burst-45Hz-5cycles"}
    for s in scenarios:
        whole = unmeasured_start(EvalSettings(), s) == 0.0
        assert (held_out_unmeasured_steps(s) == 0) == whole
        assert held_out_unmeasured_steps(s) in (0, s.episode_steps // 2)
