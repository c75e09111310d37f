"""Jitted time stepping of the friction damper: Eq. (1) with LuGre (Eq. 5) or Coulomb (Eq. 6).

Integrator
----------
A fixed-step **implicit midpoint** rule on (x, v, z). With ``vb = (v_n + v_{n+1})/2`` and
``xb = (x_n + x_{n+1})/2``::

    x_{n+1} = x_n + h vb
    m (v_{n+1} - v_n) = h (F_exc(t_n + h/2) - c vb - k xb - F_f)

so that, exactly (to round-off), ``dE_kin + dE_spring = h vb (F_exc - c vb - F_f)``: the energy
ledger closes by construction of the scheme, not by book-keeping. For LuGre the bristle
equation (5b) is discretized the same way, ``z_{n+1} - z_n = h (vb - |vb| zb / g(vb))``, linear
in ``zb`` for a given ``vb``, and the friction force (5a) is evaluated at the midpoint. The
contact's dissipation over a substep is then

    h F_N [ sigma0 |vb| zb^2 / g(vb) + sigma1(vb) (dz/h) vb + sigma2 vb^2 ]

which has the same form as the continuous one and is non-negative under the passivity
condition checked in :class:`~frictiongym.envs.core.params.DamperParams` (discrete passivity).
The one scalar unknown ``vb`` solves a strictly increasing residual (the inertia 2m/h
dominates the Stribeck slope; ``DamperParams`` checks ``dt``), found by Newton's method kept
inside a bracket. The last Newton update is applied to F_f and zb to first order, so the
momentum balance (and with it the ledger) holds to round-off whatever the iteration's error.

Normal-force changes
--------------------
The normal force scales the bristle stiffness sigma0*F_N. Changing F_N at a fixed deflection
would create elastic energy from nothing when F_N rises. The kernel therefore loads the
contact **passively** (as a Mindlin contact does): an increase of F_N adds stiffness that is
stress-free (the friction force is continuous, ``z <- z F_old/F_new``), a decrease removes
stiffness together with its stress (z continuous). Either way the bristle energy can only
fall; the loss is booked as contact dissipation. Contact is lost for F_N <= 0 (no friction,
z = 0).

Coulomb model (Eq. 6) and stick
-------------------------------
``F_f = mu F_N sgn(v)`` with the set-valued sign at v = 0. A step that would reverse the
velocity is split at the stop instant: its first part ends exactly at rest (friction force from
the momentum balance), its second part starts from rest and sticks while the static balance
``|F_exc - k x| <= mu F_N`` holds, or slides the other way. A mass at rest stays stuck while
that balance holds. In the rare step where stopping would need a friction force along the
motion, friction is set to zero for that step, so the element stays passive (counted in
``out[O_N_NO_FRICTION]``).

External force
--------------
Beside the harmonic ``F cos(omega t + phase)`` the excitation holds a force that varies
linearly over the call, from ``p[P_F_EXT0]`` at its start to ``p[P_F_EXT1]`` at its end (N; both
0 for the single tone, which then rounds exactly as without it). Substep ``i`` of ``n_sub``
sees it at its midpoint, ``f0 + (f1 - f0) (i + 1/2)/n_sub`` (the two parts of a split Coulomb
step at theirs): the midpoint value of a linear force is its mean over the substep, as the
scheme takes it, and the same value enters the momentum balance and ``W_exc``, so the ledger
stays closed to round-off. The envs set the two entries before each control step from a
realization sampled at the control instants (:mod:`frictiongym.envs.excitation`): the applied
force is the piecewise-linear interpolant of those samples.

Amplifier
---------
The commanded ``u`` is clipped to ``[u_min, u_max]`` and passed through an optional first-order
lag (bandwidth in Hz) followed by a slew-rate limit, updated at the start of every substep.

Layout for the vector units
---------------------------
Every entry point runs the same code, :func:`_run_substeps`, on blocks of up to ``_LANES``
systems held as a structure of arrays (``w[W_FIELD + lane]``, filled from the AoS rows of ``p``
and ``s`` at the start of a call and written back at its end). A block of LuGre systems wider
than ``_SCALAR_MAX_LANES`` runs lane loops that are innermost and free of exits within a
substep (branches become selects), so LLVM vectorizes them across systems:

* LuGre Newton runs up to ``_NEWTON_FIXED`` passes of one evaluation over all lanes; a lane
  that has converged keeps its values (a select, not an exit), so the result is the one of
  Newton with an early exit. The block leaves the passes when at most 1/``_SCALAR_SHARE`` of
  its lanes are open; those (a third evaluation, or a bracket bisection near a velocity
  reversal) finish in a scalar pass that continues the same iteration, up to
  ``_NEWTON_MAX_ITER`` evaluations in all (a lane that reaches it is counted in
  ``out[O_N_NEWTON_FAIL]``).
* The Stribeck exponential is :func:`_exp_neg`, a polynomial of plain multiplies and adds
  (no libm call, so it vectorizes and rounds the same in vector and scalar code), evaluated by
  Estrin's scheme for a short dependency chain and skipped beyond its cut-off by a branch that
  the vectorizer if-converts.
* One division gives both 1/g(v) and the bristle update's 1/(1 + h rho/2), and the
  acceleration multiplies by 1/h: divisions are by far the costliest operations of the
  vector code (and long links in the scalar path's dependency chain).
* The excitation phase is advanced by a rotation (cos, sin) per substep and re-anchored to
  ``cos``/``sin`` of the exact phase every ``_ANCHOR`` substeps and at each call.

Any other block (a single system, as in :func:`advance` and the single env, or a block with
Coulomb lanes) runs one lane after the other in scalar code: :func:`_lugre_lane_run` keeps a
LuGre lane's values in registers over all substeps, with Newton's early exit, and Coulomb
lanes take their own loop (scalar code beat the predicated Coulomb lane loop, whose rare stop
split costs two ``cos`` per lane when vectorized). The lane loops and the scalar path call the
same inlined arithmetic helpers (pure functions of floats) in the same order, and where a lane
finishes its Newton iteration does not change its values.

Vectorization also needs ``error_model="numpy"`` (no zero-division checks with their exits),
ternaries instead of numba's ``min``/``max`` (calls, inlined only after the vectorizer ran) and
no ``math.isinf`` (an fpclass test LLVM does not vectorize). No ``fastmath``: without
contraction or reassociation the vector loop, its scalar remainder and the scalar path round
identically, so a system gives bit-identical results whether it is stepped alone
(:func:`advance`) or in any batch. SVML (numba's vector libm through ``icc_rt``) is not
used: with ``icc_rt`` 2020.0.133 installed, ``numba -s`` still reports llvmlite 0.50 as not
SVML-patched and SVML as not operational, so the kernel needs no libm call in its lane loops.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING, Any, cast

import numpy as np
from llvmlite import ir
from numba import njit, prange, types
from numba.extending import intrinsic
from numpy.typing import NDArray

if TYPE_CHECKING:
    from numba.core.typing.templates import Signature

from .layout import (
    N_OUT,
    N_STATE,
    O_D_FRIC,
    O_FF2,
    O_FN,
    O_N_NEWTON_FAIL,
    O_N_NO_FRICTION,
    O_TIME,
    O_W_EXC,
    O_W_FRIC,
    O_W_VISC,
    O_X2,
    P_AMP_BANDWIDTH,
    P_AMP_SLEW,
    P_AMPLITUDE,
    P_DAMPING,
    P_DT,
    P_F_EXT0,
    P_F_EXT1,
    P_FN_GAIN,
    P_FN_OFFSET,
    P_MASS,
    P_MODEL,
    P_MU_C,
    P_MU_S,
    P_OMEGA,
    P_PHASE,
    P_SIGMA0,
    P_SIGMA1,
    P_SIGMA2,
    P_STIFFNESS,
    P_U_MAX,
    P_U_MIN,
    P_V_D,
    P_V_S,
    S_ACC,
    S_FF,
    S_FN,
    S_STUCK,
    S_TIME,
    S_U,
    S_V,
    S_X,
    S_Z,
)

_NEWTON_MAX_ITER = 60
#: Vectorized Newton passes (evaluations) at most; see tests/test_kernel_vector.py for the
#: share of substeps that need more (they continue in the scalar pass).
_NEWTON_FIXED = 4
#: An open end of the Newton bracket. Finite (not inf) because LLVM turns ``abs(x) == inf`` into
#: an fpclass test that it does not vectorize.
_UNBOUNDED = 1e300
#: A block leaves the vectorized Newton passes once at most 1/_SCALAR_SHARE of its lanes are
#: open: a pass costs about as much as _SCALAR_SHARE scalar evaluations.
_SCALAR_SHARE = 8
_EXP_CUTOFF = 40.0  # exp(-40) < 5e-18: below round-off against mu_c
_LANES = 32  # systems per block: ~63 fields x 32 x 8 B = 16 kB stays in L1
_ANCHOR = 32  # substeps between exact evaluations of the excitation phase
#: LuGre blocks of at most this many lanes run one lane after the other in scalar code
#: (:func:`_lugre_lane_run`): faster for a single system; from two lanes on the lane loops win.
_SCALAR_MAX_LANES = 1

# ---- offsets of the fields in the flat per-block scratch: w[W_FIELD + lane]. A compile-time
# stride lets LLVM prove that the fields of one lane never alias (no runtime alias checks).
# state
W_X = 0 * _LANES
W_V = 1 * _LANES
W_Z = 2 * _LANES
W_U = 3 * _LANES
W_FE = 4 * _LANES  # contact force max(F_N, 0) of the last substep
W_FN = 5 * _LANES
W_FF = 6 * _LANES
W_ACC = 7 * _LANES
W_STUCK = 8 * _LANES
# excitation: cos and sin of the phase at the current substep's midpoint, rotation by omega h
W_COS = 9 * _LANES
W_SIN = 10 * _LANES
W_CW = 11 * _LANES
W_SW = 12 * _LANES
# parameters and per-call constants
W_COUL = 13 * _LANES  # 1.0 Coulomb, 0.0 LuGre
W_M = 14 * _LANES
W_K = 15 * _LANES
W_C = 16 * _LANES
W_FAMP = 17 * _LANES
W_OMEGA = 18 * _LANES
W_PHASE = 19 * _LANES
W_H = 20 * _LANES
W_T0 = 21 * _LANES
W_MUC = 22 * _LANES
W_DMU = 23 * _LANES  # mu_s - mu_c
W_DMU_S0 = 24 * _LANES  # (mu_s - mu_c) / sigma0
W_IVS = 25 * _LANES  # 1 / v_s
W_TWO_IVS2 = 26 * _LANES  # 2 / v_s^2
W_IVD = 27 * _LANES  # 1 / v_d (0 for v_d = inf)
W_TWO_IVD2 = 28 * _LANES
W_SAME_VD = 29 * _LANES  # 1.0 where v_d == v_s (sigma1(v) reuses the Stribeck exponential)
W_SIG0 = 30 * _LANES
W_SIG1 = 31 * _LANES
W_SIG2 = 32 * _LANES
W_FN0 = 33 * _LANES
W_GAIN = 34 * _LANES
W_U_TARGET = 35 * _LANES
W_ALPHA = 36 * _LANES
W_DU_MAX = 37 * _LANES
W_A_LIN = 38 * _LANES  # 2m/h + c + k h/2
W_TWO_M_H = 39 * _LANES  # 2m/h
# ledger of the call
W_W_EXC = 40 * _LANES
W_W_VISC = 41 * _LANES
W_W_FRIC = 42 * _LANES
W_D_FRIC = 43 * _LANES
W_X2 = 44 * _LANES
W_FF2 = 45 * _LANES
W_FN_INT = 46 * _LANES
W_N_FAIL = 47 * _LANES
W_N_NOFRIC = 48 * _LANES
# hand-over from the Newton pass to the scalar pass and the ledger pass
W_VB = 49 * _LANES
W_ZB = 50 * _LANES
W_NEWTON_FF = 51 * _LANES
W_DONE = 52 * _LANES
W_LO = 53 * _LANES
W_HI = 54 * _LANES
W_B = 55 * _LANES
W_FEXC = 56 * _LANES
W_Z0 = 57 * _LANES  # z after re-seating, before the substep
W_VB_OUT = 58 * _LANES  # the solution vb (the evaluation point W_VB plus the last Newton step)
W_N_SLOW = 59 * _LANES  # substeps that needed more than _NEWTON_FIXED evaluations (for tests)
# external force of the call, linear in time: f0 at its start, f0 + df at its end (N)
W_F0 = 60 * _LANES
W_DF = 61 * _LANES
W_IH = 62 * _LANES  # 1 / h
N_W = 63 * _LANES  # block size in float64

# ---- exp(x) for x in [-40, 0] by Cody-Waite reduction x = n ln2 + r, |r| <= ln2/2, Taylor to r^13
# (the first omitted term, r^14/14!, is below 5e-18)
_LOG2E = 1.4426950408889634
_LN2_HI = 6.93147180369123816490e-01  # n * _LN2_HI is exact for |n| < 2^11
_LN2_LO = 1.90821492927058770002e-10
_ROUND_MAGIC = 6755399441055744.0  # 1.5 * 2^52: adding and subtracting it rounds to an integer


@intrinsic
def _bits_to_f64_ir(
    typingctx: Any, bits: types.Type
) -> tuple[Signature, Callable[[Any, Any, Signature, Sequence[Any]], Any]] | None:
    """Reinterpret the bits of an int64 as a float64 (vectorizable, unlike ldexp): the typing of
    the call (``None`` rejects a non-integer) and its LLVM IR, one bitcast."""
    if not isinstance(bits, types.Integer):
        return None
    sig = types.float64(types.int64)

    def codegen(context: Any, builder: Any, signature: Signature, args: Sequence[Any]) -> Any:
        return builder.bitcast(args[0], ir.DoubleType())

    return sig, codegen


#: :func:`_bits_to_f64_ir` as jitted code calls it: int64 bits in, float64 out. (numba's stub
#: types an intrinsic's call with the typing function's parameters, ``typingctx`` included.)
_bits_to_f64 = cast("Callable[[np.int64], float]", _bits_to_f64_ir)


@njit(cache=True, error_model="numpy", inline="always")
def _exp_neg(q: float) -> float:
    """exp(-q) for q >= 0 (0 beyond ``_EXP_CUTOFF``), within 2 ulp of libm.

    The cut-off is a branch on purpose: scalar code (a block of a few lanes) skips the
    polynomial in gross slip, so its latency leaves the Newton iteration's dependency chain; in
    the lane loops LLVM's vectorizer if-converts the branch (both sides, then a select), and the
    values are the same either way."""
    if q < _EXP_CUTOFF:
        return _exp_poly(q)
    return 0.0


@njit(cache=True, error_model="numpy", inline="always")
def _exp_poly(q: float) -> float:
    """exp(-q) for q >= 0 (the clamped exp(-40) beyond ``_EXP_CUTOFF``), branch-free."""
    # ternaries, not min/max: numba's min/max are calls that LLVM inlines only after vectorizing
    x = -(q if q < _EXP_CUTOFF else _EXP_CUTOFF)
    n = (x * _LOG2E + _ROUND_MAGIC) - _ROUND_MAGIC
    r = (x - n * _LN2_HI) - n * _LN2_LO
    # e^r = 1 + r + r^2 P(r), P by Estrin's scheme (independent pairs combined with r^2, r^4,
    # r^8): a chain of 10 dependent multiplies and adds against 26 for Horner's rule, which
    # the scalar path waits for; 1 + (r + r^2 P) keeps the error within 1 ulp
    r2 = r * r
    r4 = r2 * r2
    r8 = r4 * r4
    c23 = 0.5 + r * (1.0 / 6.0)
    c45 = 1.0 / 24.0 + r * (1.0 / 120.0)
    c67 = 1.0 / 720.0 + r * (1.0 / 5040.0)
    c89 = 1.0 / 40320.0 + r * (1.0 / 362880.0)
    c1011 = 1.0 / 3628800.0 + r * (1.0 / 39916800.0)
    c1213 = 1.0 / 479001600.0 + r * (1.0 / 6227020800.0)
    lo4 = c23 + r2 * c45
    mid4 = c67 + r2 * c89
    hi4 = c1011 + r2 * c1213
    big_p = (lo4 + r4 * mid4) + r8 * hi4
    poly = 1.0 + (r + r2 * big_p)
    scale = _bits_to_f64((np.int64(n) + np.int64(1023)) << np.int64(52))  # 2^n, n in [-58, 0]
    return poly * scale


@njit(cache=True, error_model="numpy")
def exp_neg(q: float) -> float:
    """:func:`_exp_neg` as a callable (for tests)."""
    return _exp_neg(q)


# ---------------------------------------------------------------------------- arithmetic
# Pure functions of floats, inlined: the block passes (lanes in ``w``) and the scalar path
# (:func:`_lugre_lane_run`, values in registers) call the same ones, so both do the same
# floating-point operations in the same order and round alike.
@njit(cache=True, error_model="numpy", inline="always")
def _amp_step(
    u: float, u_target: float, alpha: float, du_max: float, fn0: float, gain: float
) -> tuple[float, float, float]:
    """Lag then slew limit of the applied command: new u, F_N and the contact force max(F_N, 0)."""
    du = alpha * (u_target - u)
    du = du_max if du > du_max else (-du_max if du < -du_max else du)
    u = u + du
    fn = fn0 + gain * u
    return u, fn, (fn if fn > 0.0 else 0.0)


@njit(cache=True, error_model="numpy", inline="always")
def _reseat(z: float, fe_old: float, fe: float, sig0: float) -> tuple[float, float]:
    """Passive (re)loading of the bristles (module docstring): new z, energy it dissipates."""
    changed = fe != fe_old
    z_new = z if not changed else (0.0 if fe == 0.0 else (z * (fe_old / fe) if fe > fe_old else z))
    loss = 0.5 * sig0 * fe_old * z * z - 0.5 * sig0 * fe * z_new * z_new
    return z_new, (loss if changed else 0.0)


@njit(cache=True, error_model="numpy", inline="always")
def _excitation(famp: float, cs: float, f0: float, df: float, frac: float) -> float:
    """The excitation force (N) at a substep's midpoint: the tone ``famp cos`` plus the external
    force, linear over the call (``frac``: the midpoint as a fraction of the call)."""
    return famp * cs + (f0 + df * frac)


@njit(cache=True, error_model="numpy", inline="always")
def _phase_cs(omega: float, t0: float, i: int, h: float, phase: float) -> tuple[float, float]:
    """Exact cos and sin of the excitation phase at substep i's midpoint (an anchor)."""
    ph = omega * (t0 + (i + 0.5) * h) + phase
    return math.cos(ph), math.sin(ph)


