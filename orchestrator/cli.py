"""The ``lpmsm`` command line.

Each subcommand lives in its own module, of :mod:`lpmsm.orchestrator.commands` or
named by an installed plug-in (:mod:`lpmsm.orchestrator.plugins`), and registers
itself through ``register(subparsers)``, setting ``execute`` with ``set_defaults``.  This module only finds those modules, parses and dispatches;
the work is done by library functions that are also usable from Python.
"""
from __future__ import annotations

import argparse
import importlib
import os
import pkgutil
import sys
import warnings

from lpmsm.orchestrator import commands, plugins
from lpmsm.orchestrator.errors import CosimError, CosimWarning, Interrupted

__all__ = ["main", "build_parser", "BROKEN_PIPE"]

#: Exit code when stdout was closed by its reader: 128 + SIGPIPE, what a program killed by
#: SIGPIPE reports in a shell, so that ``set -o pipefail`` still sees the cut output.
BROKEN_PIPE = 141


def build_parser() -> argparse.ArgumentParser:
    """Return the argument parser with every subcommand registered."""
    parser = argparse.ArgumentParser(
        prog="lpmsm",
        description="Co-simulation of the Su & Liaw LPMSM adaptive positioning drive.",
    )
    subparsers = parser.add_subparsers(title="commands", metavar="COMMAND")
    names = [f"{commands.__name__}.{m.name}" for m in pkgutil.iter_modules(commands.__path__)]
    names += [name for p in plugins.plugins() for name in p.commands]
    for name in sorted(names, key=lambda n: n.rpartition(".")[2]):
        importlib.import_module(name).register(subparsers)
    return parser


def _show_warning(message, category, filename, lineno, file=None, line=None) -> None:
    """Engine warnings as one line each, ``lpmsm: warning: ...``; others as Python shows them."""
    if issubclass(category, CosimWarning):
        print(f"lpmsm: warning: {message}", file=sys.stderr)
    else:
        _python_show_warning(message, category, filename, lineno, file, line)


_python_show_warning = warnings.showwarning


def main(argv: list[str] | None = None) -> int:
    """Run the CLI; return the process exit code."""
    parser = build_parser()
    args = parser.parse_args(argv)
    if not hasattr(args, "execute"):
        parser.print_help()
        return 2
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("always", CosimWarning)
            warnings.showwarning = _show_warning
            return int(args.execute(args) or 0)
    except CosimError as exc:
        print(f"lpmsm: error: {exc}", file=sys.stderr)
        return 1
    except Interrupted as exc:  # SIGINT or SIGTERM during a run: not an error
        print(f"lpmsm: {exc}", file=sys.stderr)
        return exc.exit_code
    except KeyboardInterrupt:
        print("lpmsm: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # stdout closed early (``lpmsm run ... | head -1``): end quietly
        _silence_stdout()
        return BROKEN_PIPE


def _silence_stdout() -> None:
    """Point stdout at /dev/null, so that the interpreter's final flush does not fail again
    (the Python documentation's recipe for SIGPIPE, ``signal`` module)."""
    devnull = os.open(os.devnull, os.O_WRONLY)
    os.dup2(devnull, sys.stdout.fileno())
    os.close(devnull)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
