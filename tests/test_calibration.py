"""Calibration: its building blocks, recovery of known parameters, and the stored paper preset."""

from __future__ import annotations

import math

import numpy as np
import pytest

from frictiongym.envs.core import paper_calibration as pc
from frictiongym.envs.core.analytic import analytic_optimum, displacement_amplitude
from frictiongym.envs.core.params import DamperParams, default_sigma1, paper_params
from frictiongym.eval.calibration import (
    DEFAULT_FIT,
    apply_values,
    calibrate,
    contact_stiffness_for_gain,
    damped_displacement_amplitude,
    fit_actuator_map,
    parse_fit,
    simulate_sweeps,
)
from frictiongym.eval.paper_data import MeasuredRow, MeasuredTable, paper_table

#: A short steady-state window for the synthetic tables (the fit uses the same, so recovery is exact).
SETTLE, CYCLES = 0.2, 5


def test_damped_harmonic_balance() -> None:
    p = DamperParams()
    w = p.omega
    for a in (0.0, 20.0, 50.0, 79.0):
        assert damped_displacement_amplitude(80.0, a, w, p.mass, p.stiffness, 0.0) == pytest.approx(
            displacement_amplitude(80.0, a, w, p.mass, p.stiffness), rel=1e-12
        )  # Eq. (9) at c = 0
    c, a, f = 40.0, 30.0, 60.0
    x = damped_displacement_amplitude(f, a, w, p.mass, p.stiffness, c)
    re = p.stiffness - p.mass * w * w
    assert (re * x) ** 2 + (c * w * x + a) ** 2 == pytest.approx(f * f, rel=1e-10)
    assert x < displacement_amplitude(f, a, w, p.mass, p.stiffness)
    assert damped_displacement_amplitude(f, f, w, p.mass, p.stiffness, c) == 0.0  # sticking


def test_contact_stiffness_inverts_eq23() -> None:
    k_e = contact_stiffness_for_gain(0.2, 4.5, 120e6)
    assert DamperParams(k_e=k_e).actuator_gain == pytest.approx(0.2, rel=1e-12)
    for bad in (0.0, -0.1, 4.5, 5.0):
        with pytest.raises(ValueError, match="per volt"):
            contact_stiffness_for_gain(bad, 4.5, 120e6)


def test_actuator_map_of_table3() -> None:
    t = paper_table(3)
    m = fit_actuator_map(t, DamperParams())
    u, fn = t.voltages, t.column("normal_force")
    gain, offset = np.polyfit(u, fn, 1)
    assert (m.offset, m.gain) == pytest.approx((offset, gain), rel=1e-12)
    assert DamperParams(preload=m.offset, k_e=m.k_e).measured_normal_force(u) == pytest.approx(
        offset + gain * u, rel=1e-12
    )
    assert np.max(np.abs(m.residual)) == pytest.approx(np.max(np.abs(offset + gain * u - fn)) / 140.04, rel=1e-12)


def test_apply_values_keeps_the_friction_ratios() -> None:
    base = DamperParams()
    p = apply_values(base, {"mu_c": 0.3, "sigma0": 2e5, "v_s": 0.04, "mass": 0.4})
    assert p.mu_s / p.mu_c == pytest.approx(base.mu_s / base.mu_c)
    assert p.sigma2 / p.mu_c == pytest.approx(base.sigma2 / base.mu_c)
    assert p.v_d / p.v_s == pytest.approx(base.v_d / base.v_s)
    assert p.sigma1 == pytest.approx(default_sigma1(2e5, 0.4, 90.0))
    assert apply_values(base, {"stiction_ratio": 2.0}).mu_s == pytest.approx(2.0 * base.mu_c)
    with pytest.raises(ValueError, match="pad_force_loss"):
        apply_values(base, {"pad_force_loss": base.preload + 1.0})


