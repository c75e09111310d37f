"""Convergence study of the kernel against independent SciPy solutions (issue 2, "Integrator").

LuGre (Eq. 1, 5a-5c), ideal preset (Table 1 mechanics, F = 80 N), constant normal force, from
rest; figures over the last ceil(0.1 f) whole cycles before t_end = 0.3 s (t_start rounded to a
multiple of 4e-5 s so that every dt below divides it). Reference: :func:`reference_window`,
``solve_ivp`` with rtol = 1e-10; LSODA there agrees with Radau (the issue's solver) to
<= 2e-8 on every scenario and is 30-60x faster (0.05-0.3 s against 2-13 s), so the test runs
LSODA everywhere and checks Radau against it on two scenarios.

Relative error of the kernel, energy dissipated per cycle / x_rms, measured by
``benchmarks/convergence.py`` (same settings; ``benchmarks/results/convergence.json``):

============  ======  =====  =================  =================  =================
scenario      f (Hz)  F_N N  dt = 4e-5 s        dt = 2e-5 (default) dt = 1e-5 s
============  ======  =====  =================  =================  =================
stick           80     200   5.0e-05/1.1e-03    1.5e-05/6.4e-05    8.5e-07/1.9e-05
stick-slip      80     115   3.7e-04/3.7e-04    8.7e-05/8.7e-05    3.0e-05/2.9e-05
gross slip      80      40   8.1e-05/4.5e-05    2.8e-05/1.7e-05    1.3e-06/1.9e-07
resonance       45      90   7.6e-06/8.0e-06    1.2e-06/1.7e-06    2.9e-07/4.1e-07
low             10      90   1.5e-05/1.2e-05    3.7e-06/2.9e-06    9.3e-07/7.4e-07
high           200      90   3.3e-05/1.6e-04    2.8e-04/2.9e-04    2.9e-05/1.2e-05
============  ======  =====  =================  =================  =================

At the default dt every error is <= 2.9e-4 (issue: <= 1e-3); dt = 4e-5 fails the stick case
(x_rms 1.1e-3). On smooth scenarios the order is 2 (resonance: ratio 6.5 from 4e-5 to 2e-5 and 4.0
from 2e-5 to 1e-5); where the motion sticks and slips the error is set by where the transitions
fall in a step and is not monotonic in dt (high: 3.3e-5, 2.8e-4, 2.9e-5).

Coulomb (Eq. 6) against the event-driven :func:`coulomb_reference_window` (exact stop and
breakaway instants, DOP853 rtol 1e-12), window 0.2-0.3 s, c of Table 1, at the default dt,
worst over F_N = 20-140 N: 2.5e-5 (30 Hz), 2.7e-5 (80 Hz), 2.0e-4 (200 Hz). The kernel splits a
stopping step at the stop instant; before it did (ending the step at rest) the 200 Hz error
was 3.6e-3.
"""

from __future__ import annotations

import functools
import math

import pytest

from frictiongym.envs.core import DamperParams, ideal_params
from frictiongym.envs.core.params import DEFAULT_DT
from frictiongym.envs.core.reference import (
    ReferenceResult,
    coulomb_reference_window,
    kernel_window,
    reference_window,
)

T_END = 0.3
#: (frequency Hz, normal force N) of each scenario.
SCENARIOS = {
    "stick": (80.0, 200.0),  # mu_c F_N = 100 N > F: pre-sliding only
    "stick-slip": (80.0, 115.0),  # Table 2's largest normal force
    "gross-slip": (80.0, 40.0),
    "resonance": (45.0, 90.0),  # Table 1: f_n = 45 Hz
    "low": (10.0, 90.0),
    "high": (200.0, 90.0),
}
#: Acceptance of the issue at the default dt.
TOLERANCE = 1e-3


def _window(frequency: float) -> tuple[float, float]:
    cycles = math.ceil(0.1 * frequency)
    t_start = round((T_END - cycles / frequency) / 4e-5) * 4e-5
    return t_start, T_END


def _params(name: str) -> DamperParams:
    return ideal_params(frequency=SCENARIOS[name][0])


@functools.cache
def _reference(name: str, method: str = "LSODA") -> ReferenceResult:
    frequency, fn = SCENARIOS[name]
    return reference_window(_params(name), fn, *_window(frequency), method=method, rtol=1e-10)


