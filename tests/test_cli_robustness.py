"""The command line under bad input, damaged files and signals (issue 6).

* Bad input (unknown env ids, algorithms, agents, malformed ``--env-kwargs``, bad scenario
  values, missing or corrupted hyperparameter files, unwritable output folders) and damaged run
  files (model, VecNormalize statistics, resume state, config) give **one line** on stderr,
  ``frictiongym <command>: error: ...``, exit code 2 and no traceback.
* ``frictiongym train`` stopped by SIGINT or SIGTERM exits with 130 and leaves a loadable
  model, its statistics and config, and intact checkpoints.
* The atomic-write helpers keep the previous file when the writer fails or the process is
  killed mid-write.

Most cases call :func:`frictiongym.cli.main` in this process (the error handling under test is
``main``'s); a few run ``python -m frictiongym.cli`` (and the console script, if installed) to
cover the entry points. The two training runs that are interrupted run concurrently and also
provide the run folders that the damaged-file cases copy and corrupt.
"""

from __future__ import annotations

import importlib.util
import json
import pickle
import shutil
import signal
import subprocess
import sys
import time
import zipfile
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest
from train_helpers import write_tiny_hyperparams

from frictiongym.cli import main

IDEAL = "frictiongym/FrictionDamperIdeal-v0"
#: Cheap flags for ``eval`` so a case that (wrongly) ran would still finish quickly.
EVAL_FLAGS = ["--quick", "--no-figures", "--no-cache", "--no-progress", "--agents"]


def _in_process(capsys: pytest.CaptureFixture[str], argv: list[str]) -> tuple[int, str]:
    try:
        rc = main(argv)
    except SystemExit as exc:  # argparse
        rc = int(exc.code or 0)
    return rc, capsys.readouterr().err


def _assert_one_line_error(rc: int, err: str, command: str, needle: str) -> None:
    assert "Traceback" not in err, err
    assert rc == 2, err
    lines = [line for line in err.strip().splitlines() if "warn" not in line.lower()]
    assert len(lines) == 1, err
    assert lines[0].startswith(f"frictiongym {command}: error:"), lines[0]
    assert needle in lines[0], lines[0]


@pytest.fixture
def files(tmp_path: Path) -> dict[str, Path]:
    a_file = tmp_path / "a_file"
    a_file.write_text("not a folder\n")
    binary = tmp_path / "binary.yml"
    binary.write_bytes(b"\x00\x01\xfe garbage")
    bad_yaml = tmp_path / "bad.yml"
    bad_yaml.write_text("frictiongym/FrictionDamperIdeal-v0: [1, 2\n")
    not_a_run = tmp_path / "not_a_run"
    not_a_run.mkdir()
    # run folders whose config.yaml is damaged (read before the model is: the model may be junk)
    bad_config = tmp_path / "bad_config_run"
    list_config = tmp_path / "list_config_run"
    for run, config in ((bad_config, "algo: ppo\nframe_stack: many\n"), (list_config, "- ppo\n- 1\n")):
        run.mkdir()
        (run / "model.zip").write_bytes(b"not a zip")
        (run / "config.yaml").write_text(config)
    return {
        "a_file": a_file,
        "binary": binary,
        "bad_yaml": bad_yaml,
        "not_a_run": not_a_run,
        "bad_config_run": bad_config,
        "list_config_run": list_config,
        "tmp": tmp_path,
    }


