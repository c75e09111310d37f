"""The cost of one control step of an exported policy, in its own runtime, beside SB3's ``predict`` (issue 28).

For each network size (``--nets``, default [64, 64] and [256, 256], ReLU as the packaged
``ppo.yml`` and ``ppo_generalist.yml``) a PPO policy on the ideal preset is exported to every
format and timed one step at a time (one row, as a real-time loop calls it), best of
``--repeats``:

* C: a timing loop compiled with ``cc -std=c99 -O2`` (float64 and float32 variants) that calls
  ``fg_policy_step`` on recorded readings (no Python in the loop);
* NumPy: :class:`~frictiongym.agents.export.runner.NumpyPolicy` ``step`` (float64);
* ONNX: onnxruntime ``InferenceSession.run`` on ``policy.onnx`` (float32), one thread;
* SB3: the evaluation's path, VecNormalize's ``normalize_obs`` + ``model.predict(deterministic=True)``
  (:class:`~frictiongym.agents.sb3_loader.SB3ModelAgent`), torch on one thread.

Beside the times: flops per step (a multiply-add is 2), parameters, the memory of each artefact
(weights, state struct, stack buffers, file size), the fraction of the 500 us control period
at 2 kHz, and the equivalence of each export (the largest action error against the float64 SB3
policy over recorded episodes of the ``nominal`` suite's ideal scenario, a fraction of the action
range) with the C controller's closed-loop P_dis ratio (4 seeds, 0.25 s, first 0.05 s
unmeasured). With ``--train-frames N`` (default 65536) the [64, 64] policy is trained first, so
the closed loop runs a policy that modulates the force; the others have random weights with the
action head scaled to sweep the range (the same construction as ``tests/test_export.py``).

Writes ``benchmarks/results/export.json``. Usage:
``python benchmarks/bench_export.py [--nets 64,64 256,256] [--repeats 5] [--train-frames 65536]``.
"""

from __future__ import annotations

import argparse
import ctypes
import json
import subprocess
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np
import torch
from _results import start, write

from frictiongym.agents.export.c_runtime import CPolicy, c_compiler, compile_shared
from frictiongym.agents.export.check import (
    ExportedAgent,
    closed_loop,
    max_action_error,
    readings_from_obs,
    record_episode,
)
from frictiongym.agents.export.policy import PolicySpec
from frictiongym.agents.export.runner import NumpyPolicy
from frictiongym.agents.export.source import load_run, spec_of_run
from frictiongym.agents.export.write import write_format
from frictiongym.agents.sb3_loader import SB3ModelAgent
from frictiongym.envs.scenario import Scenario

CONTROL_PERIOD_US = 500.0
ENV_ID = "frictiongym/FrictionDamperIdeal-v0"

BENCH_MAIN = r"""
#define _POSIX_C_SOURCE 199309L
#include <stdio.h>
#include <stdlib.h>
#include <time.h>
#include "fg_policy.h"
#include "readings.h"

static double now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

int main(int argc, char **argv)
{
    long n = argc > 1 ? atol(argv[1]) : 20000, i;
    int repeats = argc > 2 ? atoi(argv[2]) : 5, r;
    fg_policy_state s;
    fg_policy_real u;
    volatile double sink = 0;
    double best = 1e30;
    fg_policy_init(&s);
    for (r = 0; r < repeats + 1; ++r) {
        double t0 = now(), dt;
        for (i = 0; i < n; ++i) {
            fg_policy_step(&s, READINGS[i % N_READINGS], &u);
            sink += u;
        }
        dt = now() - t0;
        if (r > 0 && dt < best) best = dt; /* the first run warms the caches */
    }
    printf("%.6f %g\n", 1e9 * best / (double)n, (double)sink);
    return 0;
}
"""


