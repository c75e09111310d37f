"""The one step core: the single env, the vector env and the SB3 adapter report one info schema,
with equal values for equally seeded copies."""

from __future__ import annotations

import numpy as np
import pytest
from frictiongym.envs import info_schema
from frictiongym.envs.friction_damper import FrictionDamperEnv
from frictiongym.envs.info_schema import INFO_FIELDS, INFO_NAMES, LEDGER_NAMES
from frictiongym.envs.vector import FrictionDamperVectorEnv

import frictiongym  # noqa: F401  (registers the ids)

SCHEMA = set(INFO_NAMES) | {"ledger"}
KWARGS = {"preset": "paper", "obs_noise": 0.02, "start": "random"}
# inside, beyond and exactly at the action bounds: saturation and its flag are exercised
ACTIONS = [0.3, -1.4, 1.0, 2.0, -0.2, -1.0]


def _single_infos(seed: int) -> list[dict]:
    env = FrictionDamperEnv(**KWARGS)
    env.reset(seed=seed)
    return [env.step(np.array([a], np.float32))[4] for a in ACTIONS]


def test_single_env_info_follows_the_schema_with_its_types() -> None:
    for info in _single_infos(3):
        assert set(info) == SCHEMA
        for field in INFO_FIELDS:
            assert type(info[field.name]) is field.kind, field.name
        assert set(info["ledger"]) == set(LEDGER_NAMES)
    flags = [info["action_saturated"] for info in _single_infos(3)]
    assert flags == [abs(a) > 1.0 for a in ACTIONS]


def test_vector_copy_reports_the_single_env_values_bit_for_bit() -> None:
    venv = FrictionDamperVectorEnv(num_envs=3, **KWARGS)
    venv.reset(seed=[11, 3, 5])
    single = _single_infos(3)
    for a, ref in zip(ACTIONS, single, strict=True):
        _, _, _, _, info = venv.step(np.array([[0.0], [a], [0.5]], np.float32))
        assert {k for k in info if not k.startswith("_")} == SCHEMA
        assert all(info["_" + k].all() for k in INFO_NAMES)
        for field in INFO_FIELDS:
            assert info[field.name][1] == ref[field.name], field.name
            assert info[field.name].dtype == np.dtype(field.kind), field.name
        for name in LEDGER_NAMES:
            assert info["ledger"][name][1] == ref["ledger"][name], name


def test_sb3_adapter_forwards_every_schema_entry() -> None:
    pytest.importorskip("stable_baselines3")
    from frictiongym.envs.sb3_vec_env import FrictionDamperSB3VecEnv

    venv = FrictionDamperSB3VecEnv(num_envs=3, **KWARGS)
    venv.seed(3)
    venv.reset()
    single = _single_infos(3)
    for a, ref in zip(ACTIONS, single, strict=True):
        _, _, _, infos = venv.step(np.array([[a], [0.0], [0.5]], np.float32))
        assert len(infos) == 3
        assert set(infos[0]) - {"terminal_observation", "TimeLimit.truncated"} == SCHEMA
        assert infos[0] == ref  # copy 0 is seeded with 3, as the single env


def test_schema_is_documented_in_the_module_and_the_env_docstring() -> None:
    for name in INFO_NAMES:
        assert f"``{name}``" in info_schema.__doc__, name
        assert f"``{name}``" in FrictionDamperEnv.__doc__, name


def test_the_row_dicts_follow_the_schema_fields_in_order() -> None:
    from frictiongym.envs.info_schema import LEDGER_FIELDS, info_row_dict, ledger_row_dict

    row = [float(j) + 0.5 for j in range(len(INFO_FIELDS))]
    info = info_row_dict(row)
    assert list(info) == list(INFO_NAMES)
    for j, field in enumerate(INFO_FIELDS):
        assert type(info[field.name]) is field.kind and info[field.name] == field.kind(row[j]), field.name
    led = ledger_row_dict([float(j) for j in range(len(LEDGER_FIELDS))])
    assert list(led) == list(LEDGER_NAMES) and list(led.values()) == [float(j) for j in range(len(LEDGER_FIELDS))]