#: (argv with {placeholders} from the ``files`` fixture, needle the error line must contain)
BAD_INPUT = {
    "train_unknown_env": (["train", "--env", "nosuch/Env-v0"], "--env"),
    "train_unknown_algo": (["train", "--algo", "a2c"], "--algo"),
    "train_env_kwargs_no_equals": (["train", "--env-kwargs", "frequency"], "--env-kwargs"),
    "train_env_kwargs_not_identifier": (["train", "--env-kwargs", "1x=2"], "--env-kwargs"),
    "train_env_kwargs_unknown_key": (["train", "--env-kwargs", "foo=1"], "foo"),
    "train_env_kwargs_bad_value": (["train", "--env-kwargs", "params.frequency=-5"], "frequency"),
    "train_env_kwargs_inf_param": (["train", "--env-kwargs", "params={'stiffness': 1e999}"], "stiffness"),
    "train_env_kwargs_params_not_literal": (["train", "--env-kwargs", "params={'mass': float('nan')}"], "params"),
    "train_env_kwargs_zero_mass": (["train", "--env-kwargs", "params={'mass': 0.0}"], "mass"),
    "train_env_kwargs_unknown_param": (["train", "--env-kwargs", "params={'bogus': 1}"], "bogus"),
    "train_env_kwargs_params_not_dict": (["train", "--env-kwargs", "params=[1, 2]"], "params"),
    "train_env_kwargs_control_rate_text": (["train", "--env-kwargs", "control_rate=fast"], "control_rate"),
    "train_missing_hyperparams": (["train", "--hyperparams", "{tmp}/missing.yml"], "missing.yml"),
    "train_binary_hyperparams": (["train", "--hyperparams", "{binary}"], ""),  # the message does not name the file
    "train_invalid_yaml_hyperparams": (["train", "--hyperparams", "{bad_yaml}"], "bad.yml"),
    "train_resume_missing": (["train", "--resume", "{tmp}/missing_run"], "missing_run"),
    "train_resume_not_a_run": (["train", "--resume", "{not_a_run}"], "not_a_run"),
    "train_out_is_a_file": (["train", "--out", "{a_file}", "--timesteps", "64"], "a_file"),
    "train_out_under_a_file": (["train", "--out", "{a_file}/runs", "--timesteps", "64"], "a_file"),
    "train_out_read_only": (
        ["train", "--out", "/proc/frictiongym_runs", "--timesteps", "64"],
        "/proc/frictiongym_runs",
    ),
    "train_bad_device": (["train", "--device", "quantum"], "--device"),
    "eval_unknown_agent": (["eval", *EVAL_FLAGS, "nosuch"], "nosuch"),
    "eval_unknown_env": (["eval", "--env", "nosuch/Env-v0", *EVAL_FLAGS, "constant:0"], "nosuch/Env-v0"),
    "eval_env_kwargs_no_equals": (["eval", "--env-kwargs", "amplitude", *EVAL_FLAGS, "constant:0"], "--env-kwargs"),
    "eval_env_kwargs_unknown_key": (["eval", "--env-kwargs", "foo=1", *EVAL_FLAGS, "constant:0"], "foo"),
    "eval_missing_model": (["eval", *EVAL_FLAGS, "ppo:{tmp}/missing_run"], "missing_run"),
    # a run's config.yaml is read by the one config loader: file, line and key named
    "eval_run_config_bad_type": (["eval", *EVAL_FLAGS, "ppo:{bad_config_run}"], "line 2, key 'frame_stack'"),
    "eval_run_config_not_a_mapping": (["eval", *EVAL_FLAGS, "sb3:{list_config_run}"], "must hold a mapping"),
    "eval_out_is_a_file": (["eval", "--out", "{a_file}", *EVAL_FLAGS, "constant:0"], "a_file"),
    "eval_out_under_a_file": (["eval", "--out", "{a_file}/eval", *EVAL_FLAGS, "constant:0"], "a_file"),
    "compare_unknown_scenario": (["compare", "--quick", "--scenarios", "nosuch"], "nosuch"),
    "compare_out_is_a_file": (["compare", "--quick", "--out", "{a_file}"], "a_file"),
    "paper_out_is_a_file": (["paper", "--quick", "--no-figures", "--out", "{a_file}"], "a_file"),
    "paper_bad_param": (["paper", "--quick", "--no-figures", "--param", "mass=-1", "--out", "{tmp}/paper"], "mass"),
    "paper_unknown_param": (
        ["paper", "--quick", "--no-figures", "--param", "bogus=1", "--out", "{tmp}/paper"],
        "bogus",
    ),
    "simulate_unknown_param": (["simulate", "--param", "bogus=1"], "bogus"),
    "eval_env_kwargs_nan": (["eval", "--env-kwargs", "params.frequency=nan", *EVAL_FLAGS, "constant:0"], "frequency"),
    "eval_env_kwargs_bool_param": (["eval", "--env-kwargs", "params.mass=True", *EVAL_FLAGS, "constant:0"], "mass"),
    "eval_env_kwargs_params_int": (["eval", "--env-kwargs", "params=5", *EVAL_FLAGS, "constant:0"], "params"),
    "eval_env_kwargs_three_dots": (["eval", "--env-kwargs", "a.b.c=1", *EVAL_FLAGS, "constant:0"], "--env-kwargs"),
    "eval_env_kwargs_empty_field": (["eval", "--env-kwargs", "params.=1", *EVAL_FLAGS, "constant:0"], "--env-kwargs"),
    "eval_env_kwargs_twice": (
        ["eval", "--env-kwargs", "params.mass=1", "params.mass=2", *EVAL_FLAGS, "constant:0"],
        "params.mass given twice",
    ),
    "eval_env_kwargs_excitation_int": (
        ["eval", "--env-kwargs", "excitation=5", *EVAL_FLAGS, "constant:0"],
        "excitation",
    ),
    "eval_env_kwargs_bool_not_int": (["eval", "--env-kwargs", "full_state=2", *EVAL_FLAGS, "constant:0"], "full_state"),
    "eval_env_kwargs_phase": (["eval", "--env-kwargs", "params.phase=1", *EVAL_FLAGS, "constant:0"], "phase"),
    "eval_env_kwargs_complex": (
        ["eval", "--env-kwargs", "params.frequency=8e1j", *EVAL_FLAGS, "constant:0"],
        "frequency",
    ),
    # the shipped policies: a wrong, empty or path-like name is refused by name, never read as a path
    "eval_pretrained_unknown": (["eval", *EVAL_FLAGS, "pretrained:nosuch"], "unknown pretrained policy 'nosuch'"),
    "eval_pretrained_empty": (["eval", *EVAL_FLAGS, "pretrained:"], "needs a name"),
    "eval_pretrained_bare": (["eval", *EVAL_FLAGS, "pretrained"], "needs a name"),
    "eval_pretrained_path": (["eval", *EVAL_FLAGS, "pretrained:../ppo-ideal-80hz"], "unknown pretrained policy"),
    "eval_pretrained_case": (["eval", *EVAL_FLAGS, "pretrained:PPO-IDEAL-80HZ"], "unknown pretrained policy"),
    "eval_pretrained_options": (["eval", *EVAL_FLAGS, "pretrained:ppo-ideal-80hz:x=1"], "unknown pretrained policy"),
    "eval_pretrained_wrong_actuator": (
        ["eval", "--env", "frictiongym/FrictionDamper-v0", *EVAL_FLAGS, "pretrained:ppo-ideal-80hz"],
        "cannot act",
    ),
    "models_unknown": (["models", "nosuch"], "unknown pretrained policy 'nosuch'"),
    "models_empty": (["models", ""], "unknown pretrained policy ''"),
    "models_path": (["models", "../../etc"], "unknown pretrained policy"),
    "models_json_unknown": (["models", "--json", "nosuch"], "unknown pretrained policy 'nosuch'"),
}

