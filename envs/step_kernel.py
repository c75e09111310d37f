"""Jitted control step shared by the single and the vector env: command, advance, book, observe.

One compiled call maps the normalized action onto the actuator command (saturating as the
amplifier would), advances the simulator, accumulates the energy ledger, writes the step's
info row (the schema of :mod:`.info_schema`) and the observation. Folding all of it into the
kernel keeps the Python work of ``env.step`` to a few scalar operations, gives the single env,
the vector env and the SB3 adapter one source for every number they report, and lets the
vector env step every copy in one parallel call.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from .core.kernel import (
    _LANES,
    N_W,
    _load_lane,
    _run_substeps,
    _store_lane,
    advance,
    advance_block,
    new_block,
    stored_energy,
)
from .core.layout import (
    N_OUT,
    N_PARAMS,
    N_STATE,
    O_D_FRIC,
    O_N_NEWTON_FAIL,
    O_N_NO_FRICTION,
    O_TIME,
    O_W_EXC,
    O_W_FRIC,
    O_W_VISC,
    P_AMPLITUDE,
    P_F_EXT0,
    P_F_EXT1,
    P_OMEGA,
    P_PHASE,
    P_U_MAX,
    P_U_MIN,
    S_ACC,
    S_FF,
    S_FN,
    S_TIME,
    S_U,
    S_V,
    S_X,
    S_Z,
)
from .info_schema import (
    I_F_FRIC,
    I_F_N,
    I_NEWTON_FAIL,
    I_NO_FRICTION,
    I_P_DIS,
    I_P_FRIC,
    I_P_INJ,
    I_P_VISC,
    I_SATURATED,
    I_TIME,
    I_U_CMD,
    I_U_N,
    L_D_FRIC,
    L_E,
    L_E0,
    L_RESIDUAL,
    L_W_EXC,
    L_W_FRIC,
    L_W_VISC,
    N_INFO,
    N_LEDGER,
    ledger_row_dict,
)
from .spaces import FREQUENCY_REF, FULL_STATE_NAMES, OBS_BOUND, SENSOR_NAMES

_N_SENSORS = len(SENSOR_NAMES)
_N_FULL = len(FULL_STATE_NAMES)
_OMEGA_REF = 2.0 * math.pi * FREQUENCY_REF


@njit(cache=True, inline="always")
def _clip(v: float) -> float:
    return min(max(v, -OBS_BOUND), OBS_BOUND)


@njit(cache=True)
def fill_obs(p: np.ndarray, s: np.ndarray, scale: np.ndarray, obs: np.ndarray) -> None:
    """Write the observation in the layout of :mod:`.spaces`, each entry divided by its
    ``scale`` (the row of :func:`~frictiongym.envs.spaces.obs_scales`) and clipped.

    The layout is read from the length of ``obs``: 7 sensors, 9 with the full state (z, F_f),
    and one more (8 or 10) with the excitation frequency last, ``ln(omega / omega_ref)``.
    The measured excitation force is the tone's plus the external force now (``p[P_F_EXT1]``,
    the end of the step just taken; the envs set it to the first sample at reset), never a
    later sample. Without a tone (amplitude 0) the phase features are 0: nothing but measured
    signals."""
    ph = p[P_OMEGA] * s[S_TIME] + p[P_PHASE]
    c = math.cos(ph)
    amp = p[P_AMPLITUDE]
    obs[0] = _clip(s[S_X] / scale[0])
    obs[1] = _clip(s[S_V] / scale[1])
    obs[2] = _clip(s[S_ACC] / scale[2])
    obs[3] = _clip((amp * c + p[P_F_EXT1]) / scale[3])
    obs[4] = _clip(max(s[S_FN], 0.0) / scale[4])  # a load cell reads contact force only
    obs[5] = math.sin(ph) if amp != 0.0 else 0.0
    obs[6] = c if amp != 0.0 else 0.0
    n = obs.shape[0]
    if n >= _N_FULL:
        obs[7] = _clip(s[S_Z] / scale[7])
        obs[8] = _clip(s[S_FF] / scale[8])
    if (n - _N_SENSORS) % 2 == 1:
        obs[n - 1] = _clip(math.log(p[P_OMEGA] / _OMEGA_REF) / scale[n - 1])


@njit(cache=True, inline="always")
def _book(
    p: np.ndarray, s: np.ndarray, out: np.ndarray, ledger: np.ndarray, scale: np.ndarray, obs: np.ndarray
) -> None:
    """Accumulate the call's integrals into the ledger and observe."""
    ledger[L_W_EXC] += out[O_W_EXC]
    ledger[L_W_VISC] += out[O_W_VISC]
    ledger[L_W_FRIC] += out[O_W_FRIC]
    ledger[L_D_FRIC] += out[O_D_FRIC]
    ledger[L_E] = stored_energy(p, s)
    ledger[L_RESIDUAL] = ledger[L_W_EXC] - ledger[L_W_VISC] - ledger[L_D_FRIC] - (ledger[L_E] - ledger[L_E0])
    fill_obs(p, s, scale, obs)


