"""``lpmsm run SCENARIO [--out DIR] [--set fmu.var=value ...] [--format csv|npy] [--fmu-dir DIR]``: run a scenario,
print its metrics."""
from __future__ import annotations

import argparse
import math
import sys

from lpmsm.orchestrator.commands import add_fmu_dir_option, add_overlay_option, ssp_or_path
from lpmsm.orchestrator.runner import run_scenario

__all__ = ["register", "execute", "format_metrics"]


def register(subparsers) -> None:
    p = subparsers.add_parser("run", help="run a scenario and write its results directory",
                              description="Run a co-simulation scenario; write signals.csv (or signals.npy), "
                                          "metrics.json, scenario.yaml and run.json into the results directory.")
    p.add_argument("scenario", help="scenario YAML file, shipped scenario name (lpmsm scenarios) or SSP package (.ssp)")
    add_overlay_option(p)
    p.add_argument("--out", metavar="DIR", help="results directory (default results/<scenario name>)")
    p.add_argument("--set", dest="overrides", metavar="FMU.VAR=VALUE", action="append", default=[],
                   help="override a start value (repeatable), e.g. --set plant.M=13.65")
    p.add_argument("--format", dest="record_format", choices=("csv", "npy"), default=None,
                   help="record signals.csv or signals.npy (default: the scenario's record.format, else csv)")
    add_fmu_dir_option(p)
    p.add_argument("--quiet", action="store_true", help="no progress line")
    p.set_defaults(execute=execute)


def format_metrics(metrics: dict) -> str:
    """A plain-text table: metric, value, unit, signal."""
    rows = [("metric", "value", "unit", "signal")]
    for label, m in metrics.items():
        value = m["value"]
        text = "n/a" if value is None or (isinstance(value, float) and math.isnan(value)) else f"{value:.6g}"
        rows.append((label, text, m["unit"], m["signal"]))
    widths = [max(len(r[i]) for r in rows) for i in range(4)]
    return "\n".join("  ".join(c.ljust(w) for c, w in zip(r, widths)).rstrip() for r in rows)


def _progress(fraction: float) -> None:
    print(f"\r  running: {100 * fraction:5.1f} %", end="", file=sys.stderr, flush=True)


def execute(args: argparse.Namespace) -> int:
    shown = []

    def progress(fraction: float) -> None:
        shown.append(fraction)
        _progress(fraction)

    try:
        run = run_scenario(ssp_or_path(args), args.out, overrides=args.overrides, fmu_dir=args.fmu_dir,
                           progress=None if args.quiet else progress, record_format=args.record_format)
    finally:
        if shown:
            print(file=sys.stderr)
    stats = run.stats
    steps = sum(stats.steps.values())
    print(f"{run.setup.scenario.name}: {steps} FMU steps in {stats.wall_time:.3f} s "
          f"({1e6 * stats.wall_time / max(steps, 1):.1f} us/step); results in {run.out_dir}")
    if stats.terminated:
        print(stats.terminated)
    if run.metrics:
        print(format_metrics(run.metrics))
    return 0
