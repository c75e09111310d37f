"""Physical parameters of the semi-active dry-friction damper, in SI units.

One frozen dataclass, :class:`DamperParams`, holds everything the simulator needs.
Every default is cited to the seed paper (Buaka, Masson, Micheau, *Determination of
normal force for optimal energy dissipation of harmonic disturbance in a semi-active
device*; "Table 1", "Section 4.3" ... below) or to the friction literature:

* [CdW95] C. Canudas de Wit, H. Olsson, K.J. Astrom, P. Lischinsky, "A new model for
  control of systems with friction", IEEE Trans. Automatic Control 40 (1995) 419-425.
* [Ols98] H. Olsson, K.J. Astrom, C. Canudas de Wit, M. Gafvert, P. Lischinsky,
  "Friction models and friction compensation", European J. Control 4 (1998) 176-195
  (velocity-dependent micro-damping sigma1(v) and the passivity conditions).

Two presets: :func:`paper_params` (piezo stacks driven by a voltage, Eq. 24, calibrated
against Table 3 in :mod:`.paper_calibration`) and :func:`ideal_params` (Table 1 mechanics with
the normal force commanded directly).

The actuator is described generically for the kernel by the affine map
``F_N = actuator_offset + actuator_gain * u`` with ``u`` in ``[u_min, u_max]``:
for the piezo preset ``u`` is the stack voltage U_N in V, ``actuator_offset`` the preload
F0 and ``actuator_gain = k_e / (k_e + k_pzt) * G_pzt`` (Eq. 24); for the ideal preset
``u`` is the normal force itself in N.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import Any, overload

import numpy as np
from numpy.typing import NDArray

from .layout import (
    N_PARAMS,
    P_AMP_BANDWIDTH,
    P_AMP_SLEW,
    P_AMPLITUDE,
    P_DAMPING,
    P_DT,
    P_F_EXT0,
    P_F_EXT1,
    P_FN_GAIN,
    P_FN_OFFSET,
    P_MASS,
    P_MODEL,
    P_MU_C,
    P_MU_S,
    P_OMEGA,
    P_PHASE,
    P_SIGMA0,
    P_SIGMA1,
    P_SIGMA2,
    P_STIFFNESS,
    P_U_MAX,
    P_U_MIN,
    P_V_D,
    P_V_S,
)
from .paper_calibration import preset_overrides

#: Codes of the friction models understood by the kernel (the value at ``layout.P_MODEL``).
FRICTION_MODELS = {"lugre": 0, "coulomb": 1}
#: Codes of the actuator kinds.
ACTUATORS = {"piezo": 0, "ideal": 1}

# Table 1 of the paper.
MASS_KG = 0.228
STIFFNESS_N_PER_M = 17.50e3
DAMPING_N_S_PER_M = 7.10

# Section 4.3 (stack identification at 200 V).
G_PZT_N_PER_V = 4.5
K_PZT_N_PER_M = 120e6  # 120 kN/mm
BLOCKING_FORCE_N = 900.0
FREE_STROKE_M = 8.0e-6
VOLTAGE_LIMIT_V = 200.0

# Table 2 (preload 90 N, 80 Hz): measured mean normal force at -200 V and +200 V.
TABLE2_FN_AT_MINUS_200V = 73.15
TABLE2_FN_AT_PLUS_200V = 114.94
PRELOAD_N = 90.0

# Section 4.4: mu ~ 0.5 and Stribeck velocity ~ 0.02 m/s.
MU_COULOMB = 0.5
STRIBECK_VELOCITY = 0.02

# [CdW95] simulation example: F_s/F_c = 1.5, pre-sliding deflection F_c/sigma0 = 10 um,
# sigma2/F_c = 0.4 s/m; sigma1 chosen for a bristle damping ratio of 1/2 (sigma1 = sqrt(sigma0 m)).
STICTION_RATIO = 1.5
PRESLIDING_DEFLECTION_M = 1.0e-5
VISCOUS_FRICTION_PER_MU = 0.4
BRISTLE_DAMPING_RATIO = 0.5

#: Admissible excitation frequencies (Hz): 1 Hz keeps a period within an hour-long episode's
#: reach; 1 kHz is far above the device's 44 Hz resonance (Table 1) and the paper's 80 Hz tests.
MIN_FREQUENCY = 1.0
MAX_FREQUENCY = 1000.0
#: Largest admissible excitation amplitude (N): 100x the paper's 55-100 N (Tables 2-3), so no
#: state can overflow in a float64 episode.
MAX_AMPLITUDE = 1.0e4

# Default integrator step, from the convergence study in tests/test_convergence.py (LuGre, ideal
# preset, F = 80 N, against solve_ivp rtol 1e-10; relative error of energy per cycle / x_rms):
#   scenario (f Hz, F_N N)     dt = 4e-5          dt = 2e-5          dt = 1e-5
#   stick (80, 200)            5.0e-05/1.1e-03    1.5e-05/6.4e-05    8.5e-07/1.9e-05
#   stick-slip (80, 115)       3.7e-04/3.7e-04    8.7e-05/8.7e-05    3.0e-05/2.9e-05
#   gross slip (80, 40)        8.1e-05/4.5e-05    2.8e-05/1.7e-05    1.3e-06/1.9e-07
#   resonance (45, 90)         7.6e-06/8.0e-06    1.2e-06/1.7e-06    2.9e-07/4.1e-07
#   low (10, 90)               1.5e-05/1.2e-05    3.7e-06/2.9e-06    9.3e-07/7.4e-07
#   high (200, 90)             3.3e-05/1.6e-04    2.8e-04/2.9e-04    2.9e-05/1.2e-05
# 2e-5 s is the largest of these steps that keeps every error <= 1e-3 (4e-5 fails "stick").
DEFAULT_DT = 2.0e-5


def table2_gain() -> float:
    """Normal force per volt k_e/(k_e+k_pzt)*G_pzt (N/V) spanning Table 2's 73.15-114.94 N."""
    return (TABLE2_FN_AT_PLUS_200V - TABLE2_FN_AT_MINUS_200V) / (2.0 * VOLTAGE_LIMIT_V)


