"""From a run to a :class:`~.policy.PolicySpec`: where the model, its statistics, its scenario
and its hyperparameters are, and the provenance every artefact carries.

A run is what :func:`frictiongym.agents.sb3_loader.locate_model` finds: a ``frictiongym train``
run folder (``model.zip`` + ``vecnormalize.pkl`` + ``config.yaml``) or an rl-zoo3 run folder.
Its scenario (the observation layout and scales, the command range) comes from the run's
config; a bare model file has none and is refused. ``pretrained:NAME`` is refused too:
frictiongym ships no pretrained policies yet.
"""

from __future__ import annotations

import hashlib
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ...envs.io import git_commit
from ...envs.scenario import Scenario
from ..sb3_loader import (
    ModelSource,
    _safe_yaml,
    algorithm_of_zip,
    load_sb3_model,
    load_vecnormalize,
    locate_model,
)
from .policy import PolicySpec, spec_from_sb3

#: The algorithms whose policies export (their MlpPolicy actors; see :mod:`.policy`).
EXPORTABLE_ALGOS = ("ppo", "a2c", "sac", "td3", "ddpg", "ppo_lstm")
PRETRAINED_PREFIX = "pretrained:"


@dataclass
class LoadedRun:
    """A run's model, frozen statistics, scenario and what it recorded."""

    source: ModelSource
    algo: str
    model: Any
    vecnormalize: Any
    scenario: Scenario
    frame_stack: int
    provenance: dict[str, Any]


def _sha256(path: Path | None) -> str | None:
    if path is None:
        return None
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for chunk in iter(lambda: fh.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


def source_commit() -> str | None:
    """The git commit of the frictiongym source tree doing the export (``+dirty`` with local
    changes); None outside a git checkout."""
    return git_commit(Path(__file__).resolve().parent)


def _hyperparameters(source: ModelSource) -> dict[str, Any]:
    """The run's recorded training settings (algorithm, policy, hyperparameters, normalization,
    frame stack, frames, seed, library versions) from its config; empty without one."""
    if source.config is None:
        return {}
    data = _safe_yaml(source.config)
    if not isinstance(data, dict):
        return {}
    keys = (
        "algo",
        "policy",
        "hyperparams",
        "normalize",
        "frame_stack",
        "total_timesteps",
        "seed",
        "n_envs",
        "versions",
    )
    picked = {k: data[k] for k in keys if k in data}
    if source.layout == "rl-zoo3" and source.config.parent.joinpath("config.yml").is_file():
        zoo = _safe_yaml(source.config.parent / "config.yml")
        if isinstance(zoo, dict):
            picked["hyperparams"] = zoo
    return picked


def _version() -> str:
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("frictiongym")
    except PackageNotFoundError:  # pragma: no cover - a source tree without metadata
        return "unknown"


def load_run(run: str | Path, vecnormalize: str | Path | None = None) -> LoadedRun:
    """The run at ``run`` loaded for export; one-line ValueError (or FileNotFoundError) for a
    missing run, ``pretrained:NAME``, an unsupported algorithm or a run without a scenario."""
    text = str(run)
    if text.startswith(PRETRAINED_PREFIX):
        raise ValueError(
            f"{text}: frictiongym has no pretrained policies yet (no pretrained:NAME registry exists); "
            "export a run folder of frictiongym train or rl-zoo3"
        )
    source = locate_model(run, vecnormalize)
    algo = source.algo or algorithm_of_zip(source.model)
    if algo not in EXPORTABLE_ALGOS:
        raise ValueError(
            f"{text}: the run trained {algo or 'an unknown algorithm'}; exporting is supported for "
            f"{', '.join(EXPORTABLE_ALGOS)} (MlpPolicy actors) only"
        )
    if source.env_id is None:
        raise ValueError(
            f"{text}: no run config next to {source.model.name} (config.yaml or rl-zoo3's args.yml): "
            "the export needs the scenario the model was trained on"
        )
    try:
        scenario = Scenario.from_env_id(source.env_id, **dict(source.env_kwargs))
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{text}: the run's scenario ({source.env_id}) cannot be rebuilt: {exc}") from None
    if source.stats is None and source.normalized:
        raise ValueError(
            f"{text}: the run normalized its observations ({source.config}) but no statistics were found; "
            "pass --vecnormalize PATH"
        )
    model = load_sb3_model(algo, source.model, device="cpu")
    stats = load_vecnormalize(source.stats) if source.stats is not None else None
    provenance = {
        "run": str(Path(run).expanduser().resolve()),
        "model": str(source.model.resolve()),
        "model_sha256": _sha256(source.model),
        "vecnormalize": None if source.stats is None else str(source.stats.resolve()),
        "vecnormalize_sha256": _sha256(source.stats),
        "layout": source.layout,
        "algo": algo,
        "env_id": source.env_id,
        "scenario": scenario.to_dict(),
        "training": _hyperparameters(source),
        "exported_by": f"frictiongym {_version()}",
        "export_commit": source_commit(),
        "exported_at": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
    }
    return LoadedRun(source, algo, model, stats, scenario, source.frame_stack, provenance)


def spec_of_run(loaded: LoadedRun, safe_command: float | None = None) -> PolicySpec:
    """The :class:`PolicySpec` of a loaded run (its provenance as the metadata)."""
    return spec_from_sb3(
        loaded.model,
        loaded.vecnormalize,
        loaded.scenario,
        frame_stack=loaded.frame_stack,
        metadata=loaded.provenance,
        safe_command=safe_command,
    )


__all__ = ["EXPORTABLE_ALGOS", "LoadedRun", "load_run", "source_commit", "spec_of_run"]
