"""Outputs of ``frictiongym identify``: the scenario file, the tables and the validation figure.

The scenario is an ordinary scenario file (:meth:`~frictiongym.envs.scenario.Scenario.from_file`
reads it), so ``train``, ``eval``, ``compare`` and ``optimum`` take it with ``--scenario FILE``;
the fitted values, their 95 % intervals, what the data do not determine and the recordings'
provenance stand in its leading comments.
"""

from __future__ import annotations

import hashlib
import json
import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from ..envs.core.params import DamperParams
from ..envs.scenario import Scenario
from .identification import IdentificationResult, RecordingValidation
from .recording import Recording

#: DamperParams fields an identified scenario states explicitly (the rest are the preset's).
SCENARIO_FIELDS = (
    "mass",
    "stiffness",
    "damping",
    "mu_c",
    "mu_s",
    "v_s",
    "v_d",
    "sigma0",
    "sigma1",
    "sigma2",
    "preload",
    "k_e",
    "pad_force_loss",
    "frequency",
    "amplitude",
)


#: Share of the excitation force's variance its strongest line must hold for the recording to
#: count as a tone test (whose frequency and amplitude then become the scenario's).
TONE_SHARE = 0.8


def dominant_tone(rec: Recording) -> tuple[float, float, float]:
    """Frequency (Hz), amplitude (N) and share of the variance of the strongest line of the
    excitation force."""
    f = rec.f_exc - rec.f_exc.mean()
    n = f.size
    spec = np.fft.rfft(f * np.hanning(n), n=8 * n)
    freqs = np.fft.rfftfreq(8 * n, rec.sample_period)
    k = int(np.argmax(np.abs(spec[1:]))) + 1
    from scipy.optimize import minimize_scalar

    def amplitude(fr: float) -> float:
        w = 2.0 * math.pi * fr * rec.time
        a = np.column_stack([np.cos(w), np.sin(w)])
        coef, *_ = np.linalg.lstsq(a, f, rcond=None)
        return float(math.hypot(coef[0], coef[1]))

    df = float(freqs[1] - freqs[0])
    best = minimize_scalar(lambda fr: -amplitude(fr), bounds=(freqs[k] - df, freqs[k] + df), method="bounded")
    fr = float(best.x)
    amp = amplitude(fr)
    return fr, amp, 0.5 * amp**2 / max(float(np.var(f)), 1e-300)


def scenario_of(result: IdentificationResult, recs: Sequence[Recording], control_rate: float | None = None) -> Scenario:
    """The scenario of the identified physics at the tone of the first recording that is a tone
    test (its strongest line holds :data:`TONE_SHARE` of the force's variance), else at the base
    scenario's frequency and amplitude."""
    p = result.params
    fr, amp = p.frequency, p.amplitude
    for r in recs:
        f_r, a_r, share = dominant_tone(r)
        if share >= TONE_SHARE:
            fr, amp = min(max(f_r, 1.0), 1000.0), a_r
            break
    return scenario_for(p, fr, amp, "identified", control_rate)


def scenario_for(
    p: DamperParams, frequency: float, amplitude: float, name: str, control_rate: float | None = None
) -> Scenario:
    """The scenario of fitted physics ``p`` (its :data:`SCENARIO_FIELDS` stated on the paper or
    ideal preset) excited at ``frequency`` (Hz) and ``amplitude`` (N)."""
    overrides: dict[str, Any] = {}
    for field_name in SCENARIO_FIELDS:
        if p.actuator == "ideal" and field_name in ("preload", "k_e", "pad_force_loss"):
            continue
        overrides[field_name] = float(getattr(p, field_name))
    if p.actuator == "piezo":
        for amp_field in ("amp_bandwidth", "amp_slew_rate"):
            if math.isfinite(getattr(p, amp_field)):
                overrides[amp_field] = float(getattr(p, amp_field))
    overrides["frequency"] = round(frequency, 6)
    overrides["amplitude"] = round(amplitude, 6)
    overrides["friction_model"] = "lugre"
    preset = "ideal" if p.actuator == "ideal" else "paper"
    kw: dict[str, Any] = {"preset": preset, "params": overrides, "name": name}
    if control_rate is not None:
        kw["control_rate"] = control_rate
    return Scenario.from_kwargs(**kw)


def _digest(path: str | None) -> str:
    if path is None or not Path(path).is_file():
        return "-"
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()[:16]


def scenario_text(
    scenario: Scenario,
    result: IdentificationResult,
    recs: Sequence[Recording],
    paths: Sequence[str | None],
    command: str,
) -> str:
    """The scenario as YAML, with the fit's values, intervals and provenance as comments."""
    import yaml

    lines = [
        "# Scenario identified by frictiongym identify from measured time series (output error).",
        f"# command: {command}",
        f"# converged: {result.converged}; residual variance per dof s^2 = {result.residual_variance:.4g} "
        f"(1 when the stated noise levels are right); {result.n_obs} residuals; wall {result.wall_s:.1f} s",
        "# recordings (name, samples, rate, sha256[:16], provenance):",
    ]
    for r, pth in zip(recs, paths, strict=True):
        prov = json.dumps(dict(r.provenance), default=str, sort_keys=True)
        lines.append(
            f"#   {r.name}: {r.time.size} samples at {1.0 / r.sample_period:.6g} Hz, {_digest(pth)}, {prov[:300]}"
        )
    lines.append("# fitted values and 95 % intervals (SI; Jacobian at the optimum, Student t):")
    for e in result.estimates:
        flag = "" if e.determined else "   NOT DETERMINED"
        lines.append(f"#   {e.name:15s} = {e.value:.6g} {e.unit}  [{e.low:.6g}, {e.high:.6g}]{flag}")
    fixed = [n for n in SCENARIO_FIELDS if n not in result.free and n not in ("frequency", "amplitude")]
    lines.append(f"# fixed at the base scenario's values (not fitted): {', '.join(fixed)}")
    for u in result.undetermined:
        lines.append(f"# {u}")
    for m in result.message:
        lines.append(f"# {m}")
    lines.append(
        "# frequency and amplitude: the strongest excitation line of the first tone recording "
        "(else the base scenario's)."
    )
    body = yaml.safe_dump(scenario.to_dict(), sort_keys=False)
    return "\n".join(lines) + "\n" + body


