"""Excitation families beyond the single tone: specs, validation, seeded realizations.

The single tone ``F cos(2 pi f t + phase)`` (kind ``"tone"``) is what the kernel computes
itself, analytically, from :class:`~frictiongym.envs.core.params.DamperParams`; it needs no
samples. Every other family is **realized per episode** from the episode's generator as the
force at the control instants ``t_k = k / control_rate``, ``k = 0 .. episode_steps``
(:func:`realize`, ``episode_steps + 1`` values, N), and the kernel applies the
**piecewise-linear interpolant** of these samples: during control step k the force goes
linearly from ``rec[k]`` to ``rec[k+1]`` (``p[P_F_EXT0]``, ``p[P_F_EXT1]``, see
:mod:`frictiongym.envs.core.kernel`). That interpolant *is* the applied force (the energy
ledger books its work exactly), not an approximation of a continuous-time signal. What the
definition costs: a component at frequency f of the sampled signal comes out of the linear
interpolation attenuated by ``sinc^2(f / control_rate)`` (``sinc(x) = sin(pi x)/(pi x)``),
with images at ``control_rate +- f``. At the default 2 kHz: 0.17 % at 45 Hz, 3.2 % at 200 Hz,
19 % at 500 Hz; frequencies must stay below the Nyquist frequency ``control_rate / 2``
(checked, ``ValueError``). The envs' observation holds the force at the current control
instant only (``rec[k]``), never a later sample.

Families (``kind``; every field in SI units, checked with a ``ValueError`` naming the field and
its admissible range):

=============  ======================================================================  ============
kind           force                                                                   random draws
=============  ======================================================================  ============
``tone``       ``F cos(2 pi f t + phase)`` of DamperParams (the kernel's, no samples)  phase
``tones``      ``sum_i A_i cos(2 pi f_i t + phi_i)``                                   phases phi_i
``band``       white noise through a 2nd-order band-pass (centre, -3 dB bandwidth),    the noise
               scaled to the RMS force, stationary from t = 0
``ou``         Ornstein-Uhlenbeck (correlation time, RMS), stationary from t = 0       the noise
``sweep``      ``A cos(phi(t))``, f(t) from f_start to f_end, linear or logarithmic    start phase
``transient``  a half-sine pulse (peak, width) or a burst of n cycles, then 0 (the     onset jitter
               damper decays freely)
``record``     a recorded (time, force) signal from CSV/NPY, resampled linearly        offset
=============  ======================================================================  ============

Each family draws from the generator only what its own realization needs, in a fixed order,
so a seed reproduces the realization.
"""

from __future__ import annotations

import csv
import dataclasses
import hashlib
import math
import warnings
from collections.abc import Mapping
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path
from typing import Any, ClassVar

import numpy as np
from numba import njit

from .core.layout import P_F_EXT0, P_F_EXT1

#: Largest admissible force level of any family (N); the same bound as the tone's amplitude.
MAX_FORCE = 1e4
#: Largest admissible frequency (Hz) of a spec (further limited to below control_rate/2).
MAX_FREQUENCY = 1e5
#: Most tones of a ``tones`` spec.
MAX_TONES = 64
#: Shortest admissible pulse width, in control periods: the interpolant of fewer samples is
#: not a half-sine any more.
MIN_PULSE_PERIODS = 4


def _cut(value: Any) -> str:
    """``repr(value)`` cut to 200 characters for an error message (a file may hold huge values)."""
    text = repr(value)
    return text if len(text) <= 200 else f"{text[:200]}... ({len(text)} characters)"


def _real(name: str, value: Any, lo: float, hi: float, lo_open: bool = False) -> float:
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise TypeError(f"excitation {name} must be a real number, got {type(value).__name__} {_cut(value)}")
    v = float(value)
    if not math.isfinite(v) or (v <= lo if lo_open else v < lo) or v > hi:
        raise ValueError(f"excitation {name} must lie in {'(' if lo_open else '['}{lo:g}, {hi:g}], got {_cut(value)}")
    return v


def _below_nyquist(name: str, f: float, control_rate: float) -> None:
    if f >= 0.5 * control_rate:
        raise ValueError(
            f"excitation {name} must lie below the Nyquist frequency control_rate/2 = {0.5 * control_rate:g} Hz, "
            f"got {f:g} Hz"
        )


def _times(control_rate: float, episode_steps: int) -> np.ndarray:
    return np.arange(episode_steps + 1, dtype=np.float64) / control_rate


# ---------------------------------------------------------------------------- families
@dataclass(frozen=True)
class Tone:
    """The single tone of :class:`~frictiongym.envs.core.params.DamperParams` (frequency,
    amplitude; the phase drawn per episode). The kernel computes it: :meth:`realize` gives ``None``."""

    kind: ClassVar[str] = "tone"

    def realize(self, rng: np.random.Generator, control_rate: float, episode_steps: int) -> np.ndarray | None:
        return None

    @property
    def label(self) -> str:
        return "tone"


