"""The training targets of issue 5, measured over several seeds (mean and spread).

Targets (PPO with the packaged hyperparameters, ``train/hyperparams/ppo.yml``):

* ``ideal``: ideal actuator at 80 Hz: PPO >= 2.0x the best constant and >= 1.05x the best
  classical law (best of switching, modulated, Lyapunov, clipped-optimal); wall-clock time to
  reach 2.0x <= 120 s; and (``openloop``) PPO >= 0.9x the optimized open-loop schedule;
* ``paper``: paper preset (piezo stacks) at 80 Hz: PPO >= 1.1x the best constant;
* ``random``: one policy trained on ``FrictionDamperRandom-v0`` >= 1.3x the best constant,
  averaged over 30-120 Hz (ideal actuator, nominal amplitude and friction);
* ``fps``: PPO training frames per second on the native batched vector env against SB3's
  ``DummyVecEnv`` of single envs (same PPO settings, same frames, alternated so both see the
  same machine load; target >= 2x at the packaged n_envs), and, for the record, at four times
  as many copies and for env stepping alone.

Every evaluation goes through :func:`frictiongym.eval.evaluate.evaluate` (0.5 s episodes from
rest, the first 0.1 s not measured, 3 seeds x 2 episodes). The time to 2.0x is read from the
held-out evaluations logged during training (every ``--eval-freq`` frames; held-out score over
the second half of 0.25 s episodes divided by the evaluation's best-constant power), training
time only (the held-out evaluations themselves are subtracted).

Usage::

    python benchmarks/bench_training.py                      # all targets, 5 seeds (about 30 min on 2 cores)
    python benchmarks/bench_training.py --targets ideal fps --seeds 3 --json
    python benchmarks/bench_training.py --quick              # smoke run, a minute or two

The machine's load average is recorded with every timing: training competes for the cores. The
results are written to ``benchmarks/results/bench_training.json``.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np
from _results import start, write

IDEAL = "frictiongym/FrictionDamperIdeal-v0"
PAPER = "frictiongym/FrictionDamper-v0"
RANDOM = "frictiongym/FrictionDamperRandom-v0"
TARGETS = ("ideal", "paper", "random", "fps")
#: Target thresholds (issue 5).
THRESHOLDS = {
    "ideal_ratio_best_constant": 2.0,
    "ideal_ratio_best_classical": 1.05,
    "ideal_time_to_2x_s": 120.0,
    "ideal_ratio_open_loop": 0.9,
    "paper_ratio_best_constant": 1.1,
    "random_mean_ratio_best_constant": 1.3,
    "fps_ratio_native_over_dummy": 2.0,
}
#: Frequencies (Hz) over which the Random policy is averaged.
RANDOM_FREQUENCIES = (30.0, 45.0, 60.0, 80.0, 100.0, 120.0)
QUICK_RANDOM_FREQUENCIES = (40.0, 80.0, 120.0)
CLASSICAL = ("switching", "modulated", "lyapunov", "clipped-optimal")


def log(msg: str) -> None:
    print(
        f"[bench_training {time.strftime('%H:%M:%S')} load {os.getloadavg()[0]:.1f}] {msg}", file=sys.stderr, flush=True
    )


def spread(values: list[float]) -> dict[str, Any]:
    """Mean, sample std, min, max of ``values`` (NaN-free)."""
    v = [x for x in values if x is not None and math.isfinite(x)]
    if not v:
        return {"n": 0, "mean": None, "std": None, "min": None, "max": None, "values": values}
    return {
        "n": len(v),
        "mean": float(np.mean(v)),
        "std": float(np.std(v, ddof=1)) if len(v) > 1 else None,
        "min": float(np.min(v)),
        "max": float(np.max(v)),
        "values": values,
    }


def train_run(
    env_id: str, seed: int, out: Path, args: argparse.Namespace, name: str
) -> tuple[Any, tuple[float, float]]:
    """The TrainResult of one run and the load average before and after it."""
    from frictiongym.envs.scenario import Scenario
    from frictiongym.train.config import resolve_config
    from frictiongym.train.trainer import train

    config = resolve_config(
        "ppo",
        Scenario.from_env_id(env_id),
        seed=seed,
        timesteps=args.timesteps,
        eval_freq=args.eval_freq,
        checkpoint_freq=0,
        hyperparams_file=args.hyperparams,
    )
    t0 = time.monotonic()
    load0 = os.getloadavg()[0]
    result = train(config, out=out, name=name, quiet=True)
    log(
        f"trained {name}: {result.model.num_timesteps} frames in {time.monotonic() - t0:.0f} s ({result.frames_per_second:.0f} frames/s)"
    )
    return result, (load0, os.getloadavg()[0])


def eval_settings(quick: bool) -> Any:
    from frictiongym.eval.defaults import QUICK_SETTINGS
    from frictiongym.eval.evaluate import EvalSettings

    return EvalSettings(**QUICK_SETTINGS, quick=True) if quick else EvalSettings()


def time_to_ratio(evaluations: list[dict[str, float]], reference_w: float, ratio: float) -> float | None:
    """Training seconds (held-out evaluation time excluded) until the held-out score >= ratio * reference
    (``p_dis_mean_w`` for evaluation logs written before the score existed)."""
    from frictiongym.train.callbacks import selection_score

    for row in evaluations:
        if selection_score(row) >= ratio * reference_w:
            return row["wall_s"] - row.get("eval_s", 0.0)
    return None


def bench_preset(env_id: str, key: str, args: argparse.Namespace, out: Path, cache: Any) -> dict[str, Any]:
    """Train one PPO per seed on ``env_id`` and evaluate it with every baseline."""
    from frictiongym.eval.defaults import DEFAULT_AGENTS
    from frictiongym.eval.evaluate import evaluate
    from frictiongym.train.trainer import thread_counts

    settings = eval_settings(args.quick)
    rows = []
    for seed in args.seeds:
        tr, load = train_run(env_id, seed, out, args, f"{key}_s{seed}")
        agents = [*DEFAULT_AGENTS, f"ppo:{tr.run.path}"] if key == "ideal" else ["best-constant", f"ppo:{tr.run.path}"]
        with thread_counts(tr.config):  # the run's numba threads (see TrainConfig.numba_threads)
            ev = evaluate(agents, [tr.config.scenario], settings, cache=cache).scenarios[0]
        by = {a.agent.split(":")[0]: a for a in ev.agents}
        ppo = by["ppo"]
        best_const = float(ev.best_constant["power"])
        row: dict[str, Any] = {
            "seed": seed,
            "frames": int(tr.model.num_timesteps),
            "train_wall_s": tr.wall_s,
            "frames_per_s": tr.frames_per_second,
            "load_average": load,
            "ppo_p_dis_w": ppo.power.mean,
            "best_constant_p_dis_w": best_const,
            "ratio_best_constant": ppo.ratio_best_constant.mean,
            "time_to_2x_s": time_to_ratio(tr.evaluations, best_const, 2.0),
        }
        if key == "ideal":
            classical = max((by[n] for n in CLASSICAL if n in by), key=lambda a: a.power.mean)
            row.update(
                best_classical=classical.agent,
                best_classical_p_dis_w=classical.power.mean,
                ratio_best_classical=ppo.power.mean / classical.power.mean,
                open_loop_p_dis_w=by["open-loop"].power.mean,
                ratio_open_loop=ppo.power.mean / by["open-loop"].power.mean,
            )
        log(f"{key} seed {seed}: " + ", ".join(f"{k}={v:.3f}" for k, v in row.items() if isinstance(v, float)))
        rows.append(row)
    summary = {
        k: spread([r[k] for r in rows]) for k in rows[0] if k.startswith(("ratio", "time_to", "frames_per", "ppo_p"))
    }
    return {"runs": rows, "summary": summary}


def bench_random(args: argparse.Namespace, out: Path, cache: Any) -> dict[str, Any]:
    """One policy per seed on the Random id, evaluated at fixed frequencies of the ideal preset."""
    from frictiongym.eval.evaluate import evaluate, make_scenarios
    from frictiongym.train.trainer import thread_counts

    freqs = QUICK_RANDOM_FREQUENCIES if args.quick else RANDOM_FREQUENCIES
    settings = eval_settings(args.quick)
    rows = []
    for seed in args.seeds:
        tr, load = train_run(RANDOM, seed, out, args, f"random_s{seed}")
        with thread_counts(tr.config):
            ev = evaluate(
                ["best-constant", "switching", f"ppo:{tr.run.path}"],
                make_scenarios([IDEAL], frequencies=freqs),
                settings,
                cache=cache,
            )
        per_f = {}
        for sc in ev.scenarios:
            by = {a.agent.split(":")[0]: a for a in sc.agents}
            per_f[f"{sc.params.frequency:g}"] = {
                "ppo_ratio_best_constant": by["ppo"].ratio_best_constant.mean,
                "switching_ratio_best_constant": by["switching"].ratio_best_constant.mean,
            }
        mean_ratio = float(np.mean([v["ppo_ratio_best_constant"] for v in per_f.values()]))
        log(
            f"random seed {seed}: mean ratio {mean_ratio:.3f} "
            + " ".join(f"{f}Hz:{v['ppo_ratio_best_constant']:.2f}" for f, v in per_f.items())
        )
        rows.append(
            {
                "seed": seed,
                "frames": int(tr.model.num_timesteps),
                "train_wall_s": tr.wall_s,
                "load_average": load,
                "mean_ratio_best_constant": mean_ratio,
                "per_frequency": per_f,
            }
        )
    return {
        "frequencies_hz": list(freqs),
        "runs": rows,
        "summary": {"mean_ratio_best_constant": spread([r["mean_ratio_best_constant"] for r in rows])},
    }


def _ppo_frames_per_second(env: Any, config: Any, frames: int) -> float:
    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import VecMonitor, VecNormalize

    venv = VecNormalize(VecMonitor(env), **(config.normalize or {}))
    model = PPO(config.policy, venv, seed=0, device="cpu", verbose=0, **config.algo_kwargs())
    t0 = time.perf_counter()
    model.learn(frames)
    dt = time.perf_counter() - t0
    venv.close()
    return model.num_timesteps / dt


def _env_frames_per_second(env: Any, frames: int) -> float:
    """Env stepping alone (zero actions, no learning), frames per second."""
    env.reset()
    actions = np.zeros((env.num_envs, 1), np.float32)
    steps = max(1, frames // env.num_envs)
    t0 = time.perf_counter()
    for _ in range(steps):
        env.step(actions)
    dt = time.perf_counter() - t0
    env.close()
    return steps * env.num_envs / dt


def bench_fps(args: argparse.Namespace) -> dict[str, Any]:
    """PPO training throughput, and env stepping alone: native batched env against
    DummyVecEnv of single envs, at the packaged n_envs and at 4x as many copies."""
    import gymnasium as gym
    from stable_baselines3.common.vec_env import DummyVecEnv

    from frictiongym.envs.sb3_vec_env import FrictionDamperSB3VecEnv
    from frictiongym.envs.scenario import Scenario
    from frictiongym.train.config import resolve_config
    from frictiongym.train.trainer import thread_counts

    base = resolve_config("ppo", Scenario.from_env_id(IDEAL), seed=0, hyperparams_file=args.hyperparams)
    frames = 16_384 if args.quick else 131_072
    reps = 1 if args.quick else 3
    out: dict[str, Any] = {
        "frames_per_measurement": frames,
        "torch_threads": base.torch_threads,
        "numba_threads": base.numba_threads,
    }
    for n_envs in (base.n_envs, 4 * base.n_envs):
        config = resolve_config(
            "ppo", Scenario.from_env_id(IDEAL), seed=0, n_envs=n_envs, hyperparams_file=args.hyperparams
        )
        config.hyperparams["n_steps"] = max(1, int(config.hyperparams.get("n_steps", 256)) * base.n_envs // n_envs)
        native, dummy, env_native, env_dummy, loads = [], [], [], [], []

        def dummy_env(n: int = n_envs) -> Any:
            return DummyVecEnv([lambda: gym.make(IDEAL)] * n)

        with thread_counts(config):
            for _ in range(reps):
                loads.append(os.getloadavg()[0])
                native.append(_ppo_frames_per_second(FrictionDamperSB3VecEnv(n_envs, env_id=IDEAL), config, frames))
                dummy.append(_ppo_frames_per_second(dummy_env(), config, frames))
                env_native.append(_env_frames_per_second(FrictionDamperSB3VecEnv(n_envs, env_id=IDEAL), frames))
                env_dummy.append(_env_frames_per_second(dummy_env(), frames))
                log(
                    f"fps n_envs={n_envs}: PPO native {native[-1]:.0f}, DummyVecEnv {dummy[-1]:.0f} frames/s; "
                    f"env alone native {env_native[-1]:.0f}, DummyVecEnv {env_dummy[-1]:.0f} frames/s"
                )
        out[f"n_envs_{n_envs}"] = {
            "n_envs": n_envs,
            "n_steps": config.hyperparams["n_steps"],
            "load_average": loads,
            "ppo_native_frames_per_s": spread(native),
            "ppo_dummy_frames_per_s": spread(dummy),
            "ppo_ratio": spread([a / b for a, b in zip(native, dummy, strict=True)]),
            "env_native_frames_per_s": spread(env_native),
            "env_dummy_frames_per_s": spread(env_dummy),
            "env_ratio": spread([a / b for a, b in zip(env_native, env_dummy, strict=True)]),
        }
    out["summary"] = {"ratio_native_over_dummy": out[f"n_envs_{base.n_envs}"]["ppo_ratio"]}
    return out


def verdicts(results: dict[str, Any]) -> dict[str, Any]:
    """Each target's measured mean against its threshold."""
    checks: dict[str, Any] = {}

    def check(name: str, value: float | None, higher_is_better: bool = True, missing_fails: bool = False) -> None:
        thr = THRESHOLDS[name]
        if value is None:
            met = False if missing_fails else None
        else:
            met = value >= thr if higher_is_better else value <= thr
        checks[name] = {"mean": value, "threshold": thr, "met": met}

    if "ideal" in results:
        s = results["ideal"]["summary"]
        check("ideal_ratio_best_constant", s["ratio_best_constant"]["mean"])
        check("ideal_ratio_best_classical", s["ratio_best_classical"]["mean"])
        check("ideal_ratio_open_loop", s["ratio_open_loop"]["mean"])
        times = s["time_to_2x_s"]
        # a seed that never reached 2.0x fails the time target
        never = times["n"] < len(times["values"])
        check("ideal_time_to_2x_s", None if never else times["mean"], higher_is_better=False, missing_fails=True)
    if "paper" in results:
        check("paper_ratio_best_constant", results["paper"]["summary"]["ratio_best_constant"]["mean"])
    if "random" in results:
        check("random_mean_ratio_best_constant", results["random"]["summary"]["mean_ratio_best_constant"]["mean"])
    if "fps" in results:
        check("fps_ratio_native_over_dummy", results["fps"]["summary"]["ratio_native_over_dummy"]["mean"])
    return checks


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--targets", nargs="+", choices=TARGETS, default=list(TARGETS))
    p.add_argument("--seeds", nargs="+", type=int, default=None, help="training seeds (default: 0 1 2 3 4; --quick: 0)")
    p.add_argument("--timesteps", type=int, default=None, help="training frames per run (default: the packaged file's)")
    p.add_argument("--eval-freq", type=int, default=32_768, help="frames between held-out evaluations (time to 2.0x)")
    p.add_argument("--hyperparams", default=None, help="PPO hyperparameter file (default: packaged)")
    p.add_argument("--out", default=None, help="folder for the run folders (default: a temporary folder)")
    p.add_argument("--quick", action="store_true", help="smoke run: one seed, 16k frames, quick evaluation")
    p.add_argument("--json", action="store_true", help="print the results as one JSON object on stdout")
    args = p.parse_args(argv)
    run = start("bench_training", None if argv is None else [sys.argv[0], *argv])
    args.seeds = args.seeds or ([0] if args.quick else [0, 1, 2, 3, 4])
    if args.quick and args.timesteps is None:
        args.timesteps = 16_384
        args.eval_freq = min(args.eval_freq, 8192)
    from frictiongym.agents.cache import TuningCache

    out = Path(args.out) if args.out else Path(tempfile.mkdtemp(prefix="bench_training_"))
    cache = TuningCache(out / "cache")
    t0 = time.monotonic()
    results: dict[str, Any] = {"seeds": args.seeds, "quick": args.quick, "cpu_count": os.cpu_count(), "out": str(out)}
    for target in args.targets:
        log(f"target {target}")
        if target == "ideal":
            results["ideal"] = bench_preset(IDEAL, "ideal", args, out, cache)
        elif target == "paper":
            results["paper"] = bench_preset(PAPER, "paper", args, out, cache)
        elif target == "random":
            results["random"] = bench_random(args, out, cache)
        else:
            results["fps"] = bench_fps(args)
    results["targets"] = verdicts(results)
    results["wall_s"] = time.monotonic() - t0
    written = write(run, results)
    if args.json:
        print(json.dumps(results, indent=1, default=str))
    else:
        for name, c in results["targets"].items():
            mark = "n/a" if c["met"] is None else ("met" if c["met"] else "NOT met")
            value = "never reached" if c["mean"] is None else f"{c['mean']:.3f}"
            print(
                f"{name:<36} {value:>14}  (target {'<=' if name.endswith('_s') else '>='} {c['threshold']:g})  {mark}"
            )
        print(f"wall time {results['wall_s']:.0f} s, run folders in {out}; wrote {written}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