@njit(cache=True, error_model="numpy", inline="always")
def _rotate(cs: float, sn: float, cw: float, sw: float) -> tuple[float, float]:
    """cos and sin of the phase advanced by one substep (rotation by omega h)."""
    return cs * cw - sn * sw, sn * cw + cs * sw


@njit(cache=True, error_model="numpy", inline="always")
def _lugre_params(w: NDArray[np.float64], j: int) -> tuple[float, ...]:
    """Lane j's LuGre constants as one tuple (registers, not memory), in the order
    (sigma0, 1/v_s, mu_c, mu_s - mu_c, 1/v_d, 2/v_d^2, sigma1, sigma2, (mu_s - mu_c)/sigma0,
    2/v_s^2, a_lin)."""
    return (
        w[W_SIG0 + j],
        w[W_IVS + j],
        w[W_MUC + j],
        w[W_DMU + j],
        w[W_IVD + j],
        w[W_TWO_IVD2 + j],
        w[W_SIG1 + j],
        w[W_SIG2 + j],
        w[W_DMU_S0 + j],
        w[W_TWO_IVS2 + j],
        w[W_A_LIN + j],
    )


@njit(cache=True, error_model="numpy", inline="always")
def _lugre_force(
    vb: float, z: float, h: float, fe: float, lp: tuple[float, ...], same_vd: bool
) -> tuple[float, float, float, float]:
    """Midpoint friction force F_f(vb) and deflection zb, with their derivatives in vb
    (``lp``: :func:`_lugre_params`)."""
    sig0 = lp[0]
    a = vb * lp[1]
    e = _exp_neg(a * a)
    sg = lp[2] + lp[3] * e  # Eq. (5c) per unit F_N: sigma0 g(v) = mu_c + (mu_s - mu_c) e
    av = abs(vb)
    sgd = sg + 0.5 * h * sig0 * av  # sigma0 g(v) (1 + h rho / 2)
    rcp = 1.0 / (sg * sgd)  # one division for both 1/g(v) and 1/(1 + h rho / 2)
    inv_g = sig0 * (sgd * rcp)
    rho = av * inv_g
    inv_denom = sg * (sg * rcp)
    zb = (z + 0.5 * h * vb) * inv_denom
    zd = vb - rho * zb  # Eq. (5b) at the midpoint
    if same_vd:
        e1 = e
    else:  # v_d = inf gives 1/v_d = 0, exp(0) = 1: constant sigma1
        ad = vb * lp[4]
        e1 = _exp_neg(ad * ad)
    s1v = lp[6] * e1
    ds1 = -(vb * lp[5]) * s1v
    sig2 = lp[7]
    srho = sig0 - s1v * rho
    ff = fe * (zb * srho + (s1v + sig2) * vb)  # Eq. (5a), sigma0 zb + sigma1 zd + sigma2 vb
    sgn = 1.0 if vb > 0.0 else (-1.0 if vb < 0.0 else 0.0)
    # drho = d(|v|/g)/dv = sgn/g + |v| d(1/g)/dv, with d(1/g)/dv = -g'/g^2 and
    # g' = (F_s - F_c)/sigma0 e (-2 v / v_s^2)
    drho = inv_g * (sgn + av * (lp[8] * e * (vb * lp[9])) * inv_g)
    # from zb (1 + h rho/2) = z + h vb/2: dzb = (h/2) inv_denom (1 - zb drho), and from
    # zd = vb - rho zb: dzd = (1 - zb drho) - rho dzb; F_f and dF_f/dvb are grouped (zd
    # substituted, the common factor 1 - zb drho) to keep the dependency chain that the Newton
    # step waits for short
    gz = 1.0 - zb * drho
    hd = 0.5 * h * inv_denom
    dzb = hd * gz
    dff = fe * (gz * (srho * hd + s1v) + (ds1 * zd + sig2))
    return ff, dff, zb, dzb


