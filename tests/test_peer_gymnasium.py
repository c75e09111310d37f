"""Gymnasium's own env, vector and vector-wrapper tests, ported to the three ids (issue 24).

Ported from Farama-Foundation/Gymnasium (1.x):

* ``tests/envs/test_envs.py``: ``test_all_env_api``, ``test_all_env_passive_env_checker``,
  ``test_env_determinism_rollout``, ``test_pickle_env``, parametrized over the ids as
  ``tests/envs/utils.py`` parametrizes over the registry.
* ``tests/envs/registration/test_make.py``: ``gym.make(env.spec)`` remakes the env; the spec's
  ``max_episode_steps`` (here: from the resolved scenario on every make).
* ``tests/vector/test_vector_env.py``: ``test_vector_env_equal`` (native vs ``SyncVectorEnv``
  instead of async vs sync, both autoreset modes, infos compared with ``data_equivalence``),
  ``test_final_obs_info``, ``test_random_seeding_basics``, ``test_partial_reset``.
* ``tests/wrappers/``: the single-env wrappers that apply to a Box env (TimeAwareObservation,
  FrameStackObservation, NormalizeObservation, NormalizeReward, RecordEpisodeStatistics,
  ClipAction, RescaleAction, FlattenObservation) over each id pass ``check_env`` (but the two
  with running statistics, whose seeded resets cannot repeat) and run across episode ends.
* ``tests/wrappers/vector/``: each vector wrapper of Gymnasium that applies to a Box env gives
  the same results over the native env as over ``SyncVectorEnv`` (RecordEpisodeStatistics,
  NormalizeObservation, NormalizeReward, ClipReward, DictInfoToList, ClipAction, RescaleAction,
  TransformObservation).

Left out, with the reason: the async vector env tests (the native env is one process; the
async env over the single env is Gymnasium's code, not ours), ``test_vector_obs_action_spaces``
over ``TESTING_SPACES`` (our spaces are fixed Boxes), the render tests (the vector env does not
render, by design; the single env's rgb_array frames are in ``tests/test_envs.py``), the jax and
torch conversion wrappers (no jax here), ``test_partial_reset_failure``'s assertions on the
DISABLED mode (the native env refuses DISABLED at construction, tested below).
"""

from __future__ import annotations

import pickle
import re
import warnings
from collections.abc import Callable
from typing import Any

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env, data_equivalence
from gymnasium.vector import AutoresetMode, SyncVectorEnv
from gymnasium.wrappers import vector as vw

import frictiongym

IDS = frictiongym.ENV_IDS
SEED = 0
NUM_STEPS = 50
#: short episodes, so that the vector tests cross several autoresets in few steps
SHORT = {"episode_duration": 0.005}  # 10 control steps at 2 kHz

# the warnings Gymnasium's own tests tolerate (infinite Box bounds, a non-normalized action space:
# ClipAction's and RescaleAction's spaces), plus check_env saying that it checks a wrapper
CHECK_ENV_IGNORE = re.compile(
    r"out of date|mujoco-py|has a wrapper applied to it|value is -?infinity|symmetric and normalized space"
)


