"""Training callbacks: progress bar, held-out evaluation, checkpoints.

* :class:`ProgressCallback`: a tqdm bar over the run's frames with the current mean
  dissipated power (``P_dis``, W, averaged over all copies and the last rollout steps).
* :class:`HeldOutEvalCallback`: at frame 0 (the untrained policy, a fresh run only) and every
  ``eval_freq`` frames, the deterministic policy runs on
  a separate vector env with fixed held-out seeds through the evaluation rollout
  (:func:`frictiongym.envs.rollout.run_episodes`); the mean contact dissipation over the
  second half of the episode (the first half is the start-up transient; an event's whole
  episode, ``Scenario.is_event``) goes to TensorBoard
  and ``evaluations.csv``, and the best model is kept as ``best_model.zip``.
* :class:`CheckpointCallback`: every ``checkpoint_freq`` frames, at the start of a rollout,
  the model, its VecNormalize statistics and the resume state (:mod:`.resume_state`).
"""

from __future__ import annotations

import csv
import math
import time
from collections import deque
from collections.abc import Callable, Mapping
from typing import Any

import numpy as np
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.logger import TensorBoardOutputFormat
from stable_baselines3.common.vec_env import VecNormalize

from ..envs.make import make_vec
from ..envs.scenario import Scenario
from . import resume_state
from .config import TrainConfig
from .run_dir import RunDir, atomic_write
from .signals import interrupts_deferred

#: Steps (per copy) averaged by the progress bar's P_dis: 500 = one default episode (0.25 s).
PROGRESS_WINDOW = 500
#: Seconds between progress-bar refreshes.
PROGRESS_REFRESH_S = 0.5


def vecnormalize_of(model: Any) -> VecNormalize | None:
    """The VecNormalize wrapper of the model's env, if any."""
    env = model.get_env()
    while env is not None:
        if isinstance(env, VecNormalize):
            return env
        env = getattr(env, "venv", None)
    return None


def save_model(model: Any, model_path: Any, vecnormalize_path: Any) -> None:
    """Save ``model`` and its VecNormalize statistics, each atomically; Ctrl-C or SIGTERM
    meanwhile takes effect once both are written."""
    with interrupts_deferred():
        atomic_write(model_path, lambda p: model.save(p))
        norm = vecnormalize_of(model)
        if norm is not None:
            atomic_write(vecnormalize_path, lambda p: norm.save(str(p)))


def eval_vector_env(config: TrainConfig, num_envs: int) -> Any:
    """A native vector env of the run's scenario for held-out evaluation episodes."""
    return make_vec(config.scenario, num_envs)


def selection_score(row: Mapping[str, float]) -> float:
    """The figure an evaluation row is ranked by (best model, sweeps): its mean measured score
    (W, :func:`~frictiongym.envs.rollout.window_score`); rows written before 0.3 have only
    ``p_dis_mean_w``."""
    return row["score_mean_w"] if "score_mean_w" in row else row["p_dis_mean_w"]


class ProgressCallback(BaseCallback):
    """A tqdm progress bar with the current mean dissipated power (W)."""

    def __init__(self, total_timesteps: int, disable: bool = False) -> None:
        super().__init__()
        self.total_timesteps = int(total_timesteps)
        self.disable = disable
        self._bar: Any = None
        self._window: deque[float] = deque(maxlen=PROGRESS_WINDOW)
        self._last_refresh = 0.0
        self._shown = 0

    def _on_training_start(self) -> None:
        from tqdm.auto import tqdm

        self._shown = int(self.model.num_timesteps)
        self._bar = tqdm(
            total=self.total_timesteps,
            initial=self._shown,
            unit="frame",
            unit_scale=True,
            dynamic_ncols=True,
            disable=self.disable,
        )

    @property
    def mean_power(self) -> float:
        """Mean contact dissipation (W) over the window, NaN before the first step."""
        return float(np.mean(self._window)) if self._window else math.nan

    def _on_step(self) -> bool:
        infos = self.locals.get("infos") or ()
        if infos:
            self._window.append(sum(i["p_dis"] for i in infos) / len(infos))
        now = time.monotonic()
        if self._bar is not None and now - self._last_refresh >= PROGRESS_REFRESH_S:
            self._refresh()
            self._last_refresh = now
        return True

    def _refresh(self) -> None:
        steps = int(self.model.num_timesteps)
        self._bar.update(max(0, min(steps, self.total_timesteps) - self._shown))
        self._shown = min(steps, self.total_timesteps)
        if self._window:
            self._bar.set_postfix_str(f"P_dis {self.mean_power:.2f} W", refresh=False)

    def _on_rollout_end(self) -> None:
        if self._window:
            self.logger.record("rollout/p_dis_w", self.mean_power)

    def _on_training_end(self) -> None:
        if self._bar is not None:
            self._refresh()
            self._bar.close()
            self._bar = None


