"""The ``frictiongym`` command line: one subcommand per module, heavy imports deferred.

Each subcommand module exposes ``register(subparsers)``, which adds its parser and sets
``func`` to a callable taking the parsed namespace and returning an exit code. Expected
failures (bad input, missing files) are reported as one line on stderr with exit code 2.

User errors and bugs are told apart: a ``ValueError``/``TypeError`` raised by frictiongym's own
code (its checks of what the user gave) is a user error; one raised inside a library (numpy,
torch ...) is an internal error and keeps its traceback (exit code 1). ``--debug`` shows the
full traceback of any error.
"""

from __future__ import annotations

import argparse
import importlib
import os
import pickle
import sys
import traceback
import zipfile
from collections.abc import Sequence
from pathlib import Path
from types import TracebackType

#: Modules that define subcommands, in the order ``--help`` lists them.
COMMAND_MODULES = (
    "frictiongym.cli.commands.simulate",
    "frictiongym.cli.commands.train",
    "frictiongym.cli.commands.compare",
    "frictiongym.cli.commands.evaluate",
    "frictiongym.cli.commands.models",
    "frictiongym.cli.commands.export",
    "frictiongym.cli.commands.sweep",
    "frictiongym.cli.commands.paper",
    "frictiongym.cli.commands.optimum",
    "frictiongym.cli.commands.identify",
)


#: Packages of the ``train`` extra (torch, stable-baselines3, figures, logging).
OPTIONAL_MODULES = frozenset({"torch", "stable_baselines3", "matplotlib", "yaml", "tensorboard", "tqdm", "rich"})


class CommandError(Exception):
    """An expected failure of a subcommand: printed as one line, exit code 2."""


#: Said once, in ``frictiongym --help`` and docs/cli.md: what runs code when loaded.
TRUST_NOTE = (
    "Trust what you load: plug-in agents (module:Name, file.py:Name), stable-baselines3 model zips "
    "and pickled statistics (vecnormalize.pkl, resume states) run code when loaded; load only files "
    "you trust. Scenario, suite, study, hyperparameter and record files are data: they are read "
    "with safe parsers and never execute code."
)


def build_parser() -> argparse.ArgumentParser:
    from .. import __version__

    parser = argparse.ArgumentParser(
        prog="frictiongym",
        description="Semi-active dry-friction damper: simulate, train, evaluate and reproduce the paper.",
        epilog=TRUST_NOTE,
    )
    parser.add_argument("--version", action="version", version=f"frictiongym {__version__}")
    parser.add_argument("--debug", action="store_true", help="show the full traceback of any error")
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


def _package_dirs() -> tuple[Path, ...]:
    """The source folders of frictiongym's subpackages (each holds only package code)."""
    dirs = []
    for name in ("frictiongym.cli", "frictiongym.envs", "frictiongym.agents", "frictiongym.eval", "frictiongym.train"):
        module = sys.modules.get(name)
        if module is not None and getattr(module, "__file__", None):
            dirs.append(Path(str(module.__file__)).resolve().parent)
    return tuple(dirs)


def _is_ours(path: Path, dirs: tuple[Path, ...], root: Path | None) -> bool:
    """Whether ``path`` is a file of the package: in a subpackage's folder, or one of the root
    package's own modules. The root package's folder is the repository root of a checkout, which
    also holds tests and virtual environments, so only its files directly in it count."""
    return path.parent == root or any(d == path.parent or d in path.parents for d in dirs)


def raised_by_frictiongym(tb: TracebackType | None) -> bool:
    """Whether an exception was raised by frictiongym's own checks: by its code, or by the
    standard library called from it (``float('abc')``, a file that is not UTF-8, bad JSON),
    and not inside a third-party library (numpy, torch ...), where it would be a bug."""
    dirs = _package_dirs()
    top = sys.modules.get("frictiongym")
    root = Path(str(top.__file__)).resolve().parent if top is not None and getattr(top, "__file__", None) else None
    frames = []
    while tb is not None:
        frames.append(Path(tb.tb_frame.f_code.co_filename).resolve())
        tb = tb.tb_next
    ours = [i for i, f in enumerate(frames) if _is_ours(f, dirs, root)]
    if not ours:
        return False
    below = frames[ours[-1] + 1 :]
    return not any("site-packages" in f.parts or "dist-packages" in f.parts for f in below)


#: Exceptions that mean "this file is damaged or not what it claims", wherever they are raised.
FILE_FORMAT_ERRORS = (pickle.UnpicklingError, EOFError, zipfile.BadZipFile, UnicodeDecodeError)


def damaged_file(exc: BaseException) -> bool:
    """Whether ``exc`` or an exception it was raised from is a file-format error (a library
    that re-raises a BadZipFile as ValueError still means: the user's file is damaged)."""
    seen: set[int] = set()
    e: BaseException | None = exc
    while e is not None and id(e) not in seen:
        if isinstance(e, FILE_FORMAT_ERRORS):
            return True
        seen.add(id(e))
        e = e.__cause__ or e.__context__
    return False


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return _dispatch(args)
    except Exception:
        if args.debug:
            traceback.print_exc()
            return 1
        raise


def _dispatch(args: argparse.Namespace) -> int:
    try:
        rc = int(args.func(args) or 0)
        sys.stdout.flush()  # a closed pipe (| head) is reported here, not at the interpreter's exit
        return rc
    except BrokenPipeError:
        return _stdout_closed()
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
    except (ValueError, TypeError) as exc:
        if args.debug:
            raise
        if not raised_by_frictiongym(exc.__traceback__) and not damaged_file(exc):
            traceback.print_exc()
            print(
                f"frictiongym {args.command}: internal error (a bug, not your input): {_one_line(exc)}", file=sys.stderr
            )
            return 1
        print(f"frictiongym {args.command}: error: {_one_line(exc)}", file=sys.stderr)
        return 2
    except (CommandError, OSError) as exc:  # OSError: any file-system failure (exists, read-only, full...)
        if args.debug:
            raise
        print(f"frictiongym {args.command}: error: {_one_line(exc)}", file=sys.stderr)
        return 2
    except RuntimeError as exc:
        if type(exc).__name__ != "TrainingDiverged" or args.debug:
            raise
        print(f"frictiongym {args.command}: error: {_one_line(exc)}", file=sys.stderr)
        return 1
    except (
        pickle.UnpicklingError,
        EOFError,
        zipfile.BadZipFile,
    ) as exc:  # a corrupted model/statistics/checkpoint file
        print(
            f"frictiongym {args.command}: error: unreadable file ({type(exc).__name__}: {_one_line(exc)})",
            file=sys.stderr,
        )
        return 2


def _stdout_closed() -> int:
    """The reader of stdout went away (``frictiongym models | head -1``): no error line, and
    stdout pointed at the null device so that the interpreter's last flush does not fail too;
    141 (128 + SIGPIPE) is what the shell reports for a program a closed pipe stopped."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    except (OSError, ValueError, AttributeError):  # no file descriptor (a captured stdout)
        pass
    return 141


def _one_line(exc: BaseException) -> str:
    """The exception's message with its line breaks folded (the error stays one line)."""
    return " ".join(str(exc).split())


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