@dataclass(frozen=True)
class Tones:
    """A sum of tones ``sum_i A_i cos(2 pi f_i t + phi_i)``, each phase uniform in [0, 2 pi).

    Attributes:
        frequencies: f_i (Hz), each in (0, control_rate/2).
        amplitudes: A_i (N), each in [0, MAX_FORCE]; as many as frequencies.
    """

    frequencies: tuple[float, ...] = (40.0, 80.0)
    amplitudes: tuple[float, ...] = (40.0, 40.0)
    kind: ClassVar[str] = "tones"

    def __post_init__(self) -> None:
        for name in ("frequencies", "amplitudes"):
            value = getattr(self, name)
            if isinstance(value, (str, bytes)) or not hasattr(value, "__len__"):
                raise TypeError(f"excitation {name} must be a list of numbers, got {_cut(value)}")
        if not 1 <= len(self.frequencies) <= MAX_TONES:
            raise ValueError(f"excitation frequencies must hold 1 to {MAX_TONES} values, got {len(self.frequencies)}")
        if len(self.amplitudes) != len(self.frequencies):
            raise ValueError(
                f"excitation amplitudes must hold one value per frequency ({len(self.frequencies)}), "
                f"got {len(self.amplitudes)}"
            )
        f = tuple(_real(f"frequencies[{i}]", v, 0.0, MAX_FREQUENCY, True) for i, v in enumerate(self.frequencies))
        a = tuple(_real(f"amplitudes[{i}]", v, 0.0, MAX_FORCE) for i, v in enumerate(self.amplitudes))
        object.__setattr__(self, "frequencies", f)
        object.__setattr__(self, "amplitudes", a)

    def realize(self, rng: np.random.Generator, control_rate: float, episode_steps: int) -> np.ndarray:
        for i, f in enumerate(self.frequencies):
            _below_nyquist(f"frequencies[{i}]", f, control_rate)
        phases = rng.uniform(0.0, 2.0 * math.pi, len(self.frequencies))
        t = _times(control_rate, episode_steps)
        out = np.zeros_like(t)
        for f, a, ph in zip(self.frequencies, self.amplitudes, phases, strict=True):
            out += a * np.cos(2.0 * math.pi * f * t + ph)
        return out

    @property
    def label(self) -> str:
        return "tones" + "+".join(f"{f:g}" for f in self.frequencies) + "Hz"


def _expm2(a: np.ndarray, t: float) -> np.ndarray:
    """exp(a t) of a real 2x2 matrix, in closed form (Cayley-Hamilton):
    ``e^{tau t/2} [cosh(s t) I + sinh(s t)/s (a - tau/2 I)]``, ``s = sqrt(tau^2/4 - det a)``."""
    tau = float(np.trace(a))
    det = float(np.linalg.det(a))
    disc = 0.25 * tau * tau - det
    st = math.sqrt(abs(disc)) * t
    if st < 1e-8:  # critically damped: sinh(st)/s -> t
        ch, sh_s = 1.0, t
    elif disc > 0.0:
        ch, sh_s = math.cosh(st), math.sinh(st) / math.sqrt(disc)
    else:
        ch, sh_s = math.cos(st), math.sin(st) / math.sqrt(-disc)
    return math.exp(0.5 * tau * t) * (ch * np.eye(2) + sh_s * (a - 0.5 * tau * np.eye(2)))


@njit(cache=True)
def _recursion(phi: np.ndarray, lq: np.ndarray, x0: np.ndarray, noise: np.ndarray, out_row: int) -> np.ndarray:
    """``x_{k+1} = phi x_k + lq noise_k`` from ``x0``; returns entry ``out_row`` of every x_k.
    Jitted (like the kernel): a Python loop would cost about 1 ms per 500-step episode, which
    the vector env pays at every autoreset."""
    n, d = noise.shape
    x = x0.copy()
    y = np.empty(n + 1)
    y[0] = x[out_row]
    xn = np.empty(d)
    for k in range(n):
        for i in range(d):
            acc = 0.0
            for j in range(d):
                acc += phi[i, j] * x[j] + lq[i, j] * noise[k, j]
            xn[i] = acc
        x[:] = xn
        y[k + 1] = x[out_row]
    return y


def _sqrt_psd(q: np.ndarray) -> np.ndarray:
    """A square root L (L L^T = q) of a symmetric positive semi-definite 2x2 matrix."""
    vals, vecs = np.linalg.eigh(0.5 * (q + q.T))
    return vecs * np.sqrt(np.clip(vals, 0.0, None))


