"""The benchmark table: every (algorithm, suite) over seeds x scenarios, with intervals.

    python benchmarks/benchmark_table.py RESULTS_DIR [RESULTS_DIR ...] [--curves] [--reps N] [--archive DIR]

Reads every training result under the folders: the comparison folders that ``frictiongym
compare`` (the nominal pair, suite ``nominal``) and ``frictiongym compare --suite NAME`` write,
each one training seed: ``ROOT/summary.json`` (frames, wall time, the trained policies) and
``ROOT/eval/results.json`` (per scenario: every agent's measured score ``score_w.mean`` over
the evaluation episodes, the best constant ``best_constant.power``, the best known programme
``best_known.power``, the classical laws' scores). The seed is read from the training
configs ``ROOT/train/*/config.yaml``. And the experiment folders of ``frictiongym sweep``
(``train/studies/benchmark.yml``): ``ROOT/sweep.json`` (every trial: its entry's suite, algo,
seed, frames, wall time, status) and the merged ``ROOT/results.json`` (each trained model as
agent ``<algo>[<trial id>]``); the finished trials of one (algo, suite, seed) form one run,
the others are missing (a sweep in progress gives the table of what is complete).

For every (algorithm, suite) the per-seed, per-scenario scores form a (seeds, scenarios) matrix
of score / best constant and of score / best known; :mod:`frictiongym.eval.intervals` gives
their IQM and mean with 95 % stratified bootstrap intervals, the probability of improvement
over the best classical law of each scenario, and the worst (seed, scenario) pair. Writes
``benchmarks/results/benchmark_table.json`` (with the command and commit) and
``benchmarks/results/benchmark_table.md``, which say which entries of the study (the issue's
algorithms x suites, seeds 0-4) are missing. ``--curves`` also draws, per entry, the held-out
learning curve (median and interquartile band across seeds) into ``benchmarks/results/figures``.
"""

from __future__ import annotations

import argparse
import json
import re
import sys
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "benchmarks"))

from _results import RESULTS_DIR, start, write  # noqa: E402

from frictiongym.eval.intervals import (  # noqa: E402
    interval_estimates,
    performance_profile,
    probability_of_improvement,
    worst_pair,
)

#: Classical semi-active laws (the best of them per scenario is the "best classical law").
CLASSICAL_LAWS = ("switching", "modulated", "lyapunov", "clipped-optimal", "clipped-optimal-lugre")
#: The study of issue 26: (algorithm, suite) entries and the seeds each should have.
EXPECTED = (
    ("ppo", "nominal"),
    ("ppo", "frequency"),
    ("ppo", "broadband"),
    ("ppo_lstm", "nominal"),
    ("ppo_lstm", "frequency"),
    ("ppo_lstm", "broadband"),
    ("sac", "nominal"),
    ("sac", "broadband"),
    ("td3", "nominal"),
    ("td3", "broadband"),
)
EXPECTED_SEEDS = (0, 1, 2, 3, 4)
REFERENCES = ("best_constant", "best_known")
#: Thresholds of the performance profiles, per reference (score / best known, score / best constant).
PROFILE_TAUS = {
    "best_known": np.round(np.linspace(0.90, 1.02, 13), 3),
    "best_constant": np.round(np.linspace(0.8, 2.4, 17), 3),
}


@dataclass
class Run:
    """One training seed of one (algorithm, suite): its scores per scenario (W)."""

    algorithm: str
    suite: str
    seed: int | str
    source: Path
    score: dict[str, float]
    best_constant: dict[str, float]
    best_known: dict[str, float | None]
    best_classical: dict[str, float | None]
    frames: int
    wall_s: float
    train_dirs: list[Path] = field(default_factory=list)
    #: the learning curve's name of a training folder (default: the folder's name)
    train_names: dict[str, str] = field(default_factory=dict)
    #: the physical ceiling F^2/(8c) (W) of each harmonic scenario (None under any other excitation)
    ceiling: dict[str, float | None] = field(default_factory=dict)
    #: scenarios whose best constant is its steady-state power (no best-constant agent was evaluated)
    steady_best_constant: set[str] = field(default_factory=set)


