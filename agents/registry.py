"""Agent specs of the command line: ``constant:0``, ``analytic``, ``switching``, ``ppo:RUN`` ...

Grammar: ``NAME`` or ``NAME:ARGUMENT``.

| spec | agent | gains |
|---|---|---|
| ``constant:U`` | constant command U (V for the paper preset, N for the ideal one) | |
| ``analytic`` | the paper's constant optimum (Eq. 14 -> F_N,opt, Eq. 24 -> command) | |
| ``best-constant`` | the best constant command on the simulator | |
| ``switching`` | bang-bang on sign(x v) | ``f_high``, ``f_low`` (N) |
| ``modulated`` | Inaudi's modulated friction | ``g`` (N/m) |
| ``lyapunov`` | F_N = g abs(v) (Lyapunov, regularized) | ``g`` (N s/m) |
| ``clipped-optimal`` | clipped power-matched linear force, F_N = abs(f_d)/mu_c | ``k_d`` (N/m), ``c_d`` (N s/m) |
| ``clipped-optimal-lugre`` | the same, F_N = abs(f_d) / (LuGre sliding force per F_N) | ``k_d``, ``c_d`` |
| ``open-loop`` | optimized periodic schedule | ``harmonics``, ``coefficients`` |
| ``best-known`` | the best known periodic programme (:func:`~frictiongym.agents.optimum.find_best_known`), played per grid phase; ``optimal`` is its old name (kept for one release) | |
| ``ppo:PATH`` | a trained SB3 model (also ``sac``, ``td3``, ``a2c``, ``ddpg``; ``sb3:PATH`` reads the algorithm from the run), see :mod:`.sb3_loader` | |
| ``pretrained:NAME`` | a policy shipped with the package (``frictiongym models`` lists them), see :mod:`.pretrained` | |
| ``mod:Name`` | user code, ``module.path:Name[:key=value,...]`` or ``file.py:Name[...]``, see :mod:`.adapters` | |

A law without arguments is tuned on the simulator for the scenario (cached); with
``key=value`` arguments (comma-separated, values as Python literals) the given gains are used
and the others keep their untuned defaults, e.g. ``switching:f_high=200,f_low=0``.
"""

from __future__ import annotations

import ast
import math
import re
from dataclasses import dataclass, field
from typing import Any

from ..envs.scenario import Scenario
from .adapters import CUSTOM, make_code_agent
from .analytic import AnalyticOptimumAgent
from .base import Agent
from .best_constant import BestConstantAgent
from .cache import TuningCache
from .clipped_optimal import ClippedOptimalAgent, LuGreClippedOptimalAgent
from .constant import ConstantAgent
from .lyapunov import LyapunovAgent
from .modulated import ModulatedFrictionAgent
from .open_loop import OpenLoopAgent
from .sb3_loader import ALGORITHMS, AUTO_ALGO, SB3Agent
from .switching import SwitchingAgent
from .tunable import TunableLaw
from .tuning import QUICK_SETUP, TuningSetup

TUNABLE: dict[str, type[TunableLaw]] = {
    cls.name: cls
    for cls in (SwitchingAgent, ModulatedFrictionAgent, LyapunovAgent, ClippedOptimalAgent, LuGreClippedOptimalAgent)
}
#: Every baseline name, in the order the reports list them.
BASELINES = ("constant", "analytic", "best-constant", *TUNABLE, "open-loop", "best-known")
#: The spec prefix of the policies shipped with the package (``pretrained:NAME``).
PRETRAINED = "pretrained"
#: Old names still accepted (one release): old -> new.
ALIASES = {"optimal": "best-known"}
#: Quick open-loop search (tests, ``--quick``): harmonics, generations, population.
QUICK_OPEN_LOOP = {"harmonics": 4, "generations": 6, "population": 16}


@dataclass(frozen=True)
class AgentSpec:
    """A parsed spec: ``name``, the raw ``argument`` after the colon, and ``options`` (key=value)."""

    text: str
    name: str
    argument: str | None = None
    options: dict[str, Any] = field(default_factory=dict)