@njit(cache=True, error_model="numpy", inline="always")
def _newton_iter(
    vb: float,
    lo: float,
    hi: float,
    done: bool,
    vb_out: float,
    ff_out: float,
    zb_out: float,
    z: float,
    b: float,
    h: float,
    fe: float,
    lp: tuple[float, ...],
    same_vd: bool,
) -> tuple[float, float, float, bool, float, float, float]:
    """One safeguarded Newton step on r(vb) = a_lin vb - b + F_f(vb) (strictly increasing).

    Carries (evaluation point, bracket, converged, and the solution vb, F_f, zb). At
    convergence the last Newton update is applied to F_f and zb to first order (error ~ step^2),
    which keeps the momentum balance exact; a converged lane is then frozen (selects, no exit).
    """
    ff, dff, zb, dzb = _lugre_force(vb, z, h, fe, lp, same_vd)
    a_lin = lp[10]
    r = a_lin * vb - b + ff
    d = a_lin + dff
    d = d if d > 0.0 else a_lin
    step = r / d
    conv = abs(step) <= 1e-9 * abs(vb) + 1e-13
    lo_n = vb if r < 0.0 else lo
    hi_n = hi if r < 0.0 else vb
    vn = vb - step
    bisect = not (vn > lo_n and vn < hi_n) and not (lo_n <= -_UNBOUNDED or hi_n >= _UNBOUNDED)
    vn = 0.5 * (lo_n + hi_n) if bisect else vn
    if done:
        return vb, lo, hi, True, vb_out, ff_out, zb_out
    if conv:
        return vb, lo, hi, True, vb - step, ff - dff * step, zb - dzb * step
    return vn, lo_n, hi_n, False, vn, ff, zb


