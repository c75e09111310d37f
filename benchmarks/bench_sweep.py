"""Scale-out of ``frictiongym sweep``: the same small sweep on 1 and 2 local Ray workers, and
the per-trial overhead of Ray against the same trainings in a plain loop.

    python benchmarks/bench_sweep.py                    # 4 trials x 8192 frames (default)
    python benchmarks/bench_sweep.py --trials 20 --only-ray 2   # wall time of a 20-trial study on 2 cores

Every trial is a tiny PPO run (4 copies x 64 steps per rollout, one held-out evaluation at
the end); the plain loop calls the same :func:`frictiongym.train.sweep.trial_train_config` and
:func:`frictiongym.train.trainer.train` one after the other in this process. Numba's kernels
are compiled (and cached on disk) by a warm-up run first, so no timing includes compilation.

Ray's start (``ray.init``, paid once per sweep in-process, once per cluster otherwise) is
timed apart from the sweep. Targets: speed-up 1 -> 2 workers >= 1.8x on 2 idle cores; Ray's overhead <= 10 % of the plain
loop. Both need idle cores: the load average before and after is recorded with the figures
(``benchmarks/results/bench_sweep.json``); with a load average well above the core count the
figures measure the other jobs as much as this one.
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

from _results import result_path, start, write

IDEAL = "frictiongym/FrictionDamperIdeal-v0"
TINY = {
    "n_envs": 4,
    "policy": "MlpPolicy",
    "normalize": "dict(norm_obs=True, norm_reward=True)",
    "n_steps": 64,
    "batch_size": 128,
    "n_epochs": 2,
    "gamma": 0.95,
    "learning_rate": 1.0e-3,
    "policy_kwargs": "dict(net_arch=[16])",
}
RESULTS = result_path("bench_sweep")


def study_dict(trials: int, frames: int) -> dict[str, Any]:
    return {
        "name": f"bench-{trials}x{frames}",
        "scenarios": [IDEAL],
        "seeds": list(range(trials)),
        "timesteps": frames,
        "eval_freq": frames,
        "eval_episodes": 2,
        "hyperparams": {IDEAL: TINY},
    }


def plain_loop(study: Any, root: Path) -> float:
    """The study's trainings one after the other in this process (s)."""
    from frictiongym.train import sweep, trainer

    space = {
        "algo": study.algos[0],
        "zoo": study.zoo[study.algos[0]],
        "timesteps": study.timesteps,
        "eval_freq": study.eval_freq,
        "eval_episodes": study.eval_episodes,
        "overrides": {},
        "scenario": study.scenarios[0].to_dict(),
    }
    t0 = time.perf_counter()
    for seed in study.seeds:
        folder = root / f"plain_{seed}"
        config = sweep.trial_train_config({**space, "seed": seed}, folder)
        trainer.train(config, out=folder, name=sweep.RUN_NAME, quiet=True)
    return time.perf_counter() - t0


def on_ray(study: Any, root: Path, workers: int) -> tuple[float, float]:
    """The study on an in-process Ray of ``workers`` CPUs: (s to start Ray, s of the sweep)."""
    import ray
    from frictiongym.train import sweep

    t0 = time.perf_counter()
    sweep.init_ray(workers=workers)
    t1 = time.perf_counter()
    result = sweep.run_study(study, storage=root / f"ray{workers}", workers=workers, verbose=0)
    wall = time.perf_counter() - t1
    ray.shutdown()
    bad = [t for t in result.trials if t["status"] != "finished"]
    if bad:
        raise RuntimeError(f"{len(bad)} trials did not finish: {bad}")
    return t1 - t0, wall


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--trials", type=int, default=4)
    p.add_argument("--frames", type=int, default=8192)
    p.add_argument(
        "--only-ray", type=int, default=None, metavar="WORKERS", help="time only the Ray sweep on this many workers"
    )
    p.add_argument("--out", type=Path, default=RESULTS)
    args = p.parse_args(argv)

    from frictiongym.train.sweep import _limit_threads, study_from_dict

    _limit_threads()
    study = study_from_dict(study_dict(args.trials, args.frames))
    run = start("bench_sweep", None if argv is None else [sys.argv[0], *argv])
    load_before = tuple(run.load_average_before)
    figures: dict[str, Any] = {"trials": args.trials, "frames_per_trial": args.frames}
    with tempfile.TemporaryDirectory(prefix="bench_sweep_") as tmp:
        root = Path(tmp)
        warm = study_from_dict(study_dict(1, 512))
        plain_loop(warm, root / "warmup")  # compiles (and caches) the numba kernels
        if args.only_ray is not None:
            init, wall = on_ray(study, root, args.only_ray)
            figures[f"ray_init_{args.only_ray}_workers_s"] = init
            figures[f"ray_{args.only_ray}_workers_s"] = wall
            figures[f"ray_{args.only_ray}_workers_with_init_s"] = init + wall
        else:
            figures["plain_loop_s"] = plain_loop(study, root / "plain")
            figures["ray_init_1_worker_s"], figures["ray_1_worker_s"] = on_ray(study, root, 1)
            figures["ray_init_2_workers_s"], figures["ray_2_workers_s"] = on_ray(study, root, 2)
            # the sweep's wall time after ray.init (a cluster starts Ray once for many sweeps)
            figures["speedup_1_to_2"] = figures["ray_1_worker_s"] / figures["ray_2_workers_s"]
            figures["ray_overhead_fraction"] = figures["ray_1_worker_s"] / figures["plain_loop_s"] - 1.0
            figures["ray_overhead_per_trial_s"] = (figures["ray_1_worker_s"] - figures["plain_loop_s"]) / args.trials
            with_init = figures["ray_init_1_worker_s"] + figures["ray_1_worker_s"]
            figures["ray_overhead_fraction_with_init"] = with_init / figures["plain_loop_s"] - 1.0
    load_after = os.getloadavg()
    cores = os.cpu_count() or 1
    loaded = max(load_before[0], load_after[0]) > 0.5 * cores
    for key, value in figures.items():
        print(f"{key:28s} {value:.3f}" if isinstance(value, float) else f"{key:28s} {value}")
    print(f"load average before {load_before}, after {load_after} on {cores} cores")
    if loaded:
        print("the machine was loaded: these figures measure the other jobs as much as the sweep")
    # ray and torch are imported by now: the record names their versions
    key = "ray_only" if args.only_ray is not None else "scale_out"
    write(run, {"loaded": loaded, "figures": figures}, section=key, path=args.out)
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
