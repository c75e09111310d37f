"""Cost of each excitation family in the native vector env, side by side in one run (issue 14).

For every family of :mod:`frictiongym.envs.excitation` (the packaged ``broadband`` suite's
scenarios, ideal preset, LuGre, 2 kHz control, 0.25 s episodes) next to the single tone:
env-steps/s of ``FrictionDamperVectorEnv`` with ``--num-envs`` copies (default 256) under
constant actions over ``--steps`` vector steps, autoresets included (so each family's
per-episode realization is paid as often as in training), and the ratio to the tone.
The tone is timed first and again last (``tone_repeat``) to show the drift of the shared machine.
The families excite different physics (near resonance the mass slips more, and LuGre's Newton
iteration works harder), so their rates mix the cost of the excitation with that of the motion
it causes. The controlled figure is ``same_physics``: the tone (80 Hz, 80 N, kernel) against the
same tone given as samples (``tones``, 80 Hz, 80 N: the same motion up to the sinc^2
attenuation of 0.5 %), timed alternately ``2 * repeats`` times, best of each kept.
Beside each family, the machinery's own cost (independent of the physics it excites):
``realize_us_per_episode`` (drawing one realization) and, once, ``step_forces_us`` (copying
the step's two samples into the parameter rows of all copies), with the overhead per env-step
they imply, ``overhead_ns_per_env_step = realize / episode_steps + step_forces / num_envs``.
Each figure is the best of ``--repeats`` runs. The JSON goes to
``benchmarks/results/bench_excitation.json``.
Usage: ``python benchmarks/bench_excitation.py [--json] [--quick] [--num-envs 256]``.
"""

from __future__ import annotations

import argparse
import json
import os
import time

import numpy as np
from _results import start, write

import frictiongym
from frictiongym.envs.excitation import realize, step_forces
from frictiongym.envs.make import make_vec
from frictiongym.envs.scenario import Scenario
from frictiongym.eval.suites import load_suite


def vector_rate(sc: Scenario, num_envs: int, steps: int, repeats: int) -> float:
    venv = make_vec(sc, num_envs)
    actions = np.zeros((num_envs, 1), np.float32)

    def run() -> float:
        venv.reset(seed=0)
        t = time.perf_counter()
        for _ in range(steps):
            venv.step(actions)
        return time.perf_counter() - t

    run()  # compile, warm the caches
    return num_envs * steps / min(run() for _ in range(repeats))


def realize_us(sc: Scenario, repeats: int = 50) -> float:
    """Microseconds to draw one episode's realization (best of ``repeats``; 0 for the tone)."""
    if sc.is_tone:
        return 0.0
    rng = np.random.default_rng(0)
    realize(sc.excitation, rng, sc.control_rate, sc.episode_steps)  # compile
    best = float("inf")
    for _ in range(repeats):
        t = time.perf_counter()
        realize(sc.excitation, rng, sc.control_rate, sc.episode_steps)
        best = min(best, time.perf_counter() - t)
    return 1e6 * best


def step_forces_us(num_envs: int, episode_steps: int, repeats: int = 2000) -> float:
    p = np.zeros((num_envs, 32))
    rec = np.zeros((num_envs, episode_steps + 1))
    k = np.zeros(num_envs, np.int64)
    best = float("inf")
    for _ in range(repeats):
        t = time.perf_counter()
        step_forces(p, rec, k)
        best = min(best, time.perf_counter() - t)
    return 1e6 * best


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", action="store_true", help="print one JSON object")
    ap.add_argument("--quick", action="store_true", help="fewer steps and repeats (smoke test)")
    ap.add_argument("--num-envs", type=int, default=256)
    ap.add_argument("--steps", type=int, default=None, help="vector steps per timed run (default 1000; 200 quick)")
    ap.add_argument("--repeats", type=int, default=None, help="timed runs per family, best kept (default 3; 1 quick)")
    args = ap.parse_args()
    steps = args.steps or (200 if args.quick else 1000)
    repeats = args.repeats or (1 if args.quick else 3)
    tone = Scenario.from_env_id("frictiongym/FrictionDamperIdeal-v0", name="tone")
    # every family at the tone's episode length (a sweep spans whatever the episode is)
    suite = load_suite("broadband").scenarios
    scenarios = [tone] + [s.replace(episode_duration=tone.episode_duration) for s in suite]
    run = start("bench_excitation")
    load0 = os.getloadavg()[0]
    copy_us = step_forces_us(args.num_envs, tone.episode_steps)
    rows = []
    for sc in scenarios:
        rate = vector_rate(sc, args.num_envs, steps, repeats)
        r_us = realize_us(sc)
        overhead = 0.0 if sc.is_tone else 1e3 * (r_us / sc.episode_steps + copy_us / args.num_envs)
        rows.append(
            {
                "family": sc.label,
                "kind": sc.excitation.kind,
                "env_steps_per_s": rate,
                "realize_us_per_episode": r_us,
                "overhead_ns_per_env_step": overhead,
            }
        )
    tone_again = vector_rate(tone, args.num_envs, steps, repeats)
    as_samples = tone.replace(excitation={"kind": "tones", "frequencies": [80.0], "amplitudes": [80.0]})
    pair = {"tone": 0.0, "tone_as_samples": 0.0}
    for _ in range(2 * repeats):
        pair["tone"] = max(pair["tone"], vector_rate(tone, args.num_envs, steps, 1))
        pair["tone_as_samples"] = max(pair["tone_as_samples"], vector_rate(as_samples, args.num_envs, steps, 1))
    pair["ratio"] = pair["tone_as_samples"] / pair["tone"]
    for r in rows:
        r["ratio_to_tone"] = r["env_steps_per_s"] / rows[0]["env_steps_per_s"]
    res = {
        "frictiongym_version": frictiongym.__version__,
        "num_envs": args.num_envs,
        "steps": steps,
        "repeats": repeats,
        "episode_steps": tone.episode_steps,
        "families": rows,
        "tone_repeat_env_steps_per_s": tone_again,
        "step_forces_us": copy_us,
        "same_physics": pair,
        "cpu_count": os.cpu_count(),
        "load_average_at_start": load0,
        "load_average_at_end": os.getloadavg()[0],
        "quick": args.quick,
    }
    path = write(run, res)
    if args.json:
        print(json.dumps(res))
        return
    print(f"vector env x{args.num_envs}, {steps} steps ({tone.episode_steps}-step episodes), best of {repeats}")
    for r in rows:
        print(
            f"  {r['family']:<28s} {r['env_steps_per_s']:12,.0f} env-steps/s   {r['ratio_to_tone']:5.2f}x tone   "
            f"realize {r['realize_us_per_episode']:7.1f} us/episode   overhead {r['overhead_ns_per_env_step']:6.1f} ns/env-step"
        )
    print(f"  step_forces on {args.num_envs} copies: {copy_us:.1f} us per vector step")
    print(
        f"  same physics: tone {pair['tone']:,.0f}, the same tone as samples {pair['tone_as_samples']:,.0f} "
        f"env-steps/s, ratio {pair['ratio']:.3f}"
    )
    print(f"  {'tone (again, last)':<28s} {tone_again:12,.0f} env-steps/s")
    print(f"  load average {load0:.1f} at start, {res['load_average_at_end']:.1f} at end; wrote {path}")


if __name__ == "__main__":
    main()
