"""The ``lpmsm`` command line.

Each subcommand lives in its own module of :mod:`orchestrator.commands` and
registers itself through ``register(subparsers)``, setting ``execute`` with
``set_defaults``.  This module only finds those modules, parses and dispatches;
the work is done by library functions that are also usable from Python.
"""
from __future__ import annotations

import argparse
import importlib
import pkgutil
import sys

from orchestrator import commands
from orchestrator.errors import CosimError

__all__ = ["main", "build_parser"]


def build_parser() -> argparse.ArgumentParser:
    """Return the argument parser with every subcommand registered."""
    parser = argparse.ArgumentParser(
        prog="lpmsm",
        description="Co-simulation of the Su & Liaw LPMSM adaptive positioning drive.",
    )
    subparsers = parser.add_subparsers(title="commands", metavar="COMMAND")
    for info in sorted(pkgutil.iter_modules(commands.__path__), key=lambda m: m.name):
        module = importlib.import_module(f"{commands.__name__}.{info.name}")
        module.register(subparsers)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Run the CLI; return the process exit code."""
    parser = build_parser()
    args = parser.parse_args(argv)
    if not hasattr(args, "execute"):
        parser.print_help()
        return 2
    try:
        return int(args.execute(args) or 0)
    except CosimError as exc:
        print(f"lpmsm: error: {exc}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("lpmsm: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