@pytest.mark.parametrize("env_id", IDS)
def test_all_env_api(env_id: str) -> None:
    """The env checker passes with no warning (Gymnasium's ``test_all_env_api``)."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        env = gym.spec(env_id).make().unwrapped
        check_env(env, skip_render_check=True)
        env.close()
    unexpected = [str(w.message) for w in caught if not CHECK_ENV_IGNORE.search(str(w.message))]
    assert not unexpected


@pytest.mark.parametrize("env_id", IDS)
def test_all_env_passive_env_checker(env_id: str) -> None:
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        env = gym.make(env_id)
        env.reset()
        env.step(env.action_space.sample())
        env.close()
    assert not [str(w.message) for w in caught if not CHECK_ENV_IGNORE.search(str(w.message))]


@pytest.mark.parametrize("env_id", IDS)
def test_env_determinism_rollout(env_id: str) -> None:
    """Two envs seeded alike give equal observations, rewards, flags and infos, exactly."""
    spec = gym.spec(env_id)
    env_1 = spec.make(disable_env_checker=True, **SHORT)
    env_2 = spec.make(disable_env_checker=True, **SHORT)
    obs_1, info_1 = env_1.reset(seed=SEED)
    obs_2, info_2 = env_2.reset(seed=SEED)
    assert data_equivalence(obs_1, obs_2, exact=True)
    assert data_equivalence(info_1, info_2, exact=True)
    env_1.action_space.seed(SEED)
    for t in range(NUM_STEPS):
        action = env_1.action_space.sample()
        obs_1, rew_1, term_1, trunc_1, info_1 = env_1.step(action)
        obs_2, rew_2, term_2, trunc_2, info_2 = env_2.step(action)
        assert data_equivalence(obs_1, obs_2, exact=True), t
        assert env_1.observation_space.contains(obs_1)
        assert rew_1 == rew_2 and term_1 == term_2 and trunc_1 == trunc_2, t
        assert data_equivalence(info_1, info_2, exact=True), t
        if term_1 or trunc_1:
            env_1.reset(seed=SEED)
            env_2.reset(seed=SEED)


@pytest.mark.parametrize("env_id", IDS)
def test_pickle_env(env_id: str) -> None:
    env = gym.make(env_id)
    env.reset(seed=3)
    copy = pickle.loads(pickle.dumps(env))
    assert data_equivalence(env.reset(seed=1), copy.reset(seed=1))
    action = env.action_space.sample()
    assert data_equivalence(env.step(action), copy.step(action))


@pytest.mark.parametrize("env_id", IDS)
def test_spec_max_episode_steps_from_the_resolved_scenario(env_id: str) -> None:
    """Every make's spec carries the scenario's episode length, so wrappers that read it work."""
    env = gym.make(env_id, episode_duration=1.0, control_rate=1000.0)
    assert env.spec is not None and env.spec.max_episode_steps == 1000
    assert env.unwrapped.spec.max_episode_steps == 1000
    assert gym.make(env_id).spec.max_episode_steps == 500  # the default 0.25 s at 2 kHz
    assert gym.spec(env_id).max_episode_steps is None  # the registry keeps none: it depends on the keywords
    # TimeAwareObservation reads spec.max_episode_steps at construction
    timed = gym.wrappers.TimeAwareObservation(env)
    obs, _ = timed.reset(seed=0)
    assert obs.shape == (env.observation_space.shape[0] + 1,)
    # the env truncates itself at that step; no TimeLimit of Gymnasium's is added
    steps = 0
    truncated = False
    while not truncated:
        *_, truncated, _ = env.step(np.zeros(1, np.float32))
        steps += 1
    assert steps == 1000
    # an explicit max_episode_steps still wins, through Gymnasium's TimeLimit
    assert gym.make(env_id, max_episode_steps=7).spec.max_episode_steps == 7
    vec = gym.make_vec(env_id, 2, vectorization_mode="vector_entry_point", episode_duration=1.0, control_rate=1000.0)
    assert vec.spec is not None and vec.spec.max_episode_steps == 1000


@pytest.mark.parametrize("env_id", IDS)
def test_make_from_spec(env_id: str) -> None:
    """``gym.make(env.spec)`` makes the same env again (Gymnasium's ``test_make_with_spec``)."""
    env = gym.make(env_id, params={"frequency": 60.0}, episode_duration=0.1)
    again = gym.make(env.spec)
    assert again.unwrapped.scenario.key == env.unwrapped.scenario.key
    assert data_equivalence(env.reset(seed=2), again.reset(seed=2))


# ---------------------------------------------------------------------- vector envs
def _native(env_id: str, n: int, mode: AutoresetMode, **kw: Any) -> gym.vector.VectorEnv:
    return gym.make_vec(env_id, n, vectorization_mode="vector_entry_point", autoreset_mode=mode, **{**SHORT, **kw})


def _sync(env_id: str, n: int, mode: AutoresetMode, **kw: Any) -> SyncVectorEnv:
    return SyncVectorEnv([lambda: gym.make(env_id, **{**SHORT, **kw}) for _ in range(n)], autoreset_mode=mode)


def _present(info: dict[str, Any]) -> dict[str, Any]:
    """``info`` without the entries no copy has (all-False mask): where every copy was reset in
    a step, ``SyncVectorEnv`` has no step entries, the native env keeps them masked out."""
    out: dict[str, Any] = {}
    for key, value in info.items():
        if key.startswith("_"):
            continue
        mask = info.get("_" + key)
        if mask is not None and not np.any(mask):
            continue
        out[key] = _present(value) if isinstance(value, dict) else value
        if mask is not None:
            out["_" + key] = mask
    return out


def _assert_same_run(a: gym.vector.VectorEnv, b: gym.vector.VectorEnv, steps: int, seed: int = 0) -> int:
    obs_a, info_a = a.reset(seed=seed)
    obs_b, info_b = b.reset(seed=seed)
    assert np.array_equal(obs_a, obs_b)
    assert data_equivalence(info_a, info_b, exact=True)
    rng = np.random.default_rng(seed)
    ends = 0
    for t in range(steps):
        actions = rng.uniform(-1, 1, (a.num_envs, 1)).astype(np.float32)
        out_a = a.step(actions)
        out_b = b.step(actions)
        for x, y in zip(out_a[:4], out_b[:4], strict=True):
            assert np.array_equal(x, y), t
        info_a, info_b = _present(out_a[4]), _present(out_b[4])
        assert data_equivalence(info_a, info_b, exact=True), (t, info_a.keys(), info_b.keys())
        ends += int(np.sum(out_a[3]))
    return ends


@pytest.mark.parametrize("mode", [AutoresetMode.NEXT_STEP, AutoresetMode.SAME_STEP], ids=["next-step", "same-step"])
@pytest.mark.parametrize("env_id", IDS)
def test_vector_env_equal(env_id: str, mode: AutoresetMode) -> None:
    """The native vector env and ``SyncVectorEnv`` over the single env agree entry for entry:
    observations, rewards, flags, and every info (reset infos, autoreset infos, final_info)."""
    ends = _assert_same_run(_native(env_id, 3, mode), _sync(env_id, 3, mode), steps=25)
    assert ends >= 6  # two episode ends per copy were crossed


def test_final_obs_info_same_step() -> None:
    """Same-step autoreset: ``final_obs``, ``final_info`` (the last step's info, the finished
    episode's ledger) with their masks, and the reset info at the top level."""
    env = _native(IDS[1], 2, AutoresetMode.SAME_STEP)
    env.reset(seed=0)
    for _ in range(9):
        _, _, _, trunc, info = env.step(np.zeros((2, 1)))
        assert not trunc.any() and "final_info" not in info and "params" not in info
    obs, _, _, trunc, info = env.step(np.zeros((2, 1)))
    assert trunc.all()
    assert info["_final_info"].all() and info["_final_obs"].all()
    final = info["final_info"]
    assert (final["ledger"]["w_exc"] != 0.0).all() and final["_ledger"].all()
    assert np.allclose(final["time"], 0.005)
    assert not np.array_equal(info["final_obs"][0], obs[0])
    # the top level holds the reset info of the new episodes
    assert info["_params"].all() and (info["time"] == 0.0).all()
    # every copy was reset: the step entries are masked out (SyncVectorEnv has none)
    assert not info["_p_dis"].any() and (info["p_dis"] == 0.0).all()


def test_next_step_autoreset_info_is_the_reset_info() -> None:
    """Next-step autoreset: the step that starts a new episode carries that episode's reset info
    (no info of a step past the episode's end)."""
    env = _native(IDS[2], 2, AutoresetMode.NEXT_STEP)
    _, first = env.reset(seed=5)
    for _ in range(10):
        _, _, _, trunc, _ = env.step(np.zeros((2, 1)))
    assert trunc.all()
    _, reward, _, trunc, info = env.step(np.zeros((2, 1)))
    assert not trunc.any() and (reward == 0.0).all()
    assert info["_params"].all() and (info["time"] == 0.0).all()
    assert not info["_ledger"].any() and (info["ledger"]["w_exc"] == 0.0).all()
    # the Random id draws new parameters per episode: the reset info shows them
    assert info["params"][0] != first["params"][0]
    assert info["params"][0] == env.unwrapped.params[0]
    # copies out of phase: one restarts while the other steps
    env.reset(seed=5)
    for _ in range(3):
        env.step(np.zeros((2, 1)))
    env.reset(options={"reset_mask": np.array([False, True])})
    for _ in range(7):
        _, _, _, trunc, _ = env.step(np.zeros((2, 1)))
    assert trunc.tolist() == [True, False]
    _, reward, _, trunc, info = env.step(np.zeros((2, 1)))
    assert reward[0] == 0.0 and reward[1] != 0.0
    assert info["_params"].tolist() == [True, False] and info["_ledger"].tolist() == [False, True]
    assert info["ledger"]["w_exc"][0] == 0.0 and info["ledger"]["w_exc"][1] != 0.0
    assert info["time"][0] == 0.0 and info["time"][1] == pytest.approx(0.004)


def test_reset_info_is_the_single_envs() -> None:
    env = _native(IDS[2], 3, AutoresetMode.NEXT_STEP)
    _, info = env.reset(seed=1)
    single = [gym.make(IDS[2], **SHORT).reset(seed=1 + i)[1] for i in range(3)]
    assert [info["params"][i] for i in range(3)] == [s["params"] for s in single]
    assert info["_params"].all() and (info["time"] == 0.0).all()


def test_random_seeding_basics() -> None:
    """``np_random_seed`` is the seed given (Gymnasium's CartPole vector env), kept by ``reset()``."""
    env = _native(IDS[0], 4, AutoresetMode.NEXT_STEP)
    env.reset(seed=42)
    assert env.np_random_seed == 42
    env.reset(seed=None)
    assert env.np_random_seed == 42
    env.reset(seed=[5, 6, 7, 8])
    assert env.np_random_seed == (5, 6, 7, 8)
    assert _sync(IDS[0], 2, AutoresetMode.NEXT_STEP).reset(seed=42) is not None


def test_partial_reset() -> None:
    env = _native(IDS[1], 3, AutoresetMode.NEXT_STEP, episode_duration=0.25)
    initial_obs, _ = env.reset(seed=[0, 1, 2])
    for _ in range(3):
        step_obs, *_ = env.step(np.full((3, 1), 0.5))
    obs, info = env.reset(seed=[0, 1, 0], options={"reset_mask": np.array([True, True, False])})
    assert np.array_equal(obs[:2], initial_obs[:2])
    assert np.array_equal(obs[2], step_obs[2])
    assert info["_params"].tolist() == [True, True, False]
    with pytest.raises(ValueError, match="reset_mask"):
        env.reset(options={"reset_mask": np.array([True])})


def test_disabled_autoreset_is_refused_with_the_modes() -> None:
    with pytest.raises(ValueError, match="NEXT_STEP or SAME_STEP"):
        _native(IDS[0], 2, AutoresetMode.DISABLED)


# ---------------------------------------------------------------------- vector wrappers
WRAPPERS: dict[str, Callable[[gym.vector.VectorEnv], gym.vector.VectorEnv]] = {
    "RecordEpisodeStatistics": vw.RecordEpisodeStatistics,
    "NormalizeObservation": vw.NormalizeObservation,
    "NormalizeReward": vw.NormalizeReward,
    "ClipReward": lambda e: vw.ClipReward(e, -1.0, 1.0),
    "DictInfoToList": vw.DictInfoToList,
    "ClipAction": vw.ClipAction,
    "RescaleAction": lambda e: vw.RescaleAction(e, np.float32(0.0), np.float32(1.0)),
    "TransformObservation": lambda e: vw.TransformObservation(e, lambda o: 2.0 * o),
}


def _without_wall_clock(out: tuple[Any, ...]) -> tuple[Any, ...]:
    """``out`` without RecordEpisodeStatistics' ``episode["t"]`` (wall-clock seconds)."""
    info = out[-1]
    if "episode" in info:
        info["episode"].pop("t", None)
    return out


def _assert_same_wrapped_run(a: gym.vector.VectorEnv, b: gym.vector.VectorEnv, steps: int) -> None:
    out_a, out_b = a.reset(seed=0), b.reset(seed=0)
    assert data_equivalence(out_a, out_b, exact=True)
    rng = np.random.default_rng(1)
    for t in range(steps):
        actions = rng.uniform(-1.5, 1.5, (a.num_envs, 1)).astype(np.float32)
        step_a, step_b = _without_wall_clock(a.step(actions)), _without_wall_clock(b.step(actions))
        if isinstance(step_a[-1], dict):
            step_a, step_b = (*step_a[:-1], _present(step_a[-1])), (*step_b[:-1], _present(step_b[-1]))
        assert data_equivalence(step_a, step_b, exact=True), t


@pytest.mark.parametrize("name", list(WRAPPERS))
def test_vector_wrapper_over_native_equals_over_sync(name: str) -> None:
    wrap = WRAPPERS[name]
    native = wrap(_native(IDS[2], 2, AutoresetMode.NEXT_STEP))
    sync = wrap(_sync(IDS[2], 2, AutoresetMode.NEXT_STEP))
    _assert_same_wrapped_run(native, sync, steps=22)


# ---------------------------------------------------------------------- single-env wrappers
SINGLE_WRAPPERS: dict[str, Callable[[gym.Env], gym.Env]] = {
    "TimeAwareObservation": gym.wrappers.TimeAwareObservation,
    "FrameStackObservation": lambda e: gym.wrappers.FrameStackObservation(e, 3),
    "NormalizeObservation": gym.wrappers.NormalizeObservation,
    "NormalizeReward": gym.wrappers.NormalizeReward,
    "RecordEpisodeStatistics": gym.wrappers.RecordEpisodeStatistics,
    "ClipAction": gym.wrappers.ClipAction,
    "RescaleAction": lambda e: gym.wrappers.RescaleAction(e, np.float32(0.0), np.float32(1.0)),
    "FlattenObservation": gym.wrappers.FlattenObservation,
}


#: running statistics: a seeded reset cannot repeat its observation, so check_env's determinism
#: check does not apply (Gymnasium's own tests do not run check_env over them either)
STATEFUL_WRAPPERS = ("NormalizeObservation", "NormalizeReward")


@pytest.mark.parametrize("name", list(SINGLE_WRAPPERS))
@pytest.mark.parametrize("env_id", IDS)
def test_single_env_wrappers_pass_the_env_checker(env_id: str, name: str) -> None:
    """Gymnasium's ``tests/wrappers``: each wrapper over the env passes ``check_env`` and runs
    across an episode end (the wrappers that read ``spec.max_episode_steps`` included)."""
    env = SINGLE_WRAPPERS[name](gym.make(env_id, **SHORT))
    if name not in STATEFUL_WRAPPERS:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            check_env(env, skip_render_check=True)
        assert not [str(w.message) for w in caught if not CHECK_ENV_IGNORE.search(str(w.message))]
    env.reset(seed=0)
    ends = 0
    for _ in range(25):
        *_, truncated, info = env.step(env.action_space.sample())
        if truncated:
            ends += 1
            env.reset()
    assert ends == 2
