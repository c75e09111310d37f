"""Issue 24's attacks, each asserting what the answer names (the field, the file, the flag)."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import frictiongym
from frictiongym.envs.make import make_vec
from frictiongym.envs.scenario import Scenario

IDEAL = frictiongym.ENV_IDS[1]


# ---------------------------------------------------------------------- actions
def test_vector_env_refuses_a_misshapen_action_instead_of_reshaping_it() -> None:
    venv = make_vec(Scenario.from_env_id(IDEAL), 4)
    venv.reset(seed=0)
    with pytest.raises(ValueError, match=r"shape \(4, 1\) or \(4,\), got \(2, 2\)"):
        venv.step(np.zeros((2, 2)))
    venv.step(np.zeros(4))  # (n,) is the batch of a 1-d action, accepted
    venv.step(np.zeros((4, 1)))


def test_complex_actions_are_refused_not_taken_as_their_real_part() -> None:
    venv = make_vec(Scenario.from_env_id(IDEAL), 2)
    venv.reset(seed=0)
    with pytest.raises(ValueError, match="real"):
        venv.step(np.array([[0.5 + 1j], [0.0]]))
    env = gym.make(IDEAL)
    env.reset(seed=0)
    with pytest.raises(ValueError, match="real"):
        env.step(np.array([0.5 + 1j]))
    with pytest.raises(ValueError, match="real"):
        env.step(0.5 + 1j)


# ---------------------------------------------------------------------- user files
from pathlib import Path  # noqa: E402

from frictiongym.envs.excitation import load_record  # noqa: E402
from frictiongym.envs.userfiles import MAX_FILE_BYTES, load_user_data  # noqa: E402

#: a 700-byte "billion laughs": 9 levels of 9 aliases, 9^9 nodes once expanded
ALIAS_BOMB = "\n".join(
    ['a0: &a0 ["lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol"]']
    + [f"a{i}: &a{i} [" + ", ".join([f"*a{i - 1}"] * 9) + "]" for i in range(1, 9)]
    + ["preset: *a8"]
)


def test_yaml_alias_bomb_is_refused_before_it_expands(tmp_path: Path) -> None:
    path = tmp_path / "bomb.yml"
    path.write_text(ALIAS_BOMB)
    assert len(ALIAS_BOMB) < 1000
    with pytest.raises(ValueError, match=r"bomb\.yml.*expands .* over 100000 nodes") as err:
        Scenario.from_file(path)
    assert len(str(err.value)) < 400
    from frictiongym.eval.suites import load_suite

    with pytest.raises(ValueError, match=r"bomb\.yml.*alias bomb"):
        load_suite(str(path))


def test_yaml_anchors_and_merge_keys_still_load(tmp_path: Path) -> None:
    path = tmp_path / "ok.yml"
    path.write_text("base: &b {preset: ideal, frequency: 60.0}\nthis:\n  <<: *b\n  amplitude: 50.0\n")
    assert load_user_data(path, "file")["this"] == {"preset": "ideal", "frequency": 60.0, "amplitude": 50.0}


def test_deep_and_recursive_yaml_are_refused(tmp_path: Path) -> None:
    deep = tmp_path / "deep.yml"
    deep.write_text("a: " + "[" * 40 + "]" * 40)
    with pytest.raises(ValueError, match=r"deep\.yml.*deeper than 32"):
        load_user_data(deep, "scenario file")
    very_deep = tmp_path / "verydeep.yml"
    very_deep.write_text("[" * 100_000 + "]" * 100_000)
    with pytest.raises(ValueError, match=r"verydeep\.yml.*deeper than 32"):
        load_user_data(very_deep, "scenario file")
    loop = tmp_path / "loop.yml"
    loop.write_text("a: &a [*a]\n")
    with pytest.raises(ValueError, match=r"loop\.yml.*(recursive|own anchor)"):
        load_user_data(loop, "scenario file")


def test_yaml_over_one_mib_is_refused_naming_the_file(tmp_path: Path) -> None:
    path = tmp_path / "big.yml"
    path.write_text("name: " + "x" * MAX_FILE_BYTES)
    with pytest.raises(ValueError, match=r"big\.yml.* bytes; at most 1048576"):
        Scenario.from_file(path)


@pytest.mark.parametrize("suffix", [".yml", ".json"])
def test_garbage_bytes_name_the_file_and_line(tmp_path: Path, suffix: str) -> None:
    path = tmp_path / f"garbage{suffix}"
    path.write_bytes(b"preset: ideal\n\xff\xfe\x00garbage")
    with pytest.raises(ValueError, match=rf"garbage\{suffix}', line 2: not UTF-8"):
        Scenario.from_file(path)
    from frictiongym.train.sweep import load_study

    with pytest.raises(ValueError, match=rf"study file .*garbage\{suffix}', line 2"):
        load_study(path)


def test_parse_errors_name_the_file_and_line(tmp_path: Path) -> None:
    path = tmp_path / "bad.yml"
    path.write_text("preset: ideal\nfrequency: [60\n")
    with pytest.raises(ValueError, match=r"bad\.yml', line \d+: not valid YAML"):
        Scenario.from_file(path)
    js = tmp_path / "bad.json"
    js.write_text('{"preset": "ideal",\n "frequency": }')
    with pytest.raises(ValueError, match=r"bad\.json', line 2: not valid JSON"):
        Scenario.from_file(js)


def test_wrong_types_in_a_scenario_file_blame_the_file_not_env_kwargs(tmp_path: Path) -> None:
    from frictiongym.cli.commands.options import scenario_from_cli

    path = tmp_path / "s.yml"
    path.write_text("preset: ideal\nfull_state: maybe\n")
    with pytest.raises(ValueError, match=r"scenario file .*s\.yml': full_state must be a bool") as err:
        scenario_from_cli(None, None, str(path))
    assert "--env-kwargs" not in str(err.value)
    with pytest.raises(ValueError, match=r"--env-kwargs .*: obs_noise"):
        scenario_from_cli(None, ["obs_noise=100"], str(tmp_path / "ok.yml") if False else _ok(tmp_path))


def _ok(tmp_path: Path) -> str:
    path = tmp_path / "ok.yml"
    path.write_text("preset: ideal\n")
    return str(path)


def test_values_in_messages_are_cut_to_200_characters() -> None:
    with pytest.raises(ValueError) as err:
        gym.make(IDEAL, preset="x" * 100_000)
    assert len(str(err.value)) < 400 and "100002 characters" in str(err.value)
    with pytest.raises(ValueError) as err:
        Scenario.from_dict({"env_id": IDEAL, "k" * 50_000: 1})
    assert len(str(err.value)) < 800


def test_randomize_mu_c_blames_mu_c_not_sigma0() -> None:
    with pytest.raises(ValueError, match=r"randomize\['mu_c'\] = \[0, 1\]: its end 0") as err:
        gym.make(IDEAL, randomize={"mu_c": [0, 1]})
    assert str(err.value).startswith("randomize['mu_c']")


def test_unhashable_friction_model_and_actuator_name_the_field() -> None:
    from frictiongym.envs.core.params import DamperParams

    with pytest.raises(ValueError, match="actuator must be one of"):
        DamperParams(actuator={})  # type: ignore[arg-type]
    with pytest.raises((ValueError, TypeError), match="friction_model"):
        gym.make(IDEAL, params={"friction_model": [1]})


# ---------------------------------------------------------------------- records
def _record(tmp_path: Path, name: str, body: str) -> Path:
    path = tmp_path / name
    path.write_text(body)
    return path


def test_binary_and_npz_records_are_refused_naming_the_file(tmp_path: Path) -> None:
    binary = tmp_path / "noise.csv"
    binary.write_bytes(bytes(range(256)) * 4)
    with pytest.raises(ValueError, match=r"noise\.csv' is a binary file"):
        load_record(binary)
    npz = tmp_path / "rec.npz"
    np.savez(npz, a=np.zeros((4, 2)))
    with pytest.raises(ValueError, match=r"rec\.npz' is an \.npz archive"):
        load_record(npz)
    disguised = tmp_path / "rec.npy"
    disguised.write_bytes(npz.read_bytes())
    with pytest.raises(ValueError, match=r"rec\.npy' is an \.npz archive"):
        load_record(disguised)
    latin = tmp_path / "latin.csv"
    latin.write_bytes(b"time,force\n0,1\n0.1,2 \xe9\n")
    with pytest.raises(ValueError, match=r"latin\.csv', line 3: not UTF-8"):
        load_record(latin)


def test_a_huge_csv_field_is_refused_naming_the_file_and_line(tmp_path: Path) -> None:
    path = _record(tmp_path, "huge.csv", "time,force\n0,1\n" + "0.1," + "9" * 200_000 + "\n")
    with pytest.raises(ValueError, match=r"huge\.csv', line 3") as err:
        load_record(path)
    assert len(str(err.value)) < 500


def test_complex_npy_is_refused_not_cut_to_its_real_part(tmp_path: Path) -> None:
    path = tmp_path / "c.npy"
    np.save(path, np.array([[0.0, 1.0], [0.1, 2.0]]) + 1j)
    with pytest.raises(ValueError, match=r"c\.npy' must hold real numbers.*complex"):
        load_record(path)


@pytest.mark.parametrize("force", ["1e300", "1e6", "-10001"])
def test_record_forces_beyond_the_documented_bound_are_refused(tmp_path: Path, force: str) -> None:
    path = _record(tmp_path, "big.csv", f"time,force\n0,1\n0.1,{force}\n0.2,0\n")
    with pytest.raises(ValueError, match=r"big\.csv.: force .* N at sample 1 is beyond .*10000 N in magnitude"):
        load_record(path)
    load_record(_record(tmp_path, "ok.csv", "time,force\n0,1\n0.1,10000\n"))


def test_scaled_record_beyond_the_bound_is_refused(tmp_path: Path) -> None:
    from frictiongym.envs.excitation import Record

    path = _record(tmp_path, "r.csv", "time,force\n0,100\n1,-100\n")
    with pytest.raises(ValueError, match=r"r\.csv' scaled by 1000 peaks at 100000 N"):
        Record(path=str(path), scale=1000.0)


def test_relative_record_path_resolves_against_the_scenario_file(tmp_path: Path, monkeypatch) -> None:
    here = tmp_path / "here"
    there = tmp_path / "there"
    here.mkdir()
    there.mkdir()
    _record(here, "rec.csv", "time,force\n0,1\n1,1\n")  # the decoy in the working folder
    _record(there, "rec.csv", "time,force\n0,5\n1,5\n")
    (there / "s.yml").write_text("preset: ideal\nexcitation: {kind: record, path: rec.csv}\n")
    monkeypatch.chdir(here)
    sc = Scenario.from_file(there / "s.yml")
    assert Path(sc.excitation.path) == (there / "rec.csv").resolve()


def test_a_10_mb_record_loads_within_4x_its_size(tmp_path: Path) -> None:
    import tracemalloc

    n = 560_000
    path = tmp_path / "long.csv"
    path.write_text("time,force\n" + "".join(f"{i * 1e-4:.4f},{(i % 2000) - 1000.123456:.6f}\n" for i in range(n)))
    size = path.stat().st_size
    assert size > 10e6
    tracemalloc.start()
    try:
        times, forces = load_record(path)
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert times.shape == (n,) and forces.shape == (n,)
    assert peak < 4 * size, (peak, size)


def test_study_grid_with_an_unknown_hyperparameter_is_refused_up_front() -> None:
    pytest.importorskip("stable_baselines3")
    from frictiongym.train.sweep import study_from_dict

    with pytest.raises(ValueError, match=r"grid: unknown hyperparameter\(s\) \['learnin_rate'\] for ppo"):
        study_from_dict({"name": "s", "scenarios": [IDEAL], "grid": {"learnin_rate": [1e-3]}}, "study.yml")
    study_from_dict({"name": "s", "scenarios": [IDEAL], "grid": {"learning_rate": [1e-3], "n_envs": [2]}}, "study.yml")


# ---------------------------------------------------------------------- tuning cache
def test_a_broken_tuning_cache_entry_is_a_miss_naming_the_file(tmp_path: Path) -> None:
    import json
    import warnings

    from frictiongym.agents.cache import TuningCache

    cache = TuningCache(tmp_path)
    cache.put("best-constant", "k" * 64, {"u": 0.5, "power": 12.0})
    path = next(tmp_path.glob("best-constant-*.json"))
    assert TuningCache(tmp_path).get("best-constant", "k" * 64) == {"u": 0.5, "power": 12.0}
    entry = json.loads(path.read_text())
    entry["result"] = {"u": "broken"}  # valid JSON, a broken result
    path.write_text(json.dumps(entry))
    with pytest.warns(RuntimeWarning, match=rf"{path.name}' ignored: .*digest"):
        assert TuningCache(tmp_path).get("best-constant", "k" * 64) is None
    path.write_text('{"key": "' + "k" * 64 + '", "result": {"u": NaN}}')
    with pytest.warns(RuntimeWarning, match=rf"{path.name}' ignored: it is not a readable JSON"):
        assert TuningCache(tmp_path).get("best-constant", "k" * 64) is None
    path.write_bytes(b"\xff\xfe garbage")
    with pytest.warns(RuntimeWarning, match=path.name):
        assert TuningCache(tmp_path).get("best-constant", "k" * 64) is None
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        TuningCache(tmp_path).put("best-constant", "k" * 64, {"u": 0.5})  # rewritten: a hit again
        assert TuningCache(tmp_path).get("best-constant", "k" * 64) == {"u": 0.5}


def test_an_unwritable_tuning_cache_is_a_warning(tmp_path: Path) -> None:
    from frictiongym.agents.cache import TuningCache

    blocker = tmp_path / "file"
    blocker.write_text("x")
    cache = TuningCache(blocker / "cache")  # cannot be created: a file is in the way
    with pytest.warns(RuntimeWarning, match="cannot be written.*kept in memory"):
        cache.put("best-constant", "k" * 64, {"u": 0.5})
    assert cache.get("best-constant", "k" * 64) == {"u": 0.5}


@pytest.mark.parametrize("returned", ["fast", {"u": 1}, 1 + 2j, [object()]])
def test_a_plug_in_returning_garbage_is_named(returned: object) -> None:
    from frictiongym.agents.adapters import as_agent

    def law(obs: np.ndarray) -> object:
        return returned

    agent = as_agent(law, name="my_law")
    with pytest.raises(ValueError, match=r"(my_law|law) returned .*must return real numbers"):
        agent.predict(np.zeros(7, np.float32))


def test_a_truncated_vecnormalize_names_the_file(tmp_path: Path) -> None:
    pytest.importorskip("stable_baselines3")
    from frictiongym.agents.sb3_loader import load_vecnormalize

    path = tmp_path / "vecnormalize.pkl"
    path.write_bytes(b"\x80\x04\x95\x10\x00\x00")
    with pytest.raises(ValueError, match=r"vecnormalize\.pkl' are unreadable.*damaged or truncated"):
        load_vecnormalize(path)
