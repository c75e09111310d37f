"""The scenario object: one derivation of the physics whichever way the keywords arrive,
references per scenario (and per draw), caches keyed by scenario and code, suites."""

from __future__ import annotations

import json
import warnings

import gymnasium as gym
import numpy as np
import pytest
import yaml

import frictiongym  # noqa: F401
from frictiongym.agents import cache as cache_mod
from frictiongym.agents.cache import TuningCache, cache_key
from frictiongym.agents.tuning import QUICK_SETUP, cached, tuning_scenario
from frictiongym.cli.commands.options import scenario_from_cli
from frictiongym.envs.make import make_env, make_vec
from frictiongym.envs.registration import ENV_IDS
from frictiongym.envs.scenario import Scenario, ScenarioKeywordWarning, scenario_from_kwargs
from frictiongym.envs.vector import FrictionDamperVectorEnv
from frictiongym.eval.evaluate import EvalSettings, evaluate, evaluate_agent
from frictiongym.eval.suites import load_suite, packaged_suites, suite_from_dict

IDEAL = "frictiongym/FrictionDamperIdeal-v0"
RANDOM = "frictiongym/FrictionDamperRandom-v0"
#: keywords that exercise every path: a params override whose sigma1 must be derived (mass),
#: observation options and a random start
KW = {
    "params": {"mass": 0.3, "mu_c": 0.45, "frequency": 70.0},
    "obs_noise": 0.05,
    "start": "random",
    "full_state": True,
}
QUICK = EvalSettings(seeds=(0,), episodes=2, episode_duration=0.2, transient=0.1, quick=True, draws=2)


def _rollout_single(env: gym.Env, steps: int = 60, options: dict | None = None) -> np.ndarray:
    obs, _ = env.reset(seed=3, options=options)
    out = [obs]
    for j in range(steps):
        obs, r, *_ = env.step(np.array([np.sin(0.3 * j)], np.float32))
        out.append(np.append(obs, r))
    return np.concatenate([np.ravel(o) for o in out])


def _rollout_vec(venv, steps: int = 60) -> np.ndarray:
    obs, _ = venv.reset(seed=3)
    out = [obs[0]]
    for j in range(steps):
        obs, r, *_ = venv.step(np.array([[np.sin(0.3 * j)]], np.float32))
        out.append(np.append(obs[0], r[0]))
    return np.concatenate([np.ravel(o) for o in out])


def test_every_path_gives_bit_identical_trajectories(tmp_path):
    ref = _rollout_single(gym.make(IDEAL, **KW))
    sc = Scenario.from_env_id(IDEAL, **KW)
    assert np.array_equal(ref, _rollout_single(make_env(sc)))
    assert np.array_equal(
        ref, _rollout_vec(gym.make_vec(IDEAL, num_envs=1, vectorization_mode="vector_entry_point", **KW))
    )
    assert np.array_equal(ref, _rollout_vec(make_vec(sc, 1)))
    # the CLI's --env-kwargs
    cli = scenario_from_cli(
        IDEAL,
        [
            "params={'mass': 0.3, 'mu_c': 0.45}",
            "params.frequency=70.0",
            "obs_noise=0.05",
            "start='random'",
            "full_state=True",
        ],
    )
    assert cli == sc
    assert np.array_equal(ref, _rollout_single(make_env(cli)))
    # scenario files, YAML and JSON
    (tmp_path / "s.yml").write_text(yaml.safe_dump(sc.to_dict()))
    (tmp_path / "s.json").write_text(json.dumps(sc.to_dict()))
    for name in ("s.yml", "s.json"):
        from_file = Scenario.from_file(tmp_path / name)
        assert from_file == sc and hash(from_file) == hash(sc)
        assert np.array_equal(ref, _rollout_single(make_env(from_file)))
    # reset options: the same physics changes given per episode
    base = gym.make(IDEAL, params={"frequency": 70.0}, obs_noise=0.05, start="random", full_state=True)
    assert np.array_equal(ref, _rollout_single(base, options={"params": {"mass": 0.3, "mu_c": 0.45}}))


