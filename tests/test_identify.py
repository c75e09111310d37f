"""Identification from time series (issue 27): the recording format and its reader's errors, the
sampled-trajectory kernel, recovery of known parameters within the stated intervals, and the
round trip scenario -> synthetic recording -> identify -> scenario.

Recordings are short (0.25-0.3 s at 10 kHz) so that each fit takes a few seconds.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from frictiongym.cli import main
from frictiongym.envs.core import paper_params
from frictiongym.envs.core.kernel import advance_schedule_batch, new_state
from frictiongym.envs.core.layout import N_OUT, N_STATE, P_AMPLITUDE
from frictiongym.envs.core.record import N_REC, R_X, record_batch
from frictiongym.envs.scenario import Scenario
from frictiongym.eval.identification import identify
from frictiongym.eval.recording import read_recording, synthesize, write_recording

#: Start of the fits: every free parameter off the truth (SI).
START = {"mass": 0.5, "stiffness": 16000.0, "damping": 44.0, "mu_c": 0.5, "sigma0": 7.5e4, "v_s": 0.023}


@pytest.fixture(scope="module")
def recording() -> object:
    """0.3 s of the paper preset: multisine excitation, five voltage steps, default sensor noise."""
    return synthesize(paper_params(), duration=0.3, command="steps", excitation="multisine", seed=5)


# ---------------------------------------------------------------------------- kernel
def test_record_batch_matches_the_schedule_kernel_and_is_batch_independent() -> None:
    """With no external force, record_batch's final state equals advance_schedule_batch's (same
    substeps), and a row gives the same trajectory alone or in a batch."""
    p = paper_params().to_array()
    u = np.array([[-200.0, 0.0, 150.0, 150.0] * 5])
    k = u.shape[1]
    f_ext = np.zeros((1, k + 1))
    s1 = new_state(p, u0=u[0, 0])[None, :].copy()
    traj = np.empty((1, k, N_REC))
    record_batch(p[None, :], s1, u, f_ext, 10, traj, np.zeros(1))
    s2 = new_state(p, u0=u[0, 0])[None, :].copy()
    advance_schedule_batch(p[None, :], s2, u, 10, np.zeros((1, k, N_OUT)))
    assert np.array_equal(s1, s2)
    rows = np.repeat(p[None, :], 3, axis=0)
    rows[1, P_AMPLITUDE] = 30.0
    s3 = np.stack([new_state(p, u0=u[0, 0])] * 3)
    traj3 = np.empty((3, k, N_REC))
    record_batch(rows, s3, u, f_ext, 10, traj3, np.zeros(3))
    assert np.array_equal(traj3[0], traj[0]) and np.array_equal(traj3[2], traj[0])
    assert not np.array_equal(traj3[1, :, R_X], traj[0, :, R_X])
    assert s3.shape == (3, N_STATE)


# ---------------------------------------------------------------------------- format
def test_write_read_round_trip(tmp_path: Path, recording: object) -> None:
    csv_path, side = write_recording(tmp_path / "rec.csv", recording)
    back = read_recording(csv_path)
    assert side.is_file() and back.name == "rec"
    for name in ("time", "x", "F_exc", "U_N", "F_N"):
        a, b = recording.column(name), back.column(name)
        assert np.allclose(a, b, rtol=1e-8, atol=1e-12), name
    assert back.noise == pytest.approx(dict(recording.noise))
    assert back.sample_period == pytest.approx(1e-4)


def _csv(tmp_path: Path, text: str, name: str = "bad.csv") -> Path:
    p = tmp_path / name
    rows = [text.splitlines()[0]] + text.splitlines()[1:]
    p.write_text("\n".join(rows) + "\n")
    return p


def _good_rows(n: int = 120, t_of: object = None) -> list[str]:
    return [f"{i * 1e-4 if t_of is None else t_of(i)},{1e-6 * i},{math.cos(i / 10)},0" for i in range(n)]


@pytest.mark.parametrize(
    ("header", "mutate", "expected"),
    [
        ("time,x,F_exc,U_N", lambda r: r.__setitem__(40, "0.004,abc,1,0"), ["bad.csv", "row 42", "'x'", "abc"]),
        ("time,x,F_exc", None, ["bad.csv", "U_N", "F_N"]),
        ("time,x,force,U_N", None, ["bad.csv", "column 3", "force"]),
        ("time,x,F_exc,U_N", lambda r: r.__setitem__(10, "0.0005,1e-6,1,0"), ["bad.csv", "row 12", "'time'"]),
        ("time,x,F_exc,U_N", lambda r: r.__setitem__(10, "0.00102,1e-6,1,0"), ["bad.csv", "uniform"]),
        ("time,x [inch],F_exc,U_N", None, ["bad.csv", "'x'", "inch", "um"]),
        ("time,x,F_exc,U_N", lambda r: r.__setitem__(5, "0.0005,1e-6,1"), ["bad.csv", "row 7", "3 fields"]),
        ("time,x,F_exc,U_N", lambda r: r.__setitem__(7, "0.0007,nan,1,0"), ["bad.csv", "row 9", "'x'", "finite"]),
        ("time,F_exc,U_N", None, ["bad.csv", "'x'", "'a'"]),
    ],
)
def test_reader_errors_name_file_column_and_row(
    tmp_path: Path, header: str, mutate: object, expected: list[str]
) -> None:
    rows = _good_rows()
    ncol = len(header.split(","))
    rows = [",".join(r.split(",")[:ncol]) if ncol < 4 else r for r in rows]
    if mutate is not None:
        mutate(rows)
    p = _csv(tmp_path, "\n".join([header, *rows]))
    with pytest.raises(ValueError) as info:
        read_recording(p)
    for text in expected:
        assert text in str(info.value), (text, str(info.value))


def test_reader_other_errors(tmp_path: Path) -> None:
    p = _csv(tmp_path, "\n".join(["time,x,F_exc,U_N", *_good_rows(20)]), "short.csv")
    with pytest.raises(ValueError, match=r"short\.csv.*20 samples, at least 100"):
        read_recording(p)
    np.save(tmp_path / "arr.npy", np.zeros((200, 4)))
    with pytest.raises(ValueError, match=r"arr\.npy.*columns"):
        read_recording(tmp_path / "arr.npy")
    (tmp_path / "arr.yml").write_text("columns: [time, x, F_exc, U_N]\nunits: {x: um}\n")
    data = np.column_stack([np.arange(200) * 1e-4, np.ones(200), np.ones(200), np.zeros(200)])
    np.save(tmp_path / "arr.npy", data)
    assert read_recording(tmp_path / "arr.npy").x[0] == pytest.approx(1e-6)
    (tmp_path / "arr.yml").write_text("colums: [time]\n")
    with pytest.raises(ValueError, match=r"arr\.yml.*unknown key.*colums"):
        read_recording(tmp_path / "arr.npy")
    with pytest.raises(FileNotFoundError, match="nothere.csv"):
        read_recording(tmp_path / "nothere.csv")


# ---------------------------------------------------------------------------- recovery
def test_recovery_within_intervals(recording: object) -> None:
    """From a start 5-15 % off, every free parameter is determined and recovered: all truths lie
    inside the 99.9 % intervals, at least 9 of the 11 inside the 95 % ones, and the widths of
    m, k, c and mu_c stay below 1 % (relative half-width)."""
    truth = paper_params()
    base = truth.replace(**START, mu_s=START["mu_c"] * 1.5, sigma2=0.25, pad_force_loss=45.0)
    res = identify([recording], base, start=START)
    assert res.converged, res.message
    assert 0.7 < res.residual_variance < 1.4
    assert not res.undetermined
    names = [e.name for e in res.estimates]
    assert set(names) >= {"mass", "stiffness", "damping", "mu_c", "mu_s", "v_s", "sigma0", "sigma2", "pad_force_loss"}
    truths = {
        e.name: (truth.actuator_gain if e.name == "actuator_gain" else getattr(truth, e.name)) for e in res.estimates
    }
    covered = sum(e.covers(truths[e.name]) for e in res.estimates)
    assert covered >= len(res.estimates) - 2, [(e.name, e.low, e.value, e.high, truths[e.name]) for e in res.estimates]
    for name in ("mass", "stiffness", "damping", "mu_c"):
        assert res.estimate(name).relative_half_width < 0.01
    wide = identify([recording], base, start=START, level=0.999)
    for e in wide.estimates:
        assert e.covers(truths[e.name]), (e.name, e.low, e.value, e.high, truths[e.name])
    assert np.allclose(np.diag(res.correlation), 1.0)


@pytest.mark.slow
def test_a_start_in_the_wrong_basin_is_left_by_the_second_start() -> None:
    """Strongly pre-sliding bristles (sigma0 = 1e4 /m, 54 um): the equation-error start simulates
    closer than the base but leads to a local minimum (s^2 = 208, v_s run away); the staged fit
    then reruns from the base, 15 % off in every parameter, and ends at the noise level, its
    intervals holding the truth (the data set of the first coverage study that missed)."""
    truth = paper_params(sigma0=1.0e4)
    rec = synthesize(truth, duration=0.4, command="steps", excitation="multisine", seed=7)
    sign = np.where(np.random.default_rng(0).random(12) < 0.5, -1.0, 1.0)
    names = ("mass", "stiffness", "damping", "mu_c", "mu_s", "v_s", "sigma0", "sigma2", "pad_force_loss")
    base = {n: getattr(truth, n) * (1.0 + 0.15 * sign[i]) for i, n in enumerate(names) if n != "mu_s"}
    base["mu_s"] = base["mu_c"] * truth.mu_s / truth.mu_c
    res = identify([rec], truth.replace(**base))
    assert any("rerun from the base values" in m for m in res.message), res.message
    assert res.converged and res.residual_variance < 1.5
    covered = 0
    for e in res.estimates:
        tv = truth.actuator_gain if e.name == "actuator_gain" else getattr(truth, e.name)
        covered += e.covers(tv)
        # within two half-widths (about 4 standard errors); in the local minimum v_s was 2e9 off
        assert abs(e.value - tv) <= (e.high - e.low), (e, tv)
    assert covered >= len(res.estimates) - 1  # 95 % intervals: one miss in 11 is ordinary (mass here)


def test_undetermined_parameters_are_named() -> None:
    """A pure 80 Hz tone at -200 V (low normal force, gross sliding, no stick) cannot resolve the
    stiction level, the bristle damping or split the viscous damping between c and sigma2: the
    fit says so, and still determines m, k and mu_c."""
    truth = paper_params()
    rec = synthesize(truth, duration=0.25, command="constant", levels=[-200.0], excitation="tone", seed=1)
    free = ["mass", "stiffness", "damping", "mu_c", "mu_s", "v_s", "sigma0", "sigma1", "sigma2"]
    res = identify([rec], truth, free=free)
    text = " ".join(res.undetermined)
    for name in ("mu_s", "sigma1"):
        assert f"{name} is not determined" in text, text
        assert not res.estimate(name).determined
    for name in ("mass", "stiffness", "mu_c"):
        assert res.estimate(name).determined


def test_not_converged_says_so(recording: object) -> None:
    truth = paper_params()
    res = identify([recording], truth.replace(mass=0.4, damping=30.0), free=["mass", "damping"], max_nfev=1)
    assert not res.converged
    assert any("NOT CONVERGED" in m for m in res.message)


def test_identify_rejects_bad_input(recording: object) -> None:
    with pytest.raises(ValueError, match="cannot fit 'k_pzt'"):
        identify([recording], paper_params(), free=["k_pzt"])
    with pytest.raises(ValueError, match="level must lie in"):
        identify([recording], paper_params(), level=1.5)
    with pytest.raises(ValueError, match="at least one recording"):
        identify([], paper_params())


# ---------------------------------------------------------------------------- round trip
def test_round_trip_scenario_recording_identify_scenario(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """scenario file -> simulate --record -> identify -> scenario file: the identified scenario
    loads as it is, its physics within the stated intervals of the truth, and the report files
    are written."""
    truth_sc = Scenario.from_kwargs(preset="paper", params={"mu_c": 0.45, "mu_s": 0.6, "sigma0": 5e4})
    sc_file = tmp_path / "truth.yml"
    import yaml

    sc_file.write_text(yaml.safe_dump(truth_sc.to_dict()))
    rec = tmp_path / "rig.csv"
    assert (
        main(
            [
                "simulate",
                "--record",
                str(rec),
                "--scenario",
                str(sc_file),
                "--duration",
                "0.25",
                "--excitation",
                "multisine",
                "--command",
                "steps",
                "--seed",
                "3",
            ]
        )
        == 0
    )
    assert rec.is_file() and rec.with_suffix(".yml").is_file()
    out = tmp_path / "id"
    held = tmp_path / "held.csv"
    base_args = ["simulate", "--scenario", str(sc_file), "--duration", "0.1", "--command", "random", "--seed", "4"]
    assert main([*base_args, "--record", str(held)]) == 0
    rc = main(
        ["identify", str(rec), "--out", str(out), "--scenario", str(sc_file), "--no-figures", "--validate", str(held)]
    )
    printed = capsys.readouterr().out
    assert rc == 0, printed
    assert "converged" in printed
    identified = Scenario.from_file(out / "scenario.yml")
    text = (out / "scenario.yml").read_text()
    assert "95 % intervals" in text and "rig" in text
    truth = truth_sc.params
    import json

    summary = json.loads((out / "identification.json").read_text())
    for e in summary["estimates"]:
        tv = truth.actuator_gain if e["name"] == "actuator_gain" else getattr(truth, e["name"])
        assert abs(e["value"] - tv) <= 3.0 * (e["high"] - e["low"]), e
    for name in ("mass", "stiffness", "damping", "mu_c"):
        assert getattr(identified.params, name) == pytest.approx(getattr(truth, name), rel=0.01)
    assert (out / "report.txt").is_file()
    assert summary["recordings"][0]["nrmse_x"] < 0.01
    held_row = summary["recordings"][1]
    assert held_row["name"] == "held" and held_row["fitted"] is False
    # the held-out tone recording starts from rest, as simulated; the model predicts it
    assert held_row["nrmse_x"] < 0.05
    assert held_row["p_dis_simulated_w"] == pytest.approx(held_row["p_dis_measured_w"], rel=0.05)


def test_cli_errors_are_one_line(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    p = _csv(tmp_path, "\n".join(["time,x,F_exc,U_N", *_good_rows(), "0.012,oops,1,0"]))
    rc = main(["identify", str(p), "--out", str(tmp_path / "o")])
    err = capsys.readouterr().err
    assert rc == 2
    assert "bad.csv" in err and "row 122" in err and "'x'" in err
    rc = main(["identify", str(p), "--out", str(tmp_path / "o"), "--free", "mass,bogus"])
    assert rc == 2 and "bogus" in capsys.readouterr().err


def _set_row(i: int, text: str) -> object:
    return lambda rows: rows.__setitem__(i, text)


@pytest.mark.parametrize(
    ("case", "header", "mutate", "side", "expected"),
    [
        ("nan", "time,x,F_exc,U_N", _set_row(30, "0.003,nan,1,0"), None, ["row 32", "'x'", "nan is not finite"]),
        ("empty", "", None, None, ["is empty"]),
        ("missing column", "time,x,U_N", None, None, ["'F_exc' is missing"]),
        ("misspelt column", "time,x,F_exe,U_N", None, None, ["column 3", "'F_exe'"]),
        ("zero step", "time,x,F_exc,U_N", _set_row(50, "0.0049,1e-6,1,0"), None, ["row 52", "'time'", "increase"]),
        (
            "non-monotonic",
            "time,x,F_exc,U_N",
            _set_row(50, "0.0048,1e-6,1,0"),
            None,
            ["row 52", "'time'", "does not increase"],
        ),
        ("side unit", "time,x,F_exc,U_N", None, "units: {x: inch}\n", ["bad.yml", "'x'", "'inch'", "um"]),
        ("side column", "time,x,F_exc,U_N", None, "units: {X: m}\n", ["bad.yml", "units['X']", "names no column"]),
        (
            "side time unit",
            "time,x,F_exc,U_N",
            None,
            "units: {time: ms}\nsample_rate: 10000\n",
            ["bad.yml", "sample_rate 10000 Hz", "'time'", "1e+07 Hz"],
        ),
        ("binary", None, None, None, ["not a text CSV file"]),
    ],
)
def test_identify_refuses_hostile_inputs_in_one_line(
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
    case: str,
    header: str | None,
    mutate: object,
    side: str | None,
    expected: list[str],
) -> None:
    """Malformed recordings and side files: exit 2 and one line naming the file (and the column
    and row where there is one), no traceback, before any fit."""
    p = tmp_path / "bad.csv"
    if header is None:
        p.write_bytes(bytes(range(256)) * 4)
    elif header == "":
        p.write_text("")
    else:
        ncol = len(header.split(","))
        rows = [",".join(r.split(",")[:ncol]) for r in _good_rows()]
        if mutate is not None:
            mutate(rows)
        p.write_text("\n".join([header, *rows]) + "\n")
    if side is not None:
        (tmp_path / "bad.yml").write_text(side)
    rc = main(["identify", str(p), "--out", str(tmp_path / "o"), "--no-figures"])
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 2 and len(err) == 1, (case, err)
    assert err[0].startswith("frictiongym identify: error:") and ("bad.csv" in err[0] or "bad.yml" in err[0]), err
    for text in expected:
        assert text in err[0], (case, text, err[0])
    assert not (tmp_path / "o").exists()


# ---------------------------------------------------------------------------- shipped example
@pytest.mark.slow
def test_shipped_example_gives_a_scenario_every_command_takes(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """Issue 27's Done-when, as a new user: ``frictiongym identify examples/data/...`` writes the
    scenario and the report, and ``train``, ``eval``, ``compare`` and ``optimum`` run on it as it
    is with ``--scenario FILE`` (tiny budgets)."""
    import json

    root = Path(__file__).resolve().parents[1]
    data = root / "examples" / "data" / "paper_tone80_random.csv"
    out = tmp_path / "id"
    assert main(["identify", str(data), "--out", str(out), "--no-figures"]) == 0
    assert (out / "scenario.yml").is_file() and (out / "report.txt").is_file()
    scenario = str(out / "scenario.yml")
    sc = Scenario.from_file(scenario)
    assert sc.params.frequency == pytest.approx(80.0, rel=1e-3)
    capsys.readouterr()
    assert main(["optimum", "--scenario", scenario, "--quick", "--json"]) == 0
    assert '"power' in capsys.readouterr().out
    runs = tmp_path / "runs"
    assert main(["train", "--scenario", scenario, "--timesteps", "256", "--n-envs", "2", "--out", str(runs)]) == 0
    assert any(runs.iterdir())
    ev = tmp_path / "eval"
    args = ["eval", "--scenario", scenario, "--agents", "best-constant", "--quick", "--out", str(ev), "--no-figures"]
    assert main(args) == 0
    assert any(ev.glob("*.json"))
    cmp_out = tmp_path / "compare"
    assert main(["compare", "--scenario", scenario, "--quick", "--timesteps", "256", "--out", str(cmp_out)]) == 0
    report = next(cmp_out.glob("*/report.md")).read_text()
    assert "identified" in report
    json.loads(next(cmp_out.glob("*/*.json")).read_text())


# ---------------------------------------------------------------------------- joint tables
def test_joint_table_fit_figures() -> None:
    """The joint Table 2 + 3 fit reports residuals per voltage for both tables (fractions of each
    table's peak), the worst ones at U_N >= 0 and below, the best voltages, and lowers the cost
    (a tiny budget: two parameters)."""
    from frictiongym.eval.joint_tables import joint_fit
    from frictiongym.eval.paper_data import paper_table

    tables = [paper_table(2), paper_table(3)]
    res0 = joint_fit(tables, paper_params(), shared=("mu_c",), per_table=("amplitude",), max_nfev=1)
    res = joint_fit(tables, paper_params(), shared=("mu_c",), per_table=("amplitude",), max_nfev=4)
    assert res.cost <= res0.cost
    assert set(res.residuals) == {"2", "3"}
    assert len(res.residuals["2"]["p_dis"]) == 5 and len(res.residuals["3"]["x_rms"]) == 9
    assert "p_inj" in res.residuals["3"] and "p_inj" not in res.residuals["2"]
    assert set(res.max_residual_nonneg) == {"2:p_dis", "2:x_rms", "3:p_dis", "3:x_rms"}
    for name, (lo, hi) in res.intervals.items():
        assert lo <= res.values[name] <= hi, name
    assert res.best_voltage["2"][1] == 0.0 and res.best_voltage["3"][1] == -50.0


def test_simulate_record_errors_are_one_line(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    for argv, needle in (
        (["--duration", "-1"], "duration must lie in (0, 60]"),
        (["--sample-rate", "10"], "sample_rate must lie in [100, 1e6]"),
        (["--levels", "500"], "command level 500 must lie in [-200, 200]"),
        (["--noise", "q=1"], "noise/quantization 'q'"),
    ):
        rc = main(["simulate", "--record", str(tmp_path / "r.csv"), *argv])
        err = capsys.readouterr().err.strip().splitlines()
        assert rc == 2 and len(err) == 1 and err[0].startswith("frictiongym simulate: error:"), err
        assert needle in err[0], err


def test_amplifier_lag_and_slew_are_identified_from_the_load_cells() -> None:
    """With U_N and F_N recorded, the amplifier's first-order lag (300 Hz) and slew limit
    (2e4 V/s: a 100 V step ramps over 50 samples) are two more free parameters, recovered within
    their intervals from starts a factor 2 off; both need a finite start."""
    truth = paper_params(amp_bandwidth=300.0, amp_slew_rate=2.0e4)
    rec = synthesize(truth, duration=0.25, command="steps", excitation="multisine", seed=2)
    free = ["mass", "stiffness", "damping", "mu_c", "pad_force_loss", "amp_bandwidth", "amp_slew_rate"]
    res = identify([rec], paper_params(), free=free, start={"amp_bandwidth": 150.0, "amp_slew_rate": 4.0e4})
    assert res.converged
    for name, value in (("amp_bandwidth", 300.0), ("amp_slew_rate", 2.0e4)):
        est = res.estimate(name)
        assert est.determined and est.low <= value <= est.high and est.relative_half_width < 0.05, est
    for name in ("amp_bandwidth", "amp_slew_rate"):
        with pytest.raises(ValueError, match=f"{name} needs a finite starting value"):
            identify(
                [rec], paper_params(), free=free, start={n: 1e3 for n in free if n.startswith("amp_") and n != name}
            )


def test_shipped_recordings_do_not_determine_the_amplifier() -> None:
    """The shipped recordings come from the presets' ideal amplifier (no lag, no slew limit): a
    fit of both from finite starts says that the data do not determine them."""
    from frictiongym.eval.identification import segments

    root = Path(__file__).resolve().parents[1]
    rec = segments(read_recording(root / "examples" / "data" / "paper_multisine_steps.csv"), 2)[0]
    assert rec.provenance["true_params"]["amp_bandwidth"] == "inf"
    free = ["mass", "stiffness", "damping", "mu_c", "pad_force_loss", "amp_bandwidth", "amp_slew_rate"]
    res = identify([rec], paper_params(), free=free, start={"amp_bandwidth": 300.0, "amp_slew_rate": 2.0e4})
    for name in ("amp_bandwidth", "amp_slew_rate"):
        assert not res.estimate(name).determined
        assert any(u.startswith(f"{name} is not determined") for u in res.undetermined)
    # the fit runs the bandwidth past what the 10 kHz sampling resolves (a time constant below
    # one sample period, 1/(2 pi 0.1 ms) = 1.6 kHz), where the data no longer see it
    assert res.estimate("amp_bandwidth").value > 1.0 / (2.0 * math.pi * rec.sample_period)
    # the rest is still recovered (the true values are the paper preset's)
    for name in ("mass", "stiffness", "damping", "mu_c"):
        e = res.estimate(name)
        assert e.low <= getattr(paper_params(), name) <= e.high, e


def test_bootstrap_over_segments(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """``--bootstrap N`` refits resampled segments and reports percentile intervals."""
    rec = synthesize(paper_params(), duration=0.2, command="steps", excitation="multisine", seed=8)
    path, _ = write_recording(tmp_path / "r.csv", rec)
    out = tmp_path / "o"
    args = ["identify", str(path), "--out", str(out), "--no-figures", "--free", "mass,stiffness,damping,mu_c"]
    assert main([*args, "--bootstrap", "2", "--segments", "2", "--max-nfev", "8"]) in (0, 1)
    import json

    boot = json.loads((out / "identification.json").read_text())["bootstrap"]
    assert set(boot["intervals"]) >= {"mass", "stiffness", "damping", "mu_c"}
    for lo, hi in boot["intervals"].values():
        assert lo <= hi
    assert "bootstrap over segments" in capsys.readouterr().out
    assert main([*args, "--bootstrap", "1"]) == 2


def test_identified_scenario_is_a_compare_scenario(tmp_path: Path) -> None:
    """``compare --scenarios FILE`` trains on the scenario file as it is (its config, no training here)."""
    import yaml

    from frictiongym.train.compare import is_scenario_file, training_config

    sc = Scenario.from_kwargs(preset="paper", params={"mass": 0.3, "damping": 12.0}, name="identified")
    path = tmp_path / "identified.yml"
    path.write_text(yaml.safe_dump(sc.to_dict()))
    assert is_scenario_file(str(path)) and not is_scenario_file("paper")
    cfg = training_config(str(path), True, 0, None, None, None, "cpu")
    assert cfg.scenario.params == sc.params
    with pytest.raises(ValueError, match="or a scenario file"):
        training_config(str(tmp_path / "missing.yml"), True, 0, None, None, None, "cpu")


def test_calibrate_joint_writes_scenarios_and_report(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """``frictiongym calibrate --joint`` fits Tables 2 and 3 with one rig (a one-evaluation budget
    here) and writes one scenario per table that reads back with the fitted shared values, the
    report with a residual row per voltage, and the same figures as JSON."""
    import json

    out = tmp_path / "joint"
    rc = main(["calibrate", "--joint", "--max-evaluations", "1", "--out", str(out)])
    printed = capsys.readouterr().out
    assert rc == 1 and "NOT CONVERGED" in printed  # one evaluation meets no tolerance, and says so
    summary = json.loads((out / "joint.json").read_text())
    assert summary["command"].startswith("frictiongym") or summary["command"] == "calibrate --joint"
    s2 = Scenario.from_file(out / "scenario_table2.yml")
    s3 = Scenario.from_file(out / "scenario_table3.yml")
    for name in ("mass", "damping", "mu_c", "sigma0"):
        assert getattr(s2.params, name) == pytest.approx(summary["values"][name], rel=1e-9)
        assert getattr(s3.params, name) == getattr(s2.params, name)
    assert s2.params.amplitude == pytest.approx(summary["values"]["amplitude@2"], rel=1e-5)
    assert s3.params.pad_force_loss == pytest.approx(summary["values"]["pad_force_loss@3"], rel=1e-9)
    assert s2.params.preload != s3.params.preload  # each table's own Eq. 24 map
    report = (out / "report.txt").read_text()
    for u, r in zip(summary["voltages"]["3"], summary["residuals"]["3"]["p_dis"], strict=True):
        assert f"{u:+7.0f}  {100 * r:+6.1f}" in report
    assert "best voltage" in report and "[" in report  # intervals
    assert main(["calibrate", "--joint", "paper:2", "--out", str(out)]) == 2
    assert main(["calibrate", "--joint", "--prior", "mass=-1", "--out", str(out)]) == 2
    assert main(["calibrate", "--loo", "--out", str(out)]) == 2
