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

Entries 7-8 are present only with ``full_state=True``.

.. [#] The force that presses the pads (``F_N`` of Eq. 5a, never negative). For the calibrated
   paper preset the load cells read ``params.pad_force_loss`` (51 N) more; see
   :meth:`~frictiongym.envs.core.params.DamperParams.measured_normal_force`.

Action: ``Box(-1, 1, (1,), float32)``, mapped linearly onto the command range,
``u = u_min + (a + 1)/2 (u_max - u_min)`` (volts for the piezo preset, newtons for the ideal
one). Actions outside [-1, 1] saturate as the amplifier would; NaN or inf raise.
"""

from __future__ import annotations

import math

import numpy as np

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

SENSOR_NAMES = ("x", "v", "a", "f_exc", "f_n", "sin_phase", "cos_phase")
FULL_STATE_NAMES = SENSOR_NAMES + ("z", "f_fric")
OBS_INDEX = {name: i for i, name in enumerate(FULL_STATE_NAMES)}
SCALES = np.array([X_SCALE, V_SCALE, A_SCALE, F_SCALE, F_SCALE, 1.0, 1.0, Z_SCALE, F_SCALE])


def obs_size(full_state: bool) -> int:
    return len(FULL_STATE_NAMES) if full_state else len(SENSOR_NAMES)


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
    """The physical value (SI) of observation entry ``name`` from (a batch of) observations."""
    i = OBS_INDEX[name]
    return np.asarray(obs, dtype=np.float64)[..., i] * SCALES[i]


def excitation_phase(obs: np.ndarray) -> np.ndarray:
    """The excitation phase omega t + phase in [0, 2 pi) from the sin/cos entries."""
    o = np.asarray(obs, dtype=np.float64)
    return np.mod(np.arctan2(o[..., OBS_INDEX["sin_phase"]], o[..., OBS_INDEX["cos_phase"]]), 2.0 * math.pi)
