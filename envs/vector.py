"""A native Gymnasium vector env: every copy stepped by one parallel call of the batched kernel."""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
from gymnasium import spaces
from gymnasium.envs.registration import EnvSpec
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from .core.params import DamperParams
from .info_schema import INFO_NAMES, LEDGER_NAMES
from .scenario import Scenario, scenario_from_env_kwargs
from .spaces import OBS_BOUND
from .step_core import StepCore


class FrictionDamperVectorEnv(VectorEnv):
    """``num_envs`` copies of :class:`~frictiongym.envs.friction_damper.FrictionDamperEnv` in one process.

    All copies advance in one call of the parallel (``prange``) kernel (of its one-thread twin
    below ``PARALLEL_MIN_ROWS`` copies, see :mod:`.step_kernel`). Copy ``i`` owns its own
    generator, seeded with ``seed + i`` by ``reset(seed=seed)`` (or ``seed[i]`` for a list),
    exactly as ``FrictionDamperEnv.reset(seed=seed + i)`` would be, so copy ``i`` reproduces the
    single env step for step (observation noise included: each copy draws it from its own
    generator). Truncation is counted here: after the scenario's ``episode_duration``
    (or an optional shorter ``max_episode_steps``). ``autoreset_mode``: ``NEXT_STEP`` (Gymnasium's default: the step after
    a truncation returns the reset observation with zero reward) or ``SAME_STEP`` (the reset
    observation comes in the same step, the last one in ``info["final_obs"]``; used by the
    stable-baselines3 adapter). ``info`` holds the single env's entries (the schema of
    :mod:`.info_schema`) as arrays of one value per copy, ``info["ledger"]`` a dict of per-copy
    arrays (J), each with Gymnasium's ``"_name"`` mask; ``ledger()`` returns the same ledgers.
    Keyword arguments are the single env's.

    The infos follow :class:`gymnasium.vector.SyncVectorEnv` over the single env entry for entry
    (``tests/test_peer_gymnasium.py`` compares them with ``data_equivalence``):

    * ``reset()`` gives the single env's reset info per copy reset (``params``, the episode's
      :class:`~frictiongym.envs.core.params.DamperParams`, and ``time`` 0.0), with masks.
    * ``NEXT_STEP``: a copy that starts its new episode in this step carries its reset info
      (``params``, ``time`` 0.0); its step entries are masked out (``_p_dis`` False, value 0).
    * ``SAME_STEP``: a copy whose episode ended carries its reset info at the top level, and the
      last step's info (the ledger of the finished episode included) in ``info["final_info"]``,
      masked by ``info["_final_info"]``.

    One difference, kept on purpose: where every copy was reset in a step, ``SyncVectorEnv`` has
    no step entries at all, this env keeps them with all-False masks (so ``info["p_dis"]`` never
    raises a KeyError; Gymnasium's consumers read the masks).

    ``np_random_seed`` is the int passed to ``reset(seed=...)`` (as Gymnasium's CartPole vector
    env; copy ``i`` is seeded with ``seed + i``), or the tuple of per-copy seeds after a
    ``reset(seed=[...])`` (as ``SyncVectorEnv``).
    """

    metadata = {"autoreset_mode": AutoresetMode.NEXT_STEP, "render_modes": []}
    _spec: EnvSpec | None = None

    def __init__(
        self,
        num_envs: int = 1,
        max_episode_steps: int | None = None,
        autoreset_mode: AutoresetMode | str = AutoresetMode.NEXT_STEP,
        render_mode: str | None = None,
        **kwargs: Any,
    ) -> None:
        if not isinstance(num_envs, (int, np.integer)) or num_envs < 1:
            raise ValueError(f"num_envs must be an integer >= 1, got {num_envs!r}")
        if max_episode_steps is not None and (
            not isinstance(max_episode_steps, (int, np.integer)) or max_episode_steps < 1
        ):
            raise ValueError(f"max_episode_steps must be an integer >= 1 or None, got {max_episode_steps!r}")
        if render_mode is not None:
            raise ValueError("the vector env does not render; render a single FrictionDamperEnv instead")
        mode = AutoresetMode(autoreset_mode)
        if mode == AutoresetMode.DISABLED:
            raise ValueError("autoreset_mode must be NEXT_STEP or SAME_STEP")
        self.metadata = {**self.metadata, "autoreset_mode": mode}
        self.autoreset_mode = mode
        self.scenario: Scenario = scenario_from_env_kwargs(kwargs)
        self.num_envs = int(num_envs)
        self.render_mode = None
        limits = [v for v in (max_episode_steps, self.scenario.episode_steps) if v is not None]
        self.max_episode_steps = min(limits)

        n_obs = self.scenario.obs_size
        self.single_observation_space = spaces.Box(-OBS_BOUND, OBS_BOUND, (n_obs,), np.float32)
        self.single_action_space = spaces.Box(-1.0, 1.0, (1,), np.float32)
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)

        n = self.num_envs
        self._core = StepCore(self.scenario, n)
        self.params: list[DamperParams] = self._core.params
        self._steps = np.zeros(n, np.int64)
        self._needs_reset = np.zeros(n, bool)
        self._rngs: list[np.random.Generator] = [seeding.np_random()[0] for _ in range(n)]
        self._all = np.ones(n, bool)
        self._started = False
        self._last_obs = self._core.obs.copy()
        # the last step's info and ledger rows as the kernel left them, before any same-step
        # reset overwrote them (read by info_dicts(): the SB3 adapter's terminal-step info)
        self._step_info = self._core.info.copy()
        self._step_ledger = self._core.ledger.copy()

    # ------------------------------------------------------------------ spec
    @property
    def spec(self) -> EnvSpec | None:
        """The spec ``gym.make_vec`` gave this env, with ``max_episode_steps`` set to the episode
        length of the resolved scenario (``episode_duration * control_rate``, or the shorter
        ``max_episode_steps`` given) where the registered spec has none."""
        return self._spec

    @spec.setter
    def spec(self, value: EnvSpec | None) -> None:
        if value is not None and value.max_episode_steps is None:
            value = dataclasses.replace(value, max_episode_steps=int(self.max_episode_steps))
        self._spec = value

    # ------------------------------------------------------------------ seeding / reset
    def _reset_copy(self, i: int, options: Mapping[str, Any] | None) -> None:
        self._core.start_episode(i, self._rngs[i], options)
        self._steps[i] = 0
        self._needs_reset[i] = False

    def reset(
        self, *, seed: int | Sequence[int | None] | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        """Reset all copies (or those in ``options["reset_mask"]``). ``seed`` may be an int
        (copy i gets ``seed + i``) or one seed (or None) per copy."""
        seeds = self._seed_list(seed)
        opts = dict(options or {})
        mask = np.asarray(opts.pop("reset_mask", self._all), dtype=bool)
        if mask.shape != (self.num_envs,):
            raise ValueError(f"options['reset_mask'] must have shape ({self.num_envs},), got {mask.shape}")
        for i in np.flatnonzero(mask):
            if seeds[i] is not None:
                self._rngs[i] = seeding.np_random(seeds[i])[0]
            self._reset_copy(int(i), opts)
        if isinstance(seed, (int, np.integer)):
            self._np_random, self._np_random_seed = seeding.np_random(int(seed))
        elif seed is not None and all(sd is not None for sd in seeds):
            self._np_random_seed = tuple(int(sd) for sd in seeds if sd is not None)  # type: ignore[assignment]
        self._started = True
        # only the copies reset now draw their reset observation's noise (as the single env)
        obs = self._observe(np.flatnonzero(mask))
        obs[~mask] = self._last_obs[~mask]
        self._last_obs = obs
        self._step_info = self._core.info.copy()
        self._step_ledger = self._core.ledger.copy()
        return obs.copy(), self._reset_info(mask)

    def _reset_info(self, rows: np.ndarray) -> dict[str, Any]:
        """The single env's reset info (``params``, ``time`` 0.0) of the copies in the boolean
        mask ``rows``, batched as ``SyncVectorEnv`` batches it (object array and masks)."""
        params = np.full(self.num_envs, None, dtype=object)
        for i in np.flatnonzero(rows):
            params[i] = self.params[i]
        return {"params": params, "_params": rows.copy(), "time": np.zeros(self.num_envs), "_time": rows.copy()}

    def _mask_out(self, info: dict[str, Any], rows: np.ndarray) -> None:
        """Mask the step entries of the copies in ``rows`` out of ``info`` (value 0, mask False)
        and give those copies their reset info instead, as ``SyncVectorEnv`` does for a copy reset
        in this step (its info is the reset info alone)."""
        keep = ~rows
        for key in INFO_NAMES:
            info[key][rows] = 0
            info["_" + key] = keep.copy()
        for key in LEDGER_NAMES:
            info["ledger"][key][rows] = 0.0
            info["ledger"]["_" + key] = keep.copy()
        info["_ledger"] = keep.copy()
        reset = self._reset_info(rows)
        info["params"], info["_params"] = reset["params"], reset["_params"]
        info["time"][rows] = 0.0
        info["_time"] = np.ones(self.num_envs, bool)

    def _seed_list(self, seed: Any) -> list[int | None]:
        if seed is None:
            return [None] * self.num_envs
        if isinstance(seed, (int, np.integer)) and not isinstance(seed, bool):
            if seed < 0:
                raise ValueError(f"seed must be a non-negative integer, got {seed!r}")
            return [int(seed) + i for i in range(self.num_envs)]
        if isinstance(seed, (str, bytes, bool)) or not hasattr(seed, "__len__"):
            raise TypeError(f"seed must be an int, None or a sequence of {self.num_envs} of them, got {seed!r}")
        seeds = list(seed)
        if len(seeds) != self.num_envs:
            raise ValueError(f"seed must be an int or a sequence of {self.num_envs} seeds, got {len(seeds)}")
        for sd in seeds:
            if sd is not None and (isinstance(sd, bool) or not isinstance(sd, (int, np.integer)) or sd < 0):
                raise TypeError(f"every seed must be a non-negative int or None, got {sd!r}")
        return [None if sd is None else int(sd) for sd in seeds]

    # ------------------------------------------------------------------ step
    def step(self, actions: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        if not self._started:
            raise RuntimeError("call reset() before step()")
        a = check_actions(actions, self.num_envs)
        restarting = self._needs_reset.copy() if self.autoreset_mode == AutoresetMode.NEXT_STEP else None
        rewards = self._core.step(a, self._steps)
        self._steps += 1
        terminated = np.zeros(self.num_envs, bool)
        truncated = self._steps >= self.max_episode_steps
        self._step_info = self._core.info.copy()
        self._step_ledger = self._core.ledger.copy()
        info: dict[str, Any] = self._core.info_columns()
        for key in INFO_NAMES:
            info["_" + key] = self._all.copy()
        for key in LEDGER_NAMES:
            info["ledger"]["_" + key] = self._all.copy()
        info["_ledger"] = self._all.copy()

        if restarting is not None:
            # NEXT_STEP: copies that ended last step start their new episode now (the kernel
            # stepped them too, one step past the end: that step's reward and info are dropped)
            if restarting.any():
                for i in np.flatnonzero(restarting):
                    self._reset_copy(int(i), None)
                rewards[restarting] = 0.0
                truncated = truncated & ~restarting
                self._mask_out(info, restarting)
            self._needs_reset = truncated | terminated
            self._last_obs = self._observe()
            return self._last_obs.copy(), rewards, terminated, truncated, info

        done = truncated | terminated
        if done.any():
            idx = np.flatnonzero(done)
            obs = self._observe()
            final_obs = np.full(self.num_envs, None, dtype=object)
            final_info = _masked_copy(info, done)
            for i in idx:
                final_obs[i] = obs[i].copy()
                self._reset_copy(int(i), None)
            self._mask_out(info, done)
            info["final_obs"], info["_final_obs"] = final_obs, done.copy()
            info["final_info"], info["_final_info"] = final_info, done.copy()
            # the reset copies' new observations (with their noise drawn after the reset)
            obs[idx] = self._observe(idx)[idx]
        else:
            obs = self._observe()
        self._last_obs = obs
        return obs.copy(), rewards, terminated, truncated, info

    # ------------------------------------------------------------------ helpers
    def _observe(self, rows: Any = None) -> np.ndarray:
        """The observations, with sensor noise drawn from each copy's own generator (in the
        single env's order, so copy i reproduces ``FrictionDamperEnv`` seeded alike);
        ``rows`` limits the draws to those copies (the others are left noise-free)."""
        return self._core.observations(self._rngs, rows)

    def info_dicts(self) -> list[dict[str, Any]]:
        """The last step's info as one dict of scalars per copy (the stable-baselines3 convention):
        for a copy reset in that step (``SAME_STEP``), the info of its episode's last step, ledger
        included, as the single env returned it."""
        return self._core.info_dicts(self._step_info, self._step_ledger)

    def reset_info_dicts(self) -> list[dict[str, Any]]:
        """Each copy's reset info as the single env returns it (``params``, ``time`` 0.0)."""
        return [{"params": self.params[i], "time": 0.0} for i in range(self.num_envs)]

    def ledger(self) -> dict[str, np.ndarray]:
        """Per-copy cumulative ledgers since each copy's reset (J)."""
        return self._core.ledger_columns()

    @property
    def param_rows(self) -> np.ndarray:
        """A copy of the kernel parameter rows of the copies' current episodes, shape
        (num_envs, N_PARAMS) (layout in :mod:`frictiongym.envs.core.layout`)."""
        return self._core.p.copy()

    @property
    def states(self) -> np.ndarray:
        """A copy of the simulator states, shape (num_envs, N_STATE)."""
        return self._core.s.copy()


def check_actions(actions: Any, num_envs: int) -> np.ndarray:
    """The actions of ``num_envs`` copies as a contiguous float64 vector; ``actions`` must have
    shape ``(num_envs, 1)`` or ``(num_envs,)`` and a real dtype (a complex action is refused, not
    taken as its real part; ``(2, 2)`` for 4 copies is refused, not reshaped)."""
    if np.iscomplexobj(actions):
        raise ValueError("actions must be real numbers, got complex values")
    try:
        a = np.asarray(actions, dtype=np.float64)
    except (TypeError, ValueError):
        raise ValueError(f"actions must be numbers of shape ({num_envs}, 1), got {str(actions)[:200]}") from None
    if a.shape not in ((num_envs, 1), (num_envs,)):
        raise ValueError(f"actions must have shape ({num_envs}, 1) or ({num_envs},), got {a.shape}")
    return np.ascontiguousarray(a.reshape(num_envs))


def _masked_copy(info: Mapping[str, Any], rows: np.ndarray) -> dict[str, Any]:
    """A copy of the batched step ``info`` holding only the copies in ``rows`` (the others 0 and
    masked out): ``SyncVectorEnv``'s ``final_info``."""
    out: dict[str, Any] = {}
    for key, value in info.items():
        if key.startswith("_"):
            continue
        if isinstance(value, Mapping):
            out[key] = _masked_copy(value, rows)
        else:
            arr = np.array(value, copy=True)
            arr[~rows] = 0
            out[key] = arr
        out["_" + key] = rows.copy()
    return out
