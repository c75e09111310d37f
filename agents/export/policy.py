"""What an exported policy is: every number that maps the rig's readings to the command.

A :class:`PolicySpec` is extracted from an SB3 model and its VecNormalize statistics in memory
(:func:`spec_from_sb3`) and is the one source of the three formats (NumPy ``.npz``, C99,
ONNX); the per-step semantics are those of :mod:`.runner` (its module docstring is the
definition). The deterministic actor of every policy ``frictiongym train`` makes exports, over
a flat Box observation, with or without frame stacking:

========================= ====================================================================
policy                    deterministic action
========================= ====================================================================
PPO, A2C (MlpPolicy)      ``action_net(policy_net(x))``: the Gaussian's mean, clipped to [-1, 1]
SAC (MlpPolicy)           ``tanh(mu(latent_pi(x)))``: the squashed Gaussian's mode
TD3, DDPG (MlpPolicy)     ``mu(x)`` (its last layer a tanh)
RecurrentPPO (ppo_lstm)   ``action_net(policy_net(h))`` with ``h`` the one-layer LSTM's output,
                          its ``(h, c)`` carried from step to step (zeros at reset)
========================= ====================================================================

Refused with a one-line ValueError naming what is unsupported: gSDE (``use_sde``) actors, a
features extractor other than ``FlattenExtractor``, an LSTM of more than one layer or shared
with the critic's features in another way than SB3's default, an activation not in
:data:`ACTIVATIONS`.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ...envs.scenario import Scenario
from ...envs.spaces import FREQUENCY_NAME, FREQUENCY_REF, OBS_BOUND, obs_names, obs_scales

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
class Lstm:
    """A one-layer LSTM as torch's ``nn.LSTM`` (gates in the order i, f, g, o): ``weight_ih``
    (4H, in), ``weight_hh`` (4H, H), ``bias_ih`` and ``bias_hh`` (4H,), float64."""

    weight_ih: np.ndarray
    weight_hh: np.ndarray
    bias_ih: np.ndarray
    bias_hh: np.ndarray

    @property
    def hidden(self) -> int:
        return int(self.weight_hh.shape[1])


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
    #: the actor: hidden layers, then the action layer (``identity``; ``tanh`` for SAC and TD3)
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
    #: the recurrent layer before ``layers`` (RecurrentPPO), None for feed-forward policies
    lstm: Lstm | None = None
    #: the policy family: "actor_critic", "sac", "td3" or "recurrent"
    kind: str = "actor_critic"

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
        n = 6 * self.n_obs  # this step's frame: scale, clip, normalize, clip
        if self.lstm is not None:
            four_h, inp = self.lstm.weight_ih.shape
            n += 2 * four_h * (inp + self.lstm.hidden) + 2 * four_h + 6 * self.lstm.hidden
        for d in self.layers:
            out, inp = d.weight.shape
            n += 2 * out * inp + out + (out if d.activation != "identity" else 0)
        return n + 6

    def parameter_count(self) -> int:
        lstm = self.lstm
        extra = 0 if lstm is None else lstm.weight_ih.size + lstm.weight_hh.size + lstm.bias_ih.size + lstm.bias_hh.size
        return int(sum(d.weight.size + d.bias.size for d in self.layers) + extra)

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
        if self.lstm is not None:
            out["lstm_wih"] = self.lstm.weight_ih
            out["lstm_whh"] = self.lstm.weight_hh
            out["lstm_bih"] = self.lstm.bias_ih
            out["lstm_bhh"] = self.lstm.bias_hh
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
            "kind": self.kind,
            "lstm_hidden": None if self.lstm is None else self.lstm.hidden,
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
        return dataclasses.replace(self, safe_command=float(command))


# ---------------------------------------------------------------------------- SB3
def policy_kind(model: Any) -> str:
    """``"actor_critic"``, ``"sac"``, ``"td3"`` or ``"recurrent"`` for an exportable SB3 model;
    ValueError naming what is unsupported otherwise (module docstring)."""
    policy: Any = getattr(model, "policy", None)
    cls, algo = type(policy).__name__, type(model).__name__
    actor: Any = getattr(policy, "actor", None)
    if hasattr(policy, "lstm_actor"):
        kind = "recurrent"
        lstm = policy.lstm_actor
        if lstm.num_layers != 1 or getattr(lstm, "bidirectional", False) or getattr(lstm, "proj_size", 0):
            raise ValueError(
                f"exporting a {algo} policy with an LSTM of {lstm.num_layers} layers is not supported (only n_lstm_layers=1)"
            )
        if getattr(policy, "shared_lstm", False):
            raise ValueError(f"exporting a {algo} policy with shared_lstm=True is not supported")
    elif hasattr(policy, "mlp_extractor") and hasattr(policy, "action_net"):
        kind = "actor_critic"
    elif actor is not None and hasattr(actor, "latent_pi") and hasattr(actor, "mu"):
        kind = "sac"
        if getattr(actor, "use_sde", False):
            raise ValueError(f"exporting a {algo} policy with use_sde=True (gSDE) is not supported")
    elif actor is not None and hasattr(actor, "mu"):
        kind = "td3"
    else:
        raise ValueError(
            f"exporting a {algo} policy ({cls}) is not supported: only the MlpPolicy actors of PPO, A2C, SAC, "
            "TD3/DDPG and RecurrentPPO export"
        )
    if kind in ("actor_critic", "recurrent") and getattr(policy, "squash_output", False):
        raise ValueError(f"exporting a {algo} policy with squash_output=True (gSDE) is not supported")
    if kind in ("actor_critic", "recurrent"):
        extractor = getattr(policy, "pi_features_extractor", policy.features_extractor)
    else:
        extractor = actor.features_extractor
    if type(extractor).__name__ != "FlattenExtractor":
        raise ValueError(
            f"exporting a {algo} policy with the features extractor {type(extractor).__name__} is not supported "
            "(only FlattenExtractor)"
        )
    return kind


def _sequential(modules: Any, where: str) -> list[Dense]:
    """Dense layers of a sequence of ``nn.Linear`` and activation modules."""
    import torch

    layers: list[Dense] = []
    pending: tuple[np.ndarray, np.ndarray] | None = None
    for module in modules:
        name = type(module).__name__
        if isinstance(module, torch.nn.Linear):
            if pending is not None:  # two Linear in a row: the first has no activation
                layers.append(Dense(*pending, "identity"))
            pending = (_f64(module.weight), _f64(module.bias))
        elif name in ACTIVATIONS:
            if pending is None:
                raise ValueError(f"exporting: an activation {name} without a dense layer before it in {where}")
            alpha = float(getattr(module, "negative_slope", getattr(module, "alpha", 0.0)))
            layers.append(Dense(*pending, ACTIVATIONS[name], alpha))
            pending = None
        else:
            raise ValueError(
                f"exporting: the layer {name} of {where} is not supported (dense layers with {', '.join(ACTIVATIONS)})"
            )
    if pending is not None:
        layers.append(Dense(*pending, "identity"))
    return layers


def _head(module: Any, activation: str, where: str) -> Dense:
    import torch

    if not isinstance(module, torch.nn.Linear) or module.out_features != 1:
        raise ValueError(f"exporting: the action head {where} ({type(module).__name__}) is not one dense output")
    return Dense(_f64(module.weight), _f64(module.bias), activation)


def _layers(policy: Any, kind: str) -> tuple[Dense, ...]:
    """The actor's dense layers, the action layer last (module docstring)."""
    if kind in ("actor_critic", "recurrent"):
        return (
            *_sequential(policy.mlp_extractor.policy_net, "policy_net"),
            _head(policy.action_net, "identity", "action_net"),
        )
    if kind == "sac":
        return (*_sequential(policy.actor.latent_pi, "latent_pi"), _head(policy.actor.mu, "tanh", "mu"))
    layers = _sequential(policy.actor.mu, "mu")
    if layers[-1].weight.shape[0] != 1:
        raise ValueError("exporting: the last layer of the actor's mu is not one output")
    return tuple(layers)


