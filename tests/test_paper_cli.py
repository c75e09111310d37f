"""``frictiongym paper`` / ``frictiongym calibrate`` end to end on a tiny budget, and the analysis pieces."""

from __future__ import annotations

import csv
import json
import math

import numpy as np
import pytest

from frictiongym.cli import main
from frictiongym.cli.commands.paper import DEFAULT_FIT_NAMES
from frictiongym.envs.core.analytic import max_dissipated_power
from frictiongym.envs.core.params import paper_params
from frictiongym.eval.calibration import DEFAULT_FIT
from frictiongym.eval.paper import (
    PAPER_VOLTAGES,
    SweepRow,
    analytic_curve,
    blocking_normal_force,
    compare_table,
)
from frictiongym.eval.paper_data import paper_table

PAPER_FILES = (
    "analytic_curve.csv",
    "sweep_table2.csv",
    "sweep_table3.csv",
    "comparison_table2.csv",
    "comparison_table3.csv",
    "paper.json",
    "fig13_power_vs_normalized_force.png",
    "fig14_rms_vs_normalized_force.png",
    "tables_vs_voltage.png",
)
CALIBRATE_FILES = ("calibration.json", "calibration_residuals.csv", "calibration.png")
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def _csv(path) -> list[dict[str, str]]:  # noqa: ANN001
    with open(path, newline="") as fh:
        return list(csv.DictReader(fh))


def test_analytic_curve_has_the_papers_optimum() -> None:
    p = paper_params()
    c = analytic_curve(p, n_points=1001)
    assert c["a_opt_over_f"] == pytest.approx(1.0 / math.sqrt(2.0), rel=1e-12)  # Eq. (14)-(15)
    assert round(c["a_opt_over_f"], 3) == 0.707
    i = int(np.argmax(c["p_dis_w"]))
    assert c["a_over_f"][i] == pytest.approx(0.707, abs=1e-3)
    assert c["p_dis_max_w"] == pytest.approx(
        max_dissipated_power(p.amplitude, p.omega, p.mass, p.stiffness)
    )  # Eq. (16)
    assert c["p_dis_w"][i] == pytest.approx(c["p_dis_max_w"], rel=1e-5)
    assert c["p_dis_w"][0] == 0.0 and c["p_dis_w"][-1] == 0.0  # a = 0 and a = F (Section 3.3.2)
    assert c["normal_force_opt_measured_n"] == pytest.approx(c["normal_force_opt_pads_n"] + p.pad_force_loss)
    assert p.u_min < c["voltage_opt_v"] < p.u_max and not c["voltage_opt_clipped"]


def test_blocking_normal_force_and_comparison() -> None:
    fn = np.array([80.0, 90.0, 100.0, 110.0, 118.0])
    x = 3e-6 * (120.0 - fn)
    x[-1] = 1e-7  # below the fitted fraction: ignored
    assert blocking_normal_force(fn, x) == pytest.approx(120.0)
    assert blocking_normal_force(fn, np.full(5, 1e-4)) is None  # x_rms does not fall
    t = paper_table(3)
    sweep = [SweepRow(u, 100.0, 50.0, 20.0, 200e-6, 0.02, 2.77 if u == 0.0 else 1.0, 3.0) for u in PAPER_VOLTAGES]
    comp = compare_table(t, sweep)
    assert comp["simulated_optimum_voltage_v"] == 0.0 and comp["measured_optimum_voltage_v"] == -50.0
    res = np.array(comp["columns"]["x_rms"]["residual"])
    np.testing.assert_allclose(res, (200e-6 - t.column("x_rms")) / 315e-6)
    assert comp["max_residual"]["p_dis"] == pytest.approx((2.77 - 1.0) / 2.77)  # at -50 V
    with pytest.raises(ValueError, match="lacks"):
        compare_table(t, sweep[:3])


