"""The achievable optimum (eval.optimum), its certificates (eval.certificates), the LuGre-aware
clipped-optimal law and ``frictiongym optimum``. Small budgets: each finder call is a few s."""

from __future__ import annotations

import dataclasses
import json
import math

import numpy as np
import pytest
from frictiongym.agents import optimum as opt
from frictiongym.agents.cache import TuningCache, cache_key
from frictiongym.agents.optimum import OptimumSettings, find_optimum
from frictiongym.envs.core.analytic import power_bound
from frictiongym.envs.core.certificates import coulomb_qp_bounds, harmonic_active_bound, passive_ceiling
from frictiongym.envs.core.params import DamperParams, ideal_params
from frictiongym.envs.scenario import Scenario

pytestmark = pytest.mark.slow  # the optimum search (CMA-ES) and its certificates


def S(p: DamperParams, control_rate: float = 2000.0) -> Scenario:
    """The scenario of parameters ``p`` at ``control_rate``."""
    return Scenario.from_kwargs(params=p, control_rate=control_rate)


#: A small budget for the tests.
TINY = OptimumSettings(
    settle_time=0.2, measure_cycles=2, offsets=2, final_offsets=4, grid=8, compass_iterations=8, cma_generations=4
)


def test_coulomb_known_answer_matches_qp_bound():
    # A weak contact (mu F_N,max = 5 N against F = 80 N) slides all the time: the best programme
    # is the full normal force throughout, and the semi-active QP (two velocity sign changes per
    # period, 16 intervals) agrees with it to 0.5 %; the certified harmonic bound lies above.
    p = ideal_params(frequency=80.0, friction_model="coulomb", u_max=10.0)
    res = find_optimum(S(p), cache=TuningCache(), settings=TINY)
    b = coulomb_qp_bounds(p, 48, 16)
    assert res.bang_bang["command_high"] == pytest.approx(10.0)
    assert abs(res.power - b.semi_active_qp) / b.semi_active_qp < 5e-3
    assert res.power <= b.harmonic_active_bound
    assert res.power <= b.active_qp * (1 + 1e-3)
    assert b.active_qp <= b.harmonic_active_bound * (1 + 1e-9) <= b.passive_ceiling


def test_bounds_are_ordered_and_ceiling_is_matched_load():
    p = ideal_params(frequency=80.0, friction_model="coulomb")
    assert passive_ceiling(p) == pytest.approx(p.amplitude**2 / (8 * p.damping))
    # with an unlimited contact the harmonic bound reaches the matched load F^2/(8c)
    big = ideal_params(frequency=80.0, friction_model="coulomb", u_max=1e5)
    assert harmonic_active_bound(big) == pytest.approx(power_bound(big.amplitude, big.damping), rel=1e-9)
    with pytest.raises(ValueError, match="friction_model"):
        coulomb_qp_bounds(ideal_params())


def test_programme_layout_and_phase_independence():
    p = ideal_params(frequency=80.0)
    cache = TuningCache()
    a = find_optimum(S(p), cache=cache, settings=TINY)
    assert a.mode == "per-step-period" and a.bins == 25 and a.sequence_steps == 25
    assert len(a.commands_per_step) == 25 and a.measure_cycles == 2
    assert a.power >= a.structured_power * (1 - 1e-12)
    assert 0 < a.power < a.power_bound
    # the bang-bang optimum holds F_N,max for part of each half-period, 0 N otherwise
    assert a.bang_bang["command_high"] == pytest.approx(200.0, rel=0.05)
    # the grid phase: the excitation shifted by 0.37 control step (not a whole step) against
    # the control grid gives the same power for the programme, to 0.2 %
    lay = opt._layout(S(p), TINY)
    w_tc = 2 * math.pi * p.frequency / 2000.0
    shifted = opt._Evaluator(dataclasses.replace(lay, params=lay.params.replace(phase=0.37 * w_tc)))
    p_shift = float(shifted.power(np.array(a.table), 16)[0])
    assert abs(a.power - p_shift) / a.power < 2e-3
    # and the mean over grid offsets does not hang on which offsets are sampled: 7 vs 16 points
    ev = opt._Evaluator(lay)
    p7, p16 = (float(ev.power(np.array(a.table), n)[0]) for n in (7, 16))
    assert abs(p7 - p16) / p16 < 2e-3
    assert abs(a.power - p16) / p16 < 2e-3  # TINY: 4 final offsets


def test_phase_locked_layout_for_non_integer_period():
    lay = opt._layout(S(ideal_params(frequency=45.0)), TINY)
    assert lay.mode == "phase-locked" and lay.bins == 23 and lay.sequence_steps == 200
    # measure window stretched to whole periods that are whole control steps (9 periods = 400 steps)
    assert lay.measure_cycles == 9 and lay.measure_steps == 400
    lay = opt._layout(S(ideal_params(frequency=100.0)), TINY)
    assert lay.mode == "per-step-half-period" and lay.bins == 10
    with pytest.raises(ValueError, match="control_rate"):
        find_optimum(S(ideal_params(), -1.0))
    with pytest.raises(ValueError, match="control_rate must be at least 2"):
        find_optimum(S(ideal_params(frequency=1000.0), 1500.0))
    with pytest.raises(ValueError, match="start"):
        find_optimum(S(ideal_params()), start="nope")


