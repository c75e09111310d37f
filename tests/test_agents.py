"""Baseline agents (issue 4, "Agents"): each against a property it must have.

Budgets are tiny: explicit gains where the law itself is under test, the quick tuning setup
where tuning is, and a fresh in-memory cache per test so that no result leaks between tests.
"""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest
from scenario_helpers import scenario_of

from frictiongym.agents.analytic import AnalyticOptimumAgent
from frictiongym.agents.base import CommandAgent
from frictiongym.agents.best_constant import find_best_constant
from frictiongym.agents.cache import TuningCache
from frictiongym.agents.clipped_optimal import ClippedOptimalAgent, matched_gains
from frictiongym.agents.constant import ConstantAgent
from frictiongym.agents.lyapunov import LyapunovAgent
from frictiongym.agents.modulated import ModulatedFrictionAgent
from frictiongym.agents.open_loop import OpenLoopAgent, fit_schedule, schedule_actions
from frictiongym.agents.registry import make_agent, parse_spec
from frictiongym.agents.switching import SwitchingAgent
from frictiongym.agents.tuning import QUICK_SETUP, Axis, TuningSetup, zoom_search
from frictiongym.envs.core import DamperParams, ideal_params
from frictiongym.envs.core.steady_state import steady_state_batch
from frictiongym.envs.scenario import Scenario
from frictiongym.envs.spaces import OBS_INDEX, V_SCALE, X_SCALE, action_to_command
from frictiongym.eval.evaluate import EvalSettings, evaluate_agent

IDEAL = "frictiongym/FrictionDamperIdeal-v0"


def S(p: DamperParams, control_rate: float = 2000.0) -> Scenario:
    """The scenario of parameters ``p`` (every field kept) at ``control_rate``."""
    return scenario_of(p, control_rate=control_rate)


TINY = EvalSettings(seeds=(0,), episodes=2, episode_duration=0.2, transient=0.1)


def obs_of(x: np.ndarray, v: np.ndarray, phase: np.ndarray | None = None) -> np.ndarray:
    """Scaled sensor observations with displacement x (m), velocity v (m/s) and excitation phase."""
    x = np.atleast_1d(np.asarray(x, dtype=np.float64))
    v = np.broadcast_to(np.asarray(v, dtype=np.float64), x.shape)
    ph = np.zeros_like(x) if phase is None else np.broadcast_to(phase, x.shape)
    o = np.zeros((x.size, 7), np.float32)
    o[:, OBS_INDEX["x"]] = x / X_SCALE
    o[:, OBS_INDEX["v"]] = v / V_SCALE
    o[:, OBS_INDEX["f_n"]] = 0.5
    o[:, OBS_INDEX["sin_phase"]] = np.sin(ph)
    o[:, OBS_INDEX["cos_phase"]] = np.cos(ph)
    return o


def normal_force_of(agent: CommandAgent, actions: np.ndarray) -> np.ndarray:
    p = agent.params
    u, _ = action_to_command(actions.reshape(-1), p.u_min, p.u_max)
    return p.normal_force(u)


# ---------------------------------------------------------------------------- interface
def untuned_agents(p: DamperParams) -> list[CommandAgent]:
    return [
        ConstantAgent(S(p), 0.5 * (p.u_min + p.u_max)),
        AnalyticOptimumAgent(S(p)),
        SwitchingAgent(S(p), tune=False),
        ModulatedFrictionAgent(S(p), tune=False),
        LyapunovAgent(S(p), tune=False),
        ClippedOptimalAgent(S(p), tune=False),
        OpenLoopAgent(S(p), coefficients=[0.1, 0.5, -0.2]),
    ]