def _lstm(policy: Any) -> Lstm:
    lstm = policy.lstm_actor
    return Lstm(_f64(lstm.weight_ih_l0), _f64(lstm.weight_hh_l0), _f64(lstm.bias_ih_l0), _f64(lstm.bias_hh_l0))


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
    kind = policy_kind(model)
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
    layers = _layers(model.policy, kind)
    lstm = _lstm(model.policy) if kind == "recurrent" else None
    takes = lstm.weight_ih.shape[1] if lstm is not None else layers[0].weight.shape[1]
    if takes != width:
        raise ValueError(f"exporting: the actor takes {takes} inputs, the model observes {width}")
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
        lstm=lstm,
        kind=kind,
    )
    return spec if safe_command is None else spec.with_safe_command(safe_command)


def sb3_reference_actions(model: Any, vecnormalize: Any, episode_obs: np.ndarray, frame_stack: int = 1) -> np.ndarray:
    """The SB3 policy's own deterministic actions in float64 along one episode of raw env
    observations (shape ``(steps, n_obs)``, the first at reset): VecNormalize's formula in
    float64, the frames stacked as ``VecFrameStack`` does (zeros before the first), then the
    policy's own modules converted with ``.double()`` (a deep copy; the model is left as it
    is) composed as its deterministic ``predict`` composes them (module docstring; the LSTM
    run step by step from zero state), clipped to [-1, 1] as ``predict`` does for a Box space."""
    import copy

    import torch

    kind = policy_kind(model)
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
        if kind == "sac":
            actor = policy.actor
            actions = torch.tanh(actor.mu(actor.latent_pi(actor.features_extractor(x))))
        elif kind == "td3":
            actions = policy.actor.mu(policy.actor.features_extractor(x))
        else:
            features = policy.pi_features_extractor(x)
            if kind == "recurrent":
                lstm = policy.lstm_actor
                state = (torch.zeros(1, 1, lstm.hidden_size, dtype=torch.float64),) * 2
                outs = []
                for t in range(steps):
                    out, state = lstm(features[t].reshape(1, 1, -1), state)
                    outs.append(out.reshape(1, -1))
                features = torch.cat(outs)
            actions = policy.action_net(policy.mlp_extractor.forward_actor(features))
    return np.clip(actions.numpy()[:, 0], -1.0, 1.0)


__all__ = ["ACTIVATIONS", "Dense", "Lstm", "PolicySpec", "policy_kind", "sb3_reference_actions", "spec_from_sb3"]
