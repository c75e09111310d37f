"""Clipped-optimal control: track the power-matched linear force as far as friction can.

Two versions differ only in the friction law they invert: :class:`ClippedOptimalAgent`
(``clipped-optimal``) divides the desired force by the Coulomb coefficient ``mu_c`` (Eq. 6),
:class:`LuGreClippedOptimalAgent` (``clipped-optimal-lugre``) by the steady sliding force per
unit normal force of the model actually simulated (:func:`sliding_coefficient`).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from ..envs.core.params import DamperParams
from ..envs.spaces import unscale
from .tunable import TunableLaw
from .tuning import Axis

#: Search ranges: k_d within +-STIFFNESS_RANGE times max(|m w^2 - k|, k); c_d on a log axis
#: from c/10 (or 1e-3 N s/m) to DAMPING_RANGE times max(c, the best viscous damper).
STIFFNESS_RANGE = 3.0
DAMPING_RANGE = 10.0


def sliding_coefficient(params: DamperParams, v: np.ndarray) -> np.ndarray:
    """Steady sliding friction force per unit normal force at velocity ``v`` (m/s), dimensionless.

    LuGre (Eq. 5 with dz/dt = 0, Canudas de Wit et al. 1995): ``g(v) + sigma2 |v|`` with the
    Stribeck curve ``g(v) = mu_c + (mu_s - mu_c) exp(-(v/v_s)^2)`` (Eq. 5c, normalized by F_N);
    Coulomb (Eq. 6): ``mu_c``."""
    v = np.asarray(v, dtype=np.float64)
    if params.friction_model == "coulomb":
        return np.full_like(v, params.mu_c)
    q = np.minimum((v / params.v_s) ** 2, 700.0)
    return params.mu_c + (params.mu_s - params.mu_c) * np.exp(-q) + params.sigma2 * np.abs(v)


def matched_gains(params: DamperParams) -> tuple[float, float]:
    """``(k_d, c_d)`` of the active force that takes the most power out of the mass: the
    complex-conjugate (impedance-matched) load, ``k_d = m omega^2 - k`` (tunes the mass to
    resonance at the excitation frequency) and ``c_d = c`` (matches its damping). It absorbs
    ``F^2 / (8 c)``, the bound of :func:`~frictiongym.envs.core.analytic.power_bound`."""
    return params.mass * params.omega**2 - params.stiffness, params.damping


class ClippedOptimalAgent(TunableLaw):
    """Clipped-optimal semi-active control (Dyke, Spencer, Sain & Carlson, "Modeling and
    control of magnetorheological dampers for seismic response reduction", Smart Mater.
    Struct. 5 (1996) 565-575) with a friction device.

    An ideal linear controller would apply the force ``f_d = -(k_d x + c_d v)`` on the mass.
    For harmonic forcing the optimal one (largest absorbed power, the maximum power transfer
    theorem: the load is the complex conjugate of the oscillator's impedance; Falnes, *Ocean
    Waves and Oscillating Systems*, Cambridge 2002, ch. 3) has the gains of
    :func:`matched_gains`. Friction can only apply forces that oppose v, of size up to
    ``mu F_N,max``; the semi-active device tracks ``f_d`` where that is possible and
    releases otherwise:

        F_N = |f_d| / mu   if f_d v < 0      (clipped to the actuator's range)
        F_N = F_N,min      otherwise

    With ``c_d = 0`` this is a proportional version of the switching law (force ~ |x| while
    x v > 0); with ``k_d = 0`` a viscous ``f_d = -c_d v``, the |v| law of
    :class:`~frictiongym.agents.lyapunov.LyapunovAgent`.

    Gains: ``k_d`` (N/m), ``c_d`` (N s/m); untuned defaults :func:`matched_gains`, tuned on the
    simulator within the ranges above. An excitation other than the single tone has no matched
    load: the law (track ``f_d``) stays, its default becomes ``k_d = 0``, ``c_d = sqrt(k m)``
    (a viscous target of damping ratio 1/2), and the search box ``k_d`` within
    +-STIFFNESS_RANGE k, ``c_d`` on a log axis up to DAMPING_RANGE max(c, sqrt(k m)).

    This version inverts the Coulomb law (``mu_c`` only). With the LuGre model the sliding
    force is larger (viscous ``sigma2 |v|``, Stribeck), so it over-brakes at high velocity:
    near resonance it loses ~14 % against :class:`LuGreClippedOptimalAgent`.
    """

    name = "clipped-optimal"
    gain_names = ("k_d", "c_d")
    gain_units = {"k_d": "N/m", "c_d": "N s/m"}

    @classmethod
    def law(cls, params: DamperParams, obs: np.ndarray, gains: Mapping[str, Any], state: Any) -> tuple[np.ndarray, Any]:
        x = unscale(obs, "x")
        v = unscale(obs, "v")
        f_d = -(gains["k_d"] * x + gains["c_d"] * v)
        f_low = max(params.normal_force_min, 0.0)
        f_n = np.where(f_d * v < 0.0, np.abs(f_d) / cls.friction_coefficient(params, v), f_low)
        u = np.clip(params.command_for_normal_force(f_n), params.u_min, params.u_max)  # type: ignore[arg-type]  # (affine; takes arrays)
        return u, state

    @classmethod
    def friction_coefficient(cls, params: DamperParams, v: np.ndarray) -> np.ndarray | float:
        """Friction force per unit normal force assumed by the law: ``mu_c`` (Coulomb, Eq. 6)."""
        return params.mu_c

    @classmethod
    def default_gains(cls, params: DamperParams) -> dict[str, Any]:
        k_d, c_d = matched_gains(params)
        return {"k_d": k_d, "c_d": c_d}

    @classmethod
    def axes(cls, params: DamperParams) -> list[Axis]:
        from ..envs.core.analytic import best_viscous_damper

        k_ref = max(abs(params.mass * params.omega**2 - params.stiffness), params.stiffness)
        c_opt, _ = best_viscous_damper(params.amplitude, params.omega, params.mass, params.stiffness, params.damping)
        c_lo = max(params.damping / 10.0, 1e-3)
        c_hi = DAMPING_RANGE * max(params.damping, c_opt, 10.0 * c_lo)
        return [Axis("k_d", -STIFFNESS_RANGE * k_ref, STIFFNESS_RANGE * k_ref), Axis("c_d", c_lo, c_hi, log=True)]

    @classmethod
    def broadband_default_gains(cls, params: DamperParams) -> dict[str, Any]:
        # no tone, no matched load: a viscous target of damping ratio 1/2
        return {"k_d": 0.0, "c_d": math.sqrt(params.stiffness * params.mass)}

    @classmethod
    def broadband_axes(cls, params: DamperParams) -> list[Axis]:
        c_lo = max(params.damping / 10.0, 1e-3)
        c_hi = DAMPING_RANGE * max(params.damping, math.sqrt(params.stiffness * params.mass), 10.0 * c_lo)
        k_ref = params.stiffness
        return [Axis("k_d", -STIFFNESS_RANGE * k_ref, STIFFNESS_RANGE * k_ref), Axis("c_d", c_lo, c_hi, log=True)]

    def check_gains(self, gains: Mapping[str, Any]) -> None:
        if np.any(np.asarray(gains["c_d"]) < 0):
            raise ValueError(f"clipped-optimal gain c_d must lie in [0, inf) N s/m, got {gains['c_d']!r}")


class LuGreClippedOptimalAgent(ClippedOptimalAgent):
    """Clipped-optimal control that inverts the model's own sliding law:

        F_N = |f_d| / (g(v) + sigma2 |v|)   if f_d v < 0   (clipped to the actuator's range)
        F_N = F_N,min                       otherwise

    with :func:`sliding_coefficient` (Stribeck curve ``g`` and viscous friction of the LuGre
    model, Eq. 5; ``mu_c`` for the Coulomb model, where it equals ``clipped-optimal``). In
    sliding the friction force then equals the desired linear force, so with the matched gains
    near resonance (44-45 Hz, ideal preset) the device absorbs within 0.1 % of ``F^2/(8c)``.
    Same gains, defaults and tuning as :class:`ClippedOptimalAgent`.
    """

    name = "clipped-optimal-lugre"

    @classmethod
    def friction_coefficient(cls, params: DamperParams, v: np.ndarray) -> np.ndarray | float:
        return sliding_coefficient(params, v)
