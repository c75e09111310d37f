"""Growth of the achievable optimum (:func:`frictiongym.agents.optimum.find_optimum`) with the
control rate, on the two nominal scenarios (ideal actuator and paper preset at 80 Hz).

Prints a table (power in W, ratio to the 2 kHz optimum, to the best constant and to F^2/8c,
wall and CPU time) and writes ``benchmarks/results/optimum_control_rate.json``. Usage::

    python benchmarks/optimum_control_rate.py [--rates 1000 2000 5000 10000 50000] [--quick]
"""

from __future__ import annotations

import argparse
import os
import time
from pathlib import Path

from _results import result_path, start, write

from frictiongym.agents.best_constant import find_best_constant
from frictiongym.agents.cache import TuningCache
from frictiongym.agents.optimum import find_optimum
from frictiongym.envs.scenario import Scenario

SCENARIOS = {"ideal-80Hz": ("ideal", 80.0), "paper-80Hz": ("paper", 80.0)}
RATES = (1000.0, 2000.0, 5000.0, 10000.0, 50000.0)
OUT = result_path("optimum_control_rate")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rates", nargs="+", type=float, default=list(RATES))
    ap.add_argument("--quick", action="store_true", help="the finder's quick settings")
    ap.add_argument("--out", default=str(OUT))
    args = ap.parse_args()
    run = start("optimum_control_rate")
    cache = TuningCache(os.environ.get("FRICTIONGYM_CACHE_DIR") or None)
    rows = []
    for label, (preset, freq) in SCENARIOS.items():
        base = Scenario.from_kwargs(preset=preset, frequency=freq)
        best_const = find_best_constant(base, cache=cache).power
        for rate in args.rates:
            t0, c0 = time.perf_counter(), time.process_time()
            res = find_optimum(base.replace(control_rate=rate), cache=cache, quick=args.quick)
            wall, cpu = time.perf_counter() - t0, time.process_time() - c0
            rows.append(
                {
                    "scenario": label,
                    "control_rate_hz": rate,
                    "n_sub": res.n_sub,
                    "steps_per_period": res.steps_per_period,
                    "mode": res.mode,
                    "bins": res.bins,
                    "parameterization": res.parameterization,
                    "power_w": res.power,
                    "structured_power_w": res.structured_power,
                    "power_adapted_w": res.power_adapted,
                    "adapted_spread": res.offset_spread,
                    "source": res.source,
                    "offset_spread": res.offset_spread,
                    "best_constant_w": best_const,
                    "ratio_best_constant": res.power / best_const,
                    "ratio_passive_ceiling": res.power / res.power_bound,
                    "bang_bang": res.bang_bang,
                    "settle_time_s": res.settle_time,
                    "measure_time_s": res.measure_time,
                    "measure_cycles": res.measure_cycles,
                    "settle_check": res.settle_check,
                    "evaluations": res.evaluations,
                    "search_wall_s": res.wall_time,
                    "wall_s": wall,
                    "cpu_s": cpu,
                }
            )
            print(f"  {label} {rate:g} Hz: {res.power:.4f} W ({wall:.1f} s)", flush=True)
    ref = {r["scenario"]: r["power_w"] for r in rows if r["control_rate_hz"] == 2000.0}
    print(
        f"{'scenario':<12} {'rate Hz':>8} {'mode':<22} {'bins':>5} {'P W':>9} {'bang-bang W':>11} {'/2kHz':>7} "
        f"{'/best const':>11} {'/F^2/8c':>8} {'spread %':>8} {'adapted W':>9} {'wall s':>7} {'cpu s':>7}"
    )
    for r in rows:
        rel = r["power_w"] / ref[r["scenario"]] if r["scenario"] in ref else float("nan")
        r["ratio_2khz"] = rel
        print(
            f"{r['scenario']:<12} {r['control_rate_hz']:>8g} {r['mode']:<22} {r['bins']:>5} {r['power_w']:>9.4f} "
            f"{r['structured_power_w']:>11.4f} {rel:>7.4f} {r['ratio_best_constant']:>11.4f} "
            f"{r['ratio_passive_ceiling']:>8.4f} {100 * r['offset_spread']:>8.2f} {r['power_adapted_w']:>9.4f} "
            f"{r['wall_s']:>7.1f} {r['cpu_s']:>7.1f}"
        )
    out = write(run, {"quick": args.quick, "rows": rows}, path=Path(args.out))
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
