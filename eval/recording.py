"""Recordings of a test bench: the input format of ``frictiongym identify``, its reader and a
synthetic writer (``frictiongym simulate --record``).

Format
------
A recording is a CSV file (or a 2-D ``.npy`` array) of uniformly sampled columns:

| column | quantity | unit (default) | needed |
|---|---|---|---|
| ``time`` | sample instant | s | yes |
| ``x`` | relative displacement of the moving mass | m | ``x`` or ``a`` |
| ``a`` | relative acceleration | m/s^2 | ``x`` or ``a`` |
| ``F_exc`` | excitation force (shaker force sensor) | N | yes |
| ``U_N`` | stack voltage (the command) | V | ``U_N`` or ``F_N`` |
| ``F_N`` | measured normal force (load cells) | N | ``U_N`` or ``F_N`` |

A CSV's first line names the columns; a unit may follow a name in brackets (``x [um]``). An
optional YAML side file (same stem, ``.yml``) may give ``columns`` (the names of an ``.npy``
file's columns), ``units`` (per column: ``s``/``ms``, ``m``/``mm``/``um``,
``m/s^2``/``g``, ``N``/``kN``, ``V``), ``noise`` (the stated sensor noise std per column, in
the column's unit after conversion to SI: m, m/s^2, N) and ``quantization`` (the LSB per
column, SI), and ``provenance`` (free text or a mapping: rig, date, scenario, seed). Every
reading error raises ``ValueError`` naming the file, and the column and row where there is one.

Synthetic recordings
--------------------
:func:`synthesize` runs a scenario's physics on the batched kernel (:mod:`..envs.core.record`)
from rest, driven by a sampled excitation (the scenario's tone, or a multisine for a
broadband identification) and a commanded signal (constant, steps or random levels, so the
friction parameters are excited), and adds white Gaussian sensor noise and quantization at the
stated levels; the side file records the levels, the true parameters and the seed.
"""

from __future__ import annotations

import csv
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..envs.core.kernel import new_state
from ..envs.core.layout import P_AMPLITUDE
from ..envs.core.params import DamperParams
from ..envs.core.record import N_REC, R_ACC, R_FN, R_X, record_batch

#: The columns of the format, in file order.
COLUMNS = ("time", "x", "a", "F_exc", "U_N", "F_N")
#: Unit of each column after reading (SI).
SI_UNITS = {"time": "s", "x": "m", "a": "m/s^2", "F_exc": "N", "U_N": "V", "F_N": "N"}
#: Accepted units per column and their factor to SI.
UNIT_FACTORS: dict[str, dict[str, float]] = {
    "time": {"s": 1.0, "ms": 1e-3},
    "x": {"m": 1.0, "mm": 1e-3, "um": 1e-6},
    "a": {"m/s^2": 1.0, "m/s2": 1.0, "g": 9.80665},
    "F_exc": {"N": 1.0, "kN": 1e3},
    "U_N": {"V": 1.0},
    "F_N": {"N": 1.0, "kN": 1e3},
}
#: Fewest samples a recording must hold.
MIN_SAMPLES = 100
#: Largest admissible deviation of one sampling interval from the mean interval (relative).
MAX_JITTER = 0.01
#: Default sampling rate of synthetic recordings (Hz): a rig-like 10 kHz (the paper does not
#: state its rate; its anti-aliasing filter cuts at 600 Hz, Section 4.1).
DEFAULT_SAMPLE_RATE = 10_000.0
#: Default stated sensor noise std (SI): a laser displacement sensor (0.5 um), an accelerometer
#: (0.2 m/s^2), the shaker's force sensor (0.01 N) and the load cells (0.1 N). The measured
#: excitation force drives the output-error model as an input: its noise acts as process noise
#: (about 0.4 um of x at 0.05 N on the paper preset, against 0.5 um of sensor noise), so the
#: force sensor must be well below the displacement sensor's noise for honest intervals.
DEFAULT_NOISE = {"x": 0.5e-6, "a": 0.2, "F_exc": 0.01, "F_N": 0.1}
#: Default quantization step (SI): a 16-bit converter over +-1 mm, +-1000 m/s^2, +-200 N, +-500 N.
DEFAULT_LSB = {"x": 2e-3 / 2**16, "a": 2000.0 / 2**16, "F_exc": 400.0 / 2**16, "F_N": 1000.0 / 2**16}
COMMAND_KINDS = ("constant", "steps", "random")
EXCITATION_KINDS = ("tone", "multisine")


