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
from train_helpers import TINY_PPO

from frictiongym.cli import main
from frictiongym.envs.scenario import Scenario
from frictiongym.train.config import resolve_config
from frictiongym.train.sweep import load_study, study_from_dict, write_best_hyperparams, zoo_entry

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
    data = {k: v for k, v in data.items() if v is not None}  # a key set to None: left out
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


# ---------------------------------------------------------------------- entries, budgets, the benchmark study
BENCHMARK = Path(__file__).resolve().parents[1] / "train" / "studies" / "benchmark.yml"
#: The benchmark study's frames per trial by (entry, algo), and its trials by (entry, algo).
BENCHMARK_FRAMES = {
    ("nominal", "ppo"): 500_000,
    ("nominal", "ppo_lstm"): 500_000,
    ("nominal", "sac"): 200_000,
    ("nominal", "td3"): 200_000,
    ("frequency", "ppo"): 4_000_000,
    ("frequency", "ppo_lstm"): 4_000_000,
    ("broadband", "ppo"): 1_000_000,
    ("broadband", "ppo_lstm"): 500_000,
    ("broadband", "sac"): 100_000,
    ("broadband", "td3"): 100_000,
}
BENCHMARK_TRIALS = {"nominal": 2 * 5, "frequency": 2 * 5, "broadband": 8 * 5}


def test_benchmark_study_expands_to_its_trials_and_budgets() -> None:
    """The committed study loads through the loader and expands to 220 trials (each entry's
    scenarios x seeds 0-4) with the per-algorithm budgets of its header; no training."""
    from collections import Counter

    study = load_study(BENCHMARK)
    assert load_study("benchmark") == study  # the packaged copy, by name
    trials = study.trials()
    assert study.n_trials == len(trials) == 220
    counts = Counter((t.entry, t.algo) for t in trials)
    assert counts == {key: BENCHMARK_TRIALS[key[0]] for key in BENCHMARK_FRAMES}
    assert {(t.entry, t.algo): t.frames for t in trials} == BENCHMARK_FRAMES
    for key in BENCHMARK_FRAMES:
        assert sorted({t.seed for t in trials if (t.entry, t.algo) == key}) == [0, 1, 2, 3, 4]
    generalists = [t for t in trials if t.role == "generalist"]
    assert {t.entry for t in generalists} == {"frequency"} and len(generalists) == 20
    assert all(len(t.evaluate_on) == 18 for t in generalists)
    assert study.evaluate is not None and study.evaluate.optimum and study.evaluate.shared_cache
    json.dumps(study.as_dict())


def test_suite_entries_train_what_compare_suite_trains(tmp_path: Path) -> None:
    """A ``train: suite`` trial resolves, through the sweep's trial code, to the config that
    ``compare --suite`` trains (hyperparameters, normalization, copies, frames, scenario)."""
    from frictiongym.eval.suites import load_suite
    from frictiongym.train.suite_compare import suite_training_configs
    from frictiongym.train.sweep import TrialSpec, trial_settings, trial_train_config

    study = load_study(BENCHMARK)
    for entry, algo in (("frequency", "ppo"), ("frequency", "ppo_lstm"), ("broadband", "ppo")):
        trials: list[TrialSpec] = [t for t in study.trials() if (t.entry, t.algo) == (entry, algo) and t.seed == 3]
        expected = suite_training_configs(load_suite(entry), algo, seed=3, timesteps=BENCHMARK_FRAMES[(entry, algo)])
        assert len(trials) == len(expected)
        for k, (trial, want) in enumerate(zip(trials, expected, strict=True)):
            got = trial_train_config(trial_settings({"trial": trial.as_config()}), tmp_path / f"{entry}{algo}{k}")
            assert got.scenario.to_dict() == want.scenario.to_dict()
            assert (got.hyperparams, got.normalize, got.n_envs, got.policy) == (
                want.hyperparams,
                want.normalize,
                want.n_envs,
                want.policy,
            )
            assert (got.total_timesteps, got.seed) == (want.total_timesteps, 3)


