"""The Gymnasium envs, the native vector env and the stable-baselines3 adapter (issue 3)."""

from __future__ import annotations

import math
import pickle
import warnings

import gymnasium as gym
import numpy as np
import pytest

import frictiongym
from frictiongym.envs.core.analytic import analytic_optimum
from frictiongym.envs.friction_damper import FrictionDamperEnv
from frictiongym.envs.scenario import DEFAULT_RANDOMIZATION
from frictiongym.envs.vector import FrictionDamperVectorEnv

IDS = frictiongym.ENV_IDS


def _rollout(env: gym.Env, actions: np.ndarray, seed: int) -> tuple[np.ndarray, np.ndarray]:
    obs, _ = env.reset(seed=seed)
    observations, rewards = [obs], []
    for a in actions:
        obs, r, term, trunc, _ = env.step(a)
        observations.append(obs)
        rewards.append(r)
        if term or trunc:
            obs, _ = env.reset()
            observations.append(obs)
    return np.array(observations), np.array(rewards)


@pytest.mark.parametrize("env_id", IDS)
def test_gymnasium_check_env_has_no_warnings(env_id: str) -> None:
    from gymnasium.utils.env_checker import check_env

    env = gym.make(env_id)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(env.unwrapped, skip_render_check=False)


@pytest.mark.parametrize("env_id", IDS)
def test_sb3_check_env_has_no_warnings(env_id: str) -> None:
    sb3_checker = pytest.importorskip("stable_baselines3.common.env_checker")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        sb3_checker.check_env(gym.make(env_id), warn=True)


def test_registered_ids_and_spaces() -> None:
    for env_id in IDS:
        spec = gym.spec(env_id)
        assert spec.max_episode_steps is None  # the scenario's episode_duration truncates
        assert spec.vector_entry_point == "frictiongym.envs.vector:FrictionDamperVectorEnv"
        env = gym.make(env_id)
        assert env.action_space == gym.spaces.Box(-1.0, 1.0, (1,), np.float32)
        assert env.observation_space.shape == (7,)
        assert np.all(np.isfinite(env.observation_space.low)) and np.all(np.isfinite(env.observation_space.high))


def test_seeded_determinism_and_different_seeds_differ() -> None:
    actions = np.random.default_rng(0).uniform(-1, 1, (300, 1)).astype(np.float32)
    env_id = "frictiongym/FrictionDamperRandom-v0"
    o1, r1 = _rollout(gym.make(env_id), actions, seed=7)
    o2, r2 = _rollout(gym.make(env_id), actions, seed=7)
    o3, r3 = _rollout(gym.make(env_id), actions, seed=8)
    np.testing.assert_array_equal(o1, o2)
    np.testing.assert_array_equal(r1, r2)
    assert not np.array_equal(r1, r3)


def test_pickled_env_continues_identically() -> None:
    env = gym.make("frictiongym/FrictionDamper-v0", obs_noise=0.01)
    env.reset(seed=3)
    for _ in range(50):
        env.step(np.array([0.3], np.float32))
    clone = pickle.loads(pickle.dumps(env))
    for k in range(100):
        a = np.array([math.sin(k)], np.float32)
        o1, r1, *_ = env.step(a)
        o2, r2, *_ = clone.step(a)
        np.testing.assert_array_equal(o1, o2)
        assert r1 == r2


@pytest.mark.parametrize("env_id", IDS)
def test_vector_env_matches_single_envs_step_for_step(env_id: str) -> None:
    n, steps = 3, 1100  # crosses two autoresets (500-step episodes)
    venv = gym.make_vec(env_id, num_envs=n, vectorization_mode="vector_entry_point")
    assert isinstance(venv.unwrapped, FrictionDamperVectorEnv)
    singles = [gym.make(env_id) for _ in range(n)]
    obs_v, _ = venv.reset(seed=11)
    obs_s = np.array([e.reset(seed=11 + i)[0] for i, e in enumerate(singles)])
    np.testing.assert_array_equal(obs_v, obs_s)
    pending = [False] * n
    rng = np.random.default_rng(1)
    saw_reset = False
    for _ in range(steps):
        a = rng.uniform(-1.1, 1.1, (n, 1)).astype(np.float32)
        obs_v, rew_v, term_v, trunc_v, _ = venv.step(a)
        for i, e in enumerate(singles):
            if pending[i]:  # NEXT_STEP autoreset: this step is the reset
                o, _ = e.reset()
                r, te, tr = 0.0, False, False
                pending[i] = False
                saw_reset = True
            else:
                o, r, te, tr, _ = e.step(a[i])
                pending[i] = te or tr
            np.testing.assert_array_equal(obs_v[i], o)
            assert rew_v[i] == r and term_v[i] == te and trunc_v[i] == tr
    assert saw_reset