# ---------------------------------------------------------------------------- reading
def _seed_of(root: Path) -> int | str:
    import yaml

    seeds = set()
    for cfg in sorted((root / "train").glob("*/config.yaml")):
        data = yaml.safe_load(cfg.read_text())
        if isinstance(data, dict) and "seed" in data:
            seeds.add(int(data["seed"]))
    return seeds.pop() if len(seeds) == 1 else root.name


def _classical(scenario: dict[str, Any]) -> float | None:
    powers = [float(a["score_w"]["mean"]) for a in scenario["agents"] if a.get("kind") in CLASSICAL_LAWS]
    extra = scenario.get("best_classical")
    if isinstance(extra, dict) and extra.get("power") is not None:
        powers.append(float(extra["power"]))
    return max(powers) if powers else None


def read_root(root: Path) -> list[Run]:
    """The runs of one comparison folder (one per trained policy label); [] if it is none."""
    summary_path, results_path = root / "summary.json", root / "eval" / "results.json"
    if not (summary_path.is_file() and results_path.is_file()):
        return []
    summary = json.loads(summary_path.read_text())
    results = json.loads(results_path.read_text())
    if "rows" in summary:  # compare --suite
        suite = str(summary["suite"])
        labels = [str(p["label"]) for p in summary["policies"]]
        frames = sum(int(p["frames"]) for p in summary["policies"])
        wall = sum(float(p["training_wall_s"]) for p in summary["policies"])
    elif "scenarios" in summary:  # compare: the nominal pair, PPO
        suite, labels = "nominal", ["ppo"]
        frames = sum(int(s["training_frames"]) for s in summary["scenarios"])
        wall = sum(float(s["training_wall_s"]) for s in summary["scenarios"])
    else:
        return []
    seed = _seed_of(root)
    names = _training_names(root, summary)
    # one run per entry: the generalists of one suite (ppo-generalist-0 for one actuator,
    # ppo-generalist-1 for the other) together cover its scenarios; a variant (ppo-stack8) is
    # an entry of its own
    entries: dict[str, list[str]] = {}
    for label in dict.fromkeys(labels):
        entries.setdefault(re.sub(r"-generalist-\d+$", "", label), []).append(label)
    runs = []
    for entry, members in entries.items():
        run = Run(entry.split("-stack")[0], suite, seed, root, {}, {}, {}, {}, frames, wall)
        run.algorithm = entry
        run.train_dirs = sorted(p.parent for p in (root / "train").glob("*/evaluations.csv"))
        run.train_names = {str(d): names[d.name] for d in run.train_dirs if d.name in names}
        for sc in results["scenarios"]:
            agent = next((a for a in sc["agents"] if a["agent"] in members), None)
            if agent is not None:
                _add_score(run, sc, agent)
        runs.append(run)
    return runs


def _training_names(root: Path, summary: dict[str, Any]) -> dict[str, str]:
    """Training folder name -> its training scenario's label (``ideal-80Hz``, a generalist's
    ``ideal-random-80Hz``), the names a sweep's trials carry, so that the learning curves of one
    training scenario join across comparison and sweep folders."""
    from frictiongym.envs.scenario import Scenario

    out = {}
    for s in summary.get("scenarios", []):  # compare: the nominal pair
        if s.get("run") and s.get("scenario"):
            out[Path(str(s["run"])).name] = str(s["scenario"])
    for policy in summary.get("policies", []):  # compare --suite
        if policy.get("run") and policy.get("training_scenario"):
            out[Path(str(policy["run"])).name] = Scenario.from_dict(policy["training_scenario"]).label
    return out


def _add_score(run: Run, sc: dict[str, Any], agent: dict[str, Any]) -> None:
    """``agent``'s score on the scenario ``sc`` of a results.json, with its references."""
    name = str(sc["label"])
    run.score[name] = float(agent["score_w"]["mean"])
    # the best constant measured as the agents are (the same episodes and window: from rest, a
    # transient left out), where the evaluation ran the best-constant agent; else its steady state
    measured = next((a for a in sc["agents"] if a.get("kind") == "best-constant"), None)
    run.best_constant[name] = (
        float(measured["score_w"]["mean"]) if measured is not None else float(sc["best_constant"]["power"])
    )
    if measured is None:
        run.steady_best_constant.add(name)
    known = sc.get("best_known") or sc.get("optimum")
    run.best_known[name] = None if not known else float(known["power"])
    run.best_classical[name] = _classical(sc)
    harmonic = not (sc.get("scenario") or {}).get("excitation")
    params = sc.get("params") or {}
    run.ceiling[name] = (
        float(params["amplitude"]) ** 2 / (8.0 * float(params["damping"]))
        if harmonic and params.get("amplitude") and params.get("damping")
        else None
    )


