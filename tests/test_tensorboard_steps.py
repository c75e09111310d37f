"""TensorBoard and ``evaluations.csv`` agree (issue 12, "Logs that agree"): every held-out
evaluation is in TensorBoard at the frame it was taken, the last one included."""

from __future__ import annotations

import csv
from pathlib import Path

import pytest

from frictiongym.envs.scenario import Scenario

pytest.importorskip("stable_baselines3")
event_accumulator = pytest.importorskip("tensorboard.backend.event_processing.event_accumulator")

from train_helpers import ROLLOUT, write_tiny_hyperparams  # noqa: E402

from frictiongym.train import trainer  # noqa: E402
from frictiongym.train.config import resolve_config  # noqa: E402

pytestmark = pytest.mark.slow  # trains with TensorBoard logging


def _scalars(run_tb: Path, tag: str) -> list[tuple[int, float]]:
    folders = sorted({p.parent for p in run_tb.rglob("events.out.tfevents.*")})
    assert len(folders) == 1, folders
    acc = event_accumulator.EventAccumulator(str(folders[0]), size_guidance={event_accumulator.SCALARS: 0})
    acc.Reload()
    return [(e.step, e.value) for e in acc.Scalars(tag)]


def test_tensorboard_eval_steps_match_evaluations_csv(tmp_path: Path) -> None:
    hp = write_tiny_hyperparams(tmp_path)
    # evaluations every 2 rollouts over 3 rollouts: the untrained policy at 0, at 512 (during learn)
    # and at 768 (the last, after it)
    config = resolve_config(
        "ppo",
        Scenario.from_env_id("frictiongym/FrictionDamperIdeal-v0", episode_duration=0.05),
        timesteps=3 * ROLLOUT,
        seed=1,
        hyperparams_file=hp,
        eval_freq=2 * ROLLOUT,
        eval_episodes=2,
        checkpoint_freq=0,
    )
    result = trainer.train(config, out=tmp_path / "runs", name="r", quiet=True)
    with open(result.run.evaluations) as fh:
        rows = [(int(r["timesteps"]), float(r["p_dis_mean_w"])) for r in csv.DictReader(fh)]
    assert [s for s, _ in rows] == [0, 2 * ROLLOUT, 3 * ROLLOUT]
    logged = _scalars(result.run.tensorboard, "eval/p_dis_w")
    assert [s for s, _ in logged] == [s for s, _ in rows]
    for (_, v_tb), (_, v_csv) in zip(logged, rows, strict=True):
        assert v_tb == pytest.approx(v_csv, rel=1e-5)  # the CSV keeps 6 significant digits
    # the training curves are still there, at rollout ends
    assert [s for s, _ in _scalars(result.run.tensorboard, "rollout/p_dis_w")][-1] == 3 * ROLLOUT


def test_a_run_shorter_than_eval_freq_has_a_learning_curve(tmp_path: Path) -> None:
    hp = write_tiny_hyperparams(tmp_path)
    config = resolve_config(
        "ppo",
        Scenario.from_env_id("frictiongym/FrictionDamperIdeal-v0", episode_duration=0.05),
        timesteps=ROLLOUT,
        seed=2,
        hyperparams_file=hp,
        eval_freq=10 * ROLLOUT,
        eval_episodes=2,
        checkpoint_freq=0,
    )
    result = trainer.train(config, out=tmp_path / "runs", name="short", quiet=True)
    assert [int(r["timesteps"]) for r in result.evaluations] == [0, ROLLOUT]
    assert [s for s, _ in _scalars(result.run.tensorboard, "eval/p_dis_w")] == [0, ROLLOUT]