def test_per_entry_and_per_algorithm_budgets(tmp_path: Path) -> None:
    """The study's ``timesteps`` per algorithm, an entry's own budget, the study's seeds by default."""
    study = load_study(
        tiny_study(
            tmp_path,
            scenarios=None,
            algos=["ppo", "sac"],
            timesteps={"ppo": 4096, "sac": 1024},
            eval_freq={"sac": 512},
            entries=[
                {"name": "a", "scenarios": [IDEAL]},
                {"name": "b", "suite": "nominal", "algos": ["ppo"], "seeds": [7], "timesteps": 2048},
            ],
        )
    )
    got = [(t.entry, t.algo, t.seed, t.scenario.label, t.timesteps, t.eval_freq) for t in study.trials()]
    assert got == [
        ("a", "ppo", 0, "ideal-80Hz", 4096, None),
        ("a", "ppo", 1, "ideal-80Hz", 4096, None),
        ("a", "sac", 0, "ideal-80Hz", 1024, 512),
        ("a", "sac", 1, "ideal-80Hz", 1024, 512),
        ("b", "ppo", 7, "ideal-80Hz", 2048, None),
        ("b", "ppo", 7, "paper-80Hz", 2048, None),
    ]
    from frictiongym.train.sweep import FRAMES_PER_S, plan_study

    expected = [4096 / FRAMES_PER_S["ppo"]] * 2 + [1024 / FRAMES_PER_S["sac"]]
    assert [r.seconds for r in plan_study(study)][:3] == pytest.approx(expected)
    faster = load_study(tiny_study(tmp_path, algos=["sac"], frames_per_s={"sac": 1024}, timesteps={"sac": 2048}))
    assert [r.seconds for r in plan_study(faster)] == [2.0, 2.0]
    # a study of the earlier format: one trial per scenario x algo x seed, as before
    legacy = load_study(tiny_study(tmp_path))
    assert [(t.entry, t.seed, t.timesteps) for t in legacy.trials()] == [("tiny", 0, 2048), ("tiny", 1, 2048)]
    assert "entries" not in legacy.as_dict()  # the study.json of an earlier sweep still matches


@pytest.mark.parametrize(
    ("entries", "message"),
    [
        (
            [{"scenarios": [IDEAL]}, {"scenarios": [IDEAL], "bogus": 1}],
            r"line \d+: entries\[1\]: unknown keys \['bogus'\]",
        ),
        ([{"suite": "nominal", "train": "suite"}], r"entries\[0\]: suite nominal has no train: section"),
        ([{"scenarios": [IDEAL], "train": "suite"}], r"entries\[0\]: train: suite .* needs suite"),
        ([{"scenarios": [IDEAL], "timesteps": {"dqn": 5}}], "--algo must be one of"),
        ([{"scenarios": [IDEAL], "timesteps": {"ppo": 0}}], r"entries\[0\]: timesteps: ppo must be an integer >= 1"),
        ([{"scenarios": [IDEAL], "suite": "nominal"}], r"entries\[0\]: give scenarios or suite"),
        ([{"scenarios": ["nosuch-v0"]}], r"line \d+: entries\[0\]\.scenarios\[0\]"),
        ([], "entries must be a non-empty list"),
        ([{"suite": "nosuch"}], r"entries\[0\]: suite: "),
    ],
)
def test_bad_entries_name_file_line_and_key(tmp_path: Path, entries: list, message: str) -> None:
    path = tiny_study(tmp_path, scenarios=None, entries=entries)
    with pytest.raises(ValueError, match=message) as info:
        load_study(path)
    assert str(path) in str(info.value) and "\n" not in str(info.value)


def test_dry_run_lists_the_trials_and_the_estimate_without_ray(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture
) -> None:
    monkeypatch.setitem(sys.modules, "ray", None)  # the plan needs no Ray
    assert main(["sweep", str(BENCHMARK), "--dry-run"]) == 0
    out = capsys.readouterr().out
    assert "study benchmark: 220 trials" in out and "estimated wall time on 2 cores" in out
    assert "4,000,000" in out and "generalist" in out
    assert main(["sweep", "benchmark", "--dry-run", "--workers", "4"]) == 0
    assert "on 4 cores" in capsys.readouterr().out


def test_wall_time_estimate_schedules_trials_in_order() -> None:
    from frictiongym.train.sweep import estimate_wall_s

    assert estimate_wall_s([3.0, 1.0, 1.0, 1.0], workers=2) == 3.0
    assert estimate_wall_s([1.0, 1.0, 1.0, 3.0], workers=2) == 4.0
    assert estimate_wall_s([2.0, 2.0], workers=1) == 4.0


