"""benchmarks/action_saturation.py measures the command over the shared rollout's trace.

A constant command at the top of the range lies within every distance of a bound at every step, one
at the middle of the range within none, and the step count is the measured window of each episode.
"""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

from frictiongym.envs.scenario import Scenario

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))

import action_saturation  # noqa: E402

ENV_ID = "frictiongym/FrictionDamperIdeal-v0"


@pytest.mark.parametrize(("where", "near", "bin_"), [(1.0, 1.0, 9), (0.55, 0.0, 5)])
def test_a_constant_command_lies_where_it_was_set(where: float, near: float, bin_: int) -> None:
    sc = Scenario.from_env_id(ENV_ID)
    lo, hi = sc.params.u_min, sc.params.u_max
    r = action_saturation.measure(f"constant:{lo + where * (hi - lo)!r}", ENV_ID, episodes=2, skip=50)
    steps = 2 * (sc.episode_steps - 50)
    assert r["steps"] == steps
    assert set(r["near_bound"].values()) == {near}  # type: ignore[union-attr]
    assert r["histogram"][bin_] == steps  # type: ignore[index]
    assert r["p_dis_steady_w"] > 0


def test_a_skip_past_the_episode_is_refused() -> None:
    with pytest.raises(ValueError, match="--skip"):
        action_saturation.measure("constant:0", ENV_ID, episodes=1, skip=10**6)
