"""Plant steps per second: LpmsmPlant, LpmsmDqPlant with the average inverter, LpmsmDqPlant with PWM.

Each round runs every variant once, interleaved, so that the machine's load falls on all alike; the minimum and
the median over the rounds are printed (never run as a test).  Two measures per variant:

* FMU: what a master pays per 1 ms step through fmpy's FMI 2.0 calls (set ``iq_ref`` and ``f_load``,
  ``fmi2DoStep``, get ``x``, ``v``, ``iq``), over the Fig. 4b-like drive of 300 steps (a 0.2 A command
  reversing every 50 ms, a 5.316 N load from 20 ms);
* model: the pure model's ``advance`` (or the rigid ``step_ticks``) for the same 300 steps, no FMI.

The dq plant runs its defaults (cogging and friction on).  Usage:
``.venv/bin/python benchmarks/bench_plants.py [-n ROUNDS] [--fmu-dir DIR]``
"""
from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path

from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

from lpmsm.fmus import build as fmu_build
from lpmsm.fmus.plant import lpmsm_dq_plant_model as dq
from lpmsm.fmus.plant import lpmsm_plant_model as rigid
from lpmsm.orchestrator.plugins import default_fmu_dir

STEPS = 300
#: (label, built-in FMU, start values)
VARIANTS = (("LpmsmPlant", "plant", {}), ("LpmsmDqPlant average", "dq_plant", {}),
            ("LpmsmDqPlant PWM", "dq_plant", {"pwm": True}))


def _drive(k: int) -> tuple[float, float]:
    return (0.2 if (k // 50) % 2 == 0 else -0.2), (5.316 if k >= 20 else 0.0)


class _Fmu:
    """One instance of a built plant FMU with its start values, ready to step."""

    def __init__(self, path: Path, start: dict) -> None:
        md = read_model_description(str(path))
        self.vr = {v.name: v.valueReference for v in md.modelVariables}
        self.fmu = FMU2Slave(guid=md.guid, unzipDirectory=extract(str(path)),
                             modelIdentifier=md.coSimulation.modelIdentifier, instanceName="bench")
        self.fmu.instantiate()
        self.start = start

    def run(self) -> float:
        """Seconds for :data:`STEPS` steps of 1 ms from a reset instance."""
        f = self.fmu
        f.reset()
        f.setupExperiment(startTime=0.0)
        f.enterInitializationMode()
        for name, value in self.start.items():
            f.setBoolean([self.vr[name]], [value])
        f.exitInitializationMode()
        inputs, outputs = [self.vr["iq_ref"], self.vr["f_load"]], [self.vr[n] for n in ("x", "v", "iq")]
        t0 = time.perf_counter()
        for k in range(STEPS):
            f.setReal(inputs, list(_drive(k)))
            f.doStep(currentCommunicationPoint=k * 1e-3, communicationStepSize=1e-3)
            f.getReal(outputs)
        return time.perf_counter() - t0


def _model_run(label: str) -> float:
    """Seconds for :data:`STEPS` steps of the pure model of ``label``."""
    if label == "LpmsmPlant":
        d, s = rigid.discretize(rigid.PlantParameters()), rigid.PlantState()
        t0 = time.perf_counter()
        for k in range(STEPS):
            rigid.step_ticks(s, d, *_drive(k), 30)
        return time.perf_counter() - t0
    d, s = dq.discretize(dq.DqParameters(pwm=label.endswith("PWM"))), dq.DqState()
    t0 = time.perf_counter()
    for k in range(STEPS):
        dq.advance(s, d, *_drive(k), 30.0)
    return time.perf_counter() - t0


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("-n", "--rounds", type=int, default=15)
    parser.add_argument("--fmu-dir", default=None)
    args = parser.parse_args(argv)
    fmu_dir = Path(args.fmu_dir) if args.fmu_dir else default_fmu_dir()
    fmus = {label: _Fmu(fmu_build.ensure_built(name, fmu_dir), start) for label, name, start in VARIANTS}
    times = {(label, kind): [] for label, _, _ in VARIANTS for kind in ("FMU", "model")}
    for _ in range(args.rounds):
        for label, fmu in fmus.items():
            times[label, "FMU"].append(fmu.run() / STEPS)
            times[label, "model"].append(_model_run(label) / STEPS)
    base = {kind: statistics.median(times["LpmsmPlant", kind]) for kind in ("FMU", "model")}
    print(f"{args.rounds} interleaved rounds of {STEPS} steps of 1 ms (30 ticks each)")
    print(f"{'variant':22s} {'measure':6s} {'min us/step':>12s} {'median':>8s} {'steps/s (median)':>17s} {'x LpmsmPlant':>13s}")
    for (label, kind), t in times.items():
        med = statistics.median(t)
        print(f"{label:22s} {kind:6s} {1e6 * min(t):12.1f} {1e6 * med:8.1f} {1.0 / med:17.0f} {med / base[kind]:13.2f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