def table2_contact_stiffness() -> float:
    """Equivalent device stiffness k_e (N/m) for which Eq. 23 gives :func:`table2_gain`."""
    ratio = table2_gain() / G_PZT_N_PER_V  # k_e / (k_e + k_pzt)
    return ratio / (1.0 - ratio) * K_PZT_N_PER_M


def default_sigma1(sigma0: float, mass: float, normal_force: float) -> float:
    """Bristle damping per unit normal force (s/m) giving damping ratio 1/2 at ``normal_force``.

    [CdW95] picks sigma1 = sqrt(sigma0 m) for their unit-load example; with the paper's
    load-normalized Eq. (5a) the bristle mode has stiffness sigma0*F_N and mass m, hence
    sigma1 = 2 zeta sqrt(sigma0 m / F_N).
    """
    return 2.0 * BRISTLE_DAMPING_RATIO * math.sqrt(sigma0 * mass / normal_force)


def _check_positive(name: str, value: float, allow_inf: bool = False) -> None:
    if not (isinstance(value, (int, float, np.floating, np.integer)) and not isinstance(value, bool)):
        raise ValueError(f"{name} must be a real number, got {value!r}")
    if math.isnan(value) or value <= 0.0 or (math.isinf(value) and not allow_inf):
        rng = "(0, inf]" if allow_inf else "(0, inf)"
        raise ValueError(f"{name} must lie in {rng}, got {value!r}")


def _check_range(name: str, value: float, lo: float, hi: float, lo_open: bool = False) -> None:
    if not (isinstance(value, (int, float, np.floating, np.integer)) and not isinstance(value, bool)):
        raise ValueError(f"{name} must be a real number, got {value!r}")
    bad_lo = value <= lo if lo_open else value < lo
    if math.isnan(value) or bad_lo or value > hi:
        left = "(" if lo_open else "["
        raise ValueError(f"{name} must lie in {left}{lo:g}, {hi:g}], got {value!r}")


