"""Does the benchmark study reproduce the generalist table? Its trial of one seed against the record.

    python benchmarks/generalist_reproduction.py RESULTS_DIR [RESULTS_DIR ...] [--seed 0]

``benchmarks/results/generalist.json`` (the README's generalist table, ``benchmarks/generalist_table.py``)
holds the scores of the two frequency-suite generalists that ``frictiongym compare --suite
frequency --seed S`` trained. The benchmark study trains the same generalists through
``frictiongym sweep`` (``train/studies/benchmark.yml``, entry ``frequency``; the same training
config, ``tests/test_sweep.py``). This reads the PPO frequency runs under the folders (sweep or
compare folders, as ``benchmarks/benchmark_table.py`` reads them; e.g. the committed archive
``benchmarks/results/benchmark_runs``), takes the run of ``--seed`` (default: the record's seed),
and compares its score on every scenario with the record's: the largest absolute and relative
difference. Writes ``benchmarks/results/generalist_reproduction.json``.
"""

from __future__ import annotations

import argparse
import re
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from _results import load, start, write  # noqa: E402
from benchmark_table import read_runs  # noqa: E402


def record_scores(record: dict) -> dict[str, float]:
    """Scenario -> the generalist's score (W) in a generalist.json record."""
    out = {}
    for label, sc in record["result"]["scenarios"].items():
        for name, agent in sc["agents"].items():
            if name.startswith("ppo-generalist") and agent.get("score_w") is not None:
                out[label] = float(agent["score_w"])
    return out


def record_seed(record: dict) -> int | None:
    """The training seed in the record's run command (``--seed S``; none given: 0, compare's default)."""
    command = str(record["result"].get("command") or "")
    m = re.search(r"--seed[ =](\d+)", command)
    return int(m.group(1)) if m else (0 if command else None)


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("folders", nargs="+", type=Path, help="folders holding sweep or compare folders")
    p.add_argument("--seed", type=int, default=None, help="the seed to compare (default: the record's)")
    args = p.parse_args(argv)
    absent = [str(f) for f in args.folders if not f.is_dir()]
    if absent:
        raise SystemExit(f"generalist_reproduction: no such folder: {', '.join(absent)}")
    record = load("generalist")
    seed = args.seed if args.seed is not None else record_seed(record)
    if seed is None:
        raise SystemExit("generalist_reproduction: the record names no seed; give --seed")
    runs = [r for r in read_runs(args.folders) if (r.algorithm, r.suite, r.seed) == ("ppo", "frequency", seed)]
    if not runs:
        raise SystemExit(f"generalist_reproduction: no PPO frequency run of seed {seed} under the folders")
    run = start("generalist_reproduction", None if argv is None else ["benchmarks/generalist_reproduction.py", *argv])
    want, got = record_scores(record), runs[-1].score
    common = sorted(set(want) & set(got))
    rows = [{"scenario": s, "record_w": want[s], "study_w": got[s], "difference_w": got[s] - want[s]} for s in common]
    result = {
        "seed": seed,
        "record": {"command": record.get("command"), "run": record["result"].get("command")},
        "study_run": str(runs[-1].source),
        "scenarios": rows,
        "missing_in_study": sorted(set(want) - set(got)),
        "max_abs_difference_w": max((abs(r["difference_w"]) for r in rows), default=None),
        "max_relative_difference": max((abs(r["difference_w"]) / abs(r["record_w"]) for r in rows), default=None),
    }
    print(
        f"seed {seed}: {len(rows)} scenarios compared; largest difference "
        f"{result['max_abs_difference_w']:.2e} W ({result['max_relative_difference']:.2e} relative)"
    )
    print(write(run, result))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
