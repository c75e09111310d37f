"""Sampled trajectories of many systems driven by sampled inputs: the kernel of identification.

:func:`record_batch` steps ``N`` systems (rows of ``p``) through ``K`` sample intervals of
``n_sub`` kernel substeps each, with the same substep code as every other entry point of
:mod:`.kernel` (its lane loops and scalar path, so a row gives the same numbers alone or in any
batch), and writes the signals a test bench samples at the end of each interval. It differs
from :func:`~.kernel.advance_schedule_batch` in two ways:

* the excitation is a sampled force: over interval ``k`` the external force runs linearly from
  ``f_ext[i, k]`` to ``f_ext[i, k + 1]`` (N; the kernel's ``P_F_EXT0``/``P_F_EXT1``, added to the
  harmonic ``p[P_AMPLITUDE] cos(omega t + phase)``, which is 0 when a recorded force drives the
  model), i.e. the piecewise-linear interpolant of the samples;
* the state is sampled: ``traj[i, k]`` holds, at ``t_{k+1}``, the channels ``R_*`` below.

The command ``u[i, k]`` is held over interval ``k`` (the amplifier of ``p`` acts on it, as in
the envs). One row of ``p``, ``u`` or ``f_ext`` is shared by all systems (stride 0), which is
how a finite-difference Jacobian runs: one parameter row per column, the same inputs.
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange
from numpy.typing import NDArray

from .kernel import _LANES, _load_lane, _run_substeps, _store_lane, new_block
from .layout import N_OUT, O_D_FRIC, O_N_NEWTON_FAIL, O_W_EXC, P_F_EXT0, P_F_EXT1, S_ACC, S_FF, S_FN, S_V, S_X

#: Channels of a recorded trajectory: displacement (m), velocity (m/s), mean acceleration over
#: the last substep (m/s^2), friction force of the last substep (N), normal force on the pads
#: (N), energy dissipated in the contact over the interval (J), work of the excitation over the
#: interval (J).
R_X = 0
R_V = 1
R_ACC = 2
R_FF = 3
R_FN = 4
R_D_FRIC = 5
R_W_EXC = 6
N_REC = 7


@njit(cache=True, error_model="numpy", parallel=True)
def record_batch(
    p: NDArray[np.float64],
    s: NDArray[np.float64],
    u: NDArray[np.float64],
    f_ext: NDArray[np.float64],
    n_sub: int,
    traj: NDArray[np.float64],
    fails: NDArray[np.float64],
) -> None:
    """Advance the ``N`` systems ``s`` (state rows, updated in place) through ``K`` sample
    intervals of ``n_sub`` substeps: ``p`` (1 or N, N_PARAMS), ``u`` (1 or N, K) commands,
    ``f_ext`` (1 or N, K + 1) sampled external force (N), ``traj`` (N, K, N_REC) the sampled
    channels, ``fails`` (N,) the substeps whose Newton iteration hit its cap."""
    n = s.shape[0]
    n_k = traj.shape[1]
    p_stride = 0 if p.shape[0] == 1 else 1
    u_stride = 0 if u.shape[0] == 1 else 1
    f_stride = 0 if f_ext.shape[0] == 1 else 1
    n_blocks = (n + _LANES - 1) // _LANES
    for bi in prange(n_blocks):
        w = new_block()
        start = bi * _LANES
        nl = min(start + _LANES, n) - start
        prow = np.empty((nl, p.shape[1]))
        out = np.empty(N_OUT)
        for j in range(nl):
            prow[j] = p[(start + j) * p_stride]
            fails[start + j] = 0.0
        for k in range(n_k):
            for j in range(nl):
                i = start + j
                prow[j, P_F_EXT0] = f_ext[i * f_stride, k]
                prow[j, P_F_EXT1] = f_ext[i * f_stride, k + 1]
                _load_lane(w, j, prow[j], s[i], u[i * u_stride, k])
            _run_substeps(w, nl, n_sub)
            for j in range(nl):
                i = start + j
                _store_lane(w, j, s[i], n_sub, out)
                traj[i, k, R_X] = s[i, S_X]
                traj[i, k, R_V] = s[i, S_V]
                traj[i, k, R_ACC] = s[i, S_ACC]
                traj[i, k, R_FF] = s[i, S_FF]
                traj[i, k, R_FN] = s[i, S_FN]
                traj[i, k, R_D_FRIC] = out[O_D_FRIC]
                traj[i, k, R_W_EXC] = out[O_W_EXC]
                fails[i] += out[O_N_NEWTON_FAIL]


__all__ = ["N_REC", "R_ACC", "R_D_FRIC", "R_FF", "R_FN", "R_V", "R_W_EXC", "R_X", "record_batch"]
