"""A storage-function (dissipation-inequality) upper bound on the power the kernel's LuGre contact takes.

What is bounded
---------------
The mean contact power ``(1 / (K h)) sum_i h f_i vb_i`` (W) over a periodic steady state of the
kernel (:mod:`frictiongym.envs.core.kernel`) that repeats after ``K`` substeps of ``h = dt``
(``K h`` = ``L`` excitation periods, the smallest such ``L``), for **every** normal-force
programme ``F_N(t)`` in ``[0, F_N,max]`` (any timing, so the 2 kHz zero-order hold and the
amplifier are covered without being used), **conditional on the kernel property (K)** below:
every periodic steady state whose substeps all keep (K) is covered. (K) is proved below a
midpoint speed of ``2 mu_s / (sigma0 dt)`` and is *not* a property of every kernel trajectory:
near resonance (ideal preset, 44 Hz, random commands with long contact-free spells) the
bristle update overshoots at high speed and ``sigma0 |z|`` exceeds ``mu_s`` by about 1 %
(``tests/test_lugre_bound.py``), so the value is a conditional bound, reported as such by
:func:`frictiongym.envs.core.certificates.scenario_bounds`. In a periodic steady
state the bristle energy returns to its value, so this is the ledger's contact dissipation
``D / T``. Over a window of ``n`` substeps that is not periodic the same certificate gives
``D / (n h) <= p + (V_0(X_0) - V_n(X_n) + S_0 - S_n) / (n h)``, the bound plus a boundary term that
vanishes as the window grows along a bounded trajectory.

Proof
-----
1. *Plant.* One substep of the implicit midpoint rule is, with ``vb = (v_i + v_{i+1}) / 2``,
   ``x_{i+1} = x_i + h vb`` and ``m (v_{i+1} - v_i) = h (e_i - c vb - k (x_i + x_{i+1}) / 2 - f_i)``,
   ``e_i = F cos(omega (i + 1/2) h + phase)`` the excitation at the substep's midpoint and
   ``f_i`` the friction force the scheme applies (``F_f`` of the ledger). Solved for ``vb``:
   ``vb = (2 m v_i + h e_i - h k x_i - h f_i) / (2 m + h c + k h^2 / 2)``: ``(x_{i+1}, v_{i+1})``
   and ``vb`` are affine in ``(x_i, v_i, f_i)``, exactly as the kernel computes them.
2. *Contact* (per unit normal force ``N``: ``sigma0`` 1/m, ``sigma1(v) = sigma1 exp(-(v/v_d)^2)``
   and ``sigma2`` s/m, ``s(v) = mu_c + (mu_s - mu_c) exp(-(v/v_s)^2)``). The kernel takes
   ``zb (1 + h rho / 2) = z_i + h vb / 2`` with ``rho = sigma0 |vb| / s(vb)``,
   ``z_{i+1} = 2 zb - z_i`` and ``f_i = N (sigma0 zb kappa + (sigma1(vb) + sigma2) vb)``,
   ``kappa = 1 - sigma1(vb) |vb| / s(vb)``. Its bristle energy is ``S = sigma0 N z^2 / 2``; at a
   change of ``N`` (start of a substep) it is reseated passively (``S`` can only fall, the loss
   booked as dissipation); ``N = 0`` gives ``f = 0`` and ``z = 0``.
3. *Kernel property (K):* ``|sigma0 z| <= mu_s`` at every substep. It holds in continuous time
   (``d|z|/dt <= 0`` whenever ``sigma0 |z| >= s(v)``). For the scheme: at fixed ``vb`` the update
   is ``z_{i+1} - g = r (z_i - g)`` with ``g = s(vb) sgn(vb) / sigma0`` and
   ``r = (1 - a) / (1 + a)``, ``a = h |vb| sigma0 / (2 s(vb))``. If ``a <= 1``, ``z_{i+1}`` lies
   between ``z_i`` and ``g``, both in ``[-mu_s, mu_s] / sigma0``; if ``a > 1`` the worst start
   ``z_i = -mu_s sgn(vb) / sigma0`` gives ``sigma0 |z_{i+1}| <= mu_s`` iff ``a <= mu_s / s``, i.e.
   ``|vb| <= 2 mu_s / (sigma0 h)`` (:attr:`Envelope.speed_proved`, 1.5 m/s on the ideal preset).
   So (K) is **proved for every substep whose midpoint speed is below that** and is otherwise an
   assumption, one the kernel can break (above) (programmes reaching 1.66 m/s on the ideal preset are known; the shipped best
   known at 80 Hz, replayed from rest, peaks at 0.77 m/s), checked substep by substep on random
   and best-known programmes in ``tests/test_lugre_bound.py``. Reseating
   keeps (K) (``|z|`` falls or ``z`` is zeroed). The zb of a substep lies between ``z_i`` and
   ``g``, so ``|sigma0 zb| <= mu_s`` as well.
4. *Envelope* (every substep; ``A = mu_s N_max``, ``B = sigma2 N_max``, ``sg = sgn(vb)``,
   ``w = sigma0 z sg`` and ``u = sigma0 zb sg / s(vb)``, dimensionless):
   (E0) ``kappa >= 0``, i.e. ``sigma1(v) |v| <= s(v)`` at every speed, so that
   ``sg f_i = N (u s kappa + (sigma1 + sigma2) |vb|)`` with ``0 <= kappa <= 1``. It is a property
   of the parameters, not of the kernel: :class:`DamperParams` admits ``sigma1(v) |v|`` up to
   ``4 mu_c``, so it is checked (:func:`sliding_margin`, ``min_v s(v) - sigma1(v) |v|``: 0.49 on
   both presets, ``sigma1 v_d / sqrt(2 e) = 0.096`` ideal) and where it fails no certificate is
   returned. (E2), (E3) and (E5)-(E7) use it.
   (E1) ``h f_i vb >= S_{i+1} - S_i``: the discrete dissipation
   ``h N (s |vb| u^2 - sigma1 vb^2 u + (sigma1 + sigma2) vb^2)`` (``u = sigma0 zb sg / s``) is a
   quadratic in ``u`` that is non-negative since ``sigma1(v)^2 |v| <= 4 s(v) (sigma1(v) + sigma2)``
   (checked by :func:`passivity_margin`), and reseating only lowers ``S``; it needs no (K).
   (E2) ``sg f_i <= A + B |vb|``: ``sigma0 zb kappa + sigma1 vb <= mu_s kappa + sigma1 |vb| =
   mu_s + sigma1 |vb| (1 - mu_s / s) <= mu_s`` by (K), and ``N <= N_max``.
   (E3) ``sg f_i >= -A`` (by (K), the viscous parts having the sign of ``vb``).
   (E4) ``0 <= S_i <= S_max = N_max mu_s^2 / (2 sigma0)`` by (K).
   (E5) *Sliding caps.* With ``u = sigma0 zb sg / s(vb)``, ``sg f_i - N (s(vb) + sigma2 |vb|) =
   N (u - 1) (s - sigma1(vb) |vb|)`` and, at fixed ``N``, ``S_{i+1} - S~_i = -h N s |vb| u (u - 1)``
   (``S~_i <= S_i`` the energy after reseating). By (E0) ``s - sigma1(vb) |vb| >= 0``: if
   ``S_{i+1} >= S_i`` (so ``S_{i+1} >= S~_i``) then ``0 <= u <= 1`` and
   ``sg f_i <= N_max (s(vb) + sigma2 |vb|)``, which for ``|vb| >= v_a = 2 v_s`` is ``<= N_max (s(v_a) + sigma2 |vb|)`` (``s`` falls with ``|v|``); in all
   cases ``f_i vb <= N_max (mu_c |vb| + sigma2 vb^2) + (mu_s - mu_c) N_max v_s / sqrt(2 e) +
   max(0, S_i - S_{i+1}) / h`` (``|v| exp(-(v/v_s)^2) <= v_s / sqrt(2 e)``): a sliding contact
   exceeds its Stribeck force only with energy its bristles give up.
   So every substep lies in one of four pieces per sign of ``vb`` (a union of polyhedra, one
   with a quadratic cap): *slow semi-active* ``S_{i+1} >= S_i``, ``|vb| <= v_a``,
   ``0 <= sg f_i <= A + B |vb|``; *fast semi-active* ``S_{i+1} >= S_i``, ``|vb| >= v_a``,
   ``0 <= sg f_i <= N_max s(v_a) + B |vb|``; *unloading semi-active* ``S_{i+1} <= S_i``,
   ``0 <= sg f_i <= A + B |vb|`` and the cap of (E5); and *release* ``-A <= sg f_i <= 0``, where
   by (E1) ``S_{i+1} <= S_i``: the contact pushes the mass along its motion only with energy its
   bristles stored, at most ``S_max`` (:attr:`Envelope.stored_max`) in all.
5. *Certificate.* For a number ``p`` and storages ``V_i(x, v, S) = [x v 1 S] P_i [x v 1 S]^T``
   (``V_K = V_0``), suppose that for every ``i`` and every point of every piece
   ``Q_i = p + (V_{i+1}(x_{i+1}, v_{i+1}, S_{i+1}) - V_i(x_i, v_i, S_i)) / h - f_i vb >= 0``.
   Summing over a period, ``V`` telescopes and ``sum_i h f_i vb <= K h p``: the mean contact
   power is at most ``p``. Sufficient for ``Q_i >= 0`` on a piece (S-procedure): ``Q_i`` minus
   ``lambda (f_i vb - (S_{i+1} - S_i) / h)`` minus a non-negative combination of the pairwise
   products of the piece's linear constraints (the sign and speed of ``vb``, the force bounds,
   (E4), the sign of ``S_{i+1} - S_i``) and, on the unloading piece, a multiple of the cap of (E5)
   is a positive-semidefinite quadratic form in
   ``(x_i, v_i, f_i, S_i, S_{i+1}, 1)``; with ``split`` the storage also depends on the sign of
   ``v_i`` and the pieces are refined (step 6). The smallest such ``p`` is a
   semidefinite programme, solved here with Clarabel (Goulart & Chen, arXiv:2405.12762). The
   programme is solved with every matrix ``>= 1e-6 I`` (W) and :attr:`LugreBound.residual_w` is the
   smallest eigenvalue of the returned certificate's matrices (multipliers clipped at 0): where it
   is ``>= 0`` the returned ``p`` is certified up to the round-off of that eigenvalue check.
6. *Split certificate* (``split=True``; the benchmark's nominal pair). Each substep boundary has
   a storage class, the sign of ``v_i`` (class 0 ``v_i >= 0``, class 1 ``v_i <= 0``; at
   ``v_i = 0`` either, the same one for the substep ending there and the one starting there, so
   the sum still telescopes), each class its own ``P_i``; a piece carries the rows
   ``+-v_i >= 0`` and ``+-v_{i+1} >= 0`` of its two classes (``v_{i+1}`` affine, step 1). A
   substep that *keeps* its class has ``sg`` equal to it (``v_i, v_{i+1} >= 0`` give
   ``vb >= 0``), and its pieces of step 4 are cut by the midpoint speed ``|vb|`` into bins
   ``lo <= |vb| <= hi``: loading (``S_{i+1} >= S_i``) over ``[0, v_a]``, ``[v_a, v_o]`` and
   ``[v_o, inf)``, with ``v_o = 2 mu_c / (sigma0 h)`` (:attr:`Envelope.speed_overshoot`: 1.0 m/s
   ideal, 0.83 m/s paper), unloading semi-active (``S_{i+1} <= S_i``, ``sg f_i >= 0``) over
   ``[0, v_a]``, ``[v_a, 0.25]``, ``[0.25, 0.5]`` and ``[0.5, inf)`` m/s (``v_a`` and
   :data:`UNLOAD_CUTS`, sorted), release uncut. A substep that *changes* class (a reversal of
   ``v``) has the loading, unloading and release pieces of step 4 for either sign of ``vb``,
   each uncut (``lo = 0``, ``hi = inf``), so the loading one with ``lo = 0`` caps ``sg f_i`` at
   ``A + B |vb|``. Bins and pieces cover every substep (each speed lies in a bin, each substep
   is loading, unloading semi-active or release, step 4). On a bin with ``lo > 0`` the piece
   also has (every substep; N (N), S (J), h (s), speeds (m/s)):
   (E5') loading: ``sg f_i <= N_max s(lo) + B |vb|``: (E5) with ``0 <= u <= 1`` gives
   ``sg f_i <= N (s(vb) + sigma2 |vb|)``, and ``s(vb) <= s(lo)`` (``s`` falls with ``|v|``),
   ``N <= N_max``. No (K).
   (E6) *Sliding excess paid by the bristles*, unloading:
   ``sg f_i <= N_max s(lo) + B |vb| + (S_i - S_{i+1}) / (h lo)``, and the cap of (E5) at the bin's
   Stribeck force, ``f_i vb <= N_max (s(lo) |vb| + sigma2 vb^2) + (S_i - S_{i+1}) / h``. If
   ``u >= 1``, (E5)'s identities give ``N (u - 1) = (S~_i - S_{i+1}) / (h s |vb| u) >= 0`` and so
   ``sg f_i - N (s + sigma2 |vb|) = (S~_i - S_{i+1}) (s - sigma1 |vb|) / (h s |vb| u) <=
   (S~_i - S_{i+1}) / (h |vb|) <= (S_i - S_{i+1}) / (h lo)`` (by (E0) ``0 <= s - sigma1 |vb| <= s``;
   ``u >= 1``; ``S~_i <= S_i``; ``|vb| >= lo``); if ``u < 1``, ``sg f_i <= N (s + sigma2 |vb|)``
   by (E0), and ``S_i - S_{i+1} >= 0`` on the piece. With ``s(vb) <= s(lo)``, ``N <= N_max``
   the linear row follows, and multiplying the middle bound by ``|vb|`` instead of ``lo`` the
   cap. No (K).
   (E7) *Loading cap*, loading with ``hi`` finite: ``S_{i+1} <= N_max F^2 / (2 sigma0)``,
   ``F = s(lo) (1 + q) + q mu_s``, ``q = max(0, (a - 1) / (a + 1))``,
   ``a = h hi sigma0 / (2 s(hi))`` (:func:`_load_cap`; imposed where it is below ``S_max``). Step
   3's update is ``w_{i+1} = s + r (w~_i - s)`` (``w~_i`` after reseating), with
   ``r = (1 - a') / (1 + a')``, ``a' = h |vb| sigma0 / (2 s(vb)) <= a`` (``a'`` grows with
   ``|vb|``). If ``r >= 0``, ``w_{i+1}`` lies between ``w~_i`` and ``s`` and, as ``r < 1``
   (``|vb| >= lo > 0``), ``|w_{i+1}| < |w~_i|`` wherever ``|w~_i| > s``: loading
   (``|w_{i+1}| >= |w~_i|`` at the substep's ``N``) leaves ``|w_{i+1}| <= s(vb) <= s(lo)``, no
   (K) used; if ``r < 0``, ``|r| <= q`` and
   ``|w_{i+1}| <= s (1 + |r|) + |r| |w~_i| <= F`` by (K). Then
   ``S_{i+1} = N w_{i+1}^2 / (2 sigma0)``. The bins that get it are ``[v_a, v_o]``, where
   ``a <= mu_c / s(v_o) <= 1``, ``q = 0`` and the cap is ``N_max s(v_a)^2 / (2 sigma0)``
   (0.45 ``S_max`` ideal): a contact loading faster than ``v_a`` cannot store the stiction-level
   energy; above ``v_o`` the bristle update may overshoot and ``F >= mu_s``: no cap.
   The S-procedure of step 5 then uses, per piece, these rows with those of step 4 and (E4).

What makes it loose (measured on the ideal preset, 200 Hz, K = 250, no split; best known 12.42 W):
the certificate gives 22.82 W; an earlier variant (23.2 W: storage without ``S`` cross terms, no
speed split) gives 17.1 W with ``mu_s`` lowered to ``mu_c`` and 16.0 W with ``sigma2 = 0`` as
well, so most of the gap comes with the stiction-level force cap ``A`` (a clamp may hold
``mu_s N_max``); without the split the unloading piece keeps ``A`` at every speed, its Stribeck
cap (E5) entering only through one multiplier. The split certificate (step 6), whose speed bins
bring the Stribeck force into the loading (E5', E7) and unloading (E6) rows above ``v_a``, gives
58.59 W at ideal 80 Hz (K = 625; 1.481 x the best known 39.57 W) against 60.82 W unsplit
(1.537 x), and 5.541 W against 5.626 W on the paper preset (1.496 x against 1.519 x), 3.7 % and
1.5 % lower, at 8 x and 5.5 x the solve time (234 s against 29 s and 176 s against 32 s, one
run of ``benchmarks/lugre_bound.py --split-nominal`` on 2 shared cores; residuals 1.0e-6 W, so
certified). ``A`` stays on the pieces below ``v_a`` and on those of a velocity reversal, uncut.
On the Coulomb model (``mu_s = mu_c``, ``sigma2 = 0``) a prototype of the same construction with
the sign split gives 37.0 W at ideal 80 Hz against a known 36.4 W. Further: the storage is
quadratic in ``(x, v, S)`` on each piece; the release piece may be used at any substep with
stored energy (real LuGre releases only after a velocity reversal, over at most
``2 mu_s / sigma0`` of travel); ``N`` is free at every substep (the 2 kHz hold is not used).
"""