def held_out_unmeasured_steps(scenario: Scenario) -> int:
    """Control steps at the start of a held-out episode that are not measured: the first half
    of the episode (the start-up transient), except for an event, which is measured whole as the
    evaluation measures it (:attr:`~frictiongym.envs.scenario.Scenario.is_event`)."""
    return 0 if scenario.is_event else scenario.episode_steps // 2


class HeldOutEvalCallback(BaseCallback):
    """Deterministic evaluation on held-out seeds every ``config.eval_freq`` frames: episodes of
    the training scenario's length, measured after :func:`held_out_unmeasured_steps`."""

    #: ``wall_s``: seconds since training started (over all resumed calls, evaluations included);
    #: ``eval_s``: the part of it spent in these evaluations (so ``wall_s - eval_s`` is training time).
    FIELDS = (
        "timesteps",
        "wall_s",
        "eval_s",
        "score_mean_w",
        "score_std_w",
        "p_dis_mean_w",
        "p_dis_std_w",
        "p_inj_mean_w",
        "x_rms_mean_m",
        "saturated_fraction",
    )

    def __init__(
        self,
        config: TrainConfig,
        run: RunDir,
        on_evaluation: Callable[[dict[str, float]], None] | None = None,
    ) -> None:
        super().__init__()
        self.config = config
        #: called with every new row (after it is written), e.g. to report it to Ray Tune
        self.on_evaluation = on_evaluation
        self.run = run
        self.steps = int(config.scenario.episode_steps)
        self.transient_steps = held_out_unmeasured_steps(config.scenario)
        self.seeds = [config.eval_seed + i for i in range(config.eval_episodes)]
        self.best = -math.inf
        self._next = 0
        self._venv: Any = None
        self._t0 = time.monotonic()
        self._eval_s = 0.0
        self.history: list[dict[str, float]] = []

    def _init_callback(self) -> None:
        self._venv = eval_vector_env(self.config, self.config.eval_episodes)
        if self.run.evaluations.is_file():
            with self.run.evaluations.open() as f:
                rows = list(csv.DictReader(f))
            self.history = [{k: float(v) for k, v in r.items()} for r in rows]
            if self.history:
                self.best = max(selection_score(r) for r in self.history)
                # a resumed run: the clocks continue from the last row
                self._t0 -= self.history[-1]["wall_s"]
                self._eval_s = self.history[-1]["eval_s"]

    def _on_training_start(self) -> None:
        freq = self.config.eval_freq
        self._next = (int(self.model.num_timesteps) // freq + 1) * freq if freq else 0
        if freq and int(self.model.num_timesteps) == 0 and not self.history:
            # the untrained policy: a learning curve has a start, so even a run shorter than
            # eval_freq has two points (frame 0 and the final evaluation)
            self.evaluate()

    def _on_rollout_start(self) -> None:
        # at the start of a rollout the model holds the previous update (not so in _on_step)
        if self.config.eval_freq and self.model.num_timesteps >= self._next:
            while self._next <= self.model.num_timesteps:
                self._next += self.config.eval_freq
            self.evaluate()

    def _on_step(self) -> bool:
        return True

    def evaluate(self) -> dict[str, float]:
        """Run the held-out episodes now; returns the row written to ``evaluations.csv``."""
        from ..agents.sb3_loader import SB3ModelAgent
        from ..envs.rollout import run_episodes

        # the evaluation's agent sees what the policy saw at training: normalized, stacked
        agent = SB3ModelAgent(self.model, vecnormalize_of(self.model), frame_stack=self.config.frame_stack)

        def policy(obs: np.ndarray, state: Any, start: np.ndarray) -> tuple[np.ndarray, Any]:
            return agent.predict(obs, state=state, episode_start=start, deterministic=True)

        start = time.monotonic()
        res = run_episodes(self._venv, policy, self.steps, self.transient_steps, self.seeds)
        now = time.monotonic()
        self._eval_s += now - start
        row = {
            "timesteps": float(self.model.num_timesteps),
            "wall_s": now - self._t0,
            "eval_s": self._eval_s,
            "score_mean_w": float(np.mean(res.score)),
            "score_std_w": float(np.std(res.score)),
            "p_dis_mean_w": float(np.mean(res.p_dis)),
            "p_dis_std_w": float(np.std(res.p_dis)),
            "p_inj_mean_w": float(np.mean(res.p_inj)),
            "x_rms_mean_m": float(np.mean(res.x_rms)),
            "saturated_fraction": float(np.mean(res.saturated_fraction)),
        }
        self.history.append(row)
        self._log(row)
        self._write_history()
        if selection_score(row) > self.best:  # the measured score: a gamed P_dis picks no model
            self.best = selection_score(row)
            save_model(self.model, self.run.best_model, self.run.best_vecnormalize)
        if self.on_evaluation is not None:
            self.on_evaluation(dict(row))
        return row

    def _log(self, row: dict[str, float]) -> None:
        """The evaluation in TensorBoard at the frame it was taken (``row["timesteps"]``), the last
        one included; the other logger outputs (stdout, csv) get it with the next dump.

        SB3's logger writes what is recorded at its next dump, at the end of the following rollout
        (one rollout late) and never after the last one; so TensorBoard is written directly."""
        scalars = {
            "eval/score_w": row["score_mean_w"],
            "eval/p_dis_w": row["p_dis_mean_w"],
            "eval/p_dis_std_w": row["p_dis_std_w"],
            "eval/x_rms_m": row["x_rms_mean_m"],
        }
        step = int(row["timesteps"])
        writers = [f.writer for f in self.logger.output_formats if isinstance(f, TensorBoardOutputFormat)]
        for key, value in scalars.items():
            self.logger.record(key, value, exclude="tensorboard")
            for w in writers:
                w.add_scalar(key, value, step)
        for w in writers:
            w.flush()

    def _write_history(self) -> None:
        def write(path: Any) -> None:
            with open(path, "w", newline="") as f:
                w = csv.DictWriter(f, fieldnames=self.FIELDS)
                w.writeheader()
                for r in self.history:
                    w.writerow({k: (int(r[k]) if k == "timesteps" else f"{r[k]:.6g}") for k in self.FIELDS})

        atomic_write(self.run.evaluations, write)


class CheckpointCallback(BaseCallback):
    """Model, statistics and resume state every ``config.checkpoint_freq`` frames.

    Taken at the start of a rollout, right after an update, so a resume from it continues
    exactly (see :mod:`.resume_state`). Off-policy algorithms also keep the latest replay buffer."""

    def __init__(self, config: TrainConfig, run: RunDir) -> None:
        super().__init__()
        self.config = config
        self.run = run
        self._last = 0

    def _on_training_start(self) -> None:
        self._last = int(self.model.num_timesteps)

    def _on_rollout_start(self) -> None:
        steps = int(self.model.num_timesteps)
        if self.config.checkpoint_freq and steps - self._last >= self.config.checkpoint_freq:
            self.save(steps, exact=True)
            self._last = steps

    def _on_step(self) -> bool:
        return True

    def save(self, steps: int, exact: bool) -> None:
        """Write the checkpoint of ``steps`` (with the resume state when ``exact``); Ctrl-C or
        SIGTERM meanwhile takes effect once it is written whole."""
        with interrupts_deferred():
            self._write(steps, exact)

    def _write(self, steps: int, exact: bool) -> None:
        run = self.run
        save_replay_buffer = getattr(self.model, "save_replay_buffer", None)  # off-policy algorithms only
        if save_replay_buffer is not None:
            atomic_write(run.replay_buffer, save_replay_buffer)
        if exact:
            resume_state.save(self.model, run.checkpoint_resume_state(steps))
        # the model goes last: a checkpoint counts once its model file exists
        norm = vecnormalize_of(self.model)
        if norm is not None:
            atomic_write(run.checkpoint_vecnormalize(steps), lambda p: norm.save(str(p)))
        atomic_write(run.checkpoint_model(steps), lambda p: self.model.save(p))