@dataclass(frozen=True)
class Recording:
    """One uniformly sampled recording in SI units (``None``: the column is absent).

    Attributes:
        name: a label (the file's stem).
        time: sample instants (s), K + 1 of them, uniformly spaced.
        f_exc: excitation force (N).
        x: displacement (m).
        a: acceleration (m/s^2).
        u_n: stack voltage (V).
        f_n: measured normal force (N).
        noise: stated sensor noise std per column (SI; empty if not stated).
        quantization: stated LSB per column (SI).
        provenance: where the data come from (free mapping).
    """

    name: str
    time: np.ndarray
    f_exc: np.ndarray
    x: np.ndarray | None = None
    a: np.ndarray | None = None
    u_n: np.ndarray | None = None
    f_n: np.ndarray | None = None
    noise: Mapping[str, float] = field(default_factory=dict)
    quantization: Mapping[str, float] = field(default_factory=dict)
    provenance: Mapping[str, Any] = field(default_factory=dict)

    @property
    def sample_period(self) -> float:
        """Mean sampling interval (s)."""
        return float((self.time[-1] - self.time[0]) / (self.time.size - 1))

    @property
    def n_intervals(self) -> int:
        return int(self.time.size - 1)

    def column(self, name: str) -> np.ndarray | None:
        return {"time": self.time, "x": self.x, "a": self.a, "F_exc": self.f_exc, "U_N": self.u_n, "F_N": self.f_n}[
            name
        ]

    def stated_std(self, name: str) -> float | None:
        """Stated noise std of a column including quantization (LSB^2/12), SI; None if neither given."""
        s = self.noise.get(name)
        q = self.quantization.get(name)
        if s is None and q is None:
            return None
        return math.sqrt((s or 0.0) ** 2 + (q or 0.0) ** 2 / 12.0)


# ---------------------------------------------------------------------------- reading
def _side_file(path: Path) -> Path:
    return path.with_suffix(".yml")


def _load_side(path: Path) -> dict[str, Any]:
    side = _side_file(path)
    if not side.is_file():
        return {}
    import yaml

    try:
        data = yaml.safe_load(side.read_text())
    except yaml.YAMLError as exc:
        raise ValueError(f"side file {str(side)!r} is not valid YAML: {str(exc).splitlines()[0]}") from None
    if data is None:
        return {}
    if not isinstance(data, dict):
        raise ValueError(f"side file {str(side)!r} must hold a mapping at the top level")
    unknown = sorted(set(data) - {"columns", "units", "noise", "quantization", "provenance", "sample_rate"})
    if unknown:
        raise ValueError(
            f"side file {str(side)!r}: unknown key(s) {unknown}; the keys are "
            "columns, units, noise, quantization, provenance, sample_rate"
        )
    return data


def _parse_header(names: Sequence[str], where: str) -> tuple[list[str], dict[str, str]]:
    """Canonical column names and units given in brackets (``x [um]``)."""
    lookup = {c.lower(): c for c in COLUMNS}
    cols: list[str] = []
    units: dict[str, str] = {}
    for j, raw in enumerate(names):
        text = raw.strip()
        unit = None
        if "[" in text and text.endswith("]"):
            text, _, unit = text[:-1].partition("[")
            text, unit = text.strip(), unit.strip()
        name = lookup.get(text.lower())
        if name is None:
            raise ValueError(
                f"{where}: column {j + 1} is named {raw.strip()!r}; the columns are {', '.join(COLUMNS)} "
                "(a unit may follow in brackets, e.g. 'x [um]')"
            )
        if name in cols:
            raise ValueError(f"{where}: column {name!r} appears twice (columns {cols.index(name) + 1} and {j + 1})")
        cols.append(name)
        if unit is not None:
            units[name] = unit
    return cols, units