@pytest.mark.parametrize("preset", ["ideal", "paper"])
def test_predict_has_the_sb3_shapes_and_range(preset: str) -> None:
    from frictiongym.envs.core import make_params

    p = make_params(preset)
    rng = np.random.default_rng(0)
    batch = obs_of(rng.uniform(-3e-3, 3e-3, 16), rng.uniform(-1, 1, 16), rng.uniform(0, 2 * np.pi, 16))
    for agent in untuned_agents(p):
        a, state = agent.predict(batch, None, np.ones(16, bool), deterministic=True)
        assert a.shape == (16, 1) and a.dtype == np.float32, agent.name
        assert np.all(np.abs(a) <= 1.0), agent.name
        a1, _ = agent.predict(batch[3])
        assert a1.shape == (1,), agent.name
        # a single observation gives the action of its row in the batch (stateless at the start)
        assert a1[0] == pytest.approx(float(a[3, 0]), abs=1e-6), agent.name
        with pytest.raises(ValueError, match="observation"):
            agent.predict(np.zeros((2, 3)))
        with pytest.raises(ValueError, match="finite"):
            agent.predict(np.full(7, np.nan))


def test_agents_run_in_the_registered_env() -> None:
    import frictiongym  # noqa: F401

    env = gym.make(IDEAL)
    obs, _ = env.reset(seed=1)
    for agent in untuned_agents(env.unwrapped.params):
        state = None
        for _ in range(5):
            a, state = agent.predict(obs, state)
            obs, r, *_ = env.step(a)
            assert np.isfinite(r)
    env.close()


# ---------------------------------------------------------------------------- constants
@pytest.mark.parametrize("pad_force_loss", [0.0, 10.0])
def test_analytic_agent_is_eq14_through_eq24(pad_force_loss: float) -> None:
    p = DamperParams(pad_force_loss=pad_force_loss)  # the piezo actuator, literature values
    a_opt = p.amplitude / math.sqrt(2.0)  # Eq. (14)
    fn_opt = math.pi * a_opt / (4.0 * p.mu_c)  # a = 4 mu F_N / pi
    gain = p.k_e / (p.k_e + p.k_pzt) * p.g_pzt  # Eq. (23)
    u_opt = (fn_opt - (p.preload - pad_force_loss)) / gain  # Eq. (24), pads see F_N - loss
    agent = AnalyticOptimumAgent(S(p))
    assert p.u_min < u_opt < p.u_max
    assert agent.command == pytest.approx(u_opt, rel=1e-12)
    assert not agent.clipped and agent.warning is None
    a, _ = agent.predict(obs_of(1e-3, 0.1))
    assert normal_force_of(agent, a)[0] == pytest.approx(fn_opt, rel=1e-5)  # float32 action


def test_analytic_agent_reports_clipping() -> None:
    p = DamperParams(amplitude=200.0)  # F_N,opt = 222 N: beyond the stacks' range
    agent = AnalyticOptimumAgent(S(p))
    assert agent.clipped
    assert agent.command == p.u_max
    assert agent.warning is not None and "clipped" in agent.warning and "222" in agent.warning
    assert agent.describe()["clipped"] is True


def test_constant_agent_checks_its_range() -> None:
    p = ideal_params()
    with pytest.raises(ValueError, match=r"\[0, 200\] N"):
        ConstantAgent(S(p), 250.0)
    with pytest.raises(ValueError, match=r"\[-200, 200\] V"):
        ConstantAgent(S(DamperParams()), -300.0)


def test_best_constant_beats_every_constant_on_a_grid() -> None:
    p = ideal_params()
    best = find_best_constant(S(p), points=17, levels=2, cache=TuningCache())
    grid = np.linspace(p.u_min, p.u_max, 13)
    powers = [s.p_dis for s in steady_state_batch(p, grid)]
    assert best.power >= max(powers)
    assert p.u_min <= best.command <= p.u_max
    assert best.a_over_f == pytest.approx(best.normal_force / (math.pi * p.amplitude / (4 * p.mu_c)))


