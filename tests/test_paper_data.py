"""The transcribed Tables 2 and 3 and the measured-table CSV reader."""

from __future__ import annotations

import numpy as np
import pytest

from frictiongym.eval.paper_data import MeasuredTable, load_table, paper_table, parse_table, read_table


def _row(table: MeasuredTable, voltage: float):  # noqa: ANN202
    (row,) = [r for r in table.rows if r.voltage == voltage]
    return row


def test_table3_matches_the_paper() -> None:
    t = paper_table(3)
    assert (t.name, t.frequency, t.preload) == ("3", 80.0, 100.0)
    assert "Table 3" in t.source
    np.testing.assert_array_equal(t.voltages, np.arange(-200.0, 201.0, 50.0))
    r = _row(t, -200.0)
    assert (r.normal_force, r.friction_force_rms, r.p_dis, r.p_inj) == (84.36, 15.51, 2.12, 3.20)
    assert r.x_rms == pytest.approx(315.00e-6, rel=1e-12)
    r = _row(t, -50.0)
    assert (r.normal_force, r.friction_force_rms, r.p_dis, r.p_inj) == (97.54, 28.30, 2.77, 3.29)
    assert r.x_rms == pytest.approx(218.00e-6, rel=1e-12)
    r = _row(t, 100.0)
    assert (r.normal_force, r.friction_force_rms, r.p_dis, r.p_inj) == (117.20, 43.82, 1.84, 1.92)
    assert r.x_rms == pytest.approx(92.30e-6, rel=1e-12)
    r = _row(t, 200.0)
    assert (r.normal_force, r.friction_force_rms, r.p_dis, r.p_inj) == (140.04, 53.94, 0.00, 0.00)
    assert r.x_rms == pytest.approx(0.20e-6, rel=1e-12)
    assert t.column("p_dis").max() == 2.77
    assert t.optimum_voltage == -50.0  # Section 4.5: the measured optimum
    assert not t.has("energy_per_cycle")


def test_table2_matches_the_paper() -> None:
    t = paper_table(2)
    assert (t.name, t.frequency, t.preload) == ("2", 80.0, 90.0)
    np.testing.assert_array_equal(t.voltages, [-200.0, -100.0, 0.0, 100.0, 200.0])
    r = _row(t, -200.0)
    assert (r.normal_force_right, r.normal_force_left, r.normal_force, r.p_dis) == (75.80, 70.50, 73.15, 0.80)
    assert r.x_rms == pytest.approx(339.00e-6, rel=1e-12)
    assert r.energy_per_cycle == pytest.approx(9.90e-3, rel=1e-12)
    r = _row(t, 0.0)
    assert (r.normal_force_right, r.normal_force_left, r.normal_force, r.p_dis) == (92.60, 90.40, 91.50, 2.33)
    assert r.x_rms == pytest.approx(201.00e-6, rel=1e-12)
    r = _row(t, 200.0)
    assert (r.normal_force_right, r.normal_force_left, r.normal_force, r.p_dis) == (115.20, 114.70, 114.94, 0.85)
    assert r.energy_per_cycle == pytest.approx(10.60e-3, rel=1e-12)
    assert t.optimum_voltage == 0.0
    assert not t.has("p_inj") and not t.has("friction_force_rms")


def test_tables_are_internally_consistent() -> None:
    """Catches transcription slips: the paper's own relations between its columns."""
    t2 = paper_table(2)
    # P_dis = E_dis f (Section 4.4.1), to the paper's rounding of 0.02 W
    np.testing.assert_allclose(t2.column("energy_per_cycle") * t2.frequency, t2.column("p_dis"), atol=0.02)
    # the mean normal force lies between the right and left ones
    assert np.all(
        t2.column("normal_force") <= np.maximum(t2.column("normal_force_right"), t2.column("normal_force_left"))
    )
    assert np.all(
        t2.column("normal_force") >= np.minimum(t2.column("normal_force_right"), t2.column("normal_force_left"))
    )
    for t in (t2, paper_table(3)):
        assert np.all(np.diff(t.column("normal_force")) > 0.0)  # F_N rises with U_N
        assert np.all(np.diff(t.column("x_rms")) < 0.0)  # and x_rms falls
    t3 = paper_table(3)
    assert np.all(t3.column("p_inj") >= t3.column("p_dis"))  # Section 4.5.1.1


def test_load_table_specs(tmp_path) -> None:  # noqa: ANN001
    assert load_table("paper:3") == paper_table(3)
    text = "# frequency_hz: 100\nvoltage_v,fn_mean_n,x_rms_um,p_dis_w\n50,110,100,1.5\n-50,90,200,2.0\n"
    path = tmp_path / "mine.csv"
    path.write_text(text)
    t = load_table(str(path))
    assert t == read_table(path)
    assert t.name == "mine" and t.frequency == 100.0 and t.preload is None
    np.testing.assert_array_equal(t.voltages, [-50.0, 50.0])  # sorted
    assert t.column("x_rms")[0] == pytest.approx(200e-6)
    for bad in ("paper:4", "paper:x", str(tmp_path / "missing.csv")):
        with pytest.raises(ValueError):
            load_table(bad)


HEADER = "frequency_hz,voltage_v,fn_mean_n,x_rms_um,p_dis_w\n"


@pytest.mark.parametrize(
    ("text", "match"),
    [
        ("", "no header"),
        ("voltage_v,fn_mean_n,x_rms_um\n0,90,100\n", "missing required column 'p_dis_w'"),
        (HEADER + "80,0,90,100,1\n80,50,95,abc,1\n", "line 3: column x_rms_um must be a number"),
        (HEADER + "80,0,90,100,1\n80,50,95,nan,1\n", "must be finite"),
        (HEADER + "80,0,90,100,1\n80,0,95,90,1\n", "distinct"),
        (HEADER + "80,0,90,100,1\n80,50,95,-1,1\n", "x_rms_um must lie in"),
        (HEADER + "80,0,90,100,1\n100,50,95,90,1\n", "one frequency_hz"),
        ("voltage_v,fn_mean_n,x_rms_um,p_dis_w\n0,90,100,1\n50,95,90,1\n", "frequency_hz"),
        (HEADER + "80,0,90,100,1\n", "at least 2 data rows"),
        (HEADER + "80,0,90,100,1\n80,50,95,90\n", "expected 5 values"),
        ("voltage_v,fn_mean_n,x_rms_um,p_dis_w,speed\n", "unknown column 'speed'"),
        (HEADER + "80,0,90,100,0\n80,50,95,90,0\n", "positive largest value"),
    ],
)
def test_bad_tables_give_one_line_errors(text: str, match: str) -> None:
    with pytest.raises(ValueError, match=match) as err:
        parse_table(text, where="t.csv")
    assert "\n" not in str(err.value)