def test_cache_keyed_by_code_fingerprint(monkeypatch):
    p = ideal_params(frequency=80.0, friction_model="coulomb", u_max=10.0)
    cache = TuningCache()
    fp = opt.code_fingerprint()
    assert fp == opt.code_fingerprint() and len(fp) == 64
    real = find_optimum(S(p), cache=cache, settings=TINY).as_dict()
    # a forged entry under this code's key is what a hit returns ...
    key = cache_key("optimum", S(p), opt.optimum_settings_key(TINY, 0, "bang-bang", fp))
    cache.put("optimum", key, {**real, "power": 123.0})
    assert find_optimum(S(p), cache=cache, settings=TINY).power == 123.0
    # ... but the same entry from other code (another fingerprint) is never reused
    monkeypatch.setattr(opt, "code_fingerprint", lambda: "0" * 64)
    fresh = find_optimum(S(p), cache=cache, settings=TINY)
    assert fresh.power == pytest.approx(real["power"], rel=1e-12) and fresh.fingerprint == "0" * 64


def test_two_seeds_and_starts_agree():
    p = ideal_params(frequency=80.0)
    s = OptimumSettings(settle_time=0.2, measure_cycles=2, offsets=1, final_offsets=4, grid=8, cma_generations=20)
    a = find_optimum(S(p), cache=TuningCache(), settings=s, seed=0, start="bang-bang")
    b = find_optimum(S(p), cache=TuningCache(), settings=s, seed=1, start="constant")
    assert abs(a.power - b.power) / a.power < 1e-3


def test_lugre_aware_clipped_optimal_at_resonance():
    from frictiongym.agents.clipped_optimal import ClippedOptimalAgent, LuGreClippedOptimalAgent
    from frictiongym.envs.rollout import episode_steps, run_episodes

    p = ideal_params(frequency=44.0)
    ceiling = power_bound(p.amplitude, p.damping)
    got = {}
    for cls in (ClippedOptimalAgent, LuGreClippedOptimalAgent):
        agent = cls(S(p), tune=False)  # the matched gains
        venv = S(p).replace(episode_duration=0.6).make_vec(1)
        steps, skip = episode_steps(0.6, 0.4, 2000.0)
        r = run_episodes(venv, lambda o, s, e, a=agent: a.predict(o, s, e, deterministic=True), steps, skip, [0])
        venv.close()
        got[cls.name] = float(np.mean(r.p_dis)) / ceiling
    assert got["clipped-optimal"] < 0.9  # dividing by mu_c only over-brakes in fast sliding
    assert got["clipped-optimal-lugre"] > 0.99


def test_cli_optimum_json(capsys):
    from frictiongym.cli import main

    code = main(
        [
            "optimum",
            "--env-kwargs",
            "frequency=80",
            "friction_model='coulomb'",
            "params={'u_max': 10.0}",
            "--quick",
            "--json",
        ]
    )
    assert code == 0
    out = json.loads(capsys.readouterr().out)
    assert out["power_w"] > 0 and out["optimum"]["power"] == out["power_w"]
    assert out["bounds_w"]["passive_ceiling"] > out["bounds_w"]["harmonic_active_bound"] >= out["power_w"]
    assert out["optimum"]["control_rate"] == 2000.0 and out["optimum"]["settle_steps"] > 0


@pytest.mark.parametrize(
    "argv, needle",
    [
        (["--control-rate", "abc"], "--control-rate"),
        (["--seed", "-1"], "--seed"),
        (["--start", "x"], "--start"),
        (["--env", "nope/Nope-v0"], "unknown env id"),
    ],
)
def test_cli_optimum_bad_values_one_line(capsys, argv, needle):
    from frictiongym.cli import main

    assert main(["optimum", *argv]) == 2
    err = capsys.readouterr().err
    assert needle in err and err.count("\n") == 1


@pytest.mark.parametrize("frequency", [80.0, 120.0])
def test_the_optimal_agent_plays_the_programme_in_the_env(frequency):
    # the 'optimal' row of eval: the programme played from the observed phase reaches the power
    # the finder reports (its mean over grid offsets) within the spread over offsets
    from frictiongym.agents.optimum import OptimalAgent
    from frictiongym.eval.evaluate import EvalSettings, evaluate

    sc = Scenario.from_env_id("frictiongym/FrictionDamperIdeal-v0", frequency=frequency)
    cache = TuningCache()
    agent = OptimalAgent(sc, cache=cache, quick=True)
    settings = EvalSettings(seeds=(0, 1), episodes=2, episode_duration=0.5, transient=0.3, quick=True, optimum=True)
    res = evaluate([agent, "best-constant"], [sc], settings, cache=cache).scenarios[0]
    assert res.optimum is not None and res.optimum["power"] == agent.result.power
    played = res.agents[0]
    assert played.ratio_optimum is not None
    assert abs(played.ratio_optimum.mean - 1.0) < max(0.01, 2 * agent.result.offset_spread)
    assert res.agents[1].ratio_optimum.mean < 0.6  # the best constant is far below the ceiling
