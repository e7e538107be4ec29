"""The Fig. 7d loop with the plant stepped at 1/30000 s (as shipped before issue 10) against 1 ms (as shipped
now): interleaved rounds, minimum and median, the plant's trajectory checked equal (never run as a test).

Usage: ``.venv/bin/python benchmarks/bench_shipped_rate.py [-n ROUNDS] [--fmu-dir DIR]``
"""
from __future__ import annotations

import argparse
import statistics
import tempfile
from pathlib import Path

from lpmsm.orchestrator.plugins import find_scenario
from lpmsm.orchestrator.runner import prepare
from lpmsm.orchestrator.scenario_files import load_merged
from lpmsm.orchestrator.scenario_parse import parse_scenario
from lpmsm.paper import bench


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("-n", "--rounds", type=int, default=5)
    parser.add_argument("--fmu-dir", default=None)
    args = parser.parse_args(argv)
    path = find_scenario(bench.SCENARIO).resolve()
    data, _ = load_merged(path)
    data["fmus"]["plant"]["step"] = "1/30000"
    setups = {"plant at 1/30000 s (before)": prepare(parse_scenario(data, source=path), fmu_dir=args.fmu_dir),
              "plant at 1 ms (shipped)": prepare(bench.SCENARIO, fmu_dir=args.fmu_dir)}
    times: dict[str, list[float]] = {label: [] for label in setups}
    trajectories = {}
    with tempfile.TemporaryDirectory() as tmp:
        for _ in range(args.rounds):
            for label, setup in setups.items():
                seconds, xs = bench.run_orchestrator(setup, Path(tmp) / "signals.csv")
                times[label].append(seconds)
                trajectories[label] = xs
    if len({tuple(xs) for xs in trajectories.values()}) != 1:
        raise SystemExit("the two rates gave different plant trajectories")
    for label, t in times.items():
        print(f"{label:30s} min {1e3 * min(t):7.1f} ms  median {1e3 * statistics.median(t):7.1f} ms")
    print("plant.x identical at every 1 ms sample")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