@njit(cache=True, error_model="numpy", inline="always")
def _lugre_finish(
    z: float, zb: float, fe: float, vb_out: float, b: float, a_lin: float, sig0: float, v: float
) -> tuple[float, float, float, float]:
    """End of a LuGre substep once its Newton solve is done: (vb, z, bristle energy change,
    v) at its end; without contact (fe = 0) the linear solve and z = 0."""
    contact = fe != 0.0
    vb = vb_out if contact else b / a_lin
    z_new = 2.0 * zb - z if contact else 0.0
    dz_energy = sig0 * fe * zb * (z_new - z) if contact else 0.0
    return vb, z_new, dz_energy, 2.0 * vb - v


@njit(cache=True, error_model="numpy", inline="always")
def _ledger_terms(
    x: float, c: float, hs: float, f_exc: float, vb: float, ff: float
) -> tuple[float, float, float, float, float, float]:
    """A (part of a) midpoint step of duration ``hs``: x at its end and its contributions to
    W_exc, W_visc, W_fric, the integral of x^2 (trapezoid) and of F_f^2."""
    x_new = x + hs * vb
    return (
        x_new,
        hs * f_exc * vb,
        hs * c * vb * vb,
        hs * ff * vb,
        0.5 * hs * (x * x + x_new * x_new),
        hs * ff * ff,
    )


# ---------------------------------------------------------------------------- helpers per lane
@njit(cache=True, error_model="numpy", inline="always")
def _amplifier(w: NDArray[np.float64], j: int) -> float:
    """:func:`_amp_step` on lane j: stores u and F_N, returns max(F_N, 0)."""
    u, fn, fe = _amp_step(w[W_U + j], w[W_U_TARGET + j], w[W_ALPHA + j], w[W_DU_MAX + j], w[W_FN0 + j], w[W_GAIN + j])
    w[W_U + j] = u
    w[W_FN + j] = fn
    return fe


# ---------------------------------------------------------------------------- LuGre passes
@njit(cache=True, error_model="numpy", inline="always")
def _lugre_prepare_lane(w: NDArray[np.float64], j: int, frac: float) -> None:
    """Amplifier, re-seating, the momentum balance's right-hand side and the Newton start
    (``frac``: the substep's midpoint as a fraction of the call, for the external force)."""
    fe = _amplifier(w, j)
    z, loss = _reseat(w[W_Z + j], w[W_FE + j], fe, w[W_SIG0 + j])
    w[W_D_FRIC + j] += loss
    w[W_FE + j] = fe
    w[W_Z0 + j] = z
    v = w[W_V + j]
    f_exc = _excitation(w[W_FAMP + j], w[W_COS + j], w[W_F0 + j], w[W_DF + j], frac)
    w[W_FEXC + j] = f_exc
    w[W_B + j] = w[W_TWO_M_H + j] * v - w[W_K + j] * w[W_X + j] + f_exc  # r(vb) = a_lin vb - b + F_f(vb)
    vb = v + 0.5 * w[W_H + j] * w[W_ACC + j]  # explicit predictor: Newton then needs 1-2 iterations
    w[W_VB + j] = vb
    w[W_VB_OUT + j] = vb
    w[W_LO + j] = -_UNBOUNDED
    w[W_HI + j] = _UNBOUNDED
    w[W_DONE + j] = 1.0 if fe == 0.0 else 0.0  # no contact: no friction, nothing to solve
    w[W_NEWTON_FF + j] = 0.0
    w[W_ZB + j] = z


