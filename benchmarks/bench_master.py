"""Benchmark of the master's hot loop: prints steps/s and us/step (never run as a test).

Cases, each with one input set and the outputs read back per step:

1. raw fmpy: the tightest loop by hand on the FMU's raw function pointers
   (preallocated ctypes arrays, batched set/get) - the floor the master can approach;
2. the master on the same FMU (same work plus scheduling, input gathering, checks);
3. the master on mock units (pure scheduling overhead, no FMU at all);
4. the paper's closed loop, scenarios/fig3a-nominal-step.yaml, through ``run_scenario``.

FMUs: the echo probe of the tests (pythonfmu) and, if gcc is available, the C
mass-damper of the tests (whose own work is nearly zero, so it shows the overhead).

Usage: ``.venv/bin/python benchmarks/bench_master.py [--steps N]``
"""
from __future__ import annotations

import argparse
import ctypes
import shutil
import sys
import tempfile
import time
from fractions import Fraction
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / "tests" / "orchestrator"))

from conftest import build_c_plant, build_probe  # noqa: E402  (test helpers that build the FMUs)

from lpmsm.orchestrator.fmu_unit import FmuUnit, describe  # noqa: E402
from lpmsm.orchestrator.master import Drive, Master, Plan  # noqa: E402


REPEAT = 5


def report(name: str, steps: int, seconds: float) -> None:
    print(f"{name:58s} {steps / seconds:12,.0f} steps/s {1e6 * seconds / steps:8.2f} us/step")


def best(fn, *args) -> float:
    """Fastest of ``REPEAT`` runs (the machine is shared: the minimum is the least disturbed)."""
    return min(fn(*args) for _ in range(REPEAT))


def raw_fmpy(path: Path, inputs: list[str], outputs: list[str], n: int) -> float:
    """Seconds for ``n`` steps written by hand against fmpy's raw function pointers."""
    info = describe(path)
    unit = FmuUnit("raw", info, stop_time=1e9)
    f, c = unit._f, unit._c
    vin = (ctypes.c_uint * len(inputs))(*(info.variables[v].vr for v in inputs))
    vout = (ctypes.c_uint * len(outputs))(*(info.variables[v].vr for v in outputs))
    ain, aout = (ctypes.c_double * len(inputs))(), (ctypes.c_double * len(outputs))()
    set_real, get_real, do_step = f["fmi2SetReal"], f["fmi2GetReal"], f["fmi2DoStep"]
    nin, nout = len(inputs), len(outputs)
    h = 1e-3
    t0 = time.perf_counter()
    for k in range(n):
        t = k * h
        ain[0] = t
        if set_real(c, vin, nin, ain) > 1 or do_step(c, t, h, 1) > 1 or get_real(c, vout, nout, aout) > 1:
            raise RuntimeError("FMU failed")
        aout[:]
    elapsed = time.perf_counter() - t0
    unit.close()
    return elapsed


def master_fmu(path: Path, inp: str, outputs: list[str], n: int) -> float:
    info = describe(path)
    unit = FmuUnit("u", info, stop_time=1e9)
    plan = Plan(base=Fraction(1, 1000), stop=n, steps=(("u", 1),),
                drives=(Drive(dst_unit="u", dst_var=inp, fn=lambda t: t),),
                record=tuple(("u", o) for o in outputs), record_every=1000)
    stats = Master({"u": unit}, plan).run()
    unit.close()
    return stats.wall_time


class _Mock:
    name = "m"

    def bind(self, inputs, outputs):
        self.out = [0.0] * len(outputs)

    def outputs(self):
        return self.out

    def step(self, t, h, inputs):
        return self.out

    def set_value(self, var, value, t):
        pass


def master_mock(n: int) -> float:
    plan = Plan(base=Fraction(1, 1000), stop=n, steps=(("m", 1),),
                drives=(Drive(dst_unit="m", dst_var="u", fn=lambda t: t),), record=(("m", "y"),), record_every=1000)
    return Master({"m": _Mock()}, plan).run().wall_time


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=50_000, help="steps per run (default 50000; best of 5 runs)")
    args = parser.parse_args(argv)
    n = args.steps
    tmp = Path(tempfile.mkdtemp(prefix="lpmsm_bench_"))
    try:
        fmus = {"pythonfmu echo probe": (build_probe("lpmsm_probe_echo", tmp), "u", ["y"])}
        if shutil.which("gcc"):
            fmus["C mass-damper (gcc)"] = (build_c_plant(tmp), "iq_ref", ["x", "v"])
        print(f"{n} steps per run, best of {REPEAT} runs; one input set and the outputs read each step")
        for label, (path, inp, outs) in fmus.items():
            report(f"raw fmpy function pointers, {label}", n, best(raw_fmpy, path, [inp], outs, n))
            report(f"master, {label}", n, best(master_fmu, path, inp, outs, n))
        report("master, mock unit (scheduling overhead only)", n, best(master_mock, n))

        from lpmsm.orchestrator.runner import run_scenario

        runs = [run_scenario(REPO / "scenarios" / "fig3a-nominal-step.yaml", tmp / "fig3a", fmu_dir=tmp / "fmus")
                for _ in range(REPEAT)]
        wall = min(r.stats.wall_time for r in runs)
        steps = sum(runs[0].stats.steps.values())
        report(f"fig3a closed loop ({steps} FMU steps, 0.3 s simulated)", steps, wall)
        print(f"fig3a: {0.3 / wall:.2f} x real time (master loop only; FMU loading excluded)")
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
