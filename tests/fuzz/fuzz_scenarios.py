"""Long fuzz run of the scenario reader and checker (not collected by pytest).

    python tests/fuzz/fuzz_scenarios.py --examples 10000 [--fmu-dir DIR] [--seed N]

Prints the number of examples tried, how many the checker refused and passed, and any
failure (hypothesis's shrunk example, with the mutation that produced it); exits 1 on a
failure.  The properties are in ``scenario_fuzz.py``; the short run is ``test_scenario_fuzz.py``.
"""
from __future__ import annotations

import argparse
import collections
import sys
import tempfile
import time
import traceback
from pathlib import Path

from hypothesis import HealthCheck, given, seed, settings
from hypothesis import strategies as st

sys.path.insert(0, str(Path(__file__).resolve().parent))
import scenario_fuzz as fz  # noqa: E402

from lpmsm.fmus import build as fmu_build  # noqa: E402


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--examples", type=int, default=10_000)
    parser.add_argument("--fmu-dir", type=Path, default=None, help="FMU cache (default: build into a temporary folder)")
    parser.add_argument("--seed", type=int, default=None)
    parser.add_argument("--deadline-ms", type=int, default=5000, help="longest time one example may take")
    args = parser.parse_args(argv)
    with tempfile.TemporaryDirectory(prefix="lpmsm-fuzz-") as tmp:
        fmu_dir = args.fmu_dir or Path(tmp) / "fmus"
        for name in ("plant", "controller", "observer"):
            fmu_build.ensure_built(name, fmu_dir)
        folder = fz.workspace(Path(tmp))
        counts: collections.Counter = collections.Counter()
        last = {}

        @settings(max_examples=args.examples, deadline=args.deadline_ms, database=None,
                  suppress_health_check=list(HealthCheck))
        @given(st.data())
        def run(data):
            path, what = data.draw(fz.mutated_file(folder), label="mutation")
            last["what"] = what
            result = fz.check_example(path, fmu_dir)
            counts["examples"] += 1
            counts["refused" if isinstance(result, fz.CosimError) else "passed"] += 1

        if args.seed is not None:
            run = seed(args.seed)(run)
        started = time.perf_counter()
        with fz.described_once():
            try:
                run()
            except BaseException:  # noqa: BLE001 - report whatever hypothesis raised, then fail
                traceback.print_exc()
                print(f"FAILED after {counts['examples']} examples; last mutation: {last.get('what')}")
                return 1
        print(f"{counts['examples']} examples in {time.perf_counter() - started:.0f} s: "
              f"{counts['refused']} refused with clear one-line errors, {counts['passed']} passed holding "
              "exactly the values they were given; no failure")
    return 0


if __name__ == "__main__":
    sys.exit(main())