@njit(cache=True, error_model="numpy", inline="always")
def _lugre_iter_lane(w: NDArray[np.float64], j: int, same_vd: bool) -> None:
    """One masked Newton evaluation of one lane (a converged lane keeps its values)."""
    vb, lo, hi, done, vb_out, ff, zb = _newton_iter(
        w[W_VB + j],
        w[W_LO + j],
        w[W_HI + j],
        w[W_DONE + j] != 0.0,
        w[W_VB_OUT + j],
        w[W_NEWTON_FF + j],
        w[W_ZB + j],
        w[W_Z0 + j],
        w[W_B + j],
        w[W_H + j],
        w[W_FE + j],
        _lugre_params(w, j),
        same_vd,
    )
    w[W_VB + j] = vb
    w[W_LO + j] = lo
    w[W_HI + j] = hi
    w[W_DONE + j] = 1.0 if done else 0.0
    w[W_VB_OUT + j] = vb_out
    w[W_NEWTON_FF + j] = ff
    w[W_ZB + j] = zb


@njit(cache=True, error_model="numpy", inline="always")
def _newton_solve(
    vb: float,
    lo: float,
    hi: float,
    n_done: int,
    z: float,
    b: float,
    h: float,
    fe: float,
    lp: tuple[float, ...],
    same_vd: bool,
) -> tuple[float, float, float, int, bool]:
    """Newton with an early exit from the evaluation point ``vb`` and bracket, after ``n_done``
    evaluations, up to ``_NEWTON_MAX_ITER`` in all: (vb, F_f, zb, evaluations, converged). If
    it does not converge (bracket exhausted at round-off level) the last iterate is used."""
    done = False
    ff = 0.0
    zb = z
    vb_out = vb
    n_eval = n_done
    for _ in range(_NEWTON_MAX_ITER - n_done):
        vb, lo, hi, done, vb_out, ff, zb = _newton_iter(vb, lo, hi, done, vb_out, ff, zb, z, b, h, fe, lp, same_vd)
        n_eval += 1
        if done:
            break
    if not done:
        ff, _, zb, _ = _lugre_force(vb, z, h, fe, lp, same_vd)
        vb_out = vb
    return vb_out, ff, zb, n_eval, done


@njit(cache=True, error_model="numpy")
def _lugre_newton_rest(w: NDArray[np.float64], j: int, n_done: int) -> None:
    """Scalar continuation for a lane not converged after its ``n_done`` vectorized evaluations."""
    vb_out, ff, zb, n_eval, done = _newton_solve(
        w[W_VB + j],
        w[W_LO + j],
        w[W_HI + j],
        n_done,
        w[W_Z0 + j],
        w[W_B + j],
        w[W_H + j],
        w[W_FE + j],
        _lugre_params(w, j),
        False,
    )
    if n_eval > _NEWTON_FIXED:
        w[W_N_SLOW + j] += 1.0
    if not done:
        w[W_N_FAIL + j] += 1.0
    w[W_VB_OUT + j] = vb_out
    w[W_NEWTON_FF + j] = ff
    w[W_ZB + j] = zb


@njit(cache=True, error_model="numpy", inline="always")
def _ledger(
    w: NDArray[np.float64], j: int, hs: float, f_exc: float, vb: float, ff: float, v_new: float, dz_energy: float
) -> None:
    """Book the (last part of the) substep of duration ``hs`` and move x, v to its end."""
    x_new, e_exc, e_visc, pf, x2, ff2 = _ledger_terms(w[W_X + j], w[W_C + j], hs, f_exc, vb, ff)
    h = w[W_H + j]
    w[W_W_EXC + j] += e_exc
    w[W_W_VISC + j] += e_visc
    w[W_W_FRIC + j] += pf
    w[W_D_FRIC + j] += pf - dz_energy
    w[W_X2 + j] += x2
    w[W_FF2 + j] += ff2
    w[W_FN_INT + j] += h * w[W_FN + j]
    w[W_ACC + j] = (v_new - w[W_V + j]) * w[W_IH + j]
    w[W_X + j] = x_new
    w[W_V + j] = v_new
    w[W_FF + j] = ff
    # rotate the excitation phase on to the next substep's midpoint
    cs, sn = _rotate(w[W_COS + j], w[W_SIN + j], w[W_CW + j], w[W_SW + j])
    w[W_COS + j] = cs
    w[W_SIN + j] = sn


@njit(cache=True, error_model="numpy", inline="always")
def _lugre_finish_lane(w: NDArray[np.float64], j: int) -> None:
    """Bristle update and ledger of one LuGre lane once its Newton solve is done."""
    z = w[W_Z0 + j]
    vb, z_new, dz_energy, v_new = _lugre_finish(
        z, w[W_ZB + j], w[W_FE + j], w[W_VB_OUT + j], w[W_B + j], w[W_A_LIN + j], w[W_SIG0 + j], w[W_V + j]
    )
    w[W_Z + j] = z_new
    _ledger(w, j, w[W_H + j], w[W_FEXC + j], vb, w[W_NEWTON_FF + j], v_new, dz_energy)


