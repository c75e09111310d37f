"""Switching (bang-bang, "pseudo-stiffness") control on the sign of x v."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from ..envs.core.params import DamperParams
from ..envs.spaces import unscale
from .tunable import TunableLaw
from .tuning import Axis


class SwitchingAgent(TunableLaw):
    """Two normal-force levels switched on the sign of x v:

        F_N = f_high   if x v > 0   (moving away from equilibrium: the friction force
                                     opposes the spring's release, stores nothing, and
                                     acts like an added stiffness)
        F_N = f_low    otherwise    (moving back: release the pads so the mass can swing
                                     through and build up the next stroke)

    The classical semi-active friction law: Lane, *Control of Systems Using Semi-active
    Friction Damping*, PhD thesis, Georgia Tech 1992 (ref. [1] of the paper); Dupont,
    Kasturi & Stokes, "Semi-active control of friction dampers", J. Sound Vib. 202 (1997)
    203-218 (ref. [18]). Off resonance it shifts the apparent stiffness towards resonance
    (the friction force in phase with x while |x| grows), so the mass moves more and friction
    takes out more power than any constant normal force can.

    Gains (N): ``f_high``, ``f_low``; untuned defaults the ends of the actuator's range
    (the bang-bang law), tuned over the range on the simulator; the same for every excitation
    family (nothing here depends on the tone).
    """

    name = "switching"
    gain_names = ("f_high", "f_low")
    gain_units = {"f_high": "N", "f_low": "N"}

    @classmethod
    def law(cls, params: DamperParams, obs: np.ndarray, gains: Mapping[str, Any], state: Any) -> tuple[np.ndarray, Any]:
        xv = unscale(obs, "x") * unscale(obs, "v")
        f_n = np.where(xv > 0.0, gains["f_high"], gains["f_low"])
        u = np.clip(params.command_for_normal_force(f_n), params.u_min, params.u_max)
        return u, state

    @classmethod
    def default_gains(cls, params: DamperParams) -> dict[str, Any]:
        return {"f_high": params.normal_force_max, "f_low": max(params.normal_force_min, 0.0)}

    @classmethod
    def axes(cls, params: DamperParams) -> list[Axis]:
        lo, hi = max(params.normal_force_min, 0.0), params.normal_force_max
        return [Axis("f_high", lo, hi), Axis("f_low", lo, hi)]

    # the law and its box need no tone: the same for every excitation family
    @classmethod
    def broadband_default_gains(cls, params: DamperParams) -> dict[str, Any]:
        return cls.default_gains(params)

    @classmethod
    def broadband_axes(cls, params: DamperParams) -> list[Axis]:
        return cls.axes(params)
