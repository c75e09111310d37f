"""The training package: zoo-format hyperparameters, the resolved config, the run folder,
resume (step counter, normalization statistics, bit-exact continuation), reload determinism."""

from __future__ import annotations

import pickle
from pathlib import Path

import numpy as np
import pytest
import torch
import yaml
from stable_baselines3.common.vec_env import VecNormalize
from train_helpers import ROLLOUT, cut_at_first_checkpoint, write_tiny_hyperparams

import frictiongym
from frictiongym.agents.sb3_loader import algorithm_class
from frictiongym.envs.scenario import Scenario
from frictiongym.train import callbacks, trainer
from frictiongym.train.config import (
    ALGOS,
    TrainConfig,
    load_hyperparams,
    packaged_hyperparams_path,
    parse_normalize,
    parse_schedule,
    parse_zoo_expression,
    resolve_config,
)
from frictiongym.train.run_dir import RunDir, atomic_write_text

pytestmark = pytest.mark.slow  # trains PPO/SAC models

ENV = "frictiongym/FrictionDamperIdeal-v0"
#: 0.05 s episodes (100 control steps): short held-out evaluations
SHORT = {"episode_duration": 0.05}


def episodes_finished(frames: int) -> int:
    """Episodes of 100 steps completed by the 4 tiny-PPO copies after ``frames`` frames."""
    return 4 * ((frames // 4) // 100)


def tiny_config(tmp_path: Path, timesteps: int = 2 * ROLLOUT, **extra: object) -> TrainConfig:
    hp = write_tiny_hyperparams(tmp_path)
    kw: dict[str, object] = {"eval_freq": ROLLOUT, "eval_episodes": 2, "checkpoint_freq": ROLLOUT}
    kw.update(extra)
    return resolve_config(
        "ppo", Scenario.from_env_id(ENV, **SHORT), timesteps=timesteps, seed=3, hyperparams_file=hp, **kw
    )


# ---------------------------------------------------------------------- hyperparameters
@pytest.mark.parametrize("algo", ALGOS)
def test_packaged_hyperparams_cover_every_id_in_zoo_format(algo: str) -> None:
    data = yaml.safe_load(packaged_hyperparams_path(algo).read_text())
    assert set(frictiongym.ENV_IDS) <= set(data)
    for env_id in frictiongym.ENV_IDS:
        entry = data[env_id]
        assert {"n_envs", "n_timesteps", "policy", "normalize"} <= set(entry)
        config = resolve_config(algo, Scenario.from_env_id(env_id))
        assert config.n_envs == entry["n_envs"] and config.total_timesteps == int(entry["n_timesteps"])
        kwargs = config.algo_kwargs()  # every zoo expression parses
        assert "n_envs" not in kwargs and "normalize" not in kwargs
        # VecNormalize discounts with the algorithm's gamma, as in the zoo
        assert config.normalize is not None and config.normalize["gamma"] == config.gamma


def test_command_line_overrides_the_file() -> None:
    config = resolve_config(
        "ppo", Scenario.from_env_id(ENV, params={"frequency": 90.0}), n_envs=3, timesteps=1234, seed=7
    )
    assert (config.n_envs, config.total_timesteps, config.seed) == (3, 1234, 7)
    assert config.scenario.params.frequency == 90.0 and config.env_id == ENV


def test_zoo_expressions_parse_without_eval() -> None:
    parsed = parse_zoo_expression(
        "dict(net_arch=dict(pi=[32], vf=[64, 64]), activation_fn=nn.Tanh, ortho_init=False)", "policy_kwargs"
    )
    assert parsed == {"net_arch": {"pi": [32], "vf": [64, 64]}, "activation_fn": torch.nn.Tanh, "ortho_init": False}
    with pytest.raises(ValueError, match="policy_kwargs"):
        parse_zoo_expression("__import__('os').system('true')", "policy_kwargs")
    schedule = parse_schedule("lin_0.002", "learning_rate")
    assert schedule(1.0) == pytest.approx(0.002) and schedule(0.25) == pytest.approx(0.0005)
    assert parse_schedule(3e-4, "learning_rate") == 3e-4
    assert parse_normalize(True, 0.9) == {"gamma": 0.9}
    assert parse_normalize(False, 0.9) is None
    assert parse_normalize("dict(norm_obs=True, norm_reward=False)", None) == {"norm_obs": True, "norm_reward": False}


def test_hyperparams_file_errors_name_the_problem(tmp_path: Path) -> None:
    path = tmp_path / "hp.yml"
    path.write_text(yaml.safe_dump({"frictiongym/FrictionDamper-v0": {"n_timesteps": 10}}))
    with pytest.raises(ValueError, match="no entry for 'frictiongym/FrictionDamperIdeal-v0'"):
        load_hyperparams("ppo", ENV, path)
    path.write_text(yaml.safe_dump({ENV: {"n_timesteps": 10, "env_wrapper": "gymnasium.wrappers.TimeLimit"}}))
    with pytest.raises(ValueError, match="env_wrapper"):
        load_hyperparams("ppo", ENV, path)
    path.write_text(yaml.safe_dump({ENV: {"n_timesteps": 10, "frame_stack": 0}}))
    with pytest.raises(ValueError, match="frame_stack must be an integer >= 1, got 0"):
        resolve_config("ppo", Scenario.from_env_id(ENV), hyperparams_file=path)
    path.write_text(yaml.safe_dump({ENV: {"n_timesteps": 10, "policy_kwargs": "dict(net_arch=os.system)"}}))
    with pytest.raises(ValueError, match="policy_kwargs"):
        resolve_config("ppo", Scenario.from_env_id(ENV), hyperparams_file=path)
    with pytest.raises(FileNotFoundError, match="does not exist"):
        load_hyperparams("ppo", ENV, tmp_path / "missing.yml")
    with pytest.raises(ValueError, match="--algo must be one of ppo, sac, td3"):
        load_hyperparams("a2c", ENV)
    with pytest.raises(ValueError, match="--env must be one of"):
        resolve_config("ppo", Scenario.from_kwargs(env_id="CartPole-v1"))


def test_config_round_trips_through_yaml(tmp_path: Path) -> None:
    config = resolve_config("td3", Scenario.from_env_id(ENV, randomize={"frequency": (60.0, 90.0)}), timesteps=10)
    path = atomic_write_text(tmp_path / "config.yaml", config.to_yaml())
    again = TrainConfig.from_yaml(path)
    assert again.to_dict() == config.to_dict()
    assert type(again.algo_kwargs()["action_noise"]) is type(config.algo_kwargs()["action_noise"])
    with pytest.raises(ValueError, match="unknown keys"):
        TrainConfig.from_dict({**config.to_dict(), "bogus": 1})
    with pytest.raises(ValueError, match="n_envs must be an integer >= 1"):
        TrainConfig.from_dict({**config.to_dict(), "n_envs": 0})


# ---------------------------------------------------------------------- training
def test_train_writes_every_promised_file(tmp_path: Path) -> None:
    config = tiny_config(tmp_path)
    result = trainer.train(config, out=tmp_path / "runs", name="r", quiet=True)
    run = result.run
    assert run.path == tmp_path / "runs" / "r"
    for path in (
        run.config,
        run.status,
        run.model,
        run.vecnormalize,
        run.best_model,
        run.best_vecnormalize,
        run.evaluations,
        run.monitor,
    ):
        assert path.is_file() and path.stat().st_size > 0, path
    assert any(run.tensorboard.rglob("events.out.tfevents.*"))
    assert run.checkpoint_steps() == [ROLLOUT, 2 * ROLLOUT]
    for steps in run.checkpoint_steps():
        assert run.checkpoint_vecnormalize(steps).is_file() and run.checkpoint_resume_state(steps).is_file()
    assert TrainConfig.from_yaml(run.config).to_dict() == config.to_dict()
    status = run.read_status()
    assert status["state"] == "finished" and status["timesteps"] == 2 * ROLLOUT == result.model.num_timesteps
    # held-out evaluations of the untrained policy and at each rollout end, with physical powers
    assert [int(e["timesteps"]) for e in result.evaluations] == [0, ROLLOUT, 2 * ROLLOUT]
    assert all(0.0 < e["p_dis_mean_w"] < 100.0 for e in result.evaluations)
    # the measured score, which ranks the evaluations (best model, sweeps), charges what storage gave
    assert all(e["score_mean_w"] <= e["p_dis_mean_w"] for e in result.evaluations)
    assert status["best_eval_score_w"] == max(e["score_mean_w"] for e in result.evaluations)
    lines = run.monitor.read_text().splitlines()
    assert lines[0].startswith("#") and lines[1] == "r,l,t"
    # 0.05 s episodes at 2 kHz: 100 steps each; every copy has run 2 * 64 steps -> one episode each
    assert len(lines) - 2 == episodes_finished(2 * ROLLOUT) and all(row.split(",")[1] == "100" for row in lines[2:])
    assert not list(run.path.rglob(".*.tmp*")), "no temporary files left behind"


def test_same_seed_gives_the_same_model(tmp_path: Path) -> None:
    a = trainer.train(tiny_config(tmp_path, eval_freq=0), out=tmp_path, name="a", quiet=True)
    b = trainer.train(tiny_config(tmp_path, eval_freq=0), out=tmp_path, name="b", quiet=True)
    for (ka, va), (kb, vb) in zip(
        a.model.policy.state_dict().items(), b.model.policy.state_dict().items(), strict=True
    ):
        assert ka == kb and torch.equal(va, vb), ka


def _obs_count(path: Path) -> float:
    with path.open("rb") as f:
        return float(pickle.load(f).obs_rms.count)


def test_resume_continues_exactly_like_an_uninterrupted_run(tmp_path: Path) -> None:
    full = trainer.train(
        tiny_config(tmp_path, timesteps=3 * ROLLOUT, eval_freq=0), out=tmp_path, name="full", quiet=True
    )
    # a copy of the run as it stood after its first checkpoint
    cut = cut_at_first_checkpoint(full.run.path, tmp_path / "cut")
    resumed = trainer.resume(cut, quiet=True)
    assert resumed.model.num_timesteps == full.model.num_timesteps == 3 * ROLLOUT
    assert resumed.timesteps == 2 * ROLLOUT  # only the missing frames were trained
    for (k, va), (_, vb) in zip(
        full.model.policy.state_dict().items(), resumed.model.policy.state_dict().items(), strict=True
    ):
        assert torch.equal(va, vb), k
    # the statistics continued from the checkpoint's, they did not restart
    count_cut = _obs_count(RunDir(cut).checkpoint_vecnormalize(ROLLOUT))
    assert _obs_count(RunDir(cut).vecnormalize) == _obs_count(full.run.vecnormalize) > count_cut > 0
    # and training did change the policy after the checkpoint (the comparison above is not vacuous)
    at_cut = algorithm_class("ppo").load(str(RunDir(cut).checkpoint_model(ROLLOUT)))
    assert not all(
        torch.equal(v, w)
        for v, w in zip(at_cut.policy.state_dict().values(), full.model.policy.state_dict().values(), strict=True)
    )


def test_resume_extends_a_finished_run_and_keeps_the_statistics(tmp_path: Path) -> None:
    first = trainer.train(tiny_config(tmp_path, timesteps=ROLLOUT), out=tmp_path, name="r", quiet=True)
    count_before = _obs_count(first.run.vecnormalize)
    resumed = trainer.resume(first.run.path, timesteps=3 * ROLLOUT, quiet=True)
    assert resumed.model.num_timesteps == 3 * ROLLOUT and resumed.timesteps == 2 * ROLLOUT
    assert TrainConfig.from_yaml(first.run.config).total_timesteps == 3 * ROLLOUT
    assert _obs_count(first.run.vecnormalize) == pytest.approx(count_before + 2 * ROLLOUT, rel=1e-12)
    assert RunDir(first.run.path).checkpoint_steps() == [ROLLOUT, 2 * ROLLOUT, 3 * ROLLOUT]
    # evaluations.csv keeps the first call's rows and adds the new ones
    rows = first.run.evaluations.read_text().splitlines()[1:]
    assert [int(r.split(",")[0]) for r in rows] == [0, ROLLOUT, 2 * ROLLOUT, 3 * ROLLOUT]
    # monitor.csv is appended to, not overwritten
    lines = first.run.monitor.read_text().splitlines()
    assert sum(1 for line in lines if line.startswith("#")) == 1 and len(lines) - 2 == episodes_finished(3 * ROLLOUT)


def test_reloaded_model_evaluates_with_identical_actions(tmp_path: Path) -> None:
    result = trainer.train(tiny_config(tmp_path, timesteps=ROLLOUT), out=tmp_path, name="r", quiet=True)
    model, norm, config = trainer.load_run(result.run.path)
    assert norm is not None and not norm.training and not norm.norm_reward
    live_norm = result.model.get_env()
    assert isinstance(live_norm, VecNormalize)
    obs = np.random.default_rng(0).uniform(-2, 2, (64, 7)).astype(np.float32)
    a_live, _ = result.model.predict(live_norm.normalize_obs(obs), deterministic=True)
    a_loaded, _ = model.predict(norm.normalize_obs(obs), deterministic=True)
    a_again, _ = model.predict(norm.normalize_obs(obs), deterministic=True)
    np.testing.assert_array_equal(a_live, a_loaded)
    np.testing.assert_array_equal(a_loaded, a_again)
    # and the held-out evaluation of the reloaded model reproduces the last logged one
    from frictiongym.envs.rollout import run_episodes

    steps = config.scenario.episode_steps
    venv = callbacks.eval_vector_env(config, config.eval_episodes)
    seeds = [config.eval_seed + i for i in range(config.eval_episodes)]
    res = run_episodes(
        venv, lambda o, s, e: model.predict(norm.normalize_obs(o), deterministic=True), steps, steps // 2, seeds
    )
    assert float(np.mean(res.p_dis)) == pytest.approx(result.evaluations[-1]["p_dis_mean_w"], rel=1e-5)


def test_resume_errors(tmp_path: Path) -> None:
    with pytest.raises(ValueError, match="does not exist"):
        trainer.resume(tmp_path / "nope")
    (tmp_path / "empty").mkdir()
    with pytest.raises(ValueError, match="has no config.yaml"):
        trainer.resume(tmp_path / "empty")
    config = tiny_config(tmp_path)
    run = RunDir.create(tmp_path, "nockpt")
    atomic_write_text(run.config, config.to_yaml())
    with pytest.raises(ValueError, match="no checkpoint"):
        trainer.resume(run.path)


def test_run_dir_names_never_collide(tmp_path: Path) -> None:
    a, b, c = (RunDir.create(tmp_path, "x") for _ in range(3))
    assert [p.path.name for p in (a, b, c)] == ["x", "x-2", "x-3"]
