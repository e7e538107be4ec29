"""Cold start of ``lpmsm run``: wall time of whole processes, interleaved, minimum and median (never a test).

Each case is an ``lpmsm`` executable with the scenario argument it is given; the cases are run
in turn, round after round, so that a disturbance of the machine hits all of them alike.  One
untimed run of each first fills its FMU cache.  Each case's signals.csv must be identical to the
first case's (checked after every run), so only equal work is compared.

Usage (after = this checkout's venv; before = any other install, e.g. an older commit's venv)::

    .venv/bin/python benchmarks/bench_cold_start.py -n 10 \\
        after=.venv/bin/lpmsm:fig7d-proposed \\
        before=/tmp/before/.venv/bin/lpmsm:/tmp/before/scenarios/fig7d-proposed.yaml
"""
from __future__ import annotations

import argparse
import statistics
import subprocess
import tempfile
import time
from pathlib import Path


def run_once(exe: str, scenario: str, out: Path) -> float:
    """Seconds of one ``exe run scenario --out out --quiet`` process."""
    t0 = time.perf_counter()
    subprocess.run([exe, "run", scenario, "--out", str(out), "--quiet"], check=False,
                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    elapsed = time.perf_counter() - t0
    if not (out / "metrics.json").is_file():
        raise SystemExit(f"{exe} run {scenario} wrote no metrics.json")
    return elapsed


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("cases", nargs="+", metavar="LABEL=LPMSM:SCENARIO")
    parser.add_argument("-n", "--rounds", type=int, default=10, help="timed runs of each case (default 10)")
    args = parser.parse_args(argv)
    cases = []
    for text in args.cases:
        label, _, rest = text.partition("=")
        exe, _, scenario = rest.partition(":")
        cases.append((label, exe, scenario))
    times: dict[str, list[float]] = {label: [] for label, _, _ in cases}
    with tempfile.TemporaryDirectory(prefix="lpmsm-cold-") as tmp:
        reference = None
        for label, exe, scenario in cases:  # untimed: fills the FMU caches
            run_once(exe, scenario, Path(tmp) / label)
            signals = (Path(tmp) / label / "signals.csv").read_bytes()
            reference = signals if reference is None else reference
            if signals != reference:
                raise SystemExit(f"{label}: signals.csv differs from {cases[0][0]}'s: not the same work")
        for _ in range(args.rounds):
            for label, exe, scenario in cases:
                times[label].append(run_once(exe, scenario, Path(tmp) / label))
    print(f"cold `lpmsm run`, {args.rounds} interleaved rounds")
    print(f"{'case':12s} {'min [s]':>8s} {'median [s]':>10s}  command")
    for label, exe, scenario in cases:
        t = times[label]
        print(f"{label:12s} {min(t):8.3f} {statistics.median(t):10.3f}  {exe} run {scenario}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
