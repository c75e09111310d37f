"""Regenerate the README's tables of measured figures from ``benchmarks/results/*.json``.

Each generated block in README.md sits between ``<!-- table: NAME -->`` and ``<!-- /table -->``;
NAME is a key of :data:`TABLES`, whose function renders the block (a Markdown table and a line
naming the command that produced the result file) from ``benchmarks/results/<file>.json``.
Text outside the markers is not touched. Usage::

    python benchmarks/readme_tables.py            # rewrite the blocks in README.md
    python benchmarks/readme_tables.py --check    # exit 1 and print a diff where README and results disagree

``tests/test_readme_tables.py`` runs the check.
"""

from __future__ import annotations

import argparse
import difflib
import json
import re
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parent.parent
README = ROOT / "README.md"
RESULTS = ROOT / "benchmarks" / "results"
BLOCK = re.compile(r"(<!-- table: (?P<name>[a-z0-9_]+) -->\n)(?P<body>.*?)(<!-- /table -->)", re.S)


def load(name: str) -> dict[str, Any]:
    """The record of ``benchmarks/results/<name>.json``."""
    return json.loads((RESULTS / f"{name}.json").read_text())


def table(header: list[str], rows: list[list[str]]) -> str:
    """A Markdown table."""
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(r) + " |" for r in rows]
    return "\n".join(lines)


def source(name: str, rec: dict[str, Any], extra: str = "") -> str:
    """The line under a table: command, result file, date, load."""
    parts = [f"`{rec['command']}`", f"`benchmarks/results/{name}.json`"]
    if rec.get("date"):
        parts.append(str(rec["date"])[:10])
    if rec.get("load_average_before") and rec["load_average_before"][0] is not None:
        after = rec.get("load_average_after") or [None]
        load = f"load average {rec['load_average_before'][0]:.1f}"
        if after[0] is not None:
            load += f" -> {after[0]:.1f}"
        parts.append(load)
    missing = [
        k
        for k, ok in (
            ("machine", (rec.get("machine") or {}).get("cpu_model")),
            ("load", rec.get("load_average_before")),
        )
        if not ok
    ]
    if missing:
        parts.append(f"{' and '.join(missing)} not recorded by that run")
    return "Produced by " + ", ".join(parts) + "." + (f" {extra}" if extra else "")


# --- the tables -----------------------------------------------------------------------------

COMPARE_AGENTS = {
    "analytic": "analytic optimum (Eq. 14, 24)",
    "best-constant": "best constant (simulated sweep)",
    "switching": "switching on sign(x v)",
    "modulated": "modulated homogeneous friction",
    "lyapunov": "Lyapunov (F_N = g abs(v))",
    "clipped-optimal": "clipped-optimal (force / mu_c)",
    "clipped-optimal-lugre": "clipped-optimal-lugre (force / LuGre sliding law)",
    "open-loop": "open-loop Fourier schedule (optimized)",
    "best-known": "best-known (the programmes, played in the env)",
    "ppo": "PPO",
}


def _agent_rows(rec: dict[str, Any]) -> dict[tuple[str, str], dict[str, Any]]:
    """(scenario, agent) -> the agent's row of an evaluation report."""
    return {(s["scenario"], a["agent"]): a for s in rec["result"]["scenarios"] for a in s["agents"]}


def compare() -> str:
    rec = load("compare")
    rows_by = _agent_rows(rec)
    refs = {s["scenario"]: s for s in rec["result"]["scenarios"]}
    rows = []
    for agent, label in COMPARE_AGENTS.items():
        cells = [label]
        for scenario, digits in (("ideal-80Hz", 2), ("paper-80Hz", 3)):
            r = rows_by[scenario, agent]
            cells += [
                f"{r['score_w']:.{digits}f} +- {r['score_ci95_w']:.{digits}f}",
                f"{r['ratio_best_constant']:.3f}",
                f"{r['ratio_best_known']:.3f}",
                f"{r['ratio_bound']:.3f}",
            ]
        if agent == "ppo":
            cells = [f"**{c}**" for c in cells]
        rows.append(cells)
    header = ["agent", "ideal 80 Hz score (W)", "/ best constant", "/ best known", "/ bound"]
    header += ["paper 80 Hz score (W)", "/ best constant", "/ best known", "/ bound"]
    ideal, paper = refs["ideal-80Hz"], refs["paper-80Hz"]
    extra = (
        f"Best known: {ideal['best_known_w']:.3f} W ideal, {paper['best_known_w']:.4f} W paper; bound F^2/(8c):"
        f" {ideal['bound_w']:.2f} W ideal, {paper['bound_w']:.2f} W paper; evaluation wall time"
        f" {rec['result']['eval_wall_s']:.0f} s."
    )
    return table(header, rows) + "\n\n" + source("compare", rec, extra)


def compare_harmonic() -> str:
    """The sentence on harmonic balance against the simulated best constant (ideal 80 Hz)."""
    rec = load("compare")
    rows_by = _agent_rows(rec)
    s = next(s for s in rec["result"]["scenarios"] if s["scenario"] == "ideal-80Hz")
    an, bc = rows_by["ideal-80Hz", "analytic"], rows_by["ideal-80Hz", "best-constant"]
    return (
        f"Harmonic balance (Eq. 13-16) on the ideal preset predicts {s['analytic_w']:.2f} W at"
        f" a/F = {an['a_over_f']:.3f}; the simulator (LuGre, c = 7.1 N s/m, stick-slip) puts the best constant"
        f" at a/F = {bc['a_over_f']:.3f} with {s['best_constant_w']:.2f} W (the analytic optimum scores"
        f" {an['score_w']:.2f} W in simulation; `benchmarks/results/compare.json`)."
    )


