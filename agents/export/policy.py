"""What an exported policy is: every number that maps the rig's readings to the command.

A :class:`PolicySpec` is extracted from an SB3 model and its VecNormalize statistics in memory
(:func:`spec_from_sb3`) and is the one source of the three formats (NumPy ``.npz``, C99,
ONNX); the per-step semantics are those of :mod:`.runner` (its module docstring is the
definition). Supported: the actor of SB3's ``ActorCriticPolicy`` (PPO and A2C with
``MlpPolicy``: ``mlp_extractor.policy_net`` then ``action_net``, the deterministic action
being the Gaussian's mean) with the activations of :data:`ACTIVATIONS`, over a flat Box
observation, with or without frame stacking. Refused with a one-line ValueError naming
what is unsupported: SAC and TD3 (squashed actors), RecurrentPPO (an LSTM state), a
state-dependent exploration policy with ``squash_output``, a features extractor other than
``FlattenExtractor`` and an activation not listed.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from frictiongym.envs.scenario import Scenario
from frictiongym.envs.spaces import FREQUENCY_NAME, FREQUENCY_REF, OBS_BOUND, obs_names, obs_scales

#: torch activation class name -> exported name (see :func:`.runner.activate`).
ACTIVATIONS = {
    "Tanh": "tanh",
    "ReLU": "relu",
    "ELU": "elu",
    "LeakyReLU": "leaky_relu",
    "Sigmoid": "sigmoid",
    "Identity": "identity",
}

#: SI unit of each reading (the input of the exported step).
READING_UNITS = {
    "x": "m",
    "v": "m/s",
    "a": "m/s^2",
    "f_exc": "N",
    "f_n": "N",
    "sin_phase": "1",
    "cos_phase": "1",
    "z": "m",
    "f_fric": "N",
    FREQUENCY_NAME: "Hz",
}

#: What each reading is, for the headers of the artefacts.
READING_DESCRIPTIONS = {
    "x": "relative displacement",
    "v": "relative velocity",
    "a": "relative acceleration",
    "f_exc": "measured excitation force",
    "f_n": "normal force on the pads (contact force, >= 0)",
    "sin_phase": "sin of the excitation phase (0 without a tone)",
    "cos_phase": "cos of the excitation phase (0 without a tone)",
    "z": "bristle deflection (full state only)",
    "f_fric": "friction force (full state only)",
    FREQUENCY_NAME: "excitation frequency (the entry is log10(f / 80 Hz))",
}


@dataclass(frozen=True)
class Dense:
    """One dense layer ``y = act(W x + b)``: ``weight`` (out, in) and ``bias`` (out,) as float64
    (the float32 weights of the model, exactly)."""

    weight: np.ndarray
    bias: np.ndarray
    activation: str
    #: the slope of leaky_relu or the scale of elu (0 for the others)
    alpha: float = 0.0


@dataclass(frozen=True)
class PolicySpec:
    """The exported policy (see the module docstring and :mod:`.runner` for one step)."""

    #: the reading of each entry, in the order of the env's observation
    names: tuple[str, ...]
    #: the divisor of each reading (float64): the fixed scales, or the adaptive ones of the run's nominal tone
    scale: np.ndarray
    #: ``"fixed"`` or ``"adaptive"`` (then the scales of x, v, a are runtime parameters)
    obs_range: str
    #: VecNormalize's mean of each entry (0 without normalization)
    obs_mean: np.ndarray
    #: ``sqrt(var + epsilon)`` of each entry (1 without normalization)
    obs_std: np.ndarray
    #: VecNormalize's ``clip_obs`` (None without normalization)
    obs_clip: float | None
    #: frames stacked by the run (1: none)
    frame_stack: int
    #: the actor: hidden layers, then the action layer (activation ``identity``)
    layers: tuple[Dense, ...]
    #: the command range (V for the piezo preset, N for the ideal one)
    u_min: float
    u_max: float
    #: the command of a faulty step (default: the middle of the range)
    safe_command: float
    #: "V" or "N"
    command_unit: str
    #: provenance and description (JSON-able): run, commit, scenario, hyperparameters ...
    metadata: dict[str, Any] = field(default_factory=dict)

    @property
    def n_obs(self) -> int:
        """Readings per step."""
        return len(self.names)

    @property
    def units(self) -> tuple[str, ...]:
        return tuple(READING_UNITS[n] for n in self.names)

    @property
    def log_entry(self) -> np.ndarray:
        """True for the frequency entry (``ln(r / f_ref) / scale``)."""
        return np.array([n == FREQUENCY_NAME for n in self.names])

    @property
    def net_arch(self) -> list[int]:
        """The hidden layer widths."""
        return [int(d.weight.shape[0]) for d in self.layers[:-1]]

    def flops(self) -> int:
        """Floating-point operations per step (a multiply-add counted as 2; activations as 1 each)."""
        n = 2 * self.frame_stack * self.n_obs * 3  # scale, clip and normalize
        for d in self.layers:
            out, inp = d.weight.shape
            n += 2 * out * inp + out + (out if d.activation != "identity" else 0)
        return n + 6

    def parameter_count(self) -> int:
        return int(sum(d.weight.size + d.bias.size for d in self.layers))

    def arrays(self) -> dict[str, np.ndarray]:
        """The numeric arrays of the ``.npz`` format."""
        out: dict[str, np.ndarray] = {
            "scale": self.scale,
            "log_entry": self.log_entry,
            "obs_mean": self.obs_mean,
            "obs_std": self.obs_std,
        }
        for i, d in enumerate(self.layers):
            out[f"w{i}"] = d.weight
            out[f"b{i}"] = d.bias
        return out

    def meta(self) -> dict[str, Any]:
        """The JSON metadata of the ``.npz`` and ONNX formats (everything but the arrays)."""
        return {
            "format_version": 1,
            "obs_names": list(self.names),
            "obs_units": list(self.units),
            "obs_range": self.obs_range,
            "obs_bound": OBS_BOUND,
            "log_ref": FREQUENCY_REF,
            "obs_clip": self.obs_clip,
            "frame_stack": self.frame_stack,
            "layers": [
                {"activation": d.activation, "alpha": d.alpha, "shape": list(d.weight.shape)} for d in self.layers
            ],
            "u_min": self.u_min,
            "u_max": self.u_max,
            "safe_command": self.safe_command,
            "command_unit": self.command_unit,
            "flags": {"fault": 1, "clipped": 2, "saturated": 4},
            "provenance": self.metadata,
        }

    def with_safe_command(self, command: float) -> PolicySpec:
        """A copy with another safe command (V or N, within the command range)."""
        if not (math.isfinite(command) and self.u_min <= command <= self.u_max):
            raise ValueError(
                f"the safe command must lie in the command range [{self.u_min:g}, {self.u_max:g}] {self.command_unit}, got {command!r}"
            )
        return _replace(self, safe_command=float(command))


def _replace(spec: PolicySpec, **changes: Any) -> PolicySpec:
    import dataclasses

    return dataclasses.replace(spec, **changes)


# ---------------------------------------------------------------------------- SB3
def _refuse_algorithm(model: Any) -> None:
    """ValueError naming what is unsupported unless ``model``'s policy is an MLP ActorCriticPolicy."""
    policy = getattr(model, "policy", None)
    cls = type(policy).__name__
    algo = type(model).__name__
    if "Recurrent" in cls or hasattr(policy, "lstm_actor"):
        raise ValueError(
            f"exporting a {algo} policy ({cls}, an LSTM) is not supported yet: only feed-forward PPO/A2C "
            "MlpPolicy actors (with or without frame_stack) export"
        )
    if algo in ("SAC", "TD3", "DDPG") or not hasattr(policy, "mlp_extractor") or not hasattr(policy, "action_net"):
        raise ValueError(
            f"exporting a {algo} policy ({cls}) is not supported: only PPO/A2C MlpPolicy actors "
            "(ActorCriticPolicy: mlp_extractor.policy_net + action_net) export"
        )
    if getattr(policy, "squash_output", False):
        raise ValueError(f"exporting a {algo} policy with squash_output=True (gSDE) is not supported")
    extractor = type(getattr(policy, "pi_features_extractor", policy.features_extractor)).__name__
    if extractor != "FlattenExtractor":
        raise ValueError(
            f"exporting a {algo} policy with the features extractor {extractor} is not supported (only FlattenExtractor)"
        )


