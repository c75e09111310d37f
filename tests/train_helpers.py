"""Shared helpers of the training tests: a tiny zoo-format hyperparameter file.

(A plain module imported by the train/compare tests, not a pytest conftest, so it applies
to them only.)"""

from __future__ import annotations

from pathlib import Path

import yaml

import frictiongym

#: Tiny PPO settings: 4 copies x 64 steps = 256 frames per rollout, one small update each.
TINY_PPO = {
    "n_envs": 4,
    "n_timesteps": 512,
    "policy": "MlpPolicy",
    "normalize": "dict(norm_obs=True, norm_reward=True)",
    "n_steps": 64,
    "batch_size": 128,
    "n_epochs": 2,
    "gamma": 0.95,
    "learning_rate": 1.0e-3,
    "policy_kwargs": "dict(net_arch=[16])",
}
#: Frames per PPO rollout of TINY_PPO.
ROLLOUT = TINY_PPO["n_envs"] * TINY_PPO["n_steps"]


def write_tiny_hyperparams(directory: Path, **changes: object) -> Path:
    """A ppo.yml for every registered id with TINY_PPO (and ``changes``)."""
    entry = {**TINY_PPO, **changes}
    path = directory / "tiny_ppo.yml"
    path.write_text(yaml.safe_dump({env_id: entry for env_id in frictiongym.ENV_IDS}))
    return path


def cut_at_first_checkpoint(run: Path, dest: Path) -> Path:
    """A copy of the run folder ``run`` as it stood after its first checkpoint (ROLLOUT frames):
    later checkpoints and the final model removed, so ``resume`` continues from there."""
    import shutil

    shutil.copytree(run, dest)
    for p in list((dest / "checkpoints").iterdir()):
        if f"_{ROLLOUT}_steps" not in p.name:
            p.unlink()
    (dest / "model.zip").unlink()
    return dest