@njit(cache=True, error_model="numpy")
def _lugre_lane_run(w: NDArray[np.float64], j: int, n_sub: int) -> None:
    """All ``n_sub`` substeps of LuGre lane j in scalar code, its values in registers: the same
    helpers in the same order as the block passes, with Newton's early exit (a lane's values do
    not depend on where it finishes), so bit-identical to the lane stepped in any block. Faster
    than a block for a few lanes (``_SCALAR_MAX_LANES``): no lane loops, no round trips through
    memory on the Newton iteration's dependency chain."""
    x = w[W_X + j]
    v = w[W_V + j]
    z = w[W_Z + j]
    u = w[W_U + j]
    fn = w[W_FN + j]
    fe_old = w[W_FE + j]
    ff = w[W_FF + j]
    acc = w[W_ACC + j]
    cs = w[W_COS + j]
    sn = w[W_SIN + j]
    cw = w[W_CW + j]
    sw = w[W_SW + j]
    k = w[W_K + j]
    c = w[W_C + j]
    h = w[W_H + j]
    ih = w[W_IH + j]
    t0 = w[W_T0 + j]
    omega = w[W_OMEGA + j]
    phase = w[W_PHASE + j]
    famp = w[W_FAMP + j]
    f0 = w[W_F0 + j]
    df = w[W_DF + j]
    two_m_h = w[W_TWO_M_H + j]
    u_target = w[W_U_TARGET + j]
    alpha = w[W_ALPHA + j]
    du_max = w[W_DU_MAX + j]
    fn0 = w[W_FN0 + j]
    gain = w[W_GAIN + j]
    lp = _lugre_params(w, j)
    same_vd = w[W_SAME_VD + j] != 0.0
    sig0 = lp[0]
    a_lin = lp[10]
    w_exc = w[W_W_EXC + j]
    w_visc = w[W_W_VISC + j]
    w_fric = w[W_W_FRIC + j]
    d_fric = w[W_D_FRIC + j]
    x2 = w[W_X2 + j]
    ff2 = w[W_FF2 + j]
    fn_int = w[W_FN_INT + j]
    n_fail = w[W_N_FAIL + j]
    n_slow = w[W_N_SLOW + j]
    for i in range(n_sub):
        frac = (i + 0.5) / n_sub
        if i % _ANCHOR == 0:
            cs, sn = _phase_cs(omega, t0, i, h, phase)
        u, fn, fe = _amp_step(u, u_target, alpha, du_max, fn0, gain)
        z, loss = _reseat(z, fe_old, fe, sig0)
        d_fric += loss
        fe_old = fe
        f_exc = _excitation(famp, cs, f0, df, frac)
        b = two_m_h * v - k * x + f_exc
        if fe != 0.0:
            vb_out, ff, zb, n_eval, done = _newton_solve(
                v + 0.5 * h * acc, -_UNBOUNDED, _UNBOUNDED, 0, z, b, h, fe, lp, same_vd
            )
            if n_eval > _NEWTON_FIXED:
                n_slow += 1.0
            if not done:
                n_fail += 1.0
        else:
            vb_out = 0.0
            ff = 0.0
            zb = z
        vb, z_new, dz_energy, v_new = _lugre_finish(z, zb, fe, vb_out, b, a_lin, sig0, v)
        z = z_new
        x_new, e_exc, e_visc, pf, dx2, dff2 = _ledger_terms(x, c, h, f_exc, vb, ff)
        w_exc += e_exc
        w_visc += e_visc
        w_fric += pf
        d_fric += pf - dz_energy
        x2 += dx2
        ff2 += dff2
        fn_int += h * fn
        acc = (v_new - v) * ih
        x = x_new
        v = v_new
        cs, sn = _rotate(cs, sn, cw, sw)
    w[W_X + j] = x
    w[W_V + j] = v
    w[W_Z + j] = z
    w[W_U + j] = u
    w[W_FN + j] = fn
    w[W_FE + j] = fe_old
    w[W_FF + j] = ff
    w[W_ACC + j] = acc
    w[W_COS + j] = cs
    w[W_SIN + j] = sn
    w[W_W_EXC + j] = w_exc
    w[W_W_VISC + j] = w_visc
    w[W_W_FRIC + j] = w_fric
    w[W_D_FRIC + j] = d_fric
    w[W_X2 + j] = x2
    w[W_FF2 + j] = ff2
    w[W_FN_INT + j] = fn_int
    w[W_N_FAIL + j] = n_fail
    w[W_N_SLOW + j] = n_slow


# ---------------------------------------------------------------------------- Coulomb
@njit(cache=True, error_model="numpy", inline="always")
def _coulomb_lane(w: NDArray[np.float64], j: int, i: int, n_sub: int, frac: float) -> None:
    """One Coulomb substep ``i`` of ``n_sub`` of one lane, split at a stop (module docstring);
    ``frac = (i + 1/2)/n_sub`` places the midpoint in the call (external force)."""
    fe = _amplifier(w, j)
    w[W_FE + j] = fe
    m = w[W_M + j]
    k = w[W_K + j]
    c = w[W_C + j]
    h = w[W_H + j]
    x = w[W_X + j]
    v = w[W_V + j]
    a_lin = w[W_A_LIN + j]
    stuck = w[W_STUCK + j] != 0.0
    f0 = w[W_F0 + j]
    df = w[W_DF + j]
    f_exc = _excitation(w[W_FAMP + j], w[W_COS + j], f0, df, frac)
    hs = h  # duration of the (last part of the) substep booked by _ledger
    b = w[W_TWO_M_H + j] * v - k * x + f_exc
    fc = w[W_MUC + j] * fe
    if stuck and abs(b) <= fc:
        vb = 0.0
        ff = b
        v_new = 0.0
    else:
        stuck = False
        if v > 0.0:
            sdir = 1.0
        elif v < 0.0:
            sdir = -1.0
        elif b > fc:
            sdir = 1.0
        elif b < -fc:
            sdir = -1.0
        else:
            sdir = 0.0
        if sdir == 0.0:  # at rest and held: stick
            vb = 0.0
            ff = b
            v_new = 0.0
            stuck = fe > 0.0
        else:
            vb = (b - sdir * fc) / a_lin
            v_new = 2.0 * vb - v
            ff = sdir * fc
            if v_new * sdir < 0.0:
                # The step would reverse the velocity: split it at the stop instant (linear
                # estimate theta h). Part 1 ends exactly at rest (friction from the momentum
                # balance, ~ sdir fc); part 2 starts from rest: stick while the static balance
                # holds, else slide the other way. Each part is a midpoint step, so the ledger
                # stays exact.
                famp = w[W_FAMP + j]
                omega = w[W_OMEGA + j]
                phase = w[W_PHASE + j]
                theta = v / (v - v_new)
                h1 = theta * h
                h2 = h - h1
                t_step = w[W_T0 + j] + i * h
                # the external force at each part's midpoint (linear in time: its mean there)
                fe1 = famp * math.cos(omega * (t_step + 0.5 * h1) + phase) + (f0 + df * ((i + 0.5 * theta) / n_sub))
                vb1 = 0.5 * v
                ff1 = 2.0 * m * v / h1 - k * x + fe1 - (2.0 * m / h1 + c + 0.5 * k * h1) * vb1
                if ff1 * sdir < 0.0 or h2 <= 1e-12 * h:
                    # stopping would need friction along the motion (or no time is left): no
                    # friction in this step, which stays passive
                    ff = 0.0
                    vb = b / a_lin
                    v_new = 2.0 * vb - v
                    w[W_N_NOFRIC + j] += 1.0
                else:
                    x1 = x + h1 * vb1
                    w[W_W_EXC + j] += h1 * fe1 * vb1
                    w[W_W_VISC + j] += h1 * c * vb1 * vb1
                    pf1 = h1 * ff1 * vb1
                    w[W_W_FRIC + j] += pf1
                    w[W_D_FRIC + j] += pf1
                    w[W_X2 + j] += 0.5 * h1 * (x * x + x1 * x1)
                    w[W_FF2 + j] += h1 * ff1 * ff1
                    w[W_X + j] = x1
                    hs = h2
                    f_exc = famp * math.cos(omega * (t_step + h1 + 0.5 * h2) + phase) + (
                        f0 + df * ((i + theta + 0.5 * (1.0 - theta)) / n_sub)
                    )
                    b2 = f_exc - k * x1
                    if abs(b2) <= fc:
                        vb = 0.0
                        ff = b2
                        v_new = 0.0
                        stuck = fe > 0.0
                    else:
                        sdir2 = 1.0 if b2 > 0.0 else -1.0
                        vb = (b2 - sdir2 * fc) / (2.0 * m / h2 + c + 0.5 * k * h2)
                        ff = sdir2 * fc
                        v_new = 2.0 * vb
    w[W_STUCK + j] = 1.0 if stuck else 0.0
    _ledger(w, j, hs, f_exc, vb, ff, v_new, 0.0)