def estimates_table(result: IdentificationResult, truth: DamperParams | None = None) -> str:
    """A plain-text table of the estimates (and the truth, for synthetic data)."""
    head = f"{'parameter':15s} {'value':>12s} {'95% low':>12s} {'95% high':>12s} {'unit':6s} determined"
    if truth is not None:
        head += f" {'true':>12s} covered"
    rows = [head]
    for e in result.estimates:
        row = f"{e.name:15s} {e.value:12.6g} {e.low:12.6g} {e.high:12.6g} {e.unit:6s} {'yes' if e.determined else 'NO':10s}"
        if truth is not None:
            tv = float(getattr(truth, e.name))
            row += f" {tv:12.6g} {'yes' if e.covers(tv) else 'NO'}"
        rows.append(row)
    return "\n".join(rows)


def correlation_table(result: IdentificationResult) -> str:
    names = list(result.free)
    rows = [" " * 15 + "".join(f"{n[:8]:>9s}" for n in names)]
    for i, n in enumerate(names):
        rows.append(f"{n:15s}" + "".join(f"{result.correlation[i, j]:9.3f}" for j in range(len(names))))
    return "\n".join(rows)


def validation_table(rows: Sequence[RecordingValidation]) -> str:
    head = (
        f"{'recording':20s} {'role':9s} {'x_rms meas um':>14s} {'x_rms sim um':>13s} "
        f"{'P_dis meas W':>13s} {'P_dis sim W':>12s} {'NRMSE x %':>10s}"
    )
    out = [head]
    for v in rows:
        out.append(
            f"{v.name:20s} {'fitted' if v.fitted else 'held out':9s} {v.x_rms_measured * 1e6:14.3f} "
            f"{v.x_rms_simulated * 1e6:13.3f} {v.p_dis_measured:13.4f} {v.p_dis_simulated:12.4f} {v.nrmse_x * 100:10.3f}"
        )
    return "\n".join(out)


def validation_json(result: IdentificationResult, rows: Sequence[RecordingValidation]) -> dict[str, Any]:
    return {
        "converged": result.converged,
        "residual_variance": result.residual_variance,
        "wall_s": result.wall_s,
        "n_obs": result.n_obs,
        "messages": result.message,
        "undetermined": result.undetermined,
        "estimates": [
            {"name": e.name, "value": e.value, "low": e.low, "high": e.high, "unit": e.unit, "determined": e.determined}
            for e in result.estimates
        ],
        "free": list(result.free),
        "correlation": result.correlation.tolist(),
        "noise_std": result.noise_std,
        "recordings": [
            {
                "name": v.name,
                "fitted": v.fitted,
                "x_rms_measured_m": v.x_rms_measured,
                "x_rms_simulated_m": v.x_rms_simulated,
                "p_dis_measured_w": v.p_dis_measured,
                "p_dis_simulated_w": v.p_dis_simulated,
                "nrmse_x": v.nrmse_x,
            }
            for v in rows
        ],
    }


def plot_validation(rows: Sequence[RecordingValidation], path: Path, window: float = 0.05) -> Path:
    """Measured vs simulated displacement (the last ``window`` s) and friction-displacement loops
    (friction force from Eq. 1 with the fitted m, k, c against the simulated one), per recording."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    n = len(rows)
    fig, axes = plt.subplots(n, 2, figsize=(11, 3.2 * n), squeeze=False)
    for i, v in enumerate(rows):
        sel = v.time >= v.time[-1] - window
        ax = axes[i, 0]
        ax.plot(v.time[sel], v.x_measured[sel] * 1e6, ".", ms=2, label="measured")
        ax.plot(v.time[sel], v.x_simulated[sel] * 1e6, "-", lw=1, label="simulated")
        ax.set_xlabel("t (s)")
        ax.set_ylabel("x (um)")
        role = "fitted" if v.fitted else "held out"
        ax.set_title(f"{v.name} ({role}): NRMSE {v.nrmse_x * 100:.2f} %")
        ax.legend(loc="upper right", fontsize=8)
        ax = axes[i, 1]
        ax.plot(v.x_measured[sel] * 1e6, v.ff_measured[sel], ".", ms=2, label="Eq. 1 from data")
        ax.plot(v.x_simulated[sel] * 1e6, v.ff_simulated[sel], "-", lw=1, label="simulated")
        ax.set_xlabel("x (um)")
        ax.set_ylabel("F_f (N)")
        ax.set_title(f"P_dis: {v.p_dis_measured:.3f} W (data) / {v.p_dis_simulated:.3f} W (model)")
        ax.legend(loc="upper right", fontsize=8)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
