"""The LuGre storage bound (envs/core/lugre_bound.py) per scenario of the frequency suite and the
nominal pair: bound, best known (the shipped table), gap bound / best known, wall time.

    python benchmarks/lugre_bound.py [--max-substeps 1300] [--split | --split-nominal] [--jobs 2]

Writes ``benchmarks/results/lugre_bound.json``. A scenario whose steady state does not repeat
within ``--max-substeps`` kernel substeps gets no certificate (``bound_w`` then is the passive
ceiling F^2/(8c), named so).
"""

from __future__ import annotations

import argparse
import json
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any

from _results import start, write

from frictiongym.envs.core.certificates import passive_ceiling
from frictiongym.envs.core.lugre_bound import DEFAULT_MAX_SUBSTEPS, lugre_storage_bound
from frictiongym.eval.suites import load_suite

TABLE = Path(__file__).resolve().parents[1] / "agents" / "data" / "best_known.json"


def _certify(args: tuple[Any, bool, int]) -> tuple[Any, float]:
    """The certificate of one scenario and its wall time (s), in a worker process."""
    params, split, max_substeps = args
    t0 = time.perf_counter()
    res = lugre_storage_bound(params, split=split, max_substeps=max_substeps)
    return res, time.perf_counter() - t0


def _row(suite: str, scenario: Any, best: dict[str, dict[str, Any]], solved: tuple[Any, float]) -> dict[str, Any]:
    """One scenario's record (W, s)."""
    params = scenario.params
    res, wall = solved
    ok = res is not None and res.residual_w >= 0.0
    bound = res.bound_w if ok else passive_ceiling(params)
    known = best.get(f"{suite}/{scenario.label}", {}).get("best_known_w")
    return {
        "suite": suite,
        "scenario": scenario.label,
        "frequency_hz": params.frequency,
        "bound_w": bound,
        "bound_name": "lugre_storage_bound" if ok else "passive_ceiling",
        "passive_ceiling_w": passive_ceiling(params),
        "best_known_w": known,
        "gap": bound / known if known else None,
        "wall_s": wall,
        "certificate": None if res is None else res.as_dict(),
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--max-substeps", type=int, default=DEFAULT_MAX_SUBSTEPS)
    ap.add_argument("--split", action="store_true", help="the split certificate everywhere (slower)")
    ap.add_argument("--split-nominal", action="store_true", help="the split certificate on the nominal pair")
    ap.add_argument("--jobs", type=int, default=1, help="certificates solved at once (processes)")
    args = ap.parse_args()
    run = start("lugre_bound")
    entries = json.loads(TABLE.read_text(encoding="utf-8"))["entries"]
    best = {f"{e['suite']}/{e['scenario']}": e for e in entries}
    nominal = {repr(sc.params) for sc in load_suite("nominal").scenarios}
    cases = [
        (suite, sc)
        for suite in ("nominal", "frequency")
        for sc in load_suite(suite).scenarios
        if sc.is_tone and not sc.is_randomized
    ]
    keys: dict[str, tuple[Any, bool, int]] = {}
    for _, sc in cases:  # the nominal pair recurs in the frequency suite: solved once
        split = args.split or (args.split_nominal and repr(sc.params) in nominal)
        keys.setdefault(repr(sc.params), (sc.params, split, args.max_substeps))
    with ProcessPoolExecutor(max_workers=max(1, args.jobs)) as pool:
        solved = dict(zip(keys, pool.map(_certify, keys.values()), strict=True))
    rows = []
    print(f"{'suite':<9} {'scenario':<14} {'bound W':>9} {'best W':>9} {'gap':>6} {'wall s':>7}  bound")
    for suite, sc in cases:
        row = _row(suite, sc, best, solved[repr(sc.params)])
        rows.append(row)
        gap = f"{row['gap']:.3f}" if row["gap"] else "-"
        known = row["best_known_w"] or float("nan")
        print(
            f"{suite:<9} {sc.label:<14} {row['bound_w']:>9.4f} {known:>9.4f} {gap:>6} {row['wall_s']:>7.1f}  {row['bound_name']}",
            flush=True,
        )
    write(
        run,
        {
            "max_substeps": args.max_substeps,
            "split": args.split,
            "split_nominal": args.split_nominal,
            "jobs": args.jobs,
            "rows": rows,
        },
    )


if __name__ == "__main__":
    main()
