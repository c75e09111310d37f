"""Index layout of the plain float64 vectors that the jitted kernel reads and writes.

The kernel works on flat arrays (no Python objects in the inner loop); these module-level
integer constants are compile-time constants for numba.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:  # pragma: no cover
    from .params import DamperParams

# ---- parameter vector
P_MASS = 0
P_STIFFNESS = 1
P_DAMPING = 2
P_OMEGA = 3
P_AMPLITUDE = 4
P_PHASE = 5
P_MODEL = 6  # 0 LuGre, 1 Coulomb
P_MU_C = 7
P_MU_S = 8
P_V_S = 9
P_SIGMA0 = 10
P_SIGMA1 = 11
P_SIGMA2 = 12
P_V_D = 13
P_FN_OFFSET = 14
P_FN_GAIN = 15
P_U_MIN = 16
P_U_MAX = 17
P_AMP_BANDWIDTH = 18
P_AMP_SLEW = 19
P_DT = 20
#: External force (N) at the start and at the end of the control step: the kernel adds
#: ``f0 + (f1 - f0) t/T`` to the harmonic excitation (piecewise-linear excitation families,
#: :mod:`frictiongym.envs.excitation`; both 0 for the single tone).
P_F_EXT0 = 21
P_F_EXT1 = 22
N_PARAMS = 23

# ---- state vector
S_TIME = 0  # s
S_X = 1  # displacement, m
S_V = 2  # velocity, m/s
S_Z = 3  # mean bristle deflection, m
S_U = 4  # command actually applied after the amplifier (V or N)
S_FN = 5  # normal force applied during the last substep, N (negative: contact lost)
S_STUCK = 6  # Coulomb model: 1 while stuck
S_FF = 7  # friction force of the last substep, N
S_ACC = 8  # mean acceleration over the last substep, m/s^2
N_STATE = 9

# ---- per-call outputs (integrals over the call, J or SI time integrals)
O_W_EXC = 0  # work done by the excitation force on the mass, J
O_W_VISC = 1  # energy dissipated by the viscous damper c, J
O_W_FRIC = 2  # work done by the mass on the friction element (integral of F_f v dt), J
O_D_FRIC = 3  # energy dissipated in the contact (W_fric minus the rise of bristle energy), J
O_X2 = 4  # integral of x^2 dt, m^2 s
O_FF2 = 5  # integral of F_f^2 dt, N^2 s
O_FN = 6  # integral of F_N dt, N s
O_TIME = 7  # duration covered, s
O_N_NEWTON_FAIL = 8  # LuGre substeps whose Newton iteration hit its cap (last iterate used)
O_N_NO_FRICTION = 9  # Coulomb substeps run without friction (stopping would need a driving friction force)
N_OUT = 10

_FRICTION_CODES = {"lugre": 0.0, "coulomb": 1.0}


def params_to_array(p: DamperParams) -> np.ndarray:
    """Flatten validated :class:`DamperParams` into the kernel's parameter vector."""
    a = np.empty(N_PARAMS, dtype=np.float64)
    a[P_MASS] = p.mass
    a[P_STIFFNESS] = p.stiffness
    a[P_DAMPING] = p.damping
    a[P_OMEGA] = 2.0 * math.pi * p.frequency
    a[P_AMPLITUDE] = p.amplitude
    a[P_PHASE] = p.phase
    a[P_MODEL] = _FRICTION_CODES[p.friction_model]
    a[P_MU_C] = p.mu_c
    a[P_MU_S] = p.mu_s
    a[P_V_S] = p.v_s
    a[P_SIGMA0] = p.sigma0
    a[P_SIGMA1] = p.sigma1
    a[P_SIGMA2] = p.sigma2
    a[P_V_D] = p.v_d
    a[P_FN_OFFSET] = p.actuator_offset
    a[P_FN_GAIN] = p.actuator_gain
    a[P_U_MIN] = p.u_min
    a[P_U_MAX] = p.u_max
    a[P_AMP_BANDWIDTH] = p.amp_bandwidth
    a[P_AMP_SLEW] = p.amp_slew_rate
    a[P_DT] = p.dt
    a[P_F_EXT0] = 0.0  # set per control step by the envs for non-tone excitation
    a[P_F_EXT1] = 0.0
    return a
