"""The ``frictiongym`` command line: one subcommand per module, heavy imports deferred.

Each subcommand module exposes ``register(subparsers)``, which adds its parser and sets
``func`` to a callable taking the parsed namespace and returning an exit code. Expected
failures (bad input, missing files) are reported as one line on stderr with exit code 2.
"""

from __future__ import annotations

import argparse
import importlib
import pickle
import sys
import zipfile
from collections.abc import Sequence

#: Modules that define subcommands, in the order ``--help`` lists them.
COMMAND_MODULES = (
    "frictiongym.commands.simulate",
    "frictiongym.commands.train",
    "frictiongym.commands.compare",
    "frictiongym.commands.evaluate",
    "frictiongym.commands.sweep",
    "frictiongym.commands.paper",
)


#: Packages of the ``train`` extra (torch, stable-baselines3, figures, logging).
OPTIONAL_MODULES = frozenset({"torch", "stable_baselines3", "matplotlib", "yaml", "tensorboard", "tqdm", "rich"})


class CommandError(Exception):
    """An expected failure of a subcommand: printed as one line, exit code 2."""


def build_parser() -> argparse.ArgumentParser:
    from frictiongym import __version__

    parser = argparse.ArgumentParser(
        prog="frictiongym",
        description="Semi-active dry-friction damper: simulate, train, evaluate and reproduce the paper.",
    )
    parser.add_argument("--version", action="version", version=f"frictiongym {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    for name in COMMAND_MODULES:
        try:
            module = importlib.import_module(name)
        except ModuleNotFoundError as exc:  # a subcommand whose module is not part of this build
            if exc.name != name:
                raise
            continue
        module.register(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except ModuleNotFoundError as exc:
        if (exc.name or "").split(".")[0] not in OPTIONAL_MODULES:
            raise
        print(
            f"frictiongym {args.command}: error: this command needs {exc.name}, which the core install does not "
            f"include: pip install 'frictiongym[train]'",
            file=sys.stderr,
        )
        return 2
    except KeyboardInterrupt:
        print(f"frictiongym {args.command}: interrupted", file=sys.stderr)
        return 130
    except (CommandError, ValueError, OSError) as exc:  # OSError: any file-system failure (exists, read-only, full...)
        print(f"frictiongym {args.command}: error: {_one_line(exc)}", file=sys.stderr)
        return 2
    except (pickle.UnpicklingError, EOFError, zipfile.BadZipFile) as exc:  # a corrupted model/statistics/checkpoint file
        print(f"frictiongym {args.command}: error: unreadable file ({type(exc).__name__}: {_one_line(exc)})", file=sys.stderr)
        return 2


def _one_line(exc: BaseException) -> str:
    """The exception's message with its line breaks folded (the error stays one line)."""
    return " ".join(str(exc).split())


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
