"""``lpmsm export-ssp SCENARIO -o system.ssp [--set ...] [--fmu-dir DIR]``: write a scenario as an SSP 1.0 package."""
from __future__ import annotations

import argparse
from pathlib import Path

from lpmsm.orchestrator.commands import add_fmu_dir_option

__all__ = ["register", "execute"]


def register(subparsers) -> None:
    p = subparsers.add_parser("export-ssp", help="write a scenario as an SSP 1.0 package (.ssp)",
                              description="Write a scenario as an SSP 1.0 package (docs/ssp.md): SystemStructure.ssd "
                                          "with one component per FMU instance, the connections and start values, "
                                          "the FMUs under resources/. What SSP cannot say (dead times, steps, order, "
                                          "inputs, events, record, metrics) goes into the annotation "
                                          "org.lpmsm-cosim.scenario, which other tools ignore: printed one line each.")
    p.add_argument("scenario", help="scenario YAML file or shipped scenario name (lpmsm scenarios)")
    p.add_argument("-o", "--out", metavar="FILE.ssp", type=Path, required=True, help="the package to write")
    p.add_argument("--set", dest="overrides", metavar="FMU.VAR=VALUE", action="append", default=[],
                   help="override a start value (repeatable), e.g. --set plant.M=13.65")
    add_fmu_dir_option(p)
    p.set_defaults(execute=execute)


def execute(args: argparse.Namespace) -> int:
    from lpmsm.orchestrator.ssp_export import ANNOTATION_TYPE, export_ssp

    done = export_ssp(args.scenario, args.out, overrides=args.overrides, fmu_dir=args.fmu_dir)
    print(f"wrote {done.path}: {done.components} components, {done.connections} connections, "
          f"{done.parameters} parameter values")
    print(f"other SSP tools ignore (annotation {ANNOTATION_TYPE}; lpmsm run reads it back):")
    for line in done.ignored:
        print(f"  {line}")
    return 0