def optimum_control_rate() -> str:
    rec = load("optimum_control_rate")
    rows_in = rec["result"]["rows"]
    rates = sorted({r["control_rate_hz"] for r in rows_in})
    by = {(r["scenario"], r["control_rate_hz"]): r for r in rows_in}
    rows = []
    for rate in rates:
        label = f"{rate / 1000:g} kHz" + (" (every substep)" if by["ideal-80Hz", rate]["n_sub"] == 1 else "")
        i, p = by["ideal-80Hz", rate], by["paper-80Hz", rate]
        rows.append(
            [label, f"{i['power_w']:.2f}", f"{i['ratio_2khz']:.3f}", f"{p['power_w']:.3f}", f"{p['ratio_2khz']:.3f}"]
        )
    header = ["control rate", "ideal 80 Hz optimum (W)", "x 2 kHz", "paper 80 Hz optimum (W)", "x 2 kHz"]
    return table(header, rows) + "\n\n" + source("optimum_control_rate", rec)


def _suite_label(scenario: str) -> str:
    preset, freq = scenario.split("-")
    return f"{preset} {freq[:-2]} Hz" + (" (resonance)" if scenario == "ideal-44Hz" else "")


def _is_03(rec: dict[str, Any]) -> bool:
    """Whether a record holds 0.3's score and best known (the scripts write ``best_known_w`` since)."""
    return "best_known_w" in json.dumps(rec["result"])


def suite_frequency() -> str:
    """Per scenario of the frequency suite: each agent's score / best known ("-" where not evaluated)."""
    rec = load("suite_frequency")
    if not _is_03(rec):
        return _suite_frequency_02(rec)
    by = _agent_rows(rec)
    ppo = next(a for (_, a) in by if a.startswith("ppo"))
    rows = []
    for sc in rec["result"]["scenarios"]:
        s, ref, known = sc["scenario"], sc["best_constant_w"], sc.get("best_known_w")
        digits = 2 if s.startswith("ideal") else 3
        cells = [_suite_label(s), f"{ref:.{digits}f}", "-" if known is None else f"{known:.{digits}f}"]
        cells.append("-" if known is None else f"{ref / known:.3f}")
        for agent in ("switching", "clipped-optimal", ppo):
            r = by.get((s, agent))
            ok = r is not None and r.get("ratio_best_known") is not None
            cells.append(f"{r['ratio_best_known']:.3f}" if ok else "-")  # type: ignore[index]
        rows.append(cells)
    header = ["scenario", "best constant (W)", "best known (W)"]
    header += [f"{a} / best known" for a in ("best constant", "switching", "clipped-optimal", "Random-id PPO")]
    extra = f"PPO: `{ppo}`." + _suite_frequency_runs(rec)
    return table(header, rows) + "\n\n" + source("suite_frequency", rec, extra)


def _suite_frequency_runs(rec: dict[str, Any]) -> str:
    """The training and evaluation commands and the wall times of the suite_frequency record."""
    r = rec["result"]
    parts = []
    if r.get("train_command"):
        parts.append(f"Trained with `{r['train_command']}`")
        status = (r.get("policy") or {}).get("status") or {}
        wall, frames = status.get("wall_s"), status.get("timesteps")
        if wall is not None and frames is not None:
            parts[-1] += f" ({frames / 1e6:.2f}M frames in {wall:.0f} s)"
    if r.get("eval_command"):
        wall = r.get("eval_wall_s")
        parts.append(f"evaluated with `{r['eval_command']}`" + ("" if wall is None else f" ({wall:.0f} s)"))
    return (" " + "; ".join(parts) + ".") if parts else ""


def suite_frequency_aggregate() -> str:
    rec = load("suite_frequency")
    if not _is_03(rec):
        return _suite_frequency_aggregate_02(rec)
    agg = rec["result"]["suite"]["aggregates"]
    by = {(a["agent"], "best_known" if a["reference"] == "optimum" else a["reference"]): a for a in agg}
    agents = [a for a in dict.fromkeys(a["agent"] for a in agg) if a != "best-constant"]
    refs = [r for r in ("best_known", "best_constant", "best_classical") if any(k[1] == r for k in by)]
    names = {"best_known": "best known", "best_constant": "best constant", "best_classical": "best classical law"}
    rows = []
    for agent in agents:
        cells = ["Random-id PPO" if agent.startswith("ppo") else agent]
        for ref in refs:
            a = by[agent, ref]
            cells.append(f"{a['iqm']:.3f} [{a['iqm_low']:.3f}, {a['iqm_high']:.3f}]")
            cells.append(f"{a['worst']:.3f} ({_suite_label(a['worst_scenario']).replace(' (resonance)', '')})")
        rows.append(cells)
    header = ["agent"]
    for ref in refs:
        header += [f"IQM / {names[ref]}", f"worst / {names[ref]}"]
    return table(header, rows) + "\n\n" + source("suite_frequency", rec, "`suite.json` of the run.")


