"""A stable-baselines3 ``VecEnv`` over the native batched vector env (no subprocesses).

stable-baselines3 does not take Gymnasium's ``VectorEnv``; this adapter gives it its own
interface: same-step autoreset with ``infos[i]["terminal_observation"]`` and
``infos[i]["TimeLimit.truncated"]``, a list of per-copy info dicts (every entry of the one
schema of :mod:`.info_schema`, the ``ledger`` included), ``seed()`` applied at the
next ``reset()``. stable-baselines3 is imported here only: the core install does not need it.

It behaves as ``DummyVecEnv([lambda: gym.make(id, ...)] * n)`` (``tests/test_peer_sb3.py``
compares them): the info of the step an episode ends is that step's (its energy ledger the
finished episode's), ``reset_infos[i]`` the single env's reset info (``params``, ``time``),
indices may be negative. One contract is refused by design: ``set_attr``. The copies share one
batched simulator built from one frozen Scenario, so no attribute can change for one copy (or
for all) without rebuilding it: make a new adapter from ``scenario.replace(...)`` instead, or
give per-episode parameters with ``set_options([{"params": {...}}, ...])`` (one dict per copy)
before ``reset()``.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from gymnasium.vector import AutoresetMode
from stable_baselines3.common.vec_env.base_vec_env import VecEnv, VecEnvIndices, VecEnvObs, VecEnvStepReturn

from .scenario import Scenario
from .vector import FrictionDamperVectorEnv


class FrictionDamperSB3VecEnv(VecEnv):
    """``VecEnv`` of ``num_envs`` copies of one :class:`~frictiongym.envs.scenario.Scenario`.

    Give ``scenario=`` (a Scenario), or ``env_id`` and/or the single env's keyword arguments
    (``Scenario.from_env_id(env_id, **kwargs)``). Episodes last the scenario's
    ``episode_duration`` (or an optional shorter ``max_episode_steps``).
    """

    def __init__(
        self, num_envs: int, env_id: str | None = None, max_episode_steps: int | None = None, **kwargs: Any
    ) -> None:
        if env_id is not None:
            if "scenario" in kwargs:
                raise ValueError("pass either env_id (with keyword arguments) or scenario=, not both")
            kwargs = {"scenario": Scenario.from_env_id(env_id, **kwargs)}
        self.venv = FrictionDamperVectorEnv(
            num_envs=num_envs, max_episode_steps=max_episode_steps, autoreset_mode=AutoresetMode.SAME_STEP, **kwargs
        )
        self.scenario: Scenario = self.venv.scenario
        super().__init__(num_envs, self.venv.single_observation_space, self.venv.single_action_space)
        self._actions: np.ndarray | None = None
        self._ever_reset = False

    # ------------------------------------------------------------------ VecEnv API
    def reset(self) -> VecEnvObs:
        seeds = list(self._seeds)
        seed_arg: Sequence[int | None] | None = seeds if any(s is not None for s in seeds) else None
        # per-copy options (set_options(options, indices)): copies with equal options reset
        # together, each copy exactly once and with its own seed
        groups: dict[str, list[int]] = {}
        for i, opt in enumerate(self._options):
            groups.setdefault(repr(sorted((opt or {}).items())), []).append(i)
        obs = None
        for rows in groups.values():
            opt = dict(self._options[rows[0]] or {})
            if len(groups) > 1:
                mask = np.zeros(self.num_envs, bool)
                mask[rows] = True
                opt["reset_mask"] = mask
            obs, _ = self.venv.reset(seed=seed_arg, options=opt or None)
        self._reset_seeds()
        self._reset_options()
        self._ever_reset = True
        self.reset_infos = self.venv.reset_info_dicts()
        assert obs is not None  # num_envs >= 1: at least one group was reset
        return obs

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = np.asarray(actions)

    def step_wait(self) -> VecEnvStepReturn:
        if self._actions is None:
            raise RuntimeError("step_async() must come before step_wait()")
        obs, rewards, terminated, truncated, info = self.venv.step(self._actions.reshape(self.num_envs, -1))
        self._actions = None
        dones = terminated | truncated
        # every entry of the one info schema (envs/info_schema.py), as scalars per copy: those of
        # the step just taken (for a copy that ended, its last step's, read before the reset)
        infos = self.venv.info_dicts()
        time_limit = (truncated & ~terminated).tolist()
        for i in range(self.num_envs):
            infos[i]["TimeLimit.truncated"] = time_limit[i]
        if dones.any():
            final = info["final_obs"]
            resets = self.venv.reset_info_dicts()
            for j in np.flatnonzero(dones):
                infos[j]["terminal_observation"] = final[j]
                self.reset_infos[j] = resets[j]
        return obs, rewards.astype(np.float32), dones, infos

    def close(self) -> None:
        self.venv.close()

    def _checked_indices(self, indices: VecEnvIndices) -> list[int]:
        """The copies named by ``indices`` (None: all; an int or a sequence of ints; negative ints
        count from the end, as list indices and ``DummyVecEnv`` do)."""
        idx = [int(i) for i in self._get_indices(indices)]
        bad = [i for i in idx if not -self.num_envs <= i < self.num_envs]
        if bad:
            raise IndexError(f"indices must lie in [-{self.num_envs}, {self.num_envs}), got {bad}")
        return [i % self.num_envs for i in idx]

    def get_attr(self, attr_name: str, indices: VecEnvIndices = None) -> list[Any]:
        idx = self._checked_indices(indices)
        if attr_name == "params":
            return [self.venv.params[i] for i in idx]
        if attr_name == "render_mode":
            return [None for _ in idx]
        value = getattr(self.venv, attr_name)
        return [value for _ in idx]

    def set_attr(self, attr_name: str, value: Any, indices: VecEnvIndices = None) -> None:
        """Refused by design (see the module docstring): the copies share one batched simulator
        of one frozen Scenario. The error says what to do instead."""
        self._checked_indices(indices)
        raise AttributeError(
            f"{type(self).__name__}.set_attr({attr_name!r}) is not supported: the copies share one batched "
            "simulator of one frozen Scenario, so no attribute can be set per copy. Make a new adapter from "
            "scenario.replace(...) instead, or set per-episode parameters with "
            "set_options([{'params': {...}}, ...]) (one dict per copy) before reset()"
        )

    def env_method(
        self, method_name: str, *method_args: Any, indices: VecEnvIndices = None, **method_kwargs: Any
    ) -> list[Any]:
        """Methods of the shared vector env. ``reset`` acts on the copies named (its ``options``
        given as a keyword); others are called once and their result repeated per index."""
        idx = self._checked_indices(indices)
        if method_name == "reset":
            mask = np.zeros(self.num_envs, bool)
            mask[idx] = True
            opts = dict(method_kwargs.get("options") or {})
            obs, _ = self.venv.reset(seed=method_kwargs.get("seed"), options={**opts, "reset_mask": mask})
            resets = self.venv.reset_info_dicts()
            return [(obs[i], resets[i]) for i in idx]
        result = getattr(self.venv, method_name)(*method_args, **method_kwargs)
        return [result for _ in idx]

    def env_is_wrapped(self, wrapper_class: type, indices: VecEnvIndices = None) -> list[bool]:
        return [False for _ in self._checked_indices(indices)]

    def get_images(self) -> Sequence[np.ndarray | None]:
        return [None for _ in range(self.num_envs)]
