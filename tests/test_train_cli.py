"""``frictiongym train`` on the command line: end to end on a tiny budget, resume, SIGTERM,
and one-line errors (exit code 2, no traceback) for bad flags."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from train_helpers import ROLLOUT, write_tiny_hyperparams

from frictiongym.cli import main
from frictiongym.train.run_dir import RunDir
from frictiongym.train.trainer import load_run

pytestmark = pytest.mark.slow  # trains models through the CLI, in subprocesses

SHORT = ["--env-kwargs", "episode_duration=0.05"]


def one_line_error(capsys: pytest.CaptureFixture[str], argv: list[str]) -> str:
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1, err
    assert err.startswith(f"frictiongym {argv[0]}: error: ") and "Traceback" not in err
    return err


@pytest.mark.parametrize(
    ("flags", "expected"),
    [
        (["--env", "CartPole-v1"], "--env must be one of frictiongym/FrictionDamper-v0"),
        (["--algo", "a2c"], "--algo must be one of ppo, sac, td3"),
        (["--env-kwargs", "frequency"], "--env-kwargs expects key=value pairs"),
        (["--env-kwargs", "2x=1"], "--env-kwargs expects key=value pairs"),
        (["--env-kwargs", "bogus=1"], "--env-kwargs: "),
        (["--env-kwargs", "params.frequency=-5"], "frequency must lie in"),
        (["--resume", "/nonexistent/run"], "--resume expects a run folder"),
        (["--timesteps", "abc"], "--timesteps expects a positive integer, got 'abc'"),
        (["--timesteps", "0"], "--timesteps expects a positive integer"),
        (["--n-envs", "2.5"], "--n-envs expects a positive integer"),
        (["--seed", "-1"], "--seed expects an integer >= 0"),
        (["--device", "gpu"], "--device must be one of cpu, auto"),
        (["--hyperparams", "/nonexistent.yml"], "does not exist"),
    ],
)
def test_bad_flags_give_one_line_errors(
    capsys: pytest.CaptureFixture[str], tmp_path: Path, flags: list[str], expected: str
) -> None:
    err = one_line_error(capsys, ["train", "--out", str(tmp_path), *flags])
    assert expected in err
    assert not any(tmp_path.iterdir()), "a rejected command creates no run folder"


def test_train_and_resume_from_the_command_line(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    hp = write_tiny_hyperparams(tmp_path)
    argv = [
        "train",
        "--hyperparams",
        str(hp),
        "--timesteps",
        str(ROLLOUT),
        "--seed",
        "1",
        "--out",
        str(tmp_path / "runs"),
        "--name",
        "r",
    ]
    assert main([*argv, *SHORT, "--eval-freq", str(ROLLOUT), "--quiet"]) == 0
    run = RunDir(tmp_path / "runs" / "r")
    for path in (run.config, run.model, run.vecnormalize, run.monitor, run.evaluations, run.status):
        assert path.is_file(), path
    assert any(run.tensorboard.rglob("events.out.tfevents.*")) and run.checkpoint_steps() == [ROLLOUT]
    assert main(["train", "--resume", str(run.path), "--timesteps", str(2 * ROLLOUT)]) == 0
    out = capsys.readouterr().out
    assert f"finished at {2 * ROLLOUT} frames" in out and str(run.path) in out
    model, norm, config = load_run(run.path)
    assert model.num_timesteps == 2 * ROLLOUT and norm is not None and config.seed == 1
    err = one_line_error(capsys, ["train", "--resume", str(run.path), "--hyperparams", str(hp)])
    assert "drop --hyperparams" in err


def test_sigterm_leaves_a_usable_model_and_config(tmp_path: Path) -> None:
    hp = write_tiny_hyperparams(tmp_path)
    out = tmp_path / "runs"
    cmd = [
        sys.executable,
        "-m",
        "frictiongym.cli",
        "train",
        "--hyperparams",
        str(hp),
        "--timesteps",
        "100000000",
        "--out",
        str(out),
        "--name",
        "r",
        "--checkpoint-freq",
        str(ROLLOUT),
        "--eval-freq",
        "0",
        "--quiet",
        *SHORT,
    ]
    proc = subprocess.Popen(
        cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env={**os.environ, "PYTHONWARNINGS": "ignore"}
    )
    run = RunDir(out / "r")
    deadline = time.monotonic() + 60
    while not run.checkpoint_steps() and time.monotonic() < deadline and proc.poll() is None:
        time.sleep(0.1)
    assert run.checkpoint_steps(), "training did not reach its first checkpoint"
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err
    assert "interrupted at" in err and "Traceback" not in err
    status = run.read_status()
    assert status["state"] == "interrupted" and status["timesteps"] >= ROLLOUT
    model, norm, config = load_run(run.path)
    assert model.num_timesteps == status["timesteps"] and norm is not None and config.total_timesteps == 100_000_000
    assert run.last_checkpoint() == status["timesteps"]
    assert not list(run.path.rglob(".*.tmp*"))


def test_a_scenario_file_without_env_id_trains_under_its_presets_id(tmp_path: Path) -> None:
    """A file written from ``Scenario.to_dict()`` of a scenario built from keywords has no
    ``env_id``; training takes the id of its preset (which keys the hyperparameter file), and
    ``--env-kwargs`` takes YAML's ``true`` as the scenario files do."""
    import yaml

    from frictiongym.cli import build_parser
    from frictiongym.cli.commands.train import config_from_args
    from frictiongym.envs.scenario import Scenario
    from frictiongym.train.config import resolve_config

    hp = write_tiny_hyperparams(tmp_path)
    for preset, env_id in (("paper", "frictiongym/FrictionDamper-v0"), ("ideal", "frictiongym/FrictionDamperIdeal-v0")):
        data = Scenario.from_kwargs(preset=preset, params={"frequency": 30.0}).to_dict()
        assert "env_id" not in data
        path = tmp_path / f"{preset}.yml"
        path.write_text(yaml.safe_dump(data))
        argv = ["train", "--scenario", str(path), "--env-kwargs", "obs_frequency=true", "--hyperparams", str(hp)]
        args = build_parser().parse_args(argv)
        config = config_from_args(args, args.algo, args.env)
        assert config.scenario.env_id == env_id
        assert (config.scenario.preset, config.scenario.params.frequency, config.scenario.obs_frequency) == (
            preset,
            30.0,
            True,
        )
        # the same for the API: resolve_config on a scenario built from keywords
        direct = resolve_config("ppo", Scenario.from_kwargs(preset=preset), hyperparams_file=hp)
        assert direct.env_id == env_id and direct.scenario.env_id == env_id