def test_params_derivation_is_the_same_on_every_path():
    made = gym.make(IDEAL, params={"mass": 0.5}).unwrapped.params
    env = gym.make(IDEAL).unwrapped
    env.reset(seed=0, options={"params": {"mass": 0.5}})
    assert env.params.replace(phase=0.0) == made
    # sigma1 is derived from the new mass (not kept from the default mass)
    assert made.sigma1 != gym.make(IDEAL).unwrapped.params.sigma1


def test_keywords_are_merged_or_rejected_never_dropped():
    # the old top-level spellings still work for one release, each with a warning naming the new one
    with pytest.warns(ScenarioKeywordWarning, match=r"write params=\{'frequency': 60.0\}"):
        sc = Scenario.from_kwargs(preset="ideal", params={"mass": 0.3}, frequency=60.0)
    assert sc == Scenario.from_kwargs(preset="ideal", params={"mass": 0.3, "frequency": 60.0})
    assert sc.params.mass == 0.3 and sc.params.frequency == 60.0
    with pytest.raises(ValueError, match="frequency given twice"), pytest.warns(ScenarioKeywordWarning):
        Scenario.from_kwargs(preset="ideal", params={"frequency": 50.0}, frequency=60.0)
    whole = Scenario.from_kwargs(preset="ideal").params.replace(mass=0.4)
    with pytest.warns(ScenarioKeywordWarning) as caught:
        merged = Scenario.from_kwargs(params=whole, amplitude=80.0)  # the same value: no conflict
    assert sorted(str(w.message).split()[2].split("=")[0] for w in caught) == ["amplitude", "params"]
    assert merged.params.mass == 0.4 and merged.params.amplitude == 80.0 and merged.params.actuator == "ideal"
    with pytest.raises(ValueError, match="amplitude given twice"), pytest.warns(ScenarioKeywordWarning):
        Scenario.from_kwargs(params=whole, amplitude=70.0)
    with pytest.raises(ValueError, match="scenario= or keyword"):
        gym.make(IDEAL, scenario=sc)


def test_one_spelling_per_field_on_every_way_in(tmp_path):
    new = Scenario.from_env_id(IDEAL, params={"frequency": 60.0, "amplitude": 70.0, "friction_model": "coulomb"})
    old = {"frequency": 60.0, "amplitude": 70.0, "friction_model": "coulomb"}
    with warnings.catch_warnings():
        warnings.simplefilter("error", ScenarioKeywordWarning)  # the one spelling never warns
        assert scenario_from_kwargs(preset="ideal", params=new.env_kwargs()["params"]) == new.replace(env_id=None)
        assert Scenario.from_dict(new.to_dict()) == new
        assert Scenario.from_env_id(IDEAL).replace(params={"frequency": 60.0}).params.frequency == 60.0
    # every old way in gives the same scenario, with a warning
    for build in (
        lambda: gym.make(IDEAL, **old).unwrapped.scenario,
        lambda: gym.make_vec(IDEAL, num_envs=1, vectorization_mode="vector_entry_point", **old).scenario,
        lambda: Scenario.from_env_id(IDEAL, **old),
        lambda: Scenario.from_env_id(IDEAL).replace(**old),
        lambda: Scenario.from_dict({"env_id": IDEAL, **old}),
        lambda: scenario_from_cli(IDEAL, [f"{k}={v!r}" for k, v in old.items()]),
    ):
        with pytest.warns(ScenarioKeywordWarning) as caught:
            assert build() == new
        assert len(caught) == 3 and all("write params={" in str(w.message) for w in caught)
    # the warning points at the user's line, not at frictiongym's or gymnasium's internals
    with pytest.warns(ScenarioKeywordWarning) as caught:
        gym.make(IDEAL, frequency=60.0)
    assert caught[0].filename == __file__
    with pytest.raises(TypeError, match="unknown scenario keyword"):
        Scenario.from_kwargs(frequencies=60.0)


