"""Checks of an exported controller against the SB3 policy it came from: on recorded
observations and in closed loop on the simulator.

An exported controller takes the rig's readings in SI units; the simulator gives scaled
observations. :func:`readings_from_obs` undoes the env's scaling (``r = y * scale``, and
``r = 80 Hz * exp(y * ln 10)`` for the frequency entry), so the controller reads what the
rig's sensors would have read (an entry clipped by the env reads as its bound, which the
controller clips to the same value). :class:`ExportedAgent` puts any controller with
``step``/``reset`` (:class:`~.runner.NumpyPolicy`, :class:`~.c_runtime.CPolicy`,
:class:`~.onnx_graph.OnnxPolicy`) behind the agents' ``predict``, so the project's rollouts
drive the env with it; :func:`closed_loop` runs it and the SB3 policy from the same seeds.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ...envs.make import make_env, make_vec
from ...envs.rollout import episode_steps, run_episodes
from ...envs.scenario import Scenario
from ...envs.spaces import FREQUENCY_REF
from ..base import Agent, episode_mask
from ..sb3_loader import SB3ModelAgent
from .policy import PolicySpec


def readings_from_obs(obs: np.ndarray, scale: np.ndarray, log_entry: np.ndarray) -> np.ndarray:
    """The readings (SI units, float64) that the env's scaled observations ``obs`` stand for."""
    y = np.asarray(obs, dtype=np.float64)
    r = y * scale
    if log_entry.any():
        r[..., log_entry] = FREQUENCY_REF * np.exp(y[..., log_entry] * scale[log_entry])
    return r


class ExportedAgent(Agent):
    """An exported controller (``batch`` rows) behind the agents' ``predict``: observations to
    readings, one controller step, its normalized action (float32).

    Args:
        controller: a NumpyPolicy, CPolicy or OnnxPolicy built with one row per env copy.
        spec: the exported policy (layout and scales).
        scale: the divisors the env used (default the spec's; the episode's for ``obs_range="adaptive"``).
    """

    name = "exported"

    def __init__(self, controller: Any, spec: PolicySpec, scale: np.ndarray | None = None) -> None:
        self.controller = controller
        self.spec = "exported"
        self.scale = spec.scale if scale is None else np.asarray(scale, dtype=np.float64)
        self.log_entry = spec.log_entry
        #: every step's flags (rows stacked), for the checks
        self.flag_history: list[np.ndarray] = []

    def predict(
        self, observation: Any, state: Any = None, episode_start: Any = None, deterministic: bool = False
    ) -> tuple[np.ndarray, Any]:
        obs = np.asarray(observation, dtype=np.float64)
        single = obs.ndim == 1
        obs = obs.reshape(-1, obs.shape[-1])
        start = episode_mask(episode_start, obs.shape[0])
        if start.any():
            self.controller.reset(start)
        _, flags = self.controller.step(readings_from_obs(obs, self.scale, self.log_entry))
        self.flag_history.append(np.atleast_1d(np.asarray(flags)).copy())
        actions = np.asarray(self.controller.action, dtype=np.float32).reshape(-1, 1)
        return (actions[0] if single else actions), None


def record_episode(agent: Agent, scenario: Scenario, steps: int, seed: int = 1) -> np.ndarray:
    """The raw env observations of one episode of ``scenario`` driven by ``agent``
    (deterministic), shape ``(steps, obs_size)``, the first at reset."""
    env = make_env(scenario)
    try:
        obs, _ = env.reset(seed=seed)
        seq = [obs]
        state = None
        for t in range(steps - 1):
            action, state = agent.predict(obs, state, np.array([t == 0]), deterministic=True)
            obs, *_ = env.step(action)
            seq.append(obs)
    finally:
        env.close()
    return np.asarray(seq)


def exported_actions(controller: Any, spec: PolicySpec, obs: np.ndarray, scale: np.ndarray) -> np.ndarray:
    """The normalized actions of a one-row ``controller`` along one episode of raw env
    observations ``obs`` scaled by ``scale`` (reset first; an adaptive policy gets the scales)."""
    controller.reset()
    if spec.obs_range == "adaptive":
        if hasattr(controller, "set_scale"):  # ONNX: the scale input
            controller.set_scale(scale)
        elif controller.set_reference(float(scale[0]), float(scale[1] / scale[0])) not in (None, 0):
            raise ValueError("the controller refused the adaptive scales")
    out = []
    for r in readings_from_obs(obs, scale, spec.log_entry):
        controller.step(r)
        out.append(float(np.asarray(controller.action).reshape(-1)[0]))
    return np.asarray(out)


def max_action_error(
    model: Any, vecnormalize: Any, spec: PolicySpec, controller: Any, episodes: list[tuple[Scenario, np.ndarray]]
) -> float:
    """The largest difference between the controller's actions and the float64 SB3 policy's
    (:func:`~.policy.sb3_reference_actions`) over recorded ``(scenario, observations)``
    episodes, as a fraction of the action range (2)."""
    from ...envs.spaces import obs_scales
    from .policy import sb3_reference_actions

    err = 0.0
    for sc, obs in episodes:
        scale = obs_scales(sc.params, sc.full_state, sc.obs_frequency, sc.obs_range)
        ref = sb3_reference_actions(model, vecnormalize, obs, spec.frame_stack)
        err = max(err, float(np.max(np.abs(exported_actions(controller, spec, obs, scale) - ref))) / 2.0)
    return err