@njit(cache=True, inline="always")
def _command(p: np.ndarray, a: float, info: np.ndarray) -> float:
    """The actuator command (V or N) for the normalized action ``a``: saturated to [-1, 1] as
    the amplifier would (flagged in the info row), then mapped linearly onto [u_min, u_max]."""
    info[I_SATURATED] = 1.0 if (a < -1.0 or a > 1.0) else 0.0
    a = min(max(a, -1.0), 1.0)
    u_min = p[P_U_MIN]
    u = u_min + 0.5 * (a + 1.0) * (p[P_U_MAX] - u_min)
    info[I_U_CMD] = u
    return u


@njit(cache=True, inline="always")
def _report(s: np.ndarray, out: np.ndarray, info: np.ndarray) -> None:
    """The step's info row (the schema of :mod:`.info_schema`; ``u_cmd`` and
    ``action_saturated`` were written by :func:`_command`)."""
    t = out[O_TIME]
    info[I_P_DIS] = out[O_D_FRIC] / t
    info[I_P_FRIC] = out[O_W_FRIC] / t
    info[I_P_INJ] = out[O_W_EXC] / t
    info[I_P_VISC] = out[O_W_VISC] / t
    info[I_F_N] = s[S_FN]
    info[I_U_N] = s[S_U]
    info[I_F_FRIC] = s[S_FF]
    info[I_TIME] = s[S_TIME]
    info[I_NEWTON_FAIL] = out[O_N_NEWTON_FAIL]
    info[I_NO_FRICTION] = out[O_N_NO_FRICTION]


@njit(cache=True)
def env_step(
    p: np.ndarray,
    s: np.ndarray,
    a: float,
    n_sub: int,
    out: np.ndarray,
    ledger: np.ndarray,
    scale: np.ndarray,
    obs: np.ndarray,
    info: np.ndarray,
) -> None:
    """One control step for the normalized action ``a`` (finite; checked by the caller): map it
    onto the command, ``advance`` for ``n_sub`` substeps, accumulate the ledger, write the info
    row and the observation (divided by the ``scale`` row, :func:`fill_obs`)."""
    u = _command(p, a, info)
    advance(p, s, u, n_sub, out)
    _book(p, s, out, ledger, scale, obs)
    _report(s, out, info)


# ---------------------------------------------------------------------------- one row, one call
#: The row buffer of one copy (float64), in this order: its parameter, state, output, info and
#: ledger rows, its reward divisor, its observation scales (as long as its observation) and, last,
#: the kernel's scratch block (``N_W``). The step core keeps every copy's rows in this order (one
#: block per kind, :class:`~frictiongym.envs.step_core.StepCore`), so that a one-copy core is one
#: such buffer and :func:`env_step_one` needs two array arguments where :func:`env_step` needs
#: seven (numba unboxes every array argument on every call: about 0.2 us each). The info row is
#: followed by the ledger row, so the single env reads both with one ``tolist``.
ROW_P = 0
ROW_S = ROW_P + N_PARAMS
ROW_OUT = ROW_S + N_STATE
ROW_INFO = ROW_OUT + N_OUT
ROW_LEDGER = ROW_INFO + N_INFO
ROW_DIVISOR = ROW_LEDGER + N_LEDGER
ROW_SCALE = ROW_DIVISOR + 1


def row_buffer_size(n_obs: int, n: int = 1) -> int:
    """Length of the buffer of ``n`` copies with an observation of ``n_obs`` entries: their rows
    and one scratch block (for ``n = 1`` the row buffer above)."""
    return n * (ROW_SCALE + n_obs) + N_W


@njit(cache=True, inline="always")
def _step_row(buf: np.ndarray, obs: np.ndarray, a: float, n_sub: int) -> float:
    """:func:`env_step` on the rows of the row buffer ``buf``, the scratch block included (the
    same operations in the same order as :func:`~frictiongym.envs.core.kernel.advance`, without
    its allocation); returns the reward."""
    n_obs = obs.shape[0]
    p = buf[ROW_P:ROW_S]
    s = buf[ROW_S:ROW_OUT]
    out = buf[ROW_OUT:ROW_INFO]
    info = buf[ROW_INFO:ROW_LEDGER]
    ledger = buf[ROW_LEDGER:ROW_DIVISOR]
    scale = buf[ROW_SCALE : ROW_SCALE + n_obs]
    w = buf[ROW_SCALE + n_obs : ROW_SCALE + n_obs + N_W]
    u = _command(p, a, info)
    _load_lane(w, 0, p, s, u)
    _run_substeps(w, 1, n_sub)
    _store_lane(w, 0, s, n_sub, out)
    _book(p, s, out, ledger, scale, obs)
    _report(s, out, info)
    return info[I_P_FRIC] / buf[ROW_DIVISOR]


