"""Writes eval/data/broadband_record.csv: a synthetic stand-in for a measured shaker force (issue 14).

Run from the repository root: ``python benchmarks/make_broadband_record.py``.
"""

import numpy as np

from frictiongym.envs.excitation import Band, realize

rate, steps = 5000.0, 3000  # 0.6 s at 5 kHz
rng = np.random.default_rng(2026)
f = realize(Band(centre=45.0, bandwidth=20.0, rms=30.0), rng, rate, steps)
t = np.arange(steps + 1) / rate
f = f + 25.0 * np.cos(2 * np.pi * 97.0 * t + 0.3)
with open("eval/data/broadband_record.csv", "w") as fh:
    fh.write("# frictiongym: a SYNTHETIC record (no measurement), to exercise the record family.\n")
    fh.write("# Made by: band (centre 45 Hz, bandwidth 20 Hz, 30 N RMS) realized at 5 kHz for 0.6 s with\n")
    fh.write("# numpy.random.default_rng(2026), plus 25 N cos(2 pi 97 Hz t + 0.3). Columns: time (s), force (N).\n")
    fh.write("time,force\n")
    for ti, fi in zip(t, f, strict=True):
        fh.write(f"{ti:.6f},{fi:.6f}\n")
print(np.sqrt(np.mean(f**2)))