@lru_cache(maxsize=64)
def _band_transition(
    centre: float, bandwidth: float, dt: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """:meth:`Band.transition`, cached (every episode of a scenario uses the same matrices)."""
    w0 = 2.0 * math.pi * centre
    zeta = bandwidth / (2.0 * centre)
    a = np.array([[0.0, 1.0], [-w0 * w0, -2.0 * zeta * w0]])
    p = np.diag([1.0 / (w0 * w0), 1.0])
    phi = _expm2(a, dt)
    out = (phi, _sqrt_psd(p - phi @ p @ phi.T), p, _sqrt_psd(p))
    for m in out:
        m.flags.writeable = False
    return out


@dataclass(frozen=True)
class Band:
    """Band-limited random force: Gaussian white noise through the second-order band-pass
    ``H(s) = 2 zeta w0 s / (s^2 + 2 zeta w0 s + w0^2)``, ``w0 = 2 pi centre``,
    ``zeta = bandwidth / (2 centre)``, scaled to the RMS force.

    The state (x, y) of ``dx = y dt``, ``dy = (-w0^2 x - 2 zeta w0 y) dt + q dW`` is a
    two-dimensional Ornstein-Uhlenbeck process (Gardiner, *Stochastic Methods*, 4th ed. 2009,
    Sec. 4.5.6); the force is y, whose power spectrum ``q^2 w^2 / ((w0^2 - w^2)^2 + (2 zeta w0 w)^2)``
    peaks at w0 with half-power points exactly ``2 zeta w0`` apart (the -3 dB bandwidth), and
    whose stationary variance is ``q^2 / (4 zeta w0)`` (the velocity of a white-noise-driven
    oscillator, Crandall & Mark, *Random Vibration in Mechanical Systems*, 1963, Ch. 2).
    Sampled exactly at the control instants: ``X_{k+1} = Phi X_k + L n_k`` with ``Phi = exp(A dt)``
    and ``L L^T = P - Phi P Phi^T``, P the stationary covariance (``diag(var_y / w0^2, var_y)``),
    and started in it (``X_0 ~ N(0, P)``): stationary from the first sample.

    Attributes:
        centre: centre frequency (Hz), below control_rate/2.
        bandwidth: -3 dB bandwidth (Hz), in (0, 2 MAX_FREQUENCY].
        rms: RMS force (N).
    """

    centre: float = 45.0
    bandwidth: float = 20.0
    rms: float = 40.0
    kind: ClassVar[str] = "band"

    def __post_init__(self) -> None:
        object.__setattr__(self, "centre", _real("centre", self.centre, 0.0, MAX_FREQUENCY, True))
        object.__setattr__(self, "bandwidth", _real("bandwidth", self.bandwidth, 0.0, 2.0 * MAX_FREQUENCY, True))
        object.__setattr__(self, "rms", _real("rms", self.rms, 0.0, MAX_FORCE))

    def transition(self, dt: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """(Phi, L, P, sqrt P) of the exact update over ``dt`` s for a unit RMS (class docstring)."""
        return _band_transition(self.centre, self.bandwidth, dt)

    def realize(self, rng: np.random.Generator, control_rate: float, episode_steps: int) -> np.ndarray:
        _below_nyquist("centre", self.centre, control_rate)
        phi, lq, _, p_half = self.transition(1.0 / control_rate)
        noise = rng.standard_normal((episode_steps + 1, 2))
        x0 = p_half @ noise[0]
        return self.rms * _recursion(phi, lq, x0, noise[1:], 1)

    @property
    def label(self) -> str:
        return f"band{self.centre:g}Hz"


@dataclass(frozen=True)
class OrnsteinUhlenbeck:
    """Ornstein-Uhlenbeck force ``dF = -F/tau dt + rms sqrt(2/tau) dW``: exponentially
    correlated (``E[F(t) F(t+s)] = rms^2 exp(-|s|/tau)``), low-pass (corner ``1/(2 pi tau)`` Hz).

    Sampled exactly (Gillespie, Phys. Rev. E 54, 2084, 1996, Eq. 2.47):
    ``F_{k+1} = F_k e^{-dt/tau} + rms sqrt(1 - e^{-2 dt/tau}) n_k``, started stationary
    (``F_0 ~ N(0, rms^2)``).

    Attributes:
        correlation_time: tau (s), in (0, 3600].
        rms: RMS force (N).
    """

    correlation_time: float = 0.005
    rms: float = 40.0
    kind: ClassVar[str] = "ou"

    def __post_init__(self) -> None:
        object.__setattr__(
            self, "correlation_time", _real("correlation_time", self.correlation_time, 0.0, 3600.0, True)
        )
        object.__setattr__(self, "rms", _real("rms", self.rms, 0.0, MAX_FORCE))

    def realize(self, rng: np.random.Generator, control_rate: float, episode_steps: int) -> np.ndarray:
        r = math.exp(-1.0 / (control_rate * self.correlation_time))
        s = math.sqrt(-math.expm1(-2.0 / (control_rate * self.correlation_time)))
        noise = rng.standard_normal((episode_steps + 1, 1))
        one = np.ones((1, 1))
        return self.rms * _recursion(r * one, s * one, noise[0], noise[1:], 0)

    @property
    def label(self) -> str:
        return f"ou{1e3 * self.correlation_time:g}ms"


SWEEP_LAWS = ("linear", "log")


@dataclass(frozen=True)
class Sweep:
    """A frequency sweep ``A cos(phi(t))`` of its own duration T, its instantaneous frequency
    ``phi'(t) / 2 pi`` going from ``f_start`` at t = 0 to ``f_end`` at t = T, linearly
    (``f = f_start + (f_end - f_start) t/T``) or logarithmically (``f = f_start (f_end/f_start)^{t/T}``,
    the exponential chirp), then held at ``f_end``; the start phase is uniform in [0, 2 pi).

    The sweep's time base is ``duration``, not the episode's length: a scenario built without
    one gets its ``episode_duration`` at construction (:class:`~frictiongym.envs.scenario.Scenario`),
    and keeps it when an episode of another length is run, so the same scenario is the same
    sweep in training, tuning and evaluation.

    Attributes:
        f_start: frequency at the start (Hz), below control_rate/2.
        f_end: frequency at the end (Hz), below control_rate/2.
        amplitude: A (N).
        law: ``"linear"`` or ``"log"``.
        duration: T (s), in (0, 1e4]; ``None``: the episode's length (resolved by the scenario).
    """

    f_start: float = 20.0
    f_end: float = 120.0
    amplitude: float = 80.0
    law: str = "linear"
    duration: float | None = None
    kind: ClassVar[str] = "sweep"

    def __post_init__(self) -> None:
        object.__setattr__(self, "f_start", _real("f_start", self.f_start, 0.0, MAX_FREQUENCY, True))
        object.__setattr__(self, "f_end", _real("f_end", self.f_end, 0.0, MAX_FREQUENCY, True))
        object.__setattr__(self, "amplitude", _real("amplitude", self.amplitude, 0.0, MAX_FORCE))
        if self.law not in SWEEP_LAWS:
            raise ValueError(f"excitation law must be one of {', '.join(SWEEP_LAWS)}, got {_cut(self.law)}")
        if self.duration is not None:
            object.__setattr__(self, "duration", _real("duration", self.duration, 0.0, 1e4, True))

    def frequency(self, t: np.ndarray, duration: float) -> np.ndarray:
        """Instantaneous frequency (Hz) at the times ``t`` (s) of a sweep over ``duration`` s
        (``f_end`` after it)."""
        u = np.minimum(np.asarray(t, dtype=np.float64) / duration, 1.0)
        if self.law == "linear":
            return self.f_start + (self.f_end - self.f_start) * u
        return self.f_start * (self.f_end / self.f_start) ** u

    def phase(self, t: np.ndarray, duration: float) -> np.ndarray:
        """``phi(t) - phi(0)`` (rad): 2 pi times the integral of :meth:`frequency`."""
        t = np.asarray(t, dtype=np.float64)
        tin = np.minimum(t, duration)
        after = 2.0 * math.pi * self.f_end * (t - tin)  # held at f_end after the sweep
        if self.law == "linear":
            return (
                2.0 * math.pi * (self.f_start * tin + 0.5 * (self.f_end - self.f_start) * tin * tin / duration) + after
            )
        ln_k = math.log(self.f_end / self.f_start)
        if abs(ln_k) < 1e-12:
            return 2.0 * math.pi * self.f_start * t
        return 2.0 * math.pi * self.f_start * duration / ln_k * np.expm1(ln_k * tin / duration) + after

    def realize(self, rng: np.random.Generator, control_rate: float, episode_steps: int) -> np.ndarray:
        _below_nyquist("f_start", self.f_start, control_rate)
        _below_nyquist("f_end", self.f_end, control_rate)
        phase0 = float(rng.uniform(0.0, 2.0 * math.pi))
        t = _times(control_rate, episode_steps)
        duration = self.duration if self.duration is not None else episode_steps / control_rate
        return self.amplitude * np.cos(self.phase(t, duration) + phase0)

    @property
    def label(self) -> str:
        return f"sweep-{self.law}{self.f_start:g}-{self.f_end:g}Hz"


TRANSIENT_SHAPES = ("pulse", "burst")


@dataclass(frozen=True)
class Transient:
    """A transient, then free decay (zero force): a half-sine pulse ``peak sin(pi (t - t0)/width)``
    on ``[t0, t0 + width]`` (an impulse of ``2 peak width / pi`` N s), or a tone burst
    ``peak sin(2 pi frequency (t - t0))`` of ``cycles`` whole cycles. The onset
    ``t0 = delay + U(0, delay_jitter)``.

    Attributes:
        shape: ``"pulse"`` or ``"burst"``.
        peak: peak force (N).
        width: pulse width (s), at least MIN_PULSE_PERIODS control periods (pulse only).
        frequency: burst frequency (Hz), below control_rate/2 (burst only).
        cycles: whole cycles of the burst, 1 to 10^4 (burst only).
        delay: onset (s) from the start of the episode.
        delay_jitter: width of the uniform onset jitter (s); 0 gives the same force every episode.
    """

    shape: str = "pulse"
    peak: float = 200.0
    width: float = 0.002
    frequency: float = 45.0
    cycles: int = 5
    delay: float = 0.01
    delay_jitter: float = 0.0
    kind: ClassVar[str] = "transient"

    def __post_init__(self) -> None:
        if self.shape not in TRANSIENT_SHAPES:
            raise ValueError(f"excitation shape must be one of {', '.join(TRANSIENT_SHAPES)}, got {_cut(self.shape)}")
        object.__setattr__(self, "peak", _real("peak", self.peak, -MAX_FORCE, MAX_FORCE))
        object.__setattr__(self, "width", _real("width", self.width, 0.0, 3600.0, True))
        object.__setattr__(self, "frequency", _real("frequency", self.frequency, 0.0, MAX_FREQUENCY, True))
        if (
            isinstance(self.cycles, bool)
            or not isinstance(self.cycles, (int, np.integer))
            or not 1 <= self.cycles <= 10**4
        ):
            raise ValueError(f"excitation cycles must be an integer in [1, 10000], got {_cut(self.cycles)}")
        object.__setattr__(self, "cycles", int(self.cycles))
        object.__setattr__(self, "delay", _real("delay", self.delay, 0.0, 3600.0))
        object.__setattr__(self, "delay_jitter", _real("delay_jitter", self.delay_jitter, 0.0, 3600.0))

    @property
    def duration(self) -> float:
        """Length of the transient itself (s)."""
        return self.width if self.shape == "pulse" else self.cycles / self.frequency

    def realize(self, rng: np.random.Generator, control_rate: float, episode_steps: int) -> np.ndarray:
        if self.shape == "pulse" and self.width * control_rate < MIN_PULSE_PERIODS:
            raise ValueError(
                f"excitation width must be at least {MIN_PULSE_PERIODS} control periods "
                f"({MIN_PULSE_PERIODS / control_rate:g} s at {control_rate:g} Hz), got {self.width:g} s"
            )
        if self.shape == "burst":
            _below_nyquist("frequency", self.frequency, control_rate)
        t0 = self.delay + (float(rng.uniform(0.0, self.delay_jitter)) if self.delay_jitter > 0.0 else 0.0)
        tau = _times(control_rate, episode_steps) - t0
        inside = (tau >= 0.0) & (tau <= self.duration)
        if self.shape == "pulse":
            shape = np.sin(math.pi * tau / self.width)
        else:
            shape = np.sin(2.0 * math.pi * self.frequency * tau)
        return np.where(inside, self.peak * shape, 0.0)

    @property
    def label(self) -> str:
        return f"{self.shape}{abs(self.peak):g}N"


#: Largest record file read (bytes): a CSV of about 5 million samples.
MAX_RECORD_BYTES = 100 * (1 << 20)


def _read_record_npy(path: str, where: str) -> np.ndarray:
    """The (n, 2) array of an .npy record: real dtype only (a complex array is refused, not
    cut to its real part), no pickles, an .npz archive refused by name."""
    with open(path, "rb") as fh:
        magic = fh.read(6)
    if magic[:4] == b"PK\x03\x04":
        raise ValueError(f"{where} is an .npz archive; save the (n, 2) array with np.save as one .npy file")
    if magic != b"\x93NUMPY":
        raise ValueError(f"{where} is not an .npy file (no NumPy header); a record is a .npy or a .csv file")
    try:
        data = np.load(path, allow_pickle=False, mmap_mode="r")
    except Exception as exc:  # a corrupt file: numpy's own error, named with the file
        raise ValueError(f"{where} is not a readable .npy file: {str(exc)[:200]}") from None
    if data.ndim != 2 or data.shape[1] != 2:
        raise ValueError(f"{where} must hold an array of shape (n, 2) (columns time, force), got {data.shape}")
    if data.dtype.kind not in "fiu":
        raise ValueError(f"{where} must hold real numbers (a float or integer dtype), got dtype {data.dtype}")
    return np.array(data, dtype=np.float64)


#: Longest line of a record CSV (characters): a (time, force) pair needs far fewer.
MAX_RECORD_LINE = 1000
#: Bytes of a record CSV parsed per block (whole lines, by numpy; a block that fails is parsed
#: again line by line, for the error's line number).
_CSV_BLOCK_BYTES = 1 << 20


def _csv_rows_slow(lines: list[bytes], first: int, where: str, header_seen: bool) -> tuple[list[float], bool]:
    """Parse ``lines`` (line ``first`` onwards) one by one: the values, and whether the header
    was seen. Every error names the file and the line."""
    values: list[float] = []
    for k, raw in enumerate(lines):
        line = first + k
        if len(raw) > MAX_RECORD_LINE:
            raise ValueError(f"{where}, line {line}: longer than {MAX_RECORD_LINE} characters ({len(raw)})")
        try:
            text = raw.decode("utf-8-sig" if line == 1 else "utf-8")
        except UnicodeDecodeError:
            raise ValueError(f"{where}, line {line}: not UTF-8 text; is it a binary file?") from None
        try:
            row = next(csv.reader([text]), [])
        except csv.Error as exc:
            raise ValueError(f"{where}, line {line}: not a valid CSV line ({str(exc)[:200]})") from None
        # blank lines and lines starting with '#' (provenance notes) are skipped
        if not row or not any(c.strip() for c in row) or row[0].lstrip().startswith("#"):
            continue
        if not header_seen:
            if [c.strip().lower() for c in row] != ["time", "force"]:
                raise ValueError(f"{where} must have the header row 'time,force' (two columns), got {repr(row)[:200]}")
            header_seen = True
            continue
        if len(row) != 2:
            raise ValueError(f"{where}, line {line}: expected 2 columns (time, force), got {len(row)}")
        try:
            values += [float(row[0]), float(row[1])]
        except ValueError:
            raise ValueError(f"{where}, line {line}: not a number: {repr(row)[:200]}") from None
    return values, header_seen


def _read_record_csv(path: str, where: str) -> np.ndarray:
    """The (n, 2) array of a CSV record, read in blocks of whole lines parsed by numpy (peak
    memory about twice the values' size, under the file's size: no list of rows); a block numpy
    cannot parse is parsed again line by line, so every error names the file and the line."""
    import io

    with open(path, "rb") as fh:
        head = fh.read(4)
    if head[:4] == b"PK\x03\x04" or head[:4] == b"\x93NUM" or b"\x00" in head:
        raise ValueError(f"{where} is a binary file, not a CSV with the header row 'time,force'")
    chunks: list[np.ndarray] = []
    header_seen = False
    first = 1  # the line number of the block's first line
    rest = b""
    with open(path, "rb") as fh:
        while True:
            data = fh.read(_CSV_BLOCK_BYTES)
            buf = rest + data
            cut = len(buf) if not data else buf.rfind(b"\n") + 1
            if cut == 0 and data:  # no line end yet: a long line, read on
                rest = buf
                if len(rest) > MAX_RECORD_LINE:
                    _csv_rows_slow([rest], first, where, header_seen)
                continue
            block, rest = buf[:cut], buf[cut:]
            if not block:
                break
            while block and not header_seen:  # up to the header, line by line
                end = block.find(b"\n") + 1 or len(block)
                _, header_seen = _csv_rows_slow([block[:end]], first, where, False)
                block, first = block[end:], first + 1
            parsed: np.ndarray | None = None
            try:
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore")  # numpy's "empty input" warning for a comment-only block
                    parsed = np.loadtxt(
                        io.StringIO(block.decode("utf-8")), delimiter=",", comments="#", ndmin=2, dtype=np.float64
                    )
                if parsed.size and (parsed.shape[1] != 2 or not np.isfinite(parsed).all()):
                    parsed = None
            except (UnicodeDecodeError, ValueError):
                parsed = None
            if parsed is None:
                values, header_seen = _csv_rows_slow(block.splitlines(keepends=True), first, where, header_seen)
                parsed = np.array(values, dtype=np.float64).reshape(-1, 2)
            if parsed.size:
                chunks.append(parsed.reshape(-1, 2))
            first += block.count(b"\n")
            if not data:
                break
    if not header_seen:
        raise ValueError(f"{where} must have the header row 'time,force' (two columns), got an empty file")
    return np.concatenate(chunks) if chunks else np.zeros((0, 2))


@lru_cache(maxsize=16)
def _read_record(path: str, mtime_ns: int, size: int) -> tuple[np.ndarray, np.ndarray]:
    """(time, force) of a record file, checked (cached on the path, mtime and size): a .npy
    array or a CSV, at most :data:`MAX_RECORD_BYTES`, forces within +-:data:`MAX_FORCE`."""
    where = f"excitation record {path!r}"
    if size > MAX_RECORD_BYTES:
        raise ValueError(f"{where} is {size} bytes; a record may hold at most {MAX_RECORD_BYTES}")
    if path.lower().endswith(".npz"):
        raise ValueError(f"{where} is an .npz archive; save the (n, 2) array with np.save as one .npy file")
    data = _read_record_npy(path, where) if path.lower().endswith(".npy") else _read_record_csv(path, where)
    if data.shape[0] < 2:
        raise ValueError(f"{where} must hold at least 2 samples, got {data.shape[0]}")
    if not np.isfinite(data).all():
        bad = int(np.flatnonzero(~np.isfinite(data).all(axis=1))[0])
        raise ValueError(f"{where} holds a NaN or inf value (sample {bad})")
    t, f = data[:, 0].copy(), data[:, 1].copy()
    if np.abs(f).max() > MAX_FORCE:
        bad = int(np.argmax(np.abs(f) > MAX_FORCE))
        raise ValueError(
            f"{where}: force {float(f[bad]):g} N at sample {bad} is beyond the bound of any excitation, {MAX_FORCE:g} N in magnitude"
        )
    if not (np.diff(t) > 0.0).all():
        bad = int(np.flatnonzero(np.diff(t) <= 0.0)[0])
        raise ValueError(
            f"{where}: time must be strictly increasing, but sample {bad + 1} ({t[bad + 1]!r} s) follows {t[bad]!r} s"
        )
    t.flags.writeable = False
    f.flags.writeable = False
    return t, f


def load_record(path: str | Path) -> tuple[np.ndarray, np.ndarray]:
    """(time s, force N) of a CSV (header ``time,force``) or NPY (shape (n, 2)) record, checked;
    every error is a ``ValueError`` naming the file."""
    p = str(path)
    try:
        st = Path(p).stat()
    except OSError:
        raise ValueError(f"excitation record {p!r} does not exist") from None
    if not Path(p).is_file():
        raise ValueError(f"excitation record {p!r} is not a file")
    return _read_record(p, st.st_mtime_ns, st.st_size)


@dataclass(frozen=True)
class Record:
    """A recorded force ``(time, force)`` from a CSV file (header ``time,force``) or an NPY
    array of shape (n, 2), times strictly increasing (s), resampled linearly at the control
    instants: episode time 0 is record time ``time[0] + offset``.

    Attributes:
        path: the file (.csv or .npy).
        scale: factor on the force, in [-1e3, 1e3]; the scaled force must stay within +-MAX_FORCE (1e4 N).
        offset: start within the record (s), >= 0.
        random_offset: draw the offset uniformly over what the record leaves after the episode
            (then ``offset`` is ignored).
    """

    path: str = ""
    scale: float = 1.0
    offset: float = 0.0
    random_offset: bool = False
    kind: ClassVar[str] = "record"

    def __post_init__(self) -> None:
        if not isinstance(self.path, (str, Path)) or not str(self.path):
            raise ValueError(f"excitation path must name a .csv or .npy file, got {_cut(self.path)}")
        object.__setattr__(self, "path", str(self.path))
        object.__setattr__(self, "scale", _real("scale", self.scale, -1e3, 1e3))
        object.__setattr__(self, "offset", _real("offset", self.offset, 0.0, math.inf))
        if not isinstance(self.random_offset, (bool, np.bool_)):
            raise TypeError(f"excitation random_offset must be a bool, got {_cut(self.random_offset)}")
        _, force = load_record(self.path)  # fail at construction, naming the file
        peak = float(np.abs(force).max()) * abs(self.scale)
        if peak > MAX_FORCE:
            raise ValueError(
                f"excitation record {self.path!r} scaled by {self.scale:g} peaks at {peak:g} N, beyond the bound of "
                f"any excitation, +-{MAX_FORCE:g} N; lower scale"
            )

    def digest(self) -> str:
        """sha256 of the file's bytes (so a changed record changes a scenario's key)."""
        return hashlib.sha256(Path(self.path).read_bytes()).hexdigest()

    def realize(self, rng: np.random.Generator, control_rate: float, episode_steps: int) -> np.ndarray:
        t, f = load_record(self.path)
        duration = episode_steps / control_rate
        spare = (t[-1] - t[0]) - duration
        if spare < -1e-9 * max(1.0, duration):
            raise ValueError(
                f"excitation record {self.path!r} covers {t[-1] - t[0]:g} s, shorter than the episode ({duration:g} s)"
            )
        if self.random_offset:
            offset = float(rng.uniform(0.0, max(spare, 0.0)))
        else:
            offset = self.offset
            if offset > spare + 1e-9 * max(1.0, duration):
                raise ValueError(
                    f"excitation record {self.path!r}: offset {offset:g} s leaves {t[-1] - t[0] - offset:g} s, "
                    f"shorter than the episode ({duration:g} s)"
                )
        tk = np.minimum(t[0] + offset + _times(control_rate, episode_steps), t[-1])
        return self.scale * np.interp(tk, t, f)

    @property
    def label(self) -> str:
        return "record-" + Path(self.path).stem


Excitation = Tone | Tones | Band | OrnsteinUhlenbeck | Sweep | Transient | Record
#: kind -> spec class.
FAMILIES: dict[str, type] = {c.kind: c for c in (Tone, Tones, Band, OrnsteinUhlenbeck, Sweep, Transient, Record)}
KINDS = tuple(FAMILIES)


def excitation_from_dict(data: Mapping[str, Any] | Excitation | None) -> Excitation:
    """A spec from ``{"kind": ..., field: value, ...}`` (or a spec, returned as is; None is the tone).
    Unknown kinds or fields are a ``ValueError`` listing the admissible ones."""
    if data is None:
        return Tone()
    if isinstance(data, tuple(FAMILIES.values())):
        return data  # type: ignore[return-value]
    if not isinstance(data, Mapping):
        raise TypeError(f"excitation must be a dict with a 'kind' key, got {type(data).__name__} {_cut(data)}")
    kw = dict(data)
    kind = kw.pop("kind", None)
    if kind not in FAMILIES:
        raise ValueError(f"excitation kind must be one of {', '.join(KINDS)}, got {_cut(kind)}")
    cls = FAMILIES[kind]
    names = [f.name for f in dataclasses.fields(cls)]
    unknown = sorted(set(kw) - set(names))
    if unknown:
        raise ValueError(f"excitation kind {kind!r} has the fields {names}; unknown: {_cut(unknown)}")
    for name in ("frequencies", "amplitudes"):
        if name in kw and isinstance(kw[name], list):
            kw[name] = tuple(kw[name])
    return cls(**kw)


def excitation_to_dict(spec: Excitation) -> dict[str, Any]:
    """The JSON/YAML-able form ``{"kind": ..., fields}``; :func:`excitation_from_dict` inverts it."""
    d: dict[str, Any] = {"kind": spec.kind}
    for f in dataclasses.fields(spec):
        v = getattr(spec, f.name)
        d[f.name] = list(v) if isinstance(v, tuple) else v
    return d


def realize(spec: Excitation, rng: np.random.Generator, control_rate: float, episode_steps: int) -> np.ndarray | None:
    """The episode's force at the control instants ``k / control_rate``, k = 0..episode_steps
    (``episode_steps + 1`` values, N), drawn from ``rng``; ``None`` for the tone (the kernel's)."""
    if isinstance(episode_steps, bool) or not isinstance(episode_steps, (int, np.integer)) or episode_steps < 1:
        raise ValueError(f"episode_steps must be an integer >= 1, got {episode_steps!r}")
    _real("control_rate", control_rate, 0.0, math.inf, True)
    return spec.realize(rng, control_rate, int(episode_steps))


# ---------------------------------------------------------------------------- env hooks
def start_force(p: np.ndarray, rec: np.ndarray) -> None:
    """At reset: the external force held at ``rec[0]`` (what the first observation measures)."""
    p[..., P_F_EXT0] = rec[..., 0]
    p[..., P_F_EXT1] = rec[..., 0]


def step_force(p: np.ndarray, rec: np.ndarray, k: int) -> None:
    """Before control step ``k`` of one env: the force goes from ``rec[k]`` to ``rec[k+1]``
    (held at the last sample beyond the record)."""
    last = rec.shape[0] - 1
    p[P_F_EXT0] = rec[k if k < last else last]
    p[P_F_EXT1] = rec[k + 1 if k + 1 < last else last]


def step_forces(p: np.ndarray, rec: np.ndarray, k: np.ndarray) -> None:
    """:func:`step_force` for every row of a batch (``p`` (n, N_PARAMS), ``rec`` (n, m), ``k`` (n,))."""
    rows = np.arange(rec.shape[0])
    last = rec.shape[1] - 1
    p[:, P_F_EXT0] = rec[rows, np.minimum(k, last)]
    p[:, P_F_EXT1] = rec[rows, np.minimum(k + 1, last)]


__all__ = [
    "FAMILIES",
    "KINDS",
    "Band",
    "Excitation",
    "OrnsteinUhlenbeck",
    "Record",
    "Sweep",
    "Tone",
    "Tones",
    "Transient",
    "excitation_from_dict",
    "excitation_to_dict",
    "load_record",
    "realize",
    "start_force",
    "step_force",
    "step_forces",
]
