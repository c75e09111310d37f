"""The LuGre storage bound (envs/core/lugre_bound.py): its envelope holds for the kernel at every
substep, and the bound lies above every known programme and below F^2/(8c)."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from frictiongym.envs.core.certificates import passive_ceiling, scenario_bounds
from frictiongym.envs.core.kernel import advance, new_state
from frictiongym.envs.core.layout import N_OUT, O_D_FRIC, P_DT, S_FF, S_FN, S_X, S_Z
from frictiongym.envs.core.lugre_bound import envelope, lugre_storage_bound, passivity_margin, periodic_substeps
from frictiongym.envs.core.params import DamperParams, make_params

TABLE = Path(__file__).resolve().parents[1] / "agents" / "data" / "best_known.json"
CONTROL_RATE = 2000.0
TOL = 1e-9  # relative round-off allowance of the substep checks


def _best_known(scenario: str, suite: str = "frequency") -> dict:
    entries = json.loads(TABLE.read_text())["entries"]
    return next(e for e in entries if e["scenario"] == scenario and e["suite"] == suite)


def _substep_run(params: DamperParams, commands: np.ndarray) -> dict[str, np.ndarray]:
    """Replay ``commands`` (one per 2 kHz control step) one kernel substep at a time from rest:
    per substep the friction force f (N), the midpoint velocity vb (m/s), the bristle energy
    at its start and end (J) and z at its end (m)."""
    p = params.to_array()
    s = new_state(p)
    out = np.zeros(N_OUT)
    h = p[P_DT]
    n_sub = int(round(1.0 / (CONTROL_RATE * h)))
    rows = []
    for u in commands:
        for _ in range(n_sub):
            x0, z0, e0 = s[S_X], s[S_Z], 0.5 * params.sigma0 * max(s[S_FN], 0.0) * s[S_Z] ** 2
            advance(p, s, float(u), 1, out)
            e1 = 0.5 * params.sigma0 * max(s[S_FN], 0.0) * s[S_Z] ** 2
            rows.append((s[S_FF], (s[S_X] - x0) / h, e0, e1, s[S_Z], z0))
    a = np.array(rows)
    return {"f": a[:, 0], "vb": a[:, 1], "s0": a[:, 2], "s1": a[:, 3], "z": a[:, 4], "z0": a[:, 5], "h": h}


def _violations(params: DamperParams, run: dict[str, np.ndarray]) -> dict[str, float]:
    """The largest violation of each envelope constraint (module docstring, steps 3-4), scaled:
    (E1) on every substep, "K_proved" (a substep starting inside (K) and slower than
    ``speed_proved`` ends inside it) and (E2)-(E5) on the substeps that satisfy (K)."""
    env = envelope(params)
    k_start = params.sigma0 * np.abs(run["z0"]) <= params.mu_s * (1.0 + TOL)
    k_end = params.sigma0 * np.abs(run["z"]) <= params.mu_s * (1.0 + TOL)
    slow = k_start & (np.abs(run["vb"]) <= env.speed_proved)
    e1 = float(np.max((run["s1"] - run["s0"]) - run["h"] * run["f"] * run["vb"]) / env.stored_max)
    run = {key: (val[k_start & k_end] if isinstance(val, np.ndarray) else val) for key, val in run.items()}
    f, vb, s0, s1, h = run["f"], run["vb"], run["s0"], run["s1"], run["h"]
    sg = np.sign(vb)
    force = env.cap_static + env.cap_viscous * np.abs(vb)
    loading = s1 >= s0
    fast = loading & (np.abs(vb) >= env.speed_split)
    sliding = env.cap_sliding + env.cap_viscous * np.abs(vb)
    work_cap = env.cap_kinetic * np.abs(vb) + env.cap_viscous * vb * vb + env.stribeck_excess
    work_cap = work_cap + np.maximum(0.0, s0 - s1) / h
    return {
        "K_proved": float(np.sum(slow & ~k_end)),
        "E1": e1,
        "E5_fast": float(np.max(np.where(fast, sg * f - sliding, -1.0)) / env.cap_static),
        "E5_work": float(np.max(f * vb - work_cap) / (env.cap_static * max(1e-3, np.max(np.abs(vb))))),
        "E2": float(np.max(sg * f - force) / env.cap_static),
        "E3": float(np.max(-sg * f - env.cap_static) / env.cap_static),
        "E4": float(max(np.max(s1), np.max(s0)) / env.stored_max - 1.0),
        "E4_low": float(-min(np.min(s0), np.min(s1)) / env.stored_max),
    }


@pytest.mark.parametrize(("preset", "frequency", "seed"), [("ideal", 80.0, 0), ("ideal", 44.0, 1), ("paper", 80.0, 2)])
def test_the_kernel_stays_inside_the_envelope_at_every_substep(preset, frequency, seed):
    params = make_params(preset, frequency=frequency)
    rng = np.random.default_rng(seed)
    steps = 300  # 0.15 s: random commands, held for 1-8 control steps (stick, slip and releases)
    holds = rng.integers(1, 9, size=steps)
    levels = rng.uniform(params.u_min, params.u_max, size=steps)
    levels[rng.random(steps) < 0.3] = params.u_min  # contact lost / lowest load: releases follow
    commands = np.repeat(levels, holds)[:steps]
    run = _substep_run(params, commands)
    bad = {k: v for k, v in _violations(params, run).items() if v > TOL}
    assert not bad, bad
    assert np.any(np.sign(run["vb"]) * run["f"] < 0.0)  # the release piece is exercised
    k_holds = bool(np.all(params.sigma0 * np.abs(run["z"]) <= params.mu_s * (1.0 + TOL)))
    # (K) is an assumption beyond speed_proved: it holds on these runs except at resonance, where
    # the bristle update overshoots at high speed (|sigma0 z| about 1 % above mu_s, ideal 44 Hz)
    assert k_holds == (frequency != 44.0)


def test_the_best_known_programme_stays_inside_the_envelope():
    params = make_params("ideal", frequency=80.0)
    table = np.array(_best_known("ideal-80Hz")["result"]["table"], dtype=float)
    commands = np.tile(table, int(math.ceil(500 / table.size)))[:500]
    run = _substep_run(params, commands)
    bad = {k: v for k, v in _violations(params, run).items() if v > TOL}
    assert not bad, bad
    assert np.all(params.sigma0 * np.abs(run["z"]) <= params.mu_s * (1.0 + TOL))  # (K) holds throughout


def test_the_contact_is_passive_with_the_bristle_storage():
    for preset in ("ideal", "paper"):
        assert passivity_margin(make_params(preset)) > 0.0


def _constant_power(params: DamperParams, u: float) -> float:
    """Steady contact dissipation (W) under a constant command: 0.4 s settle, 10 periods measured."""
    p = params.to_array()
    s = new_state(p, u0=u)
    out = np.zeros(N_OUT)
    h = p[P_DT]
    advance(p, s, u, int(round(0.4 / h)), out)
    n = int(round(10.0 / params.frequency / h))
    advance(p, s, u, n, out)
    return out[O_D_FRIC] / (n * h)


@pytest.fixture(scope="module")
def bounds() -> dict[tuple[str, float], float]:
    """The certificate at the nominal pair and two frequency-suite scenarios (about 2 min)."""
    got = {}
    for preset, frequency in (("ideal", 80.0), ("paper", 80.0), ("ideal", 200.0)):
        res = lugre_storage_bound(make_params(preset, frequency=frequency))
        assert res is not None and res.residual_w >= 0.0
        got[(preset, frequency)] = res.bound_w
    return got


@pytest.mark.parametrize(("preset", "frequency"), [("ideal", 80.0), ("paper", 80.0), ("ideal", 200.0)])
def test_the_bound_lies_between_every_known_programme_and_the_passive_ceiling(bounds, preset, frequency):
    params = make_params(preset, frequency=frequency)
    bound = bounds[(preset, frequency)]
    entry = _best_known(f"{preset}-{int(frequency)}Hz")
    assert bound >= entry["best_known_w"]
    assert bound >= max(entry["result"]["power_offsets"])
    best_constant = max(_constant_power(params, u) for u in np.linspace(params.u_min, params.u_max, 9))
    assert bound >= best_constant
    assert bound <= passive_ceiling(params)


def test_the_scenario_bounds_report_it_as_conditional_and_coulomb_is_refused():
    params = make_params("ideal", frequency=200.0)
    got = scenario_bounds(params)
    assert got["bound_name"] == "passive_ceiling" and got["bound"] == got["passive_ceiling"]
    assert got["conditional_bound_name"] == "lugre_storage_bound"
    assert got["conditional_bound"] < got["passive_ceiling"] and "(K)" in got["conditional_bound_assumption"]
    assert "conditional_bound" not in scenario_bounds(params, quick=True)
    with pytest.raises(ValueError, match="friction_model"):
        lugre_storage_bound(make_params("ideal", friction_model="coulomb"))
    with pytest.raises(ValueError, match="max_substeps"):
        lugre_storage_bound(params, max_substeps=0)
    assert periodic_substeps(make_params("ideal", frequency=120.0)) == (1250, 3)
    assert lugre_storage_bound(make_params("ideal", frequency=44.0)) is None  # 11 periods: over the cap