from __future__ import annotations

import functools
import math
import time
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np
from scipy import sparse

from .params import DamperParams

#: Largest number of excitation periods searched for a substep-periodic steady state.
MAX_PERIODS = 12
#: Default cap on the substeps of the certificate (its size and solve time grow with them).
DEFAULT_MAX_SUBSTEPS = 1300
# Scales of (x, v, f, S, S', 1) and of the storage (m, m/s, N, J, J, -; J) for conditioning.
_SCALES = np.array([1e-3, 1.0, 100.0, 1e-3, 1e-3, 1.0])
_ENERGY_SCALE = 1e-3
#: The certificate is solved with every matrix >= _MARGIN I (W), so that round-off in the
#: solver's answer cannot make it indefinite (:attr:`LugreBound.residual_w` checks).
_MARGIN = 1e-6
_TRI4 = tuple((a, b) for a in range(4) for b in range(a, 4))  # entries of a storage (x, v, 1, S)
_N_STORE = len(_TRI4)


@dataclass(frozen=True)
class Envelope:
    """Constants of the admissible set (module docstring, step 4)."""

    cap_static: float  # A = mu_s F_N,max (N)
    cap_viscous: float  # B = sigma2 F_N,max (N s/m)
    stored_max: float  # S_max = F_N,max mu_s^2 / (2 sigma0) (J)
    speed_proved: float  # 2 mu_s / (sigma0 dt) (m/s): (K) is proved at midpoint speeds below it
    cap_kinetic: float  # mu_c F_N,max (N)
    stribeck_excess: float  # (mu_s - mu_c) F_N,max v_s / sqrt(2 e) (W)
    speed_split: float  # v_a = 2 v_s (m/s)
    cap_sliding: float  # s(v_a) F_N,max (N)
    speed_overshoot: float = math.inf  # 2 mu_c / (sigma0 dt) (m/s): no bristle overshoot below it