# ---------------------------------------------------------------------------- blocks
@njit(cache=True, error_model="numpy", inline="always")
def _anchor_lane(w: NDArray[np.float64], j: int, i: int) -> None:
    """Exact cos and sin of the excitation phase at substep i's midpoint."""
    cs, sn = _phase_cs(w[W_OMEGA + j], w[W_T0 + j], i, w[W_H + j], w[W_PHASE + j])
    w[W_COS + j] = cs
    w[W_SIN + j] = sn


@njit(cache=True, error_model="numpy")
def _run_substeps(w: NDArray[np.float64], nl: int, n_sub: int) -> None:
    """Advance the ``nl`` lanes of the block ``w`` by ``n_sub`` substeps: a LuGre block of more
    than ``_SCALAR_MAX_LANES`` lanes in lane loops that are innermost and branch-free, so LLVM
    vectorizes them; any other block one lane after the other in scalar code."""
    n_coul = 0
    same_vd = True
    for j in range(nl):
        n_coul += w[W_COUL + j] != 0.0
        same_vd = same_vd and w[W_SAME_VD + j] != 0.0
    if nl <= _SCALAR_MAX_LANES or n_coul != 0:
        for j in range(nl):
            if w[W_COUL + j] != 0.0:
                _coulomb_lane_run(w, j, n_sub)
            else:
                _lugre_lane_run(w, j, n_sub)
        return
    for i in range(n_sub):
        frac = (i + 0.5) / n_sub  # the substep's midpoint in the call (external force)
        if i % _ANCHOR == 0:
            for j in range(nl):
                _anchor_lane(w, j, i)
        for j in range(nl):
            _lugre_prepare_lane(w, j, frac)
        # at most _NEWTON_FIXED masked passes, no per-lane exit; the block stops when no more
        # than 1/_SCALAR_SHARE of its lanes are open (those finish in the scalar pass). The
        # values do not depend on where a lane finishes (converged lanes keep theirs, the
        # scalar pass continues the same iteration).
        n_eval = 0
        for _k in range(_NEWTON_FIXED):
            n_open = 0
            if same_vd:  # the presets (v_d = v_s): one exponential per evaluation
                for j in range(nl):
                    _lugre_iter_lane(w, j, True)
                    n_open += w[W_DONE + j] == 0.0
            else:
                for j in range(nl):
                    _lugre_iter_lane(w, j, False)
                    n_open += w[W_DONE + j] == 0.0
            n_eval += 1
            if n_open * _SCALAR_SHARE <= nl:
                break
        for j in range(nl):  # the few lanes that need more iterations
            if w[W_DONE + j] == 0.0:
                _lugre_newton_rest(w, j, n_eval)
        for j in range(nl):
            _lugre_finish_lane(w, j)


@njit(cache=True, error_model="numpy", inline="always")
def _coulomb_lane_run(w: NDArray[np.float64], j: int, n_sub: int) -> None:
    """All ``n_sub`` substeps of Coulomb lane j, one after the other (inlined into
    :func:`_run_substeps`, which measured faster than a call)."""
    for i in range(n_sub):
        if i % _ANCHOR == 0:
            _anchor_lane(w, j, i)
        _coulomb_lane(w, j, i, n_sub, (i + 0.5) / n_sub)


@njit(cache=True, error_model="numpy", inline="always")
def _load_lane(w: NDArray[np.float64], j: int, p: NDArray[np.float64], s: NDArray[np.float64], u_cmd: float) -> None:
    """Fill lane j of the block from one AoS parameter row and state row (zeroed ledger)."""
    h = p[P_DT]
    m = p[P_MASS]
    k = p[P_STIFFNESS]
    c = p[P_DAMPING]
    omega = p[P_OMEGA]
    vs = p[P_V_S]
    vd = p[P_V_D]
    sig0 = p[P_SIGMA0]
    muc = p[P_MU_C]
    dmu = p[P_MU_S] - muc
    bw = p[P_AMP_BANDWIDTH]
    w[W_X + j] = s[S_X]
    w[W_V + j] = s[S_V]
    w[W_Z + j] = s[S_Z]
    w[W_U + j] = s[S_U]
    w[W_FN + j] = s[S_FN]
    w[W_FE + j] = max(s[S_FN], 0.0)
    w[W_FF + j] = s[S_FF]
    w[W_ACC + j] = s[S_ACC]
    w[W_STUCK + j] = 1.0 if s[S_STUCK] != 0.0 else 0.0
    w[W_CW + j] = math.cos(omega * h)
    w[W_SW + j] = math.sin(omega * h)
    w[W_COUL + j] = 1.0 if p[P_MODEL] == 1.0 else 0.0
    w[W_M + j] = m
    w[W_K + j] = k
    w[W_C + j] = c
    w[W_FAMP + j] = p[P_AMPLITUDE]
    w[W_OMEGA + j] = omega
    w[W_PHASE + j] = p[P_PHASE]
    w[W_H + j] = h
    w[W_IH + j] = 1.0 / h
    w[W_T0 + j] = s[S_TIME]
    w[W_MUC + j] = muc
    w[W_DMU + j] = dmu
    w[W_DMU_S0 + j] = dmu / sig0
    w[W_IVS + j] = 1.0 / vs
    w[W_TWO_IVS2 + j] = 2.0 / (vs * vs)
    w[W_IVD + j] = 1.0 / vd
    w[W_TWO_IVD2 + j] = 2.0 / (vd * vd)
    w[W_SAME_VD + j] = 1.0 if vd == vs else 0.0
    w[W_SIG0 + j] = sig0
    w[W_SIG1 + j] = p[P_SIGMA1]
    w[W_SIG2 + j] = p[P_SIGMA2]
    w[W_FN0 + j] = p[P_FN_OFFSET]
    w[W_GAIN + j] = p[P_FN_GAIN]
    w[W_U_TARGET + j] = min(max(u_cmd, p[P_U_MIN]), p[P_U_MAX])
    w[W_ALPHA + j] = 1.0 if bw > 1e300 else 1.0 - math.exp(-2.0 * math.pi * bw * h)
    w[W_DU_MAX + j] = p[P_AMP_SLEW] * h
    w[W_A_LIN + j] = 2.0 * m / h + c + 0.5 * k * h
    w[W_TWO_M_H + j] = 2.0 * m / h
    w[W_F0 + j] = p[P_F_EXT0]
    w[W_DF + j] = p[P_F_EXT1] - p[P_F_EXT0]
    for f in (W_W_EXC, W_W_VISC, W_W_FRIC, W_D_FRIC, W_X2, W_FF2, W_FN_INT, W_N_FAIL, W_N_NOFRIC, W_N_SLOW):
        w[f + j] = 0.0


