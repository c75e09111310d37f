"""frictiongym sweep: study files, the zoo file of the best trial, and tiny sweeps on embedded Ray.

The study parser and the zoo output need no Ray; the sweeps themselves are skipped without
the ``ray`` extra (``pip install 'frictiongym[ray]'``)."""

from __future__ import annotations

import csv
import importlib.util
import json
import sys
from pathlib import Path

import pytest
import yaml
from frictiongym.envs.scenario import Scenario
from frictiongym.train.config import resolve_config
from frictiongym.train.sweep import load_study, study_from_dict, write_best_hyperparams, zoo_entry
from train_helpers import TINY_PPO

from frictiongym.cli import main

IDEAL = "frictiongym/FrictionDamperIdeal-v0"
needs_ray = pytest.mark.skipif(
    importlib.util.find_spec("ray") is None or importlib.util.find_spec("optuna") is None,
    reason="needs the ray extra (ray[tune], optuna)",
)


def tiny_study(tmp_path: Path, **changes: object) -> Path:
    """A study file of tiny PPO runs on the ideal preset (2 seeds by default)."""
    entry = {k: v for k, v in TINY_PPO.items() if k != "n_timesteps"}
    data = {
        "name": "tiny",
        "scenarios": [IDEAL],
        "seeds": [0, 1],
        "timesteps": 2048,
        "eval_freq": 1024,
        "eval_episodes": 2,
        "hyperparams": {IDEAL: entry},
        **changes,
    }
    path = tmp_path / "study.yml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


# ---------------------------------------------------------------------- study files (no Ray)
def test_study_file_parses_scenarios_grid_and_trial_count(tmp_path: Path) -> None:
    path = tiny_study(
        tmp_path,
        scenarios=[IDEAL, {"env_id": IDEAL, "frequency": 60.0}],
        grid={"learning_rate": [1e-3, 3e-4]},
        evaluate={"agents": ["best-constant"], "episodes": 1},
    )
    study = load_study(path)
    assert study.n_trials == 2 * 2 * 2
    assert study.scenarios[1] == Scenario.from_env_id(IDEAL, frequency=60.0)
    assert study.zoo["ppo"][IDEAL]["n_steps"] == TINY_PPO["n_steps"]
    assert study.evaluate is not None and study.evaluate.agents == ("best-constant",)
    json.dumps(study.as_dict())  # plain data: what the trial configs carry


def test_study_hyperparams_file_is_read_relative_to_the_study(tmp_path: Path) -> None:
    (tmp_path / "hp.yml").write_text(yaml.safe_dump({IDEAL: {"n_envs": 4, "n_steps": 32}}))
    study = load_study(tiny_study(tmp_path, hyperparams="hp.yml"))
    assert study.zoo == {"ppo": {IDEAL: {"n_envs": 4, "n_steps": 32}}}


def test_study_from_a_suite() -> None:
    study = study_from_dict({"suite": "nominal", "seeds": [0]})
    assert study.suite == "nominal" and len(study.scenarios) >= 1


@pytest.mark.parametrize(
    ("changes", "message"),
    [
        ({"bogus": 1}, "key 'bogus': unknown key"),
        ({"algos": ["dqn"]}, "--algo must be one of"),
        ({"seeds": [-1]}, "seeds must be"),
        ({"timesteps": 0}, "timesteps must be an integer >= 1"),
        ({"suite": "nominal"}, "one of them"),
        ({"grid": {"gamma": []}}, "grid must map"),
        ({"search": {"space": {"gamma": {"normal": [0, 1]}}}}, "search.space.gamma"),
        ({"search": {"space": {"learning_rate": {"loguniform": [0, 1]}}}, "seeds": [0]}, "low > 0"),
        ({"search": {"space": {"gamma": {"uniform": [0.9, 0.99]}}}}, "one seed"),
        ({"search": {"space": {"gamma": {"uniform": [0.9, 0.99]}}, "scheduler": "pbt"}, "seeds": [0]}, "scheduler"),
        ({"evaluate": {"agents": ["nonsense"]}}, "nonsense"),
    ],
)
def test_bad_study_files_fail_with_one_line(tmp_path: Path, changes: dict, message: str) -> None:
    with pytest.raises(ValueError, match=message.replace("(", r"\(").replace(".", r"\.")) as info:
        load_study(tiny_study(tmp_path, **changes))
    assert "\n" not in str(info.value)


def test_best_hyperparams_file_round_trips_through_train_hyperparams(tmp_path: Path) -> None:
    hp = tmp_path / "tiny.yml"
    hp.write_text(yaml.safe_dump({IDEAL: TINY_PPO}))
    config = resolve_config("ppo", Scenario.from_env_id(IDEAL), hyperparams_file=hp)
    run = tmp_path / "trial" / "run"
    run.mkdir(parents=True)
    (run / "config.yaml").write_text(config.to_yaml())
    out = write_best_hyperparams(run, tmp_path / "best.yml")
    again = resolve_config("ppo", Scenario.from_env_id(IDEAL), hyperparams_file=out)
    assert again.hyperparams == config.hyperparams
    assert (again.n_envs, again.total_timesteps, again.normalize) == (
        config.n_envs,
        config.total_timesteps,
        config.normalize,
    )
    assert zoo_entry(again) == zoo_entry(config)


