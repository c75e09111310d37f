"""The semi-active friction damper as a Gymnasium environment."""

from __future__ import annotations

import dataclasses
import importlib.util
from collections.abc import Mapping
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from gymnasium.envs.registration import EnvSpec

from .core.params import DamperParams
from .scenario import Scenario, scenario_from_env_kwargs
from .spaces import OBS_BOUND
from .step_core import StepCore
from .step_kernel import ledger_dict

_HAS_MATPLOTLIB = importlib.util.find_spec("matplotlib") is not None


def _action_value(action: Any) -> float:
    """The normalized action of anything but a numeric (1,) array: a real number of size 1."""
    if np.iscomplexobj(action):
        raise ValueError(f"action must be a real number, got {str(action)[:200]}")
    try:
        arr = np.asarray(action, dtype=np.float64)
    except (TypeError, ValueError):
        raise ValueError(f"action must be a number of shape (1,), got {str(action)[:200]}") from None
    if arr.size != 1:
        raise ValueError(f"action must have shape (1,), got shape {arr.shape}")
    return float(arr.reshape(-1)[0])


class FrictionDamperEnv(gym.Env):
    """
    ## Description

    A mass on flexure blades (m, k, c of Table 1 of Buaka, Masson & Micheau) is driven by a
    harmonic force ``F cos(2 pi f t + phase)``. Two piezoelectric stacks press friction pads
    on it; the normal force follows the stack voltage (Eq. 20-24, ``F_N = F0 + k_e/(k_e+k_pzt)
    G_pzt U_N``) and the friction force follows the LuGre law (Eq. 5) or Coulomb (Eq. 6).
    The agent sets the voltage (or, with the ideal actuator, the normal force) at the control
    rate and is paid the power the friction takes out of the mass. The paper's best *constant*
    normal force (harmonic balance, ``a = 4 mu F_N / pi = F / sqrt 2``) is the baseline to beat.

    The simulator is an energy-consistent implicit-midpoint scheme (the energy ledger closes to
    round-off and the friction element is passive), so a policy can only earn what it really
    dissipates.

    ## Action Space

    ``Box(-1, 1, (1,), float32)``, mapped linearly onto the command range:
    ``u = u_min + (a + 1)/2 (u_max - u_min)``. Paper preset: the stack voltage U_N in
    [-200, 200] V (a = 0 is 0 V, the preload alone). Ideal preset: the normal force in
    [0, 200] N. Actions outside [-1, 1] saturate as the amplifier would (``info["action_saturated"]``);
    NaN or inf raise ``ValueError``.

    ## Observation Space

    ``Box(-10, 10, (7,), float32)`` of scaled sensor readings (Section 4.1; constants in
    :mod:`frictiongym.envs.spaces`): displacement x / 1 mm, velocity / 0.5 m/s, acceleration /
    250 m/s^2, measured excitation force / 100 N, normal force on the pads / 100 N, sin and cos of
    the excitation phase (0 for the excitation families without a tone: the observation then holds
    measured signals only, the force at the current instant and never a later one). With
    ``full_state=True`` two more entries: bristle deflection z / 10 um
    and friction force / 100 N. ``obs_noise`` adds Gaussian noise (std in scaled units).

    For one policy over a wide frequency range: ``obs_frequency=True`` appends the
    excitation frequency, ``log10(f / 80 Hz)`` (-0.60 at 20 Hz, +0.40 at 200 Hz), as the last
    entry (``Box(-10, 10, (8,))``, or ``(10,)`` with the full state); ``obs_range="adaptive"``
    divides x, v and a by the episode's tone response with the best constant viscous damper,
    ``X_ref = F / |k - m omega^2 + j (c + c_v) omega|``, ``omega X_ref`` and ``omega^2 X_ref``,
    instead of the fixed 1 mm, 0.5 m/s and 250 m/s^2 (which clip x on about 64 % of the steps at
    44 Hz on the ideal preset near the passive ceiling; the adaptive range stays below 1.1 there).
    Both need the single tone. Layout table: :mod:`frictiongym.envs.spaces`.

    ## Rewards

    The friction power over the control step, in W: the exact integral of F_f v over the step
    (from the energy ledger) divided by its duration. With ``reward_normalization="analytic"``
    it is divided by the analytic constant-optimum power P_dis,max (Eq. 16), so 1.0 means "as
    good as the paper's optimum in harmonic balance". With ``reward_normalization="viscous"`` it
    is divided by the power of the best constant viscous damper at the episode's tone (c
    included, at most the passive ceiling F^2/(8c)): a scale that follows the achievable power
    across frequency (5.7-113 W on the ideal preset over 20-200 Hz), where Eq. (16) exceeds the
    achievable power about 50x near resonance.

    ## Info

    The one schema of :mod:`frictiongym.envs.info_schema`, shared with the vector env and the
    SB3 adapter (which return the same entries per copy):

    | key | unit | meaning |
    |---|---|---|
    | ``p_dis`` | W | contact dissipation over the step (never negative) |
    | ``p_fric`` | W | friction power over the step (the raw reward) |
    | ``p_inj``, ``p_visc`` | W | power injected by the excitation, dissipated by the damping c |
    | ``f_n``, ``f_fric`` | N | normal and friction force of the last substep |
    | ``u_n``, ``u_cmd`` | V or N | command applied after the amplifier, command asked for |
    | ``action_saturated`` | bool | the action was clipped to [-1, 1] |
    | ``time`` | s | simulated time at the end of the step |
    | ``newton_failures``, ``coulomb_no_friction`` | count | the integrator's two silent fallbacks in the step |
    | ``ledger`` | J | cumulative energy ledger since reset, with its closure ``residual`` |

    Both fallback counts are 0 at the default step on every preset
    (``benchmarks/bench_reliability.py`` reports their rates).

    The reward (the friction power F_f v) can be negative for a step: bristle energy stored
    earlier returns to the mass. ``info["p_dis"]``, the contact's dissipation, never is.

    ## Starting State

    ``start="rest"``: the mass at rest, bristles relaxed, the command at the middle of its
    range, the excitation phase uniform in [0, 2 pi). ``start="random"``: also
    x0 ~ U(-0.5, 0.5) mm and v0 ~ U(-0.25, 0.25) m/s. All drawn from ``np_random``.
    ``reset(options=...)`` may set ``frequency``, ``amplitude``, ``phase``, ``x0``, ``v0``
    or ``params`` (a dict of :class:`~frictiongym.envs.core.params.DamperParams` fields).

    ## Episode End

    Never terminates. Truncated after ``episode_duration`` seconds (default 0.25 s, i.e. 500
    control steps at 2 kHz) on every id; the registered ids set no ``max_episode_steps`` of
    their own (``gym.make(id, max_episode_steps=N)`` adds Gymnasium's TimeLimit on top), but
    every made env's ``spec.max_episode_steps`` is its scenario's episode length
    (``episode_duration * control_rate``: 1000 for ``episode_duration=1.0``,
    ``control_rate=1000``), for the wrappers and libraries that read it (``TimeAwareObservation``).

    ## Arguments

    ``preset`` ("paper" | "ideal"), ``params`` (dict of DamperParams overrides, SI: e.g.
    ``frequency`` Hz, ``amplitude`` N, ``friction_model`` "lugre" | "coulomb", ``mu_c``),
    ``control_rate`` (Hz, default 2000), ``episode_duration`` (s), ``reward_normalization``
    ("none" | "analytic" | "viscous"), ``full_state`` (bool), ``obs_noise`` (float),
    ``obs_range`` ("fixed" | "adaptive"), ``obs_frequency`` (bool), ``start``
    ("rest" | "random"), ``randomize`` (False, True for the Random ranges, or a dict of
    ``name: (low, high)`` over frequency, amplitude, mu_c), ``randomize_log`` (bool: the
    randomized frequency drawn log-uniformly), ``randomize_resonance`` (float in [0, 1]: the
    share of episodes drawn in the resonance band), ``excitation`` (the single tone by
    default, or a dict ``{"kind": "band", ...}`` of :mod:`frictiongym.envs.excitation`: tones,
    band, ou, sweep, transient, record), ``render_mode``; or
    ``scenario`` (a :class:`~frictiongym.envs.scenario.Scenario`) alone. Admissible ranges are
    in :mod:`frictiongym.envs.scenario`; bad values raise at construction.

    ```python
    import gymnasium as gym
    import frictiongym  # registers the ids
    env = gym.make("frictiongym/FrictionDamper-v0", params={"frequency": 100.0, "amplitude": 90.0})
    ```

    ## Version History

    * v0: initial release.
    """

    # "human" draws the frames in a matplotlib window: offered only where matplotlib is installed
    # (the core install has none; rgb_array needs numpy alone)
    metadata = {"render_modes": (["human"] if _HAS_MATPLOTLIB else []) + ["rgb_array"], "render_fps": 30}

    _spec: EnvSpec | None = None

    def __init__(self, render_mode: str | None = None, **kwargs: Any) -> None:
        #: the scenario this env runs (every keyword argument, validated)
        self.scenario: Scenario = scenario_from_env_kwargs(kwargs)
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode must be one of {self.metadata['render_modes']} or None, got {render_mode!r}")
        self.render_mode = render_mode
        n_obs = self.scenario.obs_size
        self.observation_space = spaces.Box(-OBS_BOUND, OBS_BOUND, (n_obs,), np.float32)
        self.action_space = spaces.Box(-1.0, 1.0, (1,), np.float32)
        self.params: DamperParams = self.scenario.params
        self._core = StepCore(self.scenario, 1)
        self._started = False
        self._steps = 0
        self._truncate_at = self.scenario.episode_steps
        self._renderer: Any = None

    @property
    def spec(self) -> EnvSpec | None:
        """The spec ``gym.make`` gave this env, with ``max_episode_steps`` set to the scenario's
        episode length (``episode_duration * control_rate`` steps) where the registered spec
        has none (the ids register none: the length depends on the keywords of each make).

        ``gym.make(env.spec)`` therefore adds a TimeLimit at that length, which truncates where
        the env does; to change the episode length make the env again from its id
        (``gym.make(id, episode_duration=...)``), not from this spec."""
        return self._spec

    @spec.setter
    def spec(self, value: EnvSpec | None) -> None:
        if value is not None and value.max_episode_steps is None:
            value = dataclasses.replace(value, max_episode_steps=int(self.scenario.episode_steps))
        self._spec = value

    # ------------------------------------------------------------------ API
    def reset(
        self, *, seed: int | None = None, options: Mapping[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        super().reset(seed=seed)
        self.params = self._core.start_episode(0, self.np_random, options)
        self._started = True
        self._steps = 0
        if self._renderer is not None:
            self._renderer.clear()
        return self._observe(), {"params": self.params, "time": 0.0}

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        # the usual action, a float (1,) array, takes the first branch: the step's Python work is
        # a few attribute reads around one kernel call (benchmarks/bench_env.py times it)
        if not self._started:
            raise RuntimeError("call reset() before step()")
        if type(action) is np.ndarray and action.shape == (1,) and action.dtype.kind in "fiu":
            a = float(action[0])
        else:
            a = _action_value(action)
        core = self._core
        reward = core.step_one(a, self._steps)
        self._steps = steps = self._steps + 1
        info = core.info_one()
        if self._renderer is not None:
            self._renderer.record(self)
        if self.render_mode == "human":
            self.render()
        obs = core.observation(0, self.np_random) if core.obs_noise > 0.0 else core.observation_one()
        return obs, reward, False, steps >= self._truncate_at, info

    @property
    def ledger(self) -> dict[str, float]:
        """Cumulative energy ledger since reset (J); ``residual`` is what it cannot account for."""
        return ledger_dict(self._core.ledger[0])

    @property
    def state(self) -> np.ndarray:
        """A copy of the simulator state vector (layout in :mod:`frictiongym.envs.core.layout`)."""
        return self._core.s[0].copy()

    @property
    def _s(self) -> np.ndarray:
        """The live state row (read by the renderer; empty before the first reset)."""
        return self._core.s[0] if self._started else np.zeros(0)

    def _observe(self) -> np.ndarray:
        core = self._core
        return core.observation(0, self.np_random) if core.obs_noise > 0.0 else core.observation_one()

    # ------------------------------------------------------------------ rendering
    def render(self) -> np.ndarray | None:
        if self.render_mode is None:
            gym.logger.warn("render() called without render_mode; pass render_mode='rgb_array' or 'human' to gym.make")
            return None
        from .rendering import DamperRenderer

        if self._renderer is None:
            self._renderer = DamperRenderer()
            if self._s.size:
                self._renderer.record(self)
        frame = self._renderer.draw(self)
        if self.render_mode == "human":
            self._renderer.show(frame)
            return None
        return frame

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None