def _errors(name: str, dt: float) -> tuple[float, float]:
    frequency, fn = SCENARIOS[name]
    ref = _reference(name)
    e, x = kernel_window(_params(name).replace(dt=dt), fn, *_window(frequency))
    return abs(e / ref.energy_per_cycle - 1.0), abs(x / ref.x_rms - 1.0)


def test_default_dt_is_the_studied_one() -> None:
    assert DEFAULT_DT == 2e-5 and ideal_params().dt == DEFAULT_DT


@pytest.mark.parametrize("name", list(SCENARIOS))
def test_kernel_matches_reference_at_default_dt(name: str) -> None:
    err_e, err_x = _errors(name, DEFAULT_DT)
    assert err_e <= TOLERANCE, f"energy per cycle off by {err_e:.2e}"
    assert err_x <= TOLERANCE, f"x_rms off by {err_x:.2e}"


def test_scenarios_are_what_they_claim() -> None:
    """Stick: tiny motion; gross slip: far larger; the friction work is positive everywhere."""
    refs = {n: _reference(n) for n in ("stick", "stick-slip", "gross-slip")}
    assert all(r.energy_per_cycle > 0.0 for r in refs.values())
    assert refs["stick"].x_rms < 0.02 * refs["gross-slip"].x_rms
    assert refs["stick"].x_rms < refs["stick-slip"].x_rms < refs["gross-slip"].x_rms


@pytest.mark.slow
@pytest.mark.parametrize("name", ["low", "stick"])
def test_reference_is_solver_independent(name: str) -> None:
    """Radau (rtol 1e-10, analytic Jacobian) and LSODA agree far below the tolerance studied."""
    lsoda, radau = _reference(name), _reference(name, "Radau")
    assert radau.energy_per_cycle == pytest.approx(lsoda.energy_per_cycle, rel=1e-7)
    assert radau.x_rms == pytest.approx(lsoda.x_rms, rel=1e-7)


@pytest.mark.parametrize("name", ["resonance", "low"])
def test_second_order_convergence(name: str) -> None:
    """Halving dt divides the error by ~4 on smooth scenarios (asserted: by more than 2.5)."""
    errs = [_errors(name, dt) for dt in (4e-5, 2e-5, 1e-5)]
    for coarse, fine in zip(errs[:-1], errs[1:], strict=True):
        for c, f in zip(coarse, fine, strict=True):
            assert c > 2.5 * f, f"error ratio {c / f:.2f} when halving dt"


def test_coarser_step_fails_the_study() -> None:
    """dt = 4e-5 s exceeds the tolerance on the stick scenario: the default is not arbitrary."""
    assert max(_errors("stick", 4e-5)) > TOLERANCE


@pytest.mark.slow
@pytest.mark.parametrize(
    ("frequency", "tolerance"),
    # measured worst over the normal forces below at the default dt: 2.5e-5 (30 Hz), 2.7e-5
    # (80 Hz), 2.0e-4 (200 Hz) (benchmarks/results/convergence.json); the tolerance is 1e-3
    [(30.0, 1e-3), (80.0, 1e-3), (200.0, 1e-3)],
)
def test_coulomb_kernel_matches_event_driven_solution(frequency: float, tolerance: float) -> None:
    p = ideal_params(friction_model="coulomb", frequency=frequency)
    for fn in (20.0, 50.0, 80.0, 100.0, 140.0):
        ref = coulomb_reference_window(p, fn, 0.2, 0.3)
        e, x = kernel_window(p, fn, 0.2, 0.3)
        assert abs(e / ref.energy_per_cycle - 1.0) <= tolerance
        assert abs(x / ref.x_rms - 1.0) <= tolerance


def test_coulomb_reference_sticks_like_the_kernel() -> None:
    """mu F_N >= F: both stay at rest; F_N = 0: both equal the linear forced response."""
    p = ideal_params(friction_model="coulomb")
    ref = coulomb_reference_window(p, 170.0, 0.2, 0.3)
    assert ref.energy_per_cycle == 0.0 and ref.x_rms == 0.0
    assert kernel_window(p, 170.0, 0.2, 0.3) == (0.0, 0.0)
    free = coulomb_reference_window(p, 0.0, 0.2, 0.3)
    assert free.energy_per_cycle == 0.0
    assert kernel_window(p, 0.0, 0.2, 0.3)[1] == pytest.approx(free.x_rms, rel=1e-4)