def test_best_constant_is_cached_in_memory_and_on_disk(tmp_path, monkeypatch) -> None:
    import frictiongym.agents.best_constant as bc

    p = ideal_params(frequency=70.0)
    first = find_best_constant(S(p), points=9, levels=1, cache=TuningCache(tmp_path))
    assert len(list(tmp_path.glob("best-constant-*.json"))) == 1

    def boom(*args, **kwargs):
        raise AssertionError("recomputed despite the cache")

    monkeypatch.setattr(bc, "steady_state_batch", boom)
    again = find_best_constant(S(p), points=9, levels=1, cache=TuningCache(tmp_path))  # a new process, same folder
    assert again == first
    # the excitation phase is not part of the scenario
    assert find_best_constant(S(p.replace(phase=1.0)), points=9, levels=1, cache=TuningCache(tmp_path)) == first
    with pytest.raises(AssertionError, match="recomputed"):
        find_best_constant(S(p.replace(amplitude=60.0)), points=9, levels=1, cache=TuningCache(tmp_path))


def test_zoom_search_finds_the_maximum_of_a_known_function() -> None:
    def f(pts: np.ndarray) -> np.ndarray:
        return -((pts[:, 0] - 0.3) ** 2) - (np.log(pts[:, 1]) - math.log(40.0)) ** 2

    res = zoom_search(f, [Axis("a", -1.0, 1.0), Axis("b", 1.0, 1000.0, log=True)], grid=9, levels=4)
    assert res.best[0] == pytest.approx(0.3, abs=2.0 / 8 / 4**3)
    assert res.best[1] == pytest.approx(40.0, rel=0.05)
    assert res.evaluations == 4 * 81


# ---------------------------------------------------------------------------- feedback laws
def test_switching_law_formula() -> None:
    p = ideal_params()
    agent = SwitchingAgent(S(p), gains={"f_high": 150.0, "f_low": 20.0})
    x = np.array([1e-3, 1e-3, -1e-3, -1e-3])
    v = np.array([0.2, -0.2, 0.2, -0.2])
    a, _ = agent.predict(obs_of(x, v))
    assert normal_force_of(agent, a) == pytest.approx([150.0, 20.0, 20.0, 150.0], abs=1e-3)


def test_switching_beats_the_best_constant_off_resonance_at_80hz() -> None:
    # ideal preset, 80 Hz (resonance at 44 Hz): the untuned bang-bang law; the lead's prototype: ~2x
    scenario = Scenario.from_env_id(IDEAL)
    best = find_best_constant(scenario, points=17, levels=2, cache=TuningCache())
    res = evaluate_agent(SwitchingAgent(scenario, tune=False), scenario, TINY, reference_power=(1.0, best.power))
    assert res.ratio_best_constant.mean > 1.8


def test_tuned_gains_are_cached_and_used_by_the_agent() -> None:
    p = ideal_params()
    cache = TuningCache()
    tuned = LyapunovAgent.tuned_gains(S(p), setup=QUICK_SETUP, cache=cache)
    assert set(tuned) == {"g", "power", "evaluations"}

    assert LyapunovAgent.tuned_gains(S(p), setup=QUICK_SETUP, cache=cache) == tuned  # cached
    assert LyapunovAgent(S(p), setup=QUICK_SETUP, cache=cache).gains["g"] == tuned["g"]


def test_lyapunov_law_is_velocity_proportional_and_sticks_when_unbounded() -> None:
    p = ideal_params()
    agent = LyapunovAgent(S(p), gains={"g": 100.0})
    a, _ = agent.predict(obs_of(np.zeros(3), np.array([-0.5, 0.3, 5.0])))
    assert normal_force_of(agent, a) == pytest.approx([50.0, 30.0, 200.0], abs=1e-3)  # the last saturates
    # g -> inf is the bang-bang Lyapunov law "always F_N,max": 200 N > pi F/(4 mu) = 126 N sticks
    scenario = Scenario.from_env_id(IDEAL)
    res = evaluate_agent(LyapunovAgent(S(p), gains={"g": 1e9}), scenario, TINY, reference_power=(1.0, 1.0))
    assert res.power.mean < 0.5  # W, against 18 W for the best constant
    with pytest.raises(ValueError, match="g must lie in"):
        LyapunovAgent(S(p), gains={"g": -1.0})


