"""The paper's plug-in: its three built-in FMUs, its shipped scenarios and its commands.

Declared in ``pyproject.toml`` under the entry-point group ``lpmsm.plugins``; the
engine (:mod:`lpmsm.orchestrator.plugins`) loads it from the installed metadata.
"""
from __future__ import annotations

from functools import partial
from importlib.resources import files
from pathlib import Path

from lpmsm.fmus import build as fmu_build
from lpmsm.orchestrator.plugins import Plugin
from lpmsm.paper.layouts import PAPER_LAYOUT

__all__ = ["PLUGIN", "SCENARIO_DIR", "SWEEP_DIR"]

#: The shipped scenarios (package data of ``lpmsm.scenarios``).
SCENARIO_DIR = Path(str(files("lpmsm.scenarios")))
#: The shipped sweeps (package data of ``lpmsm.sweeps``).
SWEEP_DIR = Path(str(files("lpmsm.sweeps")))

PLUGIN = Plugin(
    name="paper",
    fmus={name: partial(fmu_build.ensure_built, name) for name in fmu_build.BUILTIN},
    scenarios=SCENARIO_DIR,
    sweeps=SWEEP_DIR,
    commands=("lpmsm.paper.commands.bench", "lpmsm.paper.commands.build", "lpmsm.paper.commands.design",
              "lpmsm.paper.commands.report"),
    plot_layouts=(PAPER_LAYOUT,),
)
