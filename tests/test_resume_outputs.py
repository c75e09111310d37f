"""Issue 24, items 4-5: resume is idempotent and refuses without touching the run; outputs
cannot be lost or mixed (``eval`` into a folder with earlier results)."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest
from train_helpers import ROLLOUT, write_tiny_hyperparams

import frictiongym
from frictiongym.cli import main

IDEAL = frictiongym.ENV_IDS[1]
SHORT = ["--env-kwargs", "episode_duration=0.05"]


def _one_line_error(capsys: pytest.CaptureFixture[str], argv: list[str]) -> str:
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "Traceback" not in err, err
    return err


def _snapshot(folder: Path) -> dict[str, bytes]:
    return {str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()}


@pytest.fixture(scope="module")
def finished_run(tmp_path_factory: pytest.TempPathFactory) -> Path:
    pytest.importorskip("stable_baselines3")
    tmp = tmp_path_factory.mktemp("run")
    hp = write_tiny_hyperparams(tmp)
    argv = ["train", "--hyperparams", str(hp), "--timesteps", str(ROLLOUT), "--out", str(tmp / "runs")]
    assert main([*argv, "--name", "r", *SHORT, "--eval-freq", "0", "--quiet"]) == 0
    return tmp / "runs" / "r"


@pytest.mark.slow
def test_resume_of_a_finished_run_says_so_and_changes_nothing(
    finished_run: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    run = shutil.copytree(finished_run, tmp_path / "r")
    before = _snapshot(run)
    for extra in ([], ["--timesteps", str(ROLLOUT)], ["--timesteps", "1"]):
        assert main(["train", "--resume", str(run), *extra]) == 0
        out = capsys.readouterr().out
        assert f"already trained {ROLLOUT} frames and finished" in out and "nothing to do" in out, out
        assert _snapshot(run) == before  # status.json still finished, config.yaml as it was


@pytest.mark.slow
def test_resume_refused_for_lack_of_checkpoints_leaves_the_config(
    finished_run: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    run = shutil.copytree(finished_run, tmp_path / "r")
    shutil.rmtree(run / "checkpoints")
    before = _snapshot(run)
    err = _one_line_error(capsys, ["train", "--resume", str(run), "--timesteps", str(4 * ROLLOUT)])
    assert "no checkpoint" in err
    assert _snapshot(run) == before


@pytest.mark.slow
def test_resume_with_a_damaged_config_names_the_file(
    finished_run: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    run = shutil.copytree(finished_run, tmp_path / "r")
    (run / "config.yaml").write_text("algo: ppo\nscenario: [unclosed\n")
    before = _snapshot(run)
    err = _one_line_error(capsys, ["train", "--resume", str(run)])
    assert "config.yaml', line" in err and "not valid YAML" in err
    assert _snapshot(run) == before


@pytest.mark.slow
def test_resume_extends_a_finished_run_when_asked_for_more(
    finished_run: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    run = shutil.copytree(finished_run, tmp_path / "r")
    assert main(["train", "--resume", str(run), "--timesteps", str(2 * ROLLOUT)]) == 0
    out = capsys.readouterr().out
    assert f"extending run {str(run)!r} from {ROLLOUT} to {2 * ROLLOUT} frames" in out
    assert f"finished at {2 * ROLLOUT} frames" in out


def test_train_seed_beyond_the_range_is_a_clear_error(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    pytest.importorskip("stable_baselines3")
    err = _one_line_error(capsys, ["train", "--seed", str(2**62), "--out", str(tmp_path), "--timesteps", "8"])
    assert "--seed must lie in [0, 2147483647]" in err
    assert not any(tmp_path.iterdir()), "no run folder is left behind"


TINY_EVAL = ["--episodes", "1", "--seeds", "1", "--no-cache", "--no-figures", "--no-progress"]


def test_eval_into_an_out_with_earlier_results_is_refused_unless_overwrite(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "eval"
    base = ["eval", "--agents", "constant:0", "--env", IDEAL, "--out", str(out), *TINY_EVAL]
    assert main([*base, "--frequency", "60", "80"]) == 0
    assert (out / "suite.csv").is_file()
    before = _snapshot(out)
    capsys.readouterr()
    err = _one_line_error(capsys, base)
    assert f"--out {out} already holds results" in err and "--overwrite" in err
    assert _snapshot(out) == before
    # --overwrite replaces the earlier results entirely: no stale suite.csv beside one scenario's
    assert main([*base, "--overwrite"]) == 0
    assert (out / "results.csv").is_file() and not (out / "suite.csv").exists()


def test_a_concurrent_eval_into_a_claimed_out_is_refused(tmp_path: Path) -> None:
    from frictiongym.eval.report import CLAIM_NAME, claimed_output

    out = tmp_path / "eval"
    with claimed_output(out):
        assert (out / CLAIM_NAME).is_file()  # held while the first evaluation runs
        with pytest.raises(ValueError, match=r"already holds results \(\.frictiongym-eval\)"):
            with claimed_output(out):
                pass
    # --overwrite does not take the folder from an evaluation still running (a live pid)
    import subprocess
    import sys

    busy = tmp_path / "busy"
    busy.mkdir()
    holder = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(30)"])
    try:
        (busy / CLAIM_NAME).write_text(f"pid {holder.pid}\n")
        with pytest.raises(ValueError, match=rf"being written by another evaluation \(pid {holder.pid}\)"):
            with claimed_output(busy, overwrite=True):
                pass
    finally:
        holder.kill()
        holder.wait()
    with claimed_output(busy, overwrite=True):  # the holder is gone: a finished run's claim
        pass
    # a failed run releases its claim and removes the folder it created
    fresh = tmp_path / "fresh"
    with pytest.raises(RuntimeError):
        with claimed_output(fresh):
            raise RuntimeError("boom")
    assert not fresh.exists()
