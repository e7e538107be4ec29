"""``lpmsm export-csv RESULTS [--out FILE]``: write the ``signals.csv`` of a results directory recorded as ``npy``."""
from __future__ import annotations

import argparse
from pathlib import Path

from lpmsm.orchestrator.results import export_csv

__all__ = ["register", "execute"]


def register(subparsers) -> None:
    p = subparsers.add_parser("export-csv", help="write signals.csv from a results directory's signals.npy",
                              description="Write the signals.csv that record.format csv would have written "
                                          "(the same bytes) from the signals.npy of a results directory.")
    p.add_argument("results", type=Path, help="results directory (or its signals.npy)")
    p.add_argument("--out", metavar="FILE", type=Path, default=None,
                   help="CSV file to write (default RESULTS/signals.csv)")
    p.set_defaults(execute=execute)


def execute(args: argparse.Namespace) -> int:
    print(export_csv(args.results, args.out))
    return 0