def envelope(params: DamperParams) -> Envelope:
    """The envelope constants of a LuGre scenario (module docstring)."""
    _check_lugre(params)
    nmax = params.normal_force_max
    return Envelope(
        cap_static=params.mu_s * nmax,
        cap_viscous=params.sigma2 * nmax,
        stored_max=nmax * params.mu_s**2 / (2.0 * params.sigma0),
        speed_proved=2.0 * params.mu_s / (params.sigma0 * params.dt),
        cap_kinetic=params.mu_c * nmax,
        stribeck_excess=(params.mu_s - params.mu_c) * nmax * params.v_s / math.sqrt(2.0 * math.e),
        speed_split=2.0 * params.v_s,
        cap_sliding=(params.mu_c + (params.mu_s - params.mu_c) * math.exp(-4.0)) * nmax,
        speed_overshoot=2.0 * params.mu_c / (params.sigma0 * params.dt),
    )


def passivity_margin(params: DamperParams, samples: int = 20001) -> float:
    """``min_v 4 s(v) (sigma1(v) + sigma2) - sigma1(v)^2 |v|`` over ``|v| <= 50 v_s`` and beyond
    (1/m... per unit normal force; >= 0 means (E1) holds: beyond ``50 v_s`` ``sigma1(v)``
    vanishes to round-off, leaving ``4 mu_c sigma2 >= 0``)."""
    _check_lugre(params)
    v = np.linspace(0.0, 50.0 * params.v_s, samples)
    s = params.mu_c + (params.mu_s - params.mu_c) * np.exp(-((v / params.v_s) ** 2))
    s1 = params.sigma1 * (np.exp(-((v / params.v_d) ** 2)) if math.isfinite(params.v_d) else np.ones_like(v))
    return float(np.min(4.0 * s * (s1 + params.sigma2) - s1 * s1 * v))