def kernel_vs_legacy() -> str:
    """The 0.2 kernel against the 0.1.0 kernel: a historical record (the 0.1.0 copy is deleted)."""
    rec = load("kernel_vs_legacy")
    cmp = rec["result"]["kernel_vs_legacy"]
    rows = []
    for r in cmp["lugre"]:
        rows.append(
            [
                "LuGre",
                str(r["systems"]),
                f"{r['legacy_ns_per_substep']:.0f}",
                f"{r['new_ns_per_substep']:.0f}",
                f"{r['ratio_new_over_legacy']:.2f}x",
            ]
        )
    c = cmp["coulomb"]
    rows.append(
        [
            "Coulomb",
            " / ".join(str(r["systems"]) for r in c),
            " / ".join(f"{r['legacy_ns_per_substep']:.0f}" for r in c),
            " / ".join(f"{r['new_ns_per_substep']:.0f}" for r in c),
            " / ".join(f"{r['ratio_new_over_legacy']:.2f}" for r in c) + "x",
        ]
    )
    header = ["model", "systems", "0.1.0 ns/substep", "0.2 ns/substep", "speed-up"]
    extra = (
        f"Target: >= {cmp['target_ratio_lugre_1024']:.0f}x at 1024 LuGre systems, met: {cmp['meets_target_ratio']}."
        f" Measured at commit {rec['git_commit'][:7]}; a historical record: the 0.1.0 kernel copy"
        " (`benchmarks/legacy_kernel.py`) and `--kernel-only` are gone after 0.2, so check out that commit to rerun it."
    )
    return table(header, rows) + "\n\n" + source("kernel_vs_legacy", rec, extra)


def parallel_threshold() -> str:
    rec = load("parallel_threshold")
    res = rec["result"]
    rows = [
        [
            str(r["rows"]),
            f"{r['parallel_env_steps_per_s']:.3g}",
            f"{r['one_thread_env_steps_per_s']:.3g}",
            f"{r['ratio_one_thread_over_parallel']:.2f}x",
        ]
        for r in res["sizes"]
    ]
    header = ["copies", f"parallel kernel, {res['threads']} threads (env-steps/s)", "one thread (env-steps/s)"]
    header.append("one thread / parallel")
    extra = f"`PARALLEL_MIN_ROWS` = {res['parallel_min_rows']}."
    return table(header, rows) + "\n\n" + source("parallel_threshold", rec, extra)


def convergence() -> str:
    rec = load("convergence")
    res = rec["result"]
    dts = [e["dt_s"] for e in res["lugre"][0]["errors"]]
    rows = []
    for r in res["lugre"]:
        cells = [r["scenario"], f"{r['frequency_hz']:.0f}", f"{r['normal_force_n']:.0f}"]
        cells += [f"{e['energy_per_cycle']:.1e} / {e['x_rms']:.1e}" for e in r["errors"]]
        rows.append(cells)
    header = ["scenario", "f (Hz)", "F_N (N)"]
    header += [f"dt = {dt * 1e6:.0f} us" + (" (default)" if dt == res["default_dt_s"] else "") for dt in dts]
    coulomb = ", ".join(f"{c['worst_error']:.1e} ({c['frequency_hz']:.0f} Hz)" for c in res["coulomb"])
    extra = (
        f"Worst at the default dt: {res['worst_at_default_dt']:.1e} (tolerance {res['tolerance']:g})."
        f" Coulomb against the event-driven exact solution, worst over F_N = 20-140 N: {coulomb}."
    )
    return table(header, rows) + "\n\n" + source("convergence", rec, extra)


def bench_sweep() -> str:
    rec = load("bench_sweep")
    so = rec["sections"]["scale_out"]
    ro = rec["sections"].get("ray_only")
    f = so["result"]["figures"]
    n, m = f["small_trials"], f["trials"]

    def walls(name: str, init: str | None = None) -> str:
        text = f"{f[name + '_small_s']:.1f} s / {f[name + '_s']:.1f} s"
        return text + (f" (+ {f[init]:.1f} s)" if init else "")

    rows = [
        [f"plain loop (a fresh process), {n} / {m} trials", walls("plain_loop")],
        [f"Ray, 1 worker, {n} / {m} trials (+ `ray.init`)", walls("ray_1_worker", "ray_init_1_worker_s")],
        [f"Ray, 2 workers, {n} / {m} trials (+ `ray.init`)", walls("ray_2_workers", "ray_init_2_workers_s")],
        [
            "per trial: plain / Ray 1 worker / Ray 2 workers",
            " / ".join(f"{f[k + '_per_trial_s']:.2f} s" for k in ("plain_loop", "ray_1_worker", "ray_2_workers")),
        ],
        [
            "fixed part: plain / Ray 1 worker / Ray 2 workers",
            " / ".join(f"{f[k + '_fixed_s']:.1f} s" for k in ("plain_loop", "ray_1_worker", "ray_2_workers")),
        ],
        ["speed-up 1 -> 2 workers per trial (target 1.8x on idle cores)", f"{f['speedup_1_to_2']:.2f}x"],
        [
            "Ray's overhead per trial (target 10 %)",
            f"{f['ray_overhead_per_trial_s']:+.2f} s ({100 * f['ray_overhead_fraction']:+.1f} %)",
        ],
        [
            f"whole sweep of {m} trials: speed-up / Ray's overhead",
            f"{f['speedup_1_to_2_whole_sweep']:.2f}x / {100 * f['ray_overhead_fraction_whole_sweep']:+.0f} %",
        ],
    ]
    loads = [f"{so['load_average_before'][0]:.1f} -> {so['load_average_after'][0]:.1f}"]
    if ro is not None:
        g = ro["result"]["figures"]
        rows.append(
            [
                f"{g['trials']} trials on 2 workers (+ `ray.init`)",
                f"{g['ray_2_workers_s']:.0f} s (+ {g['ray_init_2_workers_s']:.0f} s)",
            ]
        )
        loads.append(f"{ro['load_average_before'][0]:.1f} -> {ro['load_average_after'][0]:.1f}")
    cmds = " and ".join(f"`{s['command']}`" for s in rec["sections"].values())
    line = (
        f"Produced by {cmds} (`benchmarks/results/bench_sweep.json`, {so['date'][:10]}; 1-minute load average"
        f" {', '.join(loads)} on {so['machine']['cpu_count']} cores)."
    )
    return table(["figure", "measured"], rows) + "\n\n" + line


