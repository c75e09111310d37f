"""Scale-out of ``frictiongym sweep``: the same small sweeps on 1 and 2 local Ray workers, and
Ray's overhead against the same trainings in a plain loop.

    python benchmarks/bench_sweep.py                    # 2 and 8 trials x 8192 frames (default)
    python benchmarks/bench_sweep.py --trials 20 --only-ray 2   # wall time of a 20-trial study on 2 cores

Every trial is a tiny PPO run (4 copies x 64 steps per rollout, one held-out evaluation at
the end). The *plain loop* is what a user's own script would do: a fresh Python process that
calls :func:`frictiongym.train.sweep.trial_train_config` and
:func:`frictiongym.train.trainer.train` for each trial in turn (its wall time includes the
interpreter start, the imports of torch and SB3 and loading numba's cached kernels). The Ray
sweeps run on an in-process Ray started beforehand; ``ray.init`` is timed apart (paid once
per sweep in-process, once per cluster otherwise). Numba's kernels are compiled (and cached on
disk) by a warm-up run first, so no timing includes compilation.

Each setting runs with two study sizes, ``--small`` and ``--trials`` trials. A sweep's wall
time is a fixed part (Ray starting its worker processes, each importing torch, SB3 and the
kernels once: ``reuse_actors``) plus a part per trial; the difference of the two sizes gives
the **per-trial** cost, ``(wall(trials) - wall(small)) / (trials - small)``, and the rest the
fixed part. Targets (issue 15): speed-up 1 -> 2 workers of the per-trial cost >= 1.8x on 2
idle cores; Ray's per-trial overhead against the plain loop <= 10 %. The whole-sweep ratios at
``--trials`` (fixed part included) are recorded too. Both need idle cores: the load average
before and after is recorded with the figures (``benchmarks/results/bench_sweep.json``); with
a load average well above the core count the figures measure the other jobs as much as this
one.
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

from frictiongym.train.sweep import THREAD_ENV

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


def plain_process(trials: int, frames: int, root: Path) -> float:
    """The same trainings in a fresh Python process, one after the other (s, wall time of the
    process: interpreter start, imports and kernel loading included)."""
    import subprocess

    code = (
        "import sys; sys.path.insert(0, sys.argv[1]); import bench_sweep as b; "
        "from frictiongym.train.sweep import _limit_threads, study_from_dict; _limit_threads(); "
        "b.plain_loop(study_from_dict(b.study_dict(int(sys.argv[2]), int(sys.argv[3]))), b.Path(sys.argv[4]))"
    )
    here = str(Path(__file__).resolve().parent)
    env = {**os.environ, **THREAD_ENV}
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-c", code, here, str(trials), str(frames), str(root)], check=True, env=env)
    return time.perf_counter() - t0


def on_ray(studies: list[Any], root: Path, workers: int) -> tuple[float, list[float]]:
    """The studies, one after the other, on an in-process Ray of ``workers`` CPUs: (s to start
    Ray, s of each sweep)."""
    import ray

    from frictiongym.train import sweep

    t0 = time.perf_counter()
    sweep.init_ray(workers=workers)
    init = time.perf_counter() - t0
    walls = []
    for study in studies:
        t1 = time.perf_counter()
        result = sweep.run_study(study, storage=root / f"ray{workers}", workers=workers, verbose=0)
        walls.append(time.perf_counter() - t1)
        bad = [t for t in result.trials if t["status"] != "finished"]
        if bad:
            raise RuntimeError(f"{len(bad)} trials did not finish: {bad}")
    ray.shutdown()
    return init, walls


def per_trial(walls: tuple[float, float], sizes: tuple[int, int]) -> tuple[float, float]:
    """(fixed s, s per trial) of a wall time linear in the number of trials, from two sizes."""
    slope = (walls[1] - walls[0]) / (sizes[1] - sizes[0])
    return walls[0] - slope * sizes[0], slope


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--trials", type=int, default=8, help="trials of the larger study (default 8)")
    p.add_argument("--small", type=int, default=2, help="trials of the smaller study (default 2)")
    p.add_argument("--frames", type=int, default=8192, help="training frames per trial (default 8192)")
    p.add_argument(
        "--only-ray", type=int, default=None, metavar="WORKERS", help="time only the Ray sweep on this many workers"
    )
    p.add_argument("--out", type=Path, default=RESULTS)
    args = p.parse_args(argv)

    from frictiongym.train.sweep import _limit_threads, study_from_dict

    if not 1 <= args.small < args.trials:
        p.error(f"--small must lie in [1, --trials), got {args.small} with --trials {args.trials}")
    _limit_threads()
    run = start("bench_sweep", None if argv is None else [sys.argv[0], *argv])
    load_before = tuple(run.load_average_before)
    sizes = (args.small, args.trials)
    figures: dict[str, Any] = {"trials": args.trials, "frames_per_trial": args.frames}
    with tempfile.TemporaryDirectory(prefix="bench_sweep_") as tmp:
        root = Path(tmp)
        plain_loop(study_from_dict(study_dict(1, 512)), root / "warmup")  # compiles (and caches) the kernels
        if args.only_ray is not None:
            study = study_from_dict(study_dict(args.trials, args.frames))
            init, (wall,) = on_ray([study], root, args.only_ray)
            figures[f"ray_init_{args.only_ray}_workers_s"] = init
            figures[f"ray_{args.only_ray}_workers_s"] = wall
            figures[f"ray_{args.only_ray}_workers_with_init_s"] = init + wall
        else:
            figures["small_trials"] = args.small
            studies = [study_from_dict(study_dict(n, args.frames)) for n in sizes]
            plain = tuple(plain_process(n, args.frames, root / f"plain{n}") for n in sizes)
            init1, ray1 = on_ray(studies, root, 1)
            init2, ray2 = on_ray(studies, root, 2)
            for name, walls in (("plain_loop", plain), ("ray_1_worker", ray1), ("ray_2_workers", ray2)):
                figures[f"{name}_small_s"], figures[f"{name}_s"] = walls
                figures[f"{name}_fixed_s"], figures[f"{name}_per_trial_s"] = per_trial(tuple(walls), sizes)
            figures["ray_init_1_worker_s"], figures["ray_init_2_workers_s"] = init1, init2
            # per trial (the fixed parts cancel): the targets
            figures["speedup_1_to_2"] = figures["ray_1_worker_per_trial_s"] / figures["ray_2_workers_per_trial_s"]
            figures["ray_overhead_fraction"] = (
                figures["ray_1_worker_per_trial_s"] / figures["plain_loop_per_trial_s"] - 1.0
            )
            figures["ray_overhead_per_trial_s"] = (
                figures["ray_1_worker_per_trial_s"] - figures["plain_loop_per_trial_s"]
            )
            # the whole sweep of --trials trials, fixed parts included (ray.init not)
            figures["speedup_1_to_2_whole_sweep"] = figures["ray_1_worker_s"] / figures["ray_2_workers_s"]
            figures["ray_overhead_fraction_whole_sweep"] = figures["ray_1_worker_s"] / figures["plain_loop_s"] - 1.0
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
