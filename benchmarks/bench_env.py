"""Environment throughput, measured side by side in one run (issue 3).

1. single-env steps/s of ``gym.make("frictiongym/FrictionDamper-v0")`` against
   ``gym.make("CartPole-v1")`` (``ratio_vs_cartpole``, target >= 1.0);
2. env-steps/s of the native vector env with N copies against Gymnasium's ``SyncVectorEnv`` of
   the single env (``ratio_vs_sync``, target >= 10);
3. the vector env against the bare batched kernel on all cores (``vector_overhead``, the
   extra time per step as a fraction of the kernel's, target <= 0.20).

Each figure is the best of ``--repeats`` timed runs (these machines are noisy).
Writes ``benchmarks/results/bench_env.json``.
Usage: ``python benchmarks/bench_env.py [--json] [--quick] [--num-envs 1024]``.
"""

from __future__ import annotations

import argparse
import json
import time

import gymnasium as gym
import numpy as np
from _results import start, write
from frictiongym.envs.core.layout import N_OUT
from frictiongym.envs.step_kernel import N_INFO, N_LEDGER, env_step_batch

import frictiongym

ENV_ID = "frictiongym/FrictionDamper-v0"


def _best(fn, repeats: int) -> float:
    return min(fn() for _ in range(repeats))


def single_env_rate(env_id: str, steps: int, repeats: int) -> float:
    env = gym.make(env_id)
    action = env.action_space.sample()

    def run() -> float:
        env.reset(seed=0)
        t = time.perf_counter()
        for _ in range(steps):
            _, _, term, trunc, _ = env.step(action)
            if term or trunc:
                env.reset()
        return time.perf_counter() - t

    run()
    return steps / _best(run, repeats)


def vector_rate(venv: gym.vector.VectorEnv, steps: int, repeats: int) -> float:
    actions = np.zeros((venv.num_envs, 1), np.float32)

    def run() -> float:
        venv.reset(seed=0)
        t = time.perf_counter()
        for _ in range(steps):
            venv.step(actions)
        return time.perf_counter() - t

    run()
    return venv.num_envs * steps / _best(run, repeats)


def kernel_rate(venv, steps: int, repeats: int) -> float:
    """The batched control-step kernel alone on the vector env's own arrays."""
    inner = venv.unwrapped
    inner.reset(seed=0)
    core = inner._core
    p, s0 = core.p.copy(), core.s.copy()
    s = s0.copy()
    n = s.shape[0]
    out = np.zeros((n, N_OUT))
    led = np.zeros((n, N_LEDGER))
    obs = np.zeros_like(core.obs)
    info = np.zeros((n, N_INFO))
    a = np.zeros(n)

    def run() -> float:
        s[:] = s0  # same start (from rest) as the vector env's timed runs
        t = time.perf_counter()
        for _ in range(steps):
            env_step_batch(p, s, a, inner.scenario.n_sub, out, led, core.scale, obs, info)
        return time.perf_counter() - t

    run()
    return n * steps / _best(run, repeats)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", action="store_true", help="print one JSON object")
    ap.add_argument("--quick", action="store_true", help="fewer steps (smoke test)")
    ap.add_argument("--num-envs", type=int, default=1024)
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args()
    run = start("bench_env")
    single_steps = 5000 if args.quick else 40000
    vec_steps = 20 if args.quick else 200
    sync_copies = 64 if args.quick else 256  # SyncVectorEnv rate per env-step does not depend on N

    fg = single_env_rate(ENV_ID, single_steps, args.repeats)
    cp = single_env_rate("CartPole-v1", single_steps, args.repeats)
    native = gym.make_vec(ENV_ID, num_envs=args.num_envs, vectorization_mode="vector_entry_point")
    sync = gym.make_vec(ENV_ID, num_envs=sync_copies, vectorization_mode="sync")
    native_rate = vector_rate(native, vec_steps, args.repeats)
    sync_rate = vector_rate(sync, max(5, vec_steps // 4), args.repeats)
    bare = kernel_rate(native, vec_steps, args.repeats)
    res = {
        "env_id": ENV_ID,
        "frictiongym_version": frictiongym.__version__,
        "single_env_steps_per_s": fg,
        "cartpole_steps_per_s": cp,
        "ratio_vs_cartpole": fg / cp,
        "num_envs": args.num_envs,
        "vector_env_steps_per_s": native_rate,
        "sync_vector_env_steps_per_s": sync_rate,
        "ratio_vs_sync": native_rate / sync_rate,
        "bare_kernel_env_steps_per_s": bare,
        "vector_overhead": bare / native_rate - 1.0,
    }
    out = write(run, res)
    if args.json:
        print(json.dumps(res))
        return
    print(
        f"single env      {fg:12,.0f} steps/s   CartPole-v1 {cp:12,.0f} steps/s   ratio {fg / cp:6.2f}  (target >= 1.0)"
    )
    print(
        f"vector env x{args.num_envs:<5d}{native_rate:12,.0f} env-steps/s   SyncVectorEnv {sync_rate:10,.0f}   ratio {native_rate / sync_rate:6.1f}  (target >= 10)"
    )
    print(
        f"bare kernel     {bare:12,.0f} env-steps/s   vector-env overhead {100 * res['vector_overhead']:5.1f}%  (target <= 20%)"
    )
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