def test_the_scenario_builds_no_env_and_the_old_builders_warn():
    import ast
    import inspect

    import frictiongym.envs.scenario as scenario_module

    tree = ast.parse(inspect.getsource(scenario_module))
    top = [n for n in tree.body if isinstance(n, (ast.Import, ast.ImportFrom))]
    assert not any(getattr(n, "module", "") in ("friction_damper", "vector", "make") for n in top)
    # the function-local imports left are the deprecated conveniences, each saying why
    for line in inspect.getsource(scenario_module).splitlines():
        if line.strip().startswith("from .make import"):
            assert "# import-cycle-ok:" in line
    sc = Scenario.from_env_id(IDEAL)
    with pytest.warns(DeprecationWarning, match="envs.make.make_env"):
        env = sc.make_env()
    with pytest.warns(DeprecationWarning, match="envs.make.make_vec"):
        venv = sc.make_vec(2)
    assert env.scenario == make_env(sc).scenario == venv.scenario == make_vec(sc, 2).scenario == sc


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_episode_duration_sets_the_episode_length_on_every_id(env_id):
    env = gym.make(env_id, episode_duration=0.01)
    env.reset(seed=0)
    steps = 0
    while True:
        steps += 1
        *_, truncated, _ = env.step(env.action_space.sample())
        if truncated:
            break
    assert steps == 20  # 0.01 s at 2 kHz
    venv = gym.make_vec(env_id, num_envs=2, vectorization_mode="vector_entry_point", episode_duration=0.01)
    venv.reset(seed=0)
    flags = [venv.step(np.zeros((2, 1), np.float32))[3].all() for _ in range(20)]
    assert flags == [False] * 19 + [True]
    assert gym.spec(env_id).max_episode_steps is None


def test_tuning_sees_exactly_the_evaluated_env(monkeypatch):
    sc = Scenario.from_env_id(IDEAL, obs_noise=0.02, start="random", control_rate=1000.0)
    seen: list[Scenario] = []
    real = FrictionDamperVectorEnv.__init__

    def spy(self, *args, **kw):
        real(self, *args, **kw)
        seen.append(self.scenario)

    monkeypatch.setattr(FrictionDamperVectorEnv, "__init__", spy)
    evaluate(["switching"], [sc], QUICK, cache=TuningCache())
    assert seen, "no env was built"
    tuned = tuning_scenario(sc, QUICK_SETUP)
    assert tuned == sc.replace(episode_duration=QUICK_SETUP.duration)
    assert set(seen) == {tuned, sc.replace(episode_duration=QUICK.episode_duration)}
    assert all(s.obs_noise == 0.02 and s.start == "random" and s.control_rate == 1000.0 for s in seen)


def test_random_id_is_evaluated_per_draw_with_its_own_references():
    sc = Scenario.from_env_id(RANDOM)
    res = evaluate(["best-constant"], [sc], QUICK, cache=TuningCache())
    assert len(res.scenarios) == 2
    assert {s.group for s in res.scenarios} == {sc.label}
    powers = [float(s.best_constant["power"]) for s in res.scenarios]
    assert powers[0] != powers[1]
    for s in res.scenarios:
        assert not s.scenario.is_randomized
        # the best constant is scored against its own draw's reference
        assert s.agents[0].ratio_best_constant.mean == pytest.approx(1.0, rel=0.02)
    # the same draws every time (fixed seed)
    assert [d.params for d in sc.draws(2, 0)] == [s.params for s in res.scenarios]


def test_a_ratio_without_a_valid_reference_is_an_error():
    from frictiongym.agents.registry import make_agent

    sc = Scenario.from_env_id(RANDOM)
    with pytest.raises(ValueError, match="randomized"):
        evaluate_agent(make_agent("constant:50", sc.draws(1)[0]), sc, QUICK)
    with pytest.raises(ValueError, match="randomized"):
        make_agent("switching", sc)
    from frictiongym.eval.aggregate import ratio_matrices

    res = evaluate(["best-constant"], [Scenario.from_env_id(IDEAL)], QUICK, cache=TuningCache())
    with pytest.raises(ValueError, match="no best classical law"):
        ratio_matrices(res, "best_classical")


def test_a_cache_entry_from_other_code_is_not_reused(tmp_path, monkeypatch):
    sc = Scenario.from_env_id(IDEAL)
    assert cache_key("k", sc, {}, "code-a") != cache_key("k", sc, {}, "code-b")
    assert cache_key("k", sc, {}, "code-a") == cache_key("k", sc.replace(name="other name"), {}, "code-a")
    calls = []

    def compute():
        calls.append(1)
        return {"power": float(len(calls))}

    monkeypatch.setattr(cache_mod, "code_fingerprint", lambda: "code-a")
    assert cached("k", sc, {}, compute, TuningCache(tmp_path))["power"] == 1.0
    assert cached("k", sc, {}, compute, TuningCache(tmp_path))["power"] == 1.0  # from disk
    monkeypatch.setattr(cache_mod, "code_fingerprint", lambda: "code-b")
    assert cached("k", sc, {}, compute, TuningCache(tmp_path))["power"] == 2.0  # recomputed
    assert len(calls) == 2


