"""What an SB3 model file does not hold but an exact resume needs.

``model.save`` keeps the network, the optimizer, the step counter and the schedules' progress;
``VecNormalize.save`` keeps the running statistics. Not saved by either: the simulator state
of every training copy (mid-episode) and their generators, the observation the next rollout
starts from, VecNormalize's discounted-return accumulator, VecMonitor's running episode sums,
and the global NumPy / torch generators (PPO's minibatch shuffling draws from NumPy's global
generator, action sampling from torch's). Captured at the start of a rollout (after the
previous update), they let a resumed run continue bit for bit like an uninterrupted one.
"""

from __future__ import annotations

import pickle
from pathlib import Path
from typing import Any

import numpy as np
import torch
from stable_baselines3.common.base_class import BaseAlgorithm
from stable_baselines3.common.vec_env import VecFrameStack, VecMonitor, VecNormalize

from ..envs.sb3_vec_env import FrictionDamperSB3VecEnv
from .run_dir import atomic_write

#: Format version of the pickled state (bump on incompatible changes).
FORMAT = 1


def _unwrap(model: BaseAlgorithm) -> tuple[VecNormalize | None, VecMonitor | None, FrictionDamperSB3VecEnv]:
    norm, mon, _, base = _unwrap_all(model)
    return norm, mon, base


def _unwrap_all(
    model: BaseAlgorithm,
) -> tuple[VecNormalize | None, VecMonitor | None, VecFrameStack | None, FrictionDamperSB3VecEnv]:
    env: Any = model.get_env()
    norm = mon = stack = None
    while not isinstance(env, FrictionDamperSB3VecEnv):
        if isinstance(env, VecFrameStack):
            stack = env
        elif isinstance(env, VecNormalize):
            norm = env
        elif isinstance(env, VecMonitor):
            mon = env
        if not hasattr(env, "venv"):
            raise TypeError(f"the model's env must wrap a FrictionDamperSB3VecEnv, found {type(env).__name__}")
        env = env.venv
    return norm, mon, stack, env


def capture(model: BaseAlgorithm) -> dict[str, Any]:
    """The resume state of ``model`` and its env stack, at a rollout boundary."""
    norm, mon, stack, base = _unwrap_all(model)
    space_rng = getattr(model.action_space, "_np_random", None)
    return {
        "format": FORMAT,
        "num_timesteps": int(model.num_timesteps),
        "vector_env": base.venv,
        "last_obs": model._last_obs,
        "last_episode_starts": model._last_episode_starts,
        "last_original_obs": getattr(model, "_last_original_obs", None),
        "episode_num": model._episode_num,
        "ep_info_buffer": list(model.ep_info_buffer or []),
        "vecnormalize_returns": None if norm is None else norm.returns.copy(),
        "monitor": None if mon is None else (mon.episode_returns.copy(), mon.episode_lengths.copy(), mon.episode_count),
        "stacked_obs": None if stack is None else stack.stacked_obs.stacked_obs.copy(),
        # RecurrentPPO's LSTM states at the rollout boundary (torch tensors)
        "lstm_states": getattr(model, "_last_lstm_states", None),
        "numpy_rng": np.random.get_state(),  # noqa: NPY002  (SB3 shuffles minibatches with the legacy global generator)
        "torch_rng": torch.get_rng_state(),
        "action_space_rng": None if space_rng is None else space_rng.bit_generator.state,
    }


def save(model: BaseAlgorithm, path: str | Path) -> None:
    state = capture(model)
    atomic_write(path, lambda p: p.write_bytes(pickle.dumps(state)))


def load(path: str | Path) -> dict[str, Any]:
    """Read a state written by :func:`save` (only from run folders you trust: it is a pickle)."""
    state = pickle.loads(Path(path).read_bytes())
    if not isinstance(state, dict) or state.get("format") != FORMAT:
        raise ValueError(f"{str(path)!r} is not a frictiongym resume state of format {FORMAT}")
    return state


def restore(model: BaseAlgorithm, state: dict[str, Any]) -> None:
    """Put a captured state back into a freshly loaded ``model`` (same env stack layout)."""
    if int(state["num_timesteps"]) != int(model.num_timesteps):
        raise ValueError(
            f"resume state is for step {state['num_timesteps']}, the model is at step {model.num_timesteps}"
        )
    norm, mon, stack, base = _unwrap_all(model)
    saved_env = state["vector_env"]
    if saved_env.num_envs != base.num_envs:
        raise ValueError(f"resume state has {saved_env.num_envs} env copies, the run has {base.num_envs}")
    base.venv = saved_env
    base._ever_reset = True
    base._reset_seeds()  # seeds queued by SB3's load() would otherwise apply at a later reset
    model._last_obs = state["last_obs"]
    model._last_episode_starts = state["last_episode_starts"]
    if state["last_original_obs"] is not None:
        model._last_original_obs = state["last_original_obs"]
    model._episode_num = state["episode_num"]
    if model.ep_info_buffer is not None:
        model.ep_info_buffer.clear()
        model.ep_info_buffer.extend(state["ep_info_buffer"])
    if norm is not None and state["vecnormalize_returns"] is not None:
        norm.returns = state["vecnormalize_returns"].copy()
    if mon is not None and state["monitor"] is not None:
        returns, lengths, count = state["monitor"]
        mon.episode_returns, mon.episode_lengths, mon.episode_count = returns.copy(), lengths.copy(), count
    if stack is not None and state.get("stacked_obs") is not None:
        stack.stacked_obs.stacked_obs = state["stacked_obs"].copy()
    if state.get("lstm_states") is not None:
        model._last_lstm_states = state["lstm_states"]  # type: ignore[attr-defined]
    np.random.set_state(state["numpy_rng"])  # noqa: NPY002  (see capture)
    torch.set_rng_state(state["torch_rng"])
    if state["action_space_rng"] is not None:
        model.action_space.np_random.bit_generator.state = state["action_space_rng"]
