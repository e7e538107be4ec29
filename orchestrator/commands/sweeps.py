"""``lpmsm sweeps``: list the sweeps the installed plug-ins ship, by name, with their descriptions."""
from __future__ import annotations

from lpmsm.orchestrator.commands.scenarios import add_listing
from lpmsm.orchestrator.plugins import sweep_names

__all__ = ["register"]


def register(subparsers) -> None:
    add_listing(subparsers, "sweeps", "sweep", sweep_names, __doc__)
