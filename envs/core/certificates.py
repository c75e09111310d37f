"""Upper bounds on the steady-state power a friction contact can take out of the oscillator.

The linear part of Eq. (1), ``m x'' + c x' + k x = F cos(w t + phase) - f(t)``, with ``f`` the
friction force on the mass (sign convention of the kernel: the contact dissipates ``f v``),
responds linearly to ``f``: over a period, ``v = v0 - H f`` with ``v0`` the free response and
``H`` the oscillator's velocity receptance, whose symmetric part is positive semi-definite (an
unforced oscillator only dissipates). The power taken by the contact,
``P(f) = <f v0> - <f H f>``, is therefore **concave** in ``f``.

* :func:`passive_ceiling`: ``F^2 / (8 c)`` (W), the impedance-matched load; no device of any
  kind (active, passive, any friction model, LuGre included) takes more in steady state.
* :func:`record_ceiling`: the same argument for a finite record of any force ``f(t)`` (the
  other excitation families), over a measured window ``[t0, T]`` of an episode from stored
  energy ``E0``: ``D_window <= (E0 + int_0^T f^2 / (4 c) dt)``, so the mean contact dissipation
  over the window is at most that divided by ``T - t0``. Proof: the kernel's energy identity
  (:mod:`frictiongym.envs.core.kernel`) gives per substep (or part of one)
  ``dE = h vb (f - c vb) - dD`` with ``vb`` the midpoint velocity and ``f`` the force the
  scheme applies there; ``f vb - c vb^2 <= f^2 / (4 c)`` for every ``vb``, and ``h f(mid)^2 <=
  int f^2`` over the part because ``f`` is linear there and ``f^2`` convex. Summing, with
  ``E(T) >= 0`` (kinetic, spring and bristle energy) and the contact's cumulative dissipation
  up to ``t0`` non-negative (passivity, Coulomb and LuGre), bounds the window's dissipation.
  It holds for **every friction model and every controller**, clairvoyant ones included, and
  for a tone equals ``F^2 / (8 c)`` times ``T / (T - t0)`` (the transient's stored energy may
  be dissipated in the window); it is loose wherever the motion cannot follow ``v = f / (2 c)``.
* :func:`harmonic_active_bound`: a closed-form bound, certified in continuous time, on every
  friction force with ``|f(t)| <= mu_c F_N,max`` (so every **Coulomb** programme, Eq. 6, of any
  timing): the fundamental of such an ``f`` has amplitude ``<= 4 mu_c F_N,max / pi`` (the square
  wave's), higher harmonics of ``f`` only add viscous loss (``v0`` is a pure sinusoid), so
  ``P <= max_{a <= 4 mu_c F_N,max / pi} (a |V0| - a^2 Re H(w)) / 2``.
* :func:`coulomb_qp_bounds`: the same concave problem on a grid of ``n`` equal intervals per
  period with ``f`` constant on each interval (zero-order hold; the periodic response at the
  grid points is computed exactly, so there is no integration error): (a) the *active* QP,
  ``|f_i| <= mu_c F_N,max`` only, is the exact supremum over such piecewise-constant forces
  with bounded magnitude, hence an upper bound on every Coulomb programme whose friction force
  is piecewise constant on that grid; (b) the *semi-active* QP adds passivity per interval,
  ``f_i dx_i >= 0`` (``dx_i`` the displacement over interval i; implied by ``f_i v(t) >= 0``
  on the interval), which for a fixed sign pattern ``s_i = sign(dx_i)`` is a concave QP with
  linear constraints ``0 <= s_i f_i <= mu_c F_N,max``, ``s_i dx_i >= 0``. It is maximized over
  the class of patterns with **exactly two sign changes per period** (one forward and one
  backward stroke, the motion of every steady state observed here; sticking intervals are
  admitted in either sign since ``dx_i = 0`` satisfies both). It bounds the piecewise-constant
  passive forces whose stroke pattern is in that class.

A real Coulomb friction force is piecewise constant only if its velocity reversals fall on
the grid, so the QP values are upper bounds for the grid class and converge to the
continuous-time suprema as ``n`` grows (``coulomb_qp_bounds`` reports ``n``; compare two
``n`` for the discretization trend); the harmonic bound holds without that proviso. None of
these bounds except :func:`passive_ceiling` applies to the LuGre model (Eq. 5), whose sliding
force exceeds ``mu_c F_N`` (stiction ``mu_s``, viscous ``sigma2 v``); its storage certificate is
:func:`frictiongym.envs.core.lugre_bound.lugre_storage_bound`, reported by :func:`scenario_bounds`.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np
from scipy.linalg import expm

from .analytic import power_bound
from .params import DamperParams

#: Default grid of the active QP and of the semi-active pattern search (intervals per period).
ACTIVE_INTERVALS = 96
SEMI_ACTIVE_INTERVALS = 32


def passive_ceiling(params: DamperParams) -> float:
    """``F^2 / (8 c)`` (W): the most power any device on the mass can take out in steady state."""
    return power_bound(params.amplitude, params.damping)


def record_ceiling(
    samples: np.ndarray, control_rate: float, damping: float, measured_from: int, stored_energy: float = 0.0
) -> float:
    """Upper bound (W) on the mean contact dissipation over control steps ``measured_from ..``
    of an episode driven by the piecewise-linear force through ``samples`` (N, one per control
    instant, ``steps + 1`` values) from stored energy ``stored_energy`` (J), for any friction
    model and any controller: ``(E0 + int f^2 / (4 c) dt) / window`` (see the module docstring).
    ``int f^2`` of the interpolant is exact: ``dt (a^2 + a b + b^2) / 3`` per step."""
    f = np.asarray(samples, dtype=np.float64)
    steps = f.size - 1
    if f.ndim != 1 or steps < 1 or not np.all(np.isfinite(f)):
        raise ValueError(f"samples must be a finite 1-D array of at least 2 forces (N), got shape {f.shape}")
    if not (isinstance(measured_from, (int, np.integer)) and 0 <= measured_from < steps):
        raise ValueError(f"measured_from must be an integer in [0, {steps}), got {measured_from!r}")
    if not (math.isfinite(control_rate) and control_rate > 0):
        raise ValueError(f"control_rate must lie in (0, inf) Hz, got {control_rate!r}")
    if not (math.isfinite(stored_energy) and stored_energy >= 0):
        raise ValueError(f"stored_energy must lie in [0, inf) J, got {stored_energy!r}")
    if not damping > 0:
        return math.inf  # an undamped oscillator: no finite bound of this kind
    dt = 1.0 / control_rate
    a, b = f[:-1], f[1:]
    injected = float(np.sum(a * a + a * b + b * b)) * dt / 3.0 / (4.0 * damping)
    return (stored_energy + injected) / ((steps - measured_from) * dt)


def tone_window_ceiling(params: DamperParams, t0: float, t1: float) -> float:
    """The most any controller can score (W, the measured score of
    :func:`~frictiongym.envs.rollout.window_score`) over the window ``[t0, t1]`` (s) of a tone
    ``F cos(w t + phase)``: ``(1 / (4c)) int_{t0}^{t1} F^2 cos^2(w t + phase) dt / (t1 - t0)``,
    which over whole periods is ``F^2 / (8c)`` (the argument of :func:`record_ceiling` with the
    window's stored-energy drop charged)."""
    if not (math.isfinite(t0) and math.isfinite(t1) and 0 <= t0 < t1):
        raise ValueError(f"the window must satisfy 0 <= t0 < t1 (s), got [{t0!r}, {t1!r}]")
    if not params.damping > 0:
        return math.inf
    w, ph = params.omega, params.phase
    integral = 0.5 * (t1 - t0) + (math.sin(2 * (w * t1 + ph)) - math.sin(2 * (w * t0 + ph))) / (4 * w)
    return params.amplitude**2 * integral / (4 * params.damping) / (t1 - t0)


def _receptance(params: DamperParams) -> complex:
    """Velocity per force on the mass at the excitation frequency, ``j w / (k - m w^2 + j c w)`` (m/s/N)."""
    w = params.omega
    return 1j * w / (params.stiffness - params.mass * w * w + 1j * params.damping * w)


def harmonic_active_bound(params: DamperParams) -> float:
    """The continuous-time bound (W) on every friction force with ``|f| <= mu_c F_N,max``
    (module docstring); equal to ``F^2/(8c)`` when ``4 mu_c F_N,max / pi`` suffices to match."""
    h = _receptance(params)
    v0 = abs(h) * params.amplitude
    g = h.real
    a_max = 4.0 * params.mu_c * params.normal_force_max / math.pi
    if g <= 0.0:
        return 0.5 * a_max * v0
    a = min(a_max, v0 / (2.0 * g))
    return 0.5 * (a * v0 - a * a * g)


def _zoh_problem(params: DamperParams, n: int) -> tuple[np.ndarray, np.ndarray, float]:
    """``(g0, G, T)``: displacements over the ``n`` intervals of a period, ``dx = g0 + G f``,
    for a piecewise-constant friction force ``f`` (exact zero-order-hold periodic response)."""
    m, k, c = params.mass, params.stiffness, params.damping
    period = 1.0 / params.frequency
    h = period / n
    a = np.array([[0.0, 1.0], [-k / m, -c / m]])
    big = np.zeros((3, 3))
    big[:2, :2] = a * h
    big[:2, 2] = np.array([0.0, -1.0 / m]) * h  # the friction force acts as -f on the mass
    e = expm(big)
    phi, gam = e[:2, :2], e[:2, 2]
    phi_n = np.linalg.matrix_power(phi, n)
    s = np.linalg.solve(np.eye(2) - phi_n, np.linalg.matrix_power(phi, n - 1) @ gam)  # state at t_0, unit f_0
    xs = np.empty(n + 1)
    state = s
    xs[0] = state[0]
    state = phi @ state + gam
    for i in range(1, n + 1):
        xs[i] = state[0]
        state = phi @ state
    # xs[i]: x(t_i) for a unit force on interval 0 (xs[n] = xs[0] by periodicity)
    col = xs[1:] - xs[:-1]  # dx_i for a unit force on interval 0
    idx = (np.arange(n)[:, None] - np.arange(n)[None, :]) % n
    g_mat = col[idx]  # circulant: dx_i = sum_j col[i - j] f_j
    t = np.arange(n + 1) * h
    x0 = (
        params.amplitude
        * np.exp(1j * (params.omega * t + params.phase))
        / (k - m * params.omega**2 + 1j * c * params.omega)
    ).real
    return x0[1:] - x0[:-1], g_mat, period


def _maximize(
    g0: np.ndarray, g_mat: np.ndarray, period: float, lo: np.ndarray, hi: np.ndarray, sign: np.ndarray | None
) -> float:
    """Maximize ``f . (g0 + G f) / T`` over the box ``lo <= f <= hi`` (and, with ``sign``,
    ``sign * (g0 + G f) >= 0``) with the interior-point QP solver Clarabel (Goulart & Chen,
    "Clarabel: an interior-point solver for conic programs with quadratic objectives",
    arXiv:2405.12762); -inf where the constraints are infeasible."""
    import clarabel
    from scipy import sparse

    n = g0.size
    p_mat = sparse.csc_matrix(np.triu(-(g_mat + g_mat.T) / period))
    q = -g0 / period
    eye = np.eye(n)
    blocks = [eye, -eye]
    rhs = [hi, -lo]
    if sign is not None:
        blocks.append(-sign[:, None] * g_mat)
        rhs.append(sign * g0)
    a_mat = sparse.csc_matrix(np.vstack(blocks))
    b = np.concatenate(rhs)
    settings = clarabel.DefaultSettings()
    settings.verbose = False
    solver = clarabel.DefaultSolver(p_mat, q, a_mat, b, [clarabel.NonnegativeConeT(b.size)], settings)
    sol = solver.solve()
    if str(sol.status) not in ("Solved", "AlmostSolved"):
        return -math.inf
    f = np.clip(np.asarray(sol.x), lo, hi)
    return float(f @ (g0 + g_mat @ f)) / period


@dataclass(frozen=True)
class CoulombBounds:
    """Bounds (W) of one Coulomb scenario; see the module docstring for what each bounds."""

    passive_ceiling: float
    harmonic_active_bound: float
    active_qp: float
    active_intervals: int
    semi_active_qp: float
    semi_active_intervals: int
    semi_active_patterns: int
    semi_active_best_pattern: list[int]  # (first interval of the forward stroke, its length)
    pattern_class: str = "exactly two velocity sign changes per period"

    def as_dict(self) -> dict[str, Any]:
        return asdict(self)


def coulomb_qp_bounds(
    params: DamperParams, active_intervals: int = ACTIVE_INTERVALS, semi_active_intervals: int = SEMI_ACTIVE_INTERVALS
) -> CoulombBounds:
    """The bounds of the module docstring for a Coulomb scenario (``friction_model="coulomb"``)."""
    if params.friction_model != "coulomb":
        raise ValueError(
            f"friction_model must be 'coulomb' for the QP bounds (Coulomb model only), got {params.friction_model!r}"
        )
    for name, value in (("active_intervals", active_intervals), ("semi_active_intervals", semi_active_intervals)):
        if not (isinstance(value, int) and not isinstance(value, bool) and value >= 4):
            raise ValueError(f"{name} must be an integer >= 4, got {value!r}")
    fmax = params.mu_c * params.normal_force_max
    g0, g_mat, period = _zoh_problem(params, active_intervals)
    n = active_intervals
    active = _maximize(g0, g_mat, period, np.full(n, -fmax), np.full(n, fmax), None)
    n = semi_active_intervals
    g0, g_mat, period = _zoh_problem(params, n)
    best, best_pat, count = -math.inf, [0, 0], 0
    for first in range(n):
        for length in range(1, n):
            sign = np.where((np.arange(n) - first) % n < length, 1.0, -1.0)
            lo = np.where(sign > 0, 0.0, -fmax)
            hi = np.where(sign > 0, fmax, 0.0)
            power = _maximize(g0, g_mat, period, lo, hi, sign)
            count += 1
            if power > best:
                best, best_pat = power, [first, length]
    return CoulombBounds(
        passive_ceiling=passive_ceiling(params),
        harmonic_active_bound=harmonic_active_bound(params),
        active_qp=active,
        active_intervals=active_intervals,
        semi_active_qp=best,
        semi_active_intervals=semi_active_intervals,
        semi_active_patterns=count,
        semi_active_best_pattern=best_pat,
    )


def certified_bound(params: DamperParams) -> tuple[float, str]:
    """The tightest **proved** upper bound (W) on the steady-state power of the scenario's
    contact and its name: for the Coulomb model (every friction force with
    ``|f| <= mu_c F_N,max``) :func:`harmonic_active_bound`, otherwise (LuGre, whose sliding force
    exceeds ``mu_c F_N`` through stiction, the viscous term and the bristle release)
    :func:`passive_ceiling`. The QP values of :func:`coulomb_qp_bounds` are not in it: they
    bound classes of piecewise-constant forces on a grid, not the simulated model."""
    if params.friction_model == "coulomb":
        return min(harmonic_active_bound(params), passive_ceiling(params)), "harmonic_active_bound"
    return passive_ceiling(params), "passive_ceiling"


def scenario_bounds(params: DamperParams, quick: bool = False) -> dict[str, Any]:
    """Every bound that applies to the scenario: ``bound`` (the tightest proved one,
    :func:`certified_bound`, named in ``bound_name``), the passive ceiling always, for
    ``friction_model="coulomb"`` only the Coulomb values (with ``quick``: coarser grids; the QPs
    bound grid classes of piecewise-constant forces, see the module docstring), and for LuGre
    the storage certificate of :mod:`frictiongym.envs.core.lugre_bound` (an SDP of about a
    minute on 2 cores, skipped with ``quick``; None where the steady state does not repeat within
    its substep cap) as ``conditional_bound`` (W), named in ``conditional_bound_name``: it is
    proved for every trajectory that keeps the kernel property (K) of that module
    (``conditional_bound_assumption``), which the kernel breaks at high speed (near
    resonance), so it is not ``bound``."""
    value, name = certified_bound(params)
    out: dict[str, Any] = {
        "bound": value,
        "bound_name": name,
        "passive_ceiling": passive_ceiling(params),
        "friction_model": params.friction_model,
    }
    if params.friction_model == "coulomb":
        b = coulomb_qp_bounds(params, *((48, 16) if quick else (ACTIVE_INTERVALS, SEMI_ACTIVE_INTERVALS)))
        out.update(b.as_dict())
    elif not quick:
        from .lugre_bound import lugre_storage_bound

        lugre = lugre_storage_bound(params)
        out["lugre_storage_bound"] = None if lugre is None else lugre.as_dict()
        if lugre is not None and lugre.residual_w >= 0.0 and lugre.bound_w < value:
            out.update(
                conditional_bound=lugre.bound_w,
                conditional_bound_name="lugre_storage_bound",
                conditional_bound_assumption=lugre.assumption,
            )
    return out


__all__ = [
    "CoulombBounds",
    "certified_bound",
    "coulomb_qp_bounds",
    "harmonic_active_bound",
    "passive_ceiling",
    "record_ceiling",
    "scenario_bounds",
    "tone_window_ceiling",
]
