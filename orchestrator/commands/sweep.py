"""``lpmsm sweep SWEEP [--workers N] [--scheduler ADDRESS] [--out DIR] [--resume]``: run a sweep on Dask."""
from __future__ import annotations

import argparse
from pathlib import Path

from lpmsm.orchestrator.commands import add_fmu_dir_option

__all__ = ["register", "execute", "summary_lines"]


def register(subparsers) -> None:
    p = subparsers.add_parser("sweep", help="run every case of a sweep file on Dask workers",
                              description="Run a sweep (docs/sweeps.md): check every case, run them on an "
                                          "embedded local Dask cluster (or an existing one) and write "
                                          "OUT/results.csv and OUT/results.parquet.")
    p.add_argument("sweep", help="sweep YAML file or shipped sweep name (lpmsm sweeps lists them)")
    p.add_argument("--workers", type=int, default=None, metavar="N",
                   help="worker processes of the local cluster, one thread each (default: the usable CPUs; "
                        "0: run the cases in this process, without Dask)")
    p.add_argument("--scheduler", metavar="ADDRESS", default=None,
                   help="run on an existing Dask cluster, e.g. tcp://host:8786")
    p.add_argument("--out", type=Path, default=None, metavar="DIR", help="results folder (default results/NAME)")
    p.add_argument("--resume", action="store_true",
                   help="keep the finished cases of DIR/results.csv that are unchanged; run the others")
    p.add_argument("--quiet", action="store_true", help="no progress line")
    add_fmu_dir_option(p)
    p.set_defaults(execute=execute)


def execute(args: argparse.Namespace) -> int:
    from lpmsm.orchestrator.sweep_run import run_sweep

    if args.workers is not None and args.workers < 0:
        raise SystemExit("lpmsm sweep: error: --workers: expected a number >= 0")
    if args.workers and args.scheduler:
        raise SystemExit("lpmsm sweep: error: --workers and --scheduler exclude each other "
                         "(the scheduler's cluster has its own workers)")
    df = run_sweep(args.sweep, args.out, workers=args.workers, scheduler=args.scheduler, resume=args.resume,
                   fmu_dir=args.fmu_dir, progress=not args.quiet)
    print("\n".join(summary_lines(df)))
    return 0


def summary_lines(df) -> list[str]:
    """The summary ``lpmsm sweep`` prints: counts by status, rate, where the table is, the first failures."""
    info = df.attrs.get("summary", {})
    counts = df["status"].value_counts().to_dict()
    by = ", ".join(f"{counts[s]} {s}" for s in ("ok", "unstable", "terminated", "failed", "timeout") if s in counts)
    out = df.attrs.get("out", "")
    lines = [f"{df.attrs.get('name', 'sweep')}: {len(df)} cases ({by}); ran {info.get('ran', 0)} in "
             f"{info.get('wall_s', 0.0):.1f} s ({info.get('rate', 0.0):.1f} cases/s), "
             f"{len(df) - info.get('ran', 0)} kept from an earlier run",
             f"  results: {out}/results.csv, {out}/results.parquet"]
    bad = df[df["status"].isin(["failed", "timeout"])]
    for _, row in bad.head(5).iterrows():
        lines.append(f"  case {row['case']} {row['status']}: {row['error']}")
    if len(bad) > 5:
        lines.append(f"  ... and {len(bad) - 5} more (the error column of results.csv)")
    return lines