def paper_calibration() -> str:
    rec = load("paper_calibration")
    c = rec["result"]["calibration"]
    v, r = c["values"], c["max_residual_percent"]
    rows = [
        ["largest residual over the 9 voltages, P_dis / x_rms", f"{r['p_dis']:.1f} % / {r['x_rms']:.1f} %"],
        [
            "best constant voltage, simulated / measured",
            f"{c['simulated_optimum_voltage_v']:+.0f} V / {c['measured_optimum_voltage_v']:+.0f} V",
        ],
        ["effective moving mass", f"{v['mass']:.3f} kg"],
        ["viscous damping", f"{v['damping']:.1f} N s/m"],
        ["excitation amplitude", f"{v['amplitude']:.1f} N"],
        ["friction coefficient mu_c", f"{v['mu_c']:.3f}"],
        ["measured normal force not acting on the pads", f"{v['pad_force_loss']:.1f} N"],
        ["fit", f"{c['n_evaluations']} sweeps, {c['wall_time_s']:.0f} s"],
    ]
    return table(["figure", "fitted"], rows) + "\n\n" + source("paper_calibration", rec, f"(`{rec['result']['cli']}`.)")


def bench_env() -> str:
    rec = load("bench_env")
    r = rec["result"]
    rows = [
        [
            f'`gym.make("{r["env_id"]}")` steps/s vs `CartPole-v1`',
            f"{r['single_env_steps_per_s'] / 1e3:.1f}k vs {r['cartpole_steps_per_s'] / 1e3:.1f}k:"
            f" {r['ratio_vs_cartpole']:.2f}"
            + (
                f" (median of {len(r['ratio_vs_cartpole_runs'])} pairs,"
                f" {r['ratio_vs_cartpole_min']:.2f}-{r['ratio_vs_cartpole_max']:.2f})"
                if "ratio_vs_cartpole_runs" in r
                else ""
            ),
            ">= 1.0",
        ],
        [
            f"vector env, {r['num_envs']} copies, vs `SyncVectorEnv` of the single env",
            f"{r['vector_env_steps_per_s'] / 1e3:.0f}k vs {r['sync_vector_env_steps_per_s'] / 1e3:.1f}k env-steps/s:"
            f" {r['ratio_vs_sync']:.1f}x",
            ">= 10",
        ],
        ["vector env overhead over the bare batched kernel", f"{100 * r['vector_overhead']:.1f} %", "<= 20 %"],
    ]
    return table(["figure", "measured", "goal"], rows) + "\n\n" + source("bench_env", rec)


def bench_reliability() -> str:
    rec = load("bench_reliability")
    r = rec["result"]
    rows = []
    if "adversarial" in r:
        a = r["adversarial"]
        rows += [
            [
                f"adversarial grid: {len(a['per_policy'])} policies, worst ledger residual / W_exc",
                f"{a['max_residual_fraction']:.1e}",
            ],
            ["least per-step contact power (W; < 0 would be energy returned)", f"{a['min_contact_power']:.1e}"],
            ["largest steady-state reward / (F^2/8c)", f"{a['max_bound_ratio']:.2f}"],
            [
                f"integrator fallbacks over {a['substeps']:,} substeps: Newton at its cap / Coulomb without friction",
                f"{a['newton_failure_rate']:.1e} / {a['coulomb_no_friction_rate']:.1e}",
            ],
        ]
    if "single" in r:
        s = r["single"]
        rows.append(
            [
                f"one env for {s['steps']:,} steps: ledger drift",
                f"{s['max_ledger_drift']:.1e} ({s['steps_per_s'] / 1e3:.1f}k steps/s)",
            ]
        )
    if "vector" in r:
        v = r["vector"]
        rows.append(
            [
                f"vector env, {v['num_envs']} x {v['steps_per_env']:,} env-steps: ledger drift",
                f"{v['max_ledger_drift']:.1e} ({v['env_steps_per_s'] / 1e3:.0f}k env-steps/s)",
            ]
        )
    rows.append(["all finite, all checks passed", str(r["passed"])])
    return table(["figure", "measured"], rows) + "\n\n" + source("bench_reliability", rec)


def broadband() -> str:
    rec = load("broadband")
    r = rec["result"]
    labels = [v["label"] for v in r["variants"]]
    header = ["scenario", "best constant", "best classical law", *labels, "clairvoyant (best found)", "ceiling"]
    rows = []
    for name, row in r["scenarios"].items():
        bc = row["best_constant_w"]
        cells = [name, f"{bc:.2f} W", f"{row['best_classical']} {row['best_classical_w']:.2f} W"]
        for label in labels:
            pol = row["policies"][label]
            score = pol["score_w"] if "score_w" in pol else pol["p_dis_w"]  # p_dis_w: records before 0.3
            cells.append(f"{score['mean']:.2f} W ({pol['ratio_best_constant']:.2f}x)")
        cells += [f"{row['clairvoyant_w']:.2f} W ({row['clairvoyant_w'] / bc:.2f}x)", f"{row['ceiling_w']:.1f} W"]
        rows.append(cells)
    cost = "; ".join(
        f"{v['label']} {v['frames'] / 1e6:.2f}M frames in {v['training_wall_s'] / 60:.1f} min ({v['policies']} trainings)"
        for v in r["variants"]
    )
    cmds = "; ".join(
        f"`{v['command']} --out {Path(v['folder']).parent} --name {Path(v['folder']).name}`" for v in r["variants"]
    )
    line = f"Training cost on {rec['machine']['cpu_count']} cores: {cost}. The runs: {cmds}. {source('broadband', rec)}"
    return table(header, rows) + "\n\n" + line


