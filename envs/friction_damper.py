"""The semi-active friction damper as a Gymnasium environment."""

from __future__ import annotations

import importlib.util
import math
from collections.abc import Mapping
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from .core.layout import N_OUT, S_FF, S_FN, S_TIME, S_U
from .core.params import DamperParams
from .excitation import start_force, step_force
from .scenario import Scenario, scenario_from_env_kwargs
from .spaces import OBS_BOUND, obs_size
from .step_kernel import env_step, fill_obs, ledger_dict, new_ledger

_HAS_MATPLOTLIB = importlib.util.find_spec("matplotlib") is not None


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
    measured signals only, the force at the current instant and never a later one). With ``full_state=True`` two more entries: bristle deflection z / 10 um
    and friction force / 100 N. ``obs_noise`` adds Gaussian noise (std in scaled units).

    ## Rewards

    The friction power over the control step, in W: the exact integral of F_f v over the step
    (from the energy ledger) divided by its duration. With ``reward_normalization="analytic"``
    it is divided by the analytic constant-optimum power P_dis,max (Eq. 16), so 1.0 means "as
    good as the paper's optimum in harmonic balance". ``info`` carries ``p_dis`` (contact
    dissipation), ``p_fric``, ``p_inj``, ``p_visc`` (W), ``f_n``, ``u_n``, ``u_cmd``, ``f_fric``,
    ``action_saturated``, the cumulative ``ledger`` (J) with its closure ``residual``, and the
    step's counts of the integrator's two silent fallbacks: ``newton_failures`` (LuGre substeps
    whose Newton iteration hit its cap) and ``coulomb_no_friction`` (Coulomb substeps run without
    friction because stopping would need a driving friction force); both are 0 at the default
    step on every preset (``benchmarks/bench_reliability.py`` reports their rates).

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
    their own (``gym.make(id, max_episode_steps=N)`` adds Gymnasium's TimeLimit on top).

    ## Arguments

    ``preset`` ("paper" | "ideal"), ``frequency`` (Hz), ``amplitude`` (N), ``friction_model``
    ("lugre" | "coulomb"), ``params`` (dict of DamperParams overrides, or a DamperParams),
    ``control_rate`` (Hz, default 2000), ``episode_duration`` (s), ``reward_normalization``
    ("none" | "analytic"), ``full_state`` (bool), ``obs_noise`` (float), ``start``
    ("rest" | "random"), ``randomize`` (False, True for the Random ranges, or a dict of
    ``name: (low, high)`` over frequency, amplitude, mu_c), ``excitation`` (the single tone by
    default, or a dict ``{"kind": "band", ...}`` of :mod:`frictiongym.envs.excitation`: tones,
    band, ou, sweep, transient, record), ``render_mode``; or
    ``scenario`` (a :class:`~frictiongym.envs.scenario.Scenario`) alone. Admissible ranges are
    in :mod:`frictiongym.envs.scenario`; bad values raise at construction.

    ```python
    import gymnasium as gym
    import frictiongym  # registers the ids
    env = gym.make("frictiongym/FrictionDamper-v0", frequency=100.0, amplitude=90.0)
    ```

    ## Version History

    * v0: initial release.
    """

    # "human" draws the frames in a matplotlib window: offered only where matplotlib is installed
    # (the core install has none; rgb_array needs numpy alone)
    metadata = {"render_modes": (["human"] if _HAS_MATPLOTLIB else []) + ["rgb_array"], "render_fps": 30}

    def __init__(self, render_mode: str | None = None, **kwargs: Any) -> None:
        #: the scenario this env runs (every keyword argument, validated)
        self.scenario: Scenario = scenario_from_env_kwargs(kwargs)
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode must be one of {self.metadata['render_modes']} or None, got {render_mode!r}")
        self.render_mode = render_mode
        n_obs = obs_size(self.scenario.full_state)
        self.observation_space = spaces.Box(-OBS_BOUND, OBS_BOUND, (n_obs,), np.float32)
        self.action_space = spaces.Box(-1.0, 1.0, (1,), np.float32)
        self.params: DamperParams = self.scenario.params
        self._p = self.params.to_array()
        self._s = np.zeros(0)
        self._out = np.zeros(N_OUT)
        self._obs = np.zeros(n_obs, np.float32)
        self._ledger = np.zeros(0)
        self._reward_divisor = 1.0
        self._forcing: np.ndarray | None = None  # the episode's excitation samples (non-tone)
        self._u_min = self.params.u_min
        self._u_span = self.params.u_max - self.params.u_min
        self._steps = 0
        self._n_sub = self.scenario.n_sub
        self._truncate_at = self.scenario.episode_steps
        self._renderer: Any = None

    # ------------------------------------------------------------------ API
    def reset(
        self, *, seed: int | None = None, options: Mapping[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        super().reset(seed=seed)
        self.params, self._s, self._reward_divisor, self._forcing = self.scenario.episode(self.np_random, options)
        self._p = self.params.to_array()
        if self._forcing is not None:
            start_force(self._p, self._forcing)
        self._u_min = self.params.u_min
        self._u_span = self.params.u_max - self.params.u_min
        self._ledger = new_ledger(self._p, self._s)
        self._steps = 0
        fill_obs(self._p, self._s, self._obs)
        if self._renderer is not None:
            self._renderer.clear()
        return self._observe(), {"params": self.params, "time": 0.0}

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        if not self._s.size:
            raise RuntimeError("call reset() before step()")
        if type(action) is np.ndarray and action.shape == (1,):
            a = float(action[0])  # fast path for the usual (1,) array
        else:
            arr = np.asarray(action, dtype=np.float64)
            if arr.size != 1:
                raise ValueError(f"action must have shape (1,), got shape {arr.shape}")
            a = float(arr.reshape(-1)[0])
        if not math.isfinite(a):
            raise ValueError(f"action must be finite, got {action!r}")
        saturated = a < -1.0 or a > 1.0
        a = min(max(a, -1.0), 1.0)
        u = self._u_min + 0.5 * (a + 1.0) * self._u_span
        s = self._s
        if self._forcing is not None:
            step_force(self._p, self._forcing, self._steps)
        env_step(self._p, s, u, self._n_sub, self._out, self._ledger, self._obs)
        self._steps += 1
        # plain floats: cheaper than numpy scalars for a handful of values
        w_exc, w_visc, w_fric, d_fric, _, _, _, t, n_newton_fail, n_no_friction = self._out.tolist()
        st = s.tolist()
        truncated = self._steps >= self._truncate_at
        info = {
            "p_dis": d_fric / t,
            "p_fric": w_fric / t,
            "p_inj": w_exc / t,
            "p_visc": w_visc / t,
            "f_n": st[S_FN],
            "u_n": st[S_U],
            "u_cmd": u,
            "f_fric": st[S_FF],
            "action_saturated": saturated,
            "time": st[S_TIME],
            "newton_failures": int(n_newton_fail),
            "coulomb_no_friction": int(n_no_friction),
            "ledger": ledger_dict(self._ledger),
        }
        if self._renderer is not None:
            self._renderer.record(self)
        if self.render_mode == "human":
            self.render()
        obs = self._obs.copy() if self.scenario.obs_noise == 0.0 else self._observe()
        return obs, w_fric / t / self._reward_divisor, False, truncated, info

    @property
    def ledger(self) -> dict[str, float]:
        """Cumulative energy ledger since reset (J); ``residual`` is what it cannot account for."""
        return ledger_dict(self._ledger)

    @property
    def state(self) -> np.ndarray:
        """A copy of the simulator state vector (layout in :mod:`frictiongym.envs.core.layout`)."""
        return self._s.copy()

    def _observe(self) -> np.ndarray:
        if self.scenario.obs_noise > 0.0:
            noisy = self._obs + self.np_random.normal(0.0, self.scenario.obs_noise, self._obs.shape)
            return np.clip(noisy, -OBS_BOUND, OBS_BOUND).astype(np.float32)
        return self._obs.copy()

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
