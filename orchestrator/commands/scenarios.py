"""``lpmsm scenarios``: list the scenarios the installed plug-ins ship, by name, with their descriptions."""
from __future__ import annotations

from lpmsm.orchestrator.plugins import scenario_names
from lpmsm.orchestrator.scenario_files import read_yaml

__all__ = ["register", "add_listing", "print_named"]


def register(subparsers) -> None:
    add_listing(subparsers, "scenarios", "run", scenario_names, __doc__)


def add_listing(subparsers, what: str, verb: str, names, doc: str) -> None:
    """Register ``lpmsm WHAT [--paths]``, listing ``names()`` (name -> file); ``verb`` is the command using them."""
    p = subparsers.add_parser(what, help=f"list the shipped {what} (run one by name: lpmsm {verb} NAME)",
                              description=doc.split("\n\n")[0].strip("`"))
    p.add_argument("--paths", action="store_true", help="print each file instead of its description")
    p.set_defaults(execute=lambda args: print_named(names(), args.paths) or 0)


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