def test_vector_env_same_step_autoreset_and_final_obs() -> None:
    venv = FrictionDamperVectorEnv(num_envs=2, max_episode_steps=5, autoreset_mode="SameStep", preset="ideal")
    single = FrictionDamperEnv(preset="ideal")
    venv.reset(seed=0)
    single.reset(seed=0)
    for _ in range(5):
        obs, rew, term, trunc, info = venv.step(np.full((2, 1), 0.2, np.float32))
        o, r, *_ = single.step(np.array([0.2], np.float32))
    assert trunc.all() and "final_obs" in info
    np.testing.assert_array_equal(info["final_obs"][0], o)
    o_reset, _ = single.reset()
    np.testing.assert_array_equal(obs[0], o_reset)  # copy 0 continues its generator like the single env


def test_vector_env_partial_reset_and_bad_inputs() -> None:
    venv = FrictionDamperVectorEnv(num_envs=4, preset="ideal")
    with pytest.raises(RuntimeError):
        venv.step(np.zeros((4, 1)))
    venv.reset(seed=5)
    for _ in range(10):
        venv.step(np.zeros((4, 1)))
    before = venv.states
    venv.reset(options={"reset_mask": np.array([True, False, False, True])})
    after = venv.states
    np.testing.assert_array_equal(before[1:3], after[1:3])
    assert after[0, 0] == 0.0 and after[3, 0] == 0.0
    with pytest.raises(ValueError, match="finite"):
        venv.step(np.array([[0.0], [np.nan], [0.0], [0.0]]))
    with pytest.raises(ValueError, match="shape"):
        venv.step(np.zeros((4, 2)))
    with pytest.raises(ValueError, match="num_envs"):
        FrictionDamperVectorEnv(num_envs=0)


def test_random_id_randomizes_each_episode_and_each_copy() -> None:
    env = gym.make("frictiongym/FrictionDamperRandom-v0")
    seen = []
    for ep in range(6):
        env.reset(seed=ep)
        p = env.unwrapped.params
        seen.append((p.frequency, p.amplitude, p.mu_c))
        for name, value in zip(("frequency", "amplitude", "mu_c"), seen[-1], strict=True):
            lo, hi = DEFAULT_RANDOMIZATION[name]
            assert lo <= value <= hi
        assert math.isclose(p.mu_s / p.mu_c, 1.5)
    assert len({s[0] for s in seen}) == 6
    venv = gym.make_vec("frictiongym/FrictionDamperRandom-v0", num_envs=4, vectorization_mode="vector_entry_point")
    venv.reset(seed=0)
    assert len({p.frequency for p in venv.unwrapped.params}) == 4


def test_sb3_adapter_matches_single_env() -> None:
    pytest.importorskip("stable_baselines3")
    from frictiongym.envs.sb3_vec_env import FrictionDamperSB3VecEnv

    vec = FrictionDamperSB3VecEnv(2, env_id="frictiongym/FrictionDamperIdeal-v0")
    vec.seed(21)
    obs = vec.reset()
    singles = [gym.make("frictiongym/FrictionDamperIdeal-v0") for _ in range(2)]
    np.testing.assert_array_equal(obs, np.array([e.reset(seed=21 + i)[0] for i, e in enumerate(singles)]))
    rng = np.random.default_rng(2)
    dones_seen = 0
    for _ in range(520):
        a = rng.uniform(-1, 1, (2, 1)).astype(np.float32)
        obs, rew, dones, infos = vec.step(a)
        for i, e in enumerate(singles):
            o, r, te, tr, info = e.step(a[i])
            assert rew[i] == np.float32(r)
            assert dones[i] == (te or tr)
            if dones[i]:
                dones_seen += 1
                np.testing.assert_array_equal(infos[i]["terminal_observation"], o)
                assert infos[i]["TimeLimit.truncated"]
                o, _ = e.reset()
            np.testing.assert_array_equal(obs[i], o)
            assert infos[i]["p_dis"] == info["p_dis"]
    assert dones_seen == 2


def test_bad_actions_raise_or_saturate() -> None:
    env = gym.make("frictiongym/FrictionDamperIdeal-v0")
    env.reset(seed=0)
    for bad in (np.array([np.nan], np.float32), np.array([np.inf]), [float("-inf")]):
        with pytest.raises(ValueError, match="finite"):
            env.step(bad)
    with pytest.raises(ValueError, match="shape"):
        env.step(np.zeros(3))
    _, _, _, _, info = env.step(np.array([5.0]))
    assert info["action_saturated"] and info["u_cmd"] == env.unwrapped.params.u_max
    _, _, _, _, info = env.step(np.array([-3.0]))
    assert info["action_saturated"] and info["u_cmd"] == env.unwrapped.params.u_min
    _, _, _, _, info = env.step(np.array([0.0]))
    assert not info["action_saturated"] and info["u_cmd"] == pytest.approx(100.0)
    with pytest.raises(RuntimeError):
        FrictionDamperEnv().step(np.zeros(1))


