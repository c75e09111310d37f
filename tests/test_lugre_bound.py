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
from frictiongym.envs.core.layout import N_OUT, O_D_FRIC, P_DT, S_FF, S_FN, S_V, S_X, S_Z
from frictiongym.envs.core.lugre_bound import (
    _SCALES,
    UNLOAD_CUTS,
    _load_cap,
    _piece_linear,
    _pieces,
    _stribeck,
    envelope,
    lugre_storage_bound,
    passivity_margin,
    periodic_substeps,
    sliding_margin,
)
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
    at its start and end (J), z at its start and end (m), x and v at its start and v at its end
    (m, m/s)."""
    p = params.to_array()
    s = new_state(p)
    out = np.zeros(N_OUT)
    h = p[P_DT]
    n_sub = int(round(1.0 / (CONTROL_RATE * h)))
    rows = []
    for u in commands:
        for _ in range(n_sub):
            x0, v0, z0, e0 = s[S_X], s[S_V], s[S_Z], 0.5 * params.sigma0 * max(s[S_FN], 0.0) * s[S_Z] ** 2
            advance(p, s, float(u), 1, out)
            e1 = 0.5 * params.sigma0 * max(s[S_FN], 0.0) * s[S_Z] ** 2
            rows.append((s[S_FF], (s[S_X] - x0) / h, e0, e1, s[S_Z], z0, x0, v0, s[S_V]))
    a = np.array(rows)
    keys = ("f", "vb", "s0", "s1", "z", "z0", "x0", "v0", "v1")
    return {**{key: a[:, col] for col, key in enumerate(keys)}, "h": h}


def _random_commands(params: DamperParams, seed: int, steps: int = 300) -> np.ndarray:
    """Random commands (one per control step; 300 = 0.15 s), held for 1-8 control steps, 30 % at
    ``u_min`` (contact lost / lowest load: releases follow): stick, slip and releases."""
    rng = np.random.default_rng(seed)
    holds = rng.integers(1, 9, size=steps)
    levels = rng.uniform(params.u_min, params.u_max, size=steps)
    levels[rng.random(steps) < 0.3] = params.u_min
    return np.repeat(levels, holds)[:steps]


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
    run = _substep_run(params, _random_commands(params, seed))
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


def _split_pieces(params: DamperParams, run: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """Per substep inside (K) at both ends (module docstring, step 6): the piece of the split
    certificate it belongs to, whether the code's rows of that piece (:func:`_piece_linear`)
    hold at it, and the margins of (E5'), (E6) and (E7) computed from the docstring's formulas.
    The sign classes are those of v at the substep's ends (0: v >= 0)."""
    env = envelope(params)
    inside = (params.sigma0 * np.abs(run["z0"]) <= params.mu_s * (1.0 + TOL)) & (
        params.sigma0 * np.abs(run["z"]) <= params.mu_s * (1.0 + TOL)
    )
    run = {key: (val[inside] if isinstance(val, np.ndarray) else val) for key, val in run.items()}
    f, vb, s0, s1, h = run["f"], run["vb"], run["s0"], run["s1"], run["h"]
    a_cls, b_cls = (run["v0"] < 0.0).astype(int), (run["v1"] < 0.0).astype(int)
    sg = np.where(a_cls == b_cls, 1.0 - 2.0 * a_cls, np.where(vb < 0.0, -1.0, 1.0))
    assert np.all(sg * vb >= 0.0)  # a substep that keeps its class has the sign of vb of its class
    kind = np.where(sg * f < 0.0, 3, np.where(s1 >= s0, 0, 2))
    speed = np.abs(vb)
    pieces = _pieces(env, True)
    one = np.eye(6)[5]
    held = np.zeros(vb.size, dtype=bool)
    lo_of = np.full(vb.size, np.nan)
    hi_of = np.full(vb.size, np.nan)
    for n in range(vb.size):
        y = np.array([run["x0"][n], run["v0"][n], f[n], s0[n], s1[n], 1.0]) / _SCALES
        forms = {"vb": vb[n] * one, "v1": run["v1"][n] * one}
        for piece in pieces:
            if piece[:4] != (a_cls[n], b_cls[n], sg[n], kind[n]) or not piece[4] <= speed[n] <= piece[5]:
                continue
            rows = _piece_linear(env, forms, piece, True, params)
            scale = max(1e-300, max(float(np.abs(row * y).max()) for row in rows))
            if all(float(row @ y) >= -TOL * scale for row in rows) or np.isnan(lo_of[n]):
                held[n] = all(float(row @ y) >= -TOL * scale for row in rows)
                lo_of[n], hi_of[n] = piece[4], piece[5]  # a speed on a cut lies in both bins
            if held[n]:
                break
    slide = params.normal_force_max * np.array([_stribeck(params, lo) for lo in np.nan_to_num(lo_of)])
    keep = a_cls == b_cls
    unload = keep & (kind == 2) & (lo_of > 0.0)
    load = keep & (kind == 0) & (lo_of > 0.0)
    excess = np.where(unload, (s0 - s1) / (h * np.where(lo_of > 0.0, lo_of, 1.0)), 0.0)
    cap = np.array([_load_cap(params, lo, hi) if ok else np.inf for lo, hi, ok in zip(lo_of, hi_of, load, strict=True)])
    return {
        "held": held,
        "piece": ~np.isnan(lo_of),
        "speed": speed,
        "lo": lo_of,
        "hi": hi_of,
        "load": load,
        "unload": unload,
        "E5'": np.where(load, slide + env.cap_viscous * speed - sg * f, np.inf) / env.cap_static,
        "E6": np.where(unload, slide + env.cap_viscous * speed + excess - sg * f, np.inf) / env.cap_static,
        "E6_work": np.where(unload, slide * speed + env.cap_viscous * vb * vb + (s0 - s1) / h - f * vb, np.inf),
        "E7": np.where(np.isfinite(cap), cap - s1, np.inf) / env.stored_max,
        "E7_fill": np.where(np.isfinite(cap), s1 / np.where(np.isfinite(cap), cap, 1.0), 0.0),
    }


@pytest.mark.parametrize(
    ("preset", "seed"),
    [("ideal", 3), ("paper", 4), ("ideal", None)],
    ids=["ideal-random", "paper-random", "ideal-best"],
)
def test_every_substep_lies_in_a_piece_of_the_split_certificate(preset, seed):
    """Step 6 of the module docstring, substep by substep at 80 Hz: random programmes and the
    shipped best-known one (seed None). Each substep has a piece (speed bin) whose rows, as the
    code imposes them, hold; (E5'), (E6) and its work cap, (E7) hold on the binned pieces, and
    they are exercised: substeps fill the bins above v_a, and (E6) and (E7) are nearly reached (so
    a cap set too low fails)."""
    params = make_params(preset, frequency=80.0)
    if seed is None:
        table = np.array(_best_known("ideal-80Hz")["result"]["table"], dtype=float)
        commands = np.tile(table, int(math.ceil(300 / table.size)))[:300]
    else:
        commands = _random_commands(params, seed)
    got = _split_pieces(params, _substep_run(params, commands))
    env = envelope(params)
    assert np.all(got["piece"]) and np.all(got["held"]), np.flatnonzero(~got["held"])[:10]
    scale = env.cap_static * max(1e-3, float(np.max(got["speed"])))
    for key, norm in (("E5'", 1.0), ("E6", 1.0), ("E6_work", scale), ("E7", 1.0)):
        assert float(np.min(got[key])) / norm >= -TOL, key
    assert np.count_nonzero(got["load"] & (got["lo"] == env.speed_split)) > 10  # the (E7) bin [v_a, v_o]
    assert np.count_nonzero(got["unload"]) > 10  # the (E6) bins
    assert float(np.max(got["E7_fill"])) > 0.9  # (E7) nearly tight: S_{i+1} reaches 90 % of its cap
    assert float(np.min(got["E6"])) < 0.1  # (E6) within 0.1 A (tight, u = 1, on the best known)
    lows = {0.0, env.speed_split, env.speed_overshoot, *UNLOAD_CUTS}
    assert set(np.unique(got["lo"])) <= lows


def test_the_contact_is_passive_with_the_bristle_storage():
    for preset in ("ideal", "paper"):
        assert passivity_margin(make_params(preset)) > 0.0
        assert sliding_margin(make_params(preset)) > 0.0  # (E0): kappa >= 0 at every speed
    # DamperParams admits sigma1(v) |v| above s(v) (up to 4 mu_c): kappa < 0 there, the force caps
    # of the envelope fail, and no certificate is returned
    params = make_params("ideal", frequency=200.0, sigma1=150.0, dt=5e-6)
    assert passivity_margin(params) > 0.0 and sliding_margin(params) < 0.0
    assert lugre_storage_bound(params) is None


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
