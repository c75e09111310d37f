"""Scenario suites: named, versioned lists of scenarios, kept as YAML data.

A suite file (the packaged ones are in ``eval/suites/``; copy one to start your
own) holds::

    name: frequency            # a label for the reports
    version: 1                 # bump when the scenarios change, so results stay comparable
    description: ...
    scenarios:                 # scenarios as Scenario.to_dict mappings (env_id, keywords, name)
      - {env_id: frictiongym/FrictionDamperIdeal-v0, name: nominal}
    sweeps:                    # one scenario per value (the product over several keys)
      - base: {env_id: frictiongym/FrictionDamperIdeal-v0}
        vary: {frequency: [20, 44, 80]}   # a Scenario keyword, or any DamperParams field
    draws:                     # fixed seeded draws of a randomized scenario
      - {scenario: {env_id: frictiongym/FrictionDamperRandom-v0}, n: 8, seed: 0}
    train:                     # optional: what `frictiongym compare --suite` trains on
      - {env_id: frictiongym/FrictionDamperIdeal-v0, randomize: {frequency: [20, 200]}}
    # train: each              # ... or one specialist per scenario, evaluated on its own scenario
    hyperparams:               # optional: algo -> hyperparameter file of the training
      ppo: ppo_generalist.yml  # (beside the suite file, else a packaged one; --hyperparams wins)

A relative ``excitation.path`` (the ``record`` family) is read from beside the suite file.
Every evaluated entry becomes a fixed (non-randomized) :class:`~frictiongym.envs.scenario.Scenario`,
so each has its own references (best constant, tuned baselines). The ``train`` entries may be
randomized: each is the training distribution of one generalist policy (one per actuator, say),
which ``compare --suite`` then evaluates on every scenario it can act in. ``train: each`` trains
one *specialist* per scenario instead (e.g. one per excitation family of ``broadband``), each
evaluated on its own scenario only, all in one table row.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from functools import partial
from importlib import resources
from itertools import product
from pathlib import Path
from typing import Any

from ..envs.config_files import SUITE_FILE, check_config, load_config
from ..envs.scenario import SCENARIO_KWARGS, Scenario, resolve_record_path
from ..envs.userfiles import short

#: The keys of a suite file (its schema: :data:`frictiongym.envs.config_files.SUITE_FILE`).
SUITE_KEYS = tuple(SUITE_FILE.keys)


@dataclass(frozen=True)
class Suite:
    """A named, versioned tuple of fixed scenarios."""

    name: str
    version: int
    description: str
    scenarios: tuple[Scenario, ...]
    source: str  # the file it was read from
    #: training scenarios of ``frictiongym compare --suite`` (may be randomized; from registered ids)
    train: tuple[Scenario, ...] = ()
    #: ``train: each``: one specialist per scenario (``train`` is then the scenarios themselves)
    train_each: bool = False
    #: ``(algo, file name)`` pairs: the hyperparameter file of each algorithm's training
    #: (resolved by :func:`frictiongym.train.config.resolve_hyperparams_file`)
    hyperparams: tuple[tuple[str, str], ...] = ()

    def hyperparams_for(self, algo: str) -> str | None:
        """The suite's hyperparameter file name for ``algo`` (None: the packaged default)."""
        return dict(self.hyperparams).get(algo)

    def as_dict(self) -> dict[str, Any]:
        return {
            "name": self.name,
            "version": self.version,
            "description": self.description,
            "source": self.source,
            "scenarios": [s.to_dict() for s in self.scenarios],
            "train": "each" if self.train_each else [s.to_dict() for s in self.train],
            "hyperparams": dict(self.hyperparams),
        }


def packaged_suites() -> dict[str, Path]:
    """Name -> file of every suite shipped with the package."""
    folder = resources.files("frictiongym.eval").joinpath("suites")
    return {Path(str(f)).stem: Path(str(f)) for f in folder.iterdir() if str(f).endswith(".yml")}


def load_suite(name_or_path: str | Path) -> Suite:
    """A packaged suite by name (``nominal``, ``frequency``, ``robustness``, ``random``, ``broadband``) or a
    suite file by path. Errors name the file and the entry."""
    packaged = packaged_suites()
    key = str(name_or_path)
    if key in packaged:
        path = packaged[key]
    else:
        path = Path(name_or_path)
        if not path.is_file():
            raise ValueError(f"--suite {key!r} is neither a packaged suite ({', '.join(sorted(packaged))}) nor a file")
    # the one config loader: keys and types checked, errors with file, line and key
    file = load_config(path, SUITE_FILE)
    return suite_from_dict(file.data, str(path), file.lines)


def suite_argument(suite: Suite) -> str:
    """What ``--suite`` takes to load ``suite`` again: a packaged suite's name, else its file."""
    packaged = packaged_suites().get(suite.name)
    if packaged is not None and Path(str(packaged)) == Path(suite.source):
        return suite.name
    return suite.source


def _entry(where: str, data: Any, base: Path | None = None) -> Scenario:
    try:
        return Scenario.from_dict(_record_beside(data, base))
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{where}: {exc}") from None