def _dense_layers(policy: Any) -> tuple[Dense, ...]:
    import torch

    layers: list[Dense] = []
    pending: tuple[np.ndarray, np.ndarray] | None = None
    for module in policy.mlp_extractor.policy_net:
        name = type(module).__name__
        if isinstance(module, torch.nn.Linear):
            if pending is not None:  # two Linear in a row: the first has no activation
                layers.append(Dense(*pending, "identity"))
            pending = (_f64(module.weight), _f64(module.bias))
        elif name in ACTIVATIONS:
            if pending is None:
                raise ValueError(f"exporting: an activation {name} without a dense layer before it is not supported")
            alpha = float(getattr(module, "negative_slope", getattr(module, "alpha", 0.0)))
            layers.append(Dense(*pending, ACTIVATIONS[name], alpha))
            pending = None
        else:
            raise ValueError(
                f"exporting: the layer {name} of the policy network is not supported "
                f"(dense layers with {', '.join(ACTIVATIONS)})"
            )
    if pending is not None:
        layers.append(Dense(*pending, "identity"))
    head = policy.action_net
    if not isinstance(head, torch.nn.Linear) or head.out_features != 1:
        raise ValueError(f"exporting: the action head {type(head).__name__} is not one dense output")
    layers.append(Dense(_f64(head.weight), _f64(head.bias), "identity"))
    return tuple(layers)


