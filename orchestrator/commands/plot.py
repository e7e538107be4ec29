"""``lpmsm plot RESULTS... [--signals ...] [--labels ...] [--out PNG]``: plot one or more runs."""
from __future__ import annotations

import argparse

__all__ = ["register", "execute"]


def register(subparsers) -> None:
    p = subparsers.add_parser("plot", help="plot recorded signals of one or more runs",
                              description="Draw recorded signals of results directories, runs overlaid. Without "
                                          "--signals, the layout an installed application names for such runs (the "
                                          "paper's: position, velocity, current command and, if recorded, disturbance "
                                          "estimate, compensation current, identified mass), else every recorded signal.")
    p.add_argument("results", nargs="+", help="results directories")
    p.add_argument("--signals", nargs="+", metavar="FMU.VAR", help="signals to draw, one panel each")
    p.add_argument("--labels", nargs="+", metavar="LABEL", help="curve labels, one per results directory")
    p.add_argument("--out", metavar="PNG", default="plot.png", help="output image (default plot.png)")
    p.set_defaults(execute=execute)


def execute(args: argparse.Namespace) -> int:
    from lpmsm.orchestrator.plotting import matching_layout, plot_results
    from lpmsm.orchestrator.plugins import plugins
    from lpmsm.orchestrator.results import load_result

    results = [load_result(r) for r in args.results]
    layout = None if args.signals else matching_layout(results[0], [lay for p in plugins() for lay in p.plot_layouts])
    path = plot_results(results, args.out, signals=args.signals, labels=args.labels, layout=layout)
    print(f"wrote {path}")
    return 0