#: ``sweep STUDY --dry-run`` on malformed study files: (file text, needle of the error line).
#: The dry run reads and checks the whole study (Ray is not needed); nothing is trained.
_STUDY = "name: x\nscenarios: [frictiongym/FrictionDamperIdeal-v0]\nalgos: [ppo]\nseeds: [0]\n"
BAD_STUDIES = {
    "empty": ("", "give scenarios"),
    "a_list": ("- a\n- b\n", "must hold a mapping"),
    "a_number": ("3\n", "must hold a mapping"),
    "no_scenarios": ("name: x\nalgos: [ppo]\nseeds: [0]\n", "give scenarios"),
    "unknown_key": (_STUDY + "bogus: 1\n", "key 'bogus'"),
    "seeds_text": (_STUDY.replace("seeds: [0]", "seeds: zero"), "key 'seeds'"),
    "seeds_negative": (_STUDY.replace("seeds: [0]", "seeds: [-1]"), "seeds"),
    "seeds_empty": (_STUDY.replace("seeds: [0]", "seeds: []"), "seeds"),
    "algos_empty": (_STUDY.replace("algos: [ppo]", "algos: []"), "algos"),
    "algo_unknown": (_STUDY.replace("algos: [ppo]", "algos: [dqn]"), "dqn"),
    "scenarios_a_number": (_STUDY.replace("[frictiongym/FrictionDamperIdeal-v0]", "3"), "scenarios"),
    "scenario_unknown": (_STUDY.replace("frictiongym/FrictionDamperIdeal-v0", "nosuch/Env-v0"), "nosuch/Env-v0"),
    "timesteps_negative": (_STUDY + "timesteps: -5\n", "timesteps"),
    "timesteps_zero": (_STUDY + "timesteps: 0\n", "timesteps"),
    "timesteps_fraction": (_STUDY + "timesteps: 1.5\n", "timesteps"),
    "timesteps_nan": (_STUDY + "timesteps: .nan\n", "timesteps"),
    "timesteps_inf": (_STUDY + "timesteps: .inf\n", "timesteps"),
    "timesteps_bool": (_STUDY + "timesteps: true\n", "timesteps"),
    "timesteps_yaml_text": (_STUDY + "timesteps: 1e6\n", "YAML reads 1e6 as text"),
    "timesteps_per_algo_negative": (_STUDY + "timesteps: {ppo: -100}\n", "ppo"),
    "timesteps_per_unknown_algo": (_STUDY + "timesteps: {dqn: 100}\n", "dqn"),
    "n_envs_negative": (_STUDY + "n_envs: -2\n", "n_envs"),
    "eval_freq_negative": (_STUDY + "eval_freq: -2\n", "eval_freq"),
    "eval_episodes_negative": (_STUDY + "eval_episodes: -2\n", "eval_episodes"),
    "frames_per_s_negative": (_STUDY + "frames_per_s: {ppo: -1}\n", "frames_per_s"),
    "grid_not_lists": (_STUDY + "grid: {learning_rate: 3}\n", "grid"),
    "search_unknown_key": (_STUDY + "search: {trials: -1}\n", "trials"),
    "hyperparams_missing": (_STUDY + "hyperparams: nosuch.yml\n", "nosuch.yml"),
    "name_a_path": (_STUDY.replace("name: x", "name: ../../x"), "name"),
    "evaluate_seeds_negative": (_STUDY + "evaluate: {seeds: -1}\n", "evaluate.seeds"),
    "entries_a_mapping": ("name: x\nentries: {algos: [ppo]}\n", "key 'entries'"),
    "entries_empty": ("name: x\nentries: []\n", "entries"),
    "entries_a_number": ("name: x\nentries: [3]\n", "entries[0]"),
    "entry_unknown_key": ("name: x\nentries:\n  - {algos: [ppo], suite: frequency, bogus: 1}\n", "bogus"),
    "entry_unknown_algo": ("name: x\nentries:\n  - {algos: [dqn], suite: frequency}\n", "dqn"),
    "entry_unknown_suite": ("name: x\nentries:\n  - {algos: [ppo], suite: nosuch}\n", "nosuch"),
    "entry_suite_a_folder": ("name: x\nentries:\n  - {algos: [ppo], suite: /etc}\n", "/etc"),
    "entry_no_scenarios": ("name: x\nentries:\n  - {algos: [ppo]}\n", "entries[0]"),
    "entry_both": (
        "name: x\nentries:\n  - {algos: [ppo], suite: frequency, scenarios: [frictiongym/FrictionDamperIdeal-v0]}\n",
        "entries[0]",
    ),
    "entry_timesteps_negative": (
        "name: x\nentries:\n  - {algos: [ppo], suite: frequency, timesteps: -10}\n",
        "timesteps",
    ),
    "entry_seeds_negative": ("name: x\nentries:\n  - {algos: [ppo], suite: frequency, seeds: [-1]}\n", "seeds"),
    "entry_train_unknown": ("name: x\nentries:\n  - {algos: [ppo], suite: frequency, train: bogus}\n", "train"),
    "entries_and_scenarios": (
        "name: x\nentries:\n  - {algos: [ppo], suite: frequency}\nscenarios: [frictiongym/FrictionDamperIdeal-v0]\n",
        "one of them",
    ),
}


