"""The generalist's scenario options (issue 14): ``obs_range``, ``obs_frequency``,
``reward_normalization="viscous"`` and ``randomize_log``.

Validation errors name the option; the observation layout and size; no clipping at resonance
with the adaptive range where the fixed one clips most steps; the frequency entry's value; the
viscous reward divisor; log-uniform draws; the options through ``to_dict``, a saved model and
its evaluation (the model observes every evaluation scenario as at training); check_env clean.
"""

from __future__ import annotations

import math
import warnings
from pathlib import Path

import numpy as np
import pytest

import frictiongym  # noqa: F401  (registers the ids)
from frictiongym.envs.core.analytic import best_viscous_damper, power_bound
from frictiongym.envs.friction_damper import FrictionDamperEnv
from frictiongym.envs.make import make_env, make_vec
from frictiongym.envs.scenario import Scenario
from frictiongym.envs.spaces import (
    FREQUENCY_NAME,
    OBS_BOUND,
    OBS_INDEX,
    frequency_feature,
    obs_index,
    obs_names,
    reference_displacement,
)

GENERALIST = {
    "obs_range": "adaptive",
    "obs_frequency": True,
    "reward_normalization": "viscous",
}
BAND = {"kind": "band", "centre": 80.0, "bandwidth": 20.0}
SUITE_FREQUENCIES = (20.0, 30.0, 44.0, 60.0, 80.0, 100.0, 120.0, 160.0, 200.0)


def _rollout(scenario: Scenario, action: float, seed: int = 0) -> tuple[np.ndarray, np.ndarray, list[dict]]:
    env = make_env(scenario)
    obs, _ = env.reset(seed=seed)
    a = np.array([action], np.float32)
    observations, rewards, infos = [obs], [], []
    for _ in range(scenario.episode_steps):
        obs, r, _, _, info = env.step(a)
        observations.append(obs)
        rewards.append(r)
        infos.append(info)
    return np.array(observations), np.array(rewards), infos


# ---------------------------------------------------------------------- validation
@pytest.mark.parametrize(
    ("kwargs", "error", "names"),
    [
        ({"obs_range": "wide"}, ValueError, "obs_range"),
        ({"obs_range": 2.0}, ValueError, "obs_range"),
        ({"obs_frequency": "yes"}, TypeError, "obs_frequency"),
        ({"randomize_log": 1}, TypeError, "randomize_log"),
        ({"randomize_log": True}, ValueError, "randomize_log"),
        ({"randomize_log": True, "randomize": {"amplitude": [40, 100]}}, ValueError, "randomize_log"),
        ({"randomize_resonance": 0.5}, ValueError, "randomize_resonance"),
        (
            {"randomize_resonance": 1.5, "randomize": {"frequency": [20, 200]}},
            ValueError,
            r"randomize_resonance.*\[0, 1\]",
        ),
        (
            {"randomize_resonance": float("nan"), "randomize": {"frequency": [20, 200]}},
            ValueError,
            "randomize_resonance",
        ),
        ({"reward_normalization": "passive"}, ValueError, "reward_normalization"),
        ({"obs_range": "adaptive", "params": {"amplitude": 0.0}}, ValueError, "obs_range"),
        ({"reward_normalization": "viscous", "params": {"amplitude": 0.0}}, ValueError, "reward_normalization"),
        # both ends of a randomized range are checked at construction, not mid-training
        ({"obs_range": "adaptive", "randomize": {"amplitude": [0.0, 80.0]}}, ValueError, "obs_range"),
        ({"obs_range": "adaptive", "excitation": BAND}, ValueError, "obs_range"),
        ({"obs_frequency": True, "excitation": BAND}, ValueError, "obs_frequency"),
        (
            {"reward_normalization": "viscous", "excitation": BAND},
            ValueError,
            "reward_normalization",
        ),
    ],
)
def test_bad_options_raise_naming_the_option(kwargs: dict, error: type, names: str) -> None:
    with pytest.raises(error, match=names):
        Scenario.from_kwargs(preset="ideal", **kwargs)


def test_a_baseline_refuses_the_adaptive_range_it_cannot_read() -> None:
    from frictiongym.agents.registry import make_agent

    with pytest.raises(ValueError, match="obs_range"):
        make_agent("switching", Scenario.from_kwargs(preset="ideal", obs_range="adaptive"))