@dataclass(frozen=True)
class DamperParams:
    """All parameters of one damper scenario (SI units). Build with :func:`paper_params` or
    :func:`ideal_params`; change with :meth:`replace`. Invalid values raise ``ValueError``
    naming the field and its admissible range.

    Mechanics (Eq. 1, Table 1): ``mass`` m (kg), ``stiffness`` k (N/m), ``damping`` c (N s/m).

    Excitation ``F cos(2 pi f t + phase)`` (Section 3.1): ``frequency`` f (Hz, admissible
    [MIN_FREQUENCY, MAX_FREQUENCY] = [1, 1000]; the convergence study of the default step covers
    10-200 Hz, and ``dt`` must also give 20 substeps per period), ``amplitude`` F (N, admissible
    [0, MAX_AMPLITUDE] = [0, 10000]), ``phase`` (rad).

    Friction, Eq. (5a)-(5c) normalized by the normal force: ``mu_c`` = F_c (Coulomb level,
    dimensionless; Eq. 6 identifies F_c with mu), ``mu_s`` = F_s (stiction level), ``v_s``
    Stribeck velocity (m/s), ``sigma0`` bristle stiffness per unit normal force (1/m),
    ``sigma1`` bristle damping per unit normal force (s/m), ``sigma2`` viscous friction per unit
    normal force (s/m), ``v_d`` velocity scale of the micro-damping sigma1(v) =
    sigma1 exp(-(v/v_d)^2) [Ols98] (``inf`` = constant sigma1).
    ``friction_model`` is ``"lugre"`` (Eq. 5) or ``"coulomb"`` (Eq. 6).

    Actuator (Section 3.4): ``actuator`` ``"piezo"`` (voltage, Eq. 24) or ``"ideal"`` (force).
    ``preload`` F0 (N), ``g_pzt`` (N/V), ``k_pzt`` and ``k_e`` (N/m), ``u_min``/``u_max`` command
    range (V for piezo, N for ideal), ``blocking_force`` and ``free_stroke`` (stack
    applicability region, Section 4.3). ``pad_force_loss`` (N, piezo only) is the part of the
    measured normal force that does not act on the friction pads (taken up by the frame and
    guides): the pads see ``F_N - pad_force_loss``; 0 (default) means all of it acts on them.
    ``amp_bandwidth`` (Hz) and ``amp_slew_rate``
    (command units per s) describe the amplifier as a first-order lag with a rate limit;
    ``inf`` for both is an ideal amplifier.

    Integration: ``dt`` fixed substep (s) of the implicit-midpoint integrator.
    """

    mass: float = MASS_KG
    stiffness: float = STIFFNESS_N_PER_M
    damping: float = DAMPING_N_S_PER_M
    frequency: float = 80.0
    amplitude: float = 80.0
    phase: float = 0.0
    friction_model: str = "lugre"
    mu_c: float = MU_COULOMB
    mu_s: float = MU_COULOMB * STICTION_RATIO
    v_s: float = STRIBECK_VELOCITY
    sigma0: float = MU_COULOMB / PRESLIDING_DEFLECTION_M
    sigma1: float = field(default=float("nan"))  # nan -> default_sigma1 at the preload
    sigma2: float = VISCOUS_FRICTION_PER_MU * MU_COULOMB
    v_d: float = STRIBECK_VELOCITY
    actuator: str = "piezo"
    preload: float = PRELOAD_N
    g_pzt: float = G_PZT_N_PER_V
    k_pzt: float = K_PZT_N_PER_M
    k_e: float = field(default_factory=table2_contact_stiffness)
    u_min: float = -VOLTAGE_LIMIT_V
    u_max: float = VOLTAGE_LIMIT_V
    blocking_force: float = BLOCKING_FORCE_N
    free_stroke: float = FREE_STROKE_M
    pad_force_loss: float = 0.0
    amp_bandwidth: float = math.inf
    amp_slew_rate: float = math.inf
    dt: float = DEFAULT_DT

    def __post_init__(self) -> None:
        if isinstance(self.sigma1, float) and math.isnan(self.sigma1):
            # Default: bristle damping ratio 1/2 at the nominal 90 N load (abs() so that a bad
            # sigma0 or mass is reported by validate(), not by sqrt).
            # Non-numbers are left for validate() to name.
            if all(isinstance(v, (int, float, np.floating, np.integer)) for v in (self.sigma0, self.mass)):
                object.__setattr__(self, "sigma1", default_sigma1(abs(self.sigma0), abs(self.mass), PRELOAD_N))
        self.validate()

    # ------------------------------------------------------------------ validation
    def validate(self) -> None:
        """Raise ``ValueError`` naming the first inadmissible field and its admissible range."""
        for name in ("mass", "stiffness", "dt", "sigma0", "v_s", "frequency"):
            _check_positive(name, getattr(self, name))
        _check_range("frequency", self.frequency, MIN_FREQUENCY, MAX_FREQUENCY)
        _check_range("amplitude", self.amplitude, 0.0, MAX_AMPLITUDE)
        for name in ("damping", "amplitude", "sigma1", "sigma2"):
            _check_range(name, getattr(self, name), 0.0, math.inf)
            if math.isinf(getattr(self, name)):
                raise ValueError(f"{name} must lie in [0, inf) (finite), got {getattr(self, name)!r}")
        _check_range("phase", self.phase, -1e6, 1e6)
        # isinstance first: an unhashable value ({} or [1]) would raise "unhashable type" naming no field
        if not isinstance(self.friction_model, str) or self.friction_model not in FRICTION_MODELS:
            raise ValueError(
                f"friction_model must be one of {sorted(FRICTION_MODELS)}, got {repr(self.friction_model)[:200]}"
            )
        if not isinstance(self.actuator, str) or self.actuator not in ACTUATORS:
            raise ValueError(f"actuator must be one of {sorted(ACTUATORS)}, got {repr(self.actuator)[:200]}")
        _check_range("mu_c", self.mu_c, 0.0, 10.0, lo_open=True)
        _check_range("mu_s", self.mu_s, self.mu_c, 10.0)
        _check_positive("v_d", self.v_d, allow_inf=True)
        _check_positive("amp_bandwidth", self.amp_bandwidth, allow_inf=True)
        _check_positive("amp_slew_rate", self.amp_slew_rate, allow_inf=True)
        self._validate_passivity()
        self._validate_actuator()
        self._validate_step()

    def _validate_passivity(self) -> None:
        # The discrete dissipation of the LuGre element is a quadratic form in the normalized
        # bristle state u = sign(v) z / g(v) (see kernel docs):
        #   sigma0 g |v| u^2 - sigma1(v) v^2 u + (sigma1(v) + sigma2) v^2 >= 0 for every u
        # holds if sigma1(v) |v| <= 4 sigma0 g(v) for all v; since sigma0 g >= F_c this is
        # guaranteed by max_v sigma1 exp(-(v/v_d)^2) |v| = sigma1 v_d / sqrt(2e) <= 4 F_c.
        # With a constant sigma1 (v_d = inf) the classical condition of [Ols98] applies instead:
        # sigma2 >= sigma1 (F_s - F_c) / F_c.
        if self.friction_model != "lugre":
            return
        classical = self.sigma2 >= self.sigma1 * (self.mu_s - self.mu_c) / self.mu_c
        if math.isinf(self.v_d):
            if not classical:
                raise ValueError(
                    "sigma1 violates the LuGre passivity condition sigma2 >= sigma1 (mu_s - mu_c) / mu_c "
                    f"(sigma1 must lie in [0, {self.sigma2 * self.mu_c / (self.mu_s - self.mu_c):g}] s/m "
                    "for a constant sigma1); set a finite v_d for a velocity-dependent sigma1"
                )
            return
        bound = 4.0 * self.mu_c * math.sqrt(2.0 * math.e)
        if not classical and self.sigma1 * self.v_d > bound:
            raise ValueError(
                f"sigma1 * v_d must lie in [0, {bound:g}] (4 mu_c sqrt(2e)) for a passive LuGre element, "
                f"got sigma1={self.sigma1:g} s/m, v_d={self.v_d:g} m/s"
            )

    def _validate_actuator(self) -> None:
        for name in ("u_min", "u_max", "preload"):
            _check_range(name, getattr(self, name), -1e9, 1e9)
        if not self.u_min < self.u_max:
            raise ValueError(f"u_min must be smaller than u_max, got u_min={self.u_min!r}, u_max={self.u_max!r}")
        # The stack constants are checked for both actuators (unused by the ideal one, but a NaN
        # or a negative stiffness is never admissible).
        for name in ("g_pzt", "k_pzt", "k_e", "blocking_force", "free_stroke"):
            _check_positive(name, getattr(self, name))
        if self.actuator == "ideal":
            _check_range("u_min", self.u_min, 0.0, math.inf)
            if self.pad_force_loss != 0.0:
                raise ValueError(
                    f"pad_force_loss must be 0 for the ideal actuator (piezo only), got {self.pad_force_loss!r}"
                )
            return
        _check_range("u_min", self.u_min, -VOLTAGE_LIMIT_V, VOLTAGE_LIMIT_V)
        _check_range("u_max", self.u_max, -VOLTAGE_LIMIT_V, VOLTAGE_LIMIT_V)
        _check_range("preload", self.preload, 0.0, self.blocking_force)
        _check_range("pad_force_loss", self.pad_force_loss, 0.0, self.preload)
        # Section 4.3: the stack operating point must stay inside the applicability region,
        # below the line from the blocking force (zero stroke) to the free stroke (zero force).
        f_max = self.preload + self.actuator_gain * self.u_max
        if f_max > self.blocking_force:
            raise ValueError(
                f"preload + gain*u_max = {f_max:g} N exceeds the stack blocking force {self.blocking_force:g} N "
                f"(preload must lie in [0, {self.blocking_force - self.actuator_gain * self.u_max:g}] N)"
            )
        stroke = (self.g_pzt * self.u_max - f_max) / self.k_pzt
        if stroke > self.free_stroke:
            raise ValueError(
                f"stack stroke {stroke:g} m at u_max exceeds free_stroke = {self.free_stroke:g} m, outside the "
                f"applicability region of Section 4.3 (free_stroke must lie in [{stroke:g}, inf) m here)"
            )

    def _validate_step(self) -> None:
        period = 1.0 / self.frequency
        if self.dt > period / 20.0:
            raise ValueError(f"dt must lie in (0, {period / 20.0:g}] s (20 substeps per excitation period)")
        # The implicit-midpoint residual is strictly increasing (unique solution) when the inertia
        # term 2m/dt dominates the largest negative slope of the friction law (Stribeck effect).
        if self.friction_model == "lugre":
            fn_max = self.normal_force_max
            slope = fn_max * (self.mu_s - self.mu_c) / self.v_s * math.sqrt(2.0 / math.e)
            slope += fn_max * self.sigma1 * 2.0  # micro-damping term, generous bound
            if 2.0 * self.mass / self.dt <= slope:
                raise ValueError(
                    f"dt must lie in (0, {2.0 * self.mass / slope:g}] s for a unique implicit step with "
                    "these friction parameters"
                )

    # ------------------------------------------------------------------ derived values
    @property
    def omega(self) -> float:
        """Excitation angular frequency (rad/s)."""
        return 2.0 * math.pi * self.frequency

    @property
    def natural_frequency(self) -> float:
        """Undamped natural frequency sqrt(k/m)/(2 pi) (Hz): 44.1 Hz for Table 1, 28.2 Hz for
        the calibrated paper preset's effective mass."""
        return math.sqrt(self.stiffness / self.mass) / (2.0 * math.pi)

    @property
    def actuator_offset(self) -> float:
        """Pad normal force at u = 0 (N): the preload F0 less ``pad_force_loss`` for the piezo
        stacks, 0 for the ideal actuator."""
        return self.preload - self.pad_force_loss if self.actuator == "piezo" else 0.0

    @property
    def actuator_gain(self) -> float:
        """dF_N/du: k_e/(k_e+k_pzt)*G_pzt in N/V (Eq. 24), or 1 for the ideal actuator."""
        if self.actuator == "piezo":
            return self.k_e / (self.k_e + self.k_pzt) * self.g_pzt
        return 1.0

    @overload
    def normal_force(self, u: float) -> float: ...
    @overload
    def normal_force(self, u: NDArray[np.float64]) -> NDArray[np.float64]: ...
    def normal_force(self, u: float | NDArray[np.float64]) -> float | NDArray[np.float64]:
        """Normal force on the pads (N) for command ``u`` (V or N), Eq. (24) less ``pad_force_loss``;
        negative means contact lost."""
        return self.actuator_offset + self.actuator_gain * u

    @overload
    def measured_normal_force(self, u: float) -> float: ...
    @overload
    def measured_normal_force(self, u: NDArray[np.float64]) -> NDArray[np.float64]: ...
    def measured_normal_force(self, u: float | NDArray[np.float64]) -> float | NDArray[np.float64]:
        """Normal force (N) the force sensors read at command ``u``: Eq. (24), F0 + gain u,
        i.e. :meth:`normal_force` plus ``pad_force_loss``."""
        return self.normal_force(u) + self.pad_force_loss

    def command_for_normal_force(self, f_n: float) -> float:
        """Inverse of :meth:`normal_force`: the command (V or N) that gives ``f_n`` (not clipped)."""
        return (f_n - self.actuator_offset) / self.actuator_gain

    @property
    def normal_force_max(self) -> float:
        return max(self.normal_force(self.u_min), self.normal_force(self.u_max), 0.0)

    @property
    def normal_force_min(self) -> float:
        return min(self.normal_force(self.u_min), self.normal_force(self.u_max))

    def replace(self, **changes: Any) -> DamperParams:
        """A copy with ``changes`` applied (validated). ``sigma1`` keeps its value unless given."""
        return dataclasses.replace(self, **changes)

    def to_array(self) -> NDArray[np.float64]:
        """The float64 vector (length ``layout.N_PARAMS``) the jitted kernel reads, indexed by the
        ``P_*`` constants of :mod:`.layout`; SI units, the excitation as angular frequency (rad/s)."""
        a = np.empty(N_PARAMS, dtype=np.float64)
        a[P_MASS] = self.mass
        a[P_STIFFNESS] = self.stiffness
        a[P_DAMPING] = self.damping
        a[P_OMEGA] = 2.0 * math.pi * self.frequency
        a[P_AMPLITUDE] = self.amplitude
        a[P_PHASE] = self.phase
        a[P_MODEL] = float(FRICTION_MODELS[self.friction_model])
        a[P_MU_C] = self.mu_c
        a[P_MU_S] = self.mu_s
        a[P_V_S] = self.v_s
        a[P_SIGMA0] = self.sigma0
        a[P_SIGMA1] = self.sigma1
        a[P_SIGMA2] = self.sigma2
        a[P_V_D] = self.v_d
        a[P_FN_OFFSET] = self.actuator_offset
        a[P_FN_GAIN] = self.actuator_gain
        a[P_U_MIN] = self.u_min
        a[P_U_MAX] = self.u_max
        a[P_AMP_BANDWIDTH] = self.amp_bandwidth
        a[P_AMP_SLEW] = self.amp_slew_rate
        a[P_DT] = self.dt
        a[P_F_EXT0] = 0.0  # set per control step by the envs for non-tone excitation
        a[P_F_EXT1] = 0.0
        return a


