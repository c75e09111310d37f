"""Loading the models other tools produce (issue 12, "Loading any model the ecosystem produces"):
frictiongym run folders, rl-zoo3 run folders (a real one, trained here on a tiny budget), the SB3
docs' ``vec_normalize.pkl``, ``--vecnormalize``, ``sb3:PATH``, and the one-line refusals."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
import yaml

from frictiongym.envs.scenario import Scenario

pytest.importorskip("stable_baselines3")

import frictiongym  # noqa: E402,F401
from frictiongym.agents.registry import make_agent  # noqa: E402
from frictiongym.agents.sb3_loader import zoo_env_name  # noqa: E402
from frictiongym.cli import main  # noqa: E402

pytestmark = pytest.mark.slow  # trains and loads models

IDEAL = "frictiongym/FrictionDamperIdeal-v0"
ZOO_NAME = "frictiongym-FrictionDamperIdeal-v0"


@pytest.fixture
def eval_flags(tiny_eval_flags: list[str]) -> list[str]:
    """``frictiongym eval``'s smallest protocol on the ideal id, without cache or figures."""
    return [*tiny_eval_flags, "--no-cache", "--no-figures", "--env", IDEAL]


def _model_and_stats(seed: int = 0):
    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

    venv = VecNormalize(DummyVecEnv([lambda: gym.make(IDEAL)]), norm_obs=True, norm_reward=True, clip_obs=5.0)
    rng = np.random.default_rng(seed)
    venv.obs_rms.mean = rng.normal(size=7)
    venv.obs_rms.var = rng.uniform(0.1, 4.0, size=7)
    return PPO("MlpPolicy", venv, n_steps=64, batch_size=32, seed=seed, device="cpu"), venv


def _actions(agent, venv, model) -> tuple[np.ndarray, np.ndarray]:
    obs = np.random.default_rng(5).uniform(-2, 2, size=(6, 7)).astype(np.float32)
    expected, _ = model.predict(venv.normalize_obs(obs), deterministic=True)
    return agent.predict(obs, deterministic=True)[0], np.clip(expected, -1, 1)


def test_zoo_env_name_matches_huggingface_sb3() -> None:
    assert zoo_env_name(IDEAL) == ZOO_NAME
    assert zoo_env_name(f"frictiongym:{IDEAL}") == ZOO_NAME
    naming = pytest.importorskip("huggingface_sb3")
    assert str(naming.EnvironmentName(IDEAL)) == ZOO_NAME


def test_sb3_docs_layout_finds_vec_normalize_pkl(tmp_path: Path) -> None:
    model, venv = _model_and_stats()
    model.save(tmp_path / "ppo_damper")  # the SB3 docs: model.save("..."), env.save("vec_normalize.pkl")
    venv.save(str(tmp_path / "vec_normalize.pkl"))
    agent = make_agent(f"ppo:{tmp_path / 'ppo_damper.zip'}")
    assert agent.stats_path == tmp_path / "vec_normalize.pkl" and agent.warning is None
    got, want = _actions(agent, venv, model)
    np.testing.assert_array_equal(got, want)
    # the algorithm from the zip itself
    assert make_agent(f"sb3:{tmp_path / 'ppo_damper.zip'}").algo == "ppo"
    # without statistics and without a config: evaluated raw, with a warning that says so
    (tmp_path / "vec_normalize.pkl").unlink()
    bare = make_agent(f"ppo:{tmp_path / 'ppo_damper.zip'}")
    assert bare.stats_path is None and "no VecNormalize statistics" in (bare.warning or "")
    # --vecnormalize (the API's vecnormalize=) names them explicitly
    venv.save(str(tmp_path / "elsewhere.pkl"))
    named = make_agent(f"ppo:{tmp_path / 'ppo_damper.zip'}", vecnormalize=str(tmp_path / "elsewhere.pkl"))
    np.testing.assert_array_equal(*_actions(named, venv, model))


def test_frictiongym_config_gives_algorithm_actuator_and_needs_statistics(tmp_path: Path) -> None:
    model, venv = _model_and_stats()
    run = tmp_path / "run"
    run.mkdir()
    model.save(run / "model.zip")
    venv.save(str(run / "vecnormalize.pkl"))
    (run / "config.yaml").write_text(
        yaml.safe_dump(
            {"algo": "ppo", "env_id": IDEAL, "env_kwargs": {}, "normalize": {"norm_obs": True, "norm_reward": True}}
        )
    )
    agent = make_agent(f"sb3:{run}", Scenario.from_env_id("frictiongym/FrictionDamperIdeal-v0"))
    assert agent.algo == "ppo" and agent.actuator == "ideal" and agent.source.layout == "frictiongym"
    np.testing.assert_array_equal(*_actions(agent, venv, model))
    with pytest.raises(ValueError, match=r"trained with ppo .*use ppo:") as info:
        make_agent(f"sac:{run}")
    assert "\n" not in str(info.value)
    with pytest.raises(ValueError, match="ideal actuator, newtons.*piezo stacks, volts"):
        make_agent(f"ppo:{run}", Scenario.from_env_id("frictiongym/FrictionDamper-v0"))
    (run / "vecnormalize.pkl").unlink()
    with pytest.raises(ValueError, match="normalized its observations .* --vecnormalize PATH"):
        make_agent(f"ppo:{run}")