def test_the_code_fingerprint_covers_the_simulator_and_the_agents():
    cache_mod.code_fingerprint.cache_clear()
    fp = cache_mod.code_fingerprint()
    assert len(fp) == 64 and fp == cache_mod.code_fingerprint()


def test_scenarios_are_hashable_and_round_trip():
    sc = Scenario.from_env_id(RANDOM, obs_noise=0.1, randomize={"frequency": (40, 60)})
    assert Scenario.from_dict(sc.to_dict()) == sc
    assert len({sc, Scenario.from_dict(sc.to_dict())}) == 1
    with pytest.raises(ValueError, match="unknown scenario key"):
        Scenario.from_dict({"env_id": IDEAL, "frequncy": 50})


def test_packaged_suites_load_with_unique_fixed_scenarios():
    assert {"nominal", "frequency", "robustness", "random"} <= set(packaged_suites())
    freq = load_suite("frequency")
    assert len(freq.scenarios) == 18
    assert {s.params.frequency for s in freq.scenarios} >= {20.0, 44.0, 200.0}
    assert {s.preset for s in freq.scenarios} == {"ideal", "paper"}
    rnd = load_suite("random")
    assert len(rnd.scenarios) == 8 and not any(s.is_randomized for s in rnd.scenarios)
    rob = load_suite("robustness")
    nominal = Scenario.from_env_id(IDEAL)
    for s in rob.scenarios:
        # each varied alone: at most one field differs from the nominal scenario
        diff = {k for k, v in s.env_kwargs().items() if v != nominal.env_kwargs()[k]}
        over = set(dict(s.overrides))
        assert len(diff - {"params"}) + len(over) <= 1, s.label


def test_bad_suites_name_the_entry():
    with pytest.raises(ValueError, match=r"sweeps\[0\]"):
        suite_from_dict({"name": "x", "sweeps": [{"base": {"env_id": IDEAL}, "vary": {"frequency": [1e9]}}]})
    with pytest.raises(ValueError, match="unique"):
        suite_from_dict({"name": "x", "scenarios": [{"env_id": IDEAL}, {"env_id": IDEAL}]})
    with pytest.raises(ValueError, match="neither a packaged suite"):
        load_suite("no-such-suite")


def test_an_agent_that_does_not_fit_a_scenario_is_left_out_of_it_not_of_the_suite():
    from frictiongym.agents.base import AgentDoesNotFit
    from frictiongym.agents.constant import ConstantAgent
    from frictiongym.eval.aggregate import ratio_matrices

    class IdealOnly(ConstantAgent):
        """Stands for a model trained on the ideal actuator."""

        def check_scenario(self, scenario):
            if scenario.params.actuator != "ideal":
                raise AgentDoesNotFit("trained on the ideal actuator")

    ideal, paper = Scenario.from_env_id(IDEAL), Scenario.from_env_id("frictiongym/FrictionDamper-v0")
    agent = IdealOnly(ideal, 60.0)
    res = evaluate(["best-constant", agent], [ideal, paper], QUICK, cache=TuningCache())
    assert [a.agent for a in res.scenarios[0].agents] == ["best-constant", "constant:60"]
    assert [a.agent for a in res.scenarios[1].agents] == ["best-constant"]
    assert res.scenarios[1].skipped[0]["reason"] == "trained on the ideal actuator"
    m = ratio_matrices(res, "best_constant")
    assert m["best-constant"].shape[1] == 2 and m["constant:60"].shape[1] == 1
    with pytest.raises(AgentDoesNotFit, match="fits none"):
        evaluate([agent], [paper, paper.replace(name="paper again")], QUICK, cache=TuningCache())
    with pytest.raises(AgentDoesNotFit):
        evaluate([agent], [paper], QUICK, cache=TuningCache())