@pytest.mark.parametrize("case", sorted(BAD_STUDIES))
def test_malformed_study_files_give_one_line_and_exit_2(
    capsys: pytest.CaptureFixture[str], tmp_path: Path, case: str
) -> None:
    text, needle = BAD_STUDIES[case]
    study = tmp_path / "study.yml"
    study.write_text(text)
    rc, err = _in_process(capsys, ["sweep", str(study), "--dry-run"])
    _assert_one_line_error(rc, err, "sweep", needle)


def test_a_missing_study_file_is_named(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    rc, err = _in_process(capsys, ["sweep", str(tmp_path / "nosuch.yml"), "--dry-run"])
    _assert_one_line_error(rc, err, "sweep", "nosuch.yml")
    # a folder where the study file should be: refused in one line too
    rc, err = _in_process(capsys, ["sweep", str(tmp_path), "--dry-run"])
    _assert_one_line_error(rc, err, "sweep", str(tmp_path))


def _argv(template: list[str], files: dict[str, Path]) -> list[str]:
    out = []
    for arg in template:
        for key, path in files.items():
            arg = arg.replace("{" + key + "}", str(path))
        out.append(arg)
    return out


@pytest.mark.parametrize("case", sorted(BAD_INPUT))
def test_bad_input_gives_one_line_and_exit_2(
    capsys: pytest.CaptureFixture[str], files: dict[str, Path], case: str
) -> None:
    template, needle = BAD_INPUT[case]
    argv = _argv(template, files)
    rc, err = _in_process(capsys, argv)
    if importlib.util.find_spec("torch") is None and "frictiongym[train]" in err:
        pytest.skip("the core install: the command stops first at its check for the train extra")
    _assert_one_line_error(rc, err, argv[0], needle)


def test_argparse_errors_exit_2_without_traceback(capsys: pytest.CaptureFixture[str]) -> None:
    """argparse's own errors (unknown command, non-integer counts): usage plus one error line."""
    for argv in (["nosuch"], ["train", "--timesteps", "-5"], ["train", "--n-envs", "zero"], ["eval", "--seeds", "x"]):
        rc, err = _in_process(capsys, argv)
        assert rc == 2 and "Traceback" not in err, (argv, err)
        assert sum("error:" in line for line in err.splitlines()) == 1, (argv, err)
        assert err.strip().splitlines()[-1].startswith("frictiongym"), (argv, err)


@pytest.mark.slow
def test_entry_points_in_fresh_processes(tmp_path: Path) -> None:
    """``python -m frictiongym.cli`` and the console script give the same one-line errors."""
    commands = [
        [sys.executable, "-m", "frictiongym.cli", "train", "--env", "nosuch/Env-v0"],
        [sys.executable, "-m", "frictiongym.cli", "eval", *EVAL_FLAGS, "nosuch"],
        [sys.executable, "-m", "frictiongym.cli", "train", "--env-kwargs", "params={'mass': -1.0}"],
    ]
    script = shutil.which("frictiongym")
    if script is not None:
        commands.append([script, "train", "--algo", "a2c"])
    procs = [
        subprocess.Popen(c, cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True) for c in commands
    ]
    for cmd, proc in zip(commands, procs, strict=True):
        _, err = proc.communicate(timeout=300)
        command = cmd[3] if cmd[0] == sys.executable else cmd[1]
        _assert_one_line_error(proc.returncode, err, command, "")


# ---------------------------------------------------------------------------- interrupted training
def _restore_default_sigint() -> None:
    # a process started from a background job inherits SIGINT ignored; Python then installs no
    # KeyboardInterrupt handler. The test is about train's handling, so give it the default.
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def _wait_for(predicate: Callable[[], bool], timeout: float, what: str, procs: list[subprocess.Popen]) -> None:
    deadline = time.monotonic() + timeout
    while not predicate():
        for proc in procs:
            if proc.poll() is not None:
                raise AssertionError(
                    f"training ended early ({what}): rc={proc.returncode}, {proc.stderr.read() if proc.stderr else ''}"
                )
        if time.monotonic() > deadline:
            raise AssertionError(f"timed out waiting for {what}")
        time.sleep(0.2)


@pytest.fixture(scope="module")
def interrupted_runs(tmp_path_factory: pytest.TempPathFactory) -> dict[str, tuple[Path, int, str]]:
    """Two tiny PPO runs (SIGINT, SIGTERM), each stopped once a periodic checkpoint exists."""
    pytest.importorskip("stable_baselines3")
    base = tmp_path_factory.mktemp("interrupted")
    hp = write_tiny_hyperparams(base)
    procs: dict[str, subprocess.Popen[str]] = {}
    for sig in ("SIGINT", "SIGTERM"):
        argv = [sys.executable, "-m", "frictiongym.cli", "train", "--env", IDEAL, "--hyperparams", str(hp),
                "--timesteps", "10000000", "--checkpoint-freq", "256", "--eval-freq", "0", "--quiet",
                "--out", str(base), "--name", sig, "--env-kwargs", "episode_duration=0.05"]  # fmt: skip
        procs[sig] = subprocess.Popen(
            argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, preexec_fn=_restore_default_sigint
        )
    results = {}
    try:
        for sig, proc in procs.items():
            run = base / sig
            _wait_for(
                lambda run=run: any((run / "checkpoints").glob("resume_*_steps.pkl")),
                240.0,
                f"{sig} checkpoint",
                [proc],
            )
            time.sleep(0.5)  # into the next rollout
            proc.send_signal(getattr(signal, sig))
        for sig, proc in procs.items():
            _, err = proc.communicate(timeout=240)
            results[sig] = (base / sig, proc.returncode, err)
    finally:
        for proc in procs.values():
            if proc.poll() is None:
                proc.kill()
                proc.wait()
    return results


@pytest.mark.slow
@pytest.mark.parametrize("sig", ["SIGINT", "SIGTERM"])
def test_interrupted_training_leaves_a_loadable_model_and_config(interrupted_runs: dict, sig: str) -> None:
    from frictiongym.train.config import TrainConfig
    from frictiongym.train.trainer import load_run

    run, rc, err = interrupted_runs[sig]
    assert rc == 130, err
    assert "Traceback" not in err, err
    assert "frictiongym train: interrupted" in err
    status = json.loads((run / "status.json").read_text())
    assert status["state"] == "interrupted" and status["timesteps"] > 256
    config = TrainConfig.from_yaml(run / "config.yaml")
    assert config.env_id == IDEAL
    model, norm, loaded_config = load_run(run)
    assert model.num_timesteps == status["timesteps"]
    assert norm is not None and loaded_config == config
    obs = norm.normalize_obs(np.zeros((1, 7), np.float32))
    action, _ = model.predict(obs, deterministic=True)
    assert action.shape == (1, 1) and np.isfinite(action).all()
    # every checkpoint file is complete: no half-written zip or pickle under its final name
    checkpoints = sorted((run / "checkpoints").iterdir())
    assert any(p.name.startswith("model_") for p in checkpoints)
    for path in checkpoints:
        if path.name.startswith("."):
            continue  # a temporary file of an unfinished write is allowed, never a torn final one
        if path.suffix == ".zip":
            with zipfile.ZipFile(path) as zf:
                assert zf.testzip() is None, path
        else:
            with path.open("rb") as fh:
                pickle.load(fh)


# ---------------------------------------------------------------------------- damaged run files
def _random_bytes(path: Path) -> None:
    path.write_bytes(np.random.default_rng(1).bytes(max(64, path.stat().st_size // 4)))


def _truncate(path: Path) -> None:
    path.write_bytes(path.read_bytes()[: path.stat().st_size // 2])


def _empty(path: Path) -> None:
    path.write_bytes(b"")


def _untouched(path: Path) -> None:
    pass


#: name -> (file in the run folder to damage (glob), damage, command builder)
DAMAGED = {
    "resume_model_random_bytes": ("checkpoints/model_*_steps.zip", _random_bytes, "resume"),
    "resume_model_empty": ("checkpoints/model_*_steps.zip", _empty, "resume"),
    "resume_model_truncated": ("checkpoints/model_*_steps.zip", _truncate, "resume"),
    "resume_vecnormalize_truncated": ("checkpoints/vecnormalize_*_steps.pkl", _truncate, "resume"),
    "resume_vecnormalize_empty": ("checkpoints/vecnormalize_*_steps.pkl", _empty, "resume"),
    "resume_state_random_bytes": ("checkpoints/resume_*_steps.pkl", _random_bytes, "resume_exact"),
    "resume_config_random_bytes": ("config.yaml", _random_bytes, "resume"),
    "eval_model_random_bytes": ("model.zip", _random_bytes, "eval"),
    "eval_model_empty": ("model.zip", _empty, "eval"),
    "eval_vecnormalize_random_bytes": ("vecnormalize.pkl", _random_bytes, "eval"),
    "eval_vecnormalize_empty": ("vecnormalize.pkl", _empty, "eval"),
    "eval_model_truncated": ("model.zip", _truncate, "eval"),
    "eval_wrong_algorithm": ("model.zip", _untouched, "eval_as_sac"),  # a PPO run loaded as sac:RUN
}


def _damaged_run(
    interrupted_runs: dict, tmp_path: Path, pattern: str, damage: Callable[[Path], None], command: str
) -> Path:
    source = interrupted_runs["SIGTERM"][0]
    run = tmp_path / "run"
    shutil.copytree(source, run)
    if command == "resume_exact":
        # resume from the last periodic checkpoint (which has a resume state): drop the interrupt's
        last = max(int(p.name.split("_")[1]) for p in (run / "checkpoints").glob("resume_*_steps.pkl"))
        for p in (run / "checkpoints").glob("*_steps.*"):
            if int(p.name.split("_")[-2]) > last:
                p.unlink()
    targets = sorted(run.glob(pattern))
    assert targets, pattern
    for target in targets:
        damage(target)
    return run


def _damaged_argv(run: Path, command: str) -> list[str]:
    if command.startswith("resume"):
        # a few frames past the last checkpoint, whatever frame the interrupt hit: a target at or
        # below it is "nothing to resume" (exit 0) and would load no file; small, in case it wrongly runs
        trained = max(int(p.name.split("_")[-2]) for p in (run / "checkpoints").glob("*_steps.*"))
        return ["train", "--resume", str(run), "--timesteps", str(trained + 512), "--quiet"]
    algo = "sac" if command == "eval_as_sac" else "ppo"
    return ["eval", "--env", IDEAL, "--out", str(run.parent / "eval"), *EVAL_FLAGS, f"{algo}:{run}"]


@pytest.mark.slow
@pytest.mark.parametrize("case", sorted(DAMAGED))
def test_damaged_run_files_give_one_line_and_exit_2(
    capsys: pytest.CaptureFixture[str], interrupted_runs: dict, tmp_path: Path, case: str
) -> None:
    pattern, damage, command = DAMAGED[case]
    run = _damaged_run(interrupted_runs, tmp_path, pattern, damage, command)
    argv = _damaged_argv(run, command)
    rc, err = _in_process(capsys, argv)
    _assert_one_line_error(rc, err, argv[0], "")


@pytest.mark.slow  # a fresh process
def test_a_closed_stdout_pipe_is_no_error() -> None:
    """``frictiongym models | head -1``: the reader went away; no error line, exit 141 (128 + SIGPIPE)."""
    proc = subprocess.Popen(
        [sys.executable, "-m", "frictiongym", "models", "ppo-ideal-80hz"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
    )
    assert proc.stdout is not None and proc.stderr is not None
    proc.stdout.close()  # before the command writes: its first flush meets a closed pipe
    err = proc.stderr.read().decode()
    assert proc.wait(timeout=120) == 141 and err == "", err


# ---------------------------------------------------------------------------- atomic writes
class _Boom(RuntimeError):
    pass


def _fail_eval_write(monkeypatch: pytest.MonkeyPatch, target: Path) -> None:
    from frictiongym.envs import io as eval_io

    def boom(fd: int) -> None:  # the data is in the temporary file, the rename has not happened
        raise _Boom

    monkeypatch.setattr(eval_io.os, "fsync", boom)
    eval_io.atomic_write_bytes(target, b'{"half": ')


def _fail_train_write(monkeypatch: pytest.MonkeyPatch, target: Path) -> None:
    from frictiongym.train.run_dir import atomic_write

    def writer(p: Path) -> None:
        p.write_bytes(b'{"half": ')
        raise _Boom

    atomic_write(target, writer)


@pytest.mark.parametrize("fail", [_fail_eval_write, _fail_train_write], ids=["eval.io", "train.run_dir"])
def test_atomic_write_keeps_the_old_file_when_the_write_fails(
    monkeypatch: pytest.MonkeyPatch, tmp_path: Path, fail: Callable[[pytest.MonkeyPatch, Path], None]
) -> None:
    target = tmp_path / "results.json"
    target.write_bytes(b'{"good": 1}\n')
    with pytest.raises(_Boom):
        fail(monkeypatch, target)
    assert target.read_bytes() == b'{"good": 1}\n'
    assert [p.name for p in tmp_path.iterdir()] == ["results.json"]  # no temporary left behind


#: Writes a file atomically and stops mid-write (prints "writing"), to be killed with SIGKILL.
KILLED_WRITER = """
import sys, time
from pathlib import Path
target = Path(sys.argv[1])
def stall(*args):
    print("writing", flush=True)
    time.sleep(60)
if sys.argv[2] == "train":
    from frictiongym.train.run_dir import atomic_write
    def slow(p):
        with open(p, "wb") as fh:
            fh.write(b"x" * 100000)
            fh.flush()
            stall()
    atomic_write(target, slow)
else:
    import frictiongym.envs.io as io
    io.os.fsync = stall
    io.atomic_write_bytes(target, b"x" * 100000)
"""


@pytest.mark.slow
@pytest.mark.parametrize("kind", ["eval", "train"])
def test_atomic_write_survives_sigkill_mid_write(tmp_path: Path, kind: str) -> None:
    target = tmp_path / "model.zip"
    target.write_bytes(b"the good model")
    proc = subprocess.Popen([sys.executable, "-c", KILLED_WRITER, str(target), kind], stdout=subprocess.PIPE, text=True)
    assert proc.stdout is not None
    assert proc.stdout.readline().strip() == "writing"
    proc.kill()
    proc.wait(timeout=60)
    proc.stdout.close()
    assert target.read_bytes() == b"the good model"
