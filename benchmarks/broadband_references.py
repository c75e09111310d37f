"""The references of every scenario of the packaged ``broadband`` suite (issue 14, item 3).

For each scenario (one per excitation family beyond the single tone, ideal preset), on the
episodes the default evaluation draws (``frictiongym eval`` without ``--quick``: seeds 0, 1, 2,
two episodes each, 0.5 s, the first 0.1 s not measured), the three in-sample references of
:func:`frictiongym.eval.evaluate.broadband_reference`:

* the best constant over those realizations (W);
* every classical law tuned on them, and the best (name, W);
* the clairvoyant reference (:mod:`frictiongym.agents.clairvoyant`, default settings: blocks of
  10 control steps, 5 levels, 3 passes), its ratio to the best constant, and its measured cost
  (s per episode on this machine), and the upper bound ``ceiling`` that comes with it
  (:func:`frictiongym.envs.core.certificates.record_ceiling`: any controller, any friction model).

Then (section ``passes``) the clairvoyant reference of the band and the Ornstein-Uhlenbeck
scenarios with 1, 2, 3 and 5 passes (the rest at the defaults): what each pass adds.

Nothing is cached (a fresh in-memory cache), so every wall time is a computation. The JSON goes
to ``benchmarks/results/broadband_references.json`` (through ``_results.py``).

Usage: ``python benchmarks/broadband_references.py [--quick] [--no-clairvoyant]``
(``--quick``: the quick evaluation settings, for a smoke run; its file is not the committed one).
"""

from __future__ import annotations

import argparse
import time

from _results import start, write

from frictiongym.agents.cache import TuningCache
from frictiongym.eval.defaults import QUICK_SETTINGS
from frictiongym.eval.evaluate import EvalSettings, broadband_reference
from frictiongym.eval.suites import load_suite


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="quick evaluation settings (smoke run)")
    ap.add_argument("--no-clairvoyant", action="store_true", help="skip the clairvoyant reference")
    ap.add_argument("--no-passes", action="store_true", help="skip the study of the clairvoyant's passes")
    args = ap.parse_args()
    run = start("broadband_references_quick" if args.quick else "broadband_references")
    settings = EvalSettings(
        clairvoyant=not args.no_clairvoyant, **(dict(QUICK_SETTINGS, quick=True) if args.quick else {})
    )
    suite = load_suite("broadband")
    rows = []
    for sc in suite.scenarios:
        cache = TuningCache()
        t0 = time.perf_counter()
        ref = broadband_reference(sc, settings, cache)
        wall = time.perf_counter() - t0
        bc = ref.best_constant
        cl = ref.best_classical or {}
        cv = ref.clairvoyant
        row = {
            "scenario": sc.label,
            "family": sc.excitation.kind,
            "best_constant_command": bc["command"],
            "best_constant_w": bc["power"],
            "best_classical_law": cl.get("law"),
            "best_classical_w": cl.get("power"),
            "classical_laws_w": {k: v.get("power") for k, v in cl.get("laws", {}).items()},
            "clairvoyant_w": None if cv is None else cv["power"],
            "clairvoyant_over_best_constant": None if cv is None else cv["power"] / bc["power"],
            "clairvoyant_s_per_episode": None if cv is None else cv["seconds_per_episode"],
            "ceiling_w": None if cv is None else cv["ceiling"],
            "clairvoyant_row_steps": None if cv is None else cv["row_steps"],
            "wall_s": wall,
        }
        rows.append(row)
        cvs = (
            "-"
            if cv is None
            else f"{cv['power']:.3f} W ({row['clairvoyant_over_best_constant']:.3f}x), ceiling {cv['ceiling']:.2f} W"
        )
        print(
            f"{sc.label:<24} {row['family']:<9} best const {bc['power']:8.3f} W  best classical "
            f"{row['best_classical_law']} {row['best_classical_w']:8.3f} W  clairvoyant {cvs}  [{wall:.1f} s]",
            flush=True,
        )
    passes = []
    if not args.no_clairvoyant and not args.no_passes:
        from frictiongym.agents.clairvoyant import DEFAULT_BLOCK, DEFAULT_LEVELS, clairvoyant_reference
        from frictiongym.eval.evaluate import realization_setup_of

        for sc, row in zip(suite.scenarios, rows, strict=True):
            if sc.excitation.kind not in ("band", "ou"):
                continue
            setup = realization_setup_of(settings, sc)
            for n_pass in (1, 2, 3, 5):
                cvp = clairvoyant_reference(
                    sc, setup, row["best_constant_command"], DEFAULT_BLOCK, DEFAULT_LEVELS, n_pass, TuningCache()
                )
                passes.append(
                    {
                        "scenario": sc.label,
                        "passes": n_pass,
                        "clairvoyant_w": cvp.power,
                        "clairvoyant_over_best_constant": cvp.power / row["best_constant_w"],
                        "compute_wall_s": cvp.compute_wall_s,
                    }
                )
                print(f"  passes {n_pass}: {sc.label} {cvp.power:.3f} W [{cvp.compute_wall_s:.1f} s]", flush=True)
    result = {
        "suite": suite.as_dict(),
        "settings": settings.as_dict(),
        "clairvoyant_settings": None if cv is None else {k: cv[k] for k in ("block", "levels", "passes")},
        "note": "in-sample references: found on the evaluation realizations; the clairvoyant one is a best found "
        "(a lower bound on the clairvoyant optimum), not an upper bound on causal policies",
        "scenarios": rows,
        "passes": passes,
    }
    path = write(run, result)
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