def known_names() -> str:
    """The accepted spec forms, for error messages."""
    models = (*(f"{a}:PATH" for a in (*ALGORITHMS, AUTO_ALGO)), f"{PRETRAINED}:NAME")
    return ", ".join(["constant:U", *BASELINES[1:], *models, "module:Name"])


#: ``module.path:Name[:options]`` or ``file.py:Name[:options]``: an agent from user code.
_CODE_SPEC = re.compile(
    r"^(?P<module>[A-Za-z_][\w]*(?:\.[A-Za-z_]\w*)*|[^:]+\.py):(?P<attr>[A-Za-z_]\w*)(?::(?P<opts>.*))?$"
)


def _split_top_level(text: str) -> list[str]:
    """``text`` split at the commas outside brackets, blanks dropped."""
    parts: list[str] = []
    cur: list[str] = []
    depth = 0
    for ch in text:
        depth += ch in "([{"
        depth -= ch in ")]}"
        if ch == "," and depth == 0:
            parts.append("".join(cur))
            cur = []
        else:
            cur.append(ch)
    parts.append("".join(cur))
    return [p for p in (s.strip() for s in parts) if p]


def parse_options(text: str, options: str, head: str, strings: bool) -> dict[str, Any]:
    """The ``key=value[,key=value...]`` options of spec ``text`` (``head``: what precedes them,
    for the message), values as Python literals; ``strings``: a value that is not a literal is
    kept as its text (user code), else a ValueError. The one option parser of every spec form."""
    out: dict[str, Any] = {}
    for item in _split_top_level(options):
        key, eq, raw = item.partition("=")
        key = key.strip()
        if not eq or not key.isidentifier():
            raise ValueError(f"agent {text!r}: expected {head}:key=value[,key=value...], got {item!r}")
        try:
            out[key] = ast.literal_eval(raw.strip())
        except (ValueError, SyntaxError):
            if not strings:
                raise ValueError(
                    f"agent {text!r}: the value of {key} must be a number or a list of numbers, got {raw.strip()!r}"
                ) from None
            out[key] = raw.strip()
    return out


def split_code_spec(text: str) -> tuple[str, str, dict[str, Any]] | None:
    """``(module or file, attribute, options)`` of a ``module.path:Name[:key=value,...]`` spec,
    or None if ``text`` is not of that form. ValueError (one line) for malformed options."""
    m = _CODE_SPEC.match(text.strip())
    if m is None:
        return None
    head = f"{m['module']}:{m['attr']}"
    return m["module"], m["attr"], parse_options(text, m["opts"] or "", head, strings=True)


def parse_spec(spec: str) -> AgentSpec:
    """Parse an agent spec; ValueError (one line, listing the known specs) if malformed."""
    if not isinstance(spec, str) or not spec.strip():
        raise ValueError(f"agent spec must be a non-empty string; known: {known_names()}")
    text = spec.strip()
    name, sep, arg = text.partition(":")
    name = name.strip().lower()
    if name == PRETRAINED:  # a shipped policy by name (frictiongym models)
        if not arg.strip():
            raise ValueError(f"agent {text!r} needs a name: {PRETRAINED}:NAME (frictiongym models lists them)")
        from .pretrained import policy_dir

        policy_dir(arg.strip())  # an unknown name fails here, before any work
        return AgentSpec(text, name, arg.strip())
    if name not in BASELINES and name not in ALIASES and name not in ALGORITHMS and name != AUTO_ALGO:
        code = split_code_spec(text)
        if code is None:
            raise ValueError(f"unknown agent {text!r}; known: {known_names()}")
        return AgentSpec(text, CUSTOM, f"{code[0]}:{code[1]}", code[2])
    if name in ALGORITHMS or name == AUTO_ALGO:
        if not arg.strip():
            raise ValueError(f"agent {text!r} needs a path: {name}:PATH (a run folder or a model .zip)")
        return AgentSpec(text, name, arg.strip())
    if name == "constant":
        try:
            value = float(arg)
        except ValueError:
            raise ValueError(
                f"agent {text!r}: expected constant:U with U a number (V for the paper preset, N for the ideal one)"
            ) from None
        if not math.isfinite(value):
            raise ValueError(f"agent {text!r}: the constant command must be finite")
        return AgentSpec(text, name, arg.strip(), {"command": value})
    if not sep:
        return AgentSpec(text, name)
    if name in ("analytic", "best-constant", "best-known", "optimal"):
        raise ValueError(f"agent {text!r}: {name} takes no arguments")
    options = parse_options(text, arg, name, strings=False)
    allowed = TUNABLE[name].gain_names if name in TUNABLE else ("harmonics", "coefficients")
    unknown = sorted(set(options) - set(allowed))
    if unknown:
        raise ValueError(f"agent {text!r}: {name} takes {', '.join(allowed)}; unknown {', '.join(unknown)}")
    return AgentSpec(text, name, arg.strip(), options)


