"""Index layout of the plain float64 vectors that the jitted kernel reads and writes.

The kernel works on flat arrays (no Python objects in the inner loop); these module-level
integer constants are compile-time constants for numba. This module is the bottom of the core:
it imports nothing of the package; :meth:`.params.DamperParams.to_array` fills the parameter
vector from these indices.
"""

from __future__ import annotations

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
