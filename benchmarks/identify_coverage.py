"""Coverage of the identification's 95 % intervals (issue 27): synthetic recordings with a known
answer, identified from a perturbed start, and the share of intervals that hold the truth.

Three parameter sets (the paper preset; a Coulomb-like one with stiff bristles and almost no
Stribeck peak; a strongly pre-sliding one with soft bristles), each recorded with several noise
seeds (0.4 s at 10 kHz: a multisine excitation and voltage steps, the default sensor noise and
16-bit quantization), each fitted from a start 15 % off the truth in every free parameter.
Written to ``benchmarks/results/identify_coverage.json``. Usage::

    python benchmarks/identify_coverage.py            # 3 sets x 14 seeds = 42 data sets
    python benchmarks/identify_coverage.py --seeds 2  # a quick look
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from typing import Any

import numpy as np
from _results import start, write

from frictiongym.envs.core import paper_params
from frictiongym.envs.core.params import DamperParams
from frictiongym.eval.identification import S2_RETRY, identify
from frictiongym.eval.recording import synthesize

#: The parameter sets (changes to the paper preset, SI).
SETS: dict[str, dict[str, float]] = {
    "paper": {},
    # stiff bristles (pre-sliding deflection mu_c/sigma0 = 0.5 um) and a 5 % stiction peak
    "coulomb-like": {"sigma0": 1.0e6, "mu_s": 0.5413 * 1.05},
    # soft bristles: 54 um of pre-sliding deflection, of the order of x itself
    "presliding": {"sigma0": 1.0e4},
}
#: Relative offset of the start from the truth in every free parameter.
START_OFFSET = 0.15
#: Stated maxima of the relative 95 % interval half-widths on these data sets.
WIDTH_MAXIMA = {"mass": 0.01, "stiffness": 0.01, "damping": 0.02, "mu_c": 0.01}


def truth_value(p: object, name: str) -> float:
    return float(getattr(p, name))


def case_seed(set_name: str, seed: int) -> int:
    """The seed of data set ``seed`` of ``set_name``: distinct for every (set, seed), so that the
    sets see independent noise (with one seed shared by the three sets, one unlucky draw of the
    load-cell noise would count as three misses of the same interval)."""
    return 100_000 * list(SETS).index(set_name) + 100 * seed + 7


def fit_case(set_name: str, truth: DamperParams, seed: int, duration: float) -> dict[str, Any]:
    """One synthetic recording of ``truth`` (``duration`` s) identified from a start
    :data:`START_OFFSET` off: its estimates against the truth (SI), printed as a line."""
    noise_seed = case_seed(set_name, seed)
    rec = synthesize(truth, duration=duration, command="steps", excitation="multisine", seed=noise_seed)
    sign = np.where(np.random.default_rng(noise_seed).random(12) < 0.5, -1.0, 1.0)
    free = ("mass", "stiffness", "damping", "mu_c", "mu_s", "v_s", "sigma0", "sigma2", "pad_force_loss")
    start_vals = {n: truth_value(truth, n) * (1.0 + START_OFFSET * sign[i]) for i, n in enumerate(free) if n != "mu_s"}
    start_vals["mu_s"] = start_vals["mu_c"] * truth.mu_s / truth.mu_c
    # the base (the user's first guess) is off; m, k, c, mu_c and the pad-force loss then
    # start from the equation-error regression, the other parameters from the base
    res = identify([rec], truth.replace(**start_vals))
    rows = []
    for e in res.estimates:
        tv = truth.actuator_gain if e.name == "actuator_gain" else truth_value(truth, e.name)
        rows.append(
            {
                "name": e.name,
                "true": tv,
                "value": e.value,
                "low": e.low,
                "high": e.high,
                "covered": bool(e.covers(tv)),
                "relative_half_width": e.relative_half_width,
                "determined": e.determined,
            }
        )
    hits = sum(r["covered"] for r in rows)
    print(
        f"{set_name:13s} seed {seed}: {hits}/{len(rows)} covered, s^2 {res.residual_variance:.3f}, "
        f"{res.wall_s:.1f} s, converged {res.converged}",
        flush=True,
    )
    return {
        "set": set_name,
        "seed": seed,
        "noise_seed": noise_seed,
        "converged": res.converged,
        "residual_variance": res.residual_variance,
        "wall_s": res.wall_s,
        "estimates": rows,
    }


def summarize(cases: list[dict[str, Any]], t0: float) -> dict[str, Any]:
    """Coverage overall, per parameter and per set (with and without the POOR FIT data sets),
    the widest relative intervals against :data:`WIDTH_MAXIMA`, the wall times (s) since ``t0``."""
    names = [r["name"] for r in cases[0]["estimates"]]
    per_param = {
        n: float(np.mean([r["covered"] for c in cases for r in c["estimates"] if r["name"] == n])) for n in names
    }
    max_width = {
        n: float(max(r["relative_half_width"] for c in cases for r in c["estimates"] if r["name"] == n)) for n in names
    }
    overall = float(np.mean([r["covered"] for c in cases for r in c["estimates"]]))
    # the share's own 95 % interval: a bootstrap over data sets (the intervals of one data set
    # miss together when their parameters are correlated, so they are not independent trials)
    hits = np.array([[sum(r["covered"] for r in c["estimates"]), len(c["estimates"])] for c in cases], dtype=float)
    pick = np.random.default_rng(0).integers(0, len(cases), size=(2000, len(cases)))
    boot = hits[pick, 0].sum(axis=1) / hits[pick, 1].sum(axis=1)
    per_set = {s: float(np.mean([r["covered"] for c in cases if c["set"] == s for r in c["estimates"]])) for s in SETS}
    widths_ok = {n: max_width[n] <= WIDTH_MAXIMA[n] for n in WIDTH_MAXIMA if n in max_width}
    # the fits without identify's POOR FIT warning (s^2 above 1.5 times the stated noise)
    good = [c for c in cases if c["residual_variance"] <= S2_RETRY]
    coverage_good = float(np.mean([r["covered"] for c in good for r in c["estimates"]])) if good else math.nan
    per_param_good = {
        n: float(np.mean([r["covered"] for c in good for r in c["estimates"] if r["name"] == n])) for n in names
    }
    return {
        "data_sets": len(cases),
        "converged": sum(c["converged"] for c in cases),
        "coverage_overall": overall,
        "coverage_overall_interval_95": [float(np.quantile(boot, 0.025)), float(np.quantile(boot, 0.975))],
        "intervals": int(hits[:, 1].sum()),
        "intervals_missing_truth": int(hits[:, 1].sum() - hits[:, 0].sum()),
        "coverage_per_parameter": per_param,
        "coverage_per_set": per_set,
        "poor_fits": len(cases) - len(good),
        "coverage_without_poor_fits": coverage_good,
        "coverage_per_parameter_without_poor_fits": per_param_good,
        "max_relative_half_width": max_width,
        "width_maxima": WIDTH_MAXIMA,
        "widths_within_maxima": widths_ok,
        "wall_s_total": time.perf_counter() - t0,
        "wall_s_per_fit_median": float(np.median([c["wall_s"] for c in cases])),
    }


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=14, help="noise seeds per parameter set (default 14)")
    ap.add_argument("--duration", type=float, default=0.4, help="record length in s (default 0.4)")
    args = ap.parse_args(argv)
    run = start("identify_coverage", None if argv is None else [sys.argv[0], *argv])
    cases = []
    t0 = time.perf_counter()
    for set_name, changes in SETS.items():
        truth = paper_params(**changes)
        for seed in range(args.seeds):
            cases.append(fit_case(set_name, truth, seed, args.duration))
    summary = summarize(cases, t0)
    out = write(run, {"summary": summary, "cases": cases, "sets": SETS, "start_offset": START_OFFSET})
    overall = summary["coverage_overall"]
    print(
        f"coverage of the 95 % intervals: {overall:.3f} over {len(cases)} data sets "
        f"({sum(len(c['estimates']) for c in cases)} intervals); per parameter "
        + ", ".join(f"{n} {v:.2f}" for n, v in summary["coverage_per_parameter"].items())
    )
    print(f"without the {summary['poor_fits']} POOR FIT data sets: {summary['coverage_without_poor_fits']:.3f}")
    print(f"wrote {out}")
    return 0 if not math.isnan(overall) else 1


if __name__ == "__main__":
    sys.exit(main())
