"""Steady-state figures of a constant command, as in the paper's Tables 2 and 3.

Runs the jitted kernel from rest through a settling time, then measures over whole
excitation cycles: mean normal force, friction-force rms, x_rms, energy dissipated per
cycle and the dissipated and injected powers. The batched variant evaluates many commands
or parameter sets in parallel (one row each).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import asdict, dataclass

import numpy as np
from numpy.typing import NDArray

from .kernel import advance_batch, new_state
from .layout import N_OUT, N_STATE, O_D_FRIC, O_FF2, O_FN, O_TIME, O_W_EXC, O_W_FRIC, O_W_VISC, O_X2
from .params import DamperParams

#: Settling time before measuring (s): about 8 viscous time constants 2m/c of Table 1.
DEFAULT_SETTLE_TIME = 0.5
#: Whole excitation cycles measured.
DEFAULT_MEASURE_CYCLES = 20


@dataclass(frozen=True)
class SteadyState:
    """Figures over the measurement window (SI units)."""

    command: float  # V or N
    normal_force_mean: float  # N
    friction_force_rms: float  # N
    x_rms: float  # m
    energy_per_cycle: float  # J dissipated in the contact per cycle
    p_dis: float  # W dissipated by friction
    p_inj: float  # W injected by the excitation
    p_visc: float  # W dissipated by the viscous term c
    p_fric_work: float  # W, mean of F_f v (equals p_dis up to the change of bristle energy)

    def as_dict(self) -> dict[str, float]:
        return asdict(self)


def _window_steps(params: DamperParams, settle_time: float, cycles: int) -> tuple[int, int]:
    if settle_time < 0 or not math.isfinite(settle_time):
        raise ValueError(f"settle_time must lie in [0, inf) s, got {settle_time!r}")
    if cycles < 1:
        raise ValueError(f"measure_cycles must be >= 1, got {cycles!r}")
    n_settle = int(round(settle_time / params.dt))
    n_meas = int(round(cycles / params.frequency / params.dt))
    return n_settle, max(n_meas, 1)


def steady_state_batch(
    params: DamperParams | Sequence[DamperParams],
    commands: Sequence[float] | NDArray[np.float64],
    settle_time: float = DEFAULT_SETTLE_TIME,
    measure_cycles: int = DEFAULT_MEASURE_CYCLES,
) -> list[SteadyState]:
    """Steady state for each command (and each parameter set, if a sequence is given), in parallel.

    All parameter sets must share ``dt`` and ``frequency`` (one window for all rows)."""
    plist = [params] if isinstance(params, DamperParams) else list(params)
    u = np.asarray(commands, dtype=np.float64).reshape(-1)
    n = max(len(plist), u.size)
    if len(plist) not in (1, n) or u.size not in (1, n):
        raise ValueError("params and commands must have the same length (or length 1)")
    if len({(p.dt, p.frequency) for p in plist}) != 1:
        raise ValueError("all parameter sets of one batch must share dt and frequency")
    u = np.broadcast_to(u, (n,)).copy()
    pa = np.stack([p.to_array() for p in plist])
    states = np.empty((n, N_STATE))
    for i in range(n):
        states[i] = new_state(pa[0 if len(plist) == 1 else i], u0=u[i])
    out = np.zeros((n, N_OUT))
    n_settle, n_meas = _window_steps(plist[0], settle_time, measure_cycles)
    if n_settle:
        advance_batch(pa, states, u, n_settle, out)
    advance_batch(pa, states, u, n_meas, out)
    res = []
    freq = plist[0].frequency
    for i in range(n):
        o = out[i]
        t = o[O_TIME]
        p_i = plist[0 if len(plist) == 1 else i]
        res.append(
            SteadyState(
                command=float(np.clip(u[i], p_i.u_min, p_i.u_max)),
                normal_force_mean=float(o[O_FN] / t),
                friction_force_rms=float(math.sqrt(o[O_FF2] / t)),
                x_rms=float(math.sqrt(o[O_X2] / t)),
                energy_per_cycle=float(o[O_D_FRIC] / (t * freq)),
                p_dis=float(o[O_D_FRIC] / t),
                p_inj=float(o[O_W_EXC] / t),
                p_visc=float(o[O_W_VISC] / t),
                p_fric_work=float(o[O_W_FRIC] / t),
            )
        )
    return res


def steady_state(
    params: DamperParams,
    command: float,
    settle_time: float = DEFAULT_SETTLE_TIME,
    measure_cycles: int = DEFAULT_MEASURE_CYCLES,
) -> SteadyState:
    """Steady state of one constant command (V for the piezo preset, N for the ideal one)."""
    return steady_state_batch(params, [command], settle_time, measure_cycles)[0]
