"""Maximum-instantaneous-dissipation (Lyapunov) control, in its non-sticking form."""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from ..envs.core.analytic import best_viscous_damper
from ..envs.core.params import DamperParams
from ..envs.spaces import unscale
from .tunable import TunableLaw
from .tuning import Axis

#: Search range of the gain around its untuned default (factor either way, log axis).
GAIN_RANGE = 30.0


class LyapunovAgent(TunableLaw):
    """Normal force proportional to the sliding speed, ``F_N = clip(g |v|, F_N,min, F_N,max)``.

    Derivation. Take the mechanical energy of the mass as Lyapunov function,
    ``V = m v^2/2 + k x^2/2``. Along Eq. (1), ``dV/dt = v F_exc - c v^2 - F_f v``, and with
    friction opposing the motion (``F_f = mu F_N sgn v``) the part the device controls is
    ``-F_f v = -mu F_N |v| <= 0``. Maximizing the instantaneous dissipation therefore says
    "always the largest normal force" (Gaul & Nitsche, "Friction control for vibration
    suppression", Mech. Syst. Signal Process. 14 (2000) 139-150, and "Lyapunov design of
    damping controllers", refs. [5, 6] of the paper; Dupont, Kasturi & Stokes 1997, ref. [18]).
    That is right for a free vibration but fails under a persistent excitation: once
    ``F_N,max >= pi F / (4 mu)`` the mass sticks and nothing is dissipated (Section 3.3.1), and
    in any case the pads then hold the mass where the power ``F_f v`` is small. The law the
    literature uses regularizes it with a gain on the speed: ``F_N = g |v|`` makes the friction
    force a viscous force ``mu g v`` that never sticks, and the saturation at ``F_N,max``
    recovers the bang-bang Lyapunov law as ``g -> inf``.

    Gain ``g`` (N s/m). Untuned default: ``c_opt / mu`` with ``c_opt`` the best constant
    viscous damper of the scenario (:func:`~frictiongym.envs.core.analytic.best_viscous_damper`),
    so that ``mu g v`` is that damper's force; tuned on a log axis within a factor
    :data:`GAIN_RANGE` of it. For an excitation other than the single tone (no frequency or
    amplitude to size the damper with) the default is ``sqrt(k m) / mu_c``, the viscous damper
    ``mu g v`` of damping ratio 1/2, searched within the same factor (damping ratios 0.017-15).
    """

    name = "lyapunov"
    gain_names = ("g",)
    gain_units = {"g": "N s/m"}

    @classmethod
    def law(cls, params: DamperParams, obs: np.ndarray, gains: Mapping[str, Any], state: Any) -> tuple[np.ndarray, Any]:
        f_n = gains["g"] * np.abs(unscale(obs, "v"))
        u = np.clip(params.command_for_normal_force(f_n), params.u_min, params.u_max)
        return u, state

    @classmethod
    def default_gains(cls, params: DamperParams) -> dict[str, Any]:
        c_opt, _ = best_viscous_damper(params.amplitude, params.omega, params.mass, params.stiffness, params.damping)
        # floor: a vanishing c_opt (undamped resonance) would leave no log axis to search
        return {"g": max(c_opt, 1e-3 * params.mass * params.omega) / params.mu_c}

    @classmethod
    def axes(cls, params: DamperParams) -> list[Axis]:
        g0 = cls.default_gains(params)["g"]
        return [Axis("g", g0 / GAIN_RANGE, g0 * GAIN_RANGE, log=True)]

    @classmethod
    def broadband_default_gains(cls, params: DamperParams) -> dict[str, Any]:
        # no tone, no best viscous damper: mu g v is then a damper of damping ratio 1/2
        return {"g": math.sqrt(params.stiffness * params.mass) / params.mu_c}

    @classmethod
    def broadband_axes(cls, params: DamperParams) -> list[Axis]:
        g0 = cls.broadband_default_gains(params)["g"]
        return [Axis("g", g0 / GAIN_RANGE, g0 * GAIN_RANGE, log=True)]

    def check_gains(self, gains: Mapping[str, Any]) -> None:
        if np.any(np.asarray(gains["g"]) < 0):
            raise ValueError(f"lyapunov gain g must lie in [0, inf) N s/m, got {gains['g']!r}")
