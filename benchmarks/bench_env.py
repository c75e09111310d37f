"""Environment throughput, measured side by side in one run (issue 3; issue 23, item 7).

1. single-env steps/s of ``gym.make("frictiongym/FrictionDamper-v0")`` against
   ``gym.make("CartPole-v1")`` (``ratio_vs_cartpole``, target >= 1.0): both made by ``gym.make``
   (so both behind the same passive env checker and order enforcing), each stepped with one
   constant action drawn from its seeded action space and reset where its episode ends, in
   ``--repeats`` pairs of runs, the two runs of a pair interleaved in chunks (``CHUNKS``) so that
   a load change on a machine shared with other jobs slows both alike; the ratio is the median
   of the pairs' ratios, with their spread (``ratio_vs_cartpole_min``/``_max``, every pair in
   ``ratio_vs_cartpole_runs``);
2. env-steps/s of the native vector env with N copies against Gymnasium's ``SyncVectorEnv`` of
   the single env (``ratio_vs_sync``, target >= 10);
3. the vector env against the bare batched kernel on all cores (``vector_overhead``, the
   extra time per step as a fraction of the kernel's, target <= 0.20).

The figures of 2 and 3 are the best of ``--repeats`` timed runs each.
Writes ``benchmarks/results/bench_env.json``.
Usage: ``python benchmarks/bench_env.py [--json] [--quick] [--num-envs 1024] [--repeats 5]``.
"""

from __future__ import annotations

import argparse
import json
import statistics
import time

import gymnasium as gym
import numpy as np
from _results import start, write

import frictiongym
from frictiongym.envs.core.layout import N_OUT
from frictiongym.envs.step_kernel import N_INFO, N_LEDGER, env_step_batch

ENV_ID = "frictiongym/FrictionDamper-v0"


def _best(fn, repeats: int) -> float:
    return min(fn() for _ in range(repeats))


def _stepper(env_id: str):
    """``(restart, run)`` for a fresh ``gym.make(env_id)``: ``restart()`` resets it with seed 0,
    ``run(steps)`` times ``steps`` further steps (s), resetting where an episode ends."""
    env = gym.make(env_id)
    env.action_space.seed(0)
    action = env.action_space.sample()
    step, reset = env.step, env.reset

    def restart() -> None:
        reset(seed=0)

    def run(steps: int) -> float:
        t = time.perf_counter()
        for _ in range(steps):
            _, _, term, trunc, _ = step(action)
            if term or trunc:
                reset()
        return time.perf_counter() - t

    restart()
    run(1000)  # warm-up: numba's cached code loaded, the passive checker's first-step checks done
    return restart, run


#: Each timed run of the single-env comparison is cut into this many chunks, the two envs' chunks
#: alternating, so that both see the same load on a shared machine.
CHUNKS = 20


def single_env_ratio(steps: int, repeats: int) -> dict[str, float | list[float]]:
    """Steps/s of the frictiongym single env and of CartPole-v1 in ``repeats`` interleaved pairs of
    runs of ``steps`` steps each (the runs of a pair alternate in chunks, the first env of each
    chunk alternating too); the medians of the rates and of the pairs' ratios, and the ratios' spread."""
    envs = {name: _stepper(name) for name in (ENV_ID, "CartPole-v1")}
    chunk = max(1, steps // CHUNKS)
    rates: dict[str, list[float]] = {name: [] for name in envs}
    for _ in range(repeats):
        spent = dict.fromkeys(envs, 0.0)
        for restart, _run in envs.values():
            restart()
        for c in range(CHUNKS):
            for name in list(envs) if c % 2 == 0 else list(envs)[::-1]:
                spent[name] += envs[name][1](chunk)
        for name in envs:
            rates[name].append(chunk * CHUNKS / spent[name])
    ratios = [fg / cp for fg, cp in zip(rates[ENV_ID], rates["CartPole-v1"], strict=True)]
    return {
        "single_env_steps_per_s": statistics.median(rates[ENV_ID]),
        "cartpole_steps_per_s": statistics.median(rates["CartPole-v1"]),
        "ratio_vs_cartpole": statistics.median(ratios),
        "ratio_vs_cartpole_min": min(ratios),
        "ratio_vs_cartpole_max": max(ratios),
        "ratio_vs_cartpole_runs": ratios,
        "single_env_steps_per_run": chunk * CHUNKS,
    }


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
    ap.add_argument(
        "--repeats", type=int, default=5, help="interleaved pairs of single-env runs; timed runs of each vector figure"
    )
    args = ap.parse_args()
    run = start("bench_env")
    single_steps = 5000 if args.quick else 40000
    vec_steps = 20 if args.quick else 200
    sync_copies = 64 if args.quick else 256  # SyncVectorEnv rate per env-step does not depend on N

    single = single_env_ratio(single_steps, args.repeats)
    fg, cp = single["single_env_steps_per_s"], single["cartpole_steps_per_s"]
    native = gym.make_vec(ENV_ID, num_envs=args.num_envs, vectorization_mode="vector_entry_point")
    sync = gym.make_vec(ENV_ID, num_envs=sync_copies, vectorization_mode="sync")
    native_rate = vector_rate(native, vec_steps, args.repeats)
    sync_rate = vector_rate(sync, max(5, vec_steps // 4), args.repeats)
    bare = kernel_rate(native, vec_steps, args.repeats)
    res = {
        "env_id": ENV_ID,
        "frictiongym_version": frictiongym.__version__,
        **single,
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
    ratio, lo, hi = single["ratio_vs_cartpole"], single["ratio_vs_cartpole_min"], single["ratio_vs_cartpole_max"]
    print(
        f"single env      {fg:12,.0f} steps/s   CartPole-v1 {cp:12,.0f} steps/s   ratio {ratio:6.2f}"
        f" (median of {args.repeats}, {lo:.2f}-{hi:.2f})  (target >= 1.0)"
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
