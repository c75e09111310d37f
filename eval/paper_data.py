"""The paper's measured constant-voltage tables (Tables 2 and 3) and user tables of the same form.

A table is a CSV file in the paper's units with optional ``# key: value`` header lines
(``table``, ``source``, ``preload_n``, ``frequency_hz``; other comment lines are ignored)::

    # frequency_hz: 80
    voltage_v,fn_mean_n,x_rms_um,p_dis_w,p_inj_w
    -200,84.36,315.0,2.12,3.20
    ...

Columns (header names exactly as below; order free):

=============== ======== =========================================================
``voltage_v``   required constant stack voltage U_N (V), distinct per row
``fn_mean_n``   required mean measured normal force F_N (N)
``x_rms_um``    required rms relative displacement x_rms (um), >= 0
``p_dis_w``     required dissipated power P_dis (W)
``frequency_hz`` optional excitation frequency (Hz), one value for the table; else the
                ``# frequency_hz:`` header line is required
``p_inj_w``     optional injected power P_inj (W)
``ffr_rms_n``   optional friction force rms (N)
``e_dis_mj``    optional energy dissipated per cycle (mJ)
``fnr_mean_n``, ``fnl_mean_n`` optional right and left normal forces (N)
=============== ======== =========================================================

:func:`load_table` reads ``paper:2`` / ``paper:3`` (the tables shipped in ``eval/data``) or a
path. Records are SI (m, J, W); any malformed input raises a one-line ``ValueError``.
"""

from __future__ import annotations

import csv
import io
import math
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

import numpy as np

REQUIRED_COLUMNS = ("voltage_v", "fn_mean_n", "x_rms_um", "p_dis_w")
OPTIONAL_COLUMNS = ("frequency_hz", "p_inj_w", "ffr_rms_n", "e_dis_mj", "fnr_mean_n", "fnl_mean_n")
#: Header keys understood in ``# key: value`` lines.
META_KEYS = ("table", "source", "preload_n", "frequency_hz")
#: Tables shipped with the package: number -> file in ``frictiongym.eval/data``.
PAPER_TABLES = {2: "table2.csv", 3: "table3.csv"}

_UM = 1e-6
_MJ = 1e-3


@dataclass(frozen=True)
class MeasuredRow:
    """One constant-voltage measurement (SI units; ``None`` where the table has no column)."""

    voltage: float  # V
    normal_force: float  # N, mean measured normal force
    x_rms: float  # m
    p_dis: float  # W
    p_inj: float | None = None  # W
    friction_force_rms: float | None = None  # N
    energy_per_cycle: float | None = None  # J
    normal_force_right: float | None = None  # N
    normal_force_left: float | None = None  # N


@dataclass(frozen=True)
class MeasuredTable:
    """A measured constant-voltage sweep at one frequency, rows sorted by voltage."""

    name: str
    source: str
    frequency: float  # Hz
    preload: float | None  # N, nominal preload where the table states it
    rows: tuple[MeasuredRow, ...]

    def __len__(self) -> int:
        return len(self.rows)

    def has(self, field: str) -> bool:
        """True when every row has ``field`` (a :class:`MeasuredRow` attribute)."""
        return all(getattr(r, field) is not None for r in self.rows)

    def column(self, field: str) -> np.ndarray:
        """``field`` of every row as a float64 array (SI); ``ValueError`` if the table lacks it."""
        if not self.has(field):
            raise ValueError(f"table {self.name} has no {field} column")
        return np.array([getattr(r, field) for r in self.rows], dtype=np.float64)

    @property
    def voltages(self) -> np.ndarray:
        return self.column("voltage")

    @property
    def optimum_voltage(self) -> float:
        """The voltage of the largest measured P_dis (V)."""
        return float(self.voltages[int(np.argmax(self.column("p_dis")))])


def _number(text: str, column: str, line: int, where: str) -> float:
    try:
        value = float(text.strip())
    except ValueError:
        raise ValueError(f"{where}: line {line}: column {column} must be a number, got {text.strip()!r}") from None
    if not math.isfinite(value):
        raise ValueError(f"{where}: line {line}: column {column} must be finite, got {text.strip()!r}")
    return value


