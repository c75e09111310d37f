"""The one ``info`` schema of every frictiongym env: names, units and meaning, defined once.

The single env (:class:`~frictiongym.envs.friction_damper.FrictionDamperEnv`) returns these
entries as Python scalars, the vector env
(:class:`~frictiongym.envs.vector.FrictionDamperVectorEnv`) as arrays of one value per copy
(with Gymnasium's ``"_name"`` masks), and the stable-baselines3 adapter
(:class:`~frictiongym.envs.sb3_vec_env.FrictionDamperSB3VecEnv`) as one dict of scalars per
copy. All three read them from the same row that the jitted control step writes
(:func:`~frictiongym.envs.step_kernel.env_step`), so they cannot disagree.

Every step's info also holds ``"ledger"``: the cumulative energy ledger since the copy's
reset, a dict of the :data:`LEDGER_FIELDS` (J), whose ``residual`` is what the ledger cannot
account for (round-off for the energy-consistent integrator).

| name | unit | meaning |
|---|---|---|
| ``p_dis`` | W | energy dissipated in the contact over the step / its duration (never negative) |
| ``p_fric`` | W | friction power, the integral of F_f v over the step / its duration: the reward before normalization |
| ``p_inj`` | W | power injected by the excitation force |
| ``p_visc`` | W | power dissipated by the viscous damping c |
| ``f_n`` | N | normal force during the last substep (negative: the pads lost contact) |
| ``u_n`` | V or N | command applied after the amplifier (voltage for the piezo preset, force for the ideal actuator) |
| ``u_cmd`` | V or N | command the action asked for, after saturation to the command range |
| ``f_fric`` | N | friction force of the last substep |
| ``action_saturated`` | bool | the action lay outside [-1, 1] and was clipped, as the amplifier would |
| ``time`` | s | simulated time at the end of the step |
| ``newton_failures`` | count | LuGre substeps of the step whose Newton iteration hit its cap (last iterate used) |
| ``coulomb_no_friction`` | count | Coulomb substeps of the step run without friction (stopping would need a driving friction force) |
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any


@dataclass(frozen=True)
class InfoField:
    """One entry of the step ``info``: its key, SI unit, Python type and meaning."""

    name: str
    unit: str
    kind: type
    doc: str


#: Columns of the info row written by the jitted step (compile-time constants for numba).
I_P_DIS = 0
I_P_FRIC = 1
I_P_INJ = 2
I_P_VISC = 3
I_F_N = 4
I_U_N = 5
I_U_CMD = 6
I_F_FRIC = 7
I_SATURATED = 8
I_TIME = 9
I_NEWTON_FAIL = 10
I_NO_FRICTION = 11
N_INFO = 12

#: The step info entries, in the column order of the info row.
INFO_FIELDS: tuple[InfoField, ...] = (
    InfoField("p_dis", "W", float, "energy dissipated in the contact over the step / its duration (never negative)"),
    InfoField("p_fric", "W", float, "friction power over the step (integral of F_f v / duration): the raw reward"),
    InfoField("p_inj", "W", float, "power injected by the excitation force"),
    InfoField("p_visc", "W", float, "power dissipated by the viscous damping c"),
    InfoField("f_n", "N", float, "normal force during the last substep (negative: contact lost)"),
    InfoField("u_n", "V or N", float, "command applied after the amplifier"),
    InfoField("u_cmd", "V or N", float, "command asked for by the action, after saturation to the command range"),
    InfoField("f_fric", "N", float, "friction force of the last substep"),
    InfoField("action_saturated", "bool", bool, "the action lay outside [-1, 1] and was clipped"),
    InfoField("time", "s", float, "simulated time at the end of the step"),
    InfoField("newton_failures", "count", int, "LuGre substeps whose Newton iteration hit its cap"),
    InfoField("coulomb_no_friction", "count", int, "Coulomb substeps run without friction"),
)
INFO_NAMES: tuple[str, ...] = tuple(f.name for f in INFO_FIELDS)

#: Columns of the cumulative ledger row (J) kept per copy, see :func:`~frictiongym.envs.step_kernel.env_step`.
L_W_EXC = 0
L_W_VISC = 1
L_W_FRIC = 2
L_D_FRIC = 3
L_E0 = 4  # stored energy at reset
L_E = 5  # stored energy now
L_RESIDUAL = 6  # W_exc - W_visc - D_fric - (E - E0): what the ledger cannot account for
N_LEDGER = 7

#: The ledger entries (all J), in the column order of the ledger row.
LEDGER_FIELDS: tuple[InfoField, ...] = (
    InfoField("w_exc", "J", float, "work done by the excitation force on the mass"),
    InfoField("w_visc", "J", float, "energy dissipated by the viscous damping"),
    InfoField("w_fric", "J", float, "work done by the mass on the friction element"),
    InfoField("d_fric", "J", float, "energy dissipated in the contact"),
    InfoField("stored_energy_initial", "J", float, "kinetic + spring + bristle energy at reset"),
    InfoField("stored_energy", "J", float, "kinetic + spring + bristle energy now"),
    InfoField("residual", "J", float, "w_exc - w_visc - d_fric - (stored_energy - stored_energy_initial)"),
)
LEDGER_NAMES: tuple[str, ...] = tuple(f.name for f in LEDGER_FIELDS)

assert len(INFO_FIELDS) == N_INFO and len(LEDGER_FIELDS) == N_LEDGER  # the column constants above


def ledger_row_dict(row: list[float]) -> dict[str, float]:
    """One ledger row (as a list of floats) as a dict of floats (J): the SB3 adapter's per-copy
    ``ledger`` and the single env's :attr:`ledger`. Spelled out field by field: a dict literal
    costs less than a loop over :data:`LEDGER_FIELDS` (``tests/test_step_core.py`` checks that
    it follows the fields and their order)."""
    w_exc, w_visc, w_fric, d_fric, e0, e, residual = row
    return {
        "w_exc": w_exc,
        "w_visc": w_visc,
        "w_fric": w_fric,
        "d_fric": d_fric,
        "stored_energy_initial": e0,
        "stored_energy": e,
        "residual": residual,
    }


def step_info_dict(row: list[float]) -> dict[str, Any]:
    """An info row followed by its ledger row (one list of ``N_INFO + N_LEDGER`` floats) as the
    single env's step ``info``: the :data:`INFO_FIELDS` as typed scalars, then ``"ledger"``,
    :func:`ledger_row_dict` of the ledger row.

    The one builder of the typed info dict. Spelled out field by field, the ledger too (not a
    call of :func:`ledger_row_dict`): the single env builds it every step, and one dict literal
    costs less than a loop over :data:`INFO_FIELDS` (about 3x) or a second call (about 0.6 us, 5 %
    of a step) (``tests/test_step_core.py`` and ``tests/test_single_env_fast_path.py`` check it
    against the fields, their order and types, and :func:`ledger_row_dict`)."""
    (
        p_dis,
        p_fric,
        p_inj,
        p_visc,
        f_n,
        u_n,
        u_cmd,
        f_fric,
        saturated,
        time,
        newton_fail,
        no_friction,
        w_exc,
        w_visc,
        w_fric,
        d_fric,
        e0,
        e,
        residual,
    ) = row
    return {
        "p_dis": p_dis,
        "p_fric": p_fric,
        "p_inj": p_inj,
        "p_visc": p_visc,
        "f_n": f_n,
        "u_n": u_n,
        "u_cmd": u_cmd,
        "f_fric": f_fric,
        "action_saturated": saturated != 0.0,
        "time": time,
        "newton_failures": int(newton_fail),
        "coulomb_no_friction": int(no_friction),
        "ledger": {
            "w_exc": w_exc,
            "w_visc": w_visc,
            "w_fric": w_fric,
            "d_fric": d_fric,
            "stored_energy_initial": e0,
            "stored_energy": e,
            "residual": residual,
        },
    }


__all__ = [
    "INFO_FIELDS",
    "INFO_NAMES",
    "LEDGER_FIELDS",
    "LEDGER_NAMES",
    "N_INFO",
    "N_LEDGER",
    "InfoField",
    "ledger_row_dict",
    "step_info_dict",
]