# ---------------------------------------------------------------------- layout
@pytest.mark.parametrize("full_state", [False, True])
@pytest.mark.parametrize("obs_frequency", [False, True])
def test_layout_and_size_of_every_option_combination(full_state: bool, obs_frequency: bool) -> None:
    names = obs_names(full_state, obs_frequency)
    assert len(names) == 7 + 2 * full_state + obs_frequency
    env = FrictionDamperEnv(
        preset="ideal", params={"frequency": 60.0}, full_state=full_state, obs_frequency=obs_frequency
    )
    assert env.observation_space.shape == (len(names),)
    plain = FrictionDamperEnv(preset="ideal", params={"frequency": 60.0}, full_state=full_state)
    o, _ = env.reset(seed=4)
    o0, _ = plain.reset(seed=4)
    for _ in range(30):
        # the frequency entry is appended last: the others are the plain layout's, bit for bit
        assert np.array_equal(o[: len(o0)], o0)
        o = env.step(np.array([0.2], np.float32))[0]
        o0 = plain.step(np.array([0.2], np.float32))[0]
    if obs_frequency:
        assert names[-1] == FREQUENCY_NAME and obs_index(FREQUENCY_NAME, full_state, True) == len(names) - 1
    for name in names[:-1] if obs_frequency else names:
        assert obs_index(name, full_state, obs_frequency) == OBS_INDEX[name]
    with pytest.raises(ValueError, match="frequency"):
        obs_index(FREQUENCY_NAME, full_state, False)


# ---------------------------------------------------------------------- range
def test_adaptive_range_does_not_clip_at_resonance_where_the_fixed_range_clips() -> None:
    # ideal preset at 44 Hz (resonance 44.1 Hz), 20 N of normal force: about the passive
    # ceiling F^2/(8c) (the reward is within 1 % of the viscous divisor there), and the
    # fixed-range displacement sits at the +-10 clip on most steps
    action = -0.8
    clipped = {}
    for obs_range in ("fixed", "adaptive"):
        sc = Scenario.from_kwargs(preset="ideal", params={"frequency": 44.0}, episode_duration=0.5, obs_range=obs_range)
        obs, _, _ = _rollout(sc, action)
        clipped[obs_range] = (np.abs(obs[:, :3]) >= OBS_BOUND).mean(axis=0)
        if obs_range == "adaptive":
            assert np.abs(obs[:, :3]).max() < 0.5 * OBS_BOUND
    assert clipped["fixed"][OBS_INDEX["x"]] > 0.5 and clipped["fixed"][OBS_INDEX["v"]] > 0.2
    assert (clipped["adaptive"] == 0.0).all()


@pytest.mark.parametrize("preset", ["ideal", "paper"])
def test_adaptive_range_keeps_x_v_a_of_order_one_across_the_suite(preset: str) -> None:
    # the fixed range's rms of x spans ~25-40x over 20-200 Hz at the analytic constant
    # command; the adaptive one's stays within [0.1, 2] (x, v and a alike)
    from frictiongym.envs.core.analytic import analytic_optimum
    from frictiongym.envs.spaces import command_to_action

    rms_fixed, rms_adaptive = [], []
    for f in (20.0, 80.0, 200.0):
        for obs_range, out in (("fixed", rms_fixed), ("adaptive", rms_adaptive)):
            sc = Scenario.from_kwargs(preset=preset, params={"frequency": f}, episode_duration=0.5, obs_range=obs_range)
            p = sc.params
            a = float(command_to_action(analytic_optimum(p).command, p.u_min, p.u_max))
            obs, _, _ = _rollout(sc, a)
            out.append(np.sqrt((obs[500:, :3] ** 2).mean(axis=0)))
    fixed, adaptive = np.array(rms_fixed), np.array(rms_adaptive)
    assert fixed[:, 0].max() / fixed[:, 0].min() > 10.0
    assert adaptive.min() > 0.1 and adaptive.max() < 2.0


def test_adaptive_scales_follow_each_episode_of_a_randomized_scenario() -> None:
    sc = Scenario.from_kwargs(preset="ideal", randomize={"frequency": [20, 200], "amplitude": [40, 100]}, **GENERALIST)
    env = make_env(sc)
    for seed in range(4):
        env.reset(seed=seed)
        p = env.params
        x_ref = reference_displacement(p)
        assert env._core.scale[0, :3].tolist() == [x_ref, p.omega * x_ref, p.omega**2 * x_ref]
        # the viscous-matched response: F / |k - m w^2 + j (c + c_v) w|
        c_v, _ = best_viscous_damper(p.amplitude, p.omega, p.mass, p.stiffness, p.damping)
        h = abs(complex(p.stiffness - p.mass * p.omega**2, (p.damping + c_v) * p.omega))
        assert x_ref == pytest.approx(p.amplitude / h, rel=1e-12)


