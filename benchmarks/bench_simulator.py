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

The 0.2 kernel against the 0.1.0 kernel (issue 16) was item 5 of this script until issue 23
deleted the 0.1.0 copy (``benchmarks/legacy_kernel.py``); its figures stay as a historical record
in ``benchmarks/results/kernel_vs_legacy.json`` (measured at the commit named there; the README
table is rendered from it).

Every timing is the best of ``--repeats`` runs (the machines are shared and noisy). The JSON
(with the machine: CPU model, numba version, load average, by :mod:`_results`) is also written to
``benchmarks/results/bench_simulator.json``.
Usage: ``python benchmarks/bench_simulator.py [--json] [--quick] [--batch 4096]``.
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
from typing import Any

import numba
import numpy as np

from frictiongym.envs.core import paper_params
from frictiongym.envs.core.kernel import advance, advance_batch, new_state
from frictiongym.envs.core.layout import N_OUT
from frictiongym.envs.core.reference import kernel_window, reference_window

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _results import start, write  # noqa: E402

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


def _parse_args(argv: list[str] | None) -> argparse.Namespace:
    """The command line, checked."""
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--json", action="store_true", help="print one JSON object")
    ap.add_argument("--quick", action="store_true", help="smaller batch, fewer repeats, LSODA reference")
    ap.add_argument(
        "--batch", type=int, default=None, help="systems in the batched run (default 4096; 1024 with --quick)"
    )
    ap.add_argument(
        "--repeats", type=int, default=None, help="timed runs per figure, best kept (default 5; 3 with --quick)"
    )
    args = ap.parse_args(argv)
    if args.batch is not None and args.batch < 1:
        ap.error("--batch must be >= 1")
    if args.repeats is not None and args.repeats < 1:
        ap.error("--repeats must be >= 1")
    return args


def measure(batch: int, repeats: int, quick: bool) -> dict[str, object]:
    """Every figure of the module docstring (1-4), with the targets and whether they are met."""
    dt = paper_params().dt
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
    res.update(lsoda_comparison(quick, repeats))
    res["targets"] = {"speedup_vs_lsoda": TARGET_SPEEDUP, "parallel_efficiency": TARGET_EFFICIENCY}
    res["meets_targets"] = {
        "speedup_vs_lsoda": res["speedup_vs_lsoda"] >= TARGET_SPEEDUP,
        "parallel_efficiency": res["parallel_efficiency"] >= TARGET_EFFICIENCY,
    }
    res["quick"] = quick
    return res


def _summary_rows(res: dict[str, Any], batch: int) -> list[tuple[str, str]]:
    """The printed table: (figure, value) rows."""
    return [
        ("ns per substep, LuGre (scalar, 1 core)", f"{res['ns_per_substep']:.1f}"),
        ("ns per substep, Coulomb", f"{res['ns_per_substep_coulomb']:.1f}"),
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


def main(argv: list[str] | None = None) -> int:
    args = _parse_args(argv)
    repeats = args.repeats or (3 if args.quick else 5)
    batch = args.batch or (1024 if args.quick else 4096)
    run = start("bench_simulator", None if argv is None else [sys.argv[0], *argv])
    load = run.load_average_before[0]
    res = measure(batch, repeats, args.quick)
    out = write(run, res)
    if args.json:
        print(json.dumps(res))
        return 0
    rows = _summary_rows(res, batch)
    width = max(len(k) for k, _ in rows)
    print(f"bench_simulator: paper preset, 80 Hz, 0 V, dt = {res['dt_s']:g} s{' (quick)' if args.quick else ''}")
    for k, v in rows:
        print(f"  {k:<{width}}  {v:>12}")
    print(f"  {os.cpu_count()} CPUs, 1-min load average {load:.1f} at start; wrote {out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
