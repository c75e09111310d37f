"""RLlib PPO on a Scenario (the ``rllib`` extra, in a venv of its own: ray[rllib] pins gymnasium 1.2.2)."""

from __future__ import annotations

import importlib.util

import pytest

from frictiongym.envs.scenario import Scenario


def _rllib_missing() -> str | None:
    """Why RLlib cannot run here (None: it can). Probed by importing it: ``ray[tune]`` installs
    ``ray.rllib`` but not its own dependencies (``tree``, i.e. dm-tree), so a spec lookup is not
    enough."""
    if importlib.util.find_spec("ray") is None:
        return "needs ray[rllib] (ray is not installed)"
    try:
        import ray.rllib  # noqa: F401
    except ImportError as exc:  # e.g. No module named 'tree'
        return f"needs ray[rllib]: importing ray.rllib fails ({exc})"
    return None


_MISSING = _rllib_missing()
pytestmark = [pytest.mark.rllib, pytest.mark.skipif(_MISSING is not None, reason=_MISSING or "")]


@pytest.fixture()
def local_ray():
    import ray

    ray.init(num_cpus=1, include_dashboard=False, log_to_driver=False)
    yield
    ray.shutdown()


def test_registered_env_is_the_scenarios_env() -> None:
    from frictiongym.train.rllib import make_env

    scenario = Scenario.from_env_id("frictiongym/FrictionDamperIdeal-v0", params={"frequency": 60.0})
    env = make_env({"scenario": scenario.to_dict()})
    obs, _ = env.reset(seed=0)
    assert env.observation_space.contains(obs)
    assert env.unwrapped.scenario.key == scenario.key
    venv = make_env({"scenario": scenario.to_dict(), "num_envs": 3})  # RLlib's vector_entry_point call
    assert venv.num_envs == 3 and venv.metadata["autoreset_mode"].name == "NEXT_STEP"


@pytest.mark.parametrize("native_vector", [True, False], ids=["native-vector-env", "sync-vector-env"])
def test_one_tiny_rllib_ppo_iteration(local_ray: None, native_vector: bool) -> None:
    """One iteration of 256 env steps (4 copies x 64) on the local env runner."""
    from frictiongym.train.rllib import train_ppo

    scenario = Scenario.from_env_id("frictiongym/FrictionDamperIdeal-v0", episode_duration=0.02)
    (result,) = train_ppo(
        scenario,
        iterations=1,
        num_envs_per_env_runner=4,
        rollout_fragment_length=64,
        hidden=(16,),
        native_vector=native_vector,
    )
    steps = result["env_runners"]["num_env_steps_sampled_lifetime"]
    assert steps >= 256
    assert result["env_runners"]["num_episodes_lifetime"] >= 4  # 40-step episodes: one done per copy
    assert "learners" in result
