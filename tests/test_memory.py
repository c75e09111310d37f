"""Memory for the policy (issue 14): frame stacking (rl-zoo ``frame_stack``) and sb3-contrib's
RecurrentPPO (``ppo_lstm``) train, resume exactly, and evaluate on what they were trained on."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("stable_baselines3")
pytest.importorskip("sb3_contrib")
torch = pytest.importorskip("torch")

from stable_baselines3.common.vec_env import VecFrameStack  # noqa: E402
from train_helpers import ROLLOUT, TINY_PPO, cut_at_first_checkpoint, write_tiny_hyperparams  # noqa: E402

from frictiongym.agents.frame_stack import stack_observations  # noqa: E402
from frictiongym.agents.registry import make_agent  # noqa: E402
from frictiongym.envs.rollout import run_episodes  # noqa: E402
from frictiongym.envs.sb3_vec_env import FrictionDamperSB3VecEnv  # noqa: E402
from frictiongym.envs.scenario import Scenario  # noqa: E402
from frictiongym.train import callbacks, trainer  # noqa: E402
from frictiongym.train.config import resolve_config  # noqa: E402

ENV = "frictiongym/FrictionDamperIdeal-v0"
SHORT = {"episode_duration": 0.01}  # 20 control steps: episode ends inside every test


def test_stacking_equals_sb3_vec_frame_stack_across_episode_ends() -> None:
    n_stack = 3
    base = FrictionDamperSB3VecEnv(3, scenario=Scenario.from_env_id(ENV, **SHORT))
    stacked = VecFrameStack(base, n_stack)
    stacked.seed(5)
    ref = stacked.reset()
    mine = stack_observations(base.venv._core.obs.copy(), None, np.ones(3, bool), n_stack)
    np.testing.assert_array_equal(mine, ref)
    rng = np.random.default_rng(0)
    ends = 0
    for _ in range(45):  # two episode ends per copy
        ref, _, dones, _ = stacked.step(rng.uniform(-1, 1, (3, 1)).astype(np.float32))
        # the inner observation after the step is the reset one where an episode ended
        mine = stack_observations(base.venv._last_obs, mine, dones, n_stack)
        np.testing.assert_array_equal(mine, ref)
        ends += int(dones.sum())
    assert ends == 6


def _config(tmp_path: Path, algo: str, timesteps: int, **extra: object):
    changes: dict[str, object] = {}
    if algo == "ppo_lstm":
        changes = {"policy": "MlpLstmPolicy", "policy_kwargs": "dict(net_arch=[16], lstm_hidden_size=8)"}
    hp = write_tiny_hyperparams(tmp_path, **changes)
    kw: dict[str, object] = {"eval_freq": ROLLOUT, "eval_episodes": 2, "checkpoint_freq": ROLLOUT, **extra}
    return resolve_config(
        algo, Scenario.from_env_id(ENV, **SHORT), timesteps=timesteps, seed=3, hyperparams_file=hp, **kw
    )


CASES = [("ppo", {"frame_stack": 3}), ("ppo_lstm", {}), ("ppo_lstm", {"frame_stack": 2})]


@pytest.mark.slow
@pytest.mark.parametrize(("algo", "extra"), CASES, ids=["ppo-stack3", "ppo_lstm", "ppo_lstm-stack2"])
def test_memory_policies_resume_exactly_and_reload_for_evaluation(tmp_path: Path, algo: str, extra: dict) -> None:
    config = _config(tmp_path, algo, 3 * ROLLOUT, **extra)
    assert config.frame_stack == extra.get("frame_stack", 1)
    full = trainer.train(config, out=tmp_path, name="full", quiet=True)
    assert full.model.observation_space.shape == (7 * config.frame_stack,)
    # exact resume from the first checkpoint (the stacked frames and LSTM states travel along)
    cut = cut_at_first_checkpoint(full.run.path, tmp_path / "cut")
    resumed = trainer.resume(cut, quiet=True)
    for (k, va), (_, vb) in zip(
        full.model.policy.state_dict().items(), resumed.model.policy.state_dict().items(), strict=True
    ):
        assert torch.equal(va, vb), k
    # the run folder reloads as an agent (algorithm, statistics and stacking read from config.yaml)
    agent = make_agent(f"sb3:{full.run.path}", config.scenario)
    assert agent.name == algo and agent.frame_stack == config.frame_stack and agent.obs_dim == 7
    # and reproduces the held-out evaluation that training logged last
    steps = config.scenario.episode_steps
    venv = callbacks.eval_vector_env(config, config.eval_episodes)
    seeds = [config.eval_seed + i for i in range(config.eval_episodes)]
    res = run_episodes(venv, lambda o, s, e: agent.predict(o, s, e, deterministic=True), steps, steps // 2, seeds)
    assert float(np.mean(res.p_dis)) == pytest.approx(full.evaluations[-1]["p_dis_mean_w"], rel=1e-6)


def test_cli_frame_stack_and_algo_reach_the_config(tmp_path: Path) -> None:
    from frictiongym.cli import build_parser
    from frictiongym.cli.commands.train import config_from_args

    hp = write_tiny_hyperparams(tmp_path)
    args = build_parser().parse_args(["train", "--algo", "ppo_lstm", "--frame-stack", "4", "--hyperparams", str(hp)])
    config = config_from_args(args, args.algo, args.env)
    assert (config.algo, config.frame_stack, config.n_envs) == ("ppo_lstm", 4, TINY_PPO["n_envs"])
    bad = build_parser().parse_args(["train", "--frame-stack", "0", "--hyperparams", str(hp)])
    with pytest.raises(ValueError, match="--frame-stack"):
        config_from_args(bad, bad.algo, bad.env)
    huge = build_parser().parse_args(["train", "--frame-stack", "1e9", "--hyperparams", str(hp)])
    with pytest.raises(ValueError, match=r"frame_stack must lie in \[1, 100\], got 1000000000"):
        config_from_args(huge, huge.algo, huge.env)