def _f64(t: Any) -> np.ndarray:
    return t.detach().cpu().double().numpy().copy()


def spec_from_sb3(
    model: Any,
    vecnormalize: Any,
    scenario: Scenario,
    frame_stack: int = 1,
    metadata: dict[str, Any] | None = None,
    safe_command: float | None = None,
) -> PolicySpec:
    """The :class:`PolicySpec` of an SB3 model trained on ``scenario`` (its observation options
    give the layout and the scales), with its frozen ``VecNormalize`` (or None) and
    ``frame_stack``. ValueError naming what is unsupported (module docstring)."""
    _refuse_algorithm(model)
    names = obs_names(scenario.full_state, scenario.obs_frequency)
    n = len(names)
    width = int(model.observation_space.shape[0])
    if width != n * frame_stack:
        raise ValueError(
            f"exporting: the model observes {width} entries but the scenario gives {n} x {frame_stack} stacked frames"
        )
    scale = obs_scales(scenario.params, scenario.full_state, scenario.obs_frequency, scenario.obs_range)
    if vecnormalize is not None and getattr(vecnormalize, "norm_obs", True):
        rms = vecnormalize.obs_rms
        mean = np.asarray(rms.mean, dtype=np.float64).reshape(-1)
        std = np.sqrt(np.asarray(rms.var, dtype=np.float64).reshape(-1) + float(vecnormalize.epsilon))
        clip: float | None = float(vecnormalize.clip_obs)
        if mean.shape != (n,):
            raise ValueError(f"exporting: the statistics are for {mean.shape[0]} entries, the scenario gives {n}")
    else:
        mean, std, clip = np.zeros(n), np.ones(n), None
    p = scenario.params
    layers = _dense_layers(model.policy)
    if layers[0].weight.shape[1] != width:
        raise ValueError(
            f"exporting: the first layer takes {layers[0].weight.shape[1]} inputs, the model observes {width}"
        )
    spec = PolicySpec(
        names=names,
        scale=np.asarray(scale, dtype=np.float64),
        obs_range=scenario.obs_range,
        obs_mean=mean,
        obs_std=std,
        obs_clip=clip,
        frame_stack=int(frame_stack),
        layers=layers,
        u_min=float(p.u_min),
        u_max=float(p.u_max),
        safe_command=0.5 * (float(p.u_min) + float(p.u_max)),
        command_unit="V" if p.actuator == "piezo" else "N",
        metadata=dict(metadata or {}),
    )
    return spec if safe_command is None else spec.with_safe_command(safe_command)


def sb3_reference_actions(model: Any, vecnormalize: Any, episode_obs: np.ndarray, frame_stack: int = 1) -> np.ndarray:
    """The SB3 policy's own deterministic actions in float64 along one episode of raw env
    observations (shape ``(steps, n_obs)``, the first at reset): VecNormalize's formula in
    float64, the frames stacked as ``VecFrameStack`` does (zeros before the first), then the
    policy's modules converted with ``.double()`` (a deep copy; the model is left as it is),
    the Gaussian's mean, clipped to [-1, 1] as ``predict`` does for a Box space."""
    import copy

    import torch

    obs = np.asarray(episode_obs, dtype=np.float64)
    if vecnormalize is not None and getattr(vecnormalize, "norm_obs", True):
        rms = vecnormalize.obs_rms
        mean, var = np.asarray(rms.mean, dtype=np.float64), np.asarray(rms.var, dtype=np.float64)
        obs = np.clip((obs - mean) / np.sqrt(var + vecnormalize.epsilon), -vecnormalize.clip_obs, vecnormalize.clip_obs)
    steps, n = obs.shape
    padded = np.concatenate([np.zeros((frame_stack - 1, n)), obs])
    stacked = np.stack([padded[t : t + frame_stack].reshape(-1) for t in range(steps)])
    policy = copy.deepcopy(model.policy).double()
    with torch.no_grad():
        x = torch.as_tensor(stacked, dtype=torch.float64)
        features = policy.pi_features_extractor(x) if hasattr(policy, "pi_features_extractor") else x
        latent = policy.mlp_extractor.forward_actor(features)
        actions = policy.action_net(latent).numpy()[:, 0]
    return np.clip(actions, -1.0, 1.0)


__all__ = ["ACTIVATIONS", "Dense", "PolicySpec", "sb3_reference_actions", "spec_from_sb3"]
