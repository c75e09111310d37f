"""MkDocs hook: the tables of the Environments page, generated from the registered ids.

``<!-- frictiongym-env-ids -->`` becomes one row per id (actuator, command range, excitation,
friction, control rate, episode length, randomization) and ``<!-- frictiongym-env-params -->``
one row per ``DamperParams`` field with its default on each preset, both read from
``Scenario.from_env_id``, so the page shows what the code does.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any

IDS_MARKER = "<!-- frictiongym-env-ids -->"
PARAMS_MARKER = "<!-- frictiongym-env-params -->"
#: Units of the DamperParams fields (its docstring); a field missing here shows no unit.
UNITS = {
    "mass": "kg",
    "stiffness": "N/m",
    "damping": "N s/m",
    "frequency": "Hz",
    "amplitude": "N",
    "phase": "rad",
    "mu_c": "-",
    "mu_s": "-",
    "v_s": "m/s",
    "sigma0": "1/m",
    "sigma1": "s/m",
    "sigma2": "s/m",
    "v_d": "m/s",
    "preload": "N",
    "g_pzt": "N/V",
    "k_pzt": "N/m",
    "k_e": "N/m",
    "u_min": "V (piezo) or N (ideal)",
    "u_max": "V (piezo) or N (ideal)",
    "blocking_force": "N",
    "free_stroke": "m",
    "pad_force_loss": "N",
    "amp_bandwidth": "Hz",
    "amp_slew_rate": "command unit/s",
    "dt": "s",
}
#: Units of the randomized quantities.
RANDOM_UNITS = {"frequency": " Hz", "amplitude": " N", "mu_c": ""}


def _num(value: Any) -> str:
    if isinstance(value, float):
        return "inf" if math.isinf(value) else f"{value:.6g}"
    return str(value)


def ids_table() -> str:
    from frictiongym.envs.registration import ENV_IDS
    from frictiongym.envs.scenario import Scenario

    rows = [
        "| id | actuator, command | excitation | friction | control rate | episode | randomized per episode |",
        "|---|---|---|---|---|---|---|",
    ]
    for env_id in ENV_IDS:
        sc = Scenario.from_env_id(env_id)
        p = sc.params
        unit = "V (stack voltage U_N)" if p.actuator == "piezo" else "N (normal force F_N)"
        rand = (
            ", ".join(f"{n} {_num(lo)}-{_num(hi)}{RANDOM_UNITS.get(n, '')}" for n, lo, hi in sc.randomize) or "nothing"
        )
        rows.append(
            f"| `{env_id}` | {p.actuator}, [{_num(p.u_min)}, {_num(p.u_max)}] {unit} | "
            f"{_num(p.frequency)} Hz, {_num(p.amplitude)} N | {p.friction_model}, mu_c = {_num(p.mu_c)} | "
            f"{_num(sc.control_rate)} Hz | {_num(sc.episode_duration)} s ({sc.episode_steps} steps) | {rand} |"
        )
    return "\n".join(rows) + "\n"


def params_table() -> str:
    from frictiongym.envs.core.params import DamperParams
    from frictiongym.envs.scenario import Scenario

    paper, ideal = (Scenario.from_kwargs(preset=name).params for name in ("paper", "ideal"))
    rows = ["| field | unit | paper preset | ideal preset |", "|---|---|---|---|"]
    for f in dataclasses.fields(DamperParams):
        unit = UNITS.get(f.name, "")
        rows.append(f"| `{f.name}` | {unit} | {_num(getattr(paper, f.name))} | {_num(getattr(ideal, f.name))} |")
    return "\n".join(rows) + "\n"


def on_page_markdown(markdown: str, page: Any, config: Any, files: Any) -> str:
    if IDS_MARKER in markdown:
        markdown = markdown.replace(IDS_MARKER, ids_table())
    if PARAMS_MARKER in markdown:
        markdown = markdown.replace(PARAMS_MARKER, params_table())
    return markdown
