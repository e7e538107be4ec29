"""``lpmsm bench [--json] [--repeat N] [--memory]``: time the Fig. 7d run beside the raw floor and libcosim.

Parses the options, calls :func:`lpmsm.paper.bench.run_bench` and prints
:func:`~lpmsm.paper.bench.format_table` or one JSON object.  The cases and the
trajectory checks are described in ``docs/performance.md``.
"""
from __future__ import annotations

import argparse
import json
import sys

from lpmsm.orchestrator.commands import add_fmu_dir_option

__all__ = ["register", "execute"]


def register(subparsers) -> None:
    """Add the ``bench`` subcommand."""
    p = subparsers.add_parser("bench", help="time the Fig. 7d co-simulation beside a raw floor loop and libcosim",
                              description=__doc__.split("\n\n")[0].split(": ", 1)[1])
    p.add_argument("--repeat", type=int, default=5, metavar="N",
                   help="interleaved rounds, each running every case once (default 5)")
    p.add_argument("--json", action="store_true", help="print one JSON object instead of the table")
    p.add_argument("--memory", action="store_true",
                   help="also measure the memory growth from a 1 s to a 100 s run (adds some 10-30 s)")
    add_fmu_dir_option(p)
    p.set_defaults(execute=execute)


def execute(args: argparse.Namespace) -> int:
    from lpmsm.orchestrator.errors import CosimError
    from lpmsm.paper.bench import format_table, run_bench

    try:
        result = run_bench(args.repeat, memory=args.memory, fmu_dir=args.fmu_dir,
                           progress=None if args.json else lambda line: print(line, file=sys.stderr, flush=True))
    except CosimError as exc:
        print(f"lpmsm: error: {exc}", file=sys.stderr)
        return 1
    print(json.dumps(result, allow_nan=False) if args.json else format_table(result))
    return 0