@njit(cache=True, error_model="numpy", inline="always")
def _store_lane(w: NDArray[np.float64], j: int, s: NDArray[np.float64], n_sub: int, out: NDArray[np.float64]) -> None:
    """Write lane j back to its AoS state row and its output row."""
    h = w[W_H + j]
    s[S_TIME] = w[W_T0 + j] + n_sub * h
    s[S_X] = w[W_X + j]
    s[S_V] = w[W_V + j]
    s[S_Z] = w[W_Z + j]
    s[S_U] = w[W_U + j]
    s[S_FN] = w[W_FN + j]
    s[S_STUCK] = w[W_STUCK + j]
    s[S_FF] = w[W_FF + j]
    s[S_ACC] = w[W_ACC + j]
    out[O_W_EXC] = w[W_W_EXC + j]
    out[O_W_VISC] = w[W_W_VISC + j]
    out[O_W_FRIC] = w[W_W_FRIC + j]
    out[O_D_FRIC] = w[W_D_FRIC + j]
    out[O_X2] = w[W_X2 + j]
    out[O_FF2] = w[W_FF2 + j]
    out[O_FN] = w[W_FN_INT + j]
    out[O_TIME] = n_sub * h
    out[O_N_NEWTON_FAIL] = w[W_N_FAIL + j]
    out[O_N_NO_FRICTION] = w[W_N_NOFRIC + j]


@njit(cache=True, error_model="numpy")
def new_block() -> NDArray[np.float64]:
    """Scratch for one block of ``_LANES`` systems (allocated once per call, not per substep)."""
    return np.empty(N_W)


@njit(cache=True, error_model="numpy")
def advance_block(
    p: NDArray[np.float64],
    s: NDArray[np.float64],
    u_cmd: NDArray[np.float64],
    n_sub: int,
    out: NDArray[np.float64],
    start: int,
    stop: int,
    w: NDArray[np.float64],
) -> None:
    """:func:`advance_batch` for the rows ``start:stop`` (at most ``_LANES``) on one thread."""
    p_stride = 0 if p.shape[0] == 1 else 1
    nl = stop - start
    for j in range(nl):
        i = start + j
        _load_lane(w, j, p[i * p_stride], s[i], u_cmd[i])
    _run_substeps(w, nl, n_sub)
    for j in range(nl):
        _store_lane(w, j, s[start + j], n_sub, out[start + j])


# ---------------------------------------------------------------------------- public API
@njit(cache=True, error_model="numpy")
def stored_energy(p: NDArray[np.float64], s: NDArray[np.float64]) -> float:
    """Kinetic + spring + bristle energy (J) of one system."""
    fe = max(s[S_FN], 0.0)
    e: float = 0.5 * p[P_MASS] * s[S_V] * s[S_V] + 0.5 * p[P_STIFFNESS] * s[S_X] * s[S_X]
    if p[P_MODEL] == 0.0:
        e += 0.5 * p[P_SIGMA0] * fe * s[S_Z] * s[S_Z]
    return e


@njit(cache=True, error_model="numpy")
def advance(p: NDArray[np.float64], s: NDArray[np.float64], u_cmd: float, n_sub: int, out: NDArray[np.float64]) -> None:
    """Advance one system by ``n_sub`` substeps of ``p[P_DT]`` under the constant command ``u_cmd``.

    ``s`` (state, see :mod:`.layout`) is updated in place; ``out`` receives the integrals of
    the energy ledger and of the signals over the call (overwritten, not accumulated). A block
    of one lane: the scalar path, which does the lane loops' arithmetic in the same order, hence
    bit-identical to :func:`advance_batch`.
    """
    w = np.empty(N_W)
    _load_lane(w, 0, p, s, u_cmd)
    _run_substeps(w, 1, n_sub)
    _store_lane(w, 0, s, n_sub, out)


@njit(cache=True, error_model="numpy", parallel=True)
def advance_batch(
    p: NDArray[np.float64], s: NDArray[np.float64], u_cmd: NDArray[np.float64], n_sub: int, out: NDArray[np.float64]
) -> None:
    """:func:`advance` for ``N`` independent systems (rows of ``p``, ``s``, ``out``), in blocks of
    ``_LANES`` vectorized systems spread over the threads.

    ``p`` may have one row (shared parameters) or ``N`` rows. Results are bit-identical to
    calling :func:`advance` row by row.
    """
    n = s.shape[0]
    n_blocks = (n + _LANES - 1) // _LANES
    for bi in prange(n_blocks):
        w = new_block()
        start = bi * _LANES
        advance_block(p, s, u_cmd, n_sub, out, start, min(start + _LANES, n), w)


@njit(cache=True, error_model="numpy")
def advance_schedule(
    p: NDArray[np.float64], s: NDArray[np.float64], u_cmds: NDArray[np.float64], n_sub: int, outs: NDArray[np.float64]
) -> None:
    """Apply the commands ``u_cmds[j]`` for ``n_sub`` substeps each; ``outs[j]`` gets step j's integrals."""
    w = np.empty(N_W)
    for j in range(u_cmds.shape[0]):
        _load_lane(w, 0, p, s, u_cmds[j])
        _run_substeps(w, 1, n_sub)
        _store_lane(w, 0, s, n_sub, outs[j])


@njit(cache=True, error_model="numpy", parallel=True)
def advance_schedule_batch(
    p: NDArray[np.float64], s: NDArray[np.float64], u_cmds: NDArray[np.float64], n_sub: int, outs: NDArray[np.float64]
) -> None:
    """:func:`advance_schedule` for ``N`` systems in parallel: ``u_cmds`` (N, K), ``outs`` (N, K, N_OUT)."""
    n = s.shape[0]
    p_stride = 0 if p.shape[0] == 1 else 1
    n_blocks = (n + _LANES - 1) // _LANES
    for bi in prange(n_blocks):
        w = new_block()
        start = bi * _LANES
        nl = min(start + _LANES, n) - start
        for k in range(u_cmds.shape[1]):
            for j in range(nl):
                i = start + j
                _load_lane(w, j, p[i * p_stride], s[i], u_cmds[i, k])
            _run_substeps(w, nl, n_sub)
            for j in range(nl):
                _store_lane(w, j, s[start + j], n_sub, outs[start + j, k])


def new_state(
    params_array: NDArray[np.float64], x0: float = 0.0, v0: float = 0.0, u0: float | None = None
) -> NDArray[np.float64]:
    """A state vector at rest (or at ``x0``, ``v0``) with the command ``u0`` already applied
    (default: the lower end of the command range), bristles relaxed."""
    s = np.zeros(N_STATE, dtype=np.float64)
    s[S_X] = x0
    s[S_V] = v0
    u = params_array[P_U_MIN] if u0 is None else min(max(u0, params_array[P_U_MIN]), params_array[P_U_MAX])
    s[S_U] = u
    s[S_FN] = params_array[P_FN_OFFSET] + params_array[P_FN_GAIN] * u
    return s


__all__ = [
    "N_OUT",
    "advance",
    "advance_batch",
    "advance_block",
    "advance_schedule",
    "advance_schedule_batch",
    "new_block",
    "new_state",
    "stored_energy",
]
