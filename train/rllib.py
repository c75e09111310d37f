"""Training the damper env with RLlib's PPO (the ``rllib`` extra).

:func:`register_scenario_env` registers a :class:`~frictiongym.envs.scenario.Scenario` under a
name with ``ray.tune.registry.register_env``; the env creator rebuilds the scenario from plain
data (``env_config["scenario"]``, a :meth:`Scenario.to_dict`), so the env is made the same way
on every env runner of a cluster. :func:`ppo_config` is an RLlib ``PPOConfig`` for it and
:func:`train_ppo` a few iterations of it::

    from frictiongym.envs.scenario import Scenario
    from frictiongym.train.rllib import train_ppo

    results = train_ppo(Scenario.from_env_id("frictiongym/FrictionDamperIdeal-v0"), iterations=10)

Each env runner steps the package's native vector env (``Scenario.make_vec``: all copies in
one numba call) through RLlib's ``gym_env_vectorize_mode="vector_entry_point"``; with
``native_vector=False`` RLlib wraps single envs in its ``gymnasium.vector.SyncVectorEnv``.

``ray[rllib]`` 2.60/2.61 pins ``gymnasium==1.2.2``: install this extra in a virtual
environment of its own (``.ci/run`` does), not next to the ``train`` extra's gymnasium 1.4.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from ..envs.make import make_env as scenario_env
from ..envs.make import make_vec as scenario_vec
from ..envs.scenario import Scenario

#: Default name the scenario's env is registered under.
ENV_NAME = "frictiongym-scenario"


def make_env(env_config: Mapping[str, Any]) -> Any:
    """The RLlib env creator of ``env_config["scenario"]`` (a Scenario dict): the native vector
    env of ``env_config["num_envs"]`` copies when RLlib asks for a vector env (its
    ``vector_entry_point`` mode passes ``num_envs``), else the single env."""
    import frictiongym  # noqa: F401  (the package import registers the gymnasium ids on the env runner)

    scenario = Scenario.from_dict(dict(env_config["scenario"]))
    if "num_envs" in env_config:
        return scenario_vec(scenario, int(env_config["num_envs"]))
    return scenario_env(scenario)


def register_scenario_env(name: str = ENV_NAME) -> str:
    """Register :func:`make_env` with Ray Tune's registry under ``name``; returns ``name``."""
    from ray.tune.registry import register_env

    register_env(name, make_env)
    return name


def ppo_config(
    scenario: Scenario,
    num_env_runners: int = 0,
    num_envs_per_env_runner: int = 4,
    rollout_fragment_length: int = 64,
    train_batch_size: int | None = None,
    minibatch_size: int = 128,
    num_epochs: int = 2,
    lr: float = 1e-3,
    gamma: float = 0.98,
    hidden: tuple[int, ...] = (64, 64),
    seed: int = 0,
    native_vector: bool = True,
) -> Any:
    """An RLlib ``PPOConfig`` (new API stack, torch) on ``scenario``. One iteration collects
    ``train_batch_size`` env steps (default: ``num_envs_per_env_runner * rollout_fragment_length``
    per runner, the local one when ``num_env_runners`` is 0). ``native_vector``: the env
    runners step the native vector env (else RLlib's SyncVectorEnv of single envs)."""
    from ray.rllib.algorithms.ppo import PPOConfig

    name = register_scenario_env()
    runners = max(1, num_env_runners)
    batch = train_batch_size or runners * num_envs_per_env_runner * rollout_fragment_length
    return (
        PPOConfig()
        .environment(name, env_config={"scenario": scenario.to_dict()})
        .framework("torch")
        .env_runners(
            num_env_runners=num_env_runners,
            num_envs_per_env_runner=num_envs_per_env_runner,
            rollout_fragment_length=rollout_fragment_length,
            gym_env_vectorize_mode="vector_entry_point" if native_vector else "sync",
        )
        .training(
            train_batch_size_per_learner=batch,
            minibatch_size=min(minibatch_size, batch),
            num_epochs=num_epochs,
            lr=lr,
            gamma=gamma,
        )
        .rl_module(model_config={"fcnet_hiddens": list(hidden)})
        .debugging(seed=seed)
    )


def train_ppo(scenario: Scenario, iterations: int = 1, **kwargs: Any) -> list[dict[str, Any]]:
    """Build RLlib PPO on ``scenario`` (:func:`ppo_config` ``kwargs``), run ``iterations``
    training iterations and stop it; returns the result dict of each iteration."""
    if iterations < 1:
        raise ValueError(f"iterations must be >= 1, got {iterations}")
    algo = ppo_config(scenario, **kwargs).build_algo()
    try:
        return [algo.train() for _ in range(iterations)]
    finally:
        algo.stop()