@njit(cache=True)
def env_step_one(buf: np.ndarray, obs: np.ndarray, a: float, n_sub: int) -> float:
    """One control step of one copy for the normalized action ``a`` (finite; checked by the
    caller) on its row buffer ``buf`` (layout above) and its observation ``obs``: the work of
    :func:`env_step`, bit for bit, in one call with two array arguments. Returns the reward: the
    friction power divided by the row's reward divisor."""
    return _step_row(buf, obs, a, n_sub)


@njit(cache=True)
def env_step_one_forced(buf: np.ndarray, obs: np.ndarray, a: float, n_sub: int, rec: np.ndarray, k: int) -> float:
    """:func:`env_step_one` for an excitation without a tone: first the external force of control
    step ``k`` from the samples ``rec`` (as :func:`~frictiongym.envs.excitation.step_force`:
    from ``rec[k]`` to ``rec[k + 1]``, held at the last sample beyond the record)."""
    last = rec.shape[0] - 1
    buf[ROW_P + P_F_EXT0] = rec[k if k < last else last]
    buf[ROW_P + P_F_EXT1] = rec[k + 1 if k + 1 < last else last]
    return _step_row(buf, obs, a, n_sub)


@njit(cache=True, inline="always")
def _env_block(
    p: np.ndarray,
    s: np.ndarray,
    a: np.ndarray,
    u: np.ndarray,
    n_sub: int,
    out: np.ndarray,
    ledger: np.ndarray,
    scale: np.ndarray,
    obs: np.ndarray,
    info: np.ndarray,
    start: int,
    stop: int,
    w: np.ndarray,
) -> None:
    """Rows ``start:stop``: their commands, one vectorized block of the kernel, then their
    ledgers, info rows and observations."""
    p_stride = 0 if p.shape[0] == 1 else 1
    for i in range(start, stop):
        u[i] = _command(p[i * p_stride], a[i], info[i])
    advance_block(p, s, u, n_sub, out, start, stop, w)
    for i in range(start, stop):
        _book(p[i * p_stride], s[i], out[i], ledger[i], scale[i], obs[i])
        _report(s[i], out[i], info[i])


@njit(cache=True, parallel=True)
def env_step_batch(
    p: np.ndarray,
    s: np.ndarray,
    a: np.ndarray,
    n_sub: int,
    out: np.ndarray,
    ledger: np.ndarray,
    scale: np.ndarray,
    obs: np.ndarray,
    info: np.ndarray,
) -> None:
    """:func:`env_step` for every row (``p`` has one shared row or one per copy), in blocks of
    the vectorized kernel spread over the threads; bit-identical to :func:`env_step` per row
    (``scale`` and ``obs`` have one row per copy)."""
    n = s.shape[0]
    u = np.empty(n)  # the commands: once per control step, not per substep
    for bi in prange((n + _LANES - 1) // _LANES):
        w = new_block()
        start = bi * _LANES
        _env_block(p, s, a, u, n_sub, out, ledger, scale, obs, info, start, min(start + _LANES, n), w)


@njit(cache=True)
def env_step_rows(
    p: np.ndarray,
    s: np.ndarray,
    a: np.ndarray,
    n_sub: int,
    out: np.ndarray,
    ledger: np.ndarray,
    scale: np.ndarray,
    obs: np.ndarray,
    info: np.ndarray,
) -> None:
    """:func:`env_step_batch` on one thread (bit-identical): for small batches, where handing
    rows to a second thread costs more than it saves."""
    n = s.shape[0]
    u = np.empty(n)
    w = new_block()
    for start in range(0, n, _LANES):
        _env_block(p, s, a, u, n_sub, out, ledger, scale, obs, info, start, min(start + _LANES, n), w)


#: Smallest batch stepped with the parallel kernel. The kernel steps blocks of ``_LANES`` (32)
#: rows, one block per thread; below this size the hand-off to the second thread costs more than
#: it saves. Measured with both kernels at 1-1024 rows on 2 idle cores
#: (``benchmarks/parallel_threshold.py``; the committed run in
#: ``benchmarks/results/parallel_threshold.json``: one thread 1.51x faster at 64 rows, 1.05x at
#: 128, the parallel kernel 1.75x faster at 1024).
PARALLEL_MIN_ROWS = 128


def new_ledger(p: np.ndarray, s: np.ndarray) -> np.ndarray:
    """A zeroed ledger row that remembers the stored energy of the initial state."""
    led = np.zeros(N_LEDGER)
    led[L_E0] = led[L_E] = stored_energy(p, s)
    return led


def ledger_dict(led: np.ndarray) -> dict[str, float]:
    """The ledger row as a dict of floats (J)."""
    return ledger_row_dict(led.tolist())


__all__ = [
    "N_INFO",
    "N_OUT",
    "PARALLEL_MIN_ROWS",
    "ROW_DIVISOR",
    "ROW_INFO",
    "ROW_LEDGER",
    "ROW_OUT",
    "ROW_P",
    "ROW_S",
    "ROW_SCALE",
    "env_step",
    "env_step_batch",
    "env_step_one",
    "env_step_one_forced",
    "env_step_rows",
    "fill_obs",
    "ledger_dict",
    "new_ledger",
    "row_buffer_size",
]