def _record_beside(data: Any, base: Path | None) -> Any:
    """A relative ``excitation.path`` (a recorded force) read from beside the suite file."""
    return resolve_record_path(data, base)


def _with_value(base: Mapping[str, Any], key: str, value: Any) -> dict[str, Any]:
    d = dict(base)
    if key in SCENARIO_KWARGS:
        d[key] = value
    else:  # a DamperParams field
        d["params"] = {**dict(d.get("params") or {}), key: value}
    return d


def _at(source: str, lines: Mapping[tuple[Any, ...], int], key: str, i: int) -> str:
    """Where entry ``key[i]`` of a suite lies, for an error message (its line where known)."""
    line = lines.get((key, i))
    return f"suite {source}, " + (f"line {line}, " if line is not None else "") + f"{key}[{i}]"


def suite_from_dict(
    data: Mapping[str, Any], source: str = "<dict>", lines: Mapping[tuple[Any, ...], int] | None = None
) -> Suite:
    """A :class:`Suite` from a suite file's mapping (see the module docstring); ``lines``: the
    line of each entry (:attr:`frictiongym.envs.config_files.ConfigFile.lines`), named in errors."""
    at = partial(_at, source, lines or {})

    check_config(data, SUITE_FILE, source)
    name = data.get("name", Path(source).stem)
    version = data.get("version", 1)
    if not isinstance(name, str) or not name:
        raise ValueError(f"suite {source}: name must be a non-empty string")
    if isinstance(version, bool) or not isinstance(version, int):
        raise ValueError(f"suite {source}: version must be an integer, got {short(version)}")
    out: list[Scenario] = []
    base = Path(source).parent if source != "<dict>" else None
    for i, entry in enumerate(_list(data, "scenarios", source)):
        out.append(_entry(at("scenarios", i), entry, base))
    for i, sweep in enumerate(_list(data, "sweeps", source)):
        where = at("sweeps", i)
        if not isinstance(sweep, Mapping) or set(sweep) != {"base", "vary"} or not isinstance(sweep["vary"], Mapping):
            raise ValueError(f"{where}: a sweep is a mapping with keys base and vary (key -> list of values)")
        keys = list(sweep["vary"])
        values = [sweep["vary"][k] for k in keys]
        if not keys or not all(isinstance(v, list) and v for v in values):
            raise ValueError(f"{where}: vary must map each key to a non-empty list of values")
        for combo in product(*values):
            d = dict(sweep["base"])
            for k, v in zip(keys, combo, strict=True):
                d = _with_value(d, k, v)
            out.append(_entry(where, d, base))
    for i, spec in enumerate(_list(data, "draws", source)):
        where = at("draws", i)
        if not isinstance(spec, Mapping) or not set(spec) <= {"scenario", "n", "seed"} or "scenario" not in spec:
            raise ValueError(f"{where}: a draws entry is a mapping with keys scenario, n and seed")
        sc = _entry(where, spec["scenario"], base)
        if not sc.is_randomized:
            raise ValueError(f"{where}: the scenario is not randomized; list it under scenarios")
        try:
            out += sc.draws(spec.get("n", 8), spec.get("seed", 0))
        except (TypeError, ValueError) as exc:
            raise ValueError(f"{where}: {exc}") from None
    if not out:
        raise ValueError(f"suite {source}: no scenarios")
    labels = [s.label for s in out]
    dup = sorted({x for x in labels if labels.count(x) > 1})
    if dup:
        raise ValueError(f"suite {source}: scenario labels must be unique (give them names), repeated: {dup}")
    train: list[Scenario] = []
    train_each = data.get("train") == "each"
    if train_each:
        missing = [sc.label for sc in out if sc.env_id is None]
        if missing:
            raise ValueError(
                f"suite {source}: train: each needs an env_id in every scenario (its hyperparameters): {missing}"
            )
        train = list(out)
    for i, entry in enumerate([] if train_each else _list(data, "train", source)):
        sc = _entry(at("train", i), entry)
        if sc.env_id is None:
            raise ValueError(f"{at('train', i)}: a training scenario needs an env_id (its hyperparameters)")
        train.append(sc)
    hp = data.get("hyperparams") or {}
    if not isinstance(hp, Mapping) or not all(isinstance(k, str) and isinstance(v, str) and v for k, v in hp.items()):
        raise ValueError(f"suite {source}: hyperparams must map algorithm names to file names, got {short(hp)}")
    if hp and not train:
        raise ValueError(f"suite {source}: hyperparams apply to the train: section, which the suite lacks")
    return Suite(
        name=name,
        version=version,
        description=str(data.get("description", "")),
        scenarios=tuple(out),
        source=source,
        train=tuple(train),
        train_each=train_each,
        hyperparams=tuple(sorted(hp.items())),
    )


def _list(data: Mapping[str, Any], key: str, source: str) -> list[Any]:
    value = data.get(key) or []
    if not isinstance(value, list):
        hint = " (or the word each: one specialist per scenario)" if key == "train" else ""
        raise ValueError(f"suite {source}: {key} must be a list{hint}")
    return value