def test_sb3_prefix_reads_the_algorithm_from_a_bare_zip(tmp_path: Path) -> None:
    from stable_baselines3 import A2C, SAC

    A2C("MlpPolicy", IDEAL, device="cpu").save(tmp_path / "a2c.zip")
    SAC("MlpPolicy", IDEAL, buffer_size=100, device="cpu").save(tmp_path / "sac.zip")
    assert make_agent(f"sb3:{tmp_path / 'a2c.zip'}").algo == "a2c"
    assert make_agent(f"sb3:{tmp_path / 'sac.zip'}").algo == "sac"


def test_cli_warns_on_stderr_for_a_bare_zip_without_statistics(tmp_path: Path, capsys, eval_flags) -> None:
    model, _ = _model_and_stats()
    model.save(tmp_path / "bare.zip")
    assert main(["eval", *eval_flags, "--agents", f"ppo:{tmp_path / 'bare.zip'}", "--out", str(tmp_path / "out")]) == 0
    captured = capsys.readouterr()
    warnings = [line for line in captured.err.splitlines() if "warning" in line]
    assert len(warnings) == 1 and "no VecNormalize statistics found for bare.zip" in warnings[0]
    assert "note [" in captured.out and "--vecnormalize" in captured.out  # and in the table's notes


def test_discrete_action_model_is_refused(tmp_path: Path) -> None:
    from stable_baselines3 import PPO

    PPO("MlpPolicy", "CartPole-v1", n_steps=64, batch_size=32, device="cpu").save(tmp_path / "cartpole.zip")
    with pytest.raises(ValueError, match=r"action space is Discrete\(2\)") as info:
        make_agent(f"ppo:{tmp_path / 'cartpole.zip'}")
    assert "\n" not in str(info.value)


# ---------------------------------------------------------------------------- a real rl-zoo3 run
@pytest.fixture(scope="module")
def zoo_run(tmp_path_factory: pytest.TempPathFactory) -> Path:
    pytest.importorskip("rl_zoo3")
    from frictiongym.train.config import packaged_hyperparams_path

    logs = tmp_path_factory.mktemp("zoo") / "logs"
    cmd = [
        sys.executable,
        "-m",
        "rl_zoo3.train",
        "--algo",
        "ppo",
        "--env",
        IDEAL,
        "--gym-packages",
        "frictiongym",
        "--conf-file",
        str(packaged_hyperparams_path("ppo")),
        "-n",
        "128",
        "--hyperparams",
        "n_envs:2",
        "n_steps:64",
        "batch_size:64",
        "n_epochs:1",
        "--eval-freq",
        "-1",
        "-f",
        str(logs),
        "--seed",
        "0",
    ]
    env = {**os.environ, "OMP_NUM_THREADS": "1"}
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=600, env=env, cwd=logs.parent)
    assert proc.returncode == 0, proc.stderr[-2000:]
    run = logs / "ppo" / f"{ZOO_NAME}_1"
    assert (run / f"{ZOO_NAME}.zip").is_file() and (run / ZOO_NAME / "vecnormalize.pkl").is_file()
    return run


def test_zoo_run_folder_loads_with_its_statistics(zoo_run: Path) -> None:
    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import VecNormalize

    stats = zoo_run / ZOO_NAME / "vecnormalize.pkl"
    with open(stats, "rb") as fh:
        import pickle

        vn: VecNormalize = pickle.load(fh)
    model = PPO.load(zoo_run / f"{ZOO_NAME}.zip", device="cpu")
    for spec in (
        f"sb3:{zoo_run}",
        f"ppo:{zoo_run}",
        f"ppo:{zoo_run / (ZOO_NAME + '.zip')}",
        f"sb3:{zoo_run / ZOO_NAME}",
    ):
        agent = make_agent(spec, Scenario.from_env_id("frictiongym/FrictionDamperIdeal-v0"))
        assert agent.stats_path == stats and agent.source.layout == "rl-zoo3" and agent.algo == "ppo", spec
        assert agent.env_id == IDEAL and agent.actuator == "ideal" and agent.warning is None
        np.testing.assert_array_equal(*_actions(agent, vn, model))
    with pytest.raises(ValueError, match="cannot act in a scenario with the piezo stacks"):
        make_agent(f"sb3:{zoo_run}", Scenario.from_env_id("frictiongym/FrictionDamper-v0"))


def test_zoo_run_without_statistics_is_refused_and_vecnormalize_rescues_it(
    zoo_run: Path, tmp_path: Path, capsys, eval_flags: list[str]
) -> None:
    run = tmp_path / zoo_run.name
    shutil.copytree(zoo_run, run)
    moved = tmp_path / "stats.pkl"
    (run / ZOO_NAME / "vecnormalize.pkl").rename(moved)
    out = tmp_path / "out"
    assert main(["eval", *eval_flags, "--agents", f"sb3:{run}", "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "normalized its observations" in err and "--vecnormalize" in err, err
    assert (
        main(
            [
                "eval",
                *eval_flags,
                "--agents",
                "constant:50",
                f"sb3:{run}",
                "--out",
                str(out),
                "--vecnormalize",
                str(moved),
            ]
        )
        == 0
    )
    printed = capsys.readouterr().out
    assert f"sb3:{run}" in printed
    assert main(["eval", *eval_flags, "--agents", "constant:50", "--out", str(out), "--vecnormalize", str(moved)]) == 2
    assert "exactly one trained model" in capsys.readouterr().err
