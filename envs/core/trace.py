"""Substep-resolution traces for plotting: a control step replayed one substep at a time.

The envs sample the simulator at the control rate (2 kHz: 25 samples per period at 80 Hz), too
coarse for a friction loop or a force trace with stick-slip corners. :func:`substep_trace`
replays recorded control steps from the exact state at the start of each one, calling
:func:`~frictiongym.envs.core.kernel.advance` for one substep at a time, and records every
substep. Each control step restarts from the recorded state, so round-off (the kernel
re-anchors the excitation phase at every call instead of rotating it) cannot accumulate past
one control step: the end of each replayed step equals the recorded next state to round-off
(``tests/test_rollout_trace.py``).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from numpy.typing import NDArray

from .kernel import advance
from .layout import N_OUT, P_AMPLITUDE, P_DT, P_F_EXT0, P_F_EXT1, P_OMEGA, P_PHASE, S_FF, S_FN, S_TIME, S_V, S_X

#: Columns of a substep trace row (SI units).
TRACE_COLUMNS = ("time", "x", "v", "f_fric", "f_n", "f_exc")
T_TIME, T_X, T_V, T_FF, T_FN, T_FEXC = range(6)


@njit(cache=True)
def substep_trace(
    p_steps: NDArray[np.float64],
    s_steps: NDArray[np.float64],
    u_steps: NDArray[np.float64],
    n_sub: int,
    rec: NDArray[np.float64],
) -> None:
    """Replay control step ``k`` (parameter row ``p_steps[k]``, start state ``s_steps[k]``,
    command ``u_steps[k]``) substep by substep; row ``k * n_sub + i`` of ``rec`` gets the
    :data:`TRACE_COLUMNS` at the end of substep ``i`` (time s, x m, v m/s, friction force N,
    normal force N, excitation force at the substep's midpoint N)."""
    out = np.zeros(N_OUT)
    for k in range(s_steps.shape[0]):
        p = p_steps[k].copy()
        s = s_steps[k].copy()
        h = p[P_DT]
        # the external force runs linearly over the control step: one substep's share of it
        f0 = p_steps[k, P_F_EXT0]
        df = (p_steps[k, P_F_EXT1] - f0) / n_sub
        for i in range(n_sub):
            t_mid = s[S_TIME] + 0.5 * h
            p[P_F_EXT0] = f0 + df * i
            p[P_F_EXT1] = f0 + df * (i + 1)
            advance(p, s, u_steps[k], 1, out)
            r = rec[k * n_sub + i]
            r[T_TIME] = s[S_TIME]
            r[T_X] = s[S_X]
            r[T_V] = s[S_V]
            r[T_FF] = s[S_FF]
            r[T_FN] = s[S_FN]
            r[T_FEXC] = p[P_AMPLITUDE] * math.cos(p[P_OMEGA] * t_mid + p[P_PHASE]) + f0 + df * (i + 0.5)


__all__ = ["TRACE_COLUMNS", "substep_trace"]