def generalist() -> str:
    rec = load("generalist")
    if not _is_03(rec):
        return _generalist_02(rec)
    r = rec["result"]
    labels = [x["label"] for x in r["policies"]]
    baselines = [
        a for a in ("switching", "clipped-optimal") if any(a in sc["agents"] for sc in r["scenarios"].values())
    ]
    header = ["scenario", "best constant", "best known", *(f"{a} / best known" for a in baselines)]
    header += ["generalist score", "generalist / best constant", "generalist / best known"]
    rows = []
    for name, sc in r["scenarios"].items():
        pol = next((sc["agents"][x] for x in labels if x in sc["agents"]), None)
        cells = [name, f"{sc['best_constant_w']:.3f} W", f"{_best_known_w(sc):.3f} W"]
        cells += [f"{_ratio_best_known(sc['agents'][a]):.3f}" for a in baselines]
        if pol is None:
            cells += ["-", "-", "-"]
        else:
            score = pol.get("score_w", pol.get("p_dis_w"))
            cells += [f"{score:.3f} W", f"{pol['ratio_best_constant']:.3f}", f"{_ratio_best_known(pol):.3f}"]
        rows.append(cells)
    return table(header, rows) + "\n\n" + _generalist_tail(rec, labels, baselines, "optimum", "best_known")


def _generalist_tail(rec: dict[str, Any], labels: list[str], baselines: list[str], *rename: str) -> str:
    """The generalist block below its per-scenario table: the suite aggregate of the generalists
    and ``baselines``, and the line of training cost and command. ``rename`` (old, new) renames
    a reference (0.3 calls the optimum the best known; a 0.2 record keeps its own names)."""
    r = rec["result"]
    agg_rows = [
        [
            a["agent"],
            (a["reference"].replace(*rename) if rename else a["reference"]).replace("_", " "),
            f"{a['iqm']:.3f} [{a['iqm_low']:.3f}, {a['iqm_high']:.3f}]",
            f"{a['worst']:.3f} ({a['worst_scenario']})",
            str(a["n_scenarios"]),
        ]
        for a in r["aggregates"]
        if a["agent"] in labels or a["agent"] in baselines
    ]
    cost = "; ".join(
        f"{x['label']} (trained on {x['training_scenario']['env_id'].split('/')[-1]}) {x['frames'] / 1e6:.2f}M frames in"
        f" {x['training_wall_s']:.0f} s"
        for x in r["policies"]
    )
    line = (
        f"Generalists: {cost}. The run: `{r['command']} --out {Path(r['folder']).parent}"
        f" --name {Path(r['folder']).name}`. {source('generalist', rec)}"
    )
    aggregate = table(["agent", "ratio to", "IQM [95 % CI]", "worst (scenario)", "scenarios"], agg_rows)
    return aggregate + "\n\n" + line


def _best_known_w(row: dict[str, Any]) -> float:
    """A row's best known power (W); ``optimum_w`` is its name in results written before 0.3."""
    return row["best_known_w"] if "best_known_w" in row else row["optimum_w"]


def _ratio_best_known(row: dict[str, Any]) -> float:
    """A row's ratio to the best known programme; ``ratio_optimum`` is its name before 0.3."""
    return row["ratio_best_known"] if "ratio_best_known" in row else row["ratio_optimum"]


def _spread_text(sp: dict[str, Any], fmt: str = ".3f", unit: str = "") -> str:
    """``mean +- std (min-max)`` of a :func:`bench_training.spread` record."""
    if sp.get("mean") is None:
        return "never reached"
    text = f"{sp['mean']:{fmt}}{unit}"
    if sp.get("std") is not None:
        text += f" +- {sp['std']:{fmt}}{unit} ({sp['min']:{fmt}}-{sp['max']:{fmt}}, {sp['n']} seeds)"
    return text