def _read_csv(path: Path) -> tuple[list[str], dict[str, str], np.ndarray]:
    where = f"recording {str(path)!r}"
    try:
        with path.open(newline="", encoding="utf-8") as fh:
            rows = list(csv.reader(fh))
    except UnicodeDecodeError as exc:
        raise ValueError(f"{where} is not a text CSV file (byte {exc.start} is not UTF-8)") from None
    except csv.Error as exc:
        raise ValueError(f"{where} is not a readable CSV file: {exc}") from None
    rows = [r for r in rows if r and not (len(r) == 1 and not r[0].strip()) and not r[0].lstrip().startswith("#")]
    if not rows:
        raise ValueError(f"{where} is empty (a header line naming the columns is needed)")
    cols, units = _parse_header(rows[0], where)
    data = np.empty((len(rows) - 1, len(cols)))
    for i, row in enumerate(rows[1:]):
        line = i + 2
        if len(row) != len(cols):
            raise ValueError(f"{where}: row {line} has {len(row)} fields, the header names {len(cols)}")
        for j, text in enumerate(row):
            try:
                data[i, j] = float(text)
            except ValueError:
                raise ValueError(f"{where}: row {line}, column {cols[j]!r}: {text.strip()!r} is not a number") from None
    return cols, units, data


def _read_npy(path: Path, side: Mapping[str, Any]) -> tuple[list[str], dict[str, str], np.ndarray]:
    where = f"recording {str(path)!r}"
    try:
        data = np.load(path, allow_pickle=False)
    except (OSError, ValueError) as exc:
        raise ValueError(f"{where} is not a readable .npy array: {exc}") from None
    if data.ndim != 2 or not np.issubdtype(data.dtype, np.number):
        raise ValueError(f"{where} must hold a 2-D numeric array (samples x columns), got shape {data.shape}")
    names = side.get("columns")
    if not isinstance(names, list) or not all(isinstance(n, str) for n in names):
        raise ValueError(f"{where}: a .npy recording needs its column names as a list 'columns' in its side file")
    cols, units = _parse_header(names, where)
    if len(cols) != data.shape[1]:
        raise ValueError(f"{where}: the side file names {len(cols)} columns, the array has {data.shape[1]}")
    # rows are numbered from 1 like the CSV's data rows (the CSV's row 2 is sample 1)
    return cols, units, data.astype(np.float64)


def read_recording(path: str | Path) -> Recording:
    """A recording from a CSV or ``.npy`` file and its optional YAML side file (SI units).

    Raises ``ValueError`` naming the file, column and row of a malformed value, a missing
    column, a non-increasing or non-uniform time axis, or an unknown unit."""
    p = Path(path)
    if not p.is_file():
        raise FileNotFoundError(f"recording {str(p)!r} does not exist")
    where = f"recording {str(p)!r}"
    side = _load_side(p)
    if p.suffix.lower() == ".npy":
        cols, units, data = _read_npy(p, side)
        first_row = 1
    else:
        cols, units, data = _read_csv(p)
        first_row = 2
    side_units = side.get("units") or {}
    if not isinstance(side_units, dict):
        raise ValueError(f"side file of {where}: 'units' must be a mapping column -> unit")
    for name in side_units:
        if name not in COLUMNS:
            raise ValueError(
                f"side file {str(_side_file(p))!r}: units[{name!r}] names no column; the columns are {', '.join(COLUMNS)}"
            )
    for name in ("time", "F_exc"):
        if name not in cols:
            raise ValueError(f"{where}: column {name!r} is missing (the columns are {', '.join(cols)})")
    if "x" not in cols and "a" not in cols:
        raise ValueError(f"{where}: neither 'x' nor 'a' is given; the fit needs a measured response")
    if "U_N" not in cols and "F_N" not in cols:
        raise ValueError(f"{where}: neither 'U_N' nor 'F_N' is given; the fit needs the normal force or its command")
    if data.shape[0] < MIN_SAMPLES:
        raise ValueError(f"{where}: {data.shape[0]} samples, at least {MIN_SAMPLES} are needed")
    values: dict[str, np.ndarray] = {}
    for j, name in enumerate(cols):
        unit = str(side_units.get(name, units.get(name, SI_UNITS[name])))
        factors = UNIT_FACTORS[name]
        if unit not in factors:
            origin = f" (side file {str(_side_file(p))!r})" if name in side_units else ""
            raise ValueError(f"{where}: column {name!r} has unit {unit!r}{origin}; admissible: {', '.join(factors)}")
        col = data[:, j] * factors[unit]
        bad = np.flatnonzero(~np.isfinite(col))
        if bad.size:
            raise ValueError(
                f"{where}: row {bad[0] + first_row}, column {name!r}: {float(data[bad[0], j])!r} is not finite"
            )
        values[name] = col
    t = values["time"]
    dt = np.diff(t)
    bad = np.flatnonzero(dt <= 0.0)
    if bad.size:
        raise ValueError(f"{where}: row {bad[0] + 1 + first_row}, column 'time': time does not increase")
    mean = (t[-1] - t[0]) / (t.size - 1)
    bad = np.flatnonzero(np.abs(dt - mean) > MAX_JITTER * mean)
    if bad.size:
        raise ValueError(
            f"{where}: row {bad[0] + 1 + first_row}, column 'time': sampling interval {dt[bad[0]]:g} s departs from "
            f"the mean {mean:g} s by more than {MAX_JITTER:.0%} (the fit needs uniform sampling)"
        )
    _check_sample_rate(side, 1.0 / mean, p)
    noise = _si_mapping(side.get("noise"), "noise", where)
    quant = _si_mapping(side.get("quantization"), "quantization", where)
    prov = side.get("provenance") or {}
    if not isinstance(prov, dict):
        prov = {"note": str(prov)}
    return Recording(
        name=p.stem,
        time=t - t[0],
        f_exc=values["F_exc"],
        x=values.get("x"),
        a=values.get("a"),
        u_n=values.get("U_N"),
        f_n=values.get("F_N"),
        noise=noise,
        quantization=quant,
        provenance=prov,
    )


