"""The integrator's convergence study (issue 2): the kernel against independent SciPy solutions.

The settings are those of ``tests/test_convergence.py``: LuGre (Eq. 1, 5a-5c), ideal preset
(Table 1 mechanics, F = 80 N), constant normal force, from rest; figures over the last
ceil(0.1 f) whole cycles before t_end = 0.3 s. Reference: ``solve_ivp`` LSODA at rtol 1e-10
(checked against Radau at rtol 1e-10 on two scenarios). Per scenario and step dt (4e-5, 2e-5 =
the default, 1e-5 s): the relative error of the energy dissipated per cycle and of x_rms.
Coulomb (Eq. 6) against the event-driven exact solution (window 0.2-0.3 s, default dt): the
worst error over F_N = 20-140 N at 30, 80 and 200 Hz.

Prints a table and writes ``benchmarks/results/convergence.json``. Usage::

    python benchmarks/convergence.py
"""

from __future__ import annotations

import argparse
import math
import sys

from _results import start, write

from frictiongym.envs.core import ideal_params
from frictiongym.envs.core.params import DEFAULT_DT
from frictiongym.envs.core.reference import coulomb_reference_window, kernel_window, reference_window

T_END = 0.3
#: (frequency Hz, normal force N) of each scenario, as in tests/test_convergence.py.
SCENARIOS = {
    "stick": (80.0, 200.0),
    "stick-slip": (80.0, 115.0),
    "gross-slip": (80.0, 40.0),
    "resonance": (45.0, 90.0),
    "low": (10.0, 90.0),
    "high": (200.0, 90.0),
}
DTS = (4e-5, DEFAULT_DT, 1e-5)
RADAU_CHECK = ("low", "stick")
COULOMB_FREQUENCIES = (30.0, 80.0, 200.0)
COULOMB_FORCES = (20.0, 50.0, 80.0, 100.0, 140.0)
#: Acceptance of the issue at the default dt.
TOLERANCE = 1e-3


def window(frequency: float) -> tuple[float, float]:
    """Measurement window (s): the last ceil(0.1 f) cycles before T_END, start on a 4e-5 s grid."""
    cycles = math.ceil(0.1 * frequency)
    t_start = round((T_END - cycles / frequency) / 4e-5) * 4e-5
    return t_start, T_END


def lugre_study() -> list[dict[str, object]]:
    rows = []
    for name, (frequency, fn) in SCENARIOS.items():
        p = ideal_params(frequency=frequency)
        ref = reference_window(p, fn, *window(frequency), method="LSODA", rtol=1e-10)
        row: dict[str, object] = {"scenario": name, "frequency_hz": frequency, "normal_force_n": fn, "errors": []}
        for dt in DTS:
            e, x = kernel_window(p.replace(dt=dt), fn, *window(frequency))
            row["errors"].append(  # type: ignore[union-attr]
                {
                    "dt_s": dt,
                    "energy_per_cycle": abs(e / ref.energy_per_cycle - 1.0),
                    "x_rms": abs(x / ref.x_rms - 1.0),
                }
            )
        if name in RADAU_CHECK:
            radau = reference_window(p, fn, *window(frequency), method="Radau", rtol=1e-10)
            row["radau_vs_lsoda"] = {
                "energy_per_cycle": abs(radau.energy_per_cycle / ref.energy_per_cycle - 1.0),
                "x_rms": abs(radau.x_rms / ref.x_rms - 1.0),
            }
        rows.append(row)
    return rows


def coulomb_study() -> list[dict[str, object]]:
    rows = []
    for frequency in COULOMB_FREQUENCIES:
        p = ideal_params(friction_model="coulomb", frequency=frequency)
        worst = 0.0
        for fn in COULOMB_FORCES:
            ref = coulomb_reference_window(p, fn, 0.2, 0.3)
            e, x = kernel_window(p, fn, 0.2, 0.3)
            if ref.energy_per_cycle > 0.0:
                worst = max(worst, abs(e / ref.energy_per_cycle - 1.0))
            if ref.x_rms > 0.0:
                worst = max(worst, abs(x / ref.x_rms - 1.0))
        rows.append({"frequency_hz": frequency, "dt_s": DEFAULT_DT, "worst_error": worst})
    return rows


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.parse_args(argv)
    run = start("convergence", None if argv is None else [sys.argv[0], *argv])
    lugre = lugre_study()
    coulomb = coulomb_study()
    default = [next(e for e in r["errors"] if e["dt_s"] == DEFAULT_DT) for r in lugre]  # type: ignore[union-attr]
    result = {
        "t_end_s": T_END,
        "reference": "solve_ivp LSODA rtol 1e-10",
        "default_dt_s": DEFAULT_DT,
        "tolerance": TOLERANCE,
        "lugre": lugre,
        "coulomb": coulomb,
        "worst_at_default_dt": max(max(e["energy_per_cycle"], e["x_rms"]) for e in default),
    }
    out = write(run, result)
    print(f"{'scenario':<11} {'f Hz':>5} {'F_N N':>6}" + "".join(f" {f'dt = {dt:.0e} s':>19}" for dt in DTS))
    for r in lugre:
        cells = "".join(f" {e['energy_per_cycle']:>9.1e}/{e['x_rms']:.1e}" for e in r["errors"])  # type: ignore[union-attr]
        print(f"{r['scenario']:<11} {r['frequency_hz']:>5.0f} {r['normal_force_n']:>6.0f}{cells}")
    for r in coulomb:
        print(f"coulomb {r['frequency_hz']:.0f} Hz: worst {r['worst_error']:.1e}")
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
