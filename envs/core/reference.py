"""Independent reference solution with SciPy ``solve_ivp`` (tight tolerances).

The continuous equations (Eq. 1 with LuGre Eq. 5a-5c) are written here a second time, on
purpose: this module is the check of the jitted kernel, so it shares none of its numerics.
Only a constant normal force is supported (the scenarios of the convergence study).
The LuGre state is ``(x, v, z, W_fric, int x^2 dt)``, the last two being quadratures; the
Coulomb law (Eq. 6) has its own event-driven reference, :func:`coulomb_reference_window`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit
from numpy.typing import NDArray
from scipy.integrate import solve_ivp

from .params import DamperParams


@njit(cache=True)
def _rhs(
    t: float,
    y: NDArray[np.float64],
    m: float,
    k: float,
    c: float,
    w: float,
    famp: float,
    phase: float,
    fn: float,
    muc: float,
    mus: float,
    vs: float,
    s0: float,
    s1: float,
    s2: float,
    vd: float,
) -> NDArray[np.float64]:
    x, v, z = y[0], y[1], y[2]
    g = (muc + (mus - muc) * math.exp(-((v / vs) ** 2))) / s0
    zdot = v - abs(v) * z / g
    s1v = s1 if math.isinf(vd) else s1 * math.exp(-((v / vd) ** 2))
    ff = fn * (s0 * z + s1v * zdot + s2 * v) if fn > 0.0 else 0.0
    acc = (famp * math.cos(w * t + phase) - c * v - k * x - ff) / m
    out = np.empty(5)
    out[0] = v
    out[1] = acc
    out[2] = zdot
    out[3] = ff * v
    out[4] = x * x
    return out


@njit(cache=True)
def _jac(
    t: float,
    y: NDArray[np.float64],
    m: float,
    k: float,
    c: float,
    w: float,
    famp: float,
    phase: float,
    fn: float,
    muc: float,
    mus: float,
    vs: float,
    s0: float,
    s1: float,
    s2: float,
    vd: float,
) -> NDArray[np.float64]:
    """Analytic Jacobian of :func:`_rhs` (d/dv |v| = sign(v), 0 at v = 0).

    Given to Radau so that it does not difference numerically: the quadrature columns
    (W_fric, int x^2) are identically zero, which makes SciPy's ``num_jac`` grow its
    increment factor until it overflows (RuntimeWarning), and each numerical Jacobian
    costs six right-hand-side calls."""
    x, v, z = y[0], y[1], y[2]
    e = math.exp(-((v / vs) ** 2))
    g = (muc + (mus - muc) * e) / s0
    dg = (mus - muc) / s0 * e * (-2.0 * v / (vs * vs))
    av = abs(v)
    sgn = 1.0 if v > 0.0 else (-1.0 if v < 0.0 else 0.0)
    zdot = v - av * z / g
    dzd_dv = 1.0 - sgn * z / g + av * z * dg / (g * g)
    dzd_dz = -av / g
    if math.isinf(vd):
        s1v = s1
        ds1 = 0.0
    else:
        s1v = s1 * math.exp(-((v / vd) ** 2))
        ds1 = -2.0 * v / (vd * vd) * s1v
    jac = np.zeros((5, 5))
    if fn > 0.0:
        ff = fn * (s0 * z + s1v * zdot + s2 * v)
        dff_dv = fn * (ds1 * zdot + s1v * dzd_dv + s2)
        dff_dz = fn * (s0 + s1v * dzd_dz)
    else:
        ff = 0.0
        dff_dv = 0.0
        dff_dz = 0.0
    jac[0, 1] = 1.0
    jac[1, 0] = -k / m
    jac[1, 1] = -(c + dff_dv) / m
    jac[1, 2] = -dff_dz / m
    jac[2, 1] = dzd_dv
    jac[2, 2] = dzd_dz
    jac[3, 1] = dff_dv * v + ff
    jac[3, 2] = dff_dz * v
    jac[4, 0] = 2.0 * x
    return jac


@dataclass(frozen=True)
class ReferenceResult:
    """Figures over the measurement window ``[t_start, t_end]``."""

    energy_per_cycle: float  # friction work per excitation cycle, J
    x_rms: float  # m
    state_end: NDArray[np.float64]  # (x, v, z) at t_end
    nfev: int


def reference_window(
    params: DamperParams,
    normal_force: float,
    t_start: float,
    t_end: float,
    method: str = "Radau",
    rtol: float = 1e-10,
    atol_scale: float = 1e-6,
    analytic_jacobian: bool = True,
    jit: bool = True,
) -> ReferenceResult:
    """Integrate from rest with the constant ``normal_force`` (N) and return the figures over
    ``[t_start, t_end]`` (friction work per cycle, x_rms). ``atol_scale`` times the natural scale
    of each state component gives its absolute tolerance. ``analytic_jacobian=False`` lets the
    implicit methods difference their own Jacobian; ``jit=False`` evaluates the right-hand side
    (and Jacobian) as plain Python (the benchmark's naive baseline)."""
    if params.friction_model != "lugre":
        raise ValueError("reference_window supports friction_model='lugre' only")
    p = params
    args = (
        p.mass,
        p.stiffness,
        p.damping,
        p.omega,
        p.amplitude,
        p.phase,
        float(normal_force),
        p.mu_c,
        p.mu_s,
        p.v_s,
        p.sigma0,
        p.sigma1,
        p.sigma2,
        p.v_d,
    )
    x_scale = max(p.amplitude, 1.0) / p.stiffness * 0.1
    v_scale = x_scale * p.omega
    z_scale = p.mu_c / p.sigma0
    atol = atol_scale * np.array([x_scale, v_scale, z_scale, 1e-3, x_scale**2 * 1e-3])
    atol = np.minimum(atol, rtol * np.array([x_scale, v_scale, z_scale, 1.0, x_scale**2]))

    rhs_fn = _rhs if jit else _rhs.py_func
    jac_fn = _jac if jit else _jac.py_func

    def f(t: float, y: NDArray[np.float64]) -> NDArray[np.float64]:
        return rhs_fn(t, y, *args)

    def jac(t: float, y: NDArray[np.float64]) -> NDArray[np.float64]:
        return jac_fn(t, y, *args)

    # The explicit methods reject jac; the implicit ones (and LSODA's stiff mode) use it.
    extra = {"jac": jac} if analytic_jacobian and method in ("Radau", "BDF", "LSODA") else {}
    y0 = np.zeros(5)
    first = solve_ivp(f, (0.0, t_start), y0, method=method, rtol=rtol, atol=atol, **extra)
    if not first.success:  # pragma: no cover - reported, not expected
        raise RuntimeError(first.message)
    y1 = first.y[:, -1].copy()
    y1[3:] = 0.0
    second = solve_ivp(f, (t_start, t_end), y1, method=method, rtol=rtol, atol=atol, **extra)
    if not second.success:  # pragma: no cover
        raise RuntimeError(second.message)
    y2 = second.y[:, -1]
    duration = t_end - t_start
    cycles = duration * p.frequency
    return ReferenceResult(
        energy_per_cycle=float(y2[3] / cycles),
        x_rms=float(math.sqrt(y2[4] / duration)),
        state_end=y2[:3].copy(),
        nfev=int(first.nfev + second.nfev),
    )


def _coulomb_segments(
    p: DamperParams,
    fc: float,
    t0: float,
    t1: float,
    y0: NDArray[np.float64],
    direction: float,
    rtol: float,
    atol: NDArray[np.float64],
) -> tuple[NDArray[np.float64], float, int]:
    """Event-driven solution of Eq. (1) with Eq. (6) from ``t0`` to ``t1``.

    ``y = (x, v, W_fric, int x^2 dt)``; ``direction`` is the sign of the sliding velocity, 0
    while stuck. Sliding phases integrate the smooth ODE with ``-direction*fc`` until v = 0
    (event); stick phases hold x until |F_exc - k x| reaches ``fc`` (event). At every stop the
    static balance decides between stick and reversal. Returns the end state, the direction
    there and the number of right-hand-side calls."""
    m, k, c, w, famp, phase = p.mass, p.stiffness, p.damping, p.omega, p.amplitude, p.phase
    max_step = 0.02 / p.frequency  # events are located within steps; this resolves every crossing
    # A stop is detected at v = -direction*v_tol rather than at v = 0, so that a phase that starts
    # at rest always makes progress (no event at its first instant).
    v_tol = 1e-12 * max(p.amplitude, 1.0) / p.stiffness * p.omega
    t = t0
    y = y0.copy()
    nfev = 0
    for _ in range(1_000_000):
        if t >= t1:
            break
        if direction == 0.0:
            x_hold = y[0]

            def held(tt: float, yy: NDArray[np.float64], x_hold: float = x_hold) -> NDArray[np.float64]:
                return np.array([0.0, 0.0, 0.0, x_hold * x_hold])

            def breakaway(tt: float, yy: NDArray[np.float64], x_hold: float = x_hold) -> float:
                return abs(famp * math.cos(w * tt + phase) - k * x_hold) - fc

            breakaway.terminal = True  # type: ignore[attr-defined]
            breakaway.direction = 1.0  # type: ignore[attr-defined]
            b = famp * math.cos(w * t + phase) - k * x_hold
            if abs(b) > fc:
                direction = math.copysign(1.0, b)
                continue
            sol = solve_ivp(
                held, (t, t1), y, method="DOP853", rtol=rtol, atol=atol, events=breakaway, max_step=max_step
            )
        else:
            sdir = direction

            def sliding(tt: float, yy: NDArray[np.float64], sdir: float = sdir) -> NDArray[np.float64]:
                acc = (famp * math.cos(w * tt + phase) - c * yy[1] - k * yy[0] - sdir * fc) / m
                return np.array([yy[1], acc, sdir * fc * yy[1], yy[0] * yy[0]])

            def stop(tt: float, yy: NDArray[np.float64], sdir: float = sdir) -> float:
                return float(yy[1] + sdir * v_tol)

            stop.terminal = True  # type: ignore[attr-defined]
            stop.direction = -sdir  # type: ignore[attr-defined]
            sol = solve_ivp(sliding, (t, t1), y, method="DOP853", rtol=rtol, atol=atol, events=stop, max_step=max_step)
        if not sol.success:  # pragma: no cover - reported, not expected
            raise RuntimeError(sol.message)
        nfev += sol.nfev
        t = float(sol.t[-1])
        y = sol.y[:, -1].copy()
        if sol.status == 1:  # an event ended the phase
            y[1] = 0.0
            b = famp * math.cos(w * t + phase) - k * y[0]
            if direction == 0.0:  # breakaway: |b| reached fc from below
                direction = math.copysign(1.0, b)
            else:  # a stop: the static balance decides between stick and reversal
                direction = 0.0 if abs(b) <= fc else math.copysign(1.0, b)
    else:  # pragma: no cover
        raise RuntimeError("too many stick/slip events")
    return y, direction, nfev


def coulomb_reference_window(
    params: DamperParams, normal_force: float, t_start: float, t_end: float, rtol: float = 1e-12
) -> ReferenceResult:
    """Event-driven reference for the Coulomb law Eq. (6) (stick while |F_exc - k x| <= mu F_N),
    from rest with the constant ``normal_force`` (N): friction work per cycle and x_rms over
    ``[t_start, t_end]``. Each smooth phase is integrated with DOP853 at ``rtol``."""
    p = params
    fc = p.mu_c * max(float(normal_force), 0.0)
    x_scale = max(p.amplitude, 1.0) / p.stiffness * 0.1
    atol = rtol * np.array([x_scale, x_scale * p.omega, 1.0, x_scale**2])
    y1, direction, n1 = _coulomb_segments(p, fc, 0.0, t_start, np.zeros(4), 0.0, rtol, atol)
    y1[2:] = 0.0
    y2, _, n2 = _coulomb_segments(p, fc, t_start, t_end, y1, direction, rtol, atol)
    duration = t_end - t_start
    return ReferenceResult(
        energy_per_cycle=float(y2[2] / (duration * p.frequency)),
        x_rms=float(math.sqrt(y2[3] / duration)),
        state_end=np.array([y2[0], y2[1], 0.0]),
        nfev=n1 + n2,
    )


def kernel_window(params: DamperParams, normal_force: float, t_start: float, t_end: float) -> tuple[float, float]:
    """The same figures from the jitted kernel at ``params.dt``: (energy per cycle J, x_rms m)."""
    from .kernel import advance, new_state
    from .layout import N_OUT, O_W_FRIC, O_X2

    pa = params.to_array()
    u = params.command_for_normal_force(normal_force)
    s = new_state(pa, u0=u)
    out = np.zeros(N_OUT)
    n1 = int(round(t_start / params.dt))
    n2 = int(round((t_end - t_start) / params.dt))
    if abs(n1 * params.dt - t_start) > 1e-9 or abs(n2 * params.dt - (t_end - t_start)) > 1e-9:
        raise ValueError("t_start and t_end must be multiples of dt")
    advance(pa, s, u, n1, out)
    advance(pa, s, u, n2, out)
    duration = t_end - t_start
    return float(out[O_W_FRIC] / (duration * params.frequency)), float(math.sqrt(out[O_X2] / duration))
