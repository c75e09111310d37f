"""The run folder of one training run, and atomic writes into it.

Layout (every file written through a temporary file and ``os.replace``, so an interrupt or a
crash never leaves a half-written model, statistics file or config)::

    RUN/
      config.yaml                resolved TrainConfig (train.config)
      status.json                state ("running", "finished", "interrupted"), timesteps, wall time
      model.zip                  the latest SB3 model (final, or saved at the interrupt)
      vecnormalize.pkl           its VecNormalize statistics
      best_model.zip             the model with the best held-out evaluation so far
      best_vecnormalize.pkl      its statistics
      evaluations.csv            held-out evaluations (timesteps, p_dis mean/std in W, ...)
      monitor.csv                per-episode return (W summed over steps), length, time
      tb/                        TensorBoard event files
      checkpoints/
        model_<steps>_steps.zip           periodic checkpoints
        vecnormalize_<steps>_steps.pkl    their statistics
        resume_<steps>_steps.pkl          env/RNG state for an exact resume (where taken)
        replay_buffer.pkl                 latest replay buffer (SAC/TD3)
"""

from __future__ import annotations

import json
import re
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ..envs.io import atomic_write, atomic_write_text  # noqa: F401  (re-exported for train/)

CONFIG = "config.yaml"
STATUS = "status.json"
MODEL = "model.zip"
VECNORMALIZE = "vecnormalize.pkl"
BEST_MODEL = "best_model.zip"
BEST_VECNORMALIZE = "best_vecnormalize.pkl"
EVALUATIONS = "evaluations.csv"
MONITOR = "monitor.csv"
TENSORBOARD = "tb"
CHECKPOINTS = "checkpoints"
REPLAY_BUFFER = "replay_buffer.pkl"

_CHECKPOINT_RE = re.compile(r"^model_(\d+)_steps\.zip$")


@dataclass(frozen=True)
class RunDir:
    """Paths of a run folder (see the module docstring for what each file holds)."""

    path: Path

    @property
    def config(self) -> Path:
        return self.path / CONFIG

    @property
    def status(self) -> Path:
        return self.path / STATUS

    @property
    def model(self) -> Path:
        return self.path / MODEL

    @property
    def vecnormalize(self) -> Path:
        return self.path / VECNORMALIZE

    @property
    def best_model(self) -> Path:
        return self.path / BEST_MODEL

    @property
    def best_vecnormalize(self) -> Path:
        return self.path / BEST_VECNORMALIZE

    @property
    def evaluations(self) -> Path:
        return self.path / EVALUATIONS

    @property
    def monitor(self) -> Path:
        return self.path / MONITOR

    @property
    def tensorboard(self) -> Path:
        return self.path / TENSORBOARD

    @property
    def checkpoints(self) -> Path:
        return self.path / CHECKPOINTS

    @property
    def replay_buffer(self) -> Path:
        return self.checkpoints / REPLAY_BUFFER

    def checkpoint_model(self, steps: int) -> Path:
        return self.checkpoints / f"model_{steps}_steps.zip"

    def checkpoint_vecnormalize(self, steps: int) -> Path:
        return self.checkpoints / f"vecnormalize_{steps}_steps.pkl"

    def checkpoint_resume_state(self, steps: int) -> Path:
        return self.checkpoints / f"resume_{steps}_steps.pkl"

    def checkpoint_steps(self) -> list[int]:
        """Step counts of the saved checkpoints, ascending."""
        if not self.checkpoints.is_dir():
            return []
        found = (_CHECKPOINT_RE.match(p.name) for p in self.checkpoints.iterdir())
        return sorted(int(m.group(1)) for m in found if m)

    def last_checkpoint(self) -> int | None:
        steps = self.checkpoint_steps()
        return steps[-1] if steps else None

    def write_status(self, state: str, timesteps: int, **extra: Any) -> None:
        payload = {"state": state, "timesteps": int(timesteps), "updated": time.strftime("%Y-%m-%dT%H:%M:%S"), **extra}
        atomic_write_text(self.status, json.dumps(payload, indent=2) + "\n")

    def read_status(self) -> dict[str, Any]:
        if not self.status.is_file():
            return {}
        return json.loads(self.status.read_text())

    # ------------------------------------------------------------------ construction
    @classmethod
    def create(cls, out: str | Path, name: str) -> RunDir:
        """A new, empty run folder ``out/name`` (``name-2``, ``name-3`` ... if it exists).

        ``name`` is one folder name: a path separator, ``..`` or an absolute path (anything that
        would put the run outside ``out``) is a ValueError."""
        if not isinstance(name, str) or not name or name in (".", "..") or "/" in name or "\\" in name or "\0" in name:
            raise ValueError(
                f"--name must be a single folder name inside --out (no '/', '..' or absolute path), got {name!r}"
            )
        base = Path(out)
        base.mkdir(parents=True, exist_ok=True)
        candidate = base / name
        k = 2
        while True:
            try:
                candidate.mkdir()
                break
            except FileExistsError:
                candidate = base / f"{name}-{k}"
                k += 1
        return cls(candidate)

    @classmethod
    def open(cls, path: str | Path) -> RunDir:
        """An existing run folder; ValueError if ``path`` is not one (no config.yaml)."""
        p = Path(path)
        if not p.is_dir():
            raise ValueError(f"--resume expects a run folder written by frictiongym train, {str(p)!r} does not exist")
        if not (p / CONFIG).is_file():
            raise ValueError(f"--resume expects a run folder written by frictiongym train, {str(p)!r} has no {CONFIG}")
        return cls(p)


def default_run_name(algo: str, env_id: str, seed: int) -> str:
    """``<algo>_<env name>_s<seed>_<YYYYmmdd-HHMMSS>``, e.g. ``ppo_FrictionDamperIdeal-v0_s0_20250101-120000``."""
    short = env_id.split("/")[-1]
    return f"{algo}_{short}_s{seed}_{time.strftime('%Y%m%d-%H%M%S')}"
