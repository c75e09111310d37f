"""The step core shared by the single env, the vector env and (through it) the SB3 adapter.

:class:`StepCore` owns the simulator buffers of ``n`` copies of one
:class:`~frictiongym.envs.scenario.Scenario` (parameter, state, output, ledger, observation
and info rows) and everything a control step does outside the kernel: starting an episode in
a row, checking the actions, calling the jitted step (:mod:`.step_kernel`, which maps the
actions, advances, books the ledger, writes the info row and the observation), the rewards,
the observation noise and the info in the one schema of :mod:`.info_schema`. The single env
is a one-row view of it, the vector env an ``n``-row one, so they cannot drift apart.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from .core.layout import N_OUT, N_PARAMS, N_STATE
from .core.params import DamperParams
from .excitation import start_force, step_forces
from .info_schema import (
    I_P_FRIC,
    INFO_FIELDS,
    LEDGER_NAMES,
    N_INFO,
    N_LEDGER,
    ledger_row_dict,
    step_info_dict,
)
from .scenario import Scenario
from .spaces import OBS_BOUND, obs_scales
from .step_kernel import (
    PARALLEL_MIN_ROWS,
    ROW_DIVISOR,
    ROW_INFO,
    ROW_LEDGER,
    ROW_OUT,
    ROW_P,
    ROW_S,
    ROW_SCALE,
    env_step_batch,
    env_step_one,
    env_step_one_forced,
    env_step_rows,
    fill_obs,
    new_ledger,
    row_buffer_size,
)

_isfinite = math.isfinite


class StepCore:
    """Buffers and per-step logic of ``n`` copies of ``scenario`` (rows ``0 .. n-1``).

    Args:
        scenario: the scenario every row runs (each row draws its own episodes from it).
        n: number of copies (rows), >= 1.
    """

    def __init__(self, scenario: Scenario, n: int) -> None:
        self.scenario = scenario
        self.n = n
        base = scenario.params
        #: the parameters of each row's current episode
        self.params: list[DamperParams] = [base] * n
        #: every float64 buffer below in one allocation, one block per kind in the order of the
        #: row buffer of :mod:`.step_kernel` (a one-row core is one row buffer: its step is one
        #: kernel call with two array arguments, :meth:`step_one`); the named arrays are views
        self._buf = np.zeros(row_buffer_size(scenario.obs_size, n))
        self._bind_views()
        self.p[:] = base.to_array()
        self.obs = np.zeros((n, scenario.obs_size), np.float32)
        #: each row's observation divisors (:func:`~.spaces.obs_scales`): the fixed scales, or
        #: with ``obs_range="adaptive"`` those of each row's episode (written at its start)
        self.scale[:] = obs_scales(base, scenario.full_state, scenario.obs_frequency, "fixed")
        self.divisor[:] = 1.0  # reward divisor of each row's episode (1 or a power in W, Scenario.reward_divisor)
        #: each row's excitation samples at the control instants (N; non-tone families only: the
        #: tone is computed by the kernel), written into the parameter rows before every step
        self.forcing: np.ndarray | None = None if scenario.is_tone else np.zeros((n, scenario.episode_steps + 1))
        self.n_sub = scenario.n_sub
        self.obs_noise = scenario.obs_noise
        self._kernel = env_step_batch if n >= PARALLEL_MIN_ROWS else env_step_rows
        self._bind_row0()

    def _bind_views(self) -> None:
        # the named (n, width) arrays as C-contiguous views of their blocks of self._buf
        n, buf = self.n, self._buf
        n_obs = self.scenario.obs_size

        def block(start: int, width: int) -> np.ndarray:
            return buf[n * start : n * (start + width)].reshape(n, width)

        self.p = block(ROW_P, N_PARAMS)
        self.s = block(ROW_S, N_STATE)
        self.out = block(ROW_OUT, N_OUT)
        self.info = block(ROW_INFO, N_INFO)
        self.ledger = block(ROW_LEDGER, N_LEDGER)
        self.divisor = block(ROW_DIVISOR, 1).reshape(n)
        self.scale = block(ROW_SCALE, n_obs)

    def _bind_row0(self) -> None:
        # row 0's views for the single env's fast path (step_one, info_one, observation_one)
        self._obs0 = self.obs[0]
        self._info_ledger0 = self._buf[ROW_INFO:ROW_DIVISOR]  # (n == 1: the info row, then the ledger row)
        self._forcing0 = None if self.forcing is None else self.forcing[0]

    def __getstate__(self) -> dict[str, Any]:
        # views would unpickle as copies detached from the buffers: rebuild them instead
        state = self.__dict__.copy()
        for name in ("p", "s", "out", "info", "ledger", "divisor", "scale", "_obs0", "_info_ledger0", "_forcing0"):
            del state[name]
        return state

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.__dict__.update(state)
        self._bind_views()
        self._bind_row0()

    # ------------------------------------------------------------------ episodes
    def start_episode(self, i: int, rng: np.random.Generator, options: Mapping[str, Any] | None) -> DamperParams:
        """Draw row ``i``'s next episode from ``rng`` (``reset(options=...)`` applied) and
        write its parameters, initial state, ledger and noise-free observation."""
        params, state, divisor, forcing = self.scenario.episode(rng, options)
        self.params[i] = params
        self.p[i] = params.to_array()
        if self.forcing is not None and forcing is not None:
            self.forcing[i] = forcing
            start_force(self.p[i], forcing)
        self.s[i] = state
        self.divisor[i] = divisor
        sc = self.scenario
        if sc.obs_range != "fixed":
            self.scale[i] = obs_scales(params, sc.full_state, sc.obs_frequency, sc.obs_range)
        self.ledger[i] = new_ledger(self.p[i], self.s[i])
        fill_obs(self.p[i], self.s[i], self.scale[i], self.obs[i])
        return params

    # ------------------------------------------------------------------ stepping
    def step(self, actions: np.ndarray, steps: np.ndarray) -> np.ndarray:
        """Step every row with the normalized ``actions`` (float64, shape ``(n,)``); ``steps`` is
        each row's control-step index in its episode (for the excitation samples). Returns the
        rewards (W, or divided by the scenario's reward divisor, :meth:`Scenario.reward_divisor`)."""
        if not np.isfinite(actions).all():
            bad = np.flatnonzero(~np.isfinite(actions))
            raise ValueError(f"actions must be finite; copies {bad[:8].tolist()} got {actions[bad[:8]].tolist()}")
        if self.forcing is not None:
            step_forces(self.p, self.forcing, steps)
        self._kernel(self.p, self.s, actions, self.n_sub, self.out, self.ledger, self.scale, self.obs, self.info)
        return self.info[:, I_P_FRIC] / self.divisor

    def step_one(self, action: float, step: int) -> float:
        """:meth:`step` for a one-row core, a scalar action and its step index, with no array
        work around the kernel: one call of :func:`~.step_kernel.env_step_one` on the row
        buffer (bit-identical to :meth:`step`); returns the reward."""
        if not _isfinite(action):
            raise ValueError(f"action must be finite, got {action!r}")
        if self._forcing0 is None:
            return env_step_one(self._buf, self._obs0, action, self.n_sub)
        return env_step_one_forced(self._buf, self._obs0, action, self.n_sub, self._forcing0, step)

    # ------------------------------------------------------------------ observation
    def observation(self, i: int, rng: np.random.Generator) -> np.ndarray:
        """Row ``i``'s observation (float32 copy), with the scenario's sensor noise drawn from ``rng``."""
        if self.obs_noise > 0.0:
            noisy = self.obs[i] + rng.normal(0.0, self.obs_noise, self.obs.shape[1])
            return np.clip(noisy, -OBS_BOUND, OBS_BOUND).astype(np.float32)
        return self.obs[i].copy()

    def observation_one(self) -> np.ndarray:
        """Row 0's noise-free observation (float32 copy): :meth:`observation` of the single env
        without sensor noise (it needs no generator)."""
        return self._obs0.copy()

    def observations(self, rngs: list[np.random.Generator], rows: Any = None) -> np.ndarray:
        """Every row's observation; noise is drawn (each row from its own generator, in the
        single env's order) only for ``rows`` (default all), the others are left noise-free."""
        obs = self.obs.copy()
        if self.obs_noise > 0.0:
            for i in range(self.n) if rows is None else rows:
                obs[i] = self.observation(int(i), rngs[i])
        return obs

    # ------------------------------------------------------------------ info and ledger
    def info_one(self, i: int = 0) -> dict[str, Any]:
        """Row ``i``'s step info as typed scalars, with its cumulative ``ledger`` (J)."""
        if i == 0 and self.n == 1:
            return step_info_dict(self._info_ledger0.tolist())
        return step_info_dict(self.info[i].tolist() + self.ledger[i].tolist())

    def info_columns(self) -> dict[str, Any]:
        """The step info of every row as arrays (one value per row), with the ledger as a dict of arrays (J)."""
        cols: dict[str, Any] = {}
        for j, field in enumerate(INFO_FIELDS):
            col = self.info[:, j]
            cols[field.name] = col.copy() if field.kind is float else col.astype(field.kind)
        cols["ledger"] = self.ledger_columns()
        return cols

    def info_dicts(self, info: np.ndarray | None = None, ledger: np.ndarray | None = None) -> list[dict[str, Any]]:
        """The step info of every row as one dict of typed scalars per row (the SB3 convention);
        ``info`` and ``ledger`` are rows to read instead of the live ones (a copy taken before a
        same-step reset overwrote them)."""
        rows = self.info if info is None else info
        columns = [
            (rows[:, j] if f.kind is float else rows[:, j].astype(f.kind)).tolist() for j, f in enumerate(INFO_FIELDS)
        ]
        names = [f.name for f in INFO_FIELDS]
        ledgers = (self.ledger if ledger is None else ledger).tolist()
        return [
            {**dict(zip(names, values, strict=True)), "ledger": ledger_row_dict(led)}
            for *values, led in zip(*columns, ledgers, strict=True)
        ]

    def ledger_columns(self) -> dict[str, np.ndarray]:
        """Per-row cumulative ledgers since each row's reset (J)."""
        return {name: self.ledger[:, j].copy() for j, name in enumerate(LEDGER_NAMES)}


__all__ = ["StepCore"]