def scenario_of_env(env: Any) -> Scenario:
    """The :class:`Scenario` of a FrictionDamper env, its vector env, or a wrapper of either."""
    base = getattr(env, "unwrapped", env)
    scenario = getattr(base, "scenario", None)
    if not isinstance(scenario, Scenario):
        raise ValueError(
            f"cannot read the scenario of {type(base).__name__}: expected a frictiongym FrictionDamper env"
        )
    return scenario


def make_agent(
    spec: str | AgentSpec,
    scenario: Scenario | None = None,
    *,
    env: Any = None,
    cache: TuningCache | None = None,
    setup: TuningSetup | None = None,
    quick: bool = False,
    device: str = "cpu",
    vecnormalize: str | None = None,
) -> Agent:
    """Build the agent of ``spec`` for ``scenario`` (or the scenario of ``env``): a baseline is
    tuned on exactly that scenario. ``quick`` uses the cheap tuning settings (:data:`QUICK_SETUP`);
    ``vecnormalize`` names the statistics of a trained model."""
    s = parse_spec(spec) if isinstance(spec, str) else spec
    if s.name in ALGORITHMS or s.name == AUTO_ALGO or s.name == PRETRAINED:
        if s.name == PRETRAINED:
            from .pretrained import load_pretrained

            model = load_pretrained(s.argument or "", device=device)
        else:
            model = SB3Agent(s.name, s.argument or "", device=device, vecnormalize=vecnormalize)
        target = scenario if scenario is not None else (scenario_of_env(env) if env is not None else None)
        if target is not None:
            model.check_scenario(target)
        return model
    if env is not None:
        env_scenario = scenario_of_env(env)
        if scenario is not None and scenario != env_scenario:
            raise ValueError("make_agent got both scenario and env, and they differ")
        scenario = env_scenario
    if scenario is None:
        raise ValueError(f"agent {s.text!r} needs the scenario: pass scenario or env")
    tuning = setup or (QUICK_SETUP if quick else None)
    agent: Agent
    if s.name == CUSTOM:
        module, _, attr = (s.argument or "").rpartition(":")
        return make_code_agent(s.text, module, attr, s.options, scenario)
    if s.name == "constant":
        agent = ConstantAgent(scenario, s.options["command"])
    elif s.name == "analytic":
        agent = AnalyticOptimumAgent(scenario)
    elif s.name == "best-constant":
        agent = BestConstantAgent(scenario, cache=cache, quick=quick, setup=setup)
    elif s.name in ("best-known", "optimal"):
        from .optimum import BestKnownAgent, OptimalAgent

        agent = (BestKnownAgent if s.name == "best-known" else OptimalAgent)(scenario, cache=cache, quick=quick)
    elif s.name in TUNABLE:
        agent = TUNABLE[s.name](scenario, gains=s.options or None, setup=tuning, cache=cache)
    else:
        kw = dict(QUICK_OPEN_LOOP) if quick else {}
        kw.update(s.options)
        agent = OpenLoopAgent(scenario, setup=tuning, cache=cache, **kw)
    agent.spec = s.text
    return agent
