"""``lpmsm bench [--json] [--repeat N] [--memory] [--sweep [CASES]]``: time the Fig. 7d run beside the raw floor and libcosim.

Parses the options, calls :func:`lpmsm.paper.bench.run_bench` and prints
:func:`~lpmsm.paper.bench.format_table` or one JSON object.  The cases and the
trajectory checks are described in ``docs/performance.md``. ``--sweep`` times the sweep
engine instead (:func:`lpmsm.paper.bench_sweep.run_sweep_bench`, ``docs/sweeps.md``).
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
    p.add_argument("--repeat", type=int, default=None, metavar="N",
                   help="interleaved rounds, each running every case once (default 5; 3 with --sweep)")
    p.add_argument("--json", action="store_true", help="print one JSON object instead of the table")
    p.add_argument("--memory", action="store_true",
                   help="also measure the memory growth from a 1 s to a 100 s run (adds some 10-30 s)")
    p.add_argument("--sweep", type=int, nargs="?", const=200, default=None, metavar="CASES",
                   help="instead: Fig. 7d cases per second through the sweep engine on 1 and 2 Dask workers "
                        "and in-process (default 200 cases; --repeat rounds, default 3 here)")
    add_fmu_dir_option(p)
    p.set_defaults(execute=execute)


def execute(args: argparse.Namespace) -> int:
    from lpmsm.orchestrator.errors import CosimError
    from lpmsm.paper.bench import format_table, run_bench

    if args.sweep is not None:
        return _sweep(args)
    try:
        result = run_bench(5 if args.repeat is None else args.repeat, memory=args.memory, fmu_dir=args.fmu_dir,
                           progress=None if args.json else lambda line: print(line, file=sys.stderr, flush=True))
    except CosimError as exc:
        print(f"lpmsm: error: {exc}", file=sys.stderr)
        return 1
    print(json.dumps(result, allow_nan=False) if args.json else format_table(result))
    return 0


def _sweep(args: argparse.Namespace) -> int:
    from lpmsm.paper.bench_sweep import format_sweep_table, run_sweep_bench

    if args.sweep < 1:
        raise SystemExit("lpmsm bench: error: --sweep: expected a number of cases >= 1")
    repeat = 3 if args.repeat is None else args.repeat
    result = run_sweep_bench(args.sweep, repeat, fmu_dir=args.fmu_dir,
                             progress=None if args.json else lambda line: print(line, file=sys.stderr, flush=True))
    print(json.dumps(result, allow_nan=False) if args.json else format_sweep_table(result))
    return 0