# ---------------------------------------------------------------------- frequency
@pytest.mark.parametrize("full_state", [False, True])
def test_frequency_entry_is_log10_of_f_over_80_hz(full_state: bool) -> None:
    for f in (20.0, 44.0, 80.0, 200.0):
        sc = Scenario.from_kwargs(preset="paper", params={"frequency": f}, obs_frequency=True, full_state=full_state)
        obs, _, _ = _rollout(sc.replace(episode_duration=0.005), 0.0)
        assert np.allclose(obs[:, -1], math.log10(f / 80.0), rtol=0.0, atol=1e-6)  # float32 of the value
        assert frequency_feature(f) == pytest.approx(math.log10(f / 80.0), rel=1e-14)
    # a randomized scenario shows each episode's own frequency
    sc = Scenario.from_kwargs(preset="ideal", randomize={"frequency": [20, 200]}, obs_frequency=True)
    env = make_env(sc)
    seen = []
    for seed in range(5):
        obs, _ = env.reset(seed=seed)
        assert obs[-1] == np.float32(frequency_feature(env.params.frequency))
        seen.append(obs[-1])
    assert len(set(seen)) == 5


# ---------------------------------------------------------------------- reward
def test_viscous_reward_is_the_friction_power_over_the_best_viscous_damper() -> None:
    divisors = []
    for f in SUITE_FREQUENCIES:
        sc = Scenario.from_kwargs(
            preset="ideal", params={"frequency": f}, reward_normalization="viscous", episode_duration=0.01
        )
        p = sc.params
        divisor = best_viscous_damper(p.amplitude, p.omega, p.mass, p.stiffness, p.damping)[1]
        assert divisor <= power_bound(p.amplitude, p.damping)  # the passive ceiling F^2/(8c)
        _, rewards, infos = _rollout(sc, -0.5)
        assert rewards.tolist() == [info["p_fric"] / divisor for info in infos]
        divisors.append(divisor)
    # across 20-200 Hz the divisor moves ~20x with the achievable power (the analytic optimum: ~1000x)
    from frictiongym.envs.core.analytic import analytic_optimum

    analytic = [
        analytic_optimum(Scenario.from_kwargs(preset="ideal", params={"frequency": f}).params).power
        for f in SUITE_FREQUENCIES
    ]
    assert max(divisors) / min(divisors) < 25.0 < max(analytic) / min(analytic)


def test_viscous_rewards_of_a_good_constant_are_of_order_one_at_every_frequency() -> None:
    # the action of the best of five constants per frequency: its steady reward lies in
    # [0.5, 1.5] everywhere, while in watts the same rewards span more than 10x
    watts, ratios = [], []
    for f in (20.0, 44.0, 200.0):
        sc = Scenario.from_kwargs(
            preset="ideal", params={"frequency": f}, reward_normalization="viscous", episode_duration=0.5
        )
        best = max(_rollout(sc, a)[1][500:].mean() for a in (-0.9, -0.8, -0.5, 0.0, 0.5))
        ratios.append(best)
        watts.append(best * sc.reward_divisor(sc.params))
    assert min(ratios) > 0.5 and max(ratios) < 1.5
    assert max(watts) / min(watts) > 10.0


# ---------------------------------------------------------------------- randomize_log
def test_randomize_log_draws_the_frequency_log_uniformly() -> None:
    kw = {"preset": "ideal", "randomize": {"frequency": [20, 200]}}
    log_sc = Scenario.from_kwargs(randomize_log=True, **kw)
    lin_sc = Scenario.from_kwargs(**kw)
    rng_log, rng_lin = np.random.default_rng(1), np.random.default_rng(1)
    f_log = np.array([log_sc.episode(rng_log)[0].frequency for _ in range(400)])
    f_lin = np.array([lin_sc.episode(rng_lin)[0].frequency for _ in range(400)])
    geo = math.sqrt(20 * 200)  # 63 Hz: half the log range; 24 % of the linear one
    assert 0.42 < (f_log < geo).mean() < 0.58 and (f_lin < geo).mean() < 0.32
    assert f_log.min() >= 20.0 and f_log.max() <= 200.0
    # one uniform draw per episode either way: the same generator state afterwards
    assert rng_log.uniform() == rng_lin.uniform()
    # fixed draws for evaluation follow it too (and are plain fixed scenarios)
    draws = log_sc.draws(40, seed=0)
    assert all(not d.is_randomized and not d.randomize_log for d in draws)
    assert 0.3 < np.mean([d.params.frequency < geo for d in draws]) < 0.7