def test_clipped_optimal_tracks_the_desired_force_where_friction_can() -> None:
    p = ideal_params()
    k_d, c_d = matched_gains(p)
    assert k_d == pytest.approx(p.mass * p.omega**2 - p.stiffness)
    agent = ClippedOptimalAgent(S(p), gains={"k_d": 2e4, "c_d": 50.0})
    x = np.array([1e-3, 1e-3, -1e-3])
    v = np.array([0.4, -0.1, 0.1])
    f_d = -(2e4 * x + 50.0 * v)  # [-40, -15, 15] N
    a, _ = agent.predict(obs_of(x, v))
    expected = np.where(f_d * v < 0, np.abs(f_d) / p.mu_c, 0.0)  # [80, 0, 0] N
    assert normal_force_of(agent, a) == pytest.approx(expected, abs=1e-3)


def test_clipped_optimal_with_pure_stiffness_is_the_switching_law() -> None:
    p = ideal_params()
    rng = np.random.default_rng(3)
    obs = obs_of(rng.uniform(-2e-3, 2e-3, 64), rng.uniform(-1.0, 1.0, 64))
    clipped = ClippedOptimalAgent(S(p), gains={"k_d": 1e12, "c_d": 0.0}).predict(obs)[0]
    switching = SwitchingAgent(S(p), tune=False).predict(obs)[0]
    np.testing.assert_array_equal(clipped, switching)


