"""Observation stacking as stable-baselines3's ``VecFrameStack`` does it, for evaluation.

A policy trained with ``frame_stack: n`` (rl-baselines3-zoo key) saw, at every step, the last
``n`` (normalized) observations side by side, oldest first, with zeros in place of the frames
before its episode started. :func:`stack_observations` rebuilds exactly that input from the
per-step observations and the episode-start flags that
:func:`frictiongym.envs.rollout.run_episodes` passes to ``predict``, so a stacked policy is
evaluated on what it was trained on.
"""

from __future__ import annotations

import numpy as np


def stack_observations(
    obs: np.ndarray, stack: np.ndarray | None, episode_start: np.ndarray | None, n_stack: int
) -> np.ndarray:
    """The next stacked observations, shape ``(batch, n_stack * obs_dim)``.

    Args:
        obs: this step's (normalized) observations, shape ``(batch, obs_dim)``.
        stack: the previous stacked observations (None at the first call: every row starts).
        episode_start: True for rows whose episode starts with ``obs`` (their older frames are zeros).
        n_stack: number of frames, >= 1.
    """
    batch, dim = obs.shape
    if stack is None or stack.shape != (batch, n_stack * dim):
        new = np.zeros((batch, n_stack * dim), np.float32)
    else:
        new = np.roll(stack, -dim, axis=1)
        if episode_start is not None:
            new[np.asarray(episode_start, dtype=bool).reshape(batch)] = 0.0
    new[:, -dim:] = obs
    return new


__all__ = ["stack_observations"]