def test_randomize_resonance_draws_its_share_in_the_resonance_band() -> None:
    from frictiongym.envs.scenario import RESONANCE_BAND

    kw = {"preset": "ideal", "randomize": {"frequency": [20, 200]}, "randomize_log": True}
    share = 0.4
    sc = Scenario.from_kwargs(randomize_resonance=share, **kw)
    f_n = sc.params.natural_frequency
    assert f_n == pytest.approx(44.1, abs=0.05)  # Table 1: sqrt(k/m) / 2 pi
    rng = np.random.default_rng(3)
    f = np.array([sc.episode(rng)[0].frequency for _ in range(2000)])
    in_band = (f > f_n / RESONANCE_BAND) & (f < f_n * RESONANCE_BAND)
    # the share drawn in the band, plus the rest's log-uniform share of it
    expected = share + (1 - share) * math.log(RESONANCE_BAND**2) / math.log(10.0)
    assert abs(in_band.mean() - expected) < 4 * math.sqrt(expected * (1 - expected) / f.size)
    assert f.min() >= 20.0 and f.max() <= 200.0
    # seeded: the same draws again; and the band is cut to the range (50-200 Hz: 50-55 Hz)
    rng = np.random.default_rng(3)
    assert [sc.episode(rng)[0].frequency for _ in range(5)] == list(f[:5])
    assert sc.resonance_band(50.0, 200.0) == (50.0, pytest.approx(f_n * RESONANCE_BAND))
    assert sc.resonance_band(100.0, 200.0) == (100.0, 200.0)  # no band inside: the whole range
    # it round-trips, names itself, and fixed draws drop it
    assert Scenario.from_dict(sc.to_dict()) == sc and "randomize_resonance=0.4" in sc.label
    assert all(d.randomize_resonance == 0.0 for d in sc.draws(4, seed=0))
    assert "randomize_resonance" not in Scenario.from_kwargs(**kw).to_dict()


# ---------------------------------------------------------------------- round trips
def test_options_round_trip_and_leave_default_scenarios_unchanged() -> None:
    sc = Scenario.from_kwargs(preset="paper", randomize={"frequency": [20, 200]}, randomize_log=True, **GENERALIST)
    d = sc.to_dict()
    assert {k: d[k] for k in (*GENERALIST, "randomize_log")} == {**GENERALIST, "randomize_log": True}
    assert Scenario.from_dict(d) == sc and Scenario.from_dict(d).key == sc.key
    assert sc.observation_options() == {"obs_range": "adaptive", "obs_frequency": True}
    plain = Scenario.from_kwargs(preset="paper")
    assert not {"obs_range", "obs_frequency", "randomize_log"} & set(plain.to_dict())
    assert plain.observation_options() == {}
    # a suite scenario observed as the generalist observes: same physics, its observation
    seen = plain.replace(**sc.observation_options())
    assert seen.params == plain.params and seen.obs_size == 8 and seen.obs_range == "adaptive"


def test_gymnasium_check_env_is_clean_with_the_options_on() -> None:
    import gymnasium as gym
    from gymnasium.utils.env_checker import check_env

    for kwargs in (
        {**GENERALIST, "randomize": {"frequency": [20, 200]}, "randomize_log": True},
        {**GENERALIST, "full_state": True, "obs_noise": 0.05},
    ):
        env = gym.make("frictiongym/FrictionDamperIdeal-v0", **kwargs)
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            check_env(env.unwrapped, skip_render_check=True)


