"""The one config loader (frictiongym.envs.config_files): every file kind's errors name file, line and key."""

from __future__ import annotations

import dataclasses
import json
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest

from frictiongym.envs.config_files import (
    SCENARIO_FILE,
    STUDY_FILE,
    SUITE_FILE,
    TRAIN_CONFIG,
    check_config,
    load_config,
)
from frictiongym.envs.scenario import SCENARIO_KWARGS, Scenario
from frictiongym.eval.suites import load_suite
from frictiongym.train.config import TrainConfig
from frictiongym.train.sweep import load_study

IDEAL = "frictiongym/FrictionDamperIdeal-v0"

#: kind -> (reader, a valid head of a file of that kind, a key of it that must be a mapping)
READERS: dict[str, tuple[Callable[[Path], Any], str, str]] = {
    "training config": (TrainConfig.from_yaml, f"algo: ppo\nscenario: {{env_id: {IDEAL}}}\n", "hyperparams"),
    "suite file": (load_suite, f"name: tiny\nversion: 1\nscenarios:\n  - {{env_id: {IDEAL}}}\n", "hyperparams"),
    "study file": (load_study, f"name: s\nscenarios: [{IDEAL}]\n", "grid"),
    "scenario file": (Scenario.from_file, f"env_id: {IDEAL}\n", "params"),
}


def _error(reader: Callable[[Path], Any], path: Path, text: str) -> str:
    path.write_text(text)
    with pytest.raises(ValueError) as info:
        reader(path)
    message = str(info.value)
    assert "\n" not in message
    return message


@pytest.mark.parametrize("kind", list(READERS))
def test_an_unknown_key_is_named_with_its_file_and_line(kind: str, tmp_path: Path) -> None:
    reader, head, _ = READERS[kind]
    path = tmp_path / "file.yml"
    line = head.count("\n") + 2  # after a blank line
    message = _error(reader, path, head + "\nbogus_key: 1\n")
    assert message.startswith(f"{kind} {str(path)!r}, line {line}, key 'bogus_key': unknown key"), message


@pytest.mark.parametrize("kind", list(READERS))
def test_a_value_of_the_wrong_type_is_named_with_its_file_line_and_key(kind: str, tmp_path: Path) -> None:
    reader, head, mapping_key = READERS[kind]
    path = tmp_path / "file.yml"
    line = head.count("\n") + 1
    message = _error(reader, path, head + f"{mapping_key}: [1, 2]\n")
    assert message.startswith(f"{kind} {str(path)!r}, line {line}, key {mapping_key!r}: must be a mapping"), message


@pytest.mark.parametrize("kind", list(READERS))
def test_malformed_yaml_is_named_with_its_file_line_and_enclosing_key(kind: str, tmp_path: Path) -> None:
    reader, head, mapping_key = READERS[kind]
    path = tmp_path / "file.yml"
    line = head.count("\n") + 2
    message = _error(reader, path, head + f"{mapping_key}:\n  a: [1, 2\n  b: 3\n")
    assert f"{kind} {str(path)!r}, line " in message and "not valid YAML" in message, message
    assert f"not valid YAML in key {mapping_key!r}" in message, message
    reported = int(message.split(", line ")[1].split(":")[0])
    assert reported >= line


def test_the_schemas_list_exactly_the_keys_their_readers_take() -> None:
    fields = {f.name for f in dataclasses.fields(TrainConfig)}
    assert set(TRAIN_CONFIG.keys) == fields | {"env_id", "env_kwargs"}  # the 0.1.0 spelling too
    assert set(SCENARIO_FILE.with_keys(SCENARIO_KWARGS).keys) == set(SCENARIO_KWARGS)
    assert SCENARIO_FILE.with_keys(SCENARIO_KWARGS).keys["params"] == SCENARIO_FILE.keys["params"]
    assert STUDY_FILE.allow_empty and not SUITE_FILE.allow_empty


def test_a_written_run_config_and_the_packaged_suites_load(tmp_path: Path) -> None:
    from frictiongym.eval.suites import packaged_suites

    config = TrainConfig(algo="ppo", scenario=Scenario.from_env_id(IDEAL), normalize={"norm_reward": False})
    path = tmp_path / "config.yaml"
    path.write_text(config.to_yaml())
    assert TrainConfig.from_yaml(path).to_dict() == config.to_dict()
    for file in packaged_suites().values():
        loaded = load_config(file, SUITE_FILE)
        assert loaded.data and all(loaded.line(key) is not None for key in loaded.data)
        assert loaded.where("name").startswith(f"suite file {str(file)!r}, line ")


def test_a_mapping_built_in_code_is_checked_alike_without_a_line() -> None:
    with pytest.raises(ValueError, match=r"^suite file 'x\.yml', key 'version': must be an integer, got 'one'$"):
        check_config({"version": "one"}, SUITE_FILE, "x.yml")
    with pytest.raises(ValueError, match="must hold a mapping"):
        check_config([1], SUITE_FILE, "x.yml")
    check_config({"version": 2, "train": "each"}, SUITE_FILE, "x.yml")  # no error


def test_json_files_are_read_too_with_lines(tmp_path: Path) -> None:
    path = tmp_path / "sc.json"
    path.write_text(json.dumps({"env_id": IDEAL, "params": 3}, indent=2))
    with pytest.raises(ValueError, match=r"sc\.json', line 3, key 'params': must be a mapping"):
        Scenario.from_file(path)
    path.write_text(json.dumps({"env_id": IDEAL, "params": {"frequency": 50}}))
    assert Scenario.from_file(path).params.frequency == 50


def test_a_bad_suite_entry_is_named_with_its_line(tmp_path: Path) -> None:
    path = tmp_path / "suite.yml"
    path.write_text(f"name: x\nversion: 1\nscenarios:\n  - {{env_id: {IDEAL}}}\n  - {{env_id: {IDEAL}, frequncy: 3}}\n")
    with pytest.raises(ValueError, match=r"suite .*suite\.yml, line 5, scenarios\[1\]: unknown scenario key.*frequncy"):
        load_suite(path)


def test_a_bad_study_scenario_is_named_with_its_line(tmp_path: Path) -> None:
    path = tmp_path / "study.yml"
    path.write_text(f"name: s\nscenarios:\n  - {IDEAL}\n  - {{env_id: {IDEAL}, frequncy: 3}}\n")
    with pytest.raises(ValueError, match=r"study\.yml, line 4: scenarios\[1\]: unknown scenario key.*frequncy"):
        load_study(path)
