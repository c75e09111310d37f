"""Registration of the Gymnasium ids (called by ``import frictiongym``).

Each id is a preset of :class:`~frictiongym.envs.scenario.Scenario` keywords. No id registers a
``max_episode_steps``: the episode length is the scenario's ``episode_duration`` (0.25 s by
default), which the env truncates itself, so ``gym.make(id, episode_duration=1.0)`` gives 1 s
episodes on every id. (``gym.make(id, max_episode_steps=N)`` still adds Gymnasium's TimeLimit.)
Every made env's ``spec.max_episode_steps`` is nevertheless its resolved scenario's episode length
(the envs' ``spec`` setters fill it in), for ``TimeAwareObservation`` and the libraries that read it.
"""

from __future__ import annotations

from typing import Any

from gymnasium.envs.registration import register, registry

ENTRY_POINT = "frictiongym.envs.friction_damper:FrictionDamperEnv"
VECTOR_ENTRY_POINT = "frictiongym.envs.vector:FrictionDamperVectorEnv"

#: id -> the scenario keywords it stands for.
ENV_KWARGS: dict[str, dict[str, Any]] = {
    "frictiongym/FrictionDamper-v0": {"preset": "paper"},
    "frictiongym/FrictionDamperIdeal-v0": {"preset": "ideal"},
    "frictiongym/FrictionDamperRandom-v0": {"preset": "ideal", "randomize": True},
}
ENV_IDS = tuple(ENV_KWARGS)


def register_envs() -> None:
    """Register every id (idempotent)."""
    for env_id, kwargs in ENV_KWARGS.items():
        if env_id not in registry:
            register(id=env_id, entry_point=ENTRY_POINT, vector_entry_point=VECTOR_ENTRY_POINT, kwargs=dict(kwargs))


def preset_env_id(preset: str) -> str:
    """The id registered for ``preset`` alone (``"paper"`` or ``"ideal"``): the id a scenario
    file without ``env_id`` trains under (it keys the zoo hyperparameter files)."""
    for env_id, kwargs in ENV_KWARGS.items():
        if kwargs == {"preset": preset}:
            return env_id
    raise ValueError(f"no frictiongym id has preset {preset!r}; the presets are paper, ideal")


def registered_kwargs(env_id: str) -> dict[str, Any]:
    """The scenario keywords of a frictiongym id; ValueError listing the ids for any other."""
    if not isinstance(env_id, str):
        raise TypeError(f"env id must be a str, got {type(env_id).__name__} {env_id!r}")
    name = env_id.split(":", 1)[1] if env_id.startswith("frictiongym:") else env_id
    if name not in ENV_KWARGS:
        raise ValueError(f"unknown env id {env_id!r}; the frictiongym ids are {', '.join(ENV_IDS)}")
    return dict(ENV_KWARGS[name])