@pytest.mark.slow
def test_paper_command_writes_every_file(tmp_path, capsys) -> None:  # noqa: ANN001
    out = tmp_path / "paper"
    assert main(["paper", "--quick", "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert "0.707" in text and "Table 3 measured vs simulated" in text
    for name in PAPER_FILES:
        assert (out / name).is_file() and (out / name).stat().st_size > 0, name
        if name.endswith(".png"):
            assert (out / name).read_bytes()[:8] == PNG_MAGIC
    assert not [p for p in out.iterdir() if p.name not in PAPER_FILES]  # no temporary files left
    sweep3 = _csv(out / "sweep_table3.csv")
    assert [float(r["voltage_v"]) for r in sweep3] == list(PAPER_VOLTAGES)
    assert len(_csv(out / "comparison_table2.csv")) == 5 and len(_csv(out / "comparison_table3.csv")) == 9
    assert float(_csv(out / "comparison_table3.csv")[3]["p_dis_measured_W"]) == 2.77
    summary = json.loads((out / "paper.json").read_text())
    assert summary["cycles"] == 3 and summary["analytic"]["a_opt_over_f"] == pytest.approx(0.70710678)
    assert [s["table"] for s in summary["scenarios"]] == ["3", "2"]
    assert summary["scenarios"][1]["params"]["preload"] == pytest.approx(93.1, abs=0.05)  # Table 2's own map


def test_calibrate_command_writes_every_file(tmp_path, capsys) -> None:  # noqa: ANN001
    out = tmp_path / "cal"
    assert main(["calibrate", "--quick", "--out", str(out), "--fit", "amplitude,mu_c"]) == 0
    assert "optimum voltage" in capsys.readouterr().out
    for name in CALIBRATE_FILES:
        assert (out / name).is_file() and (out / name).stat().st_size > 0, name
    summary = json.loads((out / "calibration.json").read_text())
    assert summary["fit"] == ["amplitude", "mu_c"] and summary["cycles"] == 3
    assert len(summary["residuals_percent"]["p_dis"]) == 9
    rows = _csv(out / "calibration_residuals.csv")
    assert len(rows) == 9 and float(rows[0]["p_dis_measured"]) == 2.12


def test_calibrate_a_user_table_and_paper_calibrate(tmp_path, capsys) -> None:  # noqa: ANN001
    table = tmp_path / "mine.csv"
    table.write_text(
        "# frequency_hz: 80\nvoltage_v,fn_mean_n,x_rms_um,p_dis_w\n-100,85,270,1.9\n0,92,200,2.3\n100,103,100,1.8\n"
    )
    assert (
        main(
            [
                "calibrate",
                "--quick",
                "--json",
                "--table",
                str(table),
                "--fit",
                "amplitude",
                "--out",
                str(tmp_path / "c"),
            ]
        )
        == 0
    )
    summary = json.loads(capsys.readouterr().out)
    assert summary["table"] == "mine" and summary["targets"] == ["p_dis", "x_rms"]
    assert main(["paper", "--quick", "--calibrate", "--no-figures", "--out", str(tmp_path / "p")]) == 0
    assert not (tmp_path / "p" / "fig13_power_vs_normalized_force.png").exists()
    assert "calibration" in json.loads((tmp_path / "p" / "paper.json").read_text())


@pytest.mark.parametrize(
    "argv",
    [
        ["calibrate", "--table", "BAD"],
        ["calibrate", "--table", "paper:7"],
        ["calibrate", "--fit", "amplitude,colour"],
        ["calibrate", "--targets", "p_inj", "--table", "paper:2"],
        ["calibrate", "--cycles", "0"],
        ["paper", "--settle", "-1"],
        ["paper", "--param", "mu_c=-1"],
    ],
)
def test_bad_input_gives_one_line_errors(argv: list[str], tmp_path, capsys) -> None:  # noqa: ANN001
    if argv[-1] == "BAD":
        bad = tmp_path / "bad.csv"
        bad.write_text("voltage_v,fn_mean_n\n0,90\n")
        argv = [*argv[:-1], str(bad)]
    assert main([*argv, "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith(f"frictiongym {argv[0]}: error:") and "\n" not in err


def test_help_lists_the_default_fit() -> None:
    assert DEFAULT_FIT_NAMES == DEFAULT_FIT
