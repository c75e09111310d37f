"""The shipped table of best known programmes and their proved bounds, per suite scenario.

For every single-tone scenario of the ``nominal`` and ``frequency`` suites (20 scenarios):
:func:`frictiongym.agents.optimum.find_best_known` with the default settings (no cache, no
shipped entry: every search runs), its wall time, the proved bound
(:func:`frictiongym.envs.core.certificates.certified_bound`) and the gap bound / best known.
Writes ``agents/data/best_known.json`` (the table the package ships, read by
:mod:`frictiongym.agents.best_known_table`) after every scenario, so an interrupted run resumes
where it stopped (``--fresh`` starts over), and ``benchmarks/results/best_known.json`` (the
same rows with the run's facts). Usage::

    python benchmarks/best_known_table.py [--suites nominal frequency] [--fresh]
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path
from typing import Any

from _results import result_path, start, write

from frictiongym.agents import optimum as opt
from frictiongym.agents.best_known_table import TABLE_PATH
from frictiongym.agents.cache import TuningCache
from frictiongym.envs.core.certificates import certified_bound
from frictiongym.envs.io import atomic_write_text
from frictiongym.eval.suites import load_suite

OUT = result_path("best_known")


def _search(scenario: Any) -> tuple[dict[str, Any], float]:
    """A fresh search (the shipped table bypassed), and its wall time (s)."""
    t0 = time.perf_counter()
    res = opt.find_best_known(scenario, cache=TuningCache(), shipped=False)
    return res.as_dict(), time.perf_counter() - t0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--suites", nargs="+", default=["nominal", "frequency"])
    ap.add_argument("--fresh", action="store_true", help="recompute every entry (default: resume)")
    args = ap.parse_args()
    run = start("best_known")
    settings_key = opt.best_known_settings_key(opt.BestKnownSettings(), 0, "bang-bang", "")
    settings_key.pop("fingerprint")
    old = {} if args.fresh or not TABLE_PATH.exists() else json.loads(TABLE_PATH.read_text(encoding="utf-8"))
    done = {json.dumps(e["physics"], sort_keys=True): e for e in old.get("entries", [])}
    entries: list[dict[str, Any]] = []
    rows: list[dict[str, Any]] = []
    print(
        f"{'suite':<9} {'scenario':<30} {'best known W':>12} {'fixed W':>9} {'bang-bang W':>11} {'bound W':>9} {'gap':>6} {'wall s':>7}"
    )
    for suite_name in args.suites:
        for sc in load_suite(suite_name).scenarios:
            if not sc.is_tone or sc.is_randomized:
                continue
            physics = sc.physics_dict()
            key = json.dumps(physics, sort_keys=True)
            if key in done and done[key]["settings_key"] == settings_key:
                entry = done[key]
            else:
                result, wall = _search(sc)
                bound, bound_name = certified_bound(sc.params)
                entry = {
                    "suite": suite_name,
                    "scenario": sc.label,
                    "physics": physics,
                    "settings_key": settings_key,
                    "best_known_w": result["power"],
                    "fixed_table_w": result["power_fixed"],
                    "bang_bang_w": result["structured_power"],
                    "bound_w": bound,
                    "bound_name": bound_name,
                    "gap": bound / result["power"],
                    "wall_s": wall,
                    "git_commit": run.git_commit,
                    "result": result,
                }
            entries.append(entry)
            done[key] = entry
            rows.append({k: v for k, v in entry.items() if k not in ("result", "physics", "settings_key")})
            print(
                f"{entry['suite']:<9} {entry['scenario']:<30} {entry['best_known_w']:>12.4f} {entry['fixed_table_w']:>9.4f} "
                f"{entry['bang_bang_w']:>11.4f} {entry['bound_w']:>9.4f} {entry['gap']:>6.3f} {entry['wall_s']:>7.1f}",
                flush=True,
            )
            table = {
                "command": "python benchmarks/best_known_table.py",
                "description": "best known programmes (default settings) per suite scenario, with the proved bound",
                "entries": sorted(done.values(), key=lambda e: (e["suite"], e["scenario"])),
            }
            atomic_write_text(Path(TABLE_PATH), json.dumps(table, indent=None, separators=(",", ":")) + "\n")
    write(run, {"rows": rows})
    print(f"wrote {TABLE_PATH} and {OUT}")


if __name__ == "__main__":
    main()
