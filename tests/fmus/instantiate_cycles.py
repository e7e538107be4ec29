"""Reproducer: N instantiate / initialize / step / terminate / free cycles of one FMU, then exit.

usage: python instantiate_cycles.py FMU N (fmpy | engine) [PAD]

``fmpy``: fmpy's ``FMU2Slave``, a fresh extraction per cycle (as ``fmpy.simulate_fmu`` does),
into a folder whose name is ``PAD`` characters long (default 1: the length shifts the heap);
``engine``: the project's adapter ``lpmsm.orchestrator.fmu_unit.FmuUnit``.  The process's exit
code is the result: a heap corrupted by a pythonfmu library still loaded at exit aborts it
("corrupted double-linked list", exit 134) after this script's last line.
"""
from __future__ import annotations

import sys


def fmpy_cycles(fmu: str, n: int, pad: int = 1) -> None:
    import os
    import shutil
    import tempfile

    import fmpy
    from fmpy import read_model_description
    from fmpy.fmi2 import FMU2Slave

    md = read_model_description(fmu)
    for k in range(n):
        top = tempfile.mkdtemp(prefix="lpmsm_cycles_")
        where = os.path.join(top, "p" * pad)
        s = FMU2Slave(guid=md.guid, unzipDirectory=fmpy.extract(fmu, unzipdir=where),
                      modelIdentifier=md.coSimulation.modelIdentifier, instanceName=f"i{k}")
        s.instantiate()
        s.setupExperiment(startTime=0.0)
        s.enterInitializationMode()
        s.exitInitializationMode()
        for j in range(5):
            s.doStep(currentCommunicationPoint=j * 1e-3, communicationStepSize=1e-3)
        s.terminate()
        s.freeInstance()
        shutil.rmtree(top)


def engine_cycles(fmu: str, n: int) -> None:
    from lpmsm.orchestrator.fmu_unit import FmuUnit, describe

    info = describe(fmu)
    for k in range(n):
        unit = FmuUnit(f"u{k}", info, stop_time=0.01)
        unit.bind(info.inputs()[:1], info.outputs()[:1])
        for j in range(5):
            unit.step(j * 1e-3, 1e-3, [0.0])
        unit.close()


if __name__ == "__main__":
    path, count, how, *pad = sys.argv[1:]
    if how == "fmpy":
        fmpy_cycles(path, int(count), *map(int, pad))
    else:
        engine_cycles(path, int(count))
