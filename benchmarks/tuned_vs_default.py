"""A hyperparameter search and its held-out check: the tuning study's trials, then tuned versus default.

    python benchmarks/tuned_vs_default.py tune runs/sweeps/tune_ppo [--write-study train/studies/heldout_ppo_tuned.yml]
    python benchmarks/tuned_vs_default.py compare DEFAULT_FOLDER TUNED_FOLDER [--algo sac]

``tune`` reads the experiment folder of a search study (``frictiongym sweep
train/studies/tune_ppo.yml``: ``sweep.json`` and each trial's ``run/config.yaml``) and writes
``benchmarks/results/<study name>.json``: every trial's sampled values, status (finished, or
stopped early by the scheduler), frames, held-out score in W and over the scenario's best known
programme (``benchmarks/results/best_known.json``), and the best trial of those trained to the
study's full budget (a trial the scheduler stopped early is never chosen; ASHA also marks a trial
"stopped" when it reaches the budget, so the frames decide, not the status). ``--write-study`` also writes the
held-out study of that trial (:func:`heldout_study`): the benchmark's nominal specialists of the
study's algorithm (the nominal pair, seeds 0-4, the benchmark's frames, e.g. 500k for PPO and
200k for SAC and TD3, evaluated as the benchmark evaluates) with
the best trial's resolved hyperparameters (``best_hyperparams.yml``'s entry, less its
``n_timesteps``) as the zoo entry of both scenarios. Seeds 0-4 are held out from the tuning
(seed 100), and the default side is then the benchmark table's PPO rows themselves (``frictiongym
compare --seed N``, the packaged ppo.yml; for SAC and TD3 the benchmark's nominal trials,
``train/studies/nominal_offpolicy.yml``): the two sides share their training seeds.

``compare`` reads the two sides (comparison folders of ``frictiongym compare`` or sweep
experiment folders, each holding the same scenarios and seeds) through :mod:`benchmark_table`'s
reader, and writes
``benchmarks/results/tuned_vs_default.json`` and prints a Markdown table: per side the IQM and
mean of score / best known and score / best constant over seeds x scenarios with 95 %
stratified bootstrap intervals (:mod:`frictiongym.eval.intervals`), the same per scenario, and
the probability that tuned improves on default with its interval. The verdict: tuned *beats*
default when the lower end of its IQM / best known interval lies above the upper end of the
default's, and the probability of improvement's interval lies above 0.5; otherwise the default
stays (the packaged ppo.yml is not changed by this script).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

import numpy as np
import yaml

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "benchmarks"))

from _results import RESULTS_DIR, start, write  # noqa: E402
from benchmark_table import Run, read_runs  # noqa: E402

from frictiongym.eval.intervals import interval_estimates, probability_of_improvement  # noqa: E402

REFERENCES = ("best_known", "best_constant")
#: The held-out study ``--write-study`` writes, less its algorithm, budget and hyperparameters:
#: the benchmark's nominal specialists (train/studies/benchmark.yml's nominal entry: the nominal
#: pair, seeds 0-4, its frames and held-out evaluations, and its evaluation).
HELDOUT_STUDY: dict[str, Any] = {
    "scenarios": ["frictiongym/FrictionDamperIdeal-v0", "frictiongym/FrictionDamper-v0"],
    "seeds": [0, 1, 2, 3, 4],
    "eval_episodes": 8,
    "evaluate": {
        "agents": ["best-constant", "switching", "clipped-optimal", "clipped-optimal-lugre"],
        "seeds": [0, 1, 2],
        "episodes": 2,
        "quick": False,
        "optimum": True,
        "shared_cache": True,
    },
}
#: PPO's default side is ``frictiongym compare``'s runs, whose held-out evaluations come every
#: 65536 frames; the other algorithms' default side is the benchmark's own nominal trials.
COMPARE_EVAL_FREQ = 65536


def heldout_study(algo: str) -> dict[str, Any]:
    """The held-out study of ``algo``: :data:`HELDOUT_STUDY` with the benchmark study's nominal
    frames for it and its held-out evaluation period (compare's for PPO)."""
    from frictiongym.train.sweep import frames_of, load_study

    benchmark = load_study("benchmark")
    nominal = next(e for e in benchmark.entries if e.name == "nominal")
    if algo not in nominal.algos:
        raise ValueError(f"algo must be one of the benchmark's nominal algorithms {list(nominal.algos)}, got {algo!r}")
    data = json.loads(json.dumps(HELDOUT_STUDY))
    data.update(
        name=f"heldout_{algo}_tuned",
        algos=[algo],
        timesteps=frames_of(nominal.timesteps, algo),
        eval_freq=COMPARE_EVAL_FREQ if algo == "ppo" else frames_of(benchmark.eval_freq, algo),
    )
    return data


# ---------------------------------------------------------------------------- tune
def best_known_w(path: Path = RESULTS_DIR / "best_known.json") -> dict[str, float]:
    """Best known programme (W) by scenario label, from benchmarks/results/best_known.json."""
    rows = json.loads(path.read_text())["result"]["rows"]
    return {str(r["scenario"]): float(r["best_known_w"]) for r in rows if r.get("best_known_w")}


def tuning_summary(experiment: Path, known: dict[str, float]) -> dict[str, Any]:
    """The trials of a search study's experiment folder and its best finished trial."""
    sweep = json.loads((experiment / "sweep.json").read_text())
    trials = []
    for t in sweep["trials"]:
        score = t.get("score_w")
        ref = known.get(str(t.get("scenario")))
        trials.append(
            {
                "trial_id": t["trial_id"],
                "status": t["status"],
                "timesteps": t["timesteps"],
                "wall_s": t["wall_s"],
                "overrides": json.loads(t.get("overrides") or "{}"),
                "score_w": score,
                "ratio_best_known": None if score is None or ref is None else score / ref,
                "run": t.get("run") or "",
            }
        )
    # trained to the full budget: ASHA stops a trial at its max_t too (status "stopped" then)
    budget = int(sweep["study"]["timesteps"] or 0)
    full = [t for t in trials if t["status"] != "error" and t["timesteps"] >= budget and t["score_w"] is not None]
    best = max(full, key=lambda t: t["score_w"]) if full else None
    scenario = sweep["trials"][0]["scenario"] if sweep["trials"] else None
    return {
        "study": sweep["study"]["name"],
        "algo": (sweep["study"].get("algos") or ["ppo"])[0],
        "search": sweep["study"]["search"],
        "timesteps": sweep["study"]["timesteps"],
        "seeds": sweep["study"]["seeds"],
        "scenario": scenario,
        "best_known_w": known.get(str(scenario)),
        "metric": "held-out score (W) of the trial's last evaluation, maximized",
        "n_trials": len(trials),
        "status_counts": {s: sum(t["status"] == s for t in trials) for s in sorted({t["status"] for t in trials})},
        "trained_to_budget": len(full),
        "sweep_wall_s": sweep.get("wall_s"),
        "trials": trials,
        "best": best,
        "best_hyperparams": None if best is None else best_entry(experiment / best["run"]),
    }


def best_entry(run: Path) -> dict[str, Any]:
    """The resolved zoo entry of a trial's run folder (``best_hyperparams.yml``'s), less ``n_timesteps``."""
    from frictiongym.train.config import TrainConfig
    from frictiongym.train.sweep import zoo_entry

    entry = zoo_entry(TrainConfig.from_yaml(run / "config.yaml"))
    entry.pop("n_timesteps", None)
    return entry


def heldout_study_text(entry: dict[str, Any], source: str, algo: str = "ppo") -> str:
    """:func:`heldout_study` of ``algo`` with ``entry`` as the zoo entry of each of its scenarios."""
    data = heldout_study(algo)
    data["hyperparams"] = {str(sc): dict(entry) for sc in data["scenarios"]}
    header = (
        f"# frictiongym study: the benchmark's {algo.upper()} nominal specialists (seeds 0-4, "
        f"{data['timesteps'] // 1000}k frames, evaluated as\n"
        f"# the benchmark evaluates) with the tuning study's best trial (tune_{algo}.yml) in place of the\n"
        f"# packaged settings; the tuned side of benchmarks/tuned_vs_default.py (written by {source}).\n"
        "# Its resolved hyperparameters, the same on both scenarios:\n"
        + "".join(f"#   {k}: {v}\n" for k, v in entry.items())
        + f"#\n#   nice -n 10 frictiongym sweep train/studies/{data['name']}.yml --workers 1\n"
    )
    return header + yaml.safe_dump(data, sort_keys=False, width=120)


# ---------------------------------------------------------------------------- compare
def _runs(folder: Path, algorithm: str = "ppo") -> list[Run]:
    """The runs of ``algorithm`` under ``folder`` (comparison folders or a sweep), by seed."""
    runs = sorted((r for r in read_runs([folder]) if r.algorithm == algorithm), key=lambda r: str(r.seed))
    if not runs:
        raise ValueError(f"{folder}: no finished {algorithm} run (summary.json or sweep.json, and the results)")
    return runs


def _matrix(runs: list[Run], tasks: list[str], reference: str) -> np.ndarray:
    return np.array([[r.score[t] / float(getattr(r, reference)[t]) for t in tasks] for r in runs])


def compare_sides(default: list[Run], tuned: list[Run], reps: int, seed: int = 0) -> dict[str, Any]:
    """Interval estimates of both sides over the scenarios every run of both has, and the verdict."""
    tasks = sorted(set.intersection(*(set(r.score) for r in default + tuned)))
    if not tasks:
        raise ValueError("the two sides share no scenario that every run scored")
    # a scenario some run lacks (a study not finished) is left out, and said so with the runs
    left_out = {
        t: {side: [r.seed for r in runs if t not in r.score] for side, runs in (("default", default), ("tuned", tuned))}
        for t in sorted(set.union(*(set(r.score) for r in default + tuned)) - set(tasks))
    }
    out: dict[str, Any] = {
        "scenarios": tasks,
        "scenarios_left_out": left_out,
        # every run's score / best known on every scenario it has, those left out included
        "per_run_best_known": {
            side: [
                {"seed": r.seed, **{t: r.score[t] / r.best_known[t] for t in sorted(r.score) if r.best_known.get(t)}}
                for r in runs
            ]
            for side, runs in (("default", default), ("tuned", tuned))
        },
        "seeds": {"default": [r.seed for r in default], "tuned": [r.seed for r in tuned]},
        "frames_per_run": {"default": [r.frames for r in default], "tuned": [r.frames for r in tuned]},
        "training_wall_s": {"default": sum(r.wall_s for r in default), "tuned": sum(r.wall_s for r in tuned)},
    }
    for ref in REFERENCES:
        sides = {"default": _matrix(default, tasks, ref), "tuned": _matrix(tuned, tasks, ref)}
        block: dict[str, Any] = {}
        for name, m in sides.items():
            est = interval_estimates(m, reps=reps, seed=seed)
            block[name] = {
                "iqm": est["iqm"].as_dict(),
                "mean": est["mean"].as_dict(),
                "per_scenario_iqm": {
                    t: interval_estimates(m[:, [j]], reps=reps, seed=seed)["iqm"].as_dict() for j, t in enumerate(tasks)
                },
                "scores": m.tolist(),
            }
        block["probability_tuned_improves"] = probability_of_improvement(
            sides["tuned"], sides["default"], reps=reps, seed=seed
        ).as_dict()
        out[ref] = block
    bk = out["best_known"]
    beats = bk["tuned"]["iqm"]["low"] > bk["default"]["iqm"]["high"] and bk["probability_tuned_improves"]["low"] > 0.5
    worse = bk["tuned"]["iqm"]["high"] < bk["default"]["iqm"]["low"] and bk["probability_tuned_improves"]["high"] < 0.5
    out["verdict"] = "tuned beats default" if beats else ("default beats tuned" if worse else "no clear difference")
    return out


def _hyperparams(folder: Path, algo: str = "ppo") -> Any:
    """A side's hyperparameters: a sweep's zoo entries, or the source of a comparison's."""
    sweeps = sorted(folder.rglob("sweep.json"))
    if sweeps:
        zoo = json.loads(sweeps[0].read_text())["study"].get("zoo") or {}
        return zoo.get(algo) or f"packaged train/hyperparams/{algo}.yml"
    configs = sorted(folder.rglob("train/*/config.yaml"))
    return sorted({str(yaml.safe_load(c.read_text()).get("hyperparams_source")) for c in configs})


def _ci(d: dict[str, Any]) -> str:
    return f"{d['estimate']:.4f} [{d['low']:.4f}, {d['high']:.4f}]"


def _left_out_lines(left_out: dict[str, dict[str, list[Any]]]) -> list[str]:
    """A sentence per scenario left out of the comparison, with the seeds that lack it."""
    return (
        [
            "",
            *(
                f"Left out: {t}, not scored by "
                + "; ".join(f"the {side} seeds {', '.join(map(str, seeds))}" for side, seeds in sides.items() if seeds)
                + "."
                for t, sides in left_out.items()
            ),
        ]
        if left_out
        else []
    )


def markdown(result: dict[str, Any], command: str) -> str:
    """The comparison as Markdown (README-ready)."""
    bk, bc = result["best_known"], result["best_constant"]
    lines = [
        f"| {str(result.get('algo', 'ppo')).upper()} settings | seeds | IQM / best known | mean / best known | IQM / best constant | "
        + " | ".join(f"IQM / BK, {t}" for t in result["scenarios"])
        + " |",
        "|---|---|---|---|---|" + "---|" * len(result["scenarios"]),
    ]
    for side in ("default", "tuned"):
        per = " | ".join(_ci(bk[side]["per_scenario_iqm"][t]) for t in result["scenarios"])
        lines.append(
            f"| {side} | {', '.join(map(str, result['seeds'][side]))} | {_ci(bk[side]['iqm'])} | "
            f"{_ci(bk[side]['mean'])} | {_ci(bc[side]['iqm'])} | {per} |"
        )
    lines += [
        "",
        f"P(tuned > default), score / best known: {_ci(bk['probability_tuned_improves'])}. "
        f"Verdict: {result['verdict']}.",
        *_left_out_lines(result.get("scenarios_left_out", {})),
        "",
        f"IQM and mean over seeds x scenarios, 95 % stratified bootstrap intervals ({result['reps']} replications); "
        "best known: not certified optimal.",
        "",
        "Made by:",
        "",
        "```",
        command,
        "```",
    ]
    return "\n".join(lines)


# ---------------------------------------------------------------------------- main
def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = p.add_subparsers(dest="command", required=True)
    t = sub.add_parser("tune", help="the trials of a search study's experiment folder")
    t.add_argument("experiment", type=Path)
    t.add_argument("--write-study", type=Path, help="also write the held-out study of its best trial here")
    c = sub.add_parser("compare", help="tuned versus default on held-out seeds")
    c.add_argument("default", type=Path, help="folder of the default settings' runs (compare folders or a sweep)")
    c.add_argument("tuned", type=Path, help="folder of the tuned settings' runs (compare folders or a sweep)")
    c.add_argument("--reps", type=int, default=2000, help="bootstrap replications (default 2000)")
    c.add_argument(
        "--algo",
        default="ppo",
        help="the algorithm compared (default ppo; writes tuned_vs_default.json, else tuned_vs_default_<algo>.json)",
    )
    for q in (t, c):
        q.add_argument(
            "--out", type=Path, default=RESULTS_DIR, help="folder of the result file (default benchmarks/results)"
        )
    args = p.parse_args(argv)
    argv_full = None if argv is None else ["benchmarks/tuned_vs_default.py", *argv]
    if args.command == "tune":
        summary = tuning_summary(args.experiment, best_known_w())
        run = start(summary["study"], argv_full)
        write(run, summary, path=args.out / f"{summary['study']}.json")
        if args.write_study is not None and summary["best_hyperparams"] is not None:
            text = heldout_study_text(summary["best_hyperparams"], run.command, summary["algo"])
            args.write_study.write_text(text)
        best = summary["best"]
        print(json.dumps({k: summary[k] for k in ("study", "n_trials", "status_counts")}))
        print("best:", json.dumps(best))
        return 0
    name = "tuned_vs_default" if args.algo == "ppo" else f"tuned_vs_default_{args.algo}"
    run = start(name, argv_full)
    try:
        result = compare_sides(_runs(args.default, args.algo), _runs(args.tuned, args.algo), args.reps)
    except ValueError as exc:
        raise SystemExit(f"tuned_vs_default: {exc}") from None
    result.update(algo=args.algo, reps=args.reps, default=str(args.default), tuned=str(args.tuned))
    for side in ("default", "tuned"):
        result[f"{side}_hyperparams"] = _hyperparams(getattr(args, side), args.algo)
    write(run, result, path=args.out / f"{name}.json")
    text = markdown(result, run.command)
    (args.out / f"{name}.md").write_text(text + "\n")
    print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
