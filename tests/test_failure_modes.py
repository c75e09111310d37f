"""Issue 11: user errors and bugs told apart, training that accounts for every way it ends,
seeds in any form, and the SB3 adapter's per-copy methods."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from train_helpers import ROLLOUT, write_tiny_hyperparams

from frictiongym import cli
from frictiongym.agents.sb3_loader import algorithm_class
from frictiongym.envs.make import make_vec
from frictiongym.envs.sb3_vec_env import FrictionDamperSB3VecEnv
from frictiongym.envs.scenario import Scenario
from frictiongym.train import trainer
from frictiongym.train.config import resolve_config
from frictiongym.train.run_dir import RunDir

ENV = "frictiongym/FrictionDamperIdeal-v0"


# ---------------------------------------------------------------------------- user errors vs bugs
def _numpy_internal_error(args):
    np.linspace(0.0, 1.0, num=-3)  # raises ValueError inside numpy's Python code: a bug of ours


def _own_check(args):
    raise ValueError("--thing must lie in [0, 1], got 7")


@pytest.mark.parametrize(
    "func, code, marker",
    [(_own_check, 2, "error: --thing must lie"), (_numpy_internal_error, 1, "internal error (a bug, not your input)")],
)
def test_user_errors_are_one_line_and_bugs_keep_their_traceback(monkeypatch, capsys, func, code, marker):
    parser = cli.build_parser()
    real = parser.parse_args

    def parse(argv=None):
        ns = real(argv)
        ns.func = func
        return ns

    monkeypatch.setattr(cli, "build_parser", lambda: type("P", (), {"parse_args": staticmethod(parse)})())
    assert cli.main(["simulate"]) == code
    err = capsys.readouterr().err
    assert marker in err
    assert ("Traceback" in err) == (code == 1)
    # --debug: the full traceback for any error
    assert cli.main(["--debug", "simulate"]) == 1
    assert "Traceback" in capsys.readouterr().err


# ---------------------------------------------------------------------------- training
def _config(tmp_path: Path, **hp: object):
    return resolve_config(
        "ppo",
        Scenario.from_env_id(ENV, episode_duration=0.05),
        timesteps=ROLLOUT,
        hyperparams_file=write_tiny_hyperparams(tmp_path, **hp),
        eval_freq=0,
        checkpoint_freq=0,
    )


@pytest.mark.parametrize("name", ["../escape", "a/b", "/abs", "..", ""])
def test_run_names_cannot_escape_out(tmp_path, name):
    with pytest.raises(ValueError, match="single folder name"):
        RunDir.create(tmp_path, name)


def test_a_failed_start_is_recorded_not_left_starting(tmp_path, monkeypatch):
    config = _config(tmp_path)

    def boom(*a, **k):
        raise RuntimeError("no memory for the model")

    monkeypatch.setattr(trainer, "new_model", boom)
    with pytest.raises(RuntimeError):
        trainer.train(config, out=tmp_path / "runs", name="r", quiet=True)
    status = json.loads((tmp_path / "runs" / "r" / "status.json").read_text())
    assert status["state"] == "failed" and "no memory" in status["error"]


def test_an_interrupt_while_starting_is_recorded(tmp_path, monkeypatch):
    config = _config(tmp_path)

    def interrupted(*a, **k):
        raise KeyboardInterrupt

    monkeypatch.setattr(trainer, "new_model", interrupted)
    with pytest.raises(KeyboardInterrupt):
        trainer.train(config, out=tmp_path / "runs", name="r", quiet=True)
    status = json.loads((tmp_path / "runs" / "r" / "status.json").read_text())
    assert status["state"] == "interrupted" and "starting" in status["detail"]


def test_nan_weights_fail_loudly(tmp_path, monkeypatch):
    config = _config(tmp_path)
    real_learn = algorithm_class("ppo").learn

    def poisoned(self, *a, **k):
        out = real_learn(self, *a, **k)
        import torch

        with torch.no_grad():
            next(self.policy.parameters()).fill_(float("nan"))
        return out

    monkeypatch.setattr(algorithm_class("ppo"), "learn", poisoned)
    with pytest.raises(trainer.TrainingDiverged, match="non-finite weights"):
        trainer.train(config, out=tmp_path / "runs", name="r", quiet=True)
    assert json.loads((tmp_path / "runs" / "r" / "status.json").read_text())["state"] == "diverged"


def test_resume_without_the_normalization_statistics_is_an_error(tmp_path):
    config = _config(tmp_path)
    config.checkpoint_freq = ROLLOUT
    result = trainer.train(config, out=tmp_path / "runs", name="r", quiet=True)
    run = result.run
    steps = run.last_checkpoint()
    run.checkpoint_vecnormalize(steps).unlink()
    with pytest.raises(ValueError, match="restart the statistics"):
        trainer.resume(run.path, timesteps=2 * ROLLOUT, quiet=True)


# ---------------------------------------------------------------------------- seeds and the SB3 adapter
def _episodes(seed_arg) -> np.ndarray:
    venv = make_vec(Scenario.from_env_id(ENV, obs_noise=0.1, start="random"), 3)
    obs, _ = venv.reset(seed=seed_arg)
    rows = [obs]
    for j in range(30):
        obs, r, *_ = venv.step(np.full((3, 1), np.sin(j)))
        rows.append(obs)
    return np.stack(rows)


def test_an_int_seed_and_the_list_of_copy_seeds_give_the_same_episodes():
    assert np.array_equal(_episodes(5), _episodes([5, 6, 7]))
    assert not np.array_equal(_episodes(5), _episodes(6))


def test_sb3_adapter_reproduces_with_noise_for_the_same_seed():
    def run() -> np.ndarray:
        env = FrictionDamperSB3VecEnv(2, env_id=ENV, obs_noise=0.1)
        env.seed(0)
        out = [env.reset()]
        for _ in range(10):
            out.append(env.step(np.zeros((2, 1)))[0])
        return np.stack(out)

    assert np.array_equal(run(), run())


def test_sb3_adapter_honours_indices():
    env = FrictionDamperSB3VecEnv(3, env_id=ENV)
    env.seed(0)
    env.reset()
    assert len(env.get_attr("params", indices=[0, 2])) == 2
    with pytest.raises(IndexError, match="indices must lie in"):
        env.get_attr("params", indices=[3])
    with pytest.raises(IndexError):
        env.env_method("reset", indices=[5])
    before = env.venv.states
    for _ in range(5):
        env.step(np.full((3, 1), 0.5))
    moved = env.venv.states
    ((obs, _),) = env.env_method("reset", indices=[1])
    after = env.venv.states
    assert np.array_equal(after[[0, 2]], moved[[0, 2]])  # the other copies are untouched
    assert after[1, 0] == 0.0 and before[1, 0] == 0.0  # copy 1 is back at t = 0
    # per-copy options (SB3's list form) reach only their copy
    env.set_options([{}, {}, {"frequency": 50.0}])
    env.reset()
    freqs = [p.frequency for p in env.get_attr("params")]
    assert freqs == [80.0, 80.0, 50.0]


@pytest.mark.parametrize("env_id", ["frictiongym/FrictionDamper-v0", ENV])
@pytest.mark.parametrize("model", ["lugre", "coulomb"])
def test_fallback_counters_are_in_info_and_zero_at_the_default_step(env_id, model):
    import gymnasium as gym

    env = gym.make(env_id, params={"friction_model": model})
    env.reset(seed=0)
    totals = {"newton_failures": 0, "coulomb_no_friction": 0}
    for j in range(400):
        *_, info = env.step(np.array([np.sign(np.sin(0.7 * j))], np.float32))
        for k in totals:
            assert isinstance(info[k], int) and info[k] >= 0
            totals[k] += info[k]
    assert totals == {"newton_failures": 0, "coulomb_no_friction": 0}


def test_reward_may_be_negative_but_dissipation_never_is():
    # releasing the pads right after loading them returns bristle energy to the mass: the friction
    # power (the reward) dips below zero for a step, the contact's dissipation p_dis does not
    import gymnasium as gym

    env = gym.make(ENV)
    env.reset(seed=0)
    rewards, p_dis = [], []
    for j in range(400):
        _, r, *_, info = env.step(np.array([1.0 if j % 3 else -1.0], np.float32))
        rewards.append(r)
        p_dis.append(info["p_dis"])
    assert min(p_dis) >= -1e-12
    assert min(rewards) < 0.0
