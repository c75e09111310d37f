"""The kernel as it was before the batched SoA rewrite (issue 16), kept for benchmarks/bench_simulator.py only.

A verbatim copy of frictiongym.envs.core.kernel at 9ed65d8 (one system per call, scalar code,
Newton with early exits, one cos per substep); not used by the package.
"""

from __future__ import annotations

import math

import numpy as np
from frictiongym.envs.core.layout import (
    O_D_FRIC,
    O_FF2,
    O_FN,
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
from numba import njit, prange

_NEWTON_MAX_ITER = 60
_EXP_CUTOFF = 40.0


@njit(cache=True)
def _lugre_midpoint_force(vb, z, h, fn, s0, s1, s2, muc, mus, vs, vd):
    """Midpoint friction force F_f(vb) and deflection zb, with their derivatives in vb."""
    q = (vb / vs) * (vb / vs)
    # exp(-40) < 5e-18: below round-off against mu_c, and it skips exp in gross slip
    e = math.exp(-q) if q < _EXP_CUTOFF else 0.0
    inv_g = s0 / (muc + (mus - muc) * e)  # Eq. (5c): sigma0 g(v) = F_c + (F_s - F_c) exp(-(v/v_s)^2)
    av = abs(vb)
    rho = av * inv_g
    inv_denom = 1.0 / (1.0 + 0.5 * h * rho)
    zb = (z + 0.5 * h * vb) * inv_denom
    zd = vb - rho * zb  # Eq. (5b) at the midpoint
    if math.isinf(vd):
        s1v = s1
        ds1 = 0.0
    else:
        qd = (vb / vd) * (vb / vd)
        e1 = e if vd == vs else (math.exp(-qd) if qd < _EXP_CUTOFF else 0.0)
        s1v = s1 * e1
        ds1 = -2.0 * vb / (vd * vd) * s1v
    ff = fn * (s0 * zb + s1v * zd + s2 * vb)  # Eq. (5a)
    sgn = 1.0 if vb > 0.0 else (-1.0 if vb < 0.0 else 0.0)
    # d(1/g)/dv = -g'/g^2 with g' = (F_s - F_c)/sigma0 e (-2 v / v_s^2)
    d_inv_g = (mus - muc) * e * (2.0 * vb / (vs * vs)) * inv_g * inv_g / s0
    drho = sgn * inv_g + av * d_inv_g
    dzb = 0.5 * h * (1.0 - zb * drho) * inv_denom
    dzd = 1.0 - drho * zb - rho * dzb
    dff = fn * (s0 * dzb + ds1 * zd + s1v * dzd + s2)
    return ff, dff, zb, dzb


@njit(cache=True)
def stored_energy(p: np.ndarray, s: np.ndarray) -> float:
    """Kinetic + spring + bristle energy (J) of one system."""
    fe = max(s[S_FN], 0.0)
    e = 0.5 * p[P_MASS] * s[S_V] * s[S_V] + 0.5 * p[P_STIFFNESS] * s[S_X] * s[S_X]
    if p[P_MODEL] == 0.0:
        e += 0.5 * p[P_SIGMA0] * fe * s[S_Z] * s[S_Z]
    return e


@njit(cache=True)
def advance(p: np.ndarray, s: np.ndarray, u_cmd: float, n_sub: int, out: np.ndarray) -> None:
    """Advance one system by ``n_sub`` substeps of ``p[P_DT]`` under the constant command ``u_cmd``.

    ``s`` (state, see :mod:`.layout`) is updated in place; ``out`` receives the integrals of
    the energy ledger and of the signals over the call (overwritten, not accumulated).
    """
    m = p[P_MASS]
    k = p[P_STIFFNESS]
    c = p[P_DAMPING]
    w = p[P_OMEGA]
    famp = p[P_AMPLITUDE]
    phase = p[P_PHASE]
    coulomb = p[P_MODEL] == 1.0
    muc = p[P_MU_C]
    mus = p[P_MU_S]
    vs = p[P_V_S]
    s0 = p[P_SIGMA0]
    s1 = p[P_SIGMA1]
    s2 = p[P_SIGMA2]
    vd = p[P_V_D]
    fn0 = p[P_FN_OFFSET]
    gain = p[P_FN_GAIN]
    h = p[P_DT]
    u_target = min(max(u_cmd, p[P_U_MIN]), p[P_U_MAX])
    bw = p[P_AMP_BANDWIDTH]
    alpha = 1.0 if math.isinf(bw) else 1.0 - math.exp(-2.0 * math.pi * bw * h)
    du_max = p[P_AMP_SLEW] * h

    a_lin = 2.0 * m / h + c + 0.5 * k * h
    t0 = s[S_TIME]
    x = s[S_X]
    v = s[S_V]
    z = s[S_Z]
    u = s[S_U]
    fe_old = max(s[S_FN], 0.0)
    stuck = s[S_STUCK] != 0.0
    ff = s[S_FF]
    acc = s[S_ACC]
    fn = s[S_FN]

    w_exc = 0.0
    w_visc = 0.0
    w_fric = 0.0
    d_fric = 0.0
    x2 = 0.0
    ff2 = 0.0
    fn_int = 0.0

    for i in range(n_sub):
        # ---- actuator: first-order lag then slew-rate limit
        du = alpha * (u_target - u)
        if du > du_max:
            du = du_max
        elif du < -du_max:
            du = -du_max
        u = u + du
        fn = fn0 + gain * u
        fe = max(fn, 0.0)
        # ---- passive (re)loading of the bristles, see module docstring
        if not coulomb and fe != fe_old:
            e_before = 0.5 * s0 * fe_old * z * z
            if fe == 0.0:
                z = 0.0
            elif fe > fe_old:
                z = z * (fe_old / fe)
            d_fric += e_before - 0.5 * s0 * fe * z * z
        fe_old = fe

        # one cos per substep: a rotation recurrence would be cheaper, but its multiply-adds
        # compiled in different contexts broke batched == scalar bit-identity
        f_exc = famp * math.cos(w * (t0 + (i + 0.5) * h) + phase)
        hs = h  # duration of the (last part of the) substep integrated below
        v_start = v
        b = 2.0 * m * v / h - k * x + f_exc  # residual r(vb) = a_lin vb - b + F_f(vb)

        if coulomb:
            fc = muc * fe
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
                    if v_new * sdir < 0.0:
                        # The step would reverse the velocity: split it at the stop instant
                        # (linear estimate theta h). Part 1 ends exactly at rest (friction from
                        # the momentum balance, ~ sdir fc); part 2 starts from rest: stick while
                        # the static balance holds, else slide the other way. Each part is a
                        # midpoint step, so the ledger stays exact.
                        theta = v / (v - v_new)
                        h1 = theta * h
                        h2 = h - h1
                        t_step = t0 + i * h
                        fe1 = famp * math.cos(w * (t_step + 0.5 * h1) + phase)
                        vb1 = 0.5 * v
                        ff1 = 2.0 * m * v / h1 - k * x + fe1 - (2.0 * m / h1 + c + 0.5 * k * h1) * vb1
                        if ff1 * sdir < 0.0 or h2 <= 1e-12 * h:
                            # stopping would need friction along the motion (or no time is
                            # left): no friction in this step, which stays passive
                            ff = 0.0
                            vb = b / a_lin
                            v_new = 2.0 * vb - v
                        else:
                            x1 = x + h1 * vb1
                            w_exc += h1 * fe1 * vb1
                            w_visc += h1 * c * vb1 * vb1
                            pf1 = h1 * ff1 * vb1
                            w_fric += pf1
                            d_fric += pf1
                            x2 += 0.5 * h1 * (x * x + x1 * x1)
                            ff2 += h1 * ff1 * ff1
                            x = x1
                            hs = h2
                            f_exc = famp * math.cos(w * (t_step + h1 + 0.5 * h2) + phase)
                            b2 = f_exc - k * x1
                            if abs(b2) <= fc:
                                vb = 0.0
                                ff = b2
                                v_new = 0.0
                                stuck = fe > 0.0
                            else:
                                s2 = 1.0 if b2 > 0.0 else -1.0
                                vb = (b2 - s2 * fc) / (2.0 * m / h2 + c + 0.5 * k * h2)
                                ff = s2 * fc
                                v_new = 2.0 * vb
                    else:
                        ff = sdir * fc
            dz_energy = 0.0
            z_new = z
        else:
            if fe == 0.0:
                ff = 0.0
                vb = b / a_lin
                z_new = 0.0
                dz_energy = 0.0
            else:
                # Newton on r(vb) = a_lin vb - b + F_f(vb), strictly increasing, kept in a bracket
                vb = v + 0.5 * h * acc  # explicit predictor: Newton then needs 1-2 iterations
                lo = -math.inf
                hi = math.inf
                zb = z
                converged = False
                for _ in range(_NEWTON_MAX_ITER):
                    ff, dff, zb, dzb = _lugre_midpoint_force(vb, z, h, fe, s0, s1, s2, muc, mus, vs, vd)
                    r = a_lin * vb - b + ff
                    d = a_lin + dff
                    if d <= 0.0:
                        d = a_lin
                    step = r / d
                    if abs(step) <= 1e-9 * abs(vb) + 1e-13:
                        # converged: the last Newton update is applied to F_f and zb to first
                        # order (error ~ step^2), which keeps the momentum balance exact
                        ff -= dff * step
                        zb -= dzb * step
                        vb -= step
                        converged = True
                        break
                    if r < 0.0:
                        lo = vb
                    else:
                        hi = vb
                    vn = vb - step
                    if not (vn > lo and vn < hi) and not (math.isinf(lo) or math.isinf(hi)):
                        vn = 0.5 * (lo + hi)
                    vb = vn
                if not converged:  # bracket exhausted at round-off level: use the last iterate
                    ff, dff, zb, dzb = _lugre_midpoint_force(vb, z, h, fe, s0, s1, s2, muc, mus, vs, vd)
                z_new = 2.0 * zb - z
                dz_energy = s0 * fe * zb * (z_new - z)
            v_new = 2.0 * vb - v

        x_new = x + hs * vb
        w_exc += hs * f_exc * vb
        w_visc += hs * c * vb * vb
        pf = hs * ff * vb
        w_fric += pf
        d_fric += pf - dz_energy
        x2 += 0.5 * hs * (x * x + x_new * x_new)
        ff2 += hs * ff * ff
        fn_int += h * fn
        acc = (v_new - v_start) / h
        x = x_new
        v = v_new
        z = z_new

    s[S_TIME] = t0 + n_sub * h
    s[S_X] = x
    s[S_V] = v
    s[S_Z] = z
    s[S_U] = u
    s[S_FN] = fn
    s[S_STUCK] = 1.0 if stuck else 0.0
    s[S_FF] = ff
    s[S_ACC] = acc
    out[O_W_EXC] = w_exc
    out[O_W_VISC] = w_visc
    out[O_W_FRIC] = w_fric
    out[O_D_FRIC] = d_fric
    out[O_X2] = x2
    out[O_FF2] = ff2
    out[O_FN] = fn_int
    out[O_TIME] = n_sub * h


@njit(cache=True, parallel=True)
def advance_batch(p: np.ndarray, s: np.ndarray, u_cmd: np.ndarray, n_sub: int, out: np.ndarray) -> None:
    """:func:`advance` for ``N`` independent systems in parallel (rows of ``p``, ``s``, ``out``).

    ``p`` may have one row (shared parameters) or ``N`` rows. Results are bit-identical to
    calling :func:`advance` row by row.
    """
    n = s.shape[0]
    p_stride = 0 if p.shape[0] == 1 else 1  # one shared parameter row, or one per system
    for i in prange(n):
        row = i * p_stride
        advance(p[row], s[i], u_cmd[i], n_sub, out[i])


@njit(cache=True)
def advance_schedule(p: np.ndarray, s: np.ndarray, u_cmds: np.ndarray, n_sub: int, outs: np.ndarray) -> None:
    """Apply the commands ``u_cmds[j]`` for ``n_sub`` substeps each; ``outs[j]`` gets step j's integrals."""
    for j in range(u_cmds.shape[0]):
        advance(p, s, u_cmds[j], n_sub, outs[j])


@njit(cache=True, parallel=True)
def advance_schedule_batch(p: np.ndarray, s: np.ndarray, u_cmds: np.ndarray, n_sub: int, outs: np.ndarray) -> None:
    """:func:`advance_schedule` for ``N`` systems in parallel: ``u_cmds`` (N, K), ``outs`` (N, K, N_OUT)."""
    n = s.shape[0]
    p_stride = 0 if p.shape[0] == 1 else 1  # one shared parameter row, or one per system
    for i in prange(n):
        row = i * p_stride
        advance_schedule(p[row], s[i], u_cmds[i], n_sub, outs[i])
