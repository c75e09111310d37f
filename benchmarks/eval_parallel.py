"""Wall time of ``frictiongym eval``'s rollouts: one process with the batched vector env
against scenarios spread over worker processes, side by side in one run.

Fixed-gain agents (no tuning) on four scenarios; every configuration first runs once to warm
the numba caches, then is timed. Usage::

    python benchmarks/eval_parallel.py [--workers 2] [--seeds 4] [--json]

Writes ``benchmarks/results/eval_parallel.json``.
"""

from __future__ import annotations

import argparse
import json
import os
import time

from _results import start, write

from frictiongym.agents.cache import TuningCache
from frictiongym.eval.evaluate import EvalSettings, evaluate, make_scenarios

AGENTS = ["constant:60", "switching:f_high=200,f_low=0", "lyapunov:g=120", "clipped-optimal:k_d=1e5,c_d=15"]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--seeds", type=int, default=4)
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()
    run = start("eval_parallel")
    scenarios = make_scenarios(["frictiongym/FrictionDamperIdeal-v0"], frequencies=[50.0, 70.0, 90.0, 110.0])
    settings = EvalSettings(seeds=tuple(range(args.seeds)), episodes=2, episode_duration=0.5, transient=0.1)
    cache = TuningCache()
    evaluate(AGENTS, scenarios[:1], settings, cache=cache)  # warm numba and the best-constant cache
    times = {}
    for workers in (1, args.workers):
        t0 = time.perf_counter()
        evaluate(AGENTS, scenarios, settings, cache=cache, workers=workers)
        times[f"workers={workers}"] = time.perf_counter() - t0
    out = {
        "cpu_count": os.cpu_count(),
        "scenarios": len(scenarios),
        "agents": len(AGENTS),
        "episodes_per_agent": settings.n_episodes,
        "wall_time_s": times,
        "speedup_processes": times["workers=1"] / times[f"workers={args.workers}"],
    }
    write(run, out)
    if args.json:
        print(json.dumps(out))
    else:
        for k, v in out.items():
            print(f"{k:>20}: {v}")


if __name__ == "__main__":
    main()
