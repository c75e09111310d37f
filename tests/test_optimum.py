"""The best known programme (agents.optimum), the bounds (envs.core.certificates), the LuGre-aware
clipped-optimal law and ``frictiongym optimum``. Small budgets: each finder call is a few s."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from scenario_helpers import scenario_of

from frictiongym.agents import optimum as opt
from frictiongym.agents.cache import TuningCache, cache_key
from frictiongym.agents.optimum import BestKnownSettings, find_best_known
from frictiongym.envs.core.analytic import power_bound
from frictiongym.envs.core.certificates import (
    certified_bound,
    coulomb_qp_bounds,
    harmonic_active_bound,
    passive_ceiling,
)
from frictiongym.envs.core.params import DamperParams, ideal_params
from frictiongym.envs.make import make_env, make_vec
from frictiongym.envs.scenario import Scenario

pytestmark = pytest.mark.slow  # the search (CMA-ES) and its certificates


def S(p: DamperParams, control_rate: float = 2000.0) -> Scenario:
    """The scenario of parameters ``p`` at ``control_rate``."""
    return scenario_of(p, control_rate=control_rate)


#: A small budget for the tests.
TINY = BestKnownSettings(
    settle_time=0.2,
    measure_cycles=2,
    offsets=2,
    grid=8,
    compass_iterations=8,
    search_settle_time=0.1,
    cma_generations=4,
    warm_settle_cycles=2,
    warm_measure_cycles=2,
    polish_iterations=2,
)


def test_coulomb_known_answer_matches_qp_bound():
    # A weak contact (mu F_N,max = 5 N against F = 80 N) slides all the time: the best programme
    # is the full normal force throughout, and the semi-active QP (two velocity sign changes per
    # period, 16 intervals) agrees with it to 0.5 %; the certified harmonic bound lies above.
    p = ideal_params(frequency=80.0, friction_model="coulomb", u_max=10.0)
    res = find_best_known(S(p), cache=TuningCache(), settings=TINY)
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


def test_programme_layout():
    p = ideal_params(frequency=80.0)
    a = find_best_known(S(p), cache=TuningCache(), settings=TINY)
    # 80 Hz at 2 kHz: two half-periods are 25 steps, one command per bin of pi/25
    assert a.mode == "per-step" and a.bins == 25 and a.half_periods == 2 and a.sequence_steps == 25
    assert len(a.commands_per_step) == 25 and len(a.tables) == len(a.offsets) == 2
    assert a.power >= a.structured_power * (1 - 1e-12)  # never below the bang-bang table
    assert a.power >= a.power_fixed * (1 - 1e-12)  # a table per grid phase does at least as well as one
    assert 0 < a.power < a.power_bound == pytest.approx(passive_ceiling(p))
    # the bang-bang optimum holds F_N,max for part of each half-period, 0 N otherwise
    assert a.bang_bang["command_high"] == pytest.approx(200.0, rel=0.05)


@pytest.mark.parametrize(
    "frequency, q, bins",
    [(100.0, 1, 10), (80.0, 2, 25), (120.0, 3, 25), (30.0, 3, 100), (44.0, 11, 250), (160.0, 4, 25)],
)
def test_grid_period_for_any_steps_per_period(frequency, q, bins):
    # q half-periods that are a whole number of control steps; every step of the grid period
    # falls in its own bin of the half-period (the programme is a free command per step)
    lay = opt._layout(S(ideal_params(frequency=frequency)), TINY)
    assert (lay.mode, lay.half_periods, lay.bins) == ("per-step", q, bins)
    for theta in (0.1, 0.9):
        b = opt.step_bins(lay, 0, bins, theta)
        assert sorted(b.tolist()) == list(range(bins))
        # ... and the bin is the one the step's excitation phase (mod pi) falls in
        phase = np.mod(opt.start_phase(lay, theta) + np.arange(bins) * lay.w_tc, math.pi)
        assert np.array_equal(np.floor(phase * bins / math.pi + 1e-9).astype(int), b)
    # measure windows are whole grid periods covering at least measure_cycles periods
    assert lay.measure_steps % bins == 0 and lay.measure_steps / lay.steps_per_period >= TINY.measure_cycles - 1e-9


def test_phase_locked_layout_without_grid_period():
    # 2 kHz at 2000/sqrt(2000) Hz: no whole number of steps in 80 half-periods
    f = 2000.0 / (math.sqrt(2.0) * 31.0)
    lay = opt._layout(S(ideal_params(frequency=f)), TINY)
    assert lay.mode == "phase-locked" and lay.half_periods == 0 and lay.bins == math.ceil(lay.half_steps)
    with pytest.raises(ValueError, match="control_rate"):
        find_best_known(S(ideal_params(), -1.0))
    with pytest.raises(ValueError, match="control_rate must be at least 2"):
        find_best_known(S(ideal_params(frequency=1000.0), 1500.0))
    with pytest.raises(ValueError, match="start"):
        find_best_known(S(ideal_params()), start="nope")


def test_search_finds_a_planted_optimum_off_the_bang_bang_family():
    # a planted case: 60 Hz at a 480 Hz control rate, 4 control steps per half-period, so a
    # programme is 4 commands and a brute-force grid over them (5 levels each, 625 tables per
    # grid phase) knows the answer up to the grid; there the best programme holds intermediate
    # forces that no two-level bang-bang table expresses (+7 % here). The search must reach the
    # brute force's best at every grid phase and leave the bang-bang family.
    import itertools

    sc = S(ideal_params(frequency=60.0), control_rate=480.0)
    res = find_best_known(sc, cache=TuningCache(), quick=True)
    assert res.bins == 4 and res.mode == "per-step"
    assert res.power > 1.05 * res.structured_power
    lay = opt._layout(sc, opt.QUICK_SETTINGS)
    ev = opt._Evaluator(lay)
    levels = np.linspace(0.0, 200.0, 5)
    grid = np.array(list(itertools.product(levels, repeat=4)))
    brutes = []
    for theta, found in zip(res.offsets, res.power_offsets, strict=True):
        brute = ev.run(grid, np.full(len(grid), theta), lay.settle_steps, lay.measure_steps).score.max()
        assert found >= brute * (1 - 1e-3), (theta, found, brute)
        brutes.append(brute)
    assert np.mean(brutes) > 1.03 * res.structured_power  # the planted optimum is off the bang-bang family
    assert res.power <= res.power_bound


def test_cache_keyed_by_code_fingerprint(monkeypatch):
    p = ideal_params(frequency=80.0, friction_model="coulomb", u_max=10.0)
    cache = TuningCache()
    fp = opt.code_fingerprint()
    assert fp == opt.code_fingerprint() and len(fp) == 64
    real = find_best_known(S(p), cache=cache, settings=TINY).as_dict()
    # a forged entry under this code's key is what a hit returns ...
    key = cache_key("best-known", S(p), opt.best_known_settings_key(TINY, 0, "bang-bang", fp))
    cache.put("optimum", key, {**real, "power": 123.0})
    assert find_best_known(S(p), cache=cache, settings=TINY).power == 123.0
    # ... but the same entry from other code (another fingerprint) is never reused
    monkeypatch.setattr(opt, "code_fingerprint", lambda: "0" * 64)
    fresh = find_best_known(S(p), cache=cache, settings=TINY)
    assert fresh.power == pytest.approx(real["power"], rel=1e-12) and fresh.fingerprint == "0" * 64


def test_two_seeds_and_starts_agree():
    p = ideal_params(frequency=80.0)
    s = BestKnownSettings(
        settle_time=0.2, measure_cycles=2, offsets=2, grid=8, cma_generations=80, polish_iterations=10
    )
    a = find_best_known(S(p), cache=TuningCache(), settings=s, seed=0, start="bang-bang")
    b = find_best_known(S(p), cache=TuningCache(), settings=s, seed=1, start="constant")
    assert abs(a.power - b.power) / a.power < 2e-3


def test_lugre_aware_clipped_optimal_at_resonance():
    from frictiongym.agents.clipped_optimal import ClippedOptimalAgent, LuGreClippedOptimalAgent
    from frictiongym.envs.rollout import episode_steps, run_episodes

    p = ideal_params(frequency=44.0)
    ceiling = power_bound(p.amplitude, p.damping)
    got = {}
    for cls in (ClippedOptimalAgent, LuGreClippedOptimalAgent):
        agent = cls(S(p), tune=False)  # the matched gains
        venv = make_vec(S(p).replace(episode_duration=0.6), 1)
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
            "params.frequency=80",
            "params.friction_model='coulomb'",
            "params={'u_max': 10.0}",
            "--quick",
            "--json",
        ]
    )
    assert code == 0
    out = json.loads(capsys.readouterr().out)
    assert out["best_known_w"] > 0 and out["best_known"]["power"] == out["best_known_w"] == out["power_w"]
    # Coulomb: the certified bound is the harmonic one, and the gap is bound / best known
    assert out["bound_name"] == "harmonic_active_bound" and out["bound_w"] >= out["best_known_w"]
    assert out["gap"] == pytest.approx(out["bound_w"] / out["best_known_w"])
    assert out["bounds_w"]["passive_ceiling"] > out["bounds_w"]["harmonic_active_bound"]
    assert out["best_known"]["control_rate"] == 2000.0 and out["best_known"]["settle_steps"] > 0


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


def test_certified_bound_is_the_passive_ceiling_for_lugre():
    lugre = ideal_params(frequency=80.0)
    assert certified_bound(lugre) == (passive_ceiling(lugre), "passive_ceiling")
    coulomb = ideal_params(frequency=80.0, friction_model="coulomb")
    value, name = certified_bound(coulomb)
    assert name == "harmonic_active_bound" and value == pytest.approx(harmonic_active_bound(coulomb))


@pytest.mark.parametrize("frequency", [30.0, 44.0, 120.0, 160.0])
def test_the_best_known_agent_plays_its_programmes_at_any_steps_per_period(frequency):
    # steps per period 66.7, 45.5, 16.7, 12.5: started at each of the finder's grid phases
    # (reset option phase) and measured over the finder's whole-grid-period window, the agent
    # scores what the finder scored for that phase's programme, within 0.3 %
    import gymnasium as gym

    from frictiongym.agents.optimum import BestKnownAgent, start_phase

    sc = Scenario.from_env_id("frictiongym/FrictionDamperIdeal-v0", params={"frequency": frequency})
    agent = BestKnownAgent(sc, cache=TuningCache(), quick=True)
    r = agent.result
    lay = opt._layout(sc, opt.QUICK_SETTINGS)
    steps = lay.settle_steps + lay.measure_steps
    env = make_env(sc.replace(episode_duration=(steps + 1) / sc.control_rate))
    assert isinstance(env, gym.Env)
    played = []
    for theta, scored in zip(r.offsets, r.power_offsets, strict=True):
        obs, _ = env.reset(seed=0, options={"phase": start_phase(lay, theta)})
        u = env.unwrapped
        for _ in range(lay.settle_steps):
            obs, *_ = env.step(agent.predict(obs, deterministic=True)[0])
        led0 = u.ledger
        for _ in range(lay.measure_steps):
            obs, *_ = env.step(agent.predict(obs, deterministic=True)[0])
        led1 = u.ledger
        window = lay.measure_steps / sc.control_rate
        d = led1["d_fric"] - led0["d_fric"]
        score = (d - max(0.0, led0["stored_energy"] - led1["stored_energy"])) / window
        played.append(score)
        assert abs(score - scored) / scored < 3e-3, (theta, score, scored)
    env.close()
    assert abs(np.mean(played) - r.power) / r.power < 3e-3


def test_the_best_known_agent_in_eval_and_the_old_name():
    # the 'best-known' row of eval: played from a random phase, it reaches the finder's power
    # within the programme's spread over grid phases; 'optimal' (its 0.2 name) is the same agent
    from frictiongym.agents.optimum import BestKnownAgent
    from frictiongym.eval.evaluate import EvalSettings, evaluate

    sc = Scenario.from_env_id("frictiongym/FrictionDamperIdeal-v0", params={"frequency": 80.0})
    cache = TuningCache()
    agent = BestKnownAgent(sc, cache=cache, quick=True)
    settings = EvalSettings(seeds=(0, 1), episodes=2, episode_duration=0.5, transient=0.3, quick=True, optimum=True)
    res = evaluate([agent, "optimal", "best-constant"], [sc], settings, cache=cache).scenarios[0]
    assert res.optimum is not None and res.optimum["power"] == agent.result.power
    best, old, const = res.agents
    assert best.ratio_optimum is not None and old.ratio_optimum is not None
    assert abs(best.ratio_optimum.mean - 1.0) < max(3e-3, agent.result.offset_spread)
    assert old.power.mean == pytest.approx(best.power.mean, rel=1e-12)
    assert best.ratio_bound is not None and best.ratio_bound.mean < 1.0
    assert const.ratio_optimum.mean < 0.6  # the best constant is far below the ceiling
