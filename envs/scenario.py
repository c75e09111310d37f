"""The scenario: the one object that defines an experiment on the damper, end to end.

A :class:`Scenario` is frozen, hashable and serializable (:meth:`Scenario.to_dict` /
:meth:`Scenario.from_dict`, YAML or JSON files through :meth:`Scenario.from_file`). It holds
the physics (a preset and the :class:`~frictiongym.envs.core.params.DamperParams` fields that
differ from it), the control rate, the episode length, the observation and reward options and
the per-episode randomization ranges. The single env, the vector env, the stable-baselines3
adapter, baseline tuning, evaluation, training and ``compare`` are all built from it, so the
same keywords give the same physics whichever way they arrive: ``gym.make`` and
``gym.make_vec`` keywords, ``reset(options=...)``, the CLI's ``--env-kwargs``, a scenario file.
Every one of them builds the scenario through :func:`scenario_from_kwargs`, with one spelling per
field: the DamperParams fields go in ``params`` (``params={"frequency": 100.0}``; the old
top-level ``frequency=``, ``amplitude=`` and ``friction_model=`` warn for one release,
:data:`DEPRECATED_KWARGS`). The scenario builds no env: :mod:`.make` builds the envs from it.

Every path that builds physics goes through :func:`derive_params` (preset defaults, then the
overrides, then the step size fitted to the control rate). ``sigma1`` left unset is derived
from ``sigma0`` and ``mass`` on every path (Eq. 5 bristle damping ratio 1/2, see
:func:`~frictiongym.envs.core.params.default_sigma1`), also when a reset option changes the
mass.

Admissible values (checked at construction, ``ValueError``/``TypeError`` naming the field):

| field | meaning (unit) | admissible |
|---|---|---|
| preset | ``"paper"`` or ``"ideal"`` | one of the two |
| overrides | DamperParams fields (SI) | see ``DamperParams`` |
| control_rate | actuator update rate (Hz) | [1, 1/dt] (at most one substep) |
| episode_duration | episode length (s) | (0, 3600], >= one control step |
| reward_normalization | ``"none"``, ``"analytic"`` or ``"viscous"`` | one of the three |
| full_state | add z and F_f to the observation | bool |
| obs_noise | sensor noise std (scaled units) | [0, 10] |
| obs_range | observation scales: ``"fixed"`` or ``"adaptive"`` | one of the two (tone only for adaptive) |
| obs_frequency | add the excitation frequency to the observation | bool (tone only) |
| start | ``"rest"`` or ``"random"`` | one of the two |
| randomize | per-episode uniform ranges | keys frequency, amplitude, mu_c |
| randomize_log | draw the randomized frequency log-uniformly | bool (needs randomize frequency) |
| randomize_resonance | share of episodes drawn in the resonance band | [0, 1] (needs randomize frequency) |
| excitation | the force family (``kind`` + fields) | see :mod:`.excitation` |

``excitation`` defaults to the single tone of the physics (``frequency``, ``amplitude``, the
phase drawn per episode), which leaves every key and trajectory as before. Any other family
(a dict ``{"kind": "band", ...}`` or a spec of :mod:`.excitation`) replaces the tone: the
physics' ``amplitude`` is set to 0, the tone's ``frequency``/``amplitude`` can be neither
randomized nor set by reset options, ``reward_normalization="analytic"`` is refused (Eq. 16
is the optimum for one tone: no sound divisor exists), and each episode draws its realization
from the episode generator after the draws of the tone scenario (:meth:`Scenario.episode`).

Options for one policy over a wide frequency range (each off by default, and then absent
from :meth:`Scenario.to_dict`, so existing scenarios keep their dicts and keys):

* ``obs_range="adaptive"``: x, v and a scaled by each episode's tone response instead of
  the fixed constants of the nominal point (:mod:`.spaces`), so they are not clipped near
  resonance;
* ``obs_frequency=True``: the excitation frequency as one more entry,
  ``log10(f / 80 Hz)``: the phase features give the phase, not how fast it turns;
* ``reward_normalization="viscous"``: the reward divided by the power of the best constant
  viscous damper at the episode's tone (:func:`~.core.analytic.best_viscous_damper`), which
  follows the achievable power across frequency (5.7-113 W on the ideal preset at
  20-200 Hz; the best of five constant normal forces earns 1.23, 0.99 and 1.16 of it at 20,
  44 and 200 Hz), where Eq. (16)'s analytic optimum overshoots the achievable power about 50x
  at resonance (5985 W at 44 Hz);
* ``randomize_log=True``: the randomized frequency drawn log-uniformly (as many episodes per
  octave at 20-40 Hz as at 100-200 Hz);
* ``randomize_resonance=s``: a share ``s`` of the episodes draws its frequency log-uniformly
  from the resonance band, ``f_n / RESONANCE_BAND`` to ``f_n * RESONANCE_BAND`` (within the
  randomized range; ``f_n = sqrt(k/m) / 2 pi``), the others from the whole range. Near resonance
  a policy must hold a nearly constant normal force, away from it a strongly modulated one,
  and the band is where it switches.

Trained models carry these options in their run's scenario; the evaluation rebuilds the same
observation in every scenario it runs them in (:meth:`Scenario.observation_options`).
"""

from __future__ import annotations

import copy
import dataclasses
import hashlib
import json
import math
import sys
import warnings
from collections.abc import Mapping
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path
from typing import Any

import numpy as np

from .core.analytic import analytic_optimum, best_viscous_damper
from .core.kernel import new_state
from .core.params import DamperParams, make_params
from .excitation import (
    Excitation,
    Record,
    Sweep,
    Tone,
    Transient,
    excitation_from_dict,
    excitation_to_dict,
    realize,
)
from .spaces import OBS_RANGES, obs_scales, obs_size
from .userfiles import short

