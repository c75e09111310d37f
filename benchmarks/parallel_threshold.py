"""Where the parallel control-step kernel starts to pay: ``env_step_batch`` (``prange`` over
blocks of 32 rows, all numba threads) against its one-thread twin ``env_step_rows`` at several
batch sizes, on the vector env's own arrays (ideal preset, 80 Hz, 2 kHz control).

The vector env steps a batch with the parallel kernel from ``PARALLEL_MIN_ROWS`` copies on
(``envs/step_kernel.py``); this measures the ratio behind that threshold. Wall clock, best of
``--repeats`` runs of ``--steps`` control steps, both kernels alternated at every size. Prints a
table and writes ``benchmarks/results/parallel_threshold.json``. Usage::

    python benchmarks/parallel_threshold.py [--sizes 1 6 32 64 128 1024] [--quick]
"""

from __future__ import annotations

import argparse
import sys
import time

import gymnasium as gym
import numba
import numpy as np
from _results import start, write

import frictiongym  # noqa: F401  (registers the ids)
from frictiongym.envs.core.layout import N_OUT
from frictiongym.envs.step_kernel import N_INFO, N_LEDGER, PARALLEL_MIN_ROWS, env_step_batch, env_step_rows

ENV_ID = "frictiongym/FrictionDamperIdeal-v0"
SIZES = (1, 6, 32, 64, 128, 256, 1024)


def rates(n: int, steps: int, repeats: int) -> dict[str, float]:
    """Env-steps per wall second of both kernels on ``n`` copies."""
    venv = gym.make_vec(ENV_ID, num_envs=n, vectorization_mode="vector_entry_point")
    inner = venv.unwrapped
    inner.reset(seed=0)
    p, s0 = inner.param_rows, inner.states
    s = s0.copy()
    out = np.zeros((n, N_OUT))
    led = np.zeros((n, N_LEDGER))
    obs = np.zeros((n, inner.single_observation_space.shape[0]), np.float32)
    info = np.zeros((n, N_INFO))
    scale = inner._core.scale
    u = np.zeros(n)  # the normalized action: mid-range command, 100 N on the ideal preset
    n_sub = inner.scenario.n_sub
    best = {"parallel": np.inf, "one_thread": np.inf}
    kernels = {"parallel": env_step_batch, "one_thread": env_step_rows}
    for k in kernels.values():  # warm (compile or load from cache)
        k(p, s, u, n_sub, out, led, scale, obs, info)
    for _ in range(repeats):
        for name, k in kernels.items():
            s[:] = s0
            t = time.perf_counter()
            for _ in range(steps):
                k(p, s, u, n_sub, out, led, scale, obs, info)
            best[name] = min(best[name], time.perf_counter() - t)
    venv.close()
    r = {f"{name}_env_steps_per_s": n * steps / t for name, t in best.items()}
    r["ratio_one_thread_over_parallel"] = r["one_thread_env_steps_per_s"] / r["parallel_env_steps_per_s"]
    return r


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", nargs="+", type=int, default=list(SIZES))
    ap.add_argument("--steps", type=int, default=None, help="control steps per timed run (default 400; 100 quick)")
    ap.add_argument("--repeats", type=int, default=None, help="timed runs per kernel and size (default 7; 3 quick)")
    ap.add_argument("--quick", action="store_true")
    args = ap.parse_args(argv)
    if any(n < 1 for n in args.sizes):
        ap.error("--sizes must be >= 1")
    steps = args.steps or (100 if args.quick else 400)
    repeats = args.repeats or (3 if args.quick else 7)
    run = start("parallel_threshold", None if argv is None else [sys.argv[0], *argv])
    rows = [{"rows": n, **rates(n, steps, repeats)} for n in args.sizes]
    result = {
        "env_id": ENV_ID,
        "threads": numba.get_num_threads(),
        "steps": steps,
        "repeats": repeats,
        "quick": args.quick,
        "parallel_min_rows": PARALLEL_MIN_ROWS,
        "sizes": rows,
    }
    out = write(run, result)
    print(f"{'rows':>6} {'parallel /s':>12} {'1 thread /s':>12} {'1 thread / parallel':>20}")
    for r in rows:
        print(
            f"{r['rows']:>6} {r['parallel_env_steps_per_s']:>12.3e} {r['one_thread_env_steps_per_s']:>12.3e}"
            f" {r['ratio_one_thread_over_parallel']:>19.2f}x"
        )
    print(f"{result['threads']} numba threads; wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
