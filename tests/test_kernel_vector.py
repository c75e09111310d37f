"""The batched kernel uses the vector units and keeps its numerics (issue 16).

* The generated machine code of the substep loop (:func:`_run_substeps`) holds packed double
  arithmetic (``v...pd`` on ymm/zmm registers) and LLVM marks its lane loops vectorized.
* The branch-free exponential is within 2 ulp of libm's.
* The fixed Newton evaluations converge for nearly every substep; the rest finish in the
  scalar continuation, and no substep exhausts the iteration cap (``O_N_NEWTON_FAIL``).
"""

from __future__ import annotations

import math
import re

import numpy as np
import pytest
from numba import njit

from frictiongym.envs.core import ideal_params, paper_params
from frictiongym.envs.core.kernel import (
    _LANES,
    W_N_SLOW,
    _run_substeps,
    advance_block,
    exp_neg,
    new_block,
    new_state,
)
from frictiongym.envs.core.layout import N_OUT, O_N_NEWTON_FAIL, O_N_NO_FRICTION


def _compiled_run_substeps() -> tuple[str, str]:
    """Machine code and LLVM IR of the substep loop, compiled afresh (numba cannot inspect
    code loaded from its cache), with the kernel's own options."""
    fresh = njit(error_model="numpy")(_run_substeps.py_func)
    w = new_block()
    w[:] = 0.0
    fresh(w, 0, 1)
    sig = fresh.signatures[0]
    return fresh.inspect_asm(sig), fresh.inspect_llvm(sig)


@pytest.mark.slow
def test_substep_loop_is_vectorized() -> None:
    asm, llvm_ir = _compiled_run_substeps()
    packed = re.findall(r"\bv(?:mul|add|sub|div|fmadd\w*)pd\s+[^\n]*%[yz]mm", asm)
    assert len(packed) >= 200, f"only {len(packed)} packed double instructions"
    assert re.search(r"<(4|8) x double>", llvm_ir)
    # the Newton evaluation is in the vector code: its Stribeck exponential (the only use of the
    # Taylor coefficient 1/13!) is evaluated on vectors
    assert re.search(r"fmul <(4|8) x double>[^\n]*0x3DE6124613A86D09", llvm_ir)
    assert re.search(r"\bvdivpd\s+[^\n]*%[yz]mm", asm)


def test_exp_neg_matches_libm() -> None:
    q = np.concatenate([np.linspace(0.0, 39.999, 40_001), np.geomspace(1e-300, 1.0, 2_000), [40.0, 41.0, 1e300]])
    for x in q:
        ref = math.exp(-x) if x < 40.0 else 0.0
        got = exp_neg(float(x))
        assert got == ref or abs(got - ref) <= 4.5e-16 * ref, (x, got, ref)


@pytest.mark.parametrize("preset", [paper_params, ideal_params], ids=["paper", "ideal"])
def test_fixed_newton_count_suffices(preset) -> None:  # type: ignore[no-untyped-def]
    """Random commands over 0.5 s at 2 kHz on a block of LuGre systems at 10-200 Hz."""
    rng = np.random.default_rng(3)
    n = _LANES
    plist = [preset(frequency=float(f)) for f in rng.choice([10.0, 45.0, 80.0, 123.0, 200.0], n)]
    p2d = np.stack([p.to_array() for p in plist])
    s = np.stack([new_state(p2d[i], x0=rng.normal(0, 1e-3), v0=rng.normal(0, 0.1)) for i in range(n)])
    lo = np.array([p.u_min for p in plist])
    hi = np.array([p.u_max for p in plist])
    out = np.zeros((n, N_OUT))
    w = new_block()
    slow = fails = 0.0
    n_steps, n_sub = 1000, 25
    for _ in range(n_steps):
        advance_block(p2d, s, rng.uniform(lo, hi), n_sub, out, 0, n, w)
        slow += w[W_N_SLOW : W_N_SLOW + n].sum()
        fails += out[:, O_N_NEWTON_FAIL].sum()
        assert np.all(out[:, O_N_NO_FRICTION] == 0.0)  # LuGre never takes the Coulomb fallback
    assert fails == 0.0
    assert slow <= 1e-3 * n * n_steps * n_sub, f"{slow:.0f} substeps needed the scalar continuation"


@pytest.mark.parametrize("model", ["lugre", "coulomb"])
@pytest.mark.parametrize("n_rows", [1, 5, _LANES, 3 * _LANES + 7])
def test_single_model_batches_equal_scalar(model: str, n_rows: int) -> None:
    """Blocks of one model run the vectorized loops: still bit-identical to ``advance`` per row
    (per-row parameters: frequencies, presets, amplifier on/off, v_d; blocks full and partial)."""
    from frictiongym.envs.core.kernel import advance, advance_batch

    rng = np.random.default_rng(n_rows)
    plist = []
    for i in range(n_rows):
        kw: dict[str, object] = {"friction_model": model, "frequency": float(rng.choice([10.0, 80.0, 200.0]))}
        if i % 3 == 0:
            kw.update(amp_bandwidth=float(rng.uniform(100.0, 5000.0)), amp_slew_rate=float(rng.uniform(1e3, 1e6)))
        preset = paper_params if i % 2 else ideal_params
        if i % 4 == 1:  # v_d != v_s: the block takes the general Newton loop (two exponentials)
            kw.update(v_d=0.5 * preset().v_s)
        plist.append(preset(**kw))
    p2d = np.stack([p.to_array() for p in plist])
    s_batch = np.stack([new_state(p2d[i], x0=rng.normal(0, 1e-3), v0=rng.normal(0, 0.1)) for i in range(n_rows)])
    s_scalar = s_batch.copy()
    lo = np.array([p.u_min for p in plist])
    hi = np.array([p.u_max for p in plist])
    out_batch = np.zeros((n_rows, N_OUT))
    out_scalar = np.zeros((n_rows, N_OUT))
    for _ in range(8):
        u = rng.uniform(lo - 20.0, hi + 20.0)
        advance_batch(p2d, s_batch, u, 25, out_batch)
        for i in range(n_rows):
            advance(p2d[i], s_scalar[i], u[i], 25, out_scalar[i])
        assert np.array_equal(s_batch, s_scalar)
        assert np.array_equal(out_batch, out_scalar)
