"""Issue 24's attacks, each asserting what the answer names (the field, the file, the flag)."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from frictiongym.envs.scenario import Scenario

import frictiongym

IDEAL = frictiongym.ENV_IDS[1]


# ---------------------------------------------------------------------- actions
def test_vector_env_refuses_a_misshapen_action_instead_of_reshaping_it() -> None:
    venv = Scenario.from_env_id(IDEAL).make_vec(4)
    venv.reset(seed=0)
    with pytest.raises(ValueError, match=r"shape \(4, 1\) or \(4,\), got \(2, 2\)"):
        venv.step(np.zeros((2, 2)))
    venv.step(np.zeros(4))  # (n,) is the batch of a 1-d action, accepted
    venv.step(np.zeros((4, 1)))


def test_complex_actions_are_refused_not_taken_as_their_real_part() -> None:
    venv = Scenario.from_env_id(IDEAL).make_vec(2)
    venv.reset(seed=0)
    with pytest.raises(ValueError, match="real"):
        venv.step(np.array([[0.5 + 1j], [0.0]]))
    env = gym.make(IDEAL)
    env.reset(seed=0)
    with pytest.raises(ValueError, match="real"):
        env.step(np.array([0.5 + 1j]))
    with pytest.raises(ValueError, match="real"):
        env.step(0.5 + 1j)