def test_parse_fit_and_bad_requests() -> None:
    assert parse_fit("amplitude, mu_c") == ("amplitude", "mu_c")
    for bad in ("", "amplitude,foo", "mu_c,mu_c"):
        with pytest.raises(ValueError, match="--fit"):
            parse_fit(bad)
    t2 = paper_table(2)
    with pytest.raises(ValueError, match="no p_inj"):
        calibrate(t2, targets=("p_dis", "p_inj"))
    with pytest.raises(ValueError, match="targets"):
        calibrate(t2, targets=("energy",))
    with pytest.raises(ValueError, match="at least as many residuals"):
        calibrate(MeasuredTable("tiny", "test", 80.0, None, t2.rows[:2]), fit=DEFAULT_FIT, targets=("p_dis",))


def _synthetic_table(truth: DamperParams) -> MeasuredTable:
    """Table 3's voltages, measured by the simulator itself."""
    u = np.arange(-200.0, 201.0, 50.0)
    states = simulate_sweeps([truth], u, SETTLE, CYCLES)[0]
    rows = tuple(
        MeasuredRow(
            voltage=float(v),
            normal_force=s.normal_force_mean + truth.pad_force_loss,
            x_rms=s.x_rms,
            p_dis=s.p_dis,
            p_inj=s.p_inj,
        )
        for v, s in zip(u, states, strict=True)
    )
    return MeasuredTable("synthetic", "simulator", truth.frequency, None, rows)


@pytest.mark.slow
def test_calibration_recovers_known_parameters() -> None:
    # 11-29 % away from the preset it starts from, each parameter (a far-off sigma0 or v_s can
    # end in a local minimum: the fit's residuals then show it)
    known = {"amplitude": 62.0, "mu_c": 0.45, "pad_force_loss": 40.0, "sigma0": 8e4, "damping": 35.0, "mass": 0.62}
    truth = apply_values(paper_params(preload=100.0, k_e=4.2e6), known)
    table = _synthetic_table(truth)
    res = calibrate(table, base=paper_params(), settle_time=SETTLE, measure_cycles=CYCLES)
    assert res.fit == DEFAULT_FIT
    assert res.targets == ("p_dis", "x_rms", "p_inj")
    for name, value in known.items():
        assert res.values[name] == pytest.approx(value, rel=1e-3), name
        assert res.start[name] != pytest.approx(value, rel=1e-2), name  # it did move
    assert res.params.preload == pytest.approx(100.0, rel=1e-9)
    assert res.params.k_e == pytest.approx(4.2e6, rel=1e-6)
    for target in ("p_dis", "x_rms", "p_inj", "normal_force"):
        assert res.max_residual(target) < 1e-3, target
    assert res.optimum_matches


def test_stored_paper_preset_reproduces_table3() -> None:
    """Issue 4's target, with the constants the preset ships (full steady-state window)."""
    t = paper_table(3)
    p = paper_params()
    assert p.amplitude == pc.AMPLITUDE_N and p.pad_force_loss == pc.PAD_FORCE_LOSS_N and p.mass == pc.MASS_KG
    states = simulate_sweeps([p], t.voltages, 0.5, 20)[0]
    np.testing.assert_array_equal(t.voltages, pc.VOLTAGES_V)
    for key in ("p_dis", "x_rms", "p_inj"):
        meas = t.column(key)
        res = np.array([getattr(s, key) for s in states]) - meas
        res_percent = 100.0 * res / np.max(np.abs(meas))
        assert np.all(np.abs(res_percent) < 15.0), key
        # the residuals documented in paper_calibration are those of the stored constants
        np.testing.assert_allclose(res_percent, pc.RESIDUALS_PERCENT[key], atol=0.051, err_msg=key)
    p_sim = np.array([s.p_dis for s in states])
    best = float(t.voltages[int(np.argmax(p_sim))])
    assert best == t.optimum_voltage == pc.OPTIMUM_VOLTAGE_V == -50.0
    assert p.u_min < best < p.u_max  # the best constant voltage is inside the stack range
    opt = analytic_optimum(p)  # Eq. (14), (24)
    assert not opt.clipped and p.u_min < opt.command < p.u_max
    assert opt.normal_force == pytest.approx(math.pi * p.amplitude / (4 * math.sqrt(2) * p.mu_c))