@pytest.mark.slow
def test_options_travel_with_a_saved_model_into_its_evaluation(tmp_path: Path) -> None:
    pytest.importorskip("stable_baselines3")
    from train_helpers import ROLLOUT, write_tiny_hyperparams

    from frictiongym.agents.base import AgentDoesNotFit
    from frictiongym.agents.registry import make_agent
    from frictiongym.eval.evaluate import EvalSettings, evaluate_agent
    from frictiongym.train.config import resolve_config
    from frictiongym.train.trainer import train

    scenario = Scenario.from_env_id(
        "frictiongym/FrictionDamperIdeal-v0",
        randomize={"frequency": [20, 200]},
        randomize_log=True,
        episode_duration=0.05,
        **GENERALIST,
    )
    config = resolve_config(
        "ppo",
        scenario,
        timesteps=ROLLOUT,
        hyperparams_file=write_tiny_hyperparams(tmp_path),
        eval_freq=0,
        checkpoint_freq=0,
    )
    run = train(config, out=tmp_path / "runs", name="g", quiet=True).run.path
    agent = make_agent(f"ppo:{run}")
    assert agent.observation_options() == {"obs_range": "adaptive", "obs_frequency": True}
    assert agent.obs_dim == 8
    # a plain suite scenario: the model acts on it as it was trained to observe
    suite_scenario = Scenario.from_env_id("frictiongym/FrictionDamperIdeal-v0", params={"frequency": 44.0})
    agent.check_scenario(suite_scenario)
    settings = EvalSettings(seeds=(0,), episodes=1, episode_duration=0.05, transient=0.01, quick=True)
    res = evaluate_agent(agent, suite_scenario, settings, reference_power=(1.0, 1.0))
    assert np.isfinite(res.power.mean) and res.description["observation"] == agent.observation_options()
    # the observation it got: the generalist's, built from the suite scenario (what the model predicts on)
    venv = make_vec(suite_scenario.replace(**agent.observation_options()), 1)
    obs, _ = venv.reset(seed=0)
    assert obs.shape == (1, 8) and obs[0, -1] == np.float32(frequency_feature(44.0))
    agent.predict(obs, deterministic=True)
    # a band excitation cannot give the adaptive range: the model is left out of it, in one line
    with pytest.raises(AgentDoesNotFit, match="obs_range"):
        agent.check_scenario(Scenario.from_env_id("frictiongym/FrictionDamperIdeal-v0", excitation=BAND))


# ---------------------------------------------------------------------- the frequency suite
def test_the_frequency_suite_trains_its_generalists_with_the_options_and_ppo_generalist(tmp_path: Path) -> None:
    pytest.importorskip("stable_baselines3")
    from train_helpers import write_tiny_hyperparams

    from frictiongym.eval.suites import load_suite, suite_from_dict
    from frictiongym.train.suite_compare import suite_training_configs

    suite = load_suite("frequency")
    assert suite.hyperparams_for("ppo") == "ppo_generalist.yml" and suite.hyperparams_for("sac") is None
    configs = suite_training_configs(suite, quick=True)
    assert [c.scenario.params.actuator for c in configs] == ["ideal", "piezo"]
    for c in configs:
        # the lightly damped ideal preset looks further ahead (its mode rings up over 2m/c = 64 ms)
        assert c.hyperparams["gamma"] == {"ideal": 0.998, "piezo": 0.995}[c.scenario.params.actuator]
        assert c.hyperparams["gae_lambda"] == 0.95 and "net_arch=[256, 256]" in c.hyperparams["policy_kwargs"]
        assert c.hyperparams_source.endswith(f"ppo_generalist.yml[{c.env_id}]")
        sc = c.scenario
        assert (sc.obs_range, sc.obs_frequency, sc.reward_normalization, sc.randomize_log) == (
            "adaptive",
            True,
            "viscous",
            True,
        )
        assert sc.randomize == (("frequency", 14.0, 280.0),)  # a margin beyond the suite's 20-200 Hz
        assert sc.episode_duration == {"ideal": 0.5, "piezo": 0.25}[sc.params.actuator]
    # --hyperparams wins over the suite's file
    tiny = write_tiny_hyperparams(tmp_path)
    assert suite_training_configs(suite, quick=True, hyperparams=tiny)[0].hyperparams["gamma"] == 0.95
    # a suite's file is looked up beside the suite first
    (tmp_path / "mine.yml").write_text(tiny.read_text())
    data = {"sweeps": [{"base": {"preset": "ideal"}, "vary": {"frequency": [40, 80]}}]}
    train = [{"env_id": "frictiongym/FrictionDamperIdeal-v0"}]
    own = suite_from_dict({**data, "train": train, "hyperparams": {"ppo": "mine.yml"}}, str(tmp_path / "s.yml"))
    (tmp_path / "s.yml").write_text("")
    assert suite_training_configs(own, quick=True)[0].hyperparams["gamma"] == 0.95
    missing = suite_from_dict({**data, "train": train, "hyperparams": {"ppo": "none.yml"}}, str(tmp_path / "s.yml"))
    with pytest.raises(FileNotFoundError, match="none.yml"):
        suite_training_configs(missing, quick=True)
    with pytest.raises(ValueError, match="hyperparams"):
        suite_from_dict({**data, "train": train, "hyperparams": ["ppo_long_horizon.yml"]})
    with pytest.raises(ValueError, match="hyperparams"):
        suite_from_dict({**data, "hyperparams": {"ppo": "ppo_long_horizon.yml"}})