def test_a_signal_during_a_save_takes_effect_once_the_files_are_written(tmp_path: Path) -> None:
    """Ctrl-C or SIGTERM while a checkpoint or model is written is held until the write is
    whole, then raised as KeyboardInterrupt (inside torch.save it left the zip writer raising a
    RuntimeError that no interrupt path caught, and the run ended without its final save)."""
    from frictiongym.train.callbacks import save_model
    from frictiongym.train.signals import interrupts_deferred

    # the handlers this process started with (a shell's background job inherits SIGINT ignored)
    before = (signal.getsignal(signal.SIGINT), signal.getsignal(signal.SIGTERM))

    class Model:  # what save_model uses of an SB3 model
        def save(self, path: Path) -> None:
            with open(path, "wb") as f:
                f.write(b"first half ")
                os.kill(os.getpid(), signal.SIGINT)
                time.sleep(0.05)  # delivered (and held) before the write goes on
                f.write(b"second half")

        def get_env(self) -> None:
            return None

    target = tmp_path / "model.zip"
    with pytest.raises(KeyboardInterrupt, match="SIGINT"):
        save_model(Model(), target, tmp_path / "vecnormalize.pkl")
    assert target.read_bytes() == b"first half second half"
    # nested blocks hold nothing of their own: the outermost re-delivers, once, at its end
    reached = False
    with pytest.raises(KeyboardInterrupt, match="SIGTERM"):
        with interrupts_deferred():
            with interrupts_deferred():
                os.kill(os.getpid(), signal.SIGTERM)
                time.sleep(0.05)
            reached = True
    assert reached
    assert (signal.getsignal(signal.SIGINT), signal.getsignal(signal.SIGTERM)) == before  # restored