def bench_training() -> str:
    rec = load("bench_training")
    r = rec["result"]
    targets = r["targets"]

    def row(label: str, sp: dict[str, Any], goal: str, key: str | None, fmt: str = ".3f", unit: str = "") -> list[str]:
        met = targets.get(key, {}).get("met") if key else None
        return [label, _spread_text(sp, fmt, unit), goal, "-" if met is None else ("met" if met else "**not met**")]

    rows = []
    if "ideal" in r:
        s = r["ideal"]["summary"]
        classical = ", ".join(sorted({run["best_classical"] for run in r["ideal"]["runs"]}))
        known = next(
            row["best_known_w"] for row in load("best_known")["result"]["rows"] if row["scenario"] == "ideal-80Hz"
        )
        laws = [run["best_classical_p_dis_w"] for run in r["ideal"]["runs"]]
        withdrawn = (
            f">= 1.05 (withdrawn: the best known programme itself is {known / (sum(laws) / len(laws)):.3f}x this law)"
        )
        rows += [
            row("ideal 80 Hz: PPO / best constant", s["ratio_best_constant"], ">= 2.0", "ideal_ratio_best_constant"),
            row(f"ideal 80 Hz: PPO / best classical law ({classical})", s["ratio_best_classical"], withdrawn, None),
            row(
                "ideal 80 Hz: PPO / optimized open-loop schedule",
                s["ratio_open_loop"],
                ">= 0.9",
                "ideal_ratio_open_loop",
            ),
            row(
                "ideal 80 Hz: training time to 2.0x the best constant",
                s["time_to_2x_s"],
                "<= 120 s",
                "ideal_time_to_2x_s",
                ".1f",
                " s",
            ),
        ]
    if "paper" in r:
        s = r["paper"]["summary"]
        rows.append(
            row("paper 80 Hz: PPO / best constant", s["ratio_best_constant"], ">= 1.1", "paper_ratio_best_constant")
        )
    if "random" in r:
        label = "Random id, one policy, mean / best constant over 30-120 Hz"
        sp = r["random"]["summary"]["mean_ratio_best_constant"]
        rows.append(row(label, sp, ">= 1.3", "random_mean_ratio_best_constant"))
    if "fps" in r:
        fps = "; ".join(
            f"{v['n_envs']} copies {v['ppo_ratio']['mean']:.2f}x"
            f" ({v['ppo_native_frames_per_s']['mean'] / 1e3:.1f}k vs {v['ppo_dummy_frames_per_s']['mean'] / 1e3:.1f}k),"
            f" env stepping alone {v['env_ratio']['mean']:.1f}x"
            for k, v in r["fps"].items()
            if k.startswith("n_envs_")
        )
        met = targets.get("fps_ratio_native_over_dummy", {}).get("met")
        verdict = "-" if met is None else ("met" if met else "**not met**")
        rows.append(
            ["PPO frames/s, native batched VecEnv / DummyVecEnv", fps, ">= 2 (at the packaged copies)", verdict]
        )
    header = ["target", "measured (mean +- std over seeds)", "goal", "verdict"]
    extra = f"{len(r['seeds'])} seeds, {r['wall_s'] / 60:.0f} min in all."
    return table(header, rows) + "\n\n" + source("bench_training", rec, extra)