#: Default control rate (Hz): 25 control steps per period at 80 Hz; the dSPACE loop of Section 4.1.
DEFAULT_CONTROL_RATE = 2000.0
#: Default episode length (s): 20 excitation periods at 80 Hz.
DEFAULT_EPISODE_DURATION = 0.25
#: Lowest admissible control rate (Hz): below it one control step would hold 50,000+ substeps
#: (one uninterruptible kernel call of seconds).
MIN_CONTROL_RATE = 1.0
#: Longest admissible episode (s).
MAX_EPISODE_DURATION = 3600.0
#: Largest admissible observation noise std (scaled units; the observation is clipped at +-10).
MAX_OBS_NOISE = 10.0

#: Ranges of the Random env (uniform per episode): frequency (Hz), amplitude (N), mu_c.
#: mu_c 0.3-0.7 brackets the paper's mu ~ 0.5 (Section 4.4); 40-100 N brackets the paper's
#: excitation levels (80 N in Fig. 10).
DEFAULT_RANDOMIZATION: dict[str, tuple[float, float]] = {
    "frequency": (30.0, 120.0),
    "amplitude": (40.0, 100.0),
    "mu_c": (0.3, 0.7),
}

PRESETS = ("paper", "ideal")
REWARD_NORMALIZATIONS = ("none", "analytic", "viscous")
STARTS = ("rest", "random")
#: Half-width factor of the resonance band of ``randomize_resonance``: f_n/1.25 to 1.25 f_n,
#: 35-55 Hz on the ideal preset (f_n = 44.1 Hz), between the frequency suite's 30 and 60 Hz
#: scenarios, where the modulated laws earn 1.7-2.1x the best constant, while at 44 Hz none
#: beats it (switching and clipped-optimal in benchmarks/results/generalist.json).
RESONANCE_BAND = 1.25
#: Random start: |x0| <= 0.5 mm and |v0| <= 0.25 m/s (half the observation scales).
RANDOM_START_X = 0.5e-3
RANDOM_START_V = 0.25
#: Largest admissible initial displacement (m) and velocity (m/s) of ``reset(options=...)``:
#: 100x the observation scales, far beyond the device's stroke but safe for the integrator.
MAX_X0 = 0.1
MAX_V0 = 50.0
#: Options ``reset(options=...)`` accepts.
RESET_OPTIONS = ("frequency", "amplitude", "phase", "params", "x0", "v0")
#: Keyword arguments of :func:`scenario_from_kwargs` (and so of the envs and scenario files), one
#: spelling per field; :data:`DEPRECATED_KWARGS` are accepted besides them for one release.
SCENARIO_KWARGS = (
    "preset",
    "params",
    "control_rate",
    "episode_duration",
    "reward_normalization",
    "full_state",
    "obs_noise",
    "obs_range",
    "obs_frequency",
    "start",
    "randomize",
    "randomize_log",
    "randomize_resonance",
    "excitation",
    "env_id",
    "name",
)
#: The keywords that shape the observation only (never the physics or the reward): what a
#: trained policy needs to see the same observation in another scenario.
OBSERVATION_KWARGS = ("obs_range", "obs_frequency")
#: The keywords that shape how a randomized range is drawn (absent once a draw is fixed).
SAMPLING_KWARGS = ("randomize_log", "randomize_resonance")


