"""The one step core: the single env, the vector env and the SB3 adapter report one info schema,
with equal values for equally seeded copies."""

from __future__ import annotations

import numpy as np
import pytest

import frictiongym  # noqa: F401  (registers the ids)
from frictiongym.envs import info_schema
from frictiongym.envs.friction_damper import FrictionDamperEnv
from frictiongym.envs.info_schema import INFO_FIELDS, INFO_NAMES, LEDGER_NAMES
from frictiongym.envs.vector import FrictionDamperVectorEnv

SCHEMA = set(INFO_NAMES) | {"ledger"}
KWARGS = {"preset": "paper", "obs_noise": 0.02, "start": "random"}
#: The generalist's options (issue 14): per-episode frequencies, observation scales and reward divisors.
GENERALIST = {
    "preset": "ideal",
    "randomize": {"frequency": [20.0, 200.0]},
    "randomize_log": True,
    "obs_range": "adaptive",
    "obs_frequency": True,
    "reward_normalization": "viscous",
    "obs_noise": 0.02,
    "start": "random",
    "episode_duration": 0.002,  # 4 steps: the autoresets draw new frequencies within the test
}
# inside, beyond and exactly at the action bounds: saturation and its flag are exercised
ACTIONS = [0.3, -1.4, 1.0, 2.0, -0.2, -1.0]


def _single_infos(seed: int) -> list[dict]:
    env = FrictionDamperEnv(**KWARGS)
    env.reset(seed=seed)
    return [env.step(np.array([a], np.float32))[4] for a in ACTIONS]


def test_single_env_info_follows_the_schema_with_its_types() -> None:
    for info in _single_infos(3):
        assert set(info) == SCHEMA
        for field in INFO_FIELDS:
            assert type(info[field.name]) is field.kind, field.name
        assert set(info["ledger"]) == set(LEDGER_NAMES)
    flags = [info["action_saturated"] for info in _single_infos(3)]
    assert flags == [abs(a) > 1.0 for a in ACTIONS]


def test_vector_copy_reports_the_single_env_values_bit_for_bit() -> None:
    venv = FrictionDamperVectorEnv(num_envs=3, **KWARGS)
    venv.reset(seed=[11, 3, 5])
    single = _single_infos(3)
    for a, ref in zip(ACTIONS, single, strict=True):
        _, _, _, _, info = venv.step(np.array([[0.0], [a], [0.5]], np.float32))
        assert {k for k in info if not k.startswith("_")} == SCHEMA
        assert all(info["_" + k].all() for k in INFO_NAMES)
        for field in INFO_FIELDS:
            assert info[field.name][1] == ref[field.name], field.name
            assert info[field.name].dtype == np.dtype(field.kind), field.name
        for name in LEDGER_NAMES:
            assert info["ledger"][name][1] == ref["ledger"][name], name


def test_sb3_adapter_forwards_every_schema_entry() -> None:
    pytest.importorskip("stable_baselines3")
    from frictiongym.envs.sb3_vec_env import FrictionDamperSB3VecEnv

    venv = FrictionDamperSB3VecEnv(num_envs=3, **KWARGS)
    venv.seed(3)
    venv.reset()
    single = _single_infos(3)
    for a, ref in zip(ACTIONS, single, strict=True):
        _, _, _, infos = venv.step(np.array([[a], [0.0], [0.5]], np.float32))
        assert len(infos) == 3
        assert set(infos[0]) - {"terminal_observation", "TimeLimit.truncated"} == SCHEMA
        # copy 0 is seeded with 3, as the single env; TimeLimit.truncated on every step, as DummyVecEnv
        assert infos[0] == {**ref, "TimeLimit.truncated": False}


def test_schema_is_documented_in_the_module_and_the_env_docstring() -> None:
    for name in INFO_NAMES:
        assert f"``{name}``" in info_schema.__doc__, name
        assert f"``{name}``" in FrictionDamperEnv.__doc__, name


def test_the_row_dicts_follow_the_schema_fields_in_order() -> None:
    from frictiongym.envs.info_schema import LEDGER_FIELDS, ledger_row_dict, step_info_dict

    row = [float(j) + 0.5 for j in range(len(INFO_FIELDS))]
    info = step_info_dict(row + [0.0] * len(LEDGER_FIELDS))
    assert list(info) == [*INFO_NAMES, "ledger"]
    for j, field in enumerate(INFO_FIELDS):
        assert type(info[field.name]) is field.kind and info[field.name] == field.kind(row[j]), field.name
    led = ledger_row_dict([float(j) for j in range(len(LEDGER_FIELDS))])
    assert list(led) == list(LEDGER_NAMES) and list(led.values()) == [float(j) for j in range(len(LEDGER_FIELDS))]


def _single_rollout(kwargs: dict, seed: int, steps: int) -> tuple[np.ndarray, np.ndarray]:
    env = FrictionDamperEnv(**kwargs)
    obs, _ = env.reset(seed=seed)
    observations, rewards = [obs], []
    for k in range(steps):
        obs, r, _, trunc, _ = env.step(np.array([ACTIONS[k % len(ACTIONS)]], np.float32))
        rewards.append(r)
        if trunc:
            obs, _ = env.reset()
        observations.append(obs)
    return np.array(observations), np.array(rewards)


def test_generalist_options_are_bit_identical_in_the_single_vector_and_sb3_envs() -> None:
    pytest.importorskip("stable_baselines3")
    from frictiongym.envs.sb3_vec_env import FrictionDamperSB3VecEnv

    steps = 14  # three autoresets, each with its own frequency, scales and reward divisor
    obs_ref, rew_ref = _single_rollout(GENERALIST, 3, steps)
    assert obs_ref.shape[1] == 8 and len(np.unique(obs_ref[:, -1])) >= 3  # the frequency changed
    # same-step autoreset (the SB3 adapter) reproduces the single env's reset-on-truncation
    venv = FrictionDamperSB3VecEnv(num_envs=3, **GENERALIST)
    venv.seed(3)
    obs = [venv.reset()[0]]
    rewards = []
    for k in range(steps):
        o, r, _, _ = venv.step(np.array([[ACTIONS[k % len(ACTIONS)]], [0.0], [0.5]], np.float32))
        obs.append(o[0])
        rewards.append(r[0])
    assert np.array_equal(np.array(obs), obs_ref)
    assert np.array_equal(np.array(rewards), rew_ref.astype(np.float32))
    # the native vector env (next-step autoreset): copy 1 seeded 3 until its first truncation
    native = FrictionDamperVectorEnv(num_envs=3, **GENERALIST)
    o, _ = native.reset(seed=[11, 3, 5])
    assert np.array_equal(o[1], obs_ref[0])
    for k in range(native.max_episode_steps):
        o, r, _, _, _ = native.step(np.array([[0.0], [ACTIONS[k % len(ACTIONS)]], [0.5]], np.float32))
        assert r[1] == rew_ref[k]
        if k + 1 < native.max_episode_steps:  # (the single env's list holds the reset observation after that)
            assert np.array_equal(o[1], obs_ref[k + 1])