def read_sweep(root: Path) -> list[Run]:
    """The runs of a sweep's experiment folder: one per (algo, suite, seed) of its finished
    trials, the suite being the trial's entry's (its name where it has none)."""
    summary_path, results_path = root / "sweep.json", root / "results.json"
    if not (summary_path.is_file() and results_path.is_file()):
        return []
    summary = json.loads(summary_path.read_text())
    by_agent: dict[str, list[tuple[dict[str, Any], dict[str, Any]]]] = {}
    for sc in json.loads(results_path.read_text())["scenarios"]:
        for agent in sc["agents"]:
            by_agent.setdefault(str(agent["agent"]), []).append((sc, agent))
    runs: dict[tuple[str, str, int], Run] = {}
    for t in summary["trials"]:
        if t.get("status") != "finished":
            continue
        suite = str(t.get("suite") or t.get("entry") or summary["study"]["name"])
        key = (str(t["algo"]), suite, int(t["seed"]))
        run = runs.setdefault(key, Run(key[0], suite, key[2], root, {}, {}, {}, {}, 0, 0.0))
        run.frames += int(t["timesteps"])
        run.wall_s += float(t["wall_s"] or 0.0)
        if t.get("run"):
            run.train_dirs.append(root / t["run"])
            run.train_names[str(root / t["run"])] = str(t["scenario"])
        for sc, agent in by_agent.get(f"{t['algo']}[{t['trial_id']}]", []):
            _add_score(run, sc, agent)
    return list(runs.values())


def read_runs(folders: Sequence[Path]) -> list[Run]:
    """Every run under ``folders``: each comparison folder found by its ``summary.json``, each
    sweep's experiment folder by its ``sweep.json``."""
    roots = sorted({p.parent for f in folders for p in Path(f).rglob("summary.json")})
    sweeps = sorted({p.parent for f in folders for p in Path(f).rglob("sweep.json")})
    return [run for root in roots for run in read_root(root)] + [run for root in sweeps for run in read_sweep(root)]


# ---------------------------------------------------------------------------- statistics
def _matrix(runs: list[Run], tasks: list[str], values: str, reference: str | None) -> np.ndarray | None:
    """(runs, tasks) of ``values`` over ``reference`` (None: the raw values); None if one is missing."""
    out = np.empty((len(runs), len(tasks)))
    for i, run in enumerate(runs):
        for j, task in enumerate(tasks):
            num = getattr(run, values)[task]
            den = 1.0 if reference is None else getattr(run, reference).get(task)
            if num is None or den is None or not den > 0:
                return None
            out[i, j] = num / den
    return out


def entry_statistics(runs: list[Run], reps: int, seed: int = 0) -> dict[str, Any]:
    """IQM and mean [CI] of each ratio, P(improvement) over the best classical law, the worst pair."""
    tasks = sorted(set.intersection(*(set(r.score) for r in runs)))
    partial = sorted(set.union(*(set(r.score) for r in runs)) - set(tasks))
    out: dict[str, Any] = {
        "seeds": [r.seed for r in runs],
        "scenarios": tasks,
        "scenarios_missing_in_some_seed": partial,
        "frames_per_seed": [r.frames for r in runs],
        "training_wall_s_per_seed": [r.wall_s for r in runs],
        "training_wall_s_total": float(sum(r.wall_s for r in runs)),
        "sources": [str(r.source) for r in runs],
        "best_constant_steady_state_on": sorted(set().union(*(r.steady_best_constant for r in runs)) & set(tasks)),
    }
    if not tasks:
        return out
    for ref in REFERENCES:
        m = _matrix(runs, tasks, "score", ref)
        if m is None:
            out[ref] = None
            continue
        est = interval_estimates(m, reps=reps, seed=seed)
        out[ref] = {
            "iqm": est["iqm"].as_dict(),
            "mean": est["mean"].as_dict(),
            "worst": worst_pair(m, runs=[r.seed for r in runs], tasks=tasks),
            "performance_profile": performance_profile(m, PROFILE_TAUS[ref], reps=min(reps, 500), seed=seed).as_dict(),
            "scores": m.tolist(),
        }
    x, y = _matrix(runs, tasks, "score", None), _matrix(runs, tasks, "best_classical", None)
    if x is not None and y is not None:
        out["probability_of_improvement_over_best_classical"] = probability_of_improvement(
            x, y, reps=reps, seed=seed
        ).as_dict()
    return out