def _script(name: str) -> Any:
    """The module of ``benchmarks/<name>.py`` (a script, not a package module)."""
    import importlib.util

    spec = importlib.util.spec_from_file_location(f"frictiongym_benchmarks_{name}", ROOT / "benchmarks" / f"{name}.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module
    spec.loader.exec_module(module)
    return module


def _search_summary(name: str) -> str:
    """One sentence on a tuning study's search from its record (``tuned_vs_default.py tune``)."""
    study = load(name)
    t = study["result"]
    best = t["best"]
    errors = int(t["status_counts"].get("error", 0))
    early = t["n_trials"] - errors - t["trained_to_budget"]
    algo = str(t.get("algo", "ppo")).upper()
    best_text = (
        "no trial trained to the budget"
        if best is None
        else (f"best trial {best['score_w']:.2f} W = {best['ratio_best_known']:.4f} x best known")
    )
    return (
        f"The search (`{study['command']}`, `benchmarks/results/{name}.json`): {t['n_trials']} trials,"
        f" {t['trained_to_budget']} trained to the budget, {early} stopped early by ASHA, {errors} failed,"
        f" {algo} on {t['scenario']} at {t['timesteps'] // 1000}k frames, seed {', '.join(map(str, t['seeds']))},"
        f" {t['sweep_wall_s'] / 60:.0f} min on 2 cores; {best_text}."
    )


def _held_out(name: str) -> str:
    rec = load(name)
    body = _script("tuned_vs_default").markdown(rec["result"], rec["command"]).split("\nMade by:")[0].rstrip()
    return body + "\n\n" + source(name, rec)


def tuned_vs_default() -> str:
    return _search_summary("tune_ppo") + " Then both settings on held-out seeds:\n\n" + _held_out("tuned_vs_default")


def _tuning_offpolicy(algo: str) -> str:
    """The search of ``algo`` (``tune_<algo>.json``) and, once run, its held-out comparison."""
    best = load(f"tune_{algo}")["result"]["best"]
    text = _search_summary(f"tune_{algo}")
    if best is not None:
        text += " Its values: " + ", ".join(f"`{k}` {v}" for k, v in sorted(best["overrides"].items())) + "."
    if (RESULTS / f"tuned_vs_default_{algo}.json").is_file():
        return text + " Then both settings on held-out seeds:\n\n" + _held_out(f"tuned_vs_default_{algo}")
    return (
        text + f" The held-out comparison of its best trial against the packaged {algo}.yml (seeds 0-4 on the"
        f" nominal pair, `train/studies/heldout_{algo}_tuned.yml`) is not run yet, so `{algo}.yml` is unchanged."
    )


def tuning_sac() -> str:
    return _tuning_offpolicy("sac")


def tuning_td3() -> str:
    return _tuning_offpolicy("td3")


def benchmark_table() -> str:
    rec = load("benchmark_table")
    text = _script("benchmark_table").markdown(rec["result"], rec["command"]).split("\nMade by:")[0]
    text = text.replace("# Benchmark table\n\n", "").replace("## Missing\n", "Missing from the study:\n")
    text = text.replace("## Notes\n", "Notes:\n").replace("## Targets\n", "Targets (benchmark figures, not tests):\n")
    text = text.replace("## Per scenario\n", "Per scenario:\n")
    return text.rstrip() + "\n\n" + source("benchmark_table", rec)


def specialists() -> str:
    rec = load("specialists")
    if not _is_03(rec):
        return _specialists_02(rec)
    r = rec["result"]

    def ratio(v: dict[str, Any], key: str) -> str:  # records before 0.3 have no best known
        return "-" if v.get(key) is None else f"{v[key]:.3f}"

    rows = [
        [
            v["variant"],
            f"{v['frames'] / 1e6:.1f}M",
            f"{v['training_wall_s']:.0f} s",
            f"{v.get('score_w', v['p_dis_w']):.3f} W",  # 0.2's records hold the raw power as p_dis_w
            f"{v['ratio_best_constant']:.3f}",
            ratio(v, "ratio_best_known"),
            f"{v['best_constant_agent_ratio']:.3f}",
            ratio(v, "best_constant_agent_ratio_best_known"),
            f"{v['f_n_mean_n']:.1f} N",
        ]
        for v in r["variants"]
    ]
    header = ["specialist", "frames", "training", "score", "/ best constant", "/ best known"]
    header += ["best-constant agent / best constant", "best-constant agent / best known", "mean F_N"]
    return table(header, rows) + "\n\n" + f"Base file `{r['base_file']}`. {source('specialists', rec)}"


def best_known() -> str:
    """The shipped best known programmes per suite scenario, with the proved bound."""
    rec = load("best_known")
    rows = [
        [
            f"{r['suite']} {r['scenario']}",
            f"{r['best_known_w']:.4g}",
            f"{r['fixed_table_w']:.4g}",
            f"{r['bang_bang_w']:.4g}",
            f"{r['bound_w']:.4g}",
            f"{r['gap']:.3f}",
            f"{r['wall_s']:.0f}",
        ]
        for r in rec["result"]["rows"]
    ]
    header = [
        "scenario",
        "best known (W)",
        "one table (W)",
        "bang-bang (W)",
        "bound (W)",
        "bound / best known",
        "wall (s)",
    ]
    return table(header, rows) + "\n\n" + source("best_known", rec)


def export() -> str:
    """Per-step time of each exported policy beside SB3's predict (bench_export.py)."""
    rec = load("export")
    rows = []
    for n in rec["result"]["nets"]:
        t, err = n["step_time_us"], n["max_action_error_fraction_of_range"]
        f64 = max(err["c_float64"], err["numpy_float64"], err["onnx_float64"])
        f32 = max(err["c_float32"], err["numpy_float32"], err["onnx_float32"])
        rows.append(
            [
                "x".join(map(str, n["net_arch"]))
                + (f" (trained {n['trained_frames']} frames)" if n["trained_frames"] else ""),
                f"{n['flops_per_step']}",
                f"{t['c_float64_O2']:.2f}",
                f"{t['c_float32_O2']:.2f}",
                f"{t['numpy_float64']:.1f}",
                f"{t['onnxruntime_float32']:.1f}",
                f"{t['sb3_predict']:.1f}",
                f"{100 * n['fraction_of_control_period']['c_float64_O2']:.2f} %",
                f"{f64:.1e} / {f32:.1e}",
                f"{n['closed_loop_c_float64']['ratio']:.6f}",
            ]
        )
    header = [
        "net",
        "flops/step",
        "C f64 -O2 (us)",
        "C f32 -O2 (us)",
        "NumPy (us)",
        "onnxruntime (us)",
        "SB3 predict (us)",
        "C f64 / 500 us",
        "max action error f64 / f32",
        "closed-loop P_dis C / SB3",
    ]
    return table(header, rows) + "\n\n" + source("export", rec)


def best_known_check() -> str:
    """The classical laws and the best-known agent on the frequency suite, / best known."""
    rec = load("best_known_check")
    rows_in = rec["result"]["rows"]
    agents = list(rows_in[0]["ratios"])
    rows = []
    for r in rows_in:
        cells = [r["scenario"], f"{r['best_known_w']:.4g}"]
        for a in agents:
            x = r["ratios"][a]
            cells.append(f"{x['mean']:.3f} +- {x['half_width']:.3f}")
        rows.append(cells)
    header = ["scenario", "best known (W)", *(f"{a} / best known" for a in agents)]
    worst = max(r["excess_beyond_interval"] for r in rows_in)
    extra = (
        f"Largest ratio above 1 beyond its interval: {worst:.3f}; evaluation wall time"
        f" {rec['result']['wall_time_s']:.0f} s."
    )
    return table(header, rows) + "\n\n" + source("best_known_check", rec, extra)


def lugre_bound() -> str:
    """The conditional LuGre storage certificate per scenario, beside the best known programme."""
    rec = load("lugre_bound")
    rows = []
    for r in rec["result"]["rows"]:
        cert = r.get("certificate")
        rows.append(
            [
                f"{r['suite']} {r['scenario']}",
                f"{r['best_known_w']:.4g}",
                f"{cert['bound_w']:.4g}" if cert else "- (steady state longer than the substep cap)",
                f"{cert['bound_w'] / r['best_known_w']:.3f}" if cert else "-",
                f"{r['passive_ceiling_w']:.4g}",
                f"{cert['solve_s']:.0f}" if cert else "-",
            ]
        )
    header = [
        "scenario",
        "best known (W)",
        "storage certificate (W, conditional)",
        "/ best known",
        "F^2/(8c) (W, proved)",
        "solve (s)",
    ]
    return table(header, rows) + "\n\n" + source("lugre_bound", rec)


# --- records written before 0.3 (raw P_dis, 0.2's "optimum"), rendered as they were -----------


def _suite_frequency_02(rec: dict[str, Any]) -> str:
    by = _agent_rows(rec)
    ppo = next(a for (_, a) in by if a.startswith("ppo"))
    rows = []
    for sc in rec["result"]["scenarios"]:
        s, ref = sc["scenario"], sc["best_constant_w"]
        cells = [_suite_label(s), f"{ref:.2f}" if s.startswith("ideal") else f"{ref:.3f}"]
        for agent in ("switching", "clipped-optimal", ppo):
            r = by.get((s, agent))
            ok = r is not None and r.get("ratio_best_constant") is not None
            cells.append(f"{r['ratio_best_constant']:.3f}" if ok else "-")  # type: ignore[index]
        rows.append(cells)
    header = ["scenario", "best constant (W)", "switching", "clipped-optimal", "Random-id PPO"]
    return table(header, rows) + "\n\n" + source("suite_frequency", rec, f"PPO: `{ppo}`.")


def _suite_frequency_aggregate_02(rec: dict[str, Any]) -> str:
    agg = rec["result"]["suite"]["aggregates"]
    by = {(a["agent"], a["reference"]): a for a in agg}
    agents = [a for a in dict.fromkeys(a["agent"] for a in agg) if a != "best-constant"]
    rows = []
    for agent in agents:
        cells = ["Random-id PPO" if agent.startswith("ppo") else agent]
        for ref in ("best_constant", "best_classical"):
            a = by[agent, ref]
            cells.append(f"{a['iqm']:.3f} [{a['iqm_low']:.3f}, {a['iqm_high']:.3f}]")
            cells.append(f"{a['worst']:.3f} ({_suite_label(a['worst_scenario']).replace(' (resonance)', '')})")
        rows.append(cells)
    header = ["agent", "IQM / best constant", "worst / best constant"]
    header += ["IQM / best classical law", "worst / best classical law"]
    return table(header, rows) + "\n\n" + source("suite_frequency", rec, "`suite.json` of the run.")


def _generalist_02(rec: dict[str, Any]) -> str:
    r = rec["result"]
    labels = [x["label"] for x in r["policies"]]
    baselines = [
        a for a in ("switching", "clipped-optimal") if any(a in sc["agents"] for sc in r["scenarios"].values())
    ]
    header = ["scenario", "best constant", "optimum", *baselines, "generalist / best constant", "generalist / optimum"]
    rows = []
    for name, sc in r["scenarios"].items():
        pol = next((sc["agents"][x] for x in labels if x in sc["agents"]), None)
        cells = [name, f"{sc['best_constant_w']:.3f} W", f"{sc['optimum_w']:.3f} W"]
        cells += [f"{sc['agents'][a]['ratio_best_constant']:.3f}" for a in baselines]
        cells += ["-", "-"] if pol is None else [f"{pol['ratio_best_constant']:.3f}", f"{pol['ratio_optimum']:.3f}"]
        rows.append(cells)
    return table(header, rows) + "\n\n" + _generalist_tail(rec, labels, baselines)


def _specialists_02(rec: dict[str, Any]) -> str:
    r = rec["result"]
    rows = [
        [
            v["variant"],
            f"{v['frames'] / 1e6:.1f}M",
            f"{v['training_wall_s']:.0f} s",
            f"{v['p_dis_w']:.3f} W",
            f"{v['ratio_best_constant']:.3f}",
            f"{v['best_constant_agent_ratio']:.3f}",
            f"{v['f_n_mean_n']:.1f} N",
        ]
        for v in r["variants"]
    ]
    header = ["specialist", "frames", "training", "P_dis", "/ best constant", "best-constant agent", "mean F_N"]
    return table(header, rows) + "\n\n" + f"Base file `{r['base_file']}`. {source('specialists', rec)}"


#: Block name -> renderer.
TABLES: dict[str, Callable[[], str]] = {
    "best_known": best_known,
    "best_known_check": best_known_check,
    "lugre_bound": lugre_bound,
    "export": export,
    "compare": compare,
    "compare_harmonic": compare_harmonic,
    "optimum_control_rate": optimum_control_rate,
    "suite_frequency": suite_frequency,
    "suite_frequency_aggregate": suite_frequency_aggregate,
    "kernel_vs_legacy": kernel_vs_legacy,
    "parallel_threshold": parallel_threshold,
    "convergence": convergence,
    "bench_sweep": bench_sweep,
    "paper_calibration": paper_calibration,
    "bench_env": bench_env,
    "bench_reliability": bench_reliability,
    "broadband": broadband,
    "generalist": generalist,
    "specialists": specialists,
    "bench_training": bench_training,
    "tuned_vs_default": tuned_vs_default,
    "benchmark_table": benchmark_table,
    "tuning_sac": tuning_sac,
}


def render(text: str) -> str:
    """``text`` with every marked block regenerated. Raises ValueError on an unknown block name."""

    def sub(m: re.Match[str]) -> str:
        name = m.group("name")
        if name not in TABLES:
            raise ValueError(f"README block {name!r} is not one of {sorted(TABLES)}")
        return f"{m.group(1)}{TABLES[name]()}\n{m.group(4)}"

    return BLOCK.sub(sub, text)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--check", action="store_true", help="exit 1 with a diff if README.md is not up to date")
    ap.add_argument("--readme", type=Path, default=README)
    args = ap.parse_args(argv)
    text = args.readme.read_text()
    found = {m.group("name") for m in BLOCK.finditer(text)}
    missing = sorted(set(TABLES) - found)
    new = render(text)
    if args.check:
        rc = 0
        if missing:
            print(f"README has no block for {missing}", file=sys.stderr)
            rc = 1
        if new != text:
            sys.stdout.writelines(
                difflib.unified_diff(
                    text.splitlines(keepends=True),
                    new.splitlines(keepends=True),
                    "README.md",
                    "README.md (from benchmarks/results)",
                )
            )
            rc = 1
        return rc
    if new != text:
        args.readme.write_text(new)
        print(f"updated {len(found)} blocks in {args.readme}")
    if missing:
        print(f"README has no block for {missing}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