@needs_ray
@pytest.mark.ray
def test_entries_sweep_trains_a_suite_generalist_and_resume_skips_finished_trials(
    tmp_path: Path, ray_session: None, capsys: pytest.CaptureFixture
) -> None:
    """Two entries: a specialist at 1024 frames, and the generalist of a tiny suite's train:
    section at 2048 frames evaluated on the suite's two scenarios; a rerun trains nothing again."""
    (tmp_path / "tiny_ppo.yml").write_text(yaml.safe_dump({IDEAL: TINY_PPO}))
    suite = {
        "name": "tiny-suite",
        "scenarios": [{"env_id": IDEAL, "name": "ideal-60", "params": {"frequency": 60.0}}, {"env_id": IDEAL}],
        "train": [{"env_id": IDEAL, "randomize": {"frequency": [50, 90]}}],
        "hyperparams": {"ppo": "tiny_ppo.yml"},
    }
    (tmp_path / "suite.yml").write_text(yaml.safe_dump(suite, sort_keys=False))
    study = tiny_study(
        tmp_path,
        scenarios=None,
        seeds=[0],
        timesteps=None,
        entries=[
            {"name": "spec", "scenarios": [IDEAL], "timesteps": 1024},
            {"name": "gen", "suite": "suite.yml", "train": "suite", "timesteps": {"ppo": 2048}},
        ],
        evaluate={"agents": ["constant:50"], "episodes": 1, "quick": True},
    )
    storage = tmp_path / "store"
    args = ["sweep", str(study), "--storage", str(storage), "--workers", "2", "--quiet"]
    assert main(args) == 0
    exp = storage / "tiny"
    trials = {t["entry"]: t for t in _rows(exp / "trials.csv")}
    assert {e: (t["status"], t["role"], int(t["timesteps"])) for e, t in trials.items()} == {
        "spec": ("finished", "specialist", 1024),
        "gen": ("finished", "generalist", 2048),
    }
    assert trials["gen"]["suite"] == "tiny-suite" and "_gen_ppo_s0" in trials["gen"]["run"]
    results = _rows(exp / "results.csv")
    gen = f"ppo[{trials['gen']['trial_id']}]"
    assert sorted(r["scenario"] for r in results if r["agent"] == gen) == ["ideal-60", "ideal-80Hz"]
    assert [r["scenario"] for r in results if r["agent"] == f"ppo[{trials['spec']['trial_id']}]"] == ["ideal-80Hz"]
    # every report of a trial is a line of its result.json: a trial run again would add lines
    reports = {e: (exp / t["run"]).parent / "result.json" for e, t in trials.items()}
    before = {e: r.read_text().count("\n") for e, r in reports.items()}
    capsys.readouterr()
    assert main(args) == 0  # resumed: both trials are complete, nothing is trained again
    assert "(resumed)" in capsys.readouterr().out
    assert {e: r.read_text().count("\n") for e, r in reports.items()} == before
    again = {t["entry"]: t for t in _rows(exp / "trials.csv")}
    assert {e: (t["status"], t["wall_s"], t["score_w"]) for e, t in again.items()} == {
        e: (t["status"], t["wall_s"], t["score_w"]) for e, t in trials.items()
    }


# ---------------------------------------------------------------------- the tuning studies
STUDIES = BENCHMARK.parent


@pytest.mark.parametrize(
    ("name", "algo", "samples", "frames"),
    [
        ("tune_ppo", "ppo", 32, 150_000),
        ("tune_sac", "sac", 30, 50_000),
        ("tune_td3", "td3", 30, 50_000),
    ],
)
def test_tuning_studies_search_one_seed_outside_the_benchmark(
    name: str,
    algo: str,
    samples: int,
    frames: int,
    tmp_path: Path,
    monkeypatch: pytest.MonkeyPatch,
    capsys: pytest.CaptureFixture,
) -> None:
    """Each committed tuning study loads (by file and by name), is an ASHA search of one training
    on the ideal preset at 80 Hz with a seed neither the benchmark's (0-4) nor the held-out
    comparison's (10-14), and resolves with any value of its space (no training)."""
    from frictiongym.train.sweep import trial_settings, trial_train_config

    study = load_study(STUDIES / f"{name}.yml")
    assert load_study(name) == study
    assert study.search is not None and study.search.scheduler == "asha" and study.n_trials == samples
    (trial,) = study.trials()
    assert (trial.algo, trial.frames, trial.scenario.env_id) == (algo, frames, IDEAL)
    assert trial.seed not in range(5) and trial.seed not in range(10, 15)
    for end in (0, -1):  # the first and the last value of every distribution
        overrides = {k: next(iter(d.values()))[end] for k, d in study.search.space.items()}
        config = trial_train_config(
            trial_settings({"trial": trial.as_config(), "overrides": overrides}), tmp_path / f"{end}"
        )
        assert {k: config.hyperparams[k] for k in overrides} == overrides
        assert config.total_timesteps == frames and config.seed == trial.seed
    monkeypatch.setitem(sys.modules, "ray", None)  # the plan needs no Ray
    assert main(["sweep", name, "--dry-run", "--workers", "1"]) == 0
    assert f"study {name}: {samples} trials" in capsys.readouterr().out


def test_a_search_space_name_the_algorithm_does_not_take_is_refused(tmp_path: Path) -> None:
    path = tiny_study(tmp_path, seeds=[0], search={"space": {"learning_rat": {"loguniform": [1e-4, 1e-3]}}})
    with pytest.raises(ValueError, match=r"search.space: unknown hyperparameter\(s\) .*learning_rat"):
        load_study(path)


