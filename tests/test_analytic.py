"""The harmonic-balance model of Section 3.3 against the simulator, and the sticking limit.

Harmonic balance (Eq. 7-16) keeps only the first harmonic of the Coulomb force and neglects c,
so the comparison is made in that limit: ``ideal_params(friction_model="coulomb", damping=0)``
(Table 1 mass and stiffness, F = 80 N at 80 Hz, above the 45 Hz resonance), from rest, steady
state after the default 0.5 s over 20 cycles. The model is approximate, increasingly so towards
sticking; the deviations below were *measured* (kernel at the default dt, whose own error on
this model is ~1e-3, see tests/test_convergence.py) and are asserted with a modest margin:

======  =====  ==================  ==================
F_N N   a/F    P_dis sim/HB - 1    x_rms sim/HB - 1
======  =====  ==================  ==================
10      0.080  -0.13 %             -0.11 %
20      0.159  -0.51 %             -0.46 %
40      0.318  -2.02 %             -1.86 %
60      0.477  -5.47 %             -5.03 %
80      0.637  -13.1 %             -12.0 %
======  =====  ==================  ==================

Optimum (1 N grid): simulated F_N = 76.5 N (a/F = 0.609, 17.24 W) against Eq. (14)-(16)
F_N,opt = 88.86 N (a/F = 1/sqrt 2, 20.05 W); the simulated power at F_N,opt is 92 % of the
simulated best.

Sticking: the model returns X = 0 and P_dis = 0 (not NaN) for a >= F, i.e. F_N >= pi F/(4 mu)
(125.7 N here). The exact Coulomb motion only sticks for good once mu F_N >= F (160 N: the static
friction then holds the excitation from rest); in between it is stick-slip with P_dis > 0
(e.g. 1.26 W at 140 N), which the first-harmonic model cannot represent.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from frictiongym.envs.core import ideal_params
from frictiongym.envs.core.analytic import (
    analytic_optimum,
    analytic_power_at_normal_force,
    best_viscous_damper,
    displacement_amplitude,
    dissipated_power,
    friction_parameter,
    max_dissipated_power,
    optimal_friction_parameter,
    optimal_normal_force,
    phase_shift,
    power_bound,
    receptance_magnitude,
    sticking_normal_force,
)
from frictiongym.envs.core.steady_state import steady_state, steady_state_batch

#: (F_N in N, measured P_dis deviation, measured x_rms deviation), see the module docstring.
HB_MEASURED = [
    (10.0, -0.0013, -0.0011),
    (20.0, -0.0051, -0.0046),
    (40.0, -0.0202, -0.0186),
    (60.0, -0.0547, -0.0503),
    (80.0, -0.1310, -0.1200),
]
#: Relative margin on the measured deviation, plus an absolute floor for round-off-size ones.
MARGIN = 1.25
FLOOR = 0.002


def _coulomb_hb_params(**kw: object):
    return ideal_params(friction_model="coulomb", damping=0.0, **kw)


@pytest.fixture(scope="module")
def hb_sim():
    p = _coulomb_hb_params()
    fns = [fn for fn, _, _ in HB_MEASURED]
    return p, dict(zip(fns, steady_state_batch(p, fns), strict=True))


@pytest.mark.parametrize(("fn", "dev_p", "dev_x"), HB_MEASURED)
def test_harmonic_balance_matches_coulomb_simulation(hb_sim, fn: float, dev_p: float, dev_x: float) -> None:
    """Eq. (13) P_dis and Eq. (9) X (x_rms = X/sqrt 2) against the simulated steady state."""
    p, sims = hb_sim
    ss = sims[fn]
    a = friction_parameter(p.mu_c, fn)
    p_hb = analytic_power_at_normal_force(p, fn)
    x_hb = displacement_amplitude(p.amplitude, a, p.omega, p.mass, p.stiffness) / math.sqrt(2.0)
    assert p_hb == pytest.approx(dissipated_power(p.amplitude, a, p.omega, p.mass, p.stiffness))
    assert ss.normal_force_mean == pytest.approx(fn, rel=1e-12)
    assert abs(ss.p_dis / p_hb - 1.0) <= MARGIN * abs(dev_p) + FLOOR
    assert abs(ss.x_rms / x_hb - 1.0) <= MARGIN * abs(dev_x) + FLOOR
    # Coulomb friction does no work on the (absent) bristles: friction work = dissipation.
    assert ss.p_fric_work == pytest.approx(ss.p_dis, rel=1e-12)


def test_optimum_location_against_simulation() -> None:
    """Simulated best constant F_N vs Eq. (14): measured a/F 0.609 vs 0.707, power 0.860 of
    Eq. (16); the harmonic-balance F_N,opt keeps 92 % of the simulated best."""
    p = _coulomb_hb_params()
    opt = analytic_optimum(p)
    assert opt.a_opt == pytest.approx(p.amplitude / math.sqrt(2.0))
    assert friction_parameter(p.mu_c, opt.normal_force) == pytest.approx(opt.a_opt)
    fns = np.arange(60.0, 100.5, 1.0)
    sims = steady_state_batch(p, np.append(fns, opt.normal_force))
    powers = np.array([s.p_dis for s in sims[:-1]])
    best = int(np.argmax(powers))
    a_over_f = friction_parameter(p.mu_c, fns[best]) / p.amplitude
    assert 0 < best < fns.size - 1, "the simulated optimum must be interior to the sweep"
    assert abs(a_over_f - 1.0 / math.sqrt(2.0)) <= MARGIN * 0.098  # measured 0.609 vs 0.707
    assert abs(powers[best] / opt.power - 1.0) <= MARGIN * 0.140  # measured 17.24 W vs 20.05 W
    assert powers[best] <= opt.power  # above resonance harmonic balance over-predicts here
    assert sims[-1].p_dis >= (1.0 - MARGIN * 0.08) * powers[best]  # measured 0.92


@pytest.mark.parametrize("frequency", [10.0, 45.0, 80.0, 200.0])
def test_coulomb_sticks_when_static_friction_holds(frequency: float) -> None:
    """mu F_N >= F: from rest the static balance holds at every instant, x stays exactly 0."""
    p = ideal_params(friction_model="coulomb", frequency=frequency)
    fn = p.amplitude / p.mu_c  # 160 N
    for f_n in (fn, 1.25 * fn):
        ss = steady_state(p, f_n)
        assert ss.x_rms == 0.0 and ss.p_dis == 0.0 and ss.p_inj == 0.0
        assert ss.friction_force_rms == pytest.approx(p.amplitude / math.sqrt(2.0), rel=1e-3)
        assert analytic_power_at_normal_force(p, f_n) == 0.0


@pytest.mark.parametrize(
    ("frequency", "x_frac", "p_frac"),
    # measured x_rms / free-response rms and P_dis / P_dis,max (Eq. 16) at mu_c F_N = 1.25 F
    [(10.0, 0.0085, 0.00096), (45.0, 0.00096, 0.00005), (80.0, 0.0151, 0.0032), (200.0, 0.057, 0.042)],
)
def test_lugre_sticks_up_to_bristle_creep(frequency: float, x_frac: float, p_frac: float) -> None:
    """LuGre has no exact stick: the bristles deflect and creep (the model's known drift), so
    the motion is small but not zero. x_free: rms of the frictionless response with c."""
    p = ideal_params(frequency=frequency)
    fn = 1.25 * p.amplitude / p.mu_c  # 200 N
    ss = steady_state(p, fn)
    x_free = p.amplitude * receptance_magnitude(p.omega, p.mass, p.stiffness, p.damping) / math.sqrt(2.0)
    p_max = max_dissipated_power(p.amplitude, p.omega, p.mass, p.stiffness)
    assert 0.0 < ss.x_rms <= MARGIN * x_frac * x_free
    assert 0.0 < ss.p_dis <= MARGIN * p_frac * p_max
    assert analytic_power_at_normal_force(p, fn) == 0.0


def test_stick_slip_between_the_model_and_the_static_limit() -> None:
    """pi F/(4 mu) <= F_N < F/mu: the model says "sticking", the exact motion is stick-slip."""
    p = _coulomb_hb_params()
    fn = 140.0
    assert sticking_normal_force(p.amplitude, p.mu_c) < fn < p.amplitude / p.mu_c
    assert analytic_power_at_normal_force(p, fn) == 0.0
    assert steady_state(p, fn).p_dis > 0.0


def test_analytic_functions_at_and_beyond_sticking_return_zero_not_nan() -> None:
    f, w, m, k = 80.0, 2 * math.pi * 80.0, 0.228, 17.5e3
    for a in (f, 1.5 * f, 1e9):
        assert displacement_amplitude(f, a, w, m, k) == 0.0
        assert dissipated_power(f, a, w, m, k) == 0.0
        assert math.isfinite(phase_shift(f, a, w, m, k))
    assert abs(phase_shift(f, f, w, m, k)) == pytest.approx(math.pi / 2)
    assert displacement_amplitude(0.0, 0.0, w, m, k) == 0.0 and dissipated_power(0.0, 0.0, w, m, k) == 0.0
    assert friction_parameter(0.5, -10.0) == 0.0  # contact lost: no friction
    p = ideal_params()
    fn_stick = sticking_normal_force(p.amplitude, p.mu_c)
    assert friction_parameter(p.mu_c, fn_stick) == pytest.approx(p.amplitude)
    for fn in (fn_stick, 1.01 * fn_stick, p.u_max):
        assert analytic_power_at_normal_force(p, fn) == 0.0


def test_closed_forms() -> None:
    """Eq. (13) is maximal at Eq. (14), equal to Eq. (16) there, zero at a = 0 and a = F."""
    f, w, m, k = 80.0, 2 * math.pi * 80.0, 0.228, 17.5e3
    a = np.linspace(0.0, f, 2001)
    pw = np.array([dissipated_power(f, ai, w, m, k) for ai in a])
    assert pw[0] == 0.0 and pw[-1] == 0.0
    assert a[np.argmax(pw)] == pytest.approx(optimal_friction_parameter(f), abs=f / 2000)
    assert pw.max() == pytest.approx(max_dissipated_power(f, w, m, k), rel=1e-6)
    assert dissipated_power(f, optimal_friction_parameter(f), w, m, k) == pytest.approx(
        max_dissipated_power(f, w, m, k)
    )
    assert optimal_normal_force(f, 0.5) == pytest.approx(math.pi * f / (4 * math.sqrt(2) * 0.5))
    assert receptance_magnitude(math.sqrt(k / m), m, k) > 1e6 / k  # Eq. (9) singular at resonance
    assert math.isinf(receptance_magnitude(2.0, 1.0, 4.0))
    assert power_bound(f, 0.0) == math.inf and power_bound(f, 7.1) == pytest.approx(f * f / (8 * 7.1))


def test_best_viscous_damper_is_the_maximum_and_below_the_bound() -> None:
    f, w, m, k, c = 80.0, 2 * math.pi * 80.0, 0.228, 17.5e3, 7.1

    def power(cd: float) -> float:
        x = f / math.hypot(k - m * w * w, (c + cd) * w)
        return 0.5 * cd * w * w * x * x

    c_opt, p_opt = best_viscous_damper(f, w, m, k, c)
    assert p_opt == pytest.approx(power(c_opt))
    assert p_opt >= max(power(c_opt * 0.9), power(c_opt * 1.1))
    assert p_opt <= power_bound(f, c)
    # at resonance the best damper matches c and reaches the bound F^2/(8c)
    assert best_viscous_damper(f, math.sqrt(k / m), m, k, c)[1] == pytest.approx(power_bound(f, c))


def test_analytic_optimum_command_through_eq24() -> None:
    """F_N,opt maps to a command through the actuator map, clipped to the range."""
    from frictiongym.envs.core import paper_params

    for p in (paper_params(), ideal_params(), ideal_params(amplitude=300.0)):
        o = analytic_optimum(p)
        assert o.command_unclipped == pytest.approx(p.command_for_normal_force(o.normal_force))
        assert p.u_min <= o.command <= p.u_max
        assert o.clipped == (not p.u_min <= o.command_unclipped <= p.u_max)
        if not o.clipped:
            assert p.normal_force(o.command) == pytest.approx(o.normal_force)
    assert analytic_optimum(ideal_params(amplitude=300.0)).clipped  # 333 N > 200 N
