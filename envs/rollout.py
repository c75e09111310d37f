"""Batched rollouts on the native vector env: the one code path for evaluating and for tuning.

Every copy of a :class:`~frictiongym.envs.vector.FrictionDamperVectorEnv` runs one episode
from ``reset`` for a fixed number of control steps; the first ``transient_steps`` are the
start-up transient and are not measured. Over the remaining window:

* ``p_dis``: the contact dissipation (W), the exact integral from the energy ledger
  (``info["p_dis"]`` of each step, a time average over equal steps); ``p_fric`` (the
  integral of F_f v), ``p_inj`` (excitation) and ``p_visc`` (viscous term c) likewise;
* ``score`` (W): the **measured score**, ``(D - max(0, E(t0) - E(T))) / (T - t0)`` with ``D`` the
  window's contact dissipation and ``E`` the stored energy (kinetic, spring and bristle, from
  the ledger) at the window's start ``t0`` and end ``T`` (:func:`window_score`). Any energy
  the window takes out of storage is charged, a rise is not credited, so no action sequence
  can score above the window's own ceiling (``F^2/(8c)`` over whole periods of a tone) by
  spending energy stored during the unmeasured start. In a steady state ``E(t0) = E(T)`` on
  average and the score is ``p_dis`` up to the (small, one-sided) end-point fluctuation;
* ``x_rms`` (m), ``f_fric_rms`` (N), ``f_n_mean`` (N): sampled at the end of every control
  step (25 samples per period at 80 Hz and 2 kHz), ``x`` from the simulator state (not the
  clipped, possibly noisy observation).

A policy is any callable ``(obs, state, episode_start) -> (actions, state)`` on a batch, e.g.
``lambda o, s, e: agent.predict(o, s, e, deterministic=True)``.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .core.layout import P_F_EXT1, S_V, S_X
from .core.trace import TRACE_COLUMNS, substep_trace

Policy = Callable[[np.ndarray, Any, np.ndarray], tuple[np.ndarray, Any]]

#: Signals recorded for the time histories (SI units): name -> description.
TRACE_SIGNALS = {
    "time": "time since reset (s)",
    "x": "displacement (m)",
    "v": "velocity (m/s)",
    "f_exc": "excitation force (N)",
    "f_n": "normal force (N)",
    "f_fric": "friction force (N)",
    "u_cmd": "command (V or N)",
    "p_dis": "contact dissipation over the step (W)",
}


@dataclass
class RolloutResult:
    """Per-copy figures over the measurement window (arrays of shape (num_envs,), SI units)."""

    p_dis: np.ndarray
    p_fric: np.ndarray
    p_inj: np.ndarray
    p_visc: np.ndarray
    x_rms: np.ndarray
    f_fric_rms: np.ndarray
    f_n_mean: np.ndarray
    saturated_fraction: np.ndarray
    measure_time: float  # s
    #: the measured score (W, :func:`window_score`) and the stored energy it charged (J)
    score: np.ndarray = field(default_factory=lambda: np.zeros(0))
    stored_energy_drop: np.ndarray = field(default_factory=lambda: np.zeros(0))
    #: time histories of the traced copies: signal -> array (steps, len(trace_rows))
    trace: dict[str, np.ndarray] = field(default_factory=dict)
    #: the same copies at substep resolution (:data:`~frictiongym.envs.core.trace.TRACE_COLUMNS`):
    #: signal -> array (steps * n_sub, len(trace_rows)), for plotting loops and force traces
    substeps: dict[str, np.ndarray] = field(default_factory=dict)


def episode_steps(duration: float, transient: float, control_rate: float) -> tuple[int, int]:
    """Control steps of an episode of ``duration`` s and of its unmeasured ``transient`` (s)."""
    if not (math.isfinite(duration) and duration > 0):
        raise ValueError(f"episode duration must lie in (0, inf) s, got {duration!r}")
    if not (math.isfinite(transient) and 0 <= transient < duration):
        raise ValueError(f"transient must lie in [0, {duration:g}) s (the episode duration), got {transient!r}")
    steps = int(round(duration * control_rate))
    skip = int(round(transient * control_rate))
    if steps - skip < 1:
        raise ValueError(
            f"the measurement window {duration:g} - {transient:g} s holds no control step at {control_rate:g} Hz"
        )
    return steps, skip


def window_score(dissipated: np.ndarray, e_start: np.ndarray, e_end: np.ndarray, window: float) -> np.ndarray:
    """The measured score (W) of windows of ``window`` s: the contact dissipation ``dissipated``
    (J) less any drop of stored energy from ``e_start`` to ``e_end`` (J), per time.

    Why it cannot be gamed: over any window the energy identity gives
    ``D = W_exc - W_visc - (E(T) - E(t0))`` and pointwise ``f v - c v^2 <= f^2 / (4c)`` for the
    excitation ``f``, so ``D - (E(t0) - E(T)) <= int f^2 / (4c) dt``: with the drop charged
    (and ``max(0, .)`` only making it smaller) the score is at most the window's ceiling
    (:func:`~frictiongym.envs.core.certificates.record_ceiling` with no stored energy; for a
    tone over whole periods ``F^2 / (8c)``) whatever the policy did before or inside it."""
    if not (math.isfinite(window) and window > 0):
        raise ValueError(f"window must lie in (0, inf) s, got {window!r}")
    drop = np.maximum(0.0, np.asarray(e_start, dtype=np.float64) - np.asarray(e_end, dtype=np.float64))
    return (np.asarray(dissipated, dtype=np.float64) - drop) / window


def run_episodes(
    venv: Any,
    policy: Policy,
    steps: int,
    transient_steps: int,
    seeds: Sequence[int],
    trace_rows: Sequence[int] = (),
) -> RolloutResult:
    """Reset every copy of ``venv`` with its seed, run ``steps`` control steps and measure.

    ``venv`` is a ``FrictionDamperVectorEnv`` (possibly wrapped), e.g. from
    ``gymnasium.make_vec(id, num_envs=n, vectorization_mode="vector_entry_point")``; it must
    not truncate before ``steps`` (pass ``episode_duration`` at least as long)."""
    base = venv.unwrapped
    n = int(base.num_envs)
    if len(seeds) != n:
        raise ValueError(f"seeds must hold one seed per copy ({n}), got {len(seeds)}")
    if not 0 <= transient_steps < steps:
        raise ValueError(f"transient_steps must lie in [0, {steps}), got {transient_steps}")
    limit = getattr(base, "max_episode_steps", None)
    if limit is not None and limit < steps:
        raise ValueError(
            f"the env truncates after {limit} steps but the rollout needs {steps}; raise its episode_duration"
        )
    return _run(venv, base, n, policy, steps, transient_steps, seeds, list(trace_rows))


def _run(
    venv: Any,
    base: Any,
    n: int,
    policy: Policy,
    steps: int,
    transient_steps: int,
    seeds: Sequence[int],
    rows: list[int],
) -> RolloutResult:
    obs, _ = venv.reset(seed=[int(s) for s in seeds])
    # stored energy at the start of the measured window (J): at reset, or after the transient
    e_start, d_start = _ledger_now(base) if transient_steps == 0 else (np.zeros(n), np.zeros(n))
    state: Any = None
    start = np.ones(n, dtype=bool)
    acc = {k: np.zeros(n) for k in ("p_dis", "p_fric", "p_inj", "p_visc", "x2", "ff2", "fn", "sat")}
    trace = {k: np.zeros((steps, len(rows))) for k in TRACE_SIGNALS} if rows else {}
    if rows:
        amp = np.array([base.params[i].amplitude for i in rows])
        omega = np.array([base.params[i].omega for i in rows])
        phase = np.array([base.params[i].phase for i in rows])
        # what the substep replay needs: each traced step's parameters, start state and command
        replay_p = np.zeros((steps, len(rows), base.param_rows.shape[1]))
        replay_s = np.zeros((steps, len(rows), base.states.shape[1]))
        replay_u = np.zeros((steps, len(rows)))
    for j in range(steps):
        actions, state = policy(obs, state, start)
        start = np.zeros(n, dtype=bool)
        if rows:
            replay_s[j] = base.states[rows]
        obs, _, _, _, info = venv.step(np.asarray(actions, dtype=np.float32).reshape(n, 1))
        s = base.states
        if j == transient_steps - 1:
            e_start, d_start = _ledger_now(base)
        if j >= transient_steps:
            for key in ("p_dis", "p_fric", "p_inj", "p_visc"):
                acc[key] += info[key]
            acc["x2"] += s[:, S_X] ** 2
            acc["ff2"] += np.asarray(info["f_fric"]) ** 2
            acc["fn"] += info["f_n"]
            acc["sat"] += info["action_saturated"]
        if rows:
            t = np.asarray(info["time"])[rows]
            trace["time"][j] = t
            trace["x"][j] = s[rows, S_X]
            trace["v"][j] = s[rows, S_V]
            # the tone and, for the other excitation families, the sampled force at the step's end
            trace["f_exc"][j] = amp * np.cos(omega * t + phase) + base.param_rows[rows, P_F_EXT1]
            for key in ("f_n", "f_fric", "u_cmd", "p_dis"):
                trace[key][j] = np.asarray(info[key])[rows]
            replay_p[j] = base.param_rows[rows]
            replay_u[j] = np.asarray(info["u_cmd"])[rows]
    substeps = _substeps(replay_p, replay_s, replay_u, int(base.scenario.n_sub)) if rows else {}
    m = steps - transient_steps
    measure_time = m / float(base.scenario.control_rate)
    e_end, d_end = _ledger_now(base)
    return RolloutResult(
        p_dis=acc["p_dis"] / m,
        p_fric=acc["p_fric"] / m,
        p_inj=acc["p_inj"] / m,
        p_visc=acc["p_visc"] / m,
        x_rms=np.sqrt(acc["x2"] / m),
        f_fric_rms=np.sqrt(acc["ff2"] / m),
        f_n_mean=acc["fn"] / m,
        saturated_fraction=acc["sat"] / m,
        measure_time=measure_time,
        trace=trace,
        substeps=substeps,
        score=window_score(d_end - d_start, e_start, e_end, measure_time),
        stored_energy_drop=np.maximum(0.0, e_start - e_end),
    )


def _ledger_now(base: Any) -> tuple[np.ndarray, np.ndarray]:
    """Each copy's stored energy (kinetic + spring + bristle) and cumulative contact dissipation
    since its reset, now (J), from its ledger."""
    led = base.ledger()
    return (
        np.array(led["stored_energy"], dtype=np.float64, copy=True),
        np.array(led["d_fric"], dtype=np.float64, copy=True),
    )


def _substeps(p: np.ndarray, s: np.ndarray, u: np.ndarray, n_sub: int) -> dict[str, np.ndarray]:
    """The traced copies replayed at substep resolution (see :mod:`.core.trace`)."""
    steps, n_rows = u.shape
    out = {k: np.zeros((steps * n_sub, n_rows)) for k in TRACE_COLUMNS}
    rec = np.zeros((steps * n_sub, len(TRACE_COLUMNS)))
    for r in range(n_rows):
        substep_trace(
            np.ascontiguousarray(p[:, r]), np.ascontiguousarray(s[:, r]), np.ascontiguousarray(u[:, r]), n_sub, rec
        )
        for c, key in enumerate(TRACE_COLUMNS):
            out[key][:, r] = rec[:, c]
    return out