def make_run(root: Path, net: list[int], train_frames: int, head_gain: float = 250.0, seed: int = 0) -> Path:
    """A PPO run folder on the ideal preset with the ``net`` MLP (ReLU): trained for
    ``train_frames`` frames, or (0) random weights with a centred, scaled action head."""
    from frictiongym.train.callbacks import save_model
    from frictiongym.train.config import resolve_config
    from frictiongym.train.run_dir import RunDir
    from frictiongym.train.trainer import make_training_env, new_model, train

    hyper = {"policy_kwargs": f"dict(net_arch={net}, activation_fn=nn.ReLU)"}
    sc = Scenario.from_env_id(ENV_ID)
    if train_frames > 0:
        config = resolve_config("ppo", sc, timesteps=train_frames, seed=seed, eval_freq=0, checkpoint_freq=0)
        config.hyperparams.update(hyper)
        return train(config, out=root, name=f"ppo_{'x'.join(map(str, net))}", quiet=True).run.path
    config = resolve_config("ppo", sc, n_envs=4, timesteps=1000, seed=seed)
    config.hyperparams.update(hyper)
    env = make_training_env(config, None)
    torch.manual_seed(seed)
    model = new_model(config, env, None)
    rng = np.random.default_rng(seed)
    env.obs_rms.mean = rng.normal(0.0, 0.3, sc.obs_size)
    env.obs_rms.var = rng.uniform(0.05, 2.0, sc.obs_size)
    with torch.no_grad():
        head = model.policy.action_net
        head.weight.mul_(head_gain)
        z = torch.as_tensor(rng.normal(0.0, 1.0, (256, sc.obs_size)), dtype=torch.float32)
        head.bias.sub_(head(model.policy.mlp_extractor.forward_actor(z)).mean())
    run = RunDir.create(root, f"ppo_{'x'.join(map(str, net))}")
    run.config.write_text(config.to_yaml())
    save_model(model, run.model, run.vecnormalize)
    env.close()
    return run.path


def time_loop(fn: Any, inputs: list[Any], steps: int, repeats: int) -> float:
    """Best per-call time (us) of ``fn(x)`` over ``steps`` calls cycling through ``inputs``."""
    best = float("inf")
    for r in range(repeats + 1):
        t0 = time.perf_counter()
        for i in range(steps):
            fn(inputs[i % len(inputs)])
        dt = time.perf_counter() - t0
        if r > 0:
            best = min(best, dt)
    return 1e6 * best / steps


def c_step_time(spec: PolicySpec, folder: Path, readings: np.ndarray, float32: bool, repeats: int) -> float:
    """Per-step time (us) of the C timing loop, -O2."""
    real = "float" if float32 else "double"
    rows = ",\n".join("{" + ", ".join(repr(float(v)) for v in r) + "}" for r in readings)
    (folder / "readings.h").write_text(
        f"#define N_READINGS {len(readings)}\nstatic const {real} READINGS[{len(readings)}][{spec.n_obs}] = {{\n{rows}\n}};\n"
    )
    (folder / "bench.c").write_text(BENCH_MAIN)
    exe = folder / ("bench_f32" if float32 else "bench_f64")
    cmd = [str(c_compiler()), "-std=c99", "-O2", "-Wall", "-Werror"]
    cmd += ["-DFG_POLICY_FLOAT32"] if float32 else []
    cmd += ["-o", str(exe), str(folder / "bench.c"), str(folder / "fg_policy.c"), "-lm"]
    subprocess.run(cmd, check=True, capture_output=True, text=True)
    out = subprocess.run([str(exe), "20000", str(repeats)], check=True, capture_output=True, text=True).stdout
    return float(out.split()[0]) / 1000.0


def memory(spec: PolicySpec, folder: Path) -> dict[str, Any]:
    """Bytes of each artefact: the C weights, state struct and stack buffers per variant, the files."""
    params = spec.parameter_count()
    widths = [*spec.net_arch, 1]
    state = {}
    for f32, key in ((False, "float64"), (True, "float32")):
        size = 4 if f32 else 8
        lib = compile_shared(folder / "c" / "fg_policy.c", folder / "c" / f"size_{key}.so", float32=f32)
        state[key] = {
            "weights_bytes": size * (params + 3 * spec.n_obs),
            "state_struct_bytes": ctypes.sizeof(CPolicy(lib, "fg_policy", spec.n_obs, float32=f32).states[0]),
            "stack_buffers_bytes": size * (spec.frame_stack * spec.n_obs + sum(widths)),
        }
    return {
        "parameters": params,
        "c": state,
        "numpy_npz_bytes": (folder / "numpy" / "policy.npz").stat().st_size,
        "onnx_float32_bytes": (folder / "onnx" / "policy.onnx").stat().st_size,
    }