def per_scenario(runs: list[Run]) -> list[dict[str, Any]]:
    """Per scenario of an entry: its references (W) and the mean and the smallest over seeds of
    the score / best constant and / best known (None where a reference is missing)."""
    rows = []
    for task in sorted(set.intersection(*(set(r.score) for r in runs)), key=_scenario_order):
        row: dict[str, Any] = {"scenario": task, "seeds": len(runs)}
        for ref in REFERENCES:
            dens = [getattr(r, ref).get(task) for r in runs]
            ok = all(d is not None and d > 0 for d in dens)
            ratios = [r.score[task] / d for r, d in zip(runs, dens, strict=True)] if ok else None
            row[f"{ref}_w"] = float(np.mean(dens)) if ok else None  # type: ignore[arg-type]
            row[f"mean_{ref}"] = float(np.mean(ratios)) if ratios else None
            row[f"min_{ref}"] = float(np.min(ratios)) if ratios else None
        rows.append(row)
    return rows


def _scenario_order(label: str) -> tuple[str, float, str]:
    """``ideal-44Hz`` before ``ideal-100Hz``: by the text before the frequency, then the frequency."""
    m = re.match(r"^(.*?)-(\d+(?:\.\d+)?)Hz$", label)
    return (m.group(1), float(m.group(2)), "") if m else (label, 0.0, label)


def group_runs(runs: list[Run]) -> tuple[dict[tuple[str, str], list[Run]], list[str]]:
    """Runs by (algorithm, suite), one per seed (the last found of a repeated seed, said in the notes)."""
    groups: dict[tuple[str, str], dict[Any, Run]] = {}
    notes = []
    for run in runs:
        seeds = groups.setdefault((run.algorithm, run.suite), {})
        if run.seed in seeds:
            notes.append(f"{run.algorithm}/{run.suite} seed {run.seed}: {run.source} replaces {seeds[run.seed].source}")
        seeds[run.seed] = run
    return {k: [v[s] for s in sorted(v, key=str)] for k, v in groups.items()}, notes


def missing_entries(groups: dict[tuple[str, str], list[Run]]) -> list[str]:
    """What the study lacks: whole entries, seeds 0-4 of the entries that exist, and the
    scenarios of a suite (those any algorithm has a score on) an entry's seed has no score on."""
    out = []
    suite_scenarios: dict[str, set[str]] = {}
    for (_, suite), runs in groups.items():
        suite_scenarios.setdefault(suite, set()).update(*(r.score for r in runs))
    for key in EXPECTED:
        runs = groups.get(key, [])
        have = {r.seed for r in runs}
        lacking = [s for s in EXPECTED_SEEDS if s not in have]
        if not have:
            out.append(f"{key[0]} on {key[1]}: no result")
            continue
        if lacking:
            out.append(f"{key[0]} on {key[1]}: seeds {', '.join(map(str, lacking))} missing")
        for scenario in sorted(suite_scenarios.get(key[1], set())):
            without = [str(r.seed) for r in runs if scenario not in r.score]
            if without:
                out.append(f"{key[0]} on {key[1]}: {scenario} missing for seeds {', '.join(without)}")
    return out


# ---------------------------------------------------------------------------- targets
#: The study's targets for PPO (benchmark figures, not tests). Frequency suite, every seed of the
#: generalists at every scenario: score >= 0.99 x the best constant (>= 1.00 x where the best
#: constant is below 0.95 F^2/(8c), so that a time-varying force has room) and >= 0.97 x the best
#: known; IQM over seeds x scenarios >= 0.99 x best known. Nominal pair: every seed >= 0.99 x best known.
FREQUENCY_MIN_BC, FREQUENCY_MIN_BC_ROOM, ROOM_BELOW = 0.99, 1.00, 0.95
FREQUENCY_MIN_BK, FREQUENCY_IQM_BK, NOMINAL_MIN_BK = 0.97, 0.99, 0.99