@dataclass
class ClosedLoop:
    """Steady-state contact dissipation (W) per episode of the SB3 policy and the controller."""

    p_dis_sb3: np.ndarray
    p_dis_exported: np.ndarray

    @property
    def ratio(self) -> float:
        """Mean exported P_dis over mean SB3 P_dis."""
        return float(np.mean(self.p_dis_exported) / np.mean(self.p_dis_sb3))


def closed_loop(
    agent: ExportedAgent,
    model: Any,
    vecnormalize: Any,
    scenario: Scenario,
    seeds: list[int],
    frame_stack: int = 1,
    duration: float = 0.25,
    transient: float = 0.05,
) -> ClosedLoop:
    """Run the SB3 policy (``predict(deterministic=True)`` with its statistics, as the
    evaluation does) and ``agent`` (one controller row per seed) on ``scenario`` from the same
    seeds, ``duration`` s each with ``transient`` s unmeasured."""
    scenario = scenario.replace(episode_duration=max(duration, scenario.episode_duration))
    steps, skip = episode_steps(duration, transient, scenario.control_rate)
    sb3 = SB3ModelAgent(model, vecnormalize, frame_stack=frame_stack)

    def run(a: Agent) -> np.ndarray:
        venv = make_vec(scenario, len(seeds))
        try:
            res = run_episodes(venv, lambda o, s, e: a.predict(o, s, e, deterministic=True), steps, skip, seeds)
        finally:
            venv.close()
        return res.p_dis

    return ClosedLoop(p_dis_sb3=run(sb3), p_dis_exported=run(agent))


def controller_for(fmt: str, folder: str | Path, spec: PolicySpec, batch: int, name: str = "fg_policy") -> Any:
    """The controller of the artefact of format ``fmt`` written in ``folder`` with ``batch``
    rows: the NumPy runner (float64), the C file compiled with the system compiler (float64,
    into a temporary folder), or ``policy.onnx`` in onnxruntime (float32)."""
    folder = Path(folder)
    if fmt == "numpy":
        from .runner import NumpyPolicy

        return NumpyPolicy.load(folder / "policy.npz", batch=batch)
    if fmt == "c":
        import tempfile

        from .c_runtime import CPolicy, compile_shared

        build = Path(tempfile.mkdtemp(prefix="frictiongym-export-"))
        lib = compile_shared(folder / f"{name}.c", build / f"lib{name}.so")
        return CPolicy(lib, name, spec.n_obs, batch=batch)
    if fmt == "onnx":
        from .onnx_graph import OnnxPolicy

        return OnnxPolicy(folder / "policy.onnx", batch=batch)
    raise ValueError(f"no controller for the format {fmt!r}")


def check_artefact(
    fmt: str,
    folder: str | Path,
    loaded: Any,
    spec: PolicySpec,
    scenario: Scenario | None = None,
    seeds: list[int] | None = None,
    duration: float = 0.5,
    transient: float = 0.1,
    name: str = "fg_policy",
) -> ClosedLoop:
    """The closed-loop check of a written artefact against the run's SB3 policy on ``scenario``
    (default: the run's own, which must not randomize the tone for an adaptive policy), with
    the SB3 policy's observation options applied (:func:`closed_loop`)."""
    from ...envs.spaces import obs_scales

    sc = loaded.scenario if scenario is None else scenario.replace(**loaded.scenario.observation_options())
    if spec.obs_range == "adaptive" and sc.is_randomized:
        raise ValueError(
            f"the closed-loop check of an obs_range='adaptive' policy needs a scenario with a fixed tone "
            f"({sc.label} is randomized per episode); pass --scenario FILE"
        )
    p = sc.params
    if (p.u_min, p.u_max) != (spec.u_min, spec.u_max):
        raise ValueError(
            f"the policy commands [{spec.u_min:g}, {spec.u_max:g}] {spec.command_unit}; {sc.label} has the command "
            f"range [{p.u_min:g}, {p.u_max:g}] (another actuator): check it on a scenario of its own actuator"
        )
    seeds = list(seeds or [1, 2, 3, 4])
    controller = controller_for(fmt, folder, spec, len(seeds), name)
    scale = obs_scales(sc.params, sc.full_state, sc.obs_frequency, sc.obs_range)
    if spec.obs_range == "adaptive":
        if hasattr(controller, "set_scale"):
            controller.set_scale(scale)
        else:
            controller.set_reference(float(scale[0]), float(scale[1] / scale[0]))
    agent = ExportedAgent(controller, spec, scale=scale)
    return closed_loop(agent, loaded.model, loaded.vecnormalize, sc, seeds, spec.frame_stack, duration, transient)


__all__ = [
    "ClosedLoop",
    "check_artefact",
    "controller_for",
    "ExportedAgent",
    "closed_loop",
    "exported_actions",
    "max_action_error",
    "readings_from_obs",
    "record_episode",
]
