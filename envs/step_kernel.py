"""Jitted control step shared by the single and the vector env: advance, then observe.

Folding the observation into the same compiled call keeps the Python work of ``env.step``
to a few scalar operations, and lets the vector env step every copy in one parallel call.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from .core.kernel import _LANES, advance, advance_block, new_block, stored_energy
from .core.layout import (
    N_OUT,
    O_D_FRIC,
    O_W_EXC,
    O_W_FRIC,
    O_W_VISC,
    P_AMPLITUDE,
    P_F_EXT1,
    P_OMEGA,
    P_PHASE,
    S_ACC,
    S_FF,
    S_FN,
    S_TIME,
    S_V,
    S_X,
    S_Z,
)
from .spaces import A_SCALE, F_SCALE, OBS_BOUND, V_SCALE, X_SCALE, Z_SCALE

# Cumulative ledger columns kept by the envs (J), see :func:`env_step`.
L_W_EXC = 0
L_W_VISC = 1
L_W_FRIC = 2
L_D_FRIC = 3
L_E0 = 4  # stored energy at reset
L_E = 5  # stored energy now
L_RESIDUAL = 6  # W_exc - W_visc - D_fric - (E - E0): what the ledger cannot account for
N_LEDGER = 7


@njit(cache=True, inline="always")
def _clip(v: float) -> float:
    return min(max(v, -OBS_BOUND), OBS_BOUND)


@njit(cache=True)
def fill_obs(p: np.ndarray, s: np.ndarray, obs: np.ndarray) -> None:
    """Write the scaled sensor observation (and, if ``obs`` has 9 entries, the full state).

    The measured excitation force is the tone's plus the external force now (``p[P_F_EXT1]``,
    the end of the step just taken; the envs set it to the first sample at reset), never a
    later sample. Without a tone (amplitude 0) the phase features are 0: nothing but measured
    signals."""
    ph = p[P_OMEGA] * s[S_TIME] + p[P_PHASE]
    c = math.cos(ph)
    amp = p[P_AMPLITUDE]
    obs[0] = _clip(s[S_X] / X_SCALE)
    obs[1] = _clip(s[S_V] / V_SCALE)
    obs[2] = _clip(s[S_ACC] / A_SCALE)
    obs[3] = _clip((amp * c + p[P_F_EXT1]) / F_SCALE)
    obs[4] = _clip(max(s[S_FN], 0.0) / F_SCALE)  # a load cell reads contact force only
    obs[5] = math.sin(ph) if amp != 0.0 else 0.0
    obs[6] = c if amp != 0.0 else 0.0
    if obs.shape[0] > 7:
        obs[7] = _clip(s[S_Z] / Z_SCALE)
        obs[8] = _clip(s[S_FF] / F_SCALE)


@njit(cache=True, inline="always")
def _book(p: np.ndarray, s: np.ndarray, out: np.ndarray, ledger: np.ndarray, obs: np.ndarray) -> None:
    """Accumulate the call's integrals into the ledger and observe."""
    ledger[L_W_EXC] += out[O_W_EXC]
    ledger[L_W_VISC] += out[O_W_VISC]
    ledger[L_W_FRIC] += out[O_W_FRIC]
    ledger[L_D_FRIC] += out[O_D_FRIC]
    ledger[L_E] = stored_energy(p, s)
    ledger[L_RESIDUAL] = ledger[L_W_EXC] - ledger[L_W_VISC] - ledger[L_D_FRIC] - (ledger[L_E] - ledger[L_E0])
    fill_obs(p, s, obs)


@njit(cache=True)
def env_step(
    p: np.ndarray, s: np.ndarray, u: float, n_sub: int, out: np.ndarray, ledger: np.ndarray, obs: np.ndarray
) -> None:
    """One control step: ``advance`` for ``n_sub`` substeps, accumulate the ledger, observe."""
    advance(p, s, u, n_sub, out)
    _book(p, s, out, ledger, obs)


@njit(cache=True, inline="always")
def _env_block(
    p: np.ndarray,
    s: np.ndarray,
    u: np.ndarray,
    n_sub: int,
    out: np.ndarray,
    ledger: np.ndarray,
    obs: np.ndarray,
    start: int,
    stop: int,
    w: np.ndarray,
) -> None:
    """Rows ``start:stop`` (one vectorized block of the kernel), then their ledgers and observations."""
    advance_block(p, s, u, n_sub, out, start, stop, w)
    p_stride = 0 if p.shape[0] == 1 else 1
    for i in range(start, stop):
        _book(p[i * p_stride], s[i], out[i], ledger[i], obs[i])


@njit(cache=True, parallel=True)
def env_step_batch(
    p: np.ndarray, s: np.ndarray, u: np.ndarray, n_sub: int, out: np.ndarray, ledger: np.ndarray, obs: np.ndarray
) -> None:
    """:func:`env_step` for every row (``p`` has one shared row or one per copy), in blocks of
    the vectorized kernel spread over the threads; bit-identical to :func:`env_step` per row."""
    n = s.shape[0]
    for bi in prange((n + _LANES - 1) // _LANES):
        w = new_block()
        start = bi * _LANES
        _env_block(p, s, u, n_sub, out, ledger, obs, start, min(start + _LANES, n), w)


@njit(cache=True)
def env_step_rows(
    p: np.ndarray, s: np.ndarray, u: np.ndarray, n_sub: int, out: np.ndarray, ledger: np.ndarray, obs: np.ndarray
) -> None:
    """:func:`env_step_batch` on one thread (bit-identical): for small batches, where handing
    rows to a second thread costs more than it saves."""
    n = s.shape[0]
    w = new_block()
    for start in range(0, n, _LANES):
        _env_block(p, s, u, n_sub, out, ledger, obs, start, min(start + _LANES, n), w)


#: Smallest batch stepped with the parallel kernel. The kernel steps blocks of ``_LANES`` (32)
#: rows, one block per thread, so 64 rows is the smallest batch that gives both threads of a
#: 2-core machine work; below it the hand-off costs more than it saves (measured with the
#: scalar kernel on a 2-core machine shared with other processes: 6 rows ran 30x and 32 rows 15x
#: slower on 2 threads than on 1, the hand-off waits for a scheduler slice).
PARALLEL_MIN_ROWS = 64


def new_ledger(p: np.ndarray, s: np.ndarray) -> np.ndarray:
    """A zeroed ledger row that remembers the stored energy of the initial state."""
    led = np.zeros(N_LEDGER)
    led[L_E0] = led[L_E] = stored_energy(p, s)
    return led


def ledger_dict(led: np.ndarray) -> dict[str, float]:
    """The ledger row as a dict of floats (J)."""
    w_exc, w_visc, w_fric, d_fric, e0, e, residual = led.tolist()
    return {
        "w_exc": w_exc,
        "w_visc": w_visc,
        "w_fric": w_fric,
        "d_fric": d_fric,
        "stored_energy": e,
        "stored_energy_initial": e0,
        "residual": residual,
    }


__all__ = [
    "N_OUT",
    "PARALLEL_MIN_ROWS",
    "env_step",
    "env_step_batch",
    "env_step_rows",
    "fill_obs",
    "ledger_dict",
    "new_ledger",
]