def sliding_margin(params: DamperParams, samples: int = 20001) -> float:
    """``min_v s(v) - sigma1(v) |v|`` per unit normal force (-), over ``|v| <= max(50 v_s, 10 v_d)``
    and beyond: >= 0 means (E0), ``kappa >= 0`` at every speed (beyond ``10 v_d``
    ``sigma1(v) |v|`` vanishes to round-off; a constant ``sigma1 > 0`` (``v_d = inf``) fails)."""
    _check_lugre(params)
    if not math.isfinite(params.v_d):
        return -math.inf if params.sigma1 > 0.0 else params.mu_c
    v = np.linspace(0.0, max(50.0 * params.v_s, 10.0 * params.v_d), samples)
    s = params.mu_c + (params.mu_s - params.mu_c) * np.exp(-((v / params.v_s) ** 2))
    return float(np.min(s - params.sigma1 * np.exp(-((v / params.v_d) ** 2)) * v))


def _check_lugre(params: DamperParams) -> None:
    if params.friction_model != "lugre":
        raise ValueError(f"friction_model must be 'lugre' for the LuGre bound, got {params.friction_model!r}")


def periodic_substeps(params: DamperParams, max_periods: int = MAX_PERIODS) -> tuple[int, int] | None:
    """``(K, L)``: the fewest substeps ``K`` spanning a whole number ``L <= max_periods`` of
    excitation periods (``K dt = L / f`` to 1e-9 relative), or None."""
    for periods in range(1, max_periods + 1):
        k = periods / (params.frequency * params.dt)
        if abs(k - round(k)) <= 1e-9 * k:
            return int(round(k)), periods
    return None