def target_checks(
    groups: dict[tuple[str, str], list[Run]], table_entries: list[dict[str, Any]]
) -> list[dict[str, Any]]:
    """Each PPO target: its threshold, whether it is met, and every (seed, scenario) that misses,
    by how much (ratio and threshold). Targets of an entry with no result are left out."""
    out: list[dict[str, Any]] = []

    def per_pair(runs: list[Run], name: str, ref: str, threshold: Any) -> dict[str, Any]:
        misses, worst = [], None
        for run in runs:
            for task in sorted(run.score, key=_scenario_order):
                den = getattr(run, ref).get(task)
                if den is None or not den > 0:
                    continue
                ratio, need = run.score[task] / den, threshold(run, task)
                worst = ratio if worst is None else min(worst, ratio)
                if ratio < need:
                    misses.append({"seed": run.seed, "scenario": task, "ratio": ratio, "threshold": need})
        return {"target": name, "met": not misses, "worst": worst, "misses": misses, "seeds": [r.seed for r in runs]}

    def room(run: Run, task: str) -> float:
        ceiling = run.ceiling.get(task)
        little = ceiling is not None and run.best_constant[task] < ROOM_BELOW * ceiling
        return FREQUENCY_MIN_BC_ROOM if little else FREQUENCY_MIN_BC

    frequency = groups.get(("ppo", "frequency"))
    if frequency:
        out.append(
            per_pair(
                frequency,
                f"PPO generalists, every (seed, scenario): >= {FREQUENCY_MIN_BC:.2f} x best constant "
                f"(>= {FREQUENCY_MIN_BC_ROOM:.2f} x where it is below {ROOM_BELOW:.2f} F^2/(8c))",
                "best_constant",
                room,
            )
        )
        out.append(
            per_pair(
                frequency,
                f"PPO generalists, every (seed, scenario): >= {FREQUENCY_MIN_BK:.2f} x best known",
                "best_known",
                lambda run, task: FREQUENCY_MIN_BK,
            )
        )
        entry = next(e for e in table_entries if (e["algorithm"], e["suite"]) == ("ppo", "frequency"))
        bk = entry.get("best_known")
        if bk:
            iqm = float(bk["iqm"]["estimate"])
            out.append(
                {
                    "target": f"PPO generalists, IQM over seeds x scenarios: >= {FREQUENCY_IQM_BK:.2f} x best known",
                    "met": iqm >= FREQUENCY_IQM_BK,
                    "worst": iqm,
                    "misses": [] if iqm >= FREQUENCY_IQM_BK else [{"iqm": iqm, "threshold": FREQUENCY_IQM_BK}],
                    "seeds": entry["seeds"],
                }
            )
    nominal = groups.get(("ppo", "nominal"))
    if nominal:
        out.append(
            per_pair(
                nominal,
                f"PPO specialists on the nominal pair, every seed: >= {NOMINAL_MIN_BK:.2f} x best known",
                "best_known",
                lambda run, task: NOMINAL_MIN_BK,
            )
        )
    return out


def build_table(folders: Sequence[Path], reps: int) -> dict[str, Any]:
    """The whole table (JSON-able)."""
    groups, notes = group_runs(read_runs(folders))
    entries = [
        {"algorithm": algo, "suite": suite, **entry_statistics(runs, reps), "per_scenario": per_scenario(runs)}
        for (algo, suite), runs in sorted(groups.items())
    ]
    for e in entries:
        if e.get("best_constant_steady_state_on"):
            notes.append(
                f"{e['algorithm']}/{e['suite']}: no best-constant agent was evaluated on "
                f"{', '.join(e['best_constant_steady_state_on'])}; / BC there is over its steady-state power"
            )
    import os

    from _results import cpu_model

    return {
        "machine": cpu_model(),
        "cores": len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count(),
        "sources": [str(f) for f in folders],
        "bootstrap_reps": reps,
        "confidence": 0.95,
        "entries": entries,
        "missing": missing_entries(groups),
        "targets": target_checks(groups, entries),
        "notes": notes,
    }


# ---------------------------------------------------------------------------- output
def _ci(d: dict[str, Any] | None) -> str:
    return "-" if not d else f"{d['estimate']:.3f} [{d['low']:.3f}, {d['high']:.3f}]"