def _reject_unknown_fields(overrides: dict[str, object]) -> None:
    known = {f.name for f in dataclasses.fields(DamperParams)}
    unknown = sorted(set(overrides) - known)
    if unknown:
        raise ValueError(f"unknown DamperParams field(s) {unknown}; the fields are {sorted(known)}")


def paper_params(**overrides: object) -> DamperParams:
    """The paper's device at the measured operating point of Table 3 (80 Hz, preload 100 N).

    Section 4.3 stacks and Table 1's stiffness, with the values calibrated against Table 3 in
    :mod:`.paper_calibration`: F = 55.91 N, mu_c = 0.5413, 51.13 N of the measured normal force
    off the pads, sigma0 = 6.520e4 1/m, c = 49.10 N s/m, effective mass 0.5558 kg,
    F0 = 106.82 N and k_e = 3.722e6 N/m (0.135 N/V, Eq. 24). Residuals against Table 3 at its
    nine voltages: at most 7.7 % (P_dis) and 10.5 % (x_rms) of the largest measured value;
    best constant voltage -50 V, as measured. The uncalibrated
    literature values remain the :class:`DamperParams` defaults (and the ideal preset's)."""
    _reject_unknown_fields(overrides)
    kw: dict[str, object] = dict(preset_overrides())
    kw.update(overrides)
    return DamperParams(**kw)  # type: ignore[arg-type]


#: Largest normal force of the ideal actuator (N): the paper's largest measured normal force
#: is about 150 N (Section 4.5); 200 N also blocks the default 80 N excitation (pi F/(4 mu) = 126 N).
IDEAL_FN_MAX = 200.0


def ideal_params(**overrides: object) -> DamperParams:
    """The same mechanics and friction with an ideal actuator: F_N commanded directly in
    [0, IDEAL_FN_MAX] N, no amplifier dynamics."""
    _reject_unknown_fields(overrides)
    kw: dict[str, object] = {"actuator": "ideal", "u_min": 0.0, "u_max": IDEAL_FN_MAX, "preload": 0.0}
    kw.update(overrides)
    return DamperParams(**kw)  # type: ignore[arg-type]


PRESETS = {"paper": paper_params, "ideal": ideal_params}


def make_params(preset: str = "paper", **overrides: object) -> DamperParams:
    """Parameters of a named preset (``"paper"`` or ``"ideal"``) with ``overrides``."""
    if preset not in PRESETS:
        raise ValueError(f"preset must be one of {sorted(PRESETS)}, got {preset!r}")
    return PRESETS[preset](**overrides)
