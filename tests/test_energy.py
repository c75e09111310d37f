"""Energy honesty of the kernel: steady-state balance, ledger closure and passivity (issue 2).

Measured (kernel at the default dt = 2e-5 s):

* Steady-state balance P_inj = P_visc + P_dis (SteadyState, 2 s settling, 20 whole cycles): the
  stored energy then repeats over the window and the balance closes to 1e-16..1.5e-13 relative
  (paper preset, LuGre and Coulomb, -200..+200 V; ideal preset 25-125 N at 50, 80 and 200 Hz;
  after the default 0.5 s settling the slowest case, +200 V LuGre, is at 2.4e-8). It does *not*
  close where no periodic state is reached: the LuGre element creeps (drifts) in deep stick
  (ideal preset, F_N >= 150 N: 1e-5..1e-4 after 2 s), and without friction the transient
  decays with c only; only the ledger with the stored energy closes there (next point).
* Ledger over 1 s of random commands at 2 kHz, amplifier lag and slew limit on:
  |W_exc - W_visc - D_fric - (E_end - E_start)| / W_exc <= 1.1e-14 (issue: 1e-6).
* Passivity with the excitation off, from a displaced and moving start, under random and
  adversarial command sequences: the largest rise of the stored energy between two calls is
  3.7e-15 relative (round-off), the most negative per-call contact dissipation -4e-19 of E.

Why the normal force needs care (a counter-example, not a test): with the naive scaling
F_f = F_N (sigma0 z + ...) and z left unchanged when F_N jumps from F1 to F2 > F1, the bristle
energy 1/2 sigma0 F_N z^2 jumps by 1/2 sigma0 (F2 - F1) z^2 > 0 while no work is done: with
sigma0 = 5e4 1/m, z = 10 um and F_N 73 -> 115 N that is +0.1 mJ per switch, and a controller
that raises F_N while |z| is large and lowers it near z = 0 pumps energy into the mass. The
kernel instead re-seats the bristles force-continuously (z <- z F1/F2) on loading, which can
only lose energy; the "pump" policy below would expose a regression.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
import pytest

from frictiongym.envs.core import DamperParams, ideal_params, paper_params
from frictiongym.envs.core.kernel import advance, new_state, stored_energy
from frictiongym.envs.core.layout import N_OUT, O_D_FRIC, O_W_EXC, O_W_VISC, S_V, S_X, S_Z
from frictiongym.envs.core.steady_state import steady_state_batch

#: Round-off allowance, relative to the stored energy (measured worst 3.7e-15).
ROUND_OFF = 1e-12
#: Substeps per control step at the envs' default 2 kHz control rate and dt = 2e-5 s.
N_SUB = 25

Policy = Callable[[int, np.ndarray, DamperParams, np.random.Generator], float]


def _run(p: DamperParams, policy: Policy, n_steps: int, n_sub: int, x0: float, v0: float, seed: int = 0):
    """Step ``advance`` under ``policy``; per step: stored energy after it and its outputs."""
    pa = p.to_array()
    s = new_state(pa, x0=x0, v0=v0)
    rng = np.random.default_rng(seed)
    energy = np.empty(n_steps + 1)
    outs = np.empty((n_steps, N_OUT))
    energy[0] = stored_energy(pa, s)
    for k in range(n_steps):
        advance(pa, s, policy(k, s, p, rng), n_sub, outs[k])
        energy[k + 1] = stored_energy(pa, s)
    return energy, outs


def _random(k, s, p, rng):
    return rng.uniform(p.u_min, p.u_max)


def _bang(k, s, p, rng):  # full-range switching at every call
    return p.u_max if k % 2 else p.u_min


def _low(p: DamperParams) -> float:
    """The low command of the adversaries: a quarter of the range, so that contact is kept
    (the ideal preset's u_min = 0 N would simply lift the pads)."""
    return p.u_min + 0.25 * (p.u_max - p.u_min)


def _with_z(k, s, p, rng):  # load while the bristles deflect further
    return p.u_max if s[S_Z] * s[S_V] > 0.0 else _low(p)


def _against_z(k, s, p, rng):
    return p.u_max if s[S_Z] * s[S_V] < 0.0 else _low(p)


def _with_xv(k, s, p, rng):
    return p.u_max if s[S_X] * s[S_V] > 0.0 else _low(p)


def _against_xv(k, s, p, rng):
    return p.u_max if s[S_X] * s[S_V] < 0.0 else _low(p)


def _pump(k, s, p, rng):  # raise F_N while the bristles are deflected, drop it near z = 0
    return p.u_max if abs(s[S_Z]) > 0.5 * p.mu_c / p.sigma0 else _low(p)


POLICIES = {f.__name__.lstrip("_"): f for f in (_random, _bang, _with_z, _against_z, _with_xv, _against_xv, _pump)}

PASSIVITY_PARAMS = {
    "paper": paper_params(amplitude=0.0),
    "paper-amp": paper_params(amplitude=0.0, amp_bandwidth=500.0, amp_slew_rate=1e5),
    "ideal": ideal_params(amplitude=0.0),
    "ideal-coulomb": ideal_params(amplitude=0.0, friction_model="coulomb"),
    "paper-coulomb": paper_params(amplitude=0.0, friction_model="coulomb"),
    # constant sigma1 on the classical bound sigma2 = sigma1 (mu_s - mu_c)/mu_c [Ols98]
    "const-sigma1": ideal_params(amplitude=0.0, v_d=math.inf, sigma2=10.0, sigma1=20.0),
    # velocity-dependent sigma1 beyond that bound, admitted by the classical condition
    "vd-classical": ideal_params(amplitude=0.0, v_d=1.0, sigma2=20.0, sigma1=40.0),
    # velocity-dependent sigma1 on the bound sigma1 v_d = 4 mu_c sqrt(2e), sigma2 = 0
    "vd-bound": ideal_params(amplitude=0.0, v_d=0.1, sigma2=0.0, sigma1=4 * 0.5 * math.sqrt(2 * math.e) / 0.1),
}


def _assert_passive(energy: np.ndarray, outs: np.ndarray) -> None:
    rise = np.diff(energy)
    allowed = ROUND_OFF * energy[:-1] + 1e-300
    worst = int(np.argmax(rise - allowed))
    assert rise[worst] <= allowed[worst], f"stored energy rose by {rise[worst]:.3e} J at call {worst}"
    assert np.all(outs[:, O_D_FRIC] >= -ROUND_OFF * energy[:-1] - 1e-300)
    assert energy[-1] < energy[0]  # and something was dissipated


@pytest.mark.parametrize("policy", list(POLICIES))
@pytest.mark.parametrize("name", list(PASSIVITY_PARAMS))
def test_passive_with_excitation_off(name: str, policy: str) -> None:
    """Excitation off, start displaced (2 mm) and moving (0.1 m/s): the stored energy never
    rises between two calls, per control step (25 substeps) and when switching every substep."""
    p = PASSIVITY_PARAMS[name]
    for n_sub, n_steps in ((N_SUB, 400), (1, 3000)):
        energy, outs = _run(p, POLICIES[policy], n_steps, n_sub, x0=2e-3, v0=0.1)
        _assert_passive(energy, outs)


def _random_admissible(rng: np.random.Generator) -> DamperParams:
    """A random admissible LuGre parameter set (rejection-sampled through validation)."""
    while True:
        mu_c = rng.uniform(0.1, 1.0)
        kw: dict[str, object] = {
            "amplitude": 0.0,
            "mu_c": mu_c,
            "mu_s": mu_c * rng.uniform(1.0, 2.0),
            "v_s": 10 ** rng.uniform(-3, -1),
            "sigma0": 10 ** rng.uniform(4, 6),
            "sigma2": rng.uniform(0.0, 1.0),
        }
        if rng.random() < 0.5:  # constant sigma1 up to the classical bound
            kw["v_d"] = math.inf
            kw["sigma1"] = rng.uniform(0.0, 1.0) * kw["sigma2"] * mu_c / max(kw["mu_s"] - mu_c, 1e-12)
        else:  # velocity-dependent sigma1 up to its bound
            kw["v_d"] = 10 ** rng.uniform(-3, -1)
            kw["sigma1"] = rng.uniform(0.0, 1.0) * 4 * mu_c * math.sqrt(2 * math.e) / kw["v_d"]
        try:
            return ideal_params(**kw) if rng.random() < 0.5 else paper_params(**kw)
        except ValueError:
            continue


@pytest.mark.parametrize("seed", range(12))
def test_passive_for_random_admissible_parameters(seed: int) -> None:
    rng = np.random.default_rng(1000 + seed)
    p = _random_admissible(rng)
    for policy in (_random, _bang, _pump):
        for n_sub, n_steps in ((N_SUB, 200), (1, 1500)):
            energy, outs = _run(p, policy, n_steps, n_sub, x0=1e-3, v0=0.05, seed=seed)
            _assert_passive(energy, outs)


LEDGER_PARAMS = {
    "paper-lugre": paper_params(amp_bandwidth=2000.0, amp_slew_rate=2e5),
    "paper-coulomb": paper_params(friction_model="coulomb", amp_bandwidth=2000.0, amp_slew_rate=2e5),
    "ideal-lugre": ideal_params(amp_bandwidth=1000.0, amp_slew_rate=1e5),
    "ideal-coulomb": ideal_params(friction_model="coulomb", amp_bandwidth=1000.0, amp_slew_rate=1e5),
    "ideal-lugre-10Hz": ideal_params(frequency=10.0, amp_bandwidth=300.0, amp_slew_rate=1e4),
    "paper-lugre-200Hz": paper_params(frequency=200.0, amp_bandwidth=2000.0, amp_slew_rate=2e5),
}


@pytest.mark.parametrize("name", list(LEDGER_PARAMS))
def test_ledger_closes_over_one_second(name: str) -> None:
    """Random commands at 2 kHz for 1 s: W_exc = W_visc + D_fric + change of stored energy,
    per call and in total (issue: within 1e-6 of W_exc; measured 1e-14)."""
    p = LEDGER_PARAMS[name]
    n_steps = int(round(1.0 / (N_SUB * p.dt)))
    energy, outs = _run(p, _random, n_steps, N_SUB, x0=0.0, v0=0.0, seed=7)
    w_exc = outs[:, O_W_EXC].sum()
    residual = w_exc - outs[:, O_W_VISC].sum() - outs[:, O_D_FRIC].sum() - (energy[-1] - energy[0])
    assert w_exc > 0.0
    assert abs(residual) <= 1e-6 * w_exc
    assert abs(residual) <= 1e-11 * w_exc  # round-off: the scheme closes the ledger exactly
    per_call = outs[:, O_W_EXC] - outs[:, O_W_VISC] - outs[:, O_D_FRIC] - np.diff(energy)
    scale = np.abs(outs[:, O_W_EXC]) + outs[:, O_W_VISC] + np.abs(outs[:, O_D_FRIC]) + energy[1:]
    assert np.all(np.abs(per_call) <= 1e-11 * scale)
    assert np.all(outs[:, O_W_VISC] >= 0.0)
    assert np.all(outs[:, O_D_FRIC] >= -ROUND_OFF * energy[:-1])


@pytest.mark.parametrize(
    ("params", "commands"),
    [
        (paper_params(), np.linspace(-200.0, 200.0, 9)),
        (paper_params(friction_model="coulomb"), np.linspace(-200.0, 200.0, 9)),
        (ideal_params(), [25.0, 50.0, 75.0, 100.0, 125.0]),
        (ideal_params(friction_model="coulomb"), [25.0, 50.0, 75.0, 100.0, 125.0]),
        (ideal_params(frequency=50.0), [25.0, 50.0, 75.0, 100.0, 125.0]),
        (ideal_params(frequency=200.0), [25.0, 50.0, 75.0, 100.0, 125.0]),
    ],
    ids=["paper-lugre", "paper-coulomb", "ideal-lugre", "ideal-coulomb", "ideal-50Hz", "ideal-200Hz"],
)
def test_steady_state_power_balance(params: DamperParams, commands) -> None:
    """P_inj = P_visc + P_dis over whole cycles of a periodic steady state (measured <= 1.5e-13)."""
    for ss in steady_state_batch(params, commands, settle_time=2.0):
        assert ss.p_inj > 0.0 and ss.p_dis > 0.0 and ss.p_visc > 0.0
        assert abs(ss.p_inj - ss.p_visc - ss.p_dis) <= 1e-10 * ss.p_inj
        # over whole cycles the bristle energy repeats too: friction work = contact dissipation
        assert ss.p_fric_work == pytest.approx(ss.p_dis, rel=1e-6)