def _check_sample_rate(side: Mapping[str, Any], rate: float, path: Path) -> None:
    """The side file's ``sample_rate`` (Hz), where stated, must be the time column's (within
    :data:`MAX_JITTER`): a mismatch is a wrong time unit or a wrong file."""
    if "sample_rate" not in side:
        return
    where = f"side file {str(_side_file(path))!r}"
    stated = side["sample_rate"]
    if isinstance(stated, bool) or not isinstance(stated, (int, float)) or not 0.0 < stated < math.inf:
        raise ValueError(f"{where}: sample_rate must be a number in (0, inf) Hz, got {stated!r}")
    if abs(rate - stated) > MAX_JITTER * stated:
        raise ValueError(
            f"{where}: sample_rate {stated:g} Hz, but column 'time' of {str(path)!r} is sampled at {rate:g} Hz "
            "(a wrong time unit?)"
        )


def _si_mapping(data: Any, key: str, where: str) -> dict[str, float]:
    if data is None:
        return {}
    if not isinstance(data, dict):
        raise ValueError(f"side file of {where}: {key!r} must be a mapping column -> value (SI)")
    out: dict[str, float] = {}
    for name, value in data.items():
        if name not in COLUMNS:
            raise ValueError(f"side file of {where}: {key}[{name!r}] names no column; the columns are {COLUMNS}")
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not 0.0 <= value < math.inf:
            raise ValueError(f"side file of {where}: {key}[{name!r}] must be a number in [0, inf), got {value!r}")
        out[name] = float(value)
    return out


# ---------------------------------------------------------------------------- writing
def write_recording(path: str | Path, rec: Recording, extra: Mapping[str, Any] | None = None) -> tuple[Path, Path]:
    """Write ``rec`` as a CSV (SI units, header with units) and its YAML side file; returns both paths."""
    import yaml

    p = Path(path)
    if p.suffix.lower() != ".csv":
        raise ValueError(f"a recording is written as .csv, got {str(p)!r}")
    p.parent.mkdir(parents=True, exist_ok=True)
    present = [(c, col) for c in COLUMNS if (col := rec.column(c)) is not None]
    cols = [c for c, _ in present]
    data = np.column_stack([col for _, col in present])
    header = ",".join(f"{c} [{SI_UNITS[c]}]" for c in cols)
    np.savetxt(p, data, delimiter=",", header=header, comments="", fmt="%.9g")
    side: dict[str, Any] = {
        "units": {c: SI_UNITS[c] for c in cols},
        "sample_rate": round(1.0 / rec.sample_period, 6),
        "noise": {k: float(v) for k, v in rec.noise.items()},
        "quantization": {k: float(v) for k, v in rec.quantization.items()},
        "provenance": dict(rec.provenance, **(extra or {})),
    }
    sp = _side_file(p)
    sp.write_text(yaml.safe_dump(side, sort_keys=False))
    return p, sp