def _worst(d: dict[str, Any] | None) -> str:
    return "-" if not d else f"{d['worst']['score']:.3f} (seed {d['worst']['run']}, {d['worst']['task']})"


def markdown(table: dict[str, Any], command: str) -> str:
    """The table as Markdown: one row per (algorithm, suite), then what is missing."""
    lines = [
        "# Benchmark table",
        "",
        "IQM and mean over seeds x scenarios with 95 % stratified bootstrap intervals "
        f"({table['bootstrap_reps']} replications), of the measured score over each scenario's best constant (/ BC: "
        "the best-constant agent's score, measured as the agents are) "
        "and best known programme (/ BK); P(> classical): probability of improvement over the best classical "
        "law of each scenario; worst: the smallest score / BK and its (seed, scenario).",
        "",
        "| algorithm | suite | seeds | scenarios | IQM / BC | mean / BC | IQM / BK | mean / BK | P(> classical) "
        "| worst / BK | frames per seed (its policies) | training wall (s, all seeds) | core-hours |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for e in table["entries"]:
        bc, bk = e.get("best_constant"), e.get("best_known")
        frames = sorted(set(e["frames_per_seed"]))
        lines.append(
            f"| {e['algorithm']} | {e['suite']} | {len(e['seeds'])} | {len(e['scenarios'])} | "
            f"{_ci(bc and bc['iqm'])} | {_ci(bc and bc['mean'])} | {_ci(bk and bk['iqm'])} | {_ci(bk and bk['mean'])} | "
            f"{_ci(e.get('probability_of_improvement_over_best_classical'))} | {_worst(bk)} | "
            f"{', '.join(map(str, frames))} | {e['training_wall_s_total']:.0f} | "
            f"{e['training_wall_s_total'] * table['cores'] / 3600:.2f} |"
        )
    lines += [
        "",
        f"Machine: {table['machine']}, {table['cores']} cores; core-hours = training wall x cores (the "
        "trainings ran on a machine shared with other jobs, so they are an upper bound for an idle one).",
        "",
        "## Missing",
        "",
    ]
    lines += [f"- {m}" for m in table["missing"]] or ["- nothing: every entry of the study has seeds 0-4"]
    several = [e for e in table["entries"] if len(e["seeds"]) > 1 and e.get("per_scenario")]
    if several:
        lines += ["", "## Per scenario", ""]
        lines.append(
            "Mean and smallest over seeds of the score / best constant (BC) and / best known (BK); "
            "the references in W. Entries with two seeds or more."
        )
    for e in several:
        lines += [
            "",
            f"{e['algorithm']} on {e['suite']}, seeds {', '.join(map(str, e['seeds']))}:",
            "",
            "| scenario | BC (W) | BK (W) | mean / BC | min / BC | mean / BK | min / BK |",
            "|---|---|---|---|---|---|---|",
        ]
        for row in e["per_scenario"]:
            cells = [row["scenario"]]
            cells += ["-" if row[f"{r}_w"] is None else f"{row[f'{r}_w']:.3f}" for r in REFERENCES]
            for r in REFERENCES:
                cells += ["-" if row[f"{k}_{r}"] is None else f"{row[f'{k}_{r}']:.3f}" for k in ("mean", "min")]
            lines.append("| " + " | ".join(cells) + " |")
    if table.get("targets"):
        lines += ["", "## Targets", ""]
        for t in table["targets"]:
            seeds = ", ".join(map(str, t["seeds"]))
            verdict = "met" if t["met"] else f"missed ({len(t['misses'])})"
            lines.append(f"- {t['target']} (seeds {seeds}): **{verdict}**; worst {t['worst']:.3f}")
            by_scenario: dict[str, list[dict[str, Any]]] = {}
            for m in t["misses"]:
                if "scenario" in m:
                    by_scenario.setdefault(m["scenario"], []).append(m)
            for scenario in sorted(by_scenario, key=_scenario_order):
                ms = by_scenario[scenario]
                low, high = min(m["ratio"] for m in ms), max(m["ratio"] for m in ms)
                span = f"{low:.3f}" if len(ms) == 1 else f"{low:.3f}-{high:.3f}"
                seeds_missing = ", ".join(str(m["seed"]) for m in ms)
                lines.append(
                    f"  - {scenario}: seed{'s' if len(ms) > 1 else ''} {seeds_missing} of {len(t['seeds'])} "
                    f"at {span} (< {ms[0]['threshold']:.2f})"
                )
    if table["notes"]:
        lines += ["", "## Notes", "", *(f"- {n}" for n in table["notes"])]
    lines += ["", "Made by:", "", "```", command, "```", ""]
    return "\n".join(lines)


def _curve(train_dir: Path) -> tuple[np.ndarray, np.ndarray] | None:
    """(timesteps, held-out score in W) of a run's ``evaluations.csv`` (P_dis in older runs)."""
    import csv

    path = train_dir / "evaluations.csv"
    if not path.is_file():
        return None
    rows = list(csv.DictReader(path.open()))
    key = "score_mean_w" if rows and "score_mean_w" in rows[0] else "p_dis_mean_w"
    if not rows or key not in rows[0]:
        return None
    return np.array([float(r["timesteps"]) for r in rows]), np.array([float(r[key]) for r in rows])


def learning_curve_figure(curves: Sequence[tuple[np.ndarray, np.ndarray]], path: Path, title: str) -> Path:
    """Median and interquartile band across seeds of held-out learning curves (PNG, Agg).
    The curves are interpolated onto the frames of the shortest one."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    if not curves:
        raise ValueError("curves must hold at least one (timesteps, score) curve")
    grid = min((c[0] for c in curves), key=lambda t: t[-1])
    ys = np.array([np.interp(grid, t, y) for t, y in curves])
    q25, med, q75 = np.percentile(ys, [25, 50, 75], axis=0)
    fig, ax = plt.subplots(figsize=(6, 3.5))
    ax.fill_between(grid, q25, q75, alpha=0.3, label="interquartile range")
    ax.plot(grid, med, label=f"median of {len(curves)} seed(s)")
    ax.set_xlabel("training frames")
    ax.set_ylabel("held-out score (W)")
    ax.set_title(title)
    ax.legend()
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


Curves = list[tuple[np.ndarray, np.ndarray]]


def _short(name: str) -> str:
    """A training scenario's label for a title or a file name: a generalist's label holds its
    training options, so its actuator (``ideal-generalist``) names it."""
    return f"{name.split('-random')[0]}-generalist" if "-random" in name else name


def _curves_by_name(runs: list[Run]) -> dict[str, Curves]:
    """Training scenario label -> the held-out curves of its seeds."""
    by_name: dict[str, Curves] = {}
    for run in runs:
        for d in run.train_dirs:
            c = _curve(d)
            if c is not None:
                by_name.setdefault(run.train_names.get(str(d), d.name), []).append(c)
    return by_name


def suite_curves_figure(suite: str, curves: dict[str, dict[str, Curves]], path: Path) -> Path:
    """One panel per training scenario of ``suite``, in each the median and interquartile band
    across seeds of every algorithm's held-out curve (``curves``: algorithm -> scenario -> curves)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    panels = sorted({name for by_name in curves.values() for name in by_name})
    if not panels:
        raise ValueError("curves must hold at least one (timesteps, score) curve")
    cols = min(len(panels), 4)
    rows = -(-len(panels) // cols)
    fig, axes = plt.subplots(rows, cols, figsize=(3.6 * cols, 2.9 * rows), squeeze=False)
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for ax, name in zip(axes.flat, panels, strict=False):
        for k, (algo, by_name) in enumerate(sorted(curves.items())):
            if name not in by_name:
                continue
            runs = by_name[name]
            grid = min((c[0] for c in runs), key=lambda t: t[-1])
            ys = np.array([np.interp(grid, t, y) for t, y in runs])
            q25, med, q75 = np.percentile(ys, [25, 50, 75], axis=0)
            colour = colours[k % len(colours)]
            ax.fill_between(grid, q25, q75, alpha=0.25, color=colour, linewidth=0)
            ax.plot(grid, med, color=colour, label=f"{algo} ({len(runs)} seed{'s' if len(runs) > 1 else ''})")
        ax.set_title(_short(name).replace("-generalist", " generalist"), fontsize=9)
        ax.set_xlabel("training frames", fontsize=8)
        ax.set_ylabel("held-out score (W)", fontsize=8)
        ax.tick_params(labelsize=7)
        ax.legend(fontsize=7)
    for ax in list(axes.flat)[len(panels) :]:
        ax.axis("off")
    fig.suptitle(f"{suite}: held-out learning curves, median and interquartile band across seeds", fontsize=10)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def draw_curves(folders: Sequence[Path], out: Path) -> list[Path]:
    """One learning-curve figure per (algorithm, suite, training scenario) with two seeds or more,
    and one per suite with every algorithm (``learning_curves_<suite>.png``)."""
    groups, _ = group_runs(read_runs(folders))
    paths = []
    by_suite: dict[str, dict[str, dict[str, Curves]]] = {}
    for (algo, suite), runs in sorted(groups.items()):
        by_name = _curves_by_name(runs)
        if by_name:
            by_suite.setdefault(suite, {})[algo] = by_name
        for name, curves in sorted(by_name.items()):
            if len(curves) < 2:
                continue  # a band across seeds needs seeds: one run's curve is in its own folder
            file = out / f"learning_curve_{algo}_{suite}_{_short(name)}.png"
            paths.append(learning_curve_figure(curves, file, f"{algo} on {suite}: {_short(name)}"))
    for suite, curves in sorted(by_suite.items()):
        paths.append(suite_curves_figure(suite, curves, out / f"learning_curves_{suite}.png"))
    return paths


def archive(folders: Sequence[Path], dest: Path) -> list[Path]:
    """Copy what :func:`read_runs` and :func:`draw_curves` read (and nothing else: no model) from
    every comparison and sweep folder under ``folders`` into ``dest``, keeping each folder's
    layout, so that the table and its figures rebuild from ``dest`` alone (a committed archive)."""
    import shutil

    copied: list[Path] = []

    def keep(root: Path, rel: str) -> None:
        src = root / rel
        if src.is_file():
            target = dest / root.name / rel
            if target.resolve() != src.resolve():  # a folder of the archive itself is kept as it is
                target.parent.mkdir(parents=True, exist_ok=True)
                shutil.copy2(src, target)
            copied.append(target)

    for root in sorted({p.parent for f in folders for p in Path(f).rglob("summary.json")}):
        for rel in ("summary.json", "eval/results.json"):
            keep(root, rel)
        for cfg in sorted((root / "train").glob("*/config.yaml")):
            for name in ("config.yaml", "evaluations.csv"):
                keep(root, str((cfg.parent / name).relative_to(root)))
    for root in sorted({p.parent for f in folders for p in Path(f).rglob("sweep.json")}):
        for rel in ("sweep.json", "results.json"):
            keep(root, rel)
        for t in json.loads((root / "sweep.json").read_text()).get("trials", []):
            if t.get("run"):
                for name in ("config.yaml", "evaluations.csv"):
                    keep(root, f"{t['run']}/{name}")
    return copied


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("folders", nargs="+", type=Path, help="folders holding comparison folders")
    p.add_argument("--reps", type=int, default=2000, help="bootstrap replications (default 2000)")
    p.add_argument("--curves", action="store_true", help="also draw the learning curves")
    p.add_argument("--out", type=Path, default=RESULTS_DIR, help="folder of the outputs (default benchmarks/results)")
    p.add_argument(
        "--archive",
        type=Path,
        default=None,
        help="also copy the files the table reads (results, configs, learning curves; no model) into this folder",
    )
    args = p.parse_args(argv)
    absent = [str(f) for f in args.folders if not f.is_dir()]
    if absent:
        raise SystemExit(f"benchmark_table: no such folder: {', '.join(absent)}")
    if args.archive is not None:
        print(f"archived {len(archive(args.folders, args.archive))} files into {args.archive}")
    run = start("benchmark_table", None if argv is None else ["benchmarks/benchmark_table.py", *argv])
    table = build_table(args.folders, args.reps)
    if args.curves:
        figures = draw_curves(args.folders, args.out / "figures")
        table["figures"] = [
            str(f.resolve().relative_to(ROOT)) if f.resolve().is_relative_to(ROOT) else str(f) for f in figures
        ]
    write(run, table, path=args.out / "benchmark_table.json")
    (args.out / "benchmark_table.md").write_text(markdown(table, run.command))
    print(markdown(table, run.command))
    return 0


if __name__ == "__main__":
    sys.exit(main())
