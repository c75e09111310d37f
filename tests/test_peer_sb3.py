"""stable-baselines3's own VecEnv tests, ported to the SB3 adapter over the three ids (issue 24).

Ported from DLR-RM/stable-baselines3 ``tests/test_vec_envs.py``, with ``DummyVecEnv`` over
``gym.make(id)`` as the reference in place of SB3's toy envs:

* ``test_vecenv_custom_calls``: ``env_method``, ``get_attr`` with ``None``, int, list and
  negative indices; ``set_attr`` (refused by design, with an error that says what to do).
* ``test_vecenv_terminal_obs``: ``terminal_observation`` exactly on the done steps, equal to
  ``DummyVecEnv``'s; plus the whole step (observations, rewards, dones, infos with the terminal
  step's energy ledger, ``reset_infos``) equal to ``DummyVecEnv``'s.
* the ``VEC_ENV_WRAPPERS`` axis (``VecNormalize``, ``VecFrameStack``, and ``VecMonitor``) over
  the adapter and over ``DummyVecEnv``.
* ``test_vec_seeding`` (``seed()`` then ``reset()``) and ``test_vec_env_set_options``
  (per-copy options).
* ``tests/test_vec_normalize.py`` (statistics saved and loaded over the adapter) and
  ``tests/test_vec_check_nan.py`` (``VecCheckNan`` over it raises nothing).

Left out, with the reason: ``SubprocVecEnv`` and its start methods (the adapter is one process;
SB3's own class), the Dict/Tuple/discrete spaces (the env's spaces are Boxes), the image
``VecFrameStack`` channel tests and ``VecTransposeImage`` (no images), ``render`` (no frames:
``get_images`` returns None per copy), ``test_vecenv_func_checker`` (no env functions are given).
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
import pytest

import frictiongym

pytest.importorskip("stable_baselines3")
from stable_baselines3.common.vec_env import DummyVecEnv, VecFrameStack, VecMonitor, VecNormalize  # noqa: E402

from frictiongym.envs.sb3_vec_env import FrictionDamperSB3VecEnv  # noqa: E402

IDS = frictiongym.ENV_IDS
N_ENVS = 3
SHORT = {"episode_duration": 0.005}  # 10 control steps: episodes end within the test


def _adapter(env_id: str, **kw: Any) -> FrictionDamperSB3VecEnv:
    return FrictionDamperSB3VecEnv(N_ENVS, env_id=env_id, **{**SHORT, **kw})


def _dummy(env_id: str, **kw: Any) -> DummyVecEnv:
    return DummyVecEnv([lambda: gym.make(env_id, **{**SHORT, **kw}) for _ in range(N_ENVS)])


def _same(a: Any, b: Any) -> bool:
    from gymnasium.utils.env_checker import data_equivalence

    return bool(data_equivalence(a, b, exact=True))


@pytest.mark.parametrize("env_id", IDS)
def test_vecenv_terminal_obs_and_infos_match_dummy_vec_env(env_id: str) -> None:
    ours, ref = _adapter(env_id), _dummy(env_id)
    ours.seed(7)
    ref.seed(7)
    assert np.array_equal(ours.reset(), ref.reset())
    assert _same(ours.reset_infos, ref.reset_infos)
    assert all("params" in info for info in ours.reset_infos)
    rng = np.random.default_rng(0)
    dones_seen = 0
    for t in range(25):
        actions = rng.uniform(-1, 1, (N_ENVS, 1)).astype(np.float32)
        obs_a, rew_a, done_a, infos_a = ours.step(actions)
        obs_b, rew_b, done_b, infos_b = ref.step(actions)
        assert np.array_equal(obs_a, obs_b) and np.array_equal(rew_a, rew_b) and np.array_equal(done_a, done_b), t
        assert _same(infos_a, infos_b), t
        for info, done in zip(infos_a, done_a, strict=True):
            assert ("terminal_observation" in info) == bool(done)
            if done:
                # the terminal step's ledger is the finished episode's, not the new one's zeros
                assert info["ledger"]["w_exc"] != 0.0 and info["TimeLimit.truncated"] is True
        if done_a.any():
            assert _same(ours.reset_infos, ref.reset_infos), t
        dones_seen += int(done_a.sum())
    assert dones_seen == 2 * N_ENVS


def test_vecenv_custom_calls() -> None:
    venv = _adapter(IDS[2])
    venv.reset()
    assert venv.get_attr("num_envs") == [N_ENVS] * N_ENVS
    params = venv.get_attr("params")
    assert venv.get_attr("params", indices=[-1]) == [params[-1]]
    assert venv.get_attr("params", indices=[0, -1]) == [params[0], params[2]]
    assert venv.get_attr("params", indices=1) == [params[1]]
    assert len(venv.env_method("ledger", indices=[0, 2])) == 2
    obs_info = venv.env_method("reset", indices=[-1], seed=3)
    assert len(obs_info) == 1 and obs_info[0][1]["params"] == venv.get_attr("params", indices=-1)[0]
    with pytest.raises(IndexError, match=r"\[-3, 3\)"):
        venv.get_attr("params", indices=[3])
    with pytest.raises(IndexError):
        venv.get_attr("params", indices=[-4])
    with pytest.raises(AttributeError, match=r"scenario\.replace.*set_options"):
        venv.set_attr("params", None, indices=[0])
    assert venv.env_is_wrapped(gym.Wrapper, indices=-1) == [False]


def test_dummy_vec_env_accepts_the_same_negative_indices() -> None:
    ref = _dummy(IDS[0])
    ref.reset()
    assert len(ref.get_attr("params", indices=[-1])) == 1


@pytest.mark.parametrize("wrapper", ["VecNormalize", "VecFrameStack", "VecMonitor"])
def test_vec_env_wrappers_match_dummy_vec_env(wrapper: str) -> None:
    def wrap(v: Any) -> Any:
        if wrapper == "VecNormalize":
            return VecNormalize(v)
        if wrapper == "VecFrameStack":
            return VecFrameStack(v, n_stack=2)
        return VecMonitor(v)

    ours, ref = wrap(_adapter(IDS[1])), wrap(_dummy(IDS[1]))
    ours.seed(1)
    ref.seed(1)
    assert np.array_equal(ours.reset(), ref.reset())
    rng = np.random.default_rng(2)
    for t in range(22):
        actions = rng.uniform(-1, 1, (N_ENVS, 1)).astype(np.float32)
        obs_a, rew_a, done_a, infos_a = ours.step(actions)
        obs_b, rew_b, done_b, infos_b = ref.step(actions)
        assert np.array_equal(obs_a, obs_b) and np.array_equal(rew_a, rew_b) and np.array_equal(done_a, done_b), t
        for a, b in zip(infos_a, infos_b, strict=True):
            a.get("episode", {}).pop("t", None)  # VecMonitor's wall-clock time
            b.get("episode", {}).pop("t", None)
        assert _same(infos_a, infos_b), t


def test_vec_seeding_and_options() -> None:
    """``seed()`` takes effect at the next reset, once; ``set_options`` per copy (SB3's tests)."""
    a, b = _adapter(IDS[2]), _adapter(IDS[2])
    a.seed(5)
    b.seed(5)
    assert np.array_equal(a.reset(), b.reset())
    ref = _dummy(IDS[2])
    ref.seed(5)
    ref.reset()
    assert _same(a.reset_infos, ref.reset_infos)
    a.set_options([{}, {"frequency": 50.0}, {}])
    a.reset()
    assert [p.frequency for p in a.get_attr("params")][1] == 50.0
    assert a.reset_infos[1]["params"].frequency == 50.0


def test_vec_normalize_save_and_load_over_the_adapter(tmp_path) -> None:
    """SB3's ``tests/test_vec_normalize.py``: statistics saved and loaded over the adapter
    normalize alike, and a ``VecCheckNan`` over it sees no NaN (``tests/test_vec_check_nan.py``)."""
    from stable_baselines3.common.vec_env import VecCheckNan

    venv = VecNormalize(_adapter(IDS[1]))
    venv.seed(0)
    venv.reset()
    rng = np.random.default_rng(0)
    for _ in range(15):
        venv.step(rng.uniform(-1, 1, (N_ENVS, 1)).astype(np.float32))
    path = tmp_path / "vecnormalize.pkl"
    venv.save(str(path))
    loaded = VecNormalize.load(str(path), _adapter(IDS[1]))
    obs = rng.normal(size=(N_ENVS, venv.observation_space.shape[0])).astype(np.float32)
    assert np.array_equal(venv.normalize_obs(obs), loaded.normalize_obs(obs))
    checked = VecCheckNan(_adapter(IDS[2]), raise_exception=True)
    checked.reset()
    for _ in range(12):
        checked.step(rng.uniform(-1, 1, (N_ENVS, 1)).astype(np.float32))