# ---------------------------------------------------------------------------- synthesis
def sampled_params(params: DamperParams, sample_rate: float) -> tuple[DamperParams, int]:
    """``params`` with ``dt`` shrunk so that a whole number of substeps fills a sampling interval."""
    if not (isinstance(sample_rate, (int, float)) and 100.0 <= sample_rate <= 1e6):
        raise ValueError(f"sample_rate must lie in [100, 1e6] Hz, got {sample_rate!r}")
    n_sub = max(1, int(math.ceil(1.0 / (sample_rate * params.dt) - 1e-9)))
    return params.replace(dt=1.0 / (sample_rate * n_sub)), n_sub


def command_signal(
    kind: str,
    n: int,
    sample_rate: float,
    params: DamperParams,
    levels: Sequence[float] | None = None,
    hold: float = 0.05,
    rng: np.random.Generator | None = None,
) -> np.ndarray:
    """The commanded voltage (piezo, V) or normal force (ideal, N) over ``n`` intervals.

    ``constant``: ``levels[0]`` (default: 0 V, or the middle of the ideal range); ``steps``:
    the ``levels`` (default five evenly over the command range) in equal parts of the record;
    ``random``: levels drawn uniformly from the command range, held for ``hold`` s each."""
    lo, hi = params.u_min, params.u_max
    for lv in levels or ():
        if not lo <= lv <= hi:
            raise ValueError(f"command level {lv:g} must lie in [{lo:g}, {hi:g}] for this scenario")
    if kind == "constant":
        lv = levels[0] if levels else (0.0 if params.actuator == "piezo" else 0.5 * (lo + hi))
        return np.full(n, float(lv))
    if kind == "steps":
        lv_arr = np.asarray(levels if levels else np.linspace(lo, hi, 5), dtype=np.float64)
        idx = np.minimum((np.arange(n) * lv_arr.size) // n, lv_arr.size - 1)
        return lv_arr[idx]
    if kind == "random":
        if not 0.0 < hold:
            raise ValueError(f"hold must lie in (0, inf) s, got {hold!r}")
        rng = rng or np.random.default_rng(0)
        n_hold = max(1, int(round(hold * sample_rate)))
        draws = rng.uniform(lo, hi, size=n // n_hold + 1)
        return np.repeat(draws, n_hold)[:n]
    raise ValueError(f"command kind must be one of {', '.join(COMMAND_KINDS)}, got {kind!r}")


def excitation_signal(kind: str, t: np.ndarray, params: DamperParams, rng: np.random.Generator) -> np.ndarray:
    """Sampled excitation force (N): the scenario's tone ``F cos(2 pi f t)``, or a multisine of
    24 log-spaced components over [f/8, 2.5 f] (whole cycles of the record where possible) with
    random phases, scaled to the same rms as the tone."""
    if kind == "tone":
        return params.amplitude * np.cos(params.omega * t)
    if kind == "multisine":
        duration = float(t[-1] - t[0])
        freqs = np.geomspace(params.frequency / 8.0, 2.5 * params.frequency, 24)
        if duration > 0:
            freqs = np.maximum(np.round(freqs * duration), 1.0) / duration
        freqs = np.unique(freqs)
        phases = rng.uniform(0.0, 2.0 * math.pi, size=freqs.size)
        sig = np.cos(2.0 * math.pi * np.outer(t, freqs) + phases).sum(axis=1)
        rms = float(np.sqrt(np.mean(sig**2))) or 1.0
        return sig * (params.amplitude / math.sqrt(2.0) / rms)
    raise ValueError(f"excitation kind must be one of {', '.join(EXCITATION_KINDS)}, got {kind!r}")


def simulate_inputs(
    params: DamperParams,
    n_sub: int,
    f_ext: np.ndarray,
    u: np.ndarray,
    x0: float = 0.0,
    v0: float = 0.0,
) -> np.ndarray:
    """Trajectory channels (K, N_REC) of one system driven by the sampled force ``f_ext`` (K + 1)
    and the held commands ``u`` (K), from ``x0``, ``v0`` with relaxed bristles."""
    p = params.to_array()
    p[P_AMPLITUDE] = 0.0
    s = new_state(p, x0=x0, v0=v0, u0=float(u[0]))[None, :]
    traj = np.empty((1, u.size, N_REC))
    fails = np.zeros(1)
    record_batch(p[None, :], s, u[None, :], f_ext[None, :], n_sub, traj, fails)
    return traj[0]


def _quantize(sig: np.ndarray, lsb: float) -> np.ndarray:
    return np.round(sig / lsb) * lsb if lsb > 0 else sig


def synthesize(
    params: DamperParams,
    duration: float = 1.0,
    sample_rate: float = DEFAULT_SAMPLE_RATE,
    command: str = "steps",
    levels: Sequence[float] | None = None,
    hold: float = 0.05,
    excitation: str = "tone",
    noise: Mapping[str, float] | None = None,
    quantization: Mapping[str, float] | None = None,
    acceleration: bool = False,
    seed: int = 0,
    name: str = "synthetic",
) -> Recording:
    """A synthetic recording of ``params`` from rest (see the module docstring).

    Args:
        params: the physics (``frequency`` and ``amplitude`` set the tone or the multisine's band and rms).
        duration: record length (s), in (0, 60].
        sample_rate: sampling rate (Hz); ``dt`` is shrunk to a whole number of substeps per sample.
        command: ``constant``, ``steps`` or ``random`` (:func:`command_signal`).
        levels: command levels (V for piezo, N for ideal).
        hold: hold time of the random levels (s).
        excitation: ``tone`` or ``multisine`` (:func:`excitation_signal`).
        noise: sensor noise std per column (SI); default :data:`DEFAULT_NOISE`.
        quantization: LSB per column (SI); default :data:`DEFAULT_LSB`; 0 turns it off.
        acceleration: also write the acceleration column ``a``.
        seed: seed of the noise, the random levels and the multisine phases.
        name: the recording's label.
    """
    if not (isinstance(duration, (int, float)) and 0.0 < duration <= 60.0):
        raise ValueError(f"duration must lie in (0, 60] s, got {duration!r}")
    noise = dict(DEFAULT_NOISE if noise is None else noise)
    quant = dict(DEFAULT_LSB if quantization is None else quantization)
    for key, value in (*noise.items(), *quant.items()):
        if key not in COLUMNS or not (isinstance(value, (int, float)) and 0.0 <= value < math.inf):
            raise ValueError(
                f"noise/quantization {key!r} must name a column and be a number in [0, inf), got {value!r}"
            )
    p, n_sub = sampled_params(params, sample_rate)
    n = int(round(duration * sample_rate))
    t = np.arange(n + 1) / sample_rate
    rng = np.random.default_rng(seed)
    f_true = excitation_signal(excitation, t, p, rng)
    u = command_signal(command, n, sample_rate, p, levels, hold, rng)
    traj = simulate_inputs(p, n_sub, f_true, u)
    noise_rng = np.random.default_rng(seed + 1)

    def measure(sig: np.ndarray, key: str) -> np.ndarray:
        out = sig + noise_rng.normal(0.0, noise.get(key, 0.0), size=sig.size)
        return _quantize(out, quant.get(key, 0.0))

    x = measure(np.concatenate([[0.0], traj[:, R_X]]), "x")
    acc = measure(np.concatenate([[0.0], traj[:, R_ACC]]), "a") if acceleration else None
    f_exc = measure(f_true, "F_exc")
    fn_true = np.concatenate([[p.normal_force(u[0])], traj[:, R_FN]]) + p.pad_force_loss
    f_n = measure(fn_true, "F_N")
    u_n = np.concatenate([u, u[-1:]]) if p.actuator == "piezo" else None
    cols = {"x", "F_exc", "F_N"} | ({"a"} if acceleration else set())
    return Recording(
        name=name,
        time=t,
        f_exc=f_exc,
        x=x,
        a=acc,
        u_n=u_n,
        f_n=f_n,
        noise={k: v for k, v in noise.items() if k in cols},
        quantization={k: v for k, v in quant.items() if k in cols},
        provenance={
            "source": "frictiongym simulate --record (synthetic)",
            "seed": int(seed),
            "command": command,
            "command_levels": [float(v) for v in levels] if levels else None,
            "excitation": excitation,
            "duration_s": float(duration),
            "substeps_per_sample": int(n_sub),
        },
    )


def true_params_dict(params: DamperParams) -> dict[str, Any]:
    """The fields of ``params`` as plain values (the side file's ``provenance.true_params``)."""
    import dataclasses

    out: dict[str, Any] = {}
    for f in dataclasses.fields(DamperParams):
        v = getattr(params, f.name)
        out[f.name] = v if isinstance(v, str) else (float(v) if math.isfinite(v) else str(v))
    return out
