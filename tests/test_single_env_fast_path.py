"""The single env's step is one kernel call on a row buffer (:func:`~frictiongym.envs.step_kernel.env_step_one`):
the step core's named arrays are views of that buffer, it survives pickling, and the one-call step
reports what the batched path reports, bit for bit, for the tone and for the families without one."""

from __future__ import annotations

import math
import pickle

import numpy as np
import pytest

from frictiongym.envs.friction_damper import FrictionDamperEnv
from frictiongym.envs.info_schema import (
    I_U_CMD,
    INFO_FIELDS,
    LEDGER_FIELDS,
    N_INFO,
    N_LEDGER,
    ledger_row_dict,
    step_info_dict,
)
from frictiongym.envs.step_core import StepCore
from frictiongym.envs.step_kernel import ROW_DIVISOR, ROW_INFO, ROW_LEDGER, ROW_P, ROW_S, ROW_SCALE

#: inside, beyond and at the bounds of [-1, 1]: saturation and its flag on both paths
ACTIONS = [0.3, -1.4, 1.0, 2.0, -0.2, -1.0, 0.7, 5.0]
BAND = {"kind": "band", "centre": 45.0, "bandwidth": 20.0, "rms": 40.0}


def test_step_info_dict_is_the_info_row_and_the_ledger_row() -> None:
    row = [float(j) + 0.5 for j in range(N_INFO + N_LEDGER)]
    row[8] = 0.0  # action_saturated False; the counts are 10.5 -> 10 and 11.5 -> 11
    info = step_info_dict(row)
    ref = {f.name: f.kind(row[j]) for j, f in enumerate(INFO_FIELDS)}
    assert info == {**ref, "ledger": ledger_row_dict(row[N_INFO:])}
    assert list(info) == [f.name for f in INFO_FIELDS] + ["ledger"]
    assert list(info["ledger"]) == [f.name for f in LEDGER_FIELDS]
    for field in INFO_FIELDS:
        assert type(info[field.name]) is field.kind, field.name
    assert info["action_saturated"] is False and step_info_dict([1.0] * (N_INFO + N_LEDGER))["action_saturated"] is True


def test_named_arrays_are_views_of_one_buffer_in_the_row_layout() -> None:
    env = FrictionDamperEnv(obs_frequency=True, full_state=True)
    env.reset(seed=1)
    core = env._core
    buf = core._buf
    n_obs = core.obs.shape[1]
    for name, start, width in [
        ("p", ROW_P, ROW_S - ROW_P),
        ("s", ROW_S, core.s.shape[1]),
        ("info", ROW_INFO, ROW_LEDGER - ROW_INFO),
        ("ledger", ROW_LEDGER, ROW_DIVISOR - ROW_LEDGER),
        ("scale", ROW_SCALE, n_obs),
    ]:
        arr = getattr(core, name)
        assert arr.flags.c_contiguous and arr.base is not None, name
        np.testing.assert_array_equal(arr[0], buf[start : start + width], err_msg=name)
        assert np.shares_memory(arr, buf), name
    assert core.divisor[0] == buf[ROW_DIVISOR] == 1.0
    # a step writes through: the state row moved, the info row holds this step's command
    before = core.s[0].copy()
    info = env.step(np.array([0.5], np.float32))[4]
    assert not np.array_equal(core.s[0], before)
    assert buf[ROW_INFO + I_U_CMD] == info["u_cmd"] == 100.0  # 0.5 of [-200, 200] V


def test_a_many_row_core_keeps_contiguous_blocks() -> None:
    env = FrictionDamperEnv()
    core = StepCore(env.scenario, 5)
    for name in ("p", "s", "out", "info", "ledger", "scale"):
        arr = getattr(core, name)
        assert arr.shape[0] == 5 and arr.flags.c_contiguous and np.shares_memory(arr, core._buf), name
    assert core.divisor.shape == (5,) and (core.divisor == 1.0).all()
    assert (core.p == env.scenario.params.to_array()).all()


def test_a_many_row_core_gives_each_rows_info_as_the_sb3_dicts_do() -> None:
    core = StepCore(FrictionDamperEnv().scenario, 3)
    for i in range(3):
        core.start_episode(i, np.random.Generator(np.random.PCG64(i)), None)
    core.step(np.array([0.3, -1.4, 2.0]), np.zeros(3, dtype=np.int64))
    for i, ref in enumerate(core.info_dicts()):
        assert core.info_one(i) == ref, i


def _pair(**kwargs: object) -> tuple[FrictionDamperEnv, StepCore]:
    # the single env and a one-row core stepped through the batched path, started alike
    env = FrictionDamperEnv(**kwargs)
    env.reset(seed=5)
    core = StepCore(env.scenario, 1)
    core.start_episode(0, np.random.Generator(np.random.PCG64(0)), None)
    core._buf[:] = env._core._buf  # the same episode (parameters, state, forcing) in both
    core.obs[:] = env._core.obs
    if core.forcing is not None:
        core.forcing[:] = env._core.forcing
    return env, core


@pytest.mark.parametrize(
    "kwargs", [{}, {"preset": "ideal", "excitation": BAND}, {"params": {"friction_model": "coulomb"}}]
)
def test_one_call_step_equals_the_batched_step_bit_for_bit(kwargs: dict) -> None:
    env, core = _pair(**kwargs)
    for k in range(40):
        a = ACTIONS[k % len(ACTIONS)]
        obs, reward, _, _, info = env.step(np.array([a], np.float32))
        ref_reward = core.step(np.array([float(np.float32(a))]), np.array([k]))
        assert reward == ref_reward[0], k
        np.testing.assert_array_equal(obs, core.obs[0])
        assert info == {
            **{f.name: f.kind(core.info[0, j]) for j, f in enumerate(INFO_FIELDS)},
            "ledger": ledger_row_dict(core.ledger[0].tolist()),
        }
        assert info["action_saturated"] == (abs(a) > 1.0)


def test_pickled_core_rebinds_its_views_to_its_own_buffer() -> None:
    env = FrictionDamperEnv(preset="ideal", excitation=BAND)
    env.reset(seed=2)
    for _ in range(10):
        env.step(np.array([0.2], np.float32))
    clone = pickle.loads(pickle.dumps(env))
    core = clone._core
    for name in ("p", "s", "out", "info", "ledger", "divisor", "scale"):
        assert np.shares_memory(getattr(core, name), core._buf), name
        assert not np.shares_memory(getattr(core, name), env._core._buf), name
    assert np.shares_memory(core._obs0, core.obs) and np.shares_memory(core._forcing0, core.forcing)
    for k in range(30):
        a = np.array([math.sin(k)], np.float32)
        o1, r1, _, _, i1 = env.step(a)
        o2, r2, _, _, i2 = clone.step(a)
        np.testing.assert_array_equal(o1, o2)
        assert r1 == r2 and i1 == i2
    np.testing.assert_array_equal(clone.state, env.state)
    assert clone.ledger == env.ledger


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
def test_a_non_finite_action_raises_before_touching_the_state(bad: float) -> None:
    env = FrictionDamperEnv()
    env.reset(seed=0)
    env.step(np.array([0.1], np.float32))
    buf = env._core._buf.copy()
    obs = env._core.obs.copy()
    with pytest.raises(ValueError, match="finite"):
        env.step(np.array([bad], np.float32))
    np.testing.assert_array_equal(env._core._buf, buf)
    np.testing.assert_array_equal(env._core.obs, obs)