# ---------------------------------------------------------------------------- checks
def check_real(name: str, value: Any, lo: float = -math.inf, hi: float = math.inf, lo_open: bool = False) -> float:
    """``value`` as a float if it is a real number (not a bool) in the range, else an error naming ``name``."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise TypeError(f"{name} must be a real number, got {type(value).__name__} {short(value)}")
    v = float(value)
    bad_lo = v <= lo if lo_open else v < lo
    if not math.isfinite(v) or bad_lo or v > hi:
        left = "(" if lo_open else "["
        raise ValueError(f"{name} must lie in {left}{lo:g}, {hi:g}], got {short(value)}")
    return v


def check_bool(name: str, value: Any) -> bool:
    if not isinstance(value, (bool, np.bool_)):
        raise TypeError(f"{name} must be a bool (True or False), got {type(value).__name__} {short(value)}")
    return bool(value)


def check_choice(name: str, value: Any, choices: tuple[str, ...]) -> str:
    if not isinstance(value, str) or value not in choices:
        raise ValueError(f"{name} must be one of {', '.join(choices)}, got {short(value)}")
    return value


def _randomized_friction(base: DamperParams, mu_c: float) -> dict[str, float]:
    """Scale the friction levels to ``mu_c`` at a fixed stiction ratio and pre-sliding deflection."""
    ratio = mu_c / base.mu_c
    return {
        "mu_c": mu_c,
        "mu_s": base.mu_s * ratio,
        "sigma0": base.sigma0 * ratio,
        "sigma1": base.sigma1 * math.sqrt(ratio),
    }


def substeps_per_control_step(dt: float, control_rate: float) -> int:
    """Whole substeps of at most ``dt`` per control step of ``1/control_rate`` s."""
    return max(1, int(math.ceil(1.0 / (control_rate * dt) - 1e-9)))


def derive_params(preset: str, overrides: Mapping[str, Any], control_rate: float) -> DamperParams:
    """The one derivation of the physics: preset defaults, then ``overrides``, then ``dt``
    shrunk (if needed) so that a whole number of substeps fills each control step."""
    base = make_params(preset, **dict(overrides))
    n_sub = substeps_per_control_step(base.dt, control_rate)
    dt = 1.0 / (control_rate * n_sub)
    return base.replace(dt=dt) if abs(dt - base.dt) > 1e-15 else base


def _plain(value: Any) -> Any:
    """JSON-able plain Python value (numpy scalars to floats)."""
    if isinstance(value, (np.floating, np.integer)):
        return value.item()
    return value


# ---------------------------------------------------------------------------- scenario
@dataclass(frozen=True)
class Scenario:
    """One experiment on the damper (see the module docstring for every field's range).

    Build with :meth:`from_kwargs` (the env's keyword arguments), :meth:`from_env_id`,
    :meth:`from_dict` or :meth:`from_file`; never by hand, so that the fields are validated
    and normalized (``overrides`` and ``randomize`` as sorted tuples, hence hashable).

    Attributes:
        preset: ``"paper"`` (piezo stacks, voltage command) or ``"ideal"`` (force command).
        overrides: ``(field, value)`` pairs of DamperParams fields that differ from the preset.
        control_rate: actuator update rate (Hz).
        episode_duration: episode length (s); the envs truncate after ``episode_steps``.
        reward_normalization: ``"none"`` (reward in W), ``"analytic"`` (divided by Eq. 16's P_max)
            or ``"viscous"`` (divided by the best constant viscous damper's power, W).
        full_state: observation adds the bristle deflection and the friction force.
        obs_noise: Gaussian sensor-noise std in scaled observation units.
        obs_range: ``"fixed"`` observation scales or ``"adaptive"`` ones (x, v, a scaled by the
            episode's tone response, :func:`~frictiongym.envs.spaces.obs_scales`).
        obs_frequency: observation adds the excitation frequency, ``log10(f / 80 Hz)``.
        start: ``"rest"`` or ``"random"`` initial state.
        randomize: ``(name, low, high)`` uniform per-episode ranges (frequency Hz, amplitude N, mu_c).
        randomize_log: the randomized frequency is drawn log-uniformly (its log uniform).
        randomize_resonance: share of the episodes whose frequency is drawn from the resonance
            band (:data:`RESONANCE_BAND`), in [0, 1].
        excitation: the excitation family (:mod:`.excitation`); the single tone by default.
        env_id: the registered id it was made from (provenance: no effect on the physics).
        name: a label for tables (provenance).
    """

    preset: str = "paper"
    overrides: tuple[tuple[str, Any], ...] = ()
    control_rate: float = DEFAULT_CONTROL_RATE
    episode_duration: float = DEFAULT_EPISODE_DURATION
    reward_normalization: str = "none"
    full_state: bool = False
    obs_noise: float = 0.0
    start: str = "rest"
    randomize: tuple[tuple[str, float, float], ...] = ()
    excitation: Excitation = Tone()
    obs_range: str = "fixed"
    obs_frequency: bool = False
    randomize_log: bool = False
    randomize_resonance: float = 0.0
    env_id: str | None = field(default=None, compare=False)
    name: str | None = field(default=None, compare=False)

    # ------------------------------------------------------------------ constructors
    @classmethod
    def from_kwargs(cls, **kwargs: Any) -> Scenario:
        """Validate the env's keyword arguments into a scenario: :func:`scenario_from_kwargs`."""
        return scenario_from_kwargs(**kwargs)

    @classmethod
    def from_env_id(cls, env_id: str, **kwargs: Any) -> Scenario:
        """The scenario of a registered frictiongym id with keyword arguments on top."""
        from .registration import registered_kwargs

        return cls.from_kwargs(**{**registered_kwargs(env_id), **kwargs, "env_id": env_id})

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> Scenario:
        """A scenario from :meth:`to_dict`'s form: the env keyword arguments, optionally with
        ``env_id`` (its registered keywords first) and ``name``. Unknown keys are an error."""
        if not isinstance(data, Mapping):
            raise TypeError(f"a scenario must be a mapping of env keyword arguments, got {type(data).__name__}")
        unknown = sorted(set(data) - set(SCENARIO_KWARGS) - set(DEPRECATED_KWARGS))
        if unknown:
            raise ValueError(f"unknown scenario key(s) {short(unknown)}; the keys are {list(SCENARIO_KWARGS)}")
        kw = dict(data)
        env_id = kw.pop("env_id", None)
        return cls.from_env_id(env_id, **kw) if env_id is not None else cls.from_kwargs(**kw)

    @classmethod
    def from_file(cls, path: str | Path) -> Scenario:
        """A scenario from a YAML (``.yml``/``.yaml``) or JSON file holding :meth:`to_dict`'s mapping,
        read by the one config loader (:mod:`.config_files`: the safe reader, the scenario's keys);
        a relative record ``excitation.path`` is read from beside the file. Every error names the
        file (``ValueError``), and the line and key where it lies in one."""
        from .config_files import SCENARIO_FILE, load_config

        # the deprecated top-level spellings still read for one release (from_dict warns)
        file = load_config(path, SCENARIO_FILE.with_keys((*SCENARIO_KWARGS, *DEPRECATED_KWARGS)))
        try:
            return cls.from_dict(resolve_record_path(file.data, Path(path).parent))
        except (TypeError, ValueError) as exc:
            raise ValueError(f"scenario file {str(path)!r}: {exc}") from None

    # ------------------------------------------------------------------ serialization
    def env_kwargs(self) -> dict[str, Any]:
        """The keyword arguments that rebuild this scenario (``gym.make(id, **kw)`` or the envs);
        ``excitation`` only where it is not the single tone (so tone scenarios keep their keys)."""
        kw: dict[str, Any] = {
            "preset": self.preset,
            "params": dict(self.overrides),
            "control_rate": self.control_rate,
            "episode_duration": self.episode_duration,
            "reward_normalization": self.reward_normalization,
            "full_state": self.full_state,
            "obs_noise": self.obs_noise,
            "start": self.start,
            "randomize": {k: [lo, hi] for k, lo, hi in self.randomize} or False,
        }
        if not isinstance(self.excitation, Tone):
            kw["excitation"] = excitation_to_dict(self.excitation)
        for name in (*OBSERVATION_KWARGS, *SAMPLING_KWARGS):  # only where set: older dicts and keys unchanged
            if getattr(self, name) != getattr(Scenario, name):
                kw[name] = getattr(self, name)
        return kw

    def observation_options(self) -> dict[str, Any]:
        """The keywords of :data:`OBSERVATION_KWARGS` this scenario sets (non-default only):
        ``other.replace(**self.observation_options())`` observes ``other`` as this scenario
        observes itself (a trained policy's observation in an evaluation scenario)."""
        return {k: getattr(self, k) for k in OBSERVATION_KWARGS if getattr(self, k) != getattr(Scenario, k)}

    def to_dict(self) -> dict[str, Any]:
        """JSON/YAML-able form; :meth:`from_dict` inverts it exactly."""
        d = self.env_kwargs()
        if self.env_id is not None:
            d["env_id"] = self.env_id
        if self.name is not None:
            d["name"] = self.name
        return d

    def physics_dict(self) -> dict[str, Any]:
        """Every field that changes results (provenance ``env_id`` and ``name`` left out; a
        recorded excitation adds its file's sha256, so a changed record changes the key)."""
        d = self.env_kwargs()
        if isinstance(self.excitation, Record):  # the file's content, not where it lies
            d["excitation"] = {**d["excitation"], "path": None, "sha256": self.excitation.digest()}
        return d

    @property
    def key(self) -> str:
        """A hex digest of :meth:`physics_dict` (equal scenarios have equal keys)."""
        blob = json.dumps(self.physics_dict(), sort_keys=True, default=repr)
        return hashlib.sha256(blob.encode()).hexdigest()

    def replace(self, **kwargs: Any) -> Scenario:
        """A validated copy with env keyword arguments changed (``params`` merges into the
        overrides; ``params=None`` clears them)."""
        kw = self.env_kwargs()
        if "params" in kwargs and kwargs["params"] is None:
            kw["params"] = {}
            kwargs.pop("params")
        if "params" in kwargs or any(k in kwargs for k in DEPRECATED_KWARGS):
            # the old top-level spellings merge into the overrides too (with their warning)
            changes = {k: kwargs.pop(k) for k in (*DEPRECATED_KWARGS, "params") if k in kwargs}
            canon = canonical_kwargs(changes)
            kw["params"] = {**kw["params"], **canon["params"]}
            kw.update({k: v for k, v in canon.items() if k == "preset"})
        kw.update(kwargs)
        kw.setdefault("env_id", self.env_id)
        kw.setdefault("name", self.name)
        return Scenario.from_kwargs(**kw)

    # ------------------------------------------------------------------ derived values
    @cached_property
    def params(self) -> DamperParams:
        """The scenario's physics (the episode phase 0; see :meth:`episode`); the tone's
        amplitude is 0 for any other excitation family."""
        return self._tone_off(derive_params(self.preset, dict(self.overrides), self.control_rate))

    @property
    def is_tone(self) -> bool:
        """True for the single-tone excitation (the kernel's own, with phase features)."""
        return isinstance(self.excitation, Tone)

    @property
    def is_stationary(self) -> bool:
        """True where the excitation's statistics do not depend on time (the tone, sums of tones,
        band-limited and Ornstein-Uhlenbeck noise): only there may an episode of another length
        than ``episode_duration`` be evaluated as the same experiment. A sweep, a transient and a
        record are indexed by time: their scenario is evaluated over its own ``episode_duration``."""
        return not isinstance(self.excitation, (Sweep, Transient, Record))

    @property
    def is_event(self) -> bool:
        """True for an *event*, the ``transient`` excitation family (a pulse or a burst, then free
        decay): its energy arrives in the first tens of ms, so it is measured whole from t = 0,
        never after a settle window (which would measure only the tail of the decay and score
        a policy that damps the event fast at nothing). The evaluation and the held-out
        evaluation during training both read it."""
        return isinstance(self.excitation, Transient)

    def _tone_off(self, params: DamperParams) -> DamperParams:
        return params if self.is_tone or params.amplitude == 0.0 else params.replace(amplitude=0.0)

    @property
    def obs_size(self) -> int:
        """Length of the observation (:func:`~frictiongym.envs.spaces.obs_size`)."""
        return obs_size(self.full_state, self.obs_frequency)

    @property
    def n_sub(self) -> int:
        """Kernel substeps per control step."""
        return substeps_per_control_step(self.params.dt, self.control_rate)

    @property
    def control_period(self) -> float:
        """Duration of one control step (s)."""
        return self.n_sub * self.params.dt

    @property
    def episode_steps(self) -> int:
        """Control steps per episode (at least one)."""
        return max(1, int(round(self.episode_duration * self.control_rate)))

    @property
    def is_randomized(self) -> bool:
        return bool(self.randomize)

    @property
    def label(self) -> str:
        """A short name for tables, e.g. ``ideal-80Hz`` or ``paper-100Hz-amplitude=60``."""
        if self.name:
            return self.name
        over = dict(self.overrides)
        tone = self.is_tone
        parts = [
            self.preset + ("-random" if self.randomize else ""),
            f"{self.params.frequency:g}Hz" if tone else self.excitation.label,
        ]
        parts += [
            f"{k}={v:g}" if isinstance(v, float) else f"{k}={v}"
            for k, v in sorted(over.items())
            if k != "frequency" and (tone or k != "amplitude")
        ]
        if self.control_rate != DEFAULT_CONTROL_RATE:
            parts.append(f"rate={self.control_rate:g}Hz")
        for name in ("reward_normalization", "full_state", "obs_noise", "start", *OBSERVATION_KWARGS, *SAMPLING_KWARGS):
            value = getattr(self, name)
            if value != getattr(Scenario, name):
                parts.append(f"{name}={value}")
        return "-".join(parts)

    def _validate(self) -> None:
        p = self.params  # validates the physics (ValueError naming the field)
        if self.control_rate > (1.0 + 1e-9) / make_params(self.preset, **dict(self.overrides)).dt:
            raise ValueError(
                f"control_rate must lie in [{MIN_CONTROL_RATE:g}, {1.0 / p.dt:g}] Hz (at most one per substep), got {self.control_rate!r}"
            )
        if self.episode_duration * self.control_rate < 1.0 - 1e-9:
            raise ValueError(
                f"episode_duration must be at least one control step ({1.0 / self.control_rate:g} s), got {self.episode_duration!r}"
            )
        if self.randomize_log and min(lo for k, lo, _ in self.randomize if k == "frequency") <= 0.0:
            raise ValueError("randomize_log=True needs a frequency range above 0 Hz (its logarithm is drawn)")
        # fail now, not mid-episode: both ends of every range (or the one fixed episode) must be
        # valid physics with a reward divisor and observation scales
        ends = []
        for name, lo, hi in self.randomize:
            for v in (lo, hi):
                try:
                    ends.append(self.params_with(self._draw_changes(name, v)))
                except ValueError as exc:
                    # blame the range the user wrote, not the parameter it derives (mu_c scales sigma0)
                    raise ValueError(
                        f"randomize[{name!r}] = [{lo:g}, {hi:g}]: its end {v:g} gives invalid physics ({exc})"
                    ) from None
        for params in ends or [p]:
            self.reward_divisor(params)
            obs_scales(params, self.full_state, self.obs_frequency, self.obs_range)

    # ------------------------------------------------------------------ episodes
    def params_with(self, changes: Mapping[str, Any]) -> DamperParams:
        """The scenario's physics with DamperParams ``changes`` on top, through :func:`derive_params`."""
        changes = dict(changes)
        if "dt" in changes:
            raise ValueError("dt cannot change per episode; set it through the scenario's params")
        return self._tone_off(derive_params(self.preset, {**dict(self.overrides), **changes}, self.control_rate))

    def _draw_changes(self, name: str, value: float) -> dict[str, float]:
        return _randomized_friction(self.params, value) if name == "mu_c" else {name: value}

    def episode(
        self, rng: np.random.Generator, options: Mapping[str, Any] | None = None
    ) -> tuple[DamperParams, np.ndarray, float, np.ndarray | None]:
        """Parameters, initial state, reward divisor and excitation realization of a new episode
        drawn from ``rng``.

        Draw order (fixed, so seeds reproduce): each randomized range in sorted name order,
        the excitation phase, x0 and v0 for ``start="random"``, then the realization of a
        non-tone excitation (:func:`~frictiongym.envs.excitation.realize`: the force at the
        ``episode_steps + 1`` control instants, N; ``None`` for the single tone, which the
        kernel computes). ``options`` (see :data:`RESET_OPTIONS`) override the draws."""
        if options is None:
            opts: dict[str, Any] = {}
        elif isinstance(options, Mapping):
            opts = dict(options)
        else:
            raise TypeError(f"reset options must be a dict, got {type(options).__name__}")
        unknown = set(opts) - set(RESET_OPTIONS)
        if unknown:
            raise ValueError(f"reset options must be among {', '.join(RESET_OPTIONS)}; got {sorted(unknown)}")
        changes: dict[str, Any] = {}
        for name, lo, hi in self.randomize:
            changes.update(self._draw_changes(name, self._draw_value(rng, name, lo, hi)))
        phase = float(rng.uniform(0.0, 2.0 * math.pi))
        if self.start == "random":
            x0 = float(rng.uniform(-RANDOM_START_X, RANDOM_START_X))
            v0 = float(rng.uniform(-RANDOM_START_V, RANDOM_START_V))
        else:
            x0 = v0 = 0.0
        for name in ("frequency", "amplitude"):
            if name in opts:
                if not self.is_tone:
                    raise ValueError(
                        f"reset option {name!r} sets the single tone; this scenario's excitation is {self.excitation.kind!r}"
                    )
                changes[name] = check_real(f"options[{name!r}]", opts[name])
        if "phase" in opts:
            phase = check_real("options['phase']", opts["phase"], -1e6, 1e6)
        if "params" in opts:
            extra = opts["params"]
            if not isinstance(extra, Mapping):
                raise TypeError(f"options['params'] must be a dict of DamperParams fields, got {type(extra).__name__}")
            changes.update(extra)
        x0 = check_real("options['x0']", opts["x0"], -MAX_X0, MAX_X0) if "x0" in opts else x0
        v0 = check_real("options['v0']", opts["v0"], -MAX_V0, MAX_V0) if "v0" in opts else v0
        if changes:
            params = self.params_with({**changes, "phase": phase})
        else:
            # the common case (only the phase changes): skip re-deriving and re-validating,
            # which is what makes autoresets cheap in the vector env
            params = copy.copy(self.params)
            object.__setattr__(params, "phase", phase)
        state = new_state(params.to_array(), x0=x0, v0=v0, u0=0.5 * (params.u_min + params.u_max))
        forcing = None if self.is_tone else realize(self.excitation, rng, self.control_rate, self.episode_steps)
        return params, state, self.reward_divisor(params), forcing

    def _draw_value(self, rng: np.random.Generator, name: str, lo: float, hi: float) -> float:
        """One value of a randomized range: uniform, or log-uniform for the frequency with
        ``randomize_log`` (one uniform draw from ``rng`` either way). With
        ``randomize_resonance`` the frequency first draws whether this episode lies in the
        resonance band (two draws), then its value there or in the whole range."""
        if name == "frequency" and self.randomize_resonance > 0.0:
            if rng.uniform() < self.randomize_resonance:
                lo, hi = self.resonance_band(lo, hi)
                return float(math.exp(rng.uniform(math.log(lo), math.log(hi))))
        if name == "frequency" and self.randomize_log:
            return float(math.exp(rng.uniform(math.log(lo), math.log(hi))))
        return float(rng.uniform(lo, hi))

    def resonance_band(self, lo: float, hi: float) -> tuple[float, float]:
        """The resonance band (Hz) of ``randomize_resonance`` within the range ``[lo, hi]``:
        ``f_n / RESONANCE_BAND`` to ``f_n * RESONANCE_BAND``; the whole range where it misses them."""
        f_n = self.params.natural_frequency
        band = (max(lo, f_n / RESONANCE_BAND), min(hi, f_n * RESONANCE_BAND))
        return band if band[0] < band[1] else (lo, hi)

    def reward_divisor(self, params: DamperParams) -> float:
        """The reward divisor of an episode of ``params`` (W): 1 for ``"none"``, the analytic
        constant-optimum power (Eq. 16) for ``"analytic"``, the best constant viscous damper's
        power (c included, :func:`~.core.analytic.best_viscous_damper`) for ``"viscous"``."""
        if self.reward_normalization == "none":
            return 1.0
        if self.reward_normalization == "viscous":
            p = params
            _, power = best_viscous_damper(p.amplitude, p.omega, p.mass, p.stiffness, p.damping)
            what = "best constant viscous damper's power"
        else:
            power = analytic_optimum(params).power
            what = "analytic optimum power"
        if not math.isfinite(power) or power <= 0.0:
            raise ValueError(
                f"reward_normalization={self.reward_normalization!r}: the {what} is {power!r} W at "
                f"{params.frequency:g} Hz, {params.amplitude:g} N; use reward_normalization='none'"
            )
        return power

    def draw(self, rng: np.random.Generator) -> Scenario:
        """One fixed (non-randomized) scenario drawn from the randomization ranges."""
        over = dict(self.overrides)
        for name, lo, hi in self.randomize:
            over.update(self._draw_changes(name, self._draw_value(rng, name, lo, hi)))
        kw = {**self.env_kwargs(), "params": over, "randomize": False, "env_id": self.env_id}
        for name in SAMPLING_KWARGS:
            kw.pop(name, None)
        return Scenario.from_kwargs(**kw)

    def draws(self, n: int, seed: int = 0) -> list[Scenario]:
        """``n`` fixed scenarios drawn with ``numpy.random.default_rng(seed)`` (a non-randomized
        scenario is its own single draw)."""
        if not self.randomize:
            return [self]
        if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1:
            raise ValueError(f"draws must be an integer >= 1, got {n!r}")
        rng = np.random.default_rng(seed)
        out = []
        for i in range(int(n)):
            d = self.draw(rng)
            out.append(
                dataclasses.replace(
                    d, name=f"{self.name or self.preset + '-random'}-draw{i}-{d.params.frequency:.4g}Hz"
                )
            )
        return out

    # ------------------------------------------------------------------ envs (deprecated)
    def make_env(self, render_mode: str | None = None) -> Any:
        """Deprecated: :func:`frictiongym.envs.make.make_env` (the scenario builds no env)."""
        warnings.warn(
            "Scenario.make_env() is deprecated; use frictiongym.envs.make.make_env(scenario)",
            DeprecationWarning,
            stacklevel=2,
        )
        from .make import make_env  # import-cycle-ok: a deprecated convenience, kept one release

        return make_env(self, render_mode=render_mode)

    def make_vec(self, num_envs: int, **kwargs: Any) -> Any:
        """Deprecated: :func:`frictiongym.envs.make.make_vec` (the scenario builds no env)."""
        warnings.warn(
            "Scenario.make_vec(n) is deprecated; use frictiongym.envs.make.make_vec(scenario, n)",
            DeprecationWarning,
            stacklevel=2,
        )
        from .make import make_vec  # import-cycle-ok: a deprecated convenience, kept one release

        return make_vec(self, num_envs, **kwargs)


# ---------------------------------------------------------------------------- the one builder
class ScenarioKeywordWarning(DeprecationWarning):
    """A scenario keyword in a spelling kept for one release only (see :data:`DEPRECATED_KWARGS`)."""


#: The old spellings :func:`scenario_from_kwargs` still accepts for one release, each with a
#: :class:`ScenarioKeywordWarning` naming its one spelling: the DamperParams fields ``frequency``
#: (Hz), ``amplitude`` (N) and ``friction_model`` as top-level keywords (now ``params={...}``).
#: A whole ``DamperParams`` as ``params`` is the third old spelling (now a dict and ``preset``).
DEPRECATED_KWARGS = ("frequency", "amplitude", "friction_model")


def _user_stacklevel() -> int:
    """The stack level of the first frame outside frictiongym and gymnasium (the user's call,
    which Python's default filters then show: DeprecationWarning is shown in ``__main__`` only)."""
    frame = sys._getframe(1)
    level = 1
    while frame is not None:
        module = str(frame.f_globals.get("__name__", ""))
        if not module.startswith(("frictiongym.", "gymnasium.")) and module not in ("frictiongym", "gymnasium"):
            return level
        frame = frame.f_back  # type: ignore[assignment]
        level += 1
    return 1


def _deprecated(old: str, new: str) -> None:
    warnings.warn(
        f"scenario keyword {old} is deprecated and goes in the next release; write {new}",
        ScenarioKeywordWarning,
        stacklevel=_user_stacklevel(),
    )


def _params_mapping(params: Any) -> tuple[dict[str, Any], str | None]:
    """The DamperParams overrides of ``params`` (a dict, or the deprecated whole DamperParams,
    which also names the preset by its actuator) as plain values; and that preset, or None."""
    if params is None:
        return {}, None
    if isinstance(params, DamperParams):
        _deprecated("params=DamperParams(...)", "preset='paper'|'ideal' and params={field: value, ...}")
        # every field but the phase, which each episode draws (reset option ``phase``)
        over = {f.name: getattr(params, f.name) for f in dataclasses.fields(DamperParams) if f.name != "phase"}
        return over, ("ideal" if params.actuator == "ideal" else "paper")
    if not isinstance(params, Mapping):
        raise TypeError(
            f"params must be a dict of DamperParams fields (or a DamperParams), got {type(params).__name__}"
        )
    over = {}
    for k, v in params.items():
        if not isinstance(k, str):
            raise TypeError(f"params keys must be DamperParams field names (str), got {short(k)}")
        over[k] = _plain(v)
    return over, None


def canonical_kwargs(kwargs: Mapping[str, Any]) -> dict[str, Any]:
    """``kwargs`` in the one spelling per field: the deprecated top-level ``frequency``,
    ``amplitude`` and ``friction_model`` folded into ``params`` (a :class:`ScenarioKeywordWarning`
    each; the same field given twice with different values is a ``ValueError``), a whole
    DamperParams as ``params`` turned into its dict and ``preset``."""
    kw = dict(kwargs)
    over, preset = _params_mapping(kw.pop("params", None))
    if preset is not None:
        kw["preset"] = preset
    for key in DEPRECATED_KWARGS:
        value = kw.pop(key, None)
        if value is None:
            continue
        _deprecated(f"{key}={short(value)}", f"params={{{key!r}: {short(value)}}}")
        value = _plain(value)
        if key in over and over[key] != value:
            raise ValueError(
                f"{key} given twice with different values: {key}={short(value)} and params[{key!r}]={short(over[key])}"
            )
        over[key] = value
    kw["params"] = over
    return kw


def check_params(over: Mapping[str, Any]) -> tuple[tuple[str, Any], ...]:
    """The DamperParams overrides ``over`` (field -> value, SI) as sorted pairs, each value of the
    field's type (str for ``friction_model``/``actuator``, a real number otherwise; the field
    names and ranges are checked by DamperParams itself, in :meth:`Scenario._validate`)."""
    if "phase" in over:
        raise ValueError(
            "params['phase'] is not a scenario field: each episode draws the phase; use reset(options={'phase': ...})"
        )
    for key, value in over.items():
        if key in ("friction_model", "actuator"):
            if not isinstance(value, str):
                raise TypeError(f"params[{short(key)}] must be a str, got {type(value).__name__} {short(value)}")
        elif isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, float)):
            raise TypeError(f"params[{short(key)}] must be a real number, got {type(value).__name__} {short(value)}")
    return tuple(sorted(over.items()))


def _check_ranges(randomize: Any) -> dict[str, tuple[float, float]]:
    """``randomize`` (False/None, True for :data:`DEFAULT_RANDOMIZATION`, or name -> (low, high))
    as validated ranges."""
    if randomize is True:
        return dict(DEFAULT_RANDOMIZATION)
    if randomize is False or randomize is None:
        return {}
    if not isinstance(randomize, Mapping):
        raise TypeError(f"randomize must be a bool or a dict name -> (low, high), got {type(randomize).__name__}")
    ranges: dict[str, tuple[float, float]] = {}
    for k, pair in randomize.items():
        if k not in DEFAULT_RANDOMIZATION:
            raise ValueError(f"randomize keys must be among {sorted(DEFAULT_RANDOMIZATION)}, got {short(k)}")
        if isinstance(pair, (str, bytes)) or not hasattr(pair, "__len__") or len(pair) != 2:
            raise ValueError(f"randomize[{k!r}] must be a (low, high) pair, got {short(pair)}")
        lo = check_real(f"randomize[{k!r}][0]", pair[0])
        hi = check_real(f"randomize[{k!r}][1]", pair[1])
        if lo > hi:
            raise ValueError(f"randomize[{k!r}] must have low <= high, got {(lo, hi)!r}")
        ranges[k] = (lo, hi)
    return ranges


def _check_excitation(
    excitation: Any,
    duration: float,
    ranges: Mapping[str, Any],
    reward_normalization: Any,
    obs_range: Any,
    obs_frequency: Any,
) -> Excitation:
    """The excitation spec, a sweep's time base fixed to ``duration`` (s); the options that need
    the single tone are refused for any other family."""
    exc = excitation_from_dict(excitation)
    if isinstance(exc, Sweep) and exc.duration is None:  # the sweep's own time base, fixed here
        exc = dataclasses.replace(exc, duration=duration)
    if isinstance(exc, Tone):
        return exc
    tone_keys = sorted(set(ranges) & {"frequency", "amplitude"})
    if tone_keys:
        raise ValueError(
            f"randomize {tone_keys} apply to the single tone, not to excitation kind {exc.kind!r}; "
            "randomize only mu_c (e.g. randomize={'mu_c': [0.3, 0.7]})"
        )
    if reward_normalization in ("analytic", "viscous"):
        raise ValueError(
            f"reward_normalization={reward_normalization!r} divides by a power of the single tone, "
            f"which has no counterpart for excitation kind {exc.kind!r}; use reward_normalization='none'"
        )
    if obs_range == "adaptive":
        raise ValueError(
            f"obs_range='adaptive' scales by the single tone's response, which excitation kind "
            f"{exc.kind!r} has not; use obs_range='fixed'"
        )
    if obs_frequency is True:
        raise ValueError(
            f"obs_frequency=True observes the single tone's frequency, which excitation kind "
            f"{exc.kind!r} has not; use obs_frequency=False"
        )
    return exc


def _check_sampling(ranges: Mapping[str, Any], randomize_log: Any, randomize_resonance: Any) -> tuple[bool, float]:
    """``randomize_log`` and ``randomize_resonance`` (share in [0, 1]), each needing a frequency range."""
    log_draw = check_bool("randomize_log", randomize_log)
    if log_draw and "frequency" not in ranges:
        raise ValueError(
            "randomize_log=True draws the randomized frequency log-uniformly, but randomize has no frequency "
            "range; add randomize={'frequency': [low, high]} or set randomize_log=False"
        )
    share = check_real("randomize_resonance", randomize_resonance, 0.0, 1.0)
    if share > 0.0 and "frequency" not in ranges:
        raise ValueError(
            "randomize_resonance draws a share of the randomized frequencies near resonance, but randomize has "
            "no frequency range; add randomize={'frequency': [low, high]} or set randomize_resonance=0"
        )
    return log_draw, share


def _check_label(name: str, value: Any) -> str | None:
    if value is not None and not isinstance(value, str):
        raise TypeError(f"{name} must be a str, got {short(value)}")
    return value


def scenario_from_kwargs(
    *,
    preset: str = "paper",
    params: Mapping[str, Any] | None = None,
    control_rate: float = DEFAULT_CONTROL_RATE,
    episode_duration: float | None = None,
    reward_normalization: str = "none",
    full_state: bool = False,
    obs_noise: float = 0.0,
    start: str = "rest",
    randomize: bool | Mapping[str, Any] | None = False,
    excitation: Mapping[str, Any] | Excitation | None = None,
    env_id: str | None = None,
    name: str | None = None,
    obs_range: str = "fixed",
    obs_frequency: bool = False,
    randomize_log: bool = False,
    randomize_resonance: float = 0.0,
    **deprecated: Any,
) -> Scenario:
    """The one way from keyword arguments to a :class:`Scenario`, one spelling per field (the
    module docstring's table gives each field's unit and admissible range).

    Every path that builds a scenario from keywords ends here: ``gym.make`` and ``gym.make_vec``
    keywords, :meth:`Scenario.from_kwargs`, :meth:`Scenario.from_env_id`, :meth:`Scenario.from_dict`
    (scenario and suite files), :meth:`Scenario.replace`, the CLI's ``--env-kwargs`` and its
    physics flags (``simulate``, ``eval --frequency``). DamperParams fields (SI units) go in
    ``params``, a dict. The spellings of :data:`DEPRECATED_KWARGS` and a DamperParams as
    ``params`` still work for one release, with a :class:`ScenarioKeywordWarning`.

    Raises:
        ValueError / TypeError: naming the field and its admissible range or type.
    """
    unknown = sorted(set(deprecated) - set(DEPRECATED_KWARGS))
    if unknown:
        raise TypeError(
            f"unknown scenario keyword(s) {', '.join(unknown)}; the keywords are {', '.join(SCENARIO_KWARGS)}"
        )
    kw = canonical_kwargs({"preset": preset, "params": params, **deprecated})
    preset = check_choice("preset", kw["preset"], PRESETS)
    overrides = check_params(kw["params"])
    rate = check_real("control_rate", control_rate, MIN_CONTROL_RATE, math.inf)
    duration = DEFAULT_EPISODE_DURATION if episode_duration is None else episode_duration
    duration = check_real("episode_duration", duration, 0.0, MAX_EPISODE_DURATION, lo_open=True)
    ranges = _check_ranges(randomize)
    exc = _check_excitation(excitation, duration, ranges, reward_normalization, obs_range, obs_frequency)
    log_draw, resonance_share = _check_sampling(ranges, randomize_log, randomize_resonance)
    sc = Scenario(
        preset=preset,
        overrides=overrides,
        control_rate=rate,
        episode_duration=duration,
        reward_normalization=check_choice("reward_normalization", reward_normalization, REWARD_NORMALIZATIONS),
        full_state=check_bool("full_state", full_state),
        obs_noise=check_real("obs_noise", obs_noise, 0.0, MAX_OBS_NOISE),
        start=check_choice("start", start, STARTS),
        randomize=tuple((k, lo, hi) for k, (lo, hi) in sorted(ranges.items())),
        excitation=exc,
        env_id=_check_label("env_id", env_id),
        name=_check_label("name", name),
        obs_range=check_choice("obs_range", obs_range, OBS_RANGES),
        obs_frequency=check_bool("obs_frequency", obs_frequency),
        randomize_log=log_draw,
        randomize_resonance=resonance_share,
    )
    sc._validate()
    return sc


def scenario_from_env_kwargs(kwargs: Mapping[str, Any]) -> Scenario:
    """The scenario of an env's constructor keywords: ``scenario=`` alone, or the keywords."""
    kw = dict(kwargs)
    given = kw.pop("scenario", None)
    if given is None:
        return Scenario.from_kwargs(**kw)
    if not isinstance(given, Scenario):
        raise TypeError(f"scenario must be a frictiongym Scenario, got {type(given).__name__}")
    if kw:
        # registered ids inject their own keywords; a scenario object already holds them all
        raise ValueError(
            f"pass either scenario= or keyword arguments, not both (got {sorted(kw)}); "
            "use frictiongym.envs.make.make_env(scenario) / make_vec(scenario, n), or gym.make(id, **scenario.env_kwargs())"
        )
    return given


def resolve_record_path(data: Any, base: Path | None) -> Any:
    """``data`` (a scenario mapping) with a relative ``excitation.path`` (a recorded force)
    resolved against ``base``, the folder of the file that names it (a scenario or suite file),
    never against the working folder."""
    exc = data.get("excitation") if isinstance(data, Mapping) else None
    if base is None or not isinstance(exc, Mapping) or not isinstance(exc.get("path"), str):
        return data
    if not exc["path"] or Path(exc["path"]).is_absolute():
        return data
    return {**data, "excitation": {**exc, "path": str((base / exc["path"]).resolve())}}
