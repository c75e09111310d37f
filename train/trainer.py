"""Train an SB3 agent on the batched friction-damper env, write the run folder, resume a run.

The training env is :class:`~frictiongym.envs.sb3_vec_env.FrictionDamperSB3VecEnv` (all
copies in one process, one parallel kernel call per step), wrapped in ``VecMonitor``
(``monitor.csv``) and, when the hyperparameters ask for it, ``VecNormalize``. The rewards
are the friction power in W (about 10-40 W); the tuned files normalize both observations and
rewards with VecNormalize (reward scaling by the running std of the discounted return learns
faster than the env's ``reward_normalization="analytic"``, see ``benchmarks/bench_training.py``).

Copy ``i`` of the training env is seeded ``seed + i`` (SB3's ``VecEnv.seed``); the held-out
evaluation uses seeds from ``eval_seed`` on (see :data:`~.config.EVAL_SEED_OFFSET`).
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import torch
from stable_baselines3.common.base_class import BaseAlgorithm
from stable_baselines3.common.callbacks import CallbackList
from stable_baselines3.common.monitor import ResultsWriter
from stable_baselines3.common.vec_env import VecEnv, VecFrameStack, VecMonitor, VecNormalize

from ..agents.sb3_loader import algorithm_class, load_sb3_model
from ..envs.sb3_vec_env import FrictionDamperSB3VecEnv
from . import resume_state
from .callbacks import (
    CheckpointCallback,
    HeldOutEvalCallback,
    ProgressCallback,
    save_model,
    selection_score,
)
from .config import TrainConfig
from .run_dir import RunDir, atomic_write_text, default_run_name
from .signals import interrupts_deferred, terminate_as_interrupt

#: Called with each held-out evaluation row (``HeldOutEvalCallback.FIELDS``).
EvaluationHook = Callable[[dict[str, float]], None]
#: TensorBoard run name (SB3 appends ``_1``; a resumed run continues the same folder).
TB_LOG_NAME = "run"


@dataclass
class TrainResult:
    """What a training call produced."""

    run: RunDir
    model: BaseAlgorithm
    config: TrainConfig
    timesteps: int
    interrupted: bool
    wall_s: float  # s of this call's training
    evaluations: list[dict[str, float]] = field(default_factory=list)

    @property
    def frames_per_second(self) -> float:
        return float("nan") if self.wall_s <= 0 else self.timesteps / self.wall_s

    def __repr__(self) -> str:  # short: the model, config and evaluation rows are in the fields
        state = ", interrupted" if self.interrupted else ""
        return (
            f"TrainResult(run={str(self.run.path)!r}, algo={self.config.algo!r}, timesteps={self.timesteps}, "
            f"wall_s={self.wall_s:.1f}, evaluations={len(self.evaluations)}{state})"
        )


# ---------------------------------------------------------------------- envs
def make_training_env(config: TrainConfig, run: RunDir | None, vecnormalize_path: Path | None = None) -> VecEnv:
    """The wrapped training env. ``vecnormalize_path`` loads saved statistics (resume); with a
    ``run`` the monitor writes ``run/monitor.csv`` (appending when the statistics are loaded)."""
    base = FrictionDamperSB3VecEnv(config.n_envs, scenario=config.scenario)
    monitor = VecMonitor(base)
    if run is not None:
        appending = vecnormalize_path is not None and run.monitor.is_file()
        monitor.results_writer = ResultsWriter(
            str(run.monitor),
            header={"t_start": monitor.t_start, "env_id": config.env_id},
            override_existing=not appending,
        )
    env: VecEnv = monitor
    if vecnormalize_path is not None and vecnormalize_path.is_file():
        env = VecNormalize.load(str(vecnormalize_path), monitor)
        env.training = True
    elif config.normalize is not None:
        env = VecNormalize(monitor, **config.normalize)
    # stacked over the normalized observations, as rl-baselines3-zoo does
    return VecFrameStack(env, config.frame_stack) if config.frame_stack > 1 else env


@contextmanager
def thread_counts(config: TrainConfig) -> Iterator[None]:
    """torch's intra-op and numba's thread counts set from ``config`` within the block
    (numba's count is capped by the ``NUMBA_NUM_THREADS`` it started with)."""
    import numba

    previous = torch.get_num_threads(), numba.get_num_threads()
    torch.set_num_threads(config.torch_threads)
    numba_config: Any = numba.config  # its settings are module attributes set from the environment
    numba.set_num_threads(min(config.numba_threads, numba_config.NUMBA_NUM_THREADS))
    try:
        yield
    finally:
        torch.set_num_threads(previous[0])
        numba.set_num_threads(previous[1])


# ---------------------------------------------------------------------- train / resume
def load_model(algo: str, path: Path, **kwargs: Any) -> BaseAlgorithm:
    """Load a run's model (one loader for training and evaluation: :func:`load_sb3_model`)."""
    return load_sb3_model(algo, path, **kwargs)


def new_model(config: TrainConfig, env: VecEnv, run: RunDir | None) -> BaseAlgorithm:
    cls = algorithm_class(config.algo)
    return cls(
        config.policy,
        env,
        seed=config.seed,
        device=config.device,
        tensorboard_log=None if run is None else str(run.tensorboard),
        verbose=0,
        **config.algo_kwargs(),
    )


def train(
    config: TrainConfig,
    out: str | Path = "runs",
    name: str | None = None,
    quiet: bool = False,
    on_evaluation: EvaluationHook | None = None,
) -> TrainResult:
    """Train a new run into ``out/name`` (default name from algo, env and seed).

    ``on_evaluation`` is called with each held-out evaluation row as it is written (the
    sweep reports it to Ray Tune; raising from it stops the training)."""
    # SIGTERM reads as Ctrl-C from before the folder exists, so no moment leaves it unaccounted for
    with terminate_as_interrupt():
        run = RunDir.create(out, name or default_run_name(config.algo, config.env_id, config.seed))
        with _status_on_failure(run, 0, "while starting: no model yet"):
            atomic_write_text(run.config, config.to_yaml())
            run.write_status("starting", 0)
            with thread_counts(config):
                env = make_training_env(config, run)
                model = new_model(config, env, run)
                return _learn(model, config, run, quiet, resumed=False, on_evaluation=on_evaluation)


class NothingToResume(Exception):
    """``resume`` of a run that has already trained as many frames as asked for: not an error
    (the CLI says so and exits 0); nothing in the run folder was changed."""


class TrainingDiverged(RuntimeError):
    """The policy's weights became NaN or infinite."""


@contextmanager
def _status_on_failure(run: RunDir, timesteps: int, when: str) -> Iterator[None]:
    """A run that stops by an exception says so in ``status.json`` (never stuck at "starting")."""
    try:
        yield
    except KeyboardInterrupt:
        if run.read_status().get("state") in (None, "starting", "running"):
            run.write_status("interrupted", timesteps, detail=f"interrupted {when}")
        raise
    except BaseException as exc:
        if run.read_status().get("state") in (None, "starting", "running"):
            run.write_status("failed", timesteps, error=f"{type(exc).__name__}: {' '.join(str(exc).split())}")
        raise


def check_finite_weights(model: BaseAlgorithm) -> None:
    """Raise :class:`TrainingDiverged` if any policy parameter is NaN or infinite."""
    import torch

    bad = [name for name, p in model.policy.named_parameters() if not bool(torch.isfinite(p).all())]
    if bad:
        raise TrainingDiverged(
            f"training diverged after {model.num_timesteps} frames: non-finite weights in {', '.join(bad[:4])}"
            f"{' ...' if len(bad) > 4 else ''}; lower the learning rate (the last good checkpoint is kept)"
        )


def resume(
    path: str | Path, timesteps: int | None = None, quiet: bool = False, on_evaluation: EvaluationHook | None = None
) -> TrainResult:
    """Continue the run in ``path`` from its last checkpoint up to ``timesteps`` frames in all
    (default: the configured total). The step counter continues, the VecNormalize statistics
    and (off-policy) the replay buffer are loaded; where the checkpoint holds a resume state
    (every periodic and final checkpoint, not one taken at an interrupt) the run continues
    exactly as an uninterrupted one would."""
    run = RunDir.open(path)
    config = TrainConfig.from_yaml(run.config)  # a damaged file: ValueError naming it
    if timesteps is not None and (isinstance(timesteps, bool) or not isinstance(timesteps, int) or timesteps < 1):
        raise ValueError(f"--timesteps must be a positive integer, got {timesteps!r}")
    target = config.total_timesteps if timesteps is None else int(timesteps)
    # every check first: a refused resume leaves config.yaml and status.json as they were
    steps = run.last_checkpoint()
    if steps is None:
        raise ValueError(
            f"--resume: run folder {str(run.path)!r} has no checkpoint in {run.checkpoints.name}/ to resume from"
        )
    try:
        status = run.read_status()
    except ValueError:  # a damaged status.json (json.JSONDecodeError): the checkpoints still tell
        status = {}
    # the last checkpoint is what a resume continues from (a finished run's final checkpoint is
    # its last frame); status.json only words the message
    trained = steps
    if trained >= target:
        finished = status.get("state") == "finished" and int(status.get("timesteps", -1) or -1) == trained
        raise NothingToResume(
            f"run {str(run.path)!r} has already trained {trained} frames"
            + (" and finished" if finished else "")
            + f" (asked for {target}); nothing to do. Pass --timesteps N with N > {trained} to extend it"
        )
    norm_path = run.checkpoint_vecnormalize(steps)
    if config.normalize is not None and not norm_path.is_file():
        raise ValueError(
            f"--resume: the run normalizes observations but {str(norm_path)!r} is missing; "
            "resuming would restart the statistics from zero"
        )
    if target != config.total_timesteps:
        if not quiet:
            print(
                f"frictiongym train: extending run {str(run.path)!r} from {config.total_timesteps} to {target} frames"
            )
        config.total_timesteps = target
        atomic_write_text(run.config, config.to_yaml())
    with thread_counts(config):
        env = make_training_env(config, run, vecnormalize_path=norm_path)
        model = load_model(
            config.algo,
            run.checkpoint_model(steps),
            env=env,
            device=config.device,
            tensorboard_log=str(run.tensorboard),
        )
        if hasattr(model, "load_replay_buffer") and run.replay_buffer.is_file():
            model.load_replay_buffer(str(run.replay_buffer))
        state_path = run.checkpoint_resume_state(steps)
        if state_path.is_file():
            resume_state.restore(model, resume_state.load(state_path))
        else:
            # no env state (an interrupt checkpoint): fresh episodes, not a replay of the first ones
            env.seed(config.seed + steps)
        return _learn(model, config, run, quiet, resumed=True, on_evaluation=on_evaluation)


def _learn(
    model: BaseAlgorithm,
    config: TrainConfig,
    run: RunDir,
    quiet: bool,
    resumed: bool,
    on_evaluation: EvaluationHook | None = None,
) -> TrainResult:
    evaluator = HeldOutEvalCallback(config, run, on_evaluation=on_evaluation)
    checkpointer = CheckpointCallback(config, run)
    callbacks = [ProgressCallback(config.total_timesteps, disable=quiet), checkpointer]
    if config.eval_freq:
        callbacks.insert(1, evaluator)
    start_steps = int(model.num_timesteps)
    remaining = config.total_timesteps - start_steps
    note = config.budget_note()
    if note is not None and remaining > 0 and not quiet:
        print(f"frictiongym train: {note}")
    interrupted = False
    t0 = time.monotonic()
    run.write_status("running", start_steps)
    if remaining > 0:
        with terminate_as_interrupt(), _status_on_failure(run, start_steps, "during training"):
            try:
                model.learn(
                    remaining,
                    callback=CallbackList(callbacks),
                    reset_num_timesteps=not resumed,
                    tb_log_name=TB_LOG_NAME,
                    progress_bar=False,
                )
            except KeyboardInterrupt:
                interrupted = True
    wall = time.monotonic() - t0
    try:
        check_finite_weights(model)
    except TrainingDiverged as exc:
        run.write_status("diverged", int(model.num_timesteps), error=str(exc))
        raise
    with interrupts_deferred():
        done = int(model.num_timesteps)
        if (
            config.eval_freq
            and not interrupted
            and (not evaluator.history or evaluator.history[-1]["timesteps"] < done)
        ):
            if evaluator.model is None:  # learn() was not called (nothing left to do)
                evaluator.init_callback(model)
            evaluator.evaluate()
        if checkpointer.model is None:
            checkpointer.init_callback(model)
        # a normal end is a rollout boundary (exact resume); an interrupt may fall mid-rollout
        checkpointer.save(done, exact=not interrupted)
        save_model(model, run.model, run.vecnormalize)
        run.write_status(
            "interrupted" if interrupted else "finished",
            done,
            total_timesteps=config.total_timesteps,
            wall_s=round(wall, 3),
            frames_per_second=round((done - start_steps) / wall, 1) if wall > 0 else None,
            best_eval_p_dis_w=None if not evaluator.history else max(r["p_dis_mean_w"] for r in evaluator.history),
            best_eval_score_w=None if not evaluator.history else max(selection_score(r) for r in evaluator.history),
        )
    trained_env = model.get_env()
    if trained_env is not None:
        trained_env.close()
    evaluator_env = getattr(evaluator, "_venv", None)
    if evaluator_env is not None:
        evaluator_env.close()
    return TrainResult(
        run=run,
        model=model,
        config=config,
        timesteps=done - start_steps,
        interrupted=interrupted,
        wall_s=wall,
        evaluations=list(evaluator.history),
    )


# ---------------------------------------------------------------------- loading
def load_run(
    path: str | Path, best: bool = False, device: str = "cpu"
) -> tuple[BaseAlgorithm, VecNormalize | None, TrainConfig]:
    """The trained model of a run folder, its VecNormalize statistics (frozen: ``training`` and
    ``norm_reward`` off) and its config. ``best`` picks ``best_model.zip``."""
    run = RunDir.open(path)
    config = TrainConfig.from_yaml(run.config)
    model_path, norm_path = (run.best_model, run.best_vecnormalize) if best else (run.model, run.vecnormalize)
    if not model_path.is_file():
        raise FileNotFoundError(f"run folder {str(run.path)!r} has no {model_path.name}")
    model = load_model(config.algo, model_path, device=device)
    norm = None
    if norm_path.is_file():
        dummy = FrictionDamperSB3VecEnv(1, scenario=config.scenario)
        norm = VecNormalize.load(str(norm_path), dummy)
        norm.training = False
        norm.norm_reward = False
    return model, norm, config
