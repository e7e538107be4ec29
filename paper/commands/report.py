"""``lpmsm report [--out DIR]``: reproduce the paper's cases and write the comparison report."""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from lpmsm.orchestrator.commands import add_fmu_dir_option


def register(subparsers) -> None:
    p = subparsers.add_parser("report", help="run every paper case and write report.md, report.json and figures",
                              description="Build the FMUs if needed, run every case of the paper through the "
                                          "orchestrator and the studies' sweeps (docs/studies.md), and write "
                                          "report.md, report.json and PNG figures.")
    p.add_argument("--out", type=Path, default=Path("report"), help="output folder (default: report)")
    add_fmu_dir_option(p)
    p.add_argument("--no-plots", action="store_true", help="skip the PNG figures")
    # the choices of lpmsm.paper.studies.MODES, written here so that building the parser imports no analysis
    p.add_argument("--studies", choices=("reduced", "full", "none"), default="reduced",
                   help="the studies of issue 11 (Fig. 6 by simulation, Monte Carlo, w trade-off): on the "
                        "report's reduced grids (default), the shipped sweeps in full, or none")
    p.add_argument("--workers", type=int, default=2, help="sweep worker processes for the studies (default: 2)")
    p.set_defaults(execute=execute)


def execute(args: argparse.Namespace) -> int:
    from lpmsm.paper.report import build_report

    t0 = time.perf_counter()
    data = build_report(args.out, fmu_dir=args.fmu_dir, plots=not args.no_plots,
                        progress=lambda line: print(line, file=sys.stderr, flush=True),
                        studies=args.studies, workers=args.workers)
    failed = [c["statement"] for c in data["comparisons"].values() if not c["holds"]]
    cases = sum(1 for entry in data.values() if isinstance(entry, dict) and "scenario" in entry)
    print(f"report written to {args.out}/report.md ({cases} cases, {time.perf_counter() - t0:.1f} s)")
    for statement in failed:
        print(f"does not hold: {statement}")
    return 0