def test_sweep_without_ray_names_the_extra(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture
) -> None:
    monkeypatch.setitem(sys.modules, "ray", None)  # find_spec("ray") is None: as if not installed
    assert main(["sweep", str(tiny_study(tmp_path))]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "pip install 'frictiongym[ray]'" in err


# ---------------------------------------------------------------------- sweeps on embedded Ray
@pytest.fixture()
def ray_session():
    """Embedded Ray on 2 CPUs, shut down after the test."""
    import ray

    yield
    ray.shutdown()


def _rows(path: Path) -> list[dict[str, str]]:
    with path.open() as f:
        return list(csv.DictReader(f))


@needs_ray
@pytest.mark.ray
def test_tiny_grid_sweep_on_embedded_ray(tmp_path: Path, ray_session: None, capsys: pytest.CaptureFixture) -> None:
    """2 trials (2 seeds x 2048 frames) with an evaluation next to a constant: trials.csv, the
    merged eval files, a loadable run folder per trial, a zoo file; a rerun resumes (no new work)."""
    study = tiny_study(tmp_path, evaluate={"agents": ["constant:50"], "episodes": 1, "quick": True})
    storage = tmp_path / "store"
    args = ["sweep", str(study), "--storage", str(storage), "--workers", "2", "--quiet"]
    assert main(args) == 0
    exp = storage / "tiny"
    trials = _rows(exp / "trials.csv")
    assert [t["status"] for t in trials] == ["finished", "finished"]
    assert sorted(t["seed"] for t in trials) == ["0", "1"]
    assert all(int(t["timesteps"]) == 2048 for t in trials)
    results = _rows(exp / "results.csv")
    agents = [r["agent"] for r in results]
    assert sorted(a for a in agents if a.startswith("ppo[")) == sorted(f"ppo[{t['trial_id']}]" for t in trials)
    assert agents.count("constant:50") == 1
    assert (exp / "episodes.csv").is_file() and (exp / "report.txt").is_file()
    summary = json.loads((exp / "sweep.json").read_text())
    assert summary["best"]["trial_id"] in {t["trial_id"] for t in trials}
    # no absolute path of this machine in what the trials were given
    for t in trials:
        params = json.loads((exp / t["run"]).parent.joinpath("params.json").read_text())
        assert str(tmp_path) not in json.dumps(params)
    # the run folders are ordinary run folders: frictiongym eval can load them
    from frictiongym.eval.evaluate import EvalSettings, evaluate

    run = exp / trials[0]["run"]
    res = evaluate([f"ppo:{run}"], [Scenario.from_env_id(IDEAL)], EvalSettings(seeds=(0,), episodes=1, quick=True))
    assert res.scenarios[0].agents[0].power.mean > 0
    # the best trial's hyperparameters as a zoo file that train --hyperparams reads
    best = resolve_config("ppo", Scenario.from_env_id(IDEAL), hyperparams_file=exp / "best_hyperparams.yml")
    assert best.hyperparams["n_steps"] == TINY_PPO["n_steps"]
    capsys.readouterr()
    # the same command again: the experiment is restored, every trial already done
    assert main(args) == 0
    assert "(resumed)" in capsys.readouterr().out
    assert len(_rows(exp / "trials.csv")) == 2


@needs_ray
@pytest.mark.ray
def test_optuna_search_with_asha_writes_the_best_config(tmp_path: Path, ray_session: None) -> None:
    """2 Optuna samples of the learning rate under ASHA; the best one lands in the zoo file."""
    study = tiny_study(
        tmp_path,
        seeds=[0],
        search={
            "space": {"learning_rate": {"loguniform": [1e-4, 1e-2]}},
            "num_samples": 2,
            "scheduler": "asha",
            "grace_period": 1024,
        },
    )
    storage = tmp_path / "store"
    assert main(["sweep", str(study), "--storage", str(storage), "--workers", "2", "--quiet"]) == 0
    exp = storage / "tiny"
    trials = _rows(exp / "trials.csv")
    assert len(trials) == 2 and all(t["status"] in ("finished", "stopped") for t in trials)
    rates = [json.loads(t["overrides"])["learning_rate"] for t in trials]
    assert all(1e-4 <= r <= 1e-2 for r in rates) and rates[0] != rates[1]
    best = json.loads((exp / "sweep.json").read_text())["best"]
    zoo = yaml.safe_load((exp / "best_hyperparams.yml").read_text())
    assert zoo[IDEAL]["learning_rate"] == pytest.approx(json.loads(best["overrides"])["learning_rate"])


def test_sweep_of_a_missing_study_file_is_a_one_line_error(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    assert main(["sweep", str(tmp_path / "nosuch.yml")]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("frictiongym sweep: error:") and "nosuch.yml" in err and "\n" not in err


@needs_ray
@pytest.mark.ray
def test_sweep_on_a_two_node_cluster_spreads_trials_over_the_nodes(tmp_path: Path) -> None:
    """A local Ray cluster of two nodes (two raylets, one CPU each: what ``ray start --head``
    and ``ray start --address`` give on two machines) joined with ``--address``: the two trials
    run one per node, and their results reach the one storage folder."""
    import ray
    from ray.cluster_utils import Cluster

    cluster = Cluster(initialize_head=True, head_node_args={"num_cpus": 1})
    try:
        cluster.add_node(num_cpus=1)
        cluster.wait_for_nodes()
        study = tiny_study(tmp_path)
        storage = tmp_path / "store"
        args = ["sweep", str(study), "--storage", str(storage), "--address", cluster.address, "--quiet"]
        assert main(args) == 0
        trials = _rows(storage / "tiny" / "trials.csv")
        assert [t["status"] for t in trials] == ["finished", "finished"]
        nodes = {t["node"] for t in trials}
        assert len(nodes) == 2 and nodes <= {n["NodeID"] for n in ray.nodes()}
        assert all((storage / "tiny" / t["run"]).is_dir() for t in trials)
    finally:
        ray.shutdown()
        cluster.shutdown()
