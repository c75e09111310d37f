"""The batched kernels give bit-identical results to the scalar one (issue 2, "batched == scalar").

Rows mix LuGre and Coulomb friction, piezo and ideal actuators, amplifier dynamics on and off,
frequencies 10-200 Hz and displaced/moving starts; ``advance_batch`` (one call per control step)
and ``advance_schedule_batch`` (a whole command sequence) must reproduce row-by-row ``advance``
/ ``advance_schedule`` exactly (``np.array_equal``, not approx).
"""

from __future__ import annotations

import numpy as np
import pytest

from frictiongym.envs.core import DamperParams, ideal_params, paper_params
from frictiongym.envs.core.kernel import advance, advance_batch, advance_schedule, advance_schedule_batch, new_state
from frictiongym.envs.core.layout import N_OUT, N_STATE
from frictiongym.envs.core.steady_state import steady_state, steady_state_batch

N_ROWS = 48  # more rows than threads, so that prange really splits the batch
N_SUB = 25


def _mixed_params(n: int, rng: np.random.Generator) -> list[DamperParams]:
    out = []
    for i in range(n):
        kw: dict[str, object] = {
            "friction_model": ("lugre", "coulomb")[i % 2],
            "frequency": float(rng.choice([10.0, 45.0, 80.0, 123.0, 200.0])),
            "amplitude": float(rng.uniform(10.0, 120.0)),
            "phase": float(rng.uniform(-np.pi, np.pi)),
        }
        if i % 3 == 0:
            kw.update(amp_bandwidth=float(rng.uniform(100.0, 5000.0)), amp_slew_rate=float(rng.uniform(1e3, 1e6)))
        out.append(paper_params(**kw) if (i // 2) % 2 else ideal_params(**kw))
    return out


def _setup(shared: bool, seed: int = 0):
    rng = np.random.default_rng(seed)
    plist = _mixed_params(1 if shared else N_ROWS, rng)
    p2d = np.stack([p.to_array() for p in plist])
    states = np.stack(
        [new_state(p2d[0 if shared else i], x0=rng.normal(0, 1e-3), v0=rng.normal(0, 0.1)) for i in range(N_ROWS)]
    )
    lo = np.array([p.u_min for p in plist])
    hi = np.array([p.u_max for p in plist])
    return p2d, states, lo, hi, rng


@pytest.mark.parametrize("shared", [False, True], ids=["per-row-params", "shared-params"])
def test_advance_batch_equals_scalar(shared: bool) -> None:
    p2d, s_batch, lo, hi, rng = _setup(shared)
    s_scalar = s_batch.copy()
    out_batch = np.zeros((N_ROWS, N_OUT))
    out_scalar = np.zeros((N_ROWS, N_OUT))
    for _ in range(6):  # successive control steps, commands beyond the range included (clipped)
        u = rng.uniform(lo - 20.0, hi + 20.0, size=N_ROWS)
        advance_batch(p2d, s_batch, u, N_SUB, out_batch)
        for i in range(N_ROWS):
            advance(p2d[0 if shared else i], s_scalar[i], u[i], N_SUB, out_scalar[i])
        assert np.array_equal(s_batch, s_scalar)
        assert np.array_equal(out_batch, out_scalar)
    assert np.all(np.isfinite(s_batch)) and np.any(s_batch != 0.0)


@pytest.mark.parametrize("shared", [False, True], ids=["per-row-params", "shared-params"])
def test_advance_schedule_batch_equals_scalar(shared: bool) -> None:
    n_steps = 40
    p2d, s_batch, lo, hi, rng = _setup(shared, seed=1)
    s_sched = s_batch.copy()
    s_steps = s_batch.copy()
    u = rng.uniform(lo[:, None] if not shared else lo[0], hi[:, None] if not shared else hi[0], size=(N_ROWS, n_steps))
    outs_batch = np.zeros((N_ROWS, n_steps, N_OUT))
    advance_schedule_batch(p2d, s_batch, u, N_SUB, outs_batch)
    outs_sched = np.zeros_like(outs_batch)
    outs_steps = np.zeros_like(outs_batch)
    for i in range(N_ROWS):
        row = p2d[0 if shared else i]
        advance_schedule(row, s_sched[i], u[i], N_SUB, outs_sched[i])
        for j in range(n_steps):
            advance(row, s_steps[i], u[i, j], N_SUB, outs_steps[i, j])
    assert np.array_equal(s_batch, s_sched) and np.array_equal(outs_batch, outs_sched)
    assert np.array_equal(s_batch, s_steps) and np.array_equal(outs_batch, outs_steps)


def test_batch_rows_are_independent() -> None:
    """Changing one row's command changes that row only."""
    p2d, s0, lo, hi, rng = _setup(False, seed=2)
    u = rng.uniform(lo, hi)
    a, b = s0.copy(), s0.copy()
    out = np.zeros((N_ROWS, N_OUT))
    advance_batch(p2d, a, u, N_SUB, out)
    u2 = u.copy()
    u2[5] = lo[5] if u[5] > 0.5 * (lo[5] + hi[5]) else hi[5]
    advance_batch(p2d, b, u2, N_SUB, out)
    changed = np.any(a != b, axis=1)
    assert changed[5] and changed.sum() == 1


def test_steady_state_batch_equals_single() -> None:
    """steady_state_batch over commands and over parameter sets equals one-by-one steady_state."""
    p = paper_params()
    commands = [-200.0, -50.0, 0.0, 120.0]
    batch = steady_state_batch(p, commands, settle_time=0.1, measure_cycles=5)
    for c, ss in zip(commands, batch, strict=True):
        assert ss == steady_state(p, c, settle_time=0.1, measure_cycles=5)
    plist = [ideal_params(), ideal_params(friction_model="coulomb"), ideal_params(mu_c=0.3, mu_s=0.45)]
    batch = steady_state_batch(plist, [60.0], settle_time=0.1, measure_cycles=5)
    for q, ss in zip(plist, batch, strict=True):
        assert ss == steady_state(q, 60.0, settle_time=0.1, measure_cycles=5)


def test_new_state_shape_and_clipping() -> None:
    p = paper_params()
    pa = p.to_array()
    s = new_state(pa, u0=1e3)
    assert s.shape == (N_STATE,) and s.dtype == np.float64
    t = new_state(pa, u0=p.u_max)
    assert np.array_equal(s, t)  # the initial command is clipped to the range
