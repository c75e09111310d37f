"""Observation layout, scaling constants and the action map shared by every env and agent.

Observation (float32, what the device's sensors give, Section 4.1), each entry divided by
its scale and clipped to ``[-OBS_BOUND, OBS_BOUND]``:

====  ===========  ====================================  ==============
idx   name         quantity                              scale
====  ===========  ====================================  ==============
0     x            relative displacement (m)             X_SCALE
1     v            relative velocity (m/s)               V_SCALE
2     a            relative acceleration (m/s^2)         A_SCALE
3     f_exc        measured excitation force (N)         F_SCALE
4     f_n          normal force on the pads (N) [#]_    F_SCALE
5     sin_phase    sin(omega t + phase)                  1
6     cos_phase    cos(omega t + phase)                  1
7     z            bristle deflection (m), full state    Z_SCALE
8     f_fric       friction force (N), full state        F_SCALE
====  ===========  ====================================  ==============

Entries 7-8 are present only with ``full_state=True``. With ``obs_frequency=True`` one more
entry comes last (index 7, or 9 with the full state):

====  ===========  ====================================  ==============
idx   name         quantity                              scale
====  ===========  ====================================  ==============
-1    frequency    ln(f / FREQUENCY_REF), f in Hz         ln 10
====  ===========  ====================================  ==============

i.e. ``log10(f / 80 Hz)``: -0.60 at 20 Hz, 0 at 80 Hz, +0.40 at 200 Hz (a fixed map, the same
for every scenario, so a policy trained on a randomized range reads the same value in a fixed
scenario of the same frequency). The sizes 7, 8, 9 and 10 name the four layouts uniquely
(:func:`obs_names`); the kernel reads the layout from the observation row's length.

Observation range (``obs_range``): ``"fixed"`` divides by the constants below, chosen for the
nominal operating point (80 N at 80 Hz). The response amplitude varies about 25x over 20-200 Hz
and 125x with resonance (X_ref below: 0.16 mm at 200 Hz, 3.9 mm at 20 Hz, 20 mm at 44 Hz on
the ideal preset), so near resonance x and v leave +-OBS_BOUND most of the time (x on
64 % of the steps on the ideal preset at 44 Hz with a constant 20 N, which earns the passive
ceiling F^2/(8c) within 1 %). ``"adaptive"`` divides x, v and a by the
response of each episode's tone, ``X_ref = F |H_v(j omega)|``, ``V_ref = omega X_ref``,
``A_ref = omega^2 X_ref``, where ``H_v`` is the receptance with the best constant viscous
damper added (:func:`~frictiongym.envs.core.analytic.best_viscous_damper`): a finite reference
at resonance too, within 5 % of the harmonic-balance amplitude of Eq. (9) at the optimum away
from it (1.35 mm against 1.41 mm at 80 Hz, ideal preset). The force, bristle and phase entries keep
their fixed scales. The scales of every entry are :func:`obs_scales`.

.. [#] The force that presses the pads (``F_N`` of Eq. 5a, never negative). For the calibrated
   paper preset the load cells read ``params.pad_force_loss`` (51 N) more; see
   :meth:`~frictiongym.envs.core.params.DamperParams.measured_normal_force`.

Action: ``Box(-1, 1, (1,), float32)``, mapped linearly onto the command range,
``u = u_min + (a + 1)/2 (u_max - u_min)`` (volts for the piezo preset, newtons for the ideal
one). Actions outside [-1, 1] saturate as the amplifier would; NaN or inf raise.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from .core.analytic import best_viscous_damper

if TYPE_CHECKING:  # pragma: no cover
    from .core.params import DamperParams

#: Displacement scale (m): the free (no-contact) response at 80 N, 80 Hz is about 1.4 mm rms.
X_SCALE = 1.0e-3
#: Velocity scale (m/s): omega * X_SCALE at 80 Hz is 0.5 m/s.
V_SCALE = 0.5
#: Acceleration scale (m/s^2): omega^2 * X_SCALE at 80 Hz is 253 m/s^2.
A_SCALE = 250.0
#: Force scale (N): the paper's forces are 10-150 N (Tables 2-3).
F_SCALE = 100.0
#: Bristle deflection scale (m): the LuGre pre-sliding deflection F_c/sigma0 is 10 um.
Z_SCALE = 1.0e-5
#: Every scaled observation is clipped to +-OBS_BOUND (a finite Box for the checkers).
OBS_BOUND = 10.0

#: Reference frequency of the frequency entry (Hz): the paper's nominal 80 Hz (Fig. 10).
FREQUENCY_REF = 80.0
#: Divisor of ln(f / FREQUENCY_REF) in the frequency entry: ln 10 (one unit per decade).
FREQUENCY_SCALE = math.log(10.0)
#: Observation ranges (``Scenario.obs_range``), see the module docstring.
OBS_RANGES = ("fixed", "adaptive")

SENSOR_NAMES = ("x", "v", "a", "f_exc", "f_n", "sin_phase", "cos_phase")
FULL_STATE_NAMES = SENSOR_NAMES + ("z", "f_fric")
FREQUENCY_NAME = "frequency"
#: Indices of the entries 0-8 (the same in every layout; ``frequency`` comes last: :func:`obs_index`).
OBS_INDEX = {name: i for i, name in enumerate(FULL_STATE_NAMES)}
SCALES = np.array([X_SCALE, V_SCALE, A_SCALE, F_SCALE, F_SCALE, 1.0, 1.0, Z_SCALE, F_SCALE])


def obs_names(full_state: bool, obs_frequency: bool = False) -> tuple[str, ...]:
    """The observation entries in order for the scenario options ``full_state`` and ``obs_frequency``."""
    names = FULL_STATE_NAMES if full_state else SENSOR_NAMES
    return names + (FREQUENCY_NAME,) if obs_frequency else names


def obs_size(full_state: bool, obs_frequency: bool = False) -> int:
    """Length of the observation for the scenario options (7, 8, 9 or 10)."""
    return len(obs_names(full_state, obs_frequency))


def obs_index(name: str, full_state: bool, obs_frequency: bool = False) -> int:
    """Index of entry ``name`` in the layout of the options (ValueError if it has none)."""
    names = obs_names(full_state, obs_frequency)
    if name not in names:
        raise ValueError(f"observation entry {name!r} is not in the layout {names}")
    return names.index(name)


def reference_displacement(params: DamperParams) -> float:
    """X_ref (m) of ``obs_range="adaptive"``: the tone's steady response amplitude with the best
    constant viscous damper added, ``F / |k - m omega^2 + j (c + c_v) omega|``."""
    w, m, k, c = params.omega, params.mass, params.stiffness, params.damping
    c_v, _ = best_viscous_damper(params.amplitude, w, m, k, c)
    return params.amplitude / math.hypot(k - m * w * w, (c + c_v) * w)


def obs_scales(
    params: DamperParams, full_state: bool, obs_frequency: bool = False, obs_range: str = "fixed"
) -> np.ndarray:
    """The divisor of every observation entry (float64, the layout of :func:`obs_names`) for an
    episode of ``params``; ValueError naming ``obs_range`` where the adaptive reference is not a
    positive finite length (no tone, or no damping exactly at resonance)."""
    scales = SCALES[: len(FULL_STATE_NAMES) if full_state else len(SENSOR_NAMES)].copy()
    if obs_range == "adaptive":
        x_ref = reference_displacement(params)
        if not (math.isfinite(x_ref) and x_ref > 0.0):
            raise ValueError(
                f"obs_range='adaptive' needs a positive finite reference displacement (a tone of amplitude > 0 "
                f"and damping > 0 at resonance), got X_ref = {x_ref!r} m at {params.frequency:g} Hz, "
                f"{params.amplitude:g} N; use obs_range='fixed'"
            )
        w = params.omega
        scales[0], scales[1], scales[2] = x_ref, w * x_ref, w * w * x_ref
    elif obs_range != "fixed":
        raise ValueError(f"obs_range must be one of {', '.join(OBS_RANGES)}, got {obs_range!r}")
    return np.append(scales, FREQUENCY_SCALE) if obs_frequency else scales


def frequency_feature(frequency: float | np.ndarray) -> np.ndarray:
    """The frequency entry for excitation frequencies in Hz (before clipping; see the module docstring)."""
    return np.log(np.asarray(frequency, dtype=np.float64) / FREQUENCY_REF) / FREQUENCY_SCALE


def action_to_command(
    action: np.ndarray, u_min: float | np.ndarray, u_max: float | np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Map actions in [-1, 1] onto commands; returns ``(commands, saturated)``.

    Out-of-range actions are clipped (``saturated`` marks them). NaN or inf raise ValueError."""
    a = np.asarray(action, dtype=np.float64)
    if not np.all(np.isfinite(a)):
        raise ValueError(f"action must be finite, got {np.asarray(action).tolist()!r}")
    clipped = np.clip(a, -1.0, 1.0)
    saturated = clipped != a
    u = np.asarray(u_min) + 0.5 * (clipped + 1.0) * (np.asarray(u_max) - np.asarray(u_min))
    return u, saturated


def command_to_action(u: float | np.ndarray, u_min: float | np.ndarray, u_max: float | np.ndarray) -> np.ndarray:
    """Inverse of :func:`action_to_command` (not clipped)."""
    return 2.0 * (np.asarray(u, dtype=np.float64) - np.asarray(u_min)) / (np.asarray(u_max) - np.asarray(u_min)) - 1.0


def unscale(obs: np.ndarray, name: str) -> np.ndarray:
    """The physical value (SI) of observation entry ``name`` (0-8) from (a batch of) observations
    with the fixed range (``obs_range="fixed"``, the scales of :data:`SCALES`)."""
    i = OBS_INDEX[name]
    return np.asarray(obs, dtype=np.float64)[..., i] * SCALES[i]


def excitation_phase(obs: np.ndarray) -> np.ndarray:
    """The excitation phase omega t + phase in [0, 2 pi) from the sin/cos entries."""
    o = np.asarray(obs, dtype=np.float64)
    return np.mod(np.arctan2(o[..., OBS_INDEX["sin_phase"]], o[..., OBS_INDEX["cos_phase"]]), 2.0 * math.pi)
