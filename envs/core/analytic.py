"""Harmonic-balance model of Section 3.3 (Coulomb friction, first harmonic, c neglected).

Equation numbers refer to the seed paper. All inputs and outputs in SI units; ``omega`` in
rad/s. Where the model has no sliding solution (``a >= F``: the friction force is at least the
excitation, the mass sticks, Section 3.3.1), the paper's reading is returned: X = 0 and no
power dissipated, never NaN.

For comparison: the best constant *viscous* damper (c included) and the absolute bound
F^2/(8c) on the power any device can take out of the mass (the power balance
P_device = F v_1/2 cos(phi) - c v_1^2/2 is largest at v_1 = F/(2c)).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .params import DamperParams


def receptance_magnitude(omega: float, mass: float, stiffness: float, damping: float = 0.0) -> float:
    """|H(j omega)| of Eq. (3) in m/N. With ``damping=0`` this is the paper's
    (1/k)/|1 - (omega/omega_n)^2| used in Eq. (9), infinite at resonance."""
    re = stiffness - mass * omega * omega
    im = damping * omega
    mag = math.hypot(re, im)
    return math.inf if mag == 0.0 else 1.0 / mag


def friction_parameter(mu: float, normal_force: float) -> float:
    """a = 4 mu F_N / pi (N), the first-harmonic amplitude of the Coulomb force (Eq. 7)."""
    return 4.0 * mu * max(normal_force, 0.0) / math.pi


def displacement_amplitude(force_amplitude: float, a: float, omega: float, mass: float, stiffness: float) -> float:
    """X (m), Eq. (9): F sqrt(1 - (a/F)^2) |H(j omega)|; 0 when a >= F (sticking)."""
    if force_amplitude <= 0.0 or a >= force_amplitude:
        return 0.0
    return force_amplitude * math.sqrt(1.0 - (a / force_amplitude) ** 2) * receptance_magnitude(omega, mass, stiffness)


def phase_shift(force_amplitude: float, a: float, omega: float, mass: float, stiffness: float) -> float:
    """gamma (rad), Eq. (10): tan^-1( a/X (1/k)/(1 - (omega/omega_n)^2) ); pi/2 (sign of the
    stiffness line) when the mass sticks."""
    x = displacement_amplitude(force_amplitude, a, omega, mass, stiffness)
    denom = 1.0 - omega * omega * mass / stiffness
    if x == 0.0:
        return math.copysign(math.pi / 2.0, denom) if a > 0 else 0.0
    return math.atan(a / x / stiffness / denom)


def dissipated_power(force_amplitude: float, a: float, omega: float, mass: float, stiffness: float) -> float:
    """P_dis (W), Eq. (12)-(13): a F (omega/2) sqrt(1 - (a/F)^2) |H(j omega)|; 0 if a >= F."""
    return 0.5 * a * omega * displacement_amplitude(force_amplitude, a, omega, mass, stiffness)


def optimal_friction_parameter(force_amplitude: float) -> float:
    """a_opt = F / sqrt(2) (N), Eq. (14)."""
    return force_amplitude / math.sqrt(2.0)


def max_dissipated_power(force_amplitude: float, omega: float, mass: float, stiffness: float) -> float:
    """P_dis,max = omega F^2 |H(j omega)| / 4 (W), Eq. (16)."""
    return 0.25 * omega * force_amplitude**2 * receptance_magnitude(omega, mass, stiffness)


def optimal_normal_force(force_amplitude: float, mu: float) -> float:
    """F_N,opt = pi F / (4 sqrt(2) mu) (N), Section 5 (from Eq. 14 and a = 4 mu F_N / pi)."""
    return math.pi * force_amplitude / (4.0 * math.sqrt(2.0) * mu)


def sticking_normal_force(force_amplitude: float, mu: float) -> float:
    """F_N above which the harmonic-balance model predicts no relative motion, pi F/(4 mu) (N)."""
    return math.pi * force_amplitude / (4.0 * mu)


def best_viscous_damper(
    force_amplitude: float, omega: float, mass: float, stiffness: float, damping: float
) -> tuple[float, float]:
    """The constant extra viscous coefficient c_d >= 0 (N s/m) that maximizes the power it
    dissipates (the structural damping c included), and that power (W).

    P(c_d) = c_d omega^2 X^2 / 2 with X = F / |k - m omega^2 + j (c + c_d) omega|; maximal at
    c_d = sqrt((k - m omega^2)^2 / omega^2 + c^2).
    """
    re = stiffness - mass * omega * omega
    c_opt = math.sqrt((re / omega) ** 2 + damping**2)
    x = force_amplitude / math.hypot(re, (damping + c_opt) * omega)
    return c_opt, 0.5 * c_opt * omega * omega * x * x


def power_bound(force_amplitude: float, damping: float) -> float:
    """F^2 / (8 c) (W): the most power any device on the mass can take out in steady state."""
    return math.inf if damping <= 0.0 else force_amplitude**2 / (8.0 * damping)


@dataclass(frozen=True)
class AnalyticOptimum:
    """The constant optimum of Section 3.3 for one scenario."""

    a_opt: float  # N, Eq. (14)
    normal_force: float  # N, F_N,opt
    command: float  # V (piezo) or N (ideal) giving F_N,opt through Eq. (24), clipped to range
    command_unclipped: float
    clipped: bool  # True when F_N,opt lies outside the actuator range
    power: float  # W, Eq. (16)
    x_amplitude: float  # m, Eq. (9) at a_opt
    sticking_normal_force: float  # N
    viscous_damping: float  # N s/m, best constant viscous damper
    viscous_power: float  # W
    power_bound: float  # W, F^2/(8c)


def analytic_optimum(params: DamperParams) -> AnalyticOptimum:
    """Evaluate Eq. (9), (14)-(16) and (24) for ``params`` (mu = ``params.mu_c``)."""
    f = params.amplitude
    w = params.omega
    fn_opt = optimal_normal_force(f, params.mu_c)
    u_raw = params.command_for_normal_force(fn_opt)
    u = float(np.clip(u_raw, params.u_min, params.u_max))
    a_opt = optimal_friction_parameter(f)
    c_v, p_v = best_viscous_damper(f, w, params.mass, params.stiffness, params.damping)
    return AnalyticOptimum(
        a_opt=a_opt,
        normal_force=fn_opt,
        command=u,
        command_unclipped=float(u_raw),
        clipped=bool(u != u_raw),
        power=max_dissipated_power(f, w, params.mass, params.stiffness),
        x_amplitude=displacement_amplitude(f, a_opt, w, params.mass, params.stiffness),
        sticking_normal_force=sticking_normal_force(f, params.mu_c),
        viscous_damping=c_v,
        viscous_power=p_v,
        power_bound=power_bound(f, params.damping),
    )


def analytic_power_at_normal_force(params: DamperParams, normal_force: float) -> float:
    """P_dis (W) of Eq. (13) at a constant ``normal_force`` (N) for ``params``."""
    a = friction_parameter(params.mu_c, normal_force)
    return dissipated_power(params.amplitude, a, params.omega, params.mass, params.stiffness)
