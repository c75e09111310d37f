"""Speed of the simulator core, measured side by side in one run (issue 2, "Benchmark").

1. ``ns_per_substep``: the scalar kernel ``advance`` (LuGre, default scenario: paper preset,
   80 Hz, 0 V, dt = 2e-5 s) in calls of 10^4 substeps; the Coulomb model beside it.
2. ``realtime_factor_one_core``: simulated seconds per wall-clock second on one core, dt / ns.
3. ``batch_substeps_per_s``: ``advance_batch`` over ``--batch`` systems (commands spread over
   -200..+200 V), four control steps (100 substeps) per call, on all numba threads and on one
   thread for the same batch; ``parallel_efficiency`` =
   speed-up / threads (target >= 0.8 on 2 cores).
4. ``speedup_vs_lsoda``: the same scenario (from rest, constant normal force, t_end = 0.3 s,
   figures over the last 8 cycles) solved by SciPy ``solve_ivp`` LSODA at the loosest rtol in
   1e-2..1e-10 whose error against the Radau reference (rtol 1e-10) is <= 1e-3 on both the
   energy dissipated per cycle and x_rms, against the kernel on the same window (target >= 500).
   LSODA gets the numba-jitted right-hand side and Jacobian of :mod:`reference` (the strongest
   baseline; the faster of with/without the analytic Jacobian is taken); the pure-Python
   right-hand side (``jit=False``) is reported beside it (``speedup_vs_lsoda_python_rhs``), and
   so is the kernel at its own loosest step meeting the same 1e-3 (``speedup_vs_lsoda_matched_dt``;
   the headline ``speedup_vs_lsoda`` keeps the default dt, whose error is far below 1e-3).

5. ``kernel_vs_legacy`` (issue 16): substeps per second per core of the vectorized kernel
   against the kernel before it (``benchmarks/legacy_kernel.py``, scalar code, one system after
   another) at 1, 16, 64, 1024 and 4096 systems, LuGre and Coulomb (paper preset, commands spread
   over -200..+200 V, 100 substeps per call, one numba thread, per CPU second of the process so
   that other processes on a shared machine do not count; wall-clock rates beside them; 1
   system goes through ``advance``, the others through ``advance_batch``), their ratio, and
   each kernel's parallel efficiency (wall clock) on all threads at 1024 and 4096 systems.

Every timing is the best of ``--repeats`` runs (the machines are shared and noisy). The JSON
(with the machine: CPU model, numba version, load average, by :mod:`_results`) is also written to
``benchmarks/results/bench_simulator.json``.
Usage: ``python benchmarks/bench_simulator.py [--json] [--quick] [--batch 4096] [--kernel-only]``.
With ``--quick`` the reference is LSODA at rtol 1e-10 (agrees with Radau to ~1e-9, see
tests/test_convergence.py) instead of Radau, and the batch and repeats are smaller.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time
from collections.abc import Callable
from pathlib import Path

import numba
import numpy as np
from frictiongym.envs.core import paper_params
from frictiongym.envs.core.kernel import advance, advance_batch, new_state
from frictiongym.envs.core.layout import N_OUT
from frictiongym.envs.core.reference import kernel_window, reference_window

sys.path.insert(0, str(Path(__file__).resolve().parent))
import legacy_kernel  # noqa: E402  (the kernel before issue 16, for the comparison only)
from _results import start, write  # noqa: E402

#: System counts of the side-by-side comparison (issue 16).
COMPARE_SIZES = (1, 16, 64, 1024, 4096)
#: Substeps per call in the comparison: four control steps of the envs.
N_SUB_COMPARE = 100
TARGET_RATIO_1024 = 3.0

T_END = 0.3
CYCLES = 8  # ceil(0.1 f) at 80 Hz, as in tests/test_convergence.py
TOLERANCE = 1e-3
RTOLS = (1e-2, 3e-3, 1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10)
#: Kernel steps tried for the kernel's own loosest step at the tolerance (all divide the window).
MATCHED_DTS = (4e-5, 5e-5, 1e-4, 1.25e-4, 2e-4, 2.5e-4)
#: Substeps per batched call: four control steps of the envs (2 kHz at dt = 2e-5 s).
N_SUB_BATCH = 100
TARGET_SPEEDUP = 500.0
TARGET_EFFICIENCY = 0.8


def _best(fn: Callable[[], object], repeats: int) -> float:
    """Shortest wall time (s) of ``repeats`` calls of ``fn``."""
    best = math.inf
    for _ in range(repeats):
        t = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t)
    return best


def ns_per_substep(friction_model: str, n_sub: int, repeats: int) -> float:
    p = paper_params(friction_model=friction_model)
    pa = p.to_array()
    s = new_state(pa, u0=0.0)
    out = np.zeros(N_OUT)
    advance(pa, s, 0.0, 1000, out)  # compile / load, and leave the start transient
    return _best(lambda: advance(pa, s, 0.0, n_sub, out), repeats) / n_sub * 1e9


def batch_rates(n: int, n_sub: int, repeats: int) -> dict[str, float]:
    """Substeps per second of ``advance_batch`` on all threads and on one thread."""
    p = paper_params()
    p2d = p.to_array()[None, :]
    rng = np.random.default_rng(0)
    u = rng.uniform(p.u_min, p.u_max, n)
    s0 = np.stack([new_state(p2d[0], u0=ui) for ui in u])
    out = np.zeros((n, N_OUT))
    s = s0.copy()
    advance_batch(p2d, s, u, 1000, out)  # compile / load, leave the start transient
    s_start = s.copy()
    threads = numba.config.NUMBA_NUM_THREADS

    def run() -> None:
        s[:] = s_start
        advance_batch(p2d, s, u, n_sub, out)

    times = {threads: math.inf, 1: math.inf}
    cpu = {threads: math.inf, 1: math.inf}
    try:
        for _ in range(repeats):  # interleaved, so that both see the same machine load
            for nt in (threads, 1):
                numba.set_num_threads(nt)
                c0 = time.process_time()
                times[nt] = min(times[nt], _best(run, 1))
                cpu[nt] = min(cpu[nt], time.process_time() - c0)
    finally:
        numba.set_num_threads(threads)
    speedup = times[1] / times[threads]
    return {
        "batch_size": n,
        "threads": threads,
        "batch_substeps_per_s": n * n_sub / times[threads],
        "batch_substeps_per_s_one_thread": n * n_sub / times[1],
        "parallel_speedup": speedup,
        "parallel_efficiency": speedup / threads,
        # CPU seconds of the whole process: 1 thread / all threads. Unlike the wall-clock figure
        # it is not spoiled by other processes on a shared machine (it counts the parallel
        # overhead and spinning, not the cores taken by others).
        "parallel_efficiency_cpu": cpu[1] / cpu[threads],
    }


def _kernel_setup(friction_model: str, n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    p = paper_params(friction_model=friction_model)
    p2d = p.to_array()[None, :]
    u = np.random.default_rng(0).uniform(p.u_min, p.u_max, n)
    s = np.stack([new_state(p2d[0], u0=ui) for ui in u])
    out = np.zeros((n, N_OUT))
    advance_batch(p2d, s, u, 1000, out)  # leave the start transient (same start for both kernels)
    return p2d, s, u


def _rate(step: Callable[[], object], substeps: int, clock: Callable[[], float]) -> float:
    """Substeps per second of ``step`` (each call does ``substeps``) on ``clock``; the calls are
    grouped so that one timing lasts a few ms."""
    group = max(1, 300_000 // substeps)
    t = clock()
    for _ in range(group):
        step()
    return group * substeps / (clock() - t)


def _stepper(
    one: Callable[..., None], batch: Callable[..., None], p2d: np.ndarray, s: np.ndarray, u: np.ndarray, out: np.ndarray
) -> Callable[[], None]:
    """One call of N_SUB_COMPARE substeps: ``advance`` for one system, else ``advance_batch``."""
    if s.shape[0] == 1:
        return lambda: one(p2d[0], s[0], float(u[0]), N_SUB_COMPARE, out[0])
    return lambda: batch(p2d, s, u, N_SUB_COMPARE, out)


def kernel_vs_legacy(repeats: int, sizes: tuple[int, ...] = COMPARE_SIZES) -> dict[str, object]:
    """Substeps/s per core of the new and the legacy kernel side by side (interleaved)."""
    threads = numba.config.NUMBA_NUM_THREADS
    res: dict[str, object] = {"n_sub_per_call": N_SUB_COMPARE, "sizes": list(sizes), "threads": threads}
    kernels = {"new": (advance, advance_batch), "legacy": (legacy_kernel.advance, legacy_kernel.advance_batch)}
    for model in ("lugre", "coulomb"):
        rows = []
        for n in sizes:
            p2d, s0, u = _kernel_setup(model, n)
            out = np.zeros((n, N_OUT))
            row: dict[str, float] = {"systems": n}
            steps: dict[str, Callable[[], object]] = {}
            for name, (one, batch) in kernels.items():
                steps[name] = _stepper(one, batch, p2d, s0.copy(), u, out)
                steps[name]()  # compile / load
            rates: dict[tuple[str, str], float] = {}
            parallel = n >= 1024 and threads > 1
            try:
                for _ in range(repeats):  # interleaved: both kernels see the same machine load
                    for name, step in steps.items():
                        numba.set_num_threads(1)
                        # per core: CPU time of the process on one thread (other processes on a shared
                        # machine do not count), and wall time beside it
                        for key, clock in (("cpu", time.process_time), ("wall", time.perf_counter)):
                            r = _rate(step, n * N_SUB_COMPARE, clock)
                            rates[name, key] = max(rates.get((name, key), 0.0), r)
                        if parallel:
                            numba.set_num_threads(threads)
                            r = _rate(step, n * N_SUB_COMPARE, time.perf_counter)
                            rates[name, "wall_all"] = max(rates.get((name, "wall_all"), 0.0), r)
            finally:
                numba.set_num_threads(threads)
            for name in kernels:
                row[f"{name}_substeps_per_s_per_core"] = rates[name, "cpu"]
                row[f"{name}_ns_per_substep"] = 1e9 / rates[name, "cpu"]
                row[f"{name}_substeps_per_s_one_thread_wall"] = rates[name, "wall"]
                if parallel:
                    row[f"{name}_substeps_per_s_all_threads_wall"] = rates[name, "wall_all"]
                    row[f"{name}_parallel_efficiency"] = rates[name, "wall_all"] / rates[name, "wall"] / threads
            row["ratio_new_over_legacy"] = rates["new", "cpu"] / rates["legacy", "cpu"]
            rows.append(row)
        res[model] = rows
    ratio = next(r["ratio_new_over_legacy"] for r in res["lugre"] if r["systems"] == 1024) if 1024 in sizes else None
    res["target_ratio_lugre_1024"] = TARGET_RATIO_1024
    res["meets_target_ratio"] = None if ratio is None else ratio >= TARGET_RATIO_1024
    return res


def _print_comparison(cmp: dict[str, object]) -> None:
    print(
        f"kernel vs legacy: substeps per CPU second of one thread, {cmp['n_sub_per_call']} substeps per call;"
        " parallel efficiency on all threads (wall clock)"
    )
    print(
        f"  {'model':<8} {'systems':>7} {'legacy ns':>10} {'new ns':>8} {'legacy /s':>10} {'new /s':>10} {'ratio':>6}"
        f" {'eff legacy':>10} {'eff new':>8}"
    )
    for model in ("lugre", "coulomb"):
        for r in cmp[model]:  # type: ignore[union-attr]
            eff_l = r.get("legacy_parallel_efficiency")
            eff_n = r.get("new_parallel_efficiency")
            print(
                f"  {model:<8} {r['systems']:>7} {r['legacy_ns_per_substep']:>10.1f} {r['new_ns_per_substep']:>8.1f}"
                f" {r['legacy_substeps_per_s_per_core']:>10.3e} {r['new_substeps_per_s_per_core']:>10.3e}"
                f" {r['ratio_new_over_legacy']:>5.2f}x"
                f" {'' if eff_l is None else f'{eff_l:.2f}':>10} {'' if eff_n is None else f'{eff_n:.2f}':>8}"
            )
    print(f"  target: >= {cmp['target_ratio_lugre_1024']:.0f}x at 1024 LuGre systems: {cmp['meets_target_ratio']}")


def lsoda_comparison(quick: bool, repeats: int) -> dict[str, object]:
    p = paper_params()
    fn = float(p.normal_force(0.0))
    t_start = round((T_END - CYCLES / p.frequency) / 4e-5) * 4e-5
    window = (t_start, T_END)
    ref_method = "LSODA" if quick else "Radau"
    t = time.perf_counter()
    ref = reference_window(p, fn, *window, method=ref_method, rtol=1e-10)
    ref_time = time.perf_counter() - t

    def errors(e: float, x: float) -> tuple[float, float]:
        return abs(e / ref.energy_per_cycle - 1.0), abs(x / ref.x_rms - 1.0)

    chosen = None
    scan = []
    for rtol in RTOLS:
        r = reference_window(p, fn, *window, method="LSODA", rtol=rtol)
        err = errors(r.energy_per_cycle, r.x_rms)
        scan.append({"rtol": rtol, "error_energy": err[0], "error_x_rms": err[1], "nfev": r.nfev})
        if max(err) <= TOLERANCE:
            chosen = (rtol, err, r.nfev)
            break
    if chosen is None:  # pragma: no cover - not expected
        raise RuntimeError("no LSODA rtol in 1e-2..1e-10 reaches the tolerance")
    rtol, lsoda_err, nfev = chosen

    def lsoda(**kw: bool) -> Callable[[], object]:
        return lambda: reference_window(p, fn, *window, method="LSODA", rtol=rtol, **kw)

    t_jac = _best(lsoda(analytic_jacobian=True), repeats)
    t_nojac = _best(lsoda(analytic_jacobian=False), repeats)
    t_lsoda = min(t_jac, t_nojac)
    t_python = _best(lsoda(analytic_jacobian=t_jac <= t_nojac, jit=False), max(1, repeats // 2))
    kernel_window(p, fn, *window)  # compile / load
    t_kernel = _best(lambda: kernel_window(p, fn, *window), repeats * 4)
    k_err = errors(*kernel_window(p, fn, *window))
    # The kernel's own loosest step at the same tolerance (every finer candidate passing too).
    matched_dt = p.dt
    for dt in MATCHED_DTS:
        try:
            q = p.replace(dt=dt)
        except ValueError:  # beyond the admissible step for these parameters
            break
        if max(errors(*kernel_window(q, fn, *window))) > TOLERANCE:
            break
        matched_dt = dt
    q = p.replace(dt=matched_dt)
    t_matched = _best(lambda: kernel_window(q, fn, *window), repeats * 4)
    m_err = errors(*kernel_window(q, fn, *window))
    return {
        "scenario": {
            "preset": "paper",
            "frequency_hz": p.frequency,
            "command_v": 0.0,
            "normal_force_n": fn,
            "t_end_s": T_END,
            "window_s": list(window),
        },
        "reference_method": ref_method,
        "reference_time_s": ref_time,
        "lsoda_scan": scan,
        "lsoda_rtol": rtol,
        "lsoda_error_energy": lsoda_err[0],
        "lsoda_error_x_rms": lsoda_err[1],
        "lsoda_nfev": nfev,
        "lsoda_time_s": t_lsoda,
        "lsoda_time_with_jac_s": t_jac,
        "lsoda_time_without_jac_s": t_nojac,
        "lsoda_python_rhs_time_s": t_python,
        "kernel_time_s": t_kernel,
        "kernel_error_energy": k_err[0],
        "kernel_error_x_rms": k_err[1],
        "speedup_vs_lsoda": t_lsoda / t_kernel,
        "kernel_matched_dt_s": matched_dt,
        "kernel_matched_dt_time_s": t_matched,
        "kernel_matched_dt_error_energy": m_err[0],
        "kernel_matched_dt_error_x_rms": m_err[1],
        "speedup_vs_lsoda_matched_dt": t_lsoda / t_matched,
        "speedup_vs_lsoda_python_rhs": t_python / t_kernel,
    }


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--json", action="store_true", help="print one JSON object")
    ap.add_argument("--quick", action="store_true", help="smaller batch, fewer repeats, LSODA reference")
    ap.add_argument(
        "--batch", type=int, default=None, help="systems in the batched run (default 4096; 1024 with --quick)"
    )
    ap.add_argument(
        "--repeats", type=int, default=None, help="timed runs per figure, best kept (default 5; 3 with --quick)"
    )
    ap.add_argument("--kernel-only", action="store_true", help="only the new-vs-legacy kernel comparison")
    args = ap.parse_args(argv)
    if args.batch is not None and args.batch < 1:
        ap.error("--batch must be >= 1")
    if args.repeats is not None and args.repeats < 1:
        ap.error("--repeats must be >= 1")
    repeats = args.repeats or (3 if args.quick else 5)
    batch = args.batch or (1024 if args.quick else 4096)
    run = start("bench_simulator", None if argv is None else [sys.argv[0], *argv])
    load = run.load_average_before[0]
    dt = paper_params().dt
    if args.kernel_only:
        res0: dict[str, object] = {"kernel_vs_legacy": kernel_vs_legacy(repeats), "kernel_only": True}
        out = write(run, res0)
        if args.json:
            print(json.dumps(res0))
        else:
            _print_comparison(res0["kernel_vs_legacy"])  # type: ignore[arg-type]
            print(f"  load average {load:.1f} at start; wrote {out}")
        return 0
    # Short calls, many of them: a long call on a shared machine is almost surely preempted.
    n_sub = 10_000
    ns_lugre = ns_per_substep("lugre", n_sub, 10 * repeats)
    ns_coulomb = ns_per_substep("coulomb", n_sub, 10 * repeats)
    res: dict[str, object] = {
        "dt_s": dt,
        "ns_per_substep": ns_lugre,
        "ns_per_substep_coulomb": ns_coulomb,
        "realtime_factor_one_core": dt / (ns_lugre * 1e-9),
    }
    res.update(batch_rates(batch, N_SUB_BATCH, 4 * repeats))
    res.update(lsoda_comparison(args.quick, repeats))
    res["kernel_vs_legacy"] = kernel_vs_legacy(repeats)
    res["targets"] = {"speedup_vs_lsoda": TARGET_SPEEDUP, "parallel_efficiency": TARGET_EFFICIENCY}
    res["meets_targets"] = {
        "speedup_vs_lsoda": res["speedup_vs_lsoda"] >= TARGET_SPEEDUP,
        "parallel_efficiency": res["parallel_efficiency"] >= TARGET_EFFICIENCY,
    }
    res["quick"] = args.quick
    res["kernel_only"] = False
    out = write(run, res)
    if args.json:
        print(json.dumps(res))
        return 0
    rows = [
        ("ns per substep, LuGre (scalar, 1 core)", f"{ns_lugre:.1f}"),
        ("ns per substep, Coulomb", f"{ns_coulomb:.1f}"),
        ("real-time factor, 1 core", f"{res['realtime_factor_one_core']:.0f}x"),
        (f"batch {batch}: substeps/s, {res['threads']} threads", f"{res['batch_substeps_per_s']:.3e}"),
        (f"batch {batch}: substeps/s, 1 thread", f"{res['batch_substeps_per_s_one_thread']:.3e}"),
        ("parallel efficiency (target >= 0.8)", f"{res['parallel_efficiency']:.2f}"),
        ("parallel efficiency from CPU time", f"{res['parallel_efficiency_cpu']:.2f}"),
        (f"reference ({res['reference_method']} rtol 1e-10) time, s", f"{res['reference_time_s']:.2f}"),
        ("LSODA loosest rtol with error <= 1e-3", f"{res['lsoda_rtol']:g}"),
        ("  its error energy/cycle, x_rms", f"{res['lsoda_error_energy']:.1e}, {res['lsoda_error_x_rms']:.1e}"),
        ("  its time (jitted RHS), ms", f"{res['lsoda_time_s'] * 1e3:.2f}"),
        ("  its time (pure-Python RHS), ms", f"{res['lsoda_python_rhs_time_s'] * 1e3:.2f}"),
        ("kernel on the same window, ms", f"{res['kernel_time_s'] * 1e3:.3f}"),
        ("  its error energy/cycle, x_rms", f"{res['kernel_error_energy']:.1e}, {res['kernel_error_x_rms']:.1e}"),
        ("speed-up vs LSODA, jitted RHS (target >= 500)", f"{res['speedup_vs_lsoda']:.1f}x"),
        ("speed-up vs LSODA, pure-Python RHS", f"{res['speedup_vs_lsoda_python_rhs']:.1f}x"),
        (
            f"kernel at its loosest dt <= 1e-3 ({res['kernel_matched_dt_s']:g} s), ms",
            f"{res['kernel_matched_dt_time_s'] * 1e3:.3f}",
        ),
        (
            "  its error energy/cycle, x_rms",
            f"{res['kernel_matched_dt_error_energy']:.1e}, {res['kernel_matched_dt_error_x_rms']:.1e}",
        ),
        ("  speed-up vs LSODA, jitted RHS, both at 1e-3", f"{res['speedup_vs_lsoda_matched_dt']:.1f}x"),
    ]
    width = max(len(k) for k, _ in rows)
    print(f"bench_simulator: paper preset, 80 Hz, 0 V, dt = {dt:g} s{' (quick)' if args.quick else ''}")
    for k, v in rows:
        print(f"  {k:<{width}}  {v:>12}")
    _print_comparison(res["kernel_vs_legacy"])  # type: ignore[arg-type]
    print(f"  {os.cpu_count()} CPUs, 1-min load average {load:.1f} at start; wrote {out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