def bench_net(net: list[int], root: Path, train_frames: int, repeats: int, steps: int) -> dict[str, Any]:
    from frictiongym.agents.export.onnx_graph import OnnxPolicy

    run = make_run(root, net, train_frames)
    loaded = load_run(run)
    spec = spec_of_run(loaded)
    folder = root / f"export_{'x'.join(map(str, net))}"
    for fmt in ("numpy", "c", "onnx"):
        write_format(spec, fmt, folder / fmt)
    sc = loaded.scenario
    agent = SB3ModelAgent(loaded.model, loaded.vecnormalize)
    episodes = [(sc, record_episode(agent, sc, 500, seed=s)) for s in (1, 2)]
    obs = np.concatenate([o for _, o in episodes])
    readings = readings_from_obs(obs[:256], spec.scale, spec.log_entry)
    lib64 = compile_shared(folder / "c" / "fg_policy.c", folder / "c" / "lib64.so")
    lib32 = compile_shared(folder / "c" / "fg_policy.c", folder / "c" / "lib32.so", float32=True)
    controllers = {
        "c_float64": CPolicy(lib64, "fg_policy", spec.n_obs),
        "c_float32": CPolicy(lib32, "fg_policy", spec.n_obs, float32=True),
        "numpy_float64": NumpyPolicy.load(folder / "numpy" / "policy.npz"),
        "numpy_float32": NumpyPolicy.load(folder / "numpy" / "policy.npz", np.float32),
        "onnx_float32": OnnxPolicy(folder / "onnx" / "policy.onnx"),
        "onnx_float64": OnnxPolicy(folder / "onnx" / "policy_float64.onnx"),
    }
    errors = {k: max_action_error(loaded.model, loaded.vecnormalize, spec, c, episodes) for k, c in controllers.items()}
    seeds = [11, 12, 13, 14]
    loop = closed_loop(
        ExportedAgent(CPolicy(lib64, "fg_policy", spec.n_obs, batch=len(seeds)), spec),
        loaded.model,
        loaded.vecnormalize,
        sc,
        seeds,
    )
    numpy_pol = controllers["numpy_float64"]
    onnx_pol = controllers["onnx_float32"]
    obs_list = list(obs[:256])
    times = {
        "c_float64_O2": c_step_time(spec, folder / "c", readings, False, repeats),
        "c_float32_O2": c_step_time(spec, folder / "c", readings, True, repeats),
        "numpy_float64": time_loop(numpy_pol.step, list(readings), steps, repeats),
        "onnxruntime_float32": time_loop(onnx_pol.step, list(readings), steps, repeats),
        "sb3_predict": time_loop(lambda o: agent.predict(o, deterministic=True), obs_list, steps, repeats),
    }
    mem = memory(spec, folder)
    mem["sb3_model_zip_bytes"] = loaded.source.model.stat().st_size
    return {
        "net_arch": net,
        "activation": spec.layers[0].activation,
        "trained_frames": train_frames,
        "flops_per_step": spec.flops(),
        "step_time_us": {k: round(v, 4) for k, v in times.items()},
        "fraction_of_control_period": {k: round(v / CONTROL_PERIOD_US, 6) for k, v in times.items()},
        "speedup_vs_sb3_predict": {k: round(times["sb3_predict"] / v, 1) for k, v in times.items()},
        "memory": mem,
        "max_action_error_fraction_of_range": {k: float(f"{v:.3g}") for k, v in errors.items()},
        "equivalence_steps": int(obs.shape[0]),
        "closed_loop_c_float64": {
            "seeds": seeds,
            "p_dis_sb3_w": loop.p_dis_sb3.round(6).tolist(),
            "p_dis_c_w": loop.p_dis_exported.round(6).tolist(),
            "ratio": round(loop.ratio, 8),
        },
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--nets", nargs="+", default=["64,64", "256,256"], help="hidden widths, e.g. 64,64 256,256")
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--steps", type=int, default=2000, help="Python-side calls per timed run")
    parser.add_argument("--train-frames", type=int, default=65536, help="frames to train the first net (0: untrained)")
    parser.add_argument("--json", action="store_true", help="print the result as JSON")
    args = parser.parse_args()
    if c_compiler() is None:
        raise SystemExit("bench_export needs a C compiler (cc)")
    torch.set_num_threads(1)
    run = start("export")
    results = []
    with tempfile.TemporaryDirectory() as tmp:
        for i, text in enumerate(args.nets):
            net = [int(w) for w in text.split(",")]
            results.append(bench_net(net, Path(tmp), args.train_frames if i == 0 else 0, args.repeats, args.steps))
            r = results[-1]
            print(
                f"{net}: "
                + ", ".join(f"{k} {v:.2f} us" for k, v in r["step_time_us"].items())
                + f"; closed loop ratio {r['closed_loop_c_float64']['ratio']:.6f}"
            )
    result = {
        "control_period_us": CONTROL_PERIOD_US,
        "env_id": ENV_ID,
        "targets": {"64x64_fraction_max": 0.01, "256x256_fraction_max": 0.10},
        "nets": results,
    }
    path = write(run, result)
    if args.json:
        print(json.dumps(result, indent=1))
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