def _sym(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return 0.5 * (np.outer(a, b) + np.outer(b, a))


def _substep_forms(params: DamperParams, i: int) -> dict[str, np.ndarray]:
    """Affine forms over the scaled ``y = (x, v, f, S, S', 1)`` of substep ``i``: ``vb``, ``v'``,
    the storage basis ``z = (x, v, 1)`` and its rate ``(z' - z) / h`` (exact, no cancellation)."""
    m, k, c, h = params.mass, params.stiffness, params.damping, params.dt
    x, v, f, _, _, one = np.eye(6) * _SCALES
    e = params.amplitude * math.cos(params.omega * (i + 0.5) * h + params.phase)
    den = 2.0 * m + h * c + k * h * h / 2.0
    vb = (2.0 * m * v + h * e * one - h * k * x - h * f) / den
    dv = 2.0 * (e * one - k * x - f - (c + k * h / 2.0) * v) / den
    z0 = np.stack([x / _SCALES[0], v / _SCALES[1], one])
    dz = np.stack([vb / _SCALES[0], dv / _SCALES[1], 0.0 * one])
    return {"vb": vb, "v1": v + h * dv, "z0": z0, "dz": dz}


#: Speed cuts (m/s) of the unloading pieces of the split certificate beyond ``v_a`` (step 6).
UNLOAD_CUTS: tuple[float, ...] = (0.25, 0.5)
Piece = tuple[int, int, float, int, float, float]


def _pieces(env: Envelope, split: bool) -> list[Piece]:
    """(storage class of substep i, of substep i + 1, sign of vb, kind, lo, hi) of every piece:
    kind 0 semi-active with ``S_{i+1} >= S_i`` (loading), 2 semi-active with ``S_{i+1} <= S_i``
    (unloading), 3 release, each over the speeds ``lo <= |vb| <= hi`` (module docstring, steps
    4 and 6). Without ``split`` one storage class; with it the class is the sign of ``v``, and
    the pieces that keep it are cut by speed (loading at ``v_a`` and ``v_o``, unloading at
    ``v_a`` and :data:`UNLOAD_CUTS`)."""
    inf = math.inf
    if not split:
        kinds = [(0, 0.0, env.speed_split), (0, env.speed_split, inf), (2, 0.0, inf), (3, 0.0, inf)]
        return [(0, 0, sg, *kd) for sg in (1.0, -1.0) for kd in kinds]
    load = [0.0, env.speed_split, env.speed_overshoot, inf]
    unload = [*sorted({0.0, env.speed_split, *UNLOAD_CUTS}), inf]
    kinds = [(0, lo, hi) for lo, hi in zip(load[:-1], load[1:], strict=True)]
    kinds += [(2, lo, hi) for lo, hi in zip(unload[:-1], unload[1:], strict=True)] + [(3, 0.0, inf)]
    cross = [(0, 0.0, inf), (2, 0.0, inf), (3, 0.0, inf)]  # a reversal of v: uncut
    out: list[Piece] = [(a, b, sg, *kd) for (a, b, sg) in ((0, 0, 1.0), (1, 1, -1.0)) for kd in kinds]
    flips = ((0, 1, 1.0), (0, 1, -1.0), (1, 0, 1.0), (1, 0, -1.0))
    return out + [(a, b, sg, *kd) for (a, b, sg) in flips for kd in cross]


def _stribeck(params: DamperParams, speed: float) -> float:
    """``s(v)`` per unit normal force at ``|v| = speed``."""
    return params.mu_c + (params.mu_s - params.mu_c) * math.exp(-((speed / params.v_s) ** 2))


def _load_cap(params: DamperParams, lo: float, hi: float) -> float:
    """(E7): the largest ``S_{i+1}`` (J) of a loading substep with ``lo <= |vb| <= hi``."""
    if not math.isfinite(hi):
        return math.inf
    a = params.dt * hi * params.sigma0 / (2.0 * _stribeck(params, hi))
    over = max(0.0, (a - 1.0) / (a + 1.0))
    force = _stribeck(params, lo) * (1.0 + over) + over * params.mu_s
    return params.normal_force_max * force * force / (2.0 * params.sigma0)


def _piece_linear(
    env: Envelope, forms: dict[str, np.ndarray], piece: Piece, split: bool, params: DamperParams
) -> list[np.ndarray]:
    """The piece's linear constraints ``l(y) >= 0`` (module docstring, steps 4-5), normalized."""
    _, v, f, s0, s1, one = np.eye(6) * _SCALES
    a_cls, b_cls, sg, kind, lo, hi = piece
    vb = forms["vb"]
    a_cap, b_cap, smax = env.cap_static, env.cap_viscous, env.stored_max
    lin = [sg * vb - lo * one] if lo > 0 else [sg * vb]
    if math.isfinite(hi):
        lin.append(hi * one - sg * vb)
    if kind == 3:
        lin += [-sg * f, sg * f + a_cap * one, s0 - s1]
    elif kind == 2:
        lin += [a_cap * one + b_cap * sg * vb - sg * f, sg * f, s0 - s1]
        if lo > 0.0:  # (E6): the excess over the sliding force, paid by the bristles
            slide = params.normal_force_max * _stribeck(params, lo)
            lin.append(slide * one + b_cap * sg * vb + (s0 - s1) / (params.dt * lo) - sg * f)
    else:
        cap = params.normal_force_max * _stribeck(params, lo)
        lin += [cap * one + b_cap * sg * vb - sg * f, sg * f, s1 - s0]
        if lo > 0.0:  # (E7): loading ends at most at the bin's sliding deflection, plus the overshoot
            load = _load_cap(params, lo, hi)
            if load < smax:
                lin.append(load * one - s1)
    if split:
        lin = [(1.0 if a_cls == 0 else -1.0) * v, (1.0 if b_cls == 0 else -1.0) * forms["v1"], *lin]
    lin += [one, s0, smax * one - s0, s1, smax * one - s1]
    return [row / np.abs(row).max() for row in lin]


def _piece_terms(
    params: DamperParams,
    env: Envelope,
    forms: dict[str, np.ndarray],
    piece: Piece,
    split: bool,
    index: tuple[int, int],
    next_var: int,
) -> tuple[list[tuple[int, np.ndarray]], np.ndarray, list[int]]:
    """Coefficient matrices of one piece's certificate matrix ``M = sum_var u_var G_var + C``
    (``C`` returned second; ``M`` must be PSD) and the indices of its new non-negative
    multipliers (from ``next_var`` on). ``index = (i, j)``: this and the next substep."""
    h = params.dt
    _, _, f, s0, s1, one = np.eye(6) * _SCALES
    vb = forms["vb"]
    a_cls, b_cls = piece[0], piece[1]
    i, j = index
    # storage basis z = (x, v, 1, S) and its change over the substep, exactly (no cancellation)
    z0 = np.vstack([forms["z0"], s0 / _SCALES[3]])
    jump = np.vstack([h * forms["dz"], (s1 - s0) / _SCALES[3]])
    terms: list[tuple[int, np.ndarray]] = [(0, np.outer(one, one))]
    for t, (a, b) in enumerate(_TRI4):
        e = np.zeros((4, 4))
        e[a, b] = e[b, a] = 1.0
        quad = z0.T @ e @ z0
        rise = z0.T @ e @ jump + jump.T @ e @ z0 + jump.T @ e @ jump
        terms.append((_storage_var(i, a_cls, t), -quad * (_ENERGY_SCALE / h)))
        terms.append((_storage_var(j, b_cls, t), (quad + rise) * (_ENERGY_SCALE / h)))
    work = _sym(f, vb)
    new = [next_var]
    terms.append((next_var, -(work - _sym(s1 - s0, one) / h)))
    if piece[3] == 2:  # (E5): the sliding work cap, the excess over s(v) paid by the bristles
        lo = piece[4]
        if lo > 0.0:
            slide = params.normal_force_max * _stribeck(params, lo)
            cap = slide * piece[2] * _sym(vb, one)
        else:
            cap = env.stribeck_excess * np.outer(one, one) + env.cap_kinetic * piece[2] * _sym(vb, one)
        cap = cap + env.cap_viscous * np.outer(vb, vb) - work + _sym(s0 - s1, one) / h
        new.append(next_var + 1)
        terms.append((new[-1], -cap))
    lin = _piece_linear(env, forms, piece, split, params)
    for a in range(len(lin)):
        for b in range(a, len(lin)):
            new.append(next_var + len(new))
            terms.append((new[-1], -_sym(lin[a], lin[b])))
    return terms, -work, new


def _storage_var(i: int, sign_class: int, t: int) -> int:
    """Index of entry ``t`` (of :data:`_TRI4`) of storage ``(i, sign class)``; 0 is ``p``."""
    return 1 + (2 * i + sign_class) * _N_STORE + t


def _assemble(params: DamperParams, substeps: int, split: bool) -> tuple[Any, ...]:
    """The certificate SDP in Clarabel's form ``A u + s = b``: ``(A, b, cones, multipliers)``,
    the last the indices of the non-negative multipliers."""
    import clarabel

    env = envelope(params)
    ri, ci = np.triu_indices(6)
    order = np.lexsort((ri, ci))  # Clarabel's PSD triangle: upper triangle, column by column
    ri, ci = ri[order], ci[order]
    scale = np.where(ri == ci, 1.0, math.sqrt(2.0))
    rows, cols, vals, rhs = [0], [_storage_var(0, 0, _TRI4.index((2, 2)))], [1.0], [0.0]  # pin V_0's constant
    cones: list[Any] = [clarabel.ZeroConeT(1)]
    n_var, nonneg = 1 + 2 * substeps * _N_STORE, []
    for i in range(substeps):
        forms = _substep_forms(params, i)
        for piece in _pieces(env, split):
            terms, const, new = _piece_terms(params, env, forms, piece, split, (i, (i + 1) % substeps), n_var)
            n_var += len(new)
            nonneg += new
            base = len(rhs)
            for var, g in terms:
                coef = -g[ri, ci] * scale
                nz = np.nonzero(coef)[0]
                rows.extend((base + nz).tolist())
                cols.extend([var] * nz.size)
                vals.extend(coef[nz].tolist())
            const = const - _MARGIN * np.eye(6)  # solve for M >= margin I: a strictly feasible certificate
            rhs.extend((const[ri, ci] * scale).tolist())
            cones.append(clarabel.PSDTriangleConeT(6))
    base = len(rhs)
    rows.extend(range(base, base + len(nonneg)))
    cols.extend(nonneg)
    vals.extend([-1.0] * len(nonneg))
    rhs.extend([0.0] * len(nonneg))
    cones.append(clarabel.NonnegativeConeT(len(nonneg)))
    a_mat = sparse.csc_matrix((vals, (rows, cols)), shape=(len(rhs), n_var))
    return a_mat, np.asarray(rhs), cones, np.asarray(nonneg, dtype=np.int64)


def _residual(a_mat: sparse.csc_matrix, rhs: np.ndarray, x: np.ndarray, n_blocks: int, nonneg: np.ndarray) -> float:
    """Most negative eigenvalue (W) of the certificate's PSD blocks at the solution ``x`` with
    its multipliers clipped to be non-negative (so a value >= 0 certifies ``p`` exactly, up to
    the round-off of the eigenvalues)."""
    x = x.copy()
    x[nonneg] = np.maximum(x[nonneg], 0.0)
    slack = rhs - a_mat @ x
    ri, ci = np.triu_indices(6)
    order = np.lexsort((ri, ci))
    ri, ci = ri[order], ci[order]
    scale = np.where(ri == ci, 1.0, math.sqrt(2.0))
    worst = math.inf
    for blk in range(n_blocks):
        seg = slack[1 + 21 * blk : 1 + 21 * (blk + 1)] / scale
        mat = np.zeros((6, 6))
        mat[ri, ci] = seg
        mat[ci, ri] = seg
        worst = min(worst, float(np.linalg.eigvalsh(mat)[0]))
    return worst + _MARGIN  # the slack is M - margin I


@dataclass(frozen=True)
class LugreBound:
    """The storage certificate of one LuGre scenario (module docstring)."""

    bound_w: float  # the certified mean contact power (W)
    status: str  # Clarabel's status
    substeps: int  # K: substeps of the periodic steady state covered
    periods: int  # L: excitation periods in K substeps
    split: bool  # storage split by the sign of v
    residual_w: float  # most negative eigenvalue of the certificate's matrices (W; >= 0: exact)
    solve_s: float  # wall time of assembly and solve (s)
    envelope: dict[str, float]
    assumption: str = "(K) |sigma0 z| <= mu_s at every substep (proved below speed_proved)"

    def as_dict(self) -> dict[str, Any]:
        return asdict(self)


def lugre_storage_bound(
    params: DamperParams, split: bool = False, max_substeps: int = DEFAULT_MAX_SUBSTEPS
) -> LugreBound | None:
    """The bound of the module docstring for a LuGre scenario, or None where no steady state
    repeats within ``max_substeps`` substeps (``MAX_PERIODS`` periods), the envelope's
    conditions (E0) or (E1) fail for the parameters, or the solver fails. Results are cached per ``(params, split, max_substeps)`` within the process."""
    _check_lugre(params)
    if not (isinstance(max_substeps, int) and not isinstance(max_substeps, bool) and max_substeps >= 8):
        raise ValueError(f"max_substeps must be an integer >= 8, got {max_substeps!r}")
    return _solve(params, bool(split), max_substeps)


@functools.lru_cache(maxsize=64)
def _solve(params: DamperParams, split: bool, max_substeps: int) -> LugreBound | None:
    """:func:`lugre_storage_bound` once its arguments are checked."""
    import clarabel

    if passivity_margin(params) < 0.0:
        return None  # (E1) fails: the kernel's contact is not passive with storage S
    if sliding_margin(params) < 0.0:
        return None  # (E0) fails: kappa < 0 at some speed, the force caps (E2), (E3), (E5)-(E7) do not hold
    grid = periodic_substeps(params)
    if grid is None or grid[0] > max_substeps:
        return None
    substeps, periods = grid
    t0 = time.perf_counter()
    a_mat, rhs, cones, nonneg = _assemble(params, substeps, split)
    n_var = a_mat.shape[1]
    q = np.zeros(n_var)
    q[0] = 1.0
    settings = clarabel.DefaultSettings()
    settings.verbose = False
    sol = clarabel.DefaultSolver(sparse.csc_matrix((n_var, n_var)), q, a_mat, rhs, cones, settings).solve()
    status = str(sol.status)
    if status not in ("Solved", "AlmostSolved"):
        return None
    x = np.asarray(sol.x)
    n_blocks = len(cones) - 2
    return LugreBound(
        bound_w=float(x[0]),
        status=status,
        substeps=substeps,
        periods=periods,
        split=split,
        residual_w=_residual(a_mat, rhs, x, n_blocks, nonneg),
        solve_s=time.perf_counter() - t0,
        envelope=asdict(envelope(params)),
    )


__all__ = [
    "Envelope",
    "LugreBound",
    "envelope",
    "lugre_storage_bound",
    "passivity_margin",
    "sliding_margin",
    "periodic_substeps",
]