def test_modulated_friction_follows_the_offset_free_amplitude() -> None:
    p = ideal_params()
    g = 5e4
    agent = ModulatedFrictionAgent(S(p), gains={"g": g})
    t = np.arange(0, 0.05, 1 / 2000.0)
    w = 2 * np.pi * 80.0
    amp, offset = 1.2e-3, 0.8e-3  # a motion held 0.8 mm off centre
    x = offset + amp * np.sin(w * t)
    v = amp * w * np.cos(w * t)
    state = None
    forces = []
    for i in range(t.size):
        a, state = agent.predict(obs_of(x[i], v[i]), state, np.array([i == 0]))
        forces.append(normal_force_of(agent, a)[0])
    # after the first two reversals the force is g times the amplitude, not g |x_peak| (2.0 or 0.4 mm)
    late = np.array(forces[t.size // 2 :])
    assert late == pytest.approx(g * amp, rel=0.02)
    assert forces[0] == 0.0


def test_open_loop_schedule_and_fit() -> None:
    p = ideal_params()
    ph = np.linspace(0, 2 * np.pi, 50)
    c = np.array([0.2, 0.5, -0.3, 0.1, 0.0])
    expected = np.clip(0.2 + 0.5 * np.cos(ph) - 0.3 * np.sin(ph) + 0.1 * np.cos(2 * ph), -1, 1)
    np.testing.assert_allclose(schedule_actions(c, ph), expected, atol=1e-12)
    # the K-harmonic fit of a constant agent is that constant
    coef = fit_schedule(ConstantAgent(S(p), 50.0), 3, QUICK_SETUP)
    assert coef[0] == pytest.approx(2 * 50.0 / 200.0 - 1, abs=1e-9)
    np.testing.assert_allclose(coef[1:], 0.0, atol=1e-9)


def test_optimized_open_loop_beats_the_best_constant() -> None:
    p = ideal_params()
    cache = TuningCache()
    tiny = TuningSetup(episodes=1, duration=0.15, transient=0.08, grid=3, levels=1)
    agent = OpenLoopAgent(S(p), harmonics=4, setup=tiny, cache=cache, generations=2, population=8)
    best = find_best_constant(S(p), cache=cache)
    assert agent.tuned_power is not None and agent.tuned_power > 1.5 * best.power
    assert agent.coefficients.shape == (9,)


# ---------------------------------------------------------------------------- registry
def test_registry_builds_every_baseline_from_an_env() -> None:
    import frictiongym  # noqa: F401

    env = gym.make(IDEAL)
    specs = [
        "constant:40",
        "analytic",
        "switching:f_high=180,f_low=0",
        "modulated:g=5e4",
        "lyapunov:g=120",
        "clipped-optimal:k_d=1e5,c_d=10",
        "open-loop:coefficients=[0,1,0]",
    ]
    for spec in specs:
        agent = make_agent(spec, env=env)
        assert agent.spec == spec
        assert agent.predict(np.zeros(7, np.float32))[0].shape == (1,)
    env.close()
    assert make_agent("switching:f_high=180", S(ideal_params())).gains == {"f_high": 180.0, "f_low": 0.0}


@pytest.mark.parametrize(
    "spec, match",
    [
        ("foo", "unknown agent"),
        ("constant", "constant:U"),
        ("constant:abc", "constant:U"),
        ("constant:nan", "finite"),
        ("switching:gain=3", "switching takes f_high, f_low"),
        ("switching:f_high", "key=value"),
        ("lyapunov:g=abc", "number"),
        ("analytic:3", "no arguments"),
        ("ppo:", "needs a path"),
        ("", "non-empty"),
    ],
)
def test_bad_agent_spec_is_a_one_line_value_error(spec: str, match: str) -> None:
    with pytest.raises(ValueError, match=match) as info:
        parse_spec(spec)
    assert "\n" not in str(info.value)


def test_constant_spec_out_of_range() -> None:
    with pytest.raises(ValueError, match=r"must lie in \[0, 200\] N"):
        make_agent("constant:300", S(ideal_params()))


# ---------------------------------------------------------------------------- SB3 models
@pytest.mark.slow
def test_sb3_loader_applies_the_saved_normalization(tmp_path) -> None:
    pytest.importorskip("stable_baselines3")
    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

    import frictiongym  # noqa: F401

    venv = VecNormalize(DummyVecEnv([lambda: gym.make(IDEAL)]), norm_obs=True, norm_reward=True, clip_obs=5.0)
    rng = np.random.default_rng(0)
    venv.obs_rms.mean = rng.normal(size=7)
    venv.obs_rms.var = rng.uniform(0.1, 4.0, size=7)
    model = PPO("MlpPolicy", venv, n_steps=64, batch_size=32, seed=0, device="cpu")
    run = tmp_path / "run"
    run.mkdir()
    model.save(run / "model.zip")
    venv.save(str(run / "vecnormalize.pkl"))

    agent = make_agent(f"ppo:{run}")
    obs = rng.uniform(-2, 2, size=(5, 7)).astype(np.float32)
    expected, _ = model.predict(venv.normalize_obs(obs), deterministic=True)
    got, _ = agent.predict(obs, deterministic=True)
    np.testing.assert_array_equal(got, np.clip(expected, -1, 1))
    single, _ = agent.predict(obs[0], deterministic=True)
    assert single.shape == (1,)
    # the model file alone finds its statistics next to it
    assert make_agent(f"ppo:{run / 'model.zip'}").stats_path == run / "vecnormalize.pkl"
    # and it goes through the same evaluation as the baselines
    res = evaluate_agent(agent, Scenario.from_env_id(IDEAL), TINY, reference_power=(1.0, 1.0))
    assert res.power.n == 2 and np.all(np.isfinite(res.p_dis)) and res.agent == f"ppo:{run}"
    with pytest.raises(ValueError, match="size 7"):
        agent.predict(np.zeros(9, np.float32))
    with pytest.raises(FileNotFoundError, match="model.zip"):
        make_agent(f"ppo:{tmp_path}")
