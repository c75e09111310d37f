"""The tuned feedback laws as fractions of the achievable optimum, with the best constant and
the bounds, on four scenarios (ideal actuator at 45, 80, 120 Hz; paper preset at 80 Hz).

Each law is tuned as usual (:meth:`~frictiongym.agents.tunable.TunableLaw.tuned_gains`,
cached), then measured over ``--seeds`` episodes with random excitation phases (grid
offsets), ``--duration`` s long, the first ``--transient`` s not measured. Prints a table and
writes ``benchmarks/results/optimum_laws.json``. Usage::

    python benchmarks/optimum_laws.py [--seeds 8] [--duration 0.6] [--transient 0.4]
"""

from __future__ import annotations

import argparse
import os
import time
from pathlib import Path

import numpy as np
from _results import result_path, start, write

from frictiongym.agents.best_constant import find_best_constant
from frictiongym.agents.cache import TuningCache
from frictiongym.agents.optimum import find_optimum
from frictiongym.agents.registry import make_agent
from frictiongym.envs.core.certificates import passive_ceiling
from frictiongym.envs.core.params import make_params
from frictiongym.envs.make import make_vec
from frictiongym.envs.rollout import episode_steps, run_episodes
from frictiongym.envs.scenario import Scenario

SCENARIOS = {
    "ideal-45Hz": ("ideal", 45.0),
    "ideal-80Hz": ("ideal", 80.0),
    "ideal-120Hz": ("ideal", 120.0),
    "paper-80Hz": ("paper", 80.0),
}
LAWS = ("switching", "clipped-optimal", "clipped-optimal-lugre")
RATE = 2000.0
OUT = result_path("optimum_laws")


def measure(agent, params, seeds: int, duration: float, transient: float) -> float:
    venv = make_vec(agent.scenario.replace(episode_duration=duration), seeds)
    steps, skip = episode_steps(duration, transient, RATE)
    r = run_episodes(venv, lambda o, s, e: agent.predict(o, s, e, deterministic=True), steps, skip, list(range(seeds)))
    venv.close()
    return float(np.mean(r.p_dis))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=8)
    ap.add_argument("--duration", type=float, default=0.6)
    ap.add_argument("--transient", type=float, default=0.4)
    ap.add_argument("--out", default=str(OUT))
    args = ap.parse_args()
    run = start("optimum_laws")
    cache = TuningCache(os.environ.get("FRICTIONGYM_CACHE_DIR") or None)
    rows = []
    for label, (preset, freq) in SCENARIOS.items():
        params = make_params(preset, frequency=freq)
        scenario = Scenario.from_kwargs(preset=preset, frequency=freq, control_rate=RATE)
        row: dict = {"scenario": label, "laws": {}}
        for name in LAWS:
            t0 = time.perf_counter()
            agent = make_agent(name, scenario, cache=cache)
            row["laws"][name] = {
                "gains": agent.gains,
                "tuned_power_w": agent.tuned_power,
                "power_w": measure(agent, None, args.seeds, args.duration, args.transient),
                "wall_s": time.perf_counter() - t0,
            }
            print(f"  {label} {name}: {row['laws'][name]['power_w']:.4f} W", flush=True)
        rows.append(row)
    for row, (preset, freq) in zip(rows, SCENARIOS.values(), strict=True):
        params = make_params(preset, frequency=freq)
        scenario = Scenario.from_kwargs(preset=preset, frequency=freq, control_rate=RATE)
        t0 = time.perf_counter()
        opt = find_optimum(scenario, cache=cache)
        row["optimum_w"] = opt.power
        row["optimum_structured_w"] = opt.structured_power
        row["optimum_wall_s"] = time.perf_counter() - t0
        row["best_constant_w"] = find_best_constant(scenario, cache=cache).power
        row["passive_ceiling_w"] = passive_ceiling(params)
        for v in row["laws"].values():
            v["fraction_of_optimum"] = v["power_w"] / opt.power
    print(f"{'scenario':<12} {'optimum W':>10} {'best const':>10} {'F^2/8c':>8} " + " ".join(f"{n:>22}" for n in LAWS))
    for row in rows:
        laws = " ".join(
            f"{row['laws'][n]['power_w']:>12.4f} ({row['laws'][n]['fraction_of_optimum']:.4f})" for n in LAWS
        )
        print(
            f"{row['scenario']:<12} {row['optimum_w']:>10.4f} {row['best_constant_w']:>10.4f} {row['passive_ceiling_w']:>8.3f} {laws}"
        )
    out = write(run, {"settings": vars(args), "control_rate_hz": RATE, "rows": rows}, path=Path(args.out))
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
