"""``lpmsm scenarios``: list the scenarios the installed plug-ins ship, by name, with their descriptions."""
from __future__ import annotations

import argparse

from lpmsm.orchestrator.plugins import scenario_names
from lpmsm.orchestrator.scenario_files import read_yaml

__all__ = ["register", "execute", "print_named"]


def register(subparsers) -> None:
    p = subparsers.add_parser("scenarios", help="list the shipped scenarios (run one by name: lpmsm run NAME)",
                              description=__doc__.split("\n\n")[0].strip("`"))
    p.add_argument("--paths", action="store_true", help="print each scenario's file instead of its description")
    p.set_defaults(execute=execute)


def execute(args: argparse.Namespace) -> int:
    print_named(scenario_names(), args.paths)
    return 0


def print_named(named: dict, paths: bool) -> None:
    """One line per named file: its name and its description (``paths``: its file)."""
    width = max((len(n) for n in named), default=0)
    for name, path in named.items():
        if paths:
            text = str(path)
        else:
            data = read_yaml(path)
            text = data.get("description", "") if isinstance(data, dict) else ""
            text = " ".join(str(text).split())
        print(f"{name:<{width}}  {text}".rstrip())
