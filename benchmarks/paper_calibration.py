"""The paper reproduction: ``frictiongym calibrate`` (default settings: Table 3, 80 Hz, preload
100 N) run as a subprocess, its JSON summary (fitted values, residuals per voltage in % of the
largest measured value, optimum voltages, wall time) written to
``benchmarks/results/paper_calibration.json``. Usage::

    python benchmarks/paper_calibration.py
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile

from _results import start, write

CLI = ["calibrate", "--json"]


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.parse_args(argv)
    run = start("paper_calibration", None if argv is None else [sys.argv[0], *argv])
    with tempfile.TemporaryDirectory(prefix="paper_calibration_") as tmp:
        p = subprocess.run(
            [sys.executable, "-m", "frictiongym.cli", *CLI, "--out", tmp],
            capture_output=True,
            text=True,
            check=False,
            timeout=1800,
        )
    if p.returncode != 0:
        print(p.stderr, file=sys.stderr)
        return p.returncode
    summary = json.loads(p.stdout.strip().splitlines()[-1])
    out = write(run, {"cli": "frictiongym " + " ".join(CLI), "calibration": summary})
    print(
        f"max residual P_dis {summary['max_residual_percent']['p_dis']:.1f} %, x_rms"
        f" {summary['max_residual_percent']['x_rms']:.1f} %; optimum voltage measured"
        f" {summary['measured_optimum_voltage_v']:+.0f} V, simulated {summary['simulated_optimum_voltage_v']:+.0f} V;"
        f" fit {summary['wall_time_s']:.1f} s; wrote {out}"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