def test_offpolicy_nominal_study_trains_the_benchmark_nominal_trials() -> None:
    """nominal_offpolicy.yml's trials are the benchmark study's nominal TD3 and SAC trials (same
    scenario, seed, frames, zoo entries, evaluation period and evaluation), every TD3 one first."""
    benchmark = load_study(BENCHMARK)
    study = load_study(STUDIES / "nominal_offpolicy.yml")

    want = [t for t in benchmark.trials() if t.entry == "nominal" and t.algo in ("td3", "sac")]
    assert sorted(map(trial_key, study.trials())) == sorted(map(trial_key, want))
    assert [t.algo for t in study.trials()] == ["td3"] * 10 + ["sac"] * 10
    assert {t.suite for t in study.trials()} == {"nominal"}
    assert study.evaluate == benchmark.evaluate and study.eval_episodes == benchmark.eval_episodes


def trial_key(t: object) -> str:
    """A trial's config less its entry name: equal for the same training and evaluation."""
    return json.dumps({k: v for k, v in t.as_config().items() if k != "entry"}, sort_keys=True)  # type: ignore[attr-defined]


def test_the_second_benchmark_part_trains_only_benchmark_trials() -> None:
    """benchmark_part2.yml's trials are benchmark study trials (same suite, algorithm, seed,
    scenario, frames, zoo entries and evaluation), none twice, in the order its header gives."""
    benchmark = load_study(BENCHMARK)
    study = load_study(STUDIES / "benchmark_part2.yml")

    whole = {trial_key(t) for t in benchmark.trials()}
    part = [trial_key(t) for t in study.trials()]
    assert len(set(part)) == len(part) == 36 and set(part) <= whole
    assert [t.entry for t in study.trials()] == (
        ["frequency-ppo"] * 8
        + ["nominal-lstm"] * 10
        + ["broadband-td3"] * 8
        + ["broadband-sac"] * 8
        + ["frequency-lstm"] * 2
    )
    assert sorted({t.seed for t in study.trials() if t.entry == "frequency-ppo"}) == [0, 2, 3, 4]
    assert study.evaluate == benchmark.evaluate and study.eval_episodes == benchmark.eval_episodes


def test_the_third_benchmark_part_trains_the_rest_of_the_benchmark() -> None:
    """benchmark_part3.yml's trials are benchmark study trials, none in part 2 and none twice, in
    the order its header gives; parts 2 and 3 hold every broadband and RecurrentPPO generalist
    trial of the benchmark (what the archive's compare runs do not)."""
    benchmark = load_study(BENCHMARK)
    part2 = load_study(STUDIES / "benchmark_part2.yml")
    study = load_study(STUDIES / "benchmark_part3.yml")

    whole = {trial_key(t) for t in benchmark.trials()}
    part = [trial_key(t) for t in study.trials()]
    assert len(set(part)) == len(part) == 152 and set(part) <= whole
    assert not set(part) & {trial_key(t) for t in part2.trials()}
    assert [t.entry for t in study.trials()] == (
        ["broadband-ppo"] * 40
        + ["broadband-td3"] * 32
        + ["broadband-sac"] * 32
        + ["broadband-lstm"] * 40
        + ["frequency-lstm"] * 8
    )
    rest = [
        t for t in [*part2.trials(), *study.trials()] if t.entry.startswith("broadband") or t.entry == "frequency-lstm"
    ]
    wanted = [t for t in benchmark.trials() if t.entry == "broadband" or (t.entry, t.algo) == ("frequency", "ppo_lstm")]
    assert sorted(trial_key(t) for t in rest) == sorted(trial_key(t) for t in wanted)
    assert study.evaluate == benchmark.evaluate and study.eval_episodes == benchmark.eval_episodes


def test_the_sac_held_out_study_is_the_benchmark_nominal_sac_with_the_tuned_entry() -> None:
    """heldout_sac_tuned.yml (written by tuned_vs_default.py tune): the benchmark's nominal SAC
    trials (scenarios, seeds 0-4, frames, evaluation period, evaluation) with one zoo entry."""
    benchmark = load_study(BENCHMARK)
    held = load_study(STUDIES / "heldout_sac_tuned.yml")
    want = [t for t in benchmark.trials() if t.entry == "nominal" and t.algo == "sac"]
    got = held.trials()
    assert sorted((t.seed, t.scenario.label, t.frames) for t in got) == sorted(
        (t.seed, t.scenario.label, t.frames) for t in want
    )
    assert {t.eval_freq or held.eval_freq for t in got} == {t.eval_freq for t in want} == {10000}
    assert held.evaluate == benchmark.evaluate
    entries = list(held.zoo["sac"].values())
    assert len(entries) == 2 and entries[0] == entries[1] and entries[0]["ent_coef"] == 0.001
