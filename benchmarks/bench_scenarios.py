"""Master loop time of several scenarios side by side, in one process: interleaved rounds, minimum and median
(never run as a test).  E.g. what the identifier FMU costs, Fig. 7d in four FMUs against its three-FMU twin:

    .venv/bin/python benchmarks/bench_scenarios.py fig7d-proposed fig7d-proposed-late-estimate -n 11

Each scenario runs through :func:`lpmsm.paper.bench.run_orchestrator` (fresh units, Gauss-Seidel as shipped,
CSV recorder), the time is the master's ``RunStats.wall_time``.
"""
from __future__ import annotations

import argparse
import statistics
import tempfile
from pathlib import Path

from lpmsm.orchestrator.runner import prepare
from lpmsm.paper import bench


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("scenarios", nargs="+", help="scenario names or paths")
    parser.add_argument("-n", "--rounds", type=int, default=7)
    parser.add_argument("--fmu-dir", default=None)
    args = parser.parse_args(argv)
    setups = {name: prepare(name, fmu_dir=args.fmu_dir) for name in args.scenarios}
    times: dict[str, list[float]] = {name: [] for name in setups}
    with tempfile.TemporaryDirectory() as tmp:
        for _ in range(args.rounds):
            for name, setup in setups.items():
                seconds, _ = bench.run_orchestrator(setup, Path(tmp) / "signals.csv")
                times[name].append(seconds)
    print(f"{'scenario':<36} {'FMU steps':>9} {'min ms':>8} {'median ms':>10} {'us/FMU step':>12}")
    for name, t in times.items():
        plan = setups[name].plan
        steps = sum(plan.stop // n for _, n in plan.steps)
        print(f"{name:<36} {steps:>9} {1e3 * min(t):>8.2f} {1e3 * statistics.median(t):>10.2f} "
              f"{1e6 * min(t) / steps:>12.2f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