def parse_table(text: str, name: str = "table", where: str = "table") -> MeasuredTable:
    """Parse the CSV ``text`` of a measured table (format in the module docstring)."""
    meta: dict[str, str] = {}
    body: list[tuple[int, str]] = []
    for i, raw in enumerate(text.splitlines(), start=1):
        line = raw.strip()
        if not line:
            continue
        if line.startswith("#"):
            key, sep, value = line[1:].partition(":")
            if sep and key.strip() in META_KEYS:
                meta[key.strip()] = value.strip()
            continue
        body.append((i, raw))
    if not body:
        raise ValueError(f"{where}: no header line with the columns {', '.join(REQUIRED_COLUMNS)}")
    reader = csv.reader(io.StringIO("\n".join(r for _, r in body)))
    lines = [n for n, _ in body]
    header = [h.strip() for h in next(reader)]
    unknown = [h for h in header if h not in REQUIRED_COLUMNS + OPTIONAL_COLUMNS]
    if unknown:
        raise ValueError(
            f"{where}: unknown column {unknown[0]!r} (columns: {', '.join(REQUIRED_COLUMNS + OPTIONAL_COLUMNS)})"
        )
    missing = [c for c in REQUIRED_COLUMNS if c not in header]
    if missing:
        raise ValueError(f"{where}: missing required column {missing[0]!r} (required: {', '.join(REQUIRED_COLUMNS)})")
    if len(set(header)) != len(header):
        raise ValueError(f"{where}: duplicate column names in the header")
    rows: list[MeasuredRow] = []
    freqs: set[float] = set()
    for n, cells in zip(lines[1:], reader, strict=True):
        if len(cells) != len(header):
            raise ValueError(f"{where}: line {n}: expected {len(header)} values, got {len(cells)}")
        v = {h: _number(c, h, n, where) for h, c in zip(header, cells, strict=True)}
        if v["x_rms_um"] < 0.0:
            raise ValueError(f"{where}: line {n}: x_rms_um must lie in [0, inf), got {v['x_rms_um']:g}")
        if "frequency_hz" in v:
            freqs.add(v["frequency_hz"])
        rows.append(
            MeasuredRow(
                voltage=v["voltage_v"],
                normal_force=v["fn_mean_n"],
                x_rms=v["x_rms_um"] * _UM,
                p_dis=v["p_dis_w"],
                p_inj=v.get("p_inj_w"),
                friction_force_rms=v.get("ffr_rms_n"),
                energy_per_cycle=None if "e_dis_mj" not in v else v["e_dis_mj"] * _MJ,
                normal_force_right=v.get("fnr_mean_n"),
                normal_force_left=v.get("fnl_mean_n"),
            )
        )
    if len(rows) < 2:
        raise ValueError(f"{where}: needs at least 2 data rows, got {len(rows)}")
    voltages = [r.voltage for r in rows]
    if len(set(voltages)) != len(voltages):
        raise ValueError(f"{where}: voltage_v values must be distinct")
    if "frequency_hz" in meta:
        freqs.add(_number(meta["frequency_hz"], "frequency_hz", 0, where))
    if len(freqs) != 1:
        what = "a frequency_hz column or a '# frequency_hz: F' header line" if not freqs else "one frequency_hz"
        raise ValueError(f"{where}: the table needs {what} (got {sorted(freqs)})")
    frequency = freqs.pop()
    if frequency <= 0.0:
        raise ValueError(f"{where}: frequency_hz must lie in (0, inf) Hz, got {frequency:g}")
    if max(r.p_dis for r in rows) <= 0.0 or max(r.x_rms for r in rows) <= 0.0:
        raise ValueError(
            f"{where}: p_dis_w and x_rms_um need a positive largest value (residuals are normalized by it)"
        )
    preload = None if "preload_n" not in meta else _number(meta["preload_n"], "preload_n", 0, where)
    return MeasuredTable(
        name=meta.get("table", name),
        source=meta.get("source", where),
        frequency=frequency,
        preload=preload,
        rows=tuple(sorted(rows, key=lambda r: r.voltage)),
    )


def read_table(path: str | Path) -> MeasuredTable:
    """Read a measured table from a CSV file."""
    p = Path(path)
    if not p.is_file():
        raise ValueError(f"table file {str(p)!r} does not exist (or use paper:2 / paper:3)")
    try:
        text = p.read_text(encoding="utf-8")
    except UnicodeDecodeError:
        raise ValueError(f"{p}: not a UTF-8 text (CSV) file") from None
    return parse_table(text, name=p.stem, where=str(p))


def paper_table(number: int) -> MeasuredTable:
    """Table 2 (preload 90 N) or Table 3 (preload 100 N) of the paper, both at 80 Hz."""
    if number not in PAPER_TABLES:
        raise ValueError(f"paper table must be one of {sorted(PAPER_TABLES)}, got {number!r}")
    text = (
        resources.files("frictiongym.eval").joinpath("data").joinpath(PAPER_TABLES[number]).read_text(encoding="utf-8")
    )
    return parse_table(text, name=str(number), where=f"paper:{number}")


def load_table(spec: str) -> MeasuredTable:
    """``paper:2`` or ``paper:3`` for the shipped tables, else the path of a CSV table."""
    if spec.startswith("paper:"):
        key = spec.partition(":")[2]
        if not key.isdigit() or int(key) not in PAPER_TABLES:
            raise ValueError(f"--table paper:N needs N in {sorted(PAPER_TABLES)}, got {spec!r}")
        return paper_table(int(key))
    return read_table(spec)
