"""``frictiongym simulate`` (issue 2): defaults, ``--json``, one-line errors with exit code 2.

Called in-process through :func:`frictiongym.cli.main`; the figures must be those of
:func:`steady_state` for the same scenario (not re-derived numbers).
"""

from __future__ import annotations

import json
import math

import pytest

from frictiongym.cli import main
from frictiongym.envs.core import ideal_params, paper_params
from frictiongym.envs.core.analytic import analytic_optimum
from frictiongym.envs.core.steady_state import steady_state

#: The steady-state figures of Tables 2 and 3 the issue asks for, plus the scenario.
DOCUMENTED_KEYS = {
    "preset",
    "frequency_hz",
    "amplitude_n",
    "friction_model",
    "command",
    "command_unit",
    "normal_force_mean_n",
    "friction_force_rms_n",
    "x_rms_um",
    "energy_per_cycle_mj",
    "p_dis_w",
    "p_inj_w",
    "p_visc_w",
}


def _run(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, str, str]:
    rc = main(["simulate", *argv])
    cap = capsys.readouterr()
    return rc, cap.out, cap.err


def _json(capsys: pytest.CaptureFixture[str], *argv: str) -> dict:
    rc, out, err = _run(capsys, *argv, "--json")
    assert rc == 0 and err == ""
    assert len(out.strip().splitlines()) == 1, "--json prints exactly one line"
    obj = json.loads(out)
    assert isinstance(obj, dict)
    return obj


def test_default_run_prints_a_table(capsys: pytest.CaptureFixture[str]) -> None:
    rc, out, err = _run(capsys)
    assert rc == 0 and err == ""
    for label in ("F_N mean (N)", "F_fr rms (N)", "x_rms (um)", "E_dis (mJ/cycle)", "P_dis (W)", "P_inj (W)"):
        assert label in out


def test_default_json_is_the_paper_preset_at_zero_volt(capsys: pytest.CaptureFixture[str]) -> None:
    obj = _json(capsys)
    assert DOCUMENTED_KEYS <= obj.keys()
    assert all(
        isinstance(v, (int, float)) and math.isfinite(v)
        for k, v in obj.items()
        if k not in ("preset", "friction_model", "command_unit")
    )
    assert (obj["preset"], obj["frequency_hz"], obj["command"], obj["command_unit"]) == ("paper", 80.0, 0.0, "V")
    ss = steady_state(paper_params(), 0.0)
    assert obj["p_dis_w"] == ss.p_dis and obj["p_inj_w"] == ss.p_inj and obj["p_visc_w"] == ss.p_visc
    assert obj["normal_force_mean_n"] == ss.normal_force_mean
    assert obj["friction_force_rms_n"] == ss.friction_force_rms
    assert obj["x_rms_um"] == pytest.approx(ss.x_rms * 1e6, rel=1e-15)
    assert obj["energy_per_cycle_mj"] == pytest.approx(ss.energy_per_cycle * 1e3, rel=1e-15)


def test_scenario_flags_reach_the_simulation(capsys: pytest.CaptureFixture[str]) -> None:
    obj = _json(
        capsys, "--preset", "ideal", "--frequency", "100", "--amplitude", "60", "--friction-model", "coulomb",
        "--normal-force", "40", "--settle", "0.2", "--cycles", "10", "--param", "mu_c=0.4", "mu_s=0.6",
    )  # fmt: skip
    p = ideal_params(frequency=100.0, amplitude=60.0, friction_model="coulomb", mu_c=0.4, mu_s=0.6)
    ss = steady_state(p, 40.0, settle_time=0.2, measure_cycles=10)
    assert obj["p_dis_w"] == ss.p_dis and obj["command_unit"] == "N" and obj["cycles"] == 10
    assert obj["normal_force_mean_n"] == pytest.approx(40.0)


def test_voltage_flag(capsys: pytest.CaptureFixture[str]) -> None:
    obj = _json(capsys, "--voltage", "-50")
    assert obj["p_dis_w"] == steady_state(paper_params(), -50.0).p_dis


def test_ideal_default_command_is_the_clipped_analytic_optimum(capsys: pytest.CaptureFixture[str]) -> None:
    """Every argument has a default: with --preset ideal the command is F_N,opt, clipped."""
    obj = _json(capsys, "--preset", "ideal")
    assert obj["command"] == pytest.approx(analytic_optimum(ideal_params()).normal_force)
    obj = _json(capsys, "--preset", "ideal", "--amplitude", "300")  # F_N,opt = 333 N > 200 N
    assert obj["command"] == ideal_params().u_max


@pytest.mark.parametrize(
    ("argv", "needle"),
    [
        (["--frequency", "-5"], "frequency"),
        (["--amplitude", "-1"], "amplitude"),
        (["--voltage", "500"], "command must lie"),
        (["--normal-force", "1e6"], "command must lie"),
        (["--preset", "ideal", "--voltage", "10"], "--voltage"),
        (["--param", "mass=-1"], "mass"),
        (["--param", "nonsense"], "--param"),
        (["--param", "bogus_field=1"], "bogus_field"),
        (["--param", "dt=1e-3"], "dt"),
        (["--cycles", "0"], "measure_cycles"),
        (["--settle", "-1"], "settle_time"),
    ],
)
def test_bad_values_exit_2_with_one_line(capsys: pytest.CaptureFixture[str], argv: list[str], needle: str) -> None:
    rc, out, err = _run(capsys, *argv)
    assert rc == 2 and out == ""
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("frictiongym simulate: error:") and needle in lines[0]


@pytest.mark.parametrize(
    "argv", [["--frequency", "abc"], ["--preset", "nope"], ["--voltage", "1", "--normal-force", "1"], ["--bogus"]]
)
def test_malformed_arguments_exit_2(capsys: pytest.CaptureFixture[str], argv: list[str]) -> None:
    """argparse rejects these itself (usage line plus one error line), also with exit code 2."""
    with pytest.raises(SystemExit) as exc:
        main(["simulate", *argv])
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert err.strip().splitlines()[-1].startswith(("frictiongym simulate: error:", "frictiongym: error:"))
