"""Modulated homogeneous friction (Inaudi): normal force proportional to the last peak of |x|."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from ..envs.core.analytic import analytic_optimum
from ..envs.core.params import DamperParams
from ..envs.spaces import unscale
from .tunable import TunableLaw
from .tuning import Axis

# Columns of the law's state: x at the last reversal of v (m), the last half-cycle stroke (m),
# the amplitude estimate (m), the sign of v at the last call.
S_LAST_PEAK = 0
S_LAST_STROKE = 1
S_AMPLITUDE = 2
S_SIGN = 3

#: Search range of the gain around its untuned default (factor either way, log axis).
GAIN_RANGE = 30.0


class ModulatedFrictionAgent(TunableLaw):
    """``F_N(t) = g |x(t - tau(t))|``, with ``tau(t)`` the time since the last local extremum
    of the displacement (the last reversal of v): J. A. Inaudi, "Modulated homogeneous
    friction: a semi-active damping strategy", Earthquake Eng. Struct. Dyn. 26 (1997) 361-376.

    Deviation: the amplitude is measured from the strokes between extrema, the mean of the
    last two half-cycle strokes divided by two, ``(|x_k - x_{k-1}| + |x_{k-1} - x_{k-2}|)/4``
    with ``x_k`` the displacement at the k-th reversal, instead of ``|x_k|``. Inaudi's form
    assumes the motion is centred on x = 0; a friction damper can hold the mass off centre,
    and then unequal peaks give unequal normal forces on the two half cycles, which pushes the
    centre further (a self-reinforcing drift seen in the simulator, up to a 2 mm offset and
    5 % less power). A single stroke is offset-free but lets a large gain excite a period-two
    alternation of strong and weak half cycles (the amplitude map's slope falls below -1);
    averaging two strokes cancels that mode. Both are homogeneous of degree one.

    The friction force ``mu g |x_peak| sgn v`` is homogeneous of degree one in the motion: the
    loop (rectangular, Fig. 7b-like) scales with the amplitude, so the damper behaves like a
    linear one (constant equivalent damping ratio) at every excitation level, where a constant
    normal force is only right for one amplitude. In a harmonic steady state the held peak is
    constant, so the law is then a constant normal force chosen by feedback; it matches the
    best constant once ``g`` is tuned, and keeps that optimum when F changes.

    State (per row): ``[x at the last reversal, last stroke, amplitude estimate, sign of v at
    the last call]``; it starts at an amplitude of 0 (no force until the second reversal). Gain ``g`` (N/m). Untuned default:
    ``F_N,opt / X_opt`` of harmonic balance (Eq. 14 and Eq. 9 at ``a_opt``), which reproduces
    the analytic optimum in steady state; tuned on a log axis within a factor
    :data:`GAIN_RANGE` of it. The law needs no tone (the peaks are measured), but its default
    does: for the other excitation families the default is ``k / mu_c`` (a harmonic cycle of
    the held-peak loop dissipates ``4 mu g X^2``, the equivalent damping ratio
    ``2 mu g / (pi k)`` is then 2/pi), searched within the same factor either way.
    """

    name = "modulated"
    gain_names = ("g",)
    gain_units = {"g": "N/m"}

    @classmethod
    def law(cls, params: DamperParams, obs: np.ndarray, gains: Mapping[str, Any], state: Any) -> tuple[np.ndarray, Any]:
        x = unscale(obs, "x")
        sv = np.sign(unscale(obs, "v"))
        st = np.array(state, dtype=np.float64, copy=True)
        rev = (sv != 0.0) & (st[:, S_SIGN] != 0.0) & (sv != st[:, S_SIGN])
        stroke = np.abs(x[rev] - st[rev, S_LAST_PEAK])
        st[rev, S_AMPLITUDE] = 0.25 * (stroke + st[rev, S_LAST_STROKE])
        st[rev, S_LAST_STROKE] = stroke
        st[rev, S_LAST_PEAK] = x[rev]
        st[:, S_SIGN] = np.where(sv != 0.0, sv, st[:, S_SIGN])
        u = np.clip(params.command_for_normal_force(gains["g"] * st[:, S_AMPLITUDE]), params.u_min, params.u_max)
        return u, st

    def initial_state(self, obs: np.ndarray) -> Any:
        n = obs.shape[0]
        return np.stack([unscale(obs, "x"), np.zeros(n), np.zeros(n), np.sign(unscale(obs, "v"))], axis=1)

    @classmethod
    def default_gains(cls, params: DamperParams) -> dict[str, Any]:
        opt = analytic_optimum(params)
        if not opt.x_amplitude > 0:
            raise ValueError("modulated friction needs a sliding analytic optimum (X_opt > 0); the scenario has none")
        return {"g": opt.normal_force / opt.x_amplitude}

    @classmethod
    def axes(cls, params: DamperParams) -> list[Axis]:
        g0 = cls.default_gains(params)["g"]
        return [Axis("g", g0 / GAIN_RANGE, g0 * GAIN_RANGE, log=True)]

    @classmethod
    def broadband_default_gains(cls, params: DamperParams) -> dict[str, Any]:
        # equivalent damping ratio 2 mu g / (pi k) of the held-peak loop: 2/pi at g = k / mu_c
        return {"g": params.stiffness / params.mu_c}

    @classmethod
    def broadband_axes(cls, params: DamperParams) -> list[Axis]:
        g0 = cls.broadband_default_gains(params)["g"]
        return [Axis("g", g0 / GAIN_RANGE, g0 * GAIN_RANGE, log=True)]

    def check_gains(self, gains: Mapping[str, Any]) -> None:
        if np.any(np.asarray(gains["g"]) < 0):
            raise ValueError(f"modulated gain g must lie in [0, inf) N/m, got {gains['g']!r}")
