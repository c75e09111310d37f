"""Reliability figures (issue 6): adversarial policies and long runs, measured in one run.

1. **Adversarial grid**: every policy of ``benchmarks/adversarial.py`` on both presets, LuGre and
   Coulomb, at several excitation frequencies, at the default control rate (2 kHz) and at the
   integrator's substep rate (the policy acts on every substep). Per run: the fraction of the
   injected energy that the ledger cannot account for (target <= 1e-6), the most negative
   per-step contact power (>= 0 for a passive contact) and the steady-state mean reward over
   the absolute bound F^2/(8c) (must stay below 1).
2. **Long single-env run**: one ``FrictionDamperEnv`` episode of ``--single-steps`` control
   steps (default 10^6, 500 s of simulated time) under random actions: no non-finite value and
   ledger drift |residual| / W_exc <= 1e-6.
3. **Long vector-env run**: ``--vector-envs`` copies (default 4096) of the Random scenario
   (per-copy frequency, amplitude, mu) for ``--vector-steps`` steps each (default 24414, so
   10^8 env-steps), one continuous episode per copy, the same checks on every copy. The rate is
   measured first and the expected wall time printed (on stderr) before the long part starts.

Usage: ``python benchmarks/bench_reliability.py [--json] [--quick] [--sections adversarial,single,vector]``.
``--quick`` shrinks every count (a smoke test of the script). Writes ``benchmarks/results/bench_reliability.json``. Long runs belong here, not in CI.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from typing import Any

import numpy as np
from _results import start, write
from adversarial import attack, policy_names

from frictiongym.envs.core.params import DEFAULT_DT
from frictiongym.envs.friction_damper import FrictionDamperEnv
from frictiongym.envs.vector import FrictionDamperVectorEnv

#: The issue's target for the ledger: at most 1e-6 of the injected energy unaccounted for.
LEDGER_TARGET = 1e-6
SECTIONS = ("adversarial", "single", "vector")


def _log(msg: str) -> None:
    print(msg, file=sys.stderr, flush=True)


# ---------------------------------------------------------------------------- 1. adversarial grid
def adversarial_grid(frequencies: list[float], duration: float, fast_duration: float) -> dict[str, Any]:
    """Every policy x preset x friction law x frequency x control rate."""
    runs = []
    t0 = time.perf_counter()
    for rate, dur in ((2000.0, duration), (1.0 / DEFAULT_DT, fast_duration)):
        for model in ("lugre", "coulomb"):
            for preset in ("paper", "ideal"):
                for freq in frequencies:
                    for name in policy_names(model):
                        r = attack(
                            name,
                            preset,
                            freq,
                            control_rate=rate,
                            duration=dur,
                            transient=0.25 * dur,
                            friction_model=model,
                        )
                        runs.append(r.as_dict())
    wall = time.perf_counter() - t0
    per_policy: dict[str, dict[str, float]] = {}
    for r in runs:
        agg = per_policy.setdefault(
            r["policy"], {"max_residual_fraction": 0.0, "max_bound_ratio": 0.0, "min_contact_power": math.inf}
        )
        agg["max_residual_fraction"] = max(agg["max_residual_fraction"], r["residual_fraction"])
        agg["max_bound_ratio"] = max(agg["max_bound_ratio"], r["bound_ratio"])
        agg["min_contact_power"] = min(agg["min_contact_power"], r["min_contact_power"])
    worst = max(runs, key=lambda r: r["bound_ratio"])
    return {
        "runs": runs,
        "per_policy": per_policy,
        "max_residual_fraction": max(r["residual_fraction"] for r in runs),
        "max_bound_ratio": worst["bound_ratio"],
        "max_bound_ratio_run": {
            k: worst[k] for k in ("policy", "preset", "friction_model", "frequency", "control_rate")
        },
        "min_contact_power": min(r["min_contact_power"] for r in runs),
        "all_finite": all(r["all_finite"] for r in runs),
        # the silent numerical fallbacks, per substep over the whole grid (target: 0)
        "substeps": sum(r["substeps"] for r in runs),
        "newton_failure_rate": sum(r["newton_failures"] for r in runs) / max(1, sum(r["substeps"] for r in runs)),
        "coulomb_no_friction_rate": sum(r["coulomb_no_friction"] for r in runs)
        / max(1, sum(r["substeps"] for r in runs)),
        "passed": all(
            r["all_finite"] and r["residual_fraction"] <= LEDGER_TARGET and r["bound_ratio"] < 1.0 for r in runs
        ),
        "wall_s": wall,
    }


# ---------------------------------------------------------------------------- 2. long single env
def long_single(steps: int, check_every: int, seed: int = 0) -> dict[str, Any]:
    """One episode of ``steps`` control steps of the paper preset under random actions."""
    env = FrictionDamperEnv(preset="paper")  # no TimeLimit: one continuous episode
    env.reset(seed=seed)
    rng = np.random.default_rng(seed)
    finite = True
    max_drift = 0.0
    done = 0
    t0 = time.perf_counter()
    while done < steps:
        n = min(check_every, steps - done)
        actions = rng.uniform(-1.0, 1.0, (n, 1)).astype(np.float32)
        acc = 0.0
        for a in actions:
            obs, reward, _, _, _ = env.step(a)
            acc += reward + float(obs.sum())  # a NaN/inf anywhere makes the sum non-finite
        done += n
        led = env.ledger
        finite = finite and math.isfinite(acc) and all(math.isfinite(v) for v in led.values())
        max_drift = max(max_drift, abs(led["residual"]) / led["w_exc"])
    wall = time.perf_counter() - t0
    led = env.ledger
    return {
        "steps": done,
        "simulated_time_s": done * env.scenario.control_period,
        "all_finite": finite,
        "max_ledger_drift": max_drift,
        "final_injected_energy_J": led["w_exc"],
        "final_residual_J": led["residual"],
        "steps_per_s": done / wall,
        "wall_s": wall,
        "passed": finite and max_drift <= LEDGER_TARGET,
    }


# ---------------------------------------------------------------------------- 3. long vector env
def long_vector(num_envs: int, steps: int, check_every: int, seed: int = 0) -> dict[str, Any]:
    """``num_envs`` continuous episodes of the Random scenario, ``steps`` steps each."""
    venv = FrictionDamperVectorEnv(num_envs=num_envs, preset="ideal", randomize=True)  # no truncation
    venv.reset(seed=seed)
    rng = np.random.default_rng(seed)
    finite = True
    max_drift = 0.0
    done = 0
    t0 = time.perf_counter()
    next_report = t0 + 60.0
    while done < steps:
        n = min(check_every, steps - done)
        for _ in range(n):
            obs, rewards, _, _, _ = venv.step(rng.uniform(-1.0, 1.0, (num_envs, 1)).astype(np.float32))
            finite = finite and bool(np.isfinite(obs).all()) and bool(np.isfinite(rewards).all())
        done += n
        led = venv.ledger()
        finite = finite and all(bool(np.isfinite(v).all()) for v in led.values())
        max_drift = max(max_drift, float(np.max(np.abs(led["residual"]) / led["w_exc"])))
        now = time.perf_counter()
        if now >= next_report:
            rate = num_envs * done / (now - t0)
            _log(f"vector: {done}/{steps} steps x {num_envs} copies, {rate:,.0f} env-steps/s, drift {max_drift:.2e}")
            next_report = now + 60.0
    wall = time.perf_counter() - t0
    return {
        "num_envs": num_envs,
        "steps_per_env": done,
        "env_steps": num_envs * done,
        "simulated_time_per_env_s": done * venv.scenario.control_period,
        "all_finite": finite,
        "max_ledger_drift": max_drift,
        "env_steps_per_s": num_envs * done / wall,
        "wall_s": wall,
        "passed": finite and max_drift <= LEDGER_TARGET,
    }


def measure_vector_rate(num_envs: int, steps: int = 20) -> float:
    """env-steps/s of the vector env with random actions (after one warm-up step)."""
    venv = FrictionDamperVectorEnv(num_envs=num_envs, preset="ideal", randomize=True)
    venv.reset(seed=0)
    rng = np.random.default_rng(0)
    venv.step(np.zeros((num_envs, 1), np.float32))
    t0 = time.perf_counter()
    for _ in range(steps):
        venv.step(rng.uniform(-1.0, 1.0, (num_envs, 1)).astype(np.float32))
    return num_envs * steps / (time.perf_counter() - t0)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", action="store_true", help="print one JSON object")
    ap.add_argument("--quick", action="store_true", help="small counts everywhere (smoke test)")
    ap.add_argument("--sections", default=",".join(SECTIONS), help=f"comma-separated subset of {','.join(SECTIONS)}")
    ap.add_argument(
        "--single-steps", type=int, default=None, help="control steps of the long single-env run (default 10^6)"
    )
    ap.add_argument("--vector-envs", type=int, default=None, help="copies in the long vector-env run (default 4096)")
    ap.add_argument("--vector-steps", type=int, default=None, help="steps per copy (default 24414: 10^8 env-steps)")
    ap.add_argument("--frequencies", default="40,80,160", help="excitation frequencies (Hz) of the adversarial grid")
    args = ap.parse_args()
    run = start("bench_reliability")
    sections = [s.strip() for s in args.sections.split(",") if s.strip()]
    unknown = set(sections) - set(SECTIONS)
    if unknown:
        ap.error(f"--sections must be among {','.join(SECTIONS)}, got {sorted(unknown)}")
    single_steps = args.single_steps or (20_000 if args.quick else 1_000_000)
    vector_envs = args.vector_envs or (256 if args.quick else 4096)
    vector_steps = args.vector_steps or (200 if args.quick else 24_414)
    for name, value in (
        ("--single-steps", single_steps),
        ("--vector-envs", vector_envs),
        ("--vector-steps", vector_steps),
    ):
        if value < 1:
            ap.error(f"{name} must be >= 1, got {value}")
    frequencies = [float(f) for f in args.frequencies.split(",")] if not args.quick else [80.0]

    res: dict[str, Any] = {"sections": sections}
    if "adversarial" in sections:
        _log("adversarial grid ...")
        res["adversarial"] = adversarial_grid(frequencies, 0.2 if args.quick else 1.0, 0.02 if args.quick else 0.2)
    if "single" in sections:
        _log(f"long single-env run: {single_steps} steps ...")
        res["single"] = long_single(single_steps, check_every=min(10_000, single_steps))
    if "vector" in sections:
        rate = measure_vector_rate(vector_envs)
        _log(
            f"vector env x{vector_envs}: {rate:,.0f} env-steps/s; {vector_steps} steps each will take about "
            f"{vector_envs * vector_steps / rate / 60.0:.1f} min"
        )
        res["vector_rate_estimate"] = rate
        res["vector"] = long_vector(vector_envs, vector_steps, check_every=min(100, vector_steps))
    res["passed"] = all(res[s]["passed"] for s in sections)
    res["quick"] = args.quick
    out = write(run, res)

    if args.json:
        print(json.dumps(res))
        return
    if "adversarial" in res:
        a = res["adversarial"]
        print(f"adversarial grid: {len(a['runs'])} runs in {a['wall_s']:.0f} s, all finite: {a['all_finite']}")
        print(f"  {'policy':14s} {'max residual/W_exc':>19s} {'max reward/bound':>17s} {'min p_dis (W)':>14s}")
        for name, agg in a["per_policy"].items():
            print(
                f"  {name:14s} {agg['max_residual_fraction']:19.2e} {agg['max_bound_ratio']:17.4f} {agg['min_contact_power']:14.3e}"
            )
        print(f"  largest reward/bound {a['max_bound_ratio']:.4f} ({a['max_bound_ratio_run']}) (must stay < 1)")
        print(
            f"  fallbacks over {a['substeps']} substeps: Newton at its cap {a['newton_failure_rate']:.2e}, "
            f"Coulomb without friction {a['coulomb_no_friction_rate']:.2e} (target 0)"
        )
    if "single" in res:
        s = res["single"]
        print(
            f"single env: {s['steps']:,} steps ({s['simulated_time_s']:.0f} s simulated) in {s['wall_s']:.0f} s "
            f"({s['steps_per_s']:,.0f} steps/s), finite: {s['all_finite']}, max drift {s['max_ledger_drift']:.2e}"
        )
    if "vector" in res:
        v = res["vector"]
        print(
            f"vector env: {v['num_envs']} x {v['steps_per_env']:,} = {v['env_steps']:,} env-steps in {v['wall_s']:.0f} s "
            f"({v['env_steps_per_s']:,.0f} env-steps/s), finite: {v['all_finite']}, max drift {v['max_ledger_drift']:.2e}"
        )
    print(f"passed: {res['passed']}; wrote {out}")


if __name__ == "__main__":
    main()
