"""Constants of the ``paper`` preset calibrated against the paper's Table 3 (f = 80 Hz, preload 100 N).

Derived by ``frictiongym calibrate --table paper:3`` (:func:`frictiongym.eval.calibration.calibrate`
with its defaults: base = the uncalibrated device ``DamperParams()`` of Table 1, Section 4.3-4.4 and
[CdW95]; LuGre friction; steady state after 0.5 s over 20 cycles; residuals of P_dis, x_rms and P_inj
normalized by their largest measured values), rounded to four significant digits.

1. Actuator map, Eq. (24) fitted to Table 3's F_N column: F0 = 106.82 N, 0.13538 N/V, hence
   k_e = 3.722e6 N/m through Eq. (23) (k_pzt = 120 kN/mm, G_pzt = 4.5 N/V, Section 4.3).
   Table 3's F_N is convex in U_N (84 -> 140 N); the affine map misses it by at most 4.4 % of 140 N.
2. Fitted: excitation amplitude F = 55.91 N; friction level mu_c = 0.5413 (the paper's mu ~ 0.5,
   Section 4.4; mu_s = 1.5 mu_c and sigma2 = 0.4 mu_c s/m keep the [CdW95] ratios); 51.13 N of the
   measured normal force does not act on the pads (Table 3's friction-force rms grows by about
   0.86 N per N of F_N from zero near 66 N, not in proportion to F_N); bristle stiffness
   sigma0 = 6.520e4 1/m (pre-sliding deflection mu_c/sigma0 = 8.3 um); viscous damping
   c = 49.10 N s/m (Table 3's P_inj - P_dis, 0.1-1.1 W, is that of c ~ 43 N s/m, against Table 1's
   7.1); effective moving mass m = 0.5558 kg (Table 1: 0.228 kg; at 80 Hz the measured x_rms and
   P_dis need a dynamic stiffness |k - m omega^2| about three times Table 1's, i.e. parts moving
   with the mass). Kept: Table 1's k, the Stribeck velocity v_s = v_d = 0.02 m/s (Section 4.4;
   fitting it gives no better fit), sigma1 by the preset convention (bristle damping ratio 1/2
   at 90 N: 20.07 s/m).

Residuals at U_N = -200, -150, ..., +200 V, (simulated - measured) / largest measured value, %:

======= ===== ===== ===== ===== ===== ===== ===== ===== =====  ====
U_N (V) -200  -150  -100   -50     0   +50  +100  +150  +200   max
======= ===== ===== ===== ===== ===== ===== ===== ===== =====  ====
P_dis   -1.6  -2.8   0.2  -0.6  -0.4   1.2  -6.1   7.7   7.6   7.7
x_rms  -10.5  -4.2  -0.1   1.1   1.9   4.7   1.7   5.5   4.2  10.5
P_inj   -4.0  -1.5   2.9   2.3   1.8   3.9  -3.7   6.6   6.4   6.6
F_fr     0.4  -1.0  -1.8  -3.5  -5.3 -10.1 -13.5 -24.8 -25.2  25.2  (not fitted)
F_N     -3.3  -1.4   0.5   1.8   2.9   3.4   2.3  -1.7  -4.4   4.4  (affine map)
======= ===== ===== ===== ===== ===== ===== ===== ===== =====  ====

Largest measured values: P_dis 2.77 W, x_rms 315 um, P_inj 3.34 W, F_fr 53.94 N, F_N 140.04 N.
The simulated best constant voltage is -50 V (P_dis 2.753 W; 2.699 W at 0 V, 2.646 W at
-100 V), as measured. The harmonic-balance optimum (Eq. 14, 24) of these parameters is
F_N,opt = 57.36 N on the pads (108.5 N measured), i.e. U_N = +12.4 V, inside the stack range.
The fit takes 67 parallel sweeps of the nine voltages (the wall time of its last run, with the
load average: benchmarks/results/paper_calibration.json).

Without the mass and the damping (fitting F, mu_c, the pad-force loss and sigma0 only), the best
fit of Table 3 misses by 23 % (P_dis) and 26 % (x_rms); with the damping but not the mass
(and v_s) by 20 % and 17 %.
"""

from __future__ import annotations

#: Voltages of Table 3 (V), at which :data:`RESIDUALS_PERCENT` is given.
VOLTAGES_V = (-200.0, -150.0, -100.0, -50.0, 0.0, 50.0, 100.0, 150.0, 200.0)

AMPLITUDE_N = 55.91
MU_C = 0.5413
PAD_FORCE_LOSS_N = 51.13
SIGMA0_PER_M = 6.520e4
DAMPING_N_S_PER_M = 49.10
MASS_KG = 0.5558
PRELOAD_N = 106.82
#: Gives k_e/(k_e + k_pzt) G_pzt = 0.13538 N/V (Eq. 23-24).
K_E_N_PER_M = 3.722e6
#: [CdW95] ratios kept from the uncalibrated preset.
STICTION_RATIO = 1.5
VISCOUS_FRICTION_PER_MU = 0.4

#: Residuals of the stored constants against Table 3, % of the largest measured value.
RESIDUALS_PERCENT = {
    "p_dis": (-1.6, -2.8, 0.2, -0.6, -0.4, 1.2, -6.1, 7.7, 7.6),
    "x_rms": (-10.5, -4.2, -0.1, 1.1, 1.9, 4.7, 1.7, 5.5, 4.2),
    "p_inj": (-4.0, -1.5, 2.9, 2.3, 1.8, 3.9, -3.7, 6.6, 6.4),
}
#: The best constant voltage of the calibrated model and of Table 3 (V).
OPTIMUM_VOLTAGE_V = -50.0


def preset_overrides() -> dict[str, float]:
    """The :class:`~frictiongym.envs.core.params.DamperParams` fields the ``paper`` preset takes from
    this calibration (SI units)."""
    return {
        "amplitude": AMPLITUDE_N,
        "mu_c": MU_C,
        "mu_s": STICTION_RATIO * MU_C,
        "sigma2": VISCOUS_FRICTION_PER_MU * MU_C,
        "pad_force_loss": PAD_FORCE_LOSS_N,
        "sigma0": SIGMA0_PER_M,
        "damping": DAMPING_N_S_PER_M,
        "mass": MASS_KG,
        "preload": PRELOAD_N,
        "k_e": K_E_N_PER_M,
    }
