"""The envs of a scenario: the single env and the native vector env built from a :class:`Scenario`.

The scenario (:mod:`.scenario`) is a description and knows no env; the envs import it and
consume it. These two builders sit above both, so that no import goes back from the scenario
to the envs::

    from frictiongym.envs.make import make_env, make_vec
    env = make_env(scenario)            # FrictionDamperEnv
    venv = make_vec(scenario, 256)      # FrictionDamperVectorEnv, one parallel kernel call per step

Both are what ``gym.make(id, **scenario.env_kwargs())`` and ``gym.make_vec(id, num_envs=n,
vectorization_mode="vector_entry_point", **scenario.env_kwargs())`` build (without the wrappers
and the ``spec`` that Gymnasium adds), and realize the same episodes for the same seeds
(``tests/test_same_realization.py``).
"""

from __future__ import annotations

from typing import Any

from .friction_damper import FrictionDamperEnv
from .scenario import Scenario
from .vector import FrictionDamperVectorEnv

__all__ = ["make_env", "make_vec"]


def _check(scenario: Any) -> Scenario:
    if not isinstance(scenario, Scenario):
        raise TypeError(f"scenario must be a frictiongym Scenario, got {type(scenario).__name__}")
    return scenario


def make_env(scenario: Scenario, render_mode: str | None = None) -> FrictionDamperEnv:
    """The single env of ``scenario`` (``render_mode``: None, ``"rgb_array"`` or ``"human"``)."""
    return FrictionDamperEnv(render_mode=render_mode, scenario=_check(scenario))


def make_vec(scenario: Scenario, num_envs: int, **kwargs: Any) -> FrictionDamperVectorEnv:
    """The native vector env of ``num_envs`` copies of ``scenario`` (an integer >= 1); ``kwargs``:
    ``autoreset_mode`` (``"NextStep"`` or ``"SameStep"``) and ``max_episode_steps`` (>= 1), never a
    scenario field."""
    return FrictionDamperVectorEnv(num_envs=num_envs, scenario=_check(scenario), **kwargs)
