"""Substep-resolution traces (issue 12, figures): the replay of the traced copies agrees with the
control-rate samples of the rollout to round-off, on both friction models."""

from __future__ import annotations

import numpy as np
import pytest

from frictiongym.envs.make import make_vec
from frictiongym.envs.rollout import run_episodes
from frictiongym.envs.scenario import Scenario


def _policy(obs: np.ndarray, state: object, start: np.ndarray) -> tuple[np.ndarray, object]:
    # a command that moves every step and saturates at times: stick-slip corners inside the steps
    k = 0 if state is None else int(state)
    return np.full((obs.shape[0], 1), 1.3 * np.sin(0.37 * k), np.float32), k + 1


@pytest.mark.parametrize("model", ["lugre", "coulomb"])
def test_substep_replay_meets_the_control_rate_samples(model: str) -> None:
    scenario = Scenario.from_env_id(
        "frictiongym/FrictionDamper-v0", params={"friction_model": model}, episode_duration=0.05
    )
    venv = make_vec(scenario, 3)
    steps, n_sub = scenario.episode_steps, scenario.n_sub
    res = run_episodes(venv, _policy, steps, steps // 2, seeds=[4, 5, 6], trace_rows=[0, 2])
    sub, tr = res.substeps, res.trace
    assert set(sub) == {"time", "x", "v", "f_fric", "f_n", "f_exc"}
    assert sub["x"].shape == (steps * n_sub, 2)
    ends = slice(n_sub - 1, None, n_sub)  # the last substep of every control step
    np.testing.assert_allclose(sub["time"][ends], tr["time"], rtol=0, atol=1e-12)
    np.testing.assert_allclose(sub["x"][ends], tr["x"], rtol=1e-9, atol=1e-15)
    np.testing.assert_allclose(sub["v"][ends], tr["v"], rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(sub["f_fric"][ends], tr["f_fric"], rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(sub["f_n"][ends], tr["f_n"], rtol=1e-9, atol=1e-9)
    # the substeps in between really add information (not a repeated control-rate sample)
    assert np.abs(np.diff(sub["x"][:, 0])).min() < np.abs(np.diff(tr["x"][:, 0])).max()
    assert len(np.unique(sub["f_fric"][:, 0])) > len(np.unique(tr["f_fric"][:, 0]))
    # the excitation at the substep midpoints is the scenario's harmonic force
    p = scenario.params
    assert np.abs(sub["f_exc"]).max() <= p.amplitude * (1 + 1e-12)


def test_untraced_rollouts_carry_no_substeps() -> None:
    scenario = Scenario.from_env_id("frictiongym/FrictionDamperIdeal-v0", episode_duration=0.01)
    res = run_episodes(make_vec(scenario, 2), _policy, scenario.episode_steps, 5, seeds=[0, 1])
    assert res.substeps == {} and res.trace == {}


def test_substep_replay_follows_a_sampled_excitation() -> None:
    scenario = Scenario.from_env_id(
        "frictiongym/FrictionDamperIdeal-v0",
        episode_duration=0.05,
        excitation={"kind": "band", "centre": 45.0, "bandwidth": 20.0, "rms": 40.0},
    )
    steps, n_sub = scenario.episode_steps, scenario.n_sub
    res = run_episodes(make_vec(scenario, 2), _policy, steps, steps // 2, seeds=[1, 2], trace_rows=[1])
    sub, tr = res.substeps, res.trace
    ends = slice(n_sub - 1, None, n_sub)
    np.testing.assert_allclose(sub["x"][ends], tr["x"], rtol=1e-9, atol=1e-15)
    np.testing.assert_allclose(sub["v"][ends], tr["v"], rtol=1e-9, atol=1e-12)
    # the substep excitation interpolates the control-rate samples linearly (midpoints)
    f_end = tr["f_exc"][:, 0]
    f_mid_last = sub["f_exc"][ends, 0]  # midpoint of the last substep: 1/(2 n_sub) before the end
    f_start = np.concatenate([[sub["f_exc"][0, 0]], f_end[:-1]])
    np.testing.assert_allclose(f_mid_last[1:], (f_end - (f_end - f_start) / (2 * n_sub))[1:], rtol=1e-9, atol=1e-9)