def test_reward_is_the_ledger_friction_power_and_the_ledger_closes() -> None:
    env = gym.make("frictiongym/FrictionDamper-v0", control_rate=1000.0)
    env.reset(seed=4)
    dt = env.unwrapped.scenario.control_period
    assert dt == pytest.approx(1e-3)
    total = 0.0
    rng = np.random.default_rng(0)
    for _ in range(400):
        _, r, _, _, info = env.step(rng.uniform(-1, 1, 1))
        total += r * dt
    led = info["ledger"]
    assert total == pytest.approx(led["w_fric"], rel=1e-12)
    assert abs(led["residual"]) <= 1e-9 * led["w_exc"]
    assert led["d_fric"] > 0.0


def test_analytic_reward_normalization() -> None:
    kw = {"params": {"frequency": 70.0, "amplitude": 60.0}}
    plain = gym.make("frictiongym/FrictionDamperIdeal-v0", **kw)
    norm = gym.make("frictiongym/FrictionDamperIdeal-v0", reward_normalization="analytic", **kw)
    plain.reset(seed=1)
    norm.reset(seed=1)
    p_max = analytic_optimum(plain.unwrapped.params).power
    for _ in range(30):
        _, r1, *_ = plain.step(np.array([-0.3]))
        _, r2, *_ = norm.step(np.array([-0.3]))
        assert r2 == pytest.approx(r1 / p_max, rel=1e-12)


def test_make_accepts_every_documented_kwarg() -> None:
    env = gym.make(
        "frictiongym/FrictionDamper-v0",
        preset="paper",
        params={
            "frequency": 100.0,
            "amplitude": 70.0,
            "friction_model": "coulomb",
            "preload": 95.0,
            "mu_c": 0.45,
            "mu_s": 0.6,
            "amp_bandwidth": 2000.0,
            "amp_slew_rate": 1e5,
        },
        control_rate=4000.0,
        episode_duration=0.01,
        reward_normalization="analytic",
        full_state=True,
        obs_noise=0.01,
        start="random",
        randomize={"amplitude": (60.0, 80.0)},
        render_mode="rgb_array",
    )
    obs, _ = env.reset(seed=0)
    p = env.unwrapped.params
    assert obs.shape == (9,) and p.frequency == 100.0 and p.friction_model == "coulomb"
    assert p.preload == 95.0 and 60.0 <= p.amplitude <= 80.0 and p.amp_bandwidth == 2000.0
    assert env.unwrapped.scenario.n_sub * p.dt == pytest.approx(1 / 4000.0)
    steps = 0
    while True:
        steps += 1
        *_, trunc, _ = env.step(env.action_space.sample())
        if trunc:
            break
    assert steps == 40  # episode_duration * control_rate
    frame = env.render()
    assert frame.dtype == np.uint8 and frame.ndim == 3 and frame.shape[2] == 3


def test_reset_options_set_the_excitation() -> None:
    env = gym.make("frictiongym/FrictionDamperIdeal-v0")
    obs, info = env.reset(seed=0, options={"frequency": 55.0, "amplitude": 30.0, "phase": 0.0, "x0": 1e-4})
    p = info["params"]
    assert (p.frequency, p.amplitude, p.phase) == (55.0, 30.0, 0.0)
    assert obs[0] == pytest.approx(0.1) and obs[3] == pytest.approx(0.3) and obs[6] == pytest.approx(1.0)
    with pytest.raises(ValueError, match="reset options"):
        env.reset(options={"frequencyy": 1.0})
    with pytest.raises(ValueError, match="frequency"):
        env.reset(options={"frequency": -5.0})


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"control_rate": 0.0}, "control_rate"),
        ({"control_rate": 1e9}, "control_rate"),
        ({"reward_normalization": "rms"}, "reward_normalization"),
        ({"start": "moving"}, "start"),
        ({"obs_noise": -1.0}, "obs_noise"),
        ({"obs_noise": float("nan")}, "obs_noise"),
        ({"episode_duration": 0.0}, "episode_duration"),
        ({"randomize": {"mass": (0.1, 0.2)}}, "randomize"),
        ({"randomize": {"frequency": (100.0, 30.0)}}, "randomize"),
        ({"randomize": {"frequency": (-5.0, 30.0)}}, "frequency"),
        ({"preset": "lab"}, "preset"),
        ({"params": {"mass": 0.0}}, "mass"),
        ({"params": {"frequency": float("nan")}}, "frequency"),
        ({"render_mode": "ansi"}, "render_mode"),
    ],
)
def test_invalid_kwargs_raise_value_error_naming_them(kwargs: dict, name: str) -> None:
    with pytest.raises(ValueError, match=name):
        FrictionDamperEnv(**kwargs)


def test_render_rgb_array_and_loop_drawn() -> None:
    env = gym.make("frictiongym/FrictionDamperIdeal-v0", render_mode="rgb_array")
    env.reset(seed=0)
    first = env.render()
    for k in range(200):
        env.step(np.array([1.0 if k % 10 < 5 else -1.0]))
    frame = env.render()
    assert frame.shape == first.shape == (240, 480, 3) and frame.dtype == np.uint8
    right = frame[:, 240:]
    assert (np.abs(right.astype(int) - first[:, 240:].astype(int)).sum(axis=2) > 0).sum() > 100  # the loop appeared
    env.close()
