"""Command-line flags build scenarios through the one builder: ``simulate``'s physics flags and
``--scenario``, ``paper --param``, ``eval --frequency/--amplitude/--preload`` and ``--env-kwargs``
mean the same experiment as the same fields in ``gym.make`` or a scenario file."""

from __future__ import annotations

import json
import warnings

import pytest
import yaml

from frictiongym.cli import build_parser, main
from frictiongym.cli.commands.evaluate import scenarios_from_args
from frictiongym.cli.commands.options import parse_key_values, preset_physics, scenario_from_cli
from frictiongym.envs.core.params import paper_params
from frictiongym.envs.scenario import Scenario, ScenarioKeywordWarning
from frictiongym.eval.evaluate import make_scenarios

IDEAL = "frictiongym/FrictionDamperIdeal-v0"
PAPER = "frictiongym/FrictionDamper-v0"
BUDGET = ["--settle", "0.02", "--cycles", "2", "--json"]


def _simulate(capsys: pytest.CaptureFixture[str], argv: list[str]) -> dict:
    assert main(["simulate", *argv, *BUDGET]) == 0
    return json.loads(capsys.readouterr().out)


def test_simulate_scenario_file_is_the_same_physics_as_the_flags(capsys, tmp_path):
    path = tmp_path / "s.yml"
    sc = Scenario.from_kwargs(preset="ideal", params={"frequency": 100.0, "mu_c": 0.4})
    path.write_text(yaml.safe_dump(sc.to_dict()))
    flags = _simulate(capsys, ["--preset", "ideal", "--frequency", "100", "--param", "mu_c=0.4"])
    from_file = _simulate(capsys, ["--scenario", str(path)])
    assert from_file == flags
    # the physics flags apply on top of the file
    on_top = _simulate(capsys, ["--scenario", str(path), "--amplitude", "60"])
    assert on_top["amplitude_n"] == 60.0 and on_top["frequency_hz"] == 100.0


@pytest.mark.parametrize(
    ("argv", "needle"),
    [
        (["--preset", "ideal", "--scenario", "x.yml"], "--preset or --scenario"),
        (["--frequency", "100", "--param", "frequency=90"], "disagree"),
        (["--param", "mass=-1"], "mass"),
    ],
)
def test_simulate_refuses_contradicting_physics(capsys, argv, needle):
    assert main(["simulate", *argv, *BUDGET]) == 2
    assert needle in capsys.readouterr().err


def test_paper_param_is_the_scenario_physics():
    assert preset_physics("paper", ["amplitude=60.0", "mu_c=0.5"]) == paper_params(amplitude=60.0, mu_c=0.5)
    assert preset_physics("paper", None) == paper_params()
    with pytest.raises(ValueError, match="--param"):
        preset_physics("paper", ["friction_model=3"])


def test_eval_grid_is_make_scenarios_grid():
    args = build_parser().parse_args(
        ["eval", "--env", IDEAL, PAPER, "--frequency", "60", "90", "--amplitude", "50", "--preload", "80"]
    )
    with warnings.catch_warnings():
        warnings.simplefilter("error", ScenarioKeywordWarning)  # the CLI itself uses the one spelling
        from_cli = scenarios_from_args(args, (IDEAL,))
        assert from_cli == make_scenarios([IDEAL, PAPER], [60, 90], [50], [80])
    assert [s.params.frequency for s in from_cli] == [60.0, 90.0, 60.0, 90.0]
    assert {s.params.preload for s in from_cli} == {80.0}


def test_eval_suite_refuses_grid_flags(capsys):
    assert main(["eval", "--suite", "nominal", "--frequency", "60", "--no-progress"]) == 2
    assert "--suite brings its own scenarios" in capsys.readouterr().err


def test_env_kwargs_dotted_params_is_the_one_spelling():
    assert parse_key_values(["params.frequency=45", "params.mu_c=0.4", "obs_noise=0.1"], nested=True) == {
        "params": {"frequency": 45, "mu_c": 0.4},
        "obs_noise": 0.1,
    }
    with warnings.catch_warnings():
        warnings.simplefilter("error", ScenarioKeywordWarning)
        sc = scenario_from_cli(IDEAL, ["params.frequency=45", "params={'mu_c': 0.4}"])
    assert sc == Scenario.from_env_id(IDEAL, params={"frequency": 45, "mu_c": 0.4})
    with pytest.raises(ValueError, match="params.frequency given twice"):
        parse_key_values(["params.frequency=45", "params={'frequency': 50}"], nested=True)
    with pytest.raises(ValueError, match="params.FIELD"):
        parse_key_values(["a.b.c=1"], nested=True)


def test_compare_takes_scenario_files(capsys, tmp_path):
    args = build_parser().parse_args(["compare", "--scenario", "a.yml", "b.yml"])
    assert args.scenario == ["a.yml", "b.yml"]
    assert main(["compare", "--scenario", str(tmp_path / "missing.yml"), "--quick"]) == 2
    assert "not found" in capsys.readouterr().err
    assert main(["compare", "--scenario", "a.yml", "--scenarios", "ideal", "--quick"]) == 2
    assert "not both" in capsys.readouterr().err


@pytest.mark.parametrize("command", ["train", "eval", "simulate", "optimum", "export", "compare"])
def test_every_experiment_command_takes_a_scenario_file(command):
    parser = build_parser()
    sub = next(a for a in parser._actions if a.dest == "command" or getattr(a, "choices", None))
    flags = {opt for action in sub.choices[command]._actions for opt in action.option_strings}
    assert "--scenario" in flags
