"""``frictiongym train``: train a stable-baselines3 agent on a frictiongym env into a run folder."""

from __future__ import annotations

import argparse
import math
import sys
from typing import TYPE_CHECKING

from .options import add_env_arguments, add_flag, scenario_from_cli

if TYPE_CHECKING:
    from ...train.config import TrainConfig

#: Default folder of the run folders.
DEFAULT_OUT = "runs"


def positive_int(value: str | int | None, flag: str) -> int | None:
    """``value`` as an integer >= 1 (``1e6`` accepted), ValueError naming ``flag`` otherwise."""
    if value is None:
        return None
    try:
        number = float(value)
    except ValueError:
        number = math.nan
    if not (math.isfinite(number) and number >= 1 and number == int(number)):
        raise ValueError(f"{flag} expects a positive integer, got {value!r}")
    return int(number)


def non_negative_int(value: str | int | None, flag: str) -> int | None:
    """``value`` as an integer >= 0, ValueError naming ``flag`` otherwise."""
    if value is None:
        return None
    try:
        number = int(value)
    except ValueError:
        raise ValueError(f"{flag} expects an integer >= 0, got {value!r}") from None
    if number < 0:
        raise ValueError(f"{flag} expects an integer >= 0, got {value!r}")
    return number


#: Largest training seed: copy i of the training env is seeded ``seed + i`` and the held-out
#: evaluation ``seed + EVAL_SEED_OFFSET + i``; numpy's legacy seeding (SB3's set_random_seed)
#: takes at most 2**32 - 1, so the seed stays well below it.
MAX_SEED = 2**31 - 1


def seed_value(value: str | int | None) -> int:
    """``--seed`` as an integer in [0, MAX_SEED] (default 0), ValueError naming the flag and range."""
    number = non_negative_int(value, "--seed")
    if number is None:
        return 0
    if number > MAX_SEED:
        raise ValueError(f"--seed must lie in [0, {MAX_SEED}] (2**31 - 1), got {value!r}")
    return number


def add_training_arguments(p: argparse.ArgumentParser) -> None:
    """The flags of ``train`` (validated later, with one-line errors)."""
    add_env_arguments(
        p,
        env_help="registered env id (default: %(default)s)",
        env_kwargs_help="env keyword arguments, e.g. params.frequency=100 reward_normalization=analytic",
        scenario_help="a scenario file (YAML/JSON, Scenario.to_dict form) instead of --env; --env-kwargs apply on top",
    )
    add_flag(p, "--n-envs", "parallel env copies (default: the hyperparameter file's n_envs)")
    add_flag(
        p,
        "--timesteps",
        "training frames over all copies (default: the file's n_timesteps); on-policy algorithms "
        "(ppo, a2c, ppo_lstm) train whole rollouts of n_steps x n-envs frames, and a budget that rounds up says so",
    )
    add_flag(p, "--seed", "random seed (default: 0)")
    add_flag(p, "--hyperparams", "rl-zoo format hyperparameter file (default: the packaged tuned file)")
    add_flag(
        p,
        "--frame-stack",
        "stack the last N observations for the policy (rl-zoo frame_stack; default: the file's, else 1)",
    )
    add_flag(p, "--device")
    p.add_argument("--eval-freq", default=None, help="frames between held-out evaluations (0: none; default 50000)")
    p.add_argument("--checkpoint-freq", default=None, help="frames between checkpoints (0: final only; default 100000)")
    add_flag(p, "--quiet", "no progress bar or summary")


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "train",
        help="train a PPO/SAC/TD3/RecurrentPPO agent into a run folder",
        description="Train a stable-baselines3 agent on the batched friction-damper env. The run folder holds the "
        "model (model.zip), VecNormalize statistics (vecnormalize.pkl), the resolved config (config.yaml), "
        "monitor.csv, evaluations.csv, TensorBoard logs (tb/) and checkpoints (checkpoints/). Ctrl-C or SIGTERM "
        "saves a usable model; --resume RUN continues from the last checkpoint.",
    )
    p.add_argument("--algo", default="ppo", help="ppo, sac, td3 or ppo_lstm (sb3-contrib RecurrentPPO) (default: ppo)")
    add_training_arguments(p)
    add_flag(p, "--out", "folder of the run folders (default: runs/)", default=DEFAULT_OUT)
    add_flag(p, "--name", "run folder name (default: <algo>_<env>_s<seed>_<time>)")
    p.add_argument("--resume", default=None, metavar="RUN", help="continue the run folder RUN from its last checkpoint")
    p.set_defaults(func=run)


def config_from_args(args: argparse.Namespace, algo: str, env_id: str) -> TrainConfig:
    """The resolved TrainConfig of the parsed flags (ValueError with a one-line message if bad)."""
    from ...train.config import check_algo, check_env_id, resolve_config

    check_algo(algo)
    if getattr(args, "scenario", None) is None:
        check_env_id(env_id)
    scenario = scenario_from_cli(env_id, getattr(args, "env_kwargs", None), getattr(args, "scenario", None))
    extra = {}
    frame_stack = positive_int(getattr(args, "frame_stack", None), "--frame-stack")
    if frame_stack is not None:
        extra["frame_stack"] = frame_stack
    for flag in ("eval_freq", "checkpoint_freq"):
        value = non_negative_int(getattr(args, flag, None), "--" + flag.replace("_", "-"))
        if value is not None:
            extra[flag] = value
    return resolve_config(
        algo,
        scenario,
        n_envs=positive_int(args.n_envs, "--n-envs"),
        timesteps=positive_int(args.timesteps, "--timesteps"),
        seed=seed_value(args.seed),
        device=args.device,
        hyperparams_file=args.hyperparams,
        **extra,
    )


def run(args: argparse.Namespace) -> int:
    from ...train import trainer

    if args.resume is not None:
        if (
            args.hyperparams is not None
            or args.env_kwargs is not None
            or args.n_envs is not None
            or args.scenario is not None
            or getattr(args, "frame_stack", None) is not None
        ):
            raise ValueError(
                "--resume continues a run with its own config; drop --hyperparams, --env-kwargs, --scenario, "
                "--n-envs and --frame-stack"
            )
        try:
            result = trainer.resume(
                args.resume, timesteps=positive_int(args.timesteps, "--timesteps"), quiet=args.quiet
            )
        except trainer.NothingToResume as done:
            print(f"frictiongym train: {done}")
            return 0
    else:
        config = config_from_args(args, args.algo, args.env)
        result = trainer.train(config, out=args.out, name=args.name, quiet=args.quiet)
    if not args.quiet or result.interrupted:
        state = "interrupted" if result.interrupted else "finished"
        last = result.evaluations[-1]["p_dis_mean_w"] if result.evaluations else float("nan")
        print(
            f"frictiongym train: {state} at {result.model.num_timesteps} frames ({result.frames_per_second:.0f} frames/s); "
            f"held-out P_dis {last:.2f} W; run folder {result.run.path}",
            file=sys.stderr if result.interrupted else sys.stdout,
        )
    return 130 if result.interrupted else 0
