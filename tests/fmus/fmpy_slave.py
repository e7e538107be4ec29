"""A small fmpy driver for the FMU tests: variables by name, log messages captured.

Tests run the FMUs through fmpy's ``FMU2Slave`` (the FMI C API), never by
calling the Python slave classes.
"""
from __future__ import annotations

from ctypes import byref
from pathlib import Path

from fmpy import extract, read_model_description
from fmpy.fmi2 import (FMU2Slave, fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE,
                       fmi2CallbackFunctions, fmi2CallbackLoggerTYPE)
from fmpy.logging import addLoggerProxy
from fmpy.fmi1 import FMICallException

__all__ = ["Slave", "FMICallException", "unzip", "run_samples"]

_UNZIPPED: dict[Path, str] = {}
#: Every callback structure handed to fmpy's logger proxy, kept alive for the whole session:
#: the proxy forwards to the last one registered and must never see a freed one.
_CALLBACKS: list = []


def unzip(fmu: Path) -> str:
    """Extract ``fmu`` once per test session and return the folder."""
    fmu = Path(fmu)
    if fmu not in _UNZIPPED:
        _UNZIPPED[fmu] = extract(str(fmu))
    return _UNZIPPED[fmu]


class Slave:
    """One instance of a co-simulation FMU, initialized and ready to step.

    Parameters
    ----------
    fmu : Path
        The ``.fmu`` file.
    start : dict
        Start values by variable name (set in initialization mode).
    name : str
        Instance name.
    start_time : float
        Start time in s.
    """

    def __init__(self, fmu: Path, start: dict | None = None, *, name: str = "inst",
                 start_time: float = 0.0) -> None:
        self.md = read_model_description(str(fmu))
        self.vars = {v.name: v for v in self.md.modelVariables}
        self.messages: list[tuple[int, str, str]] = []
        self._callbacks = fmi2CallbackFunctions()
        self._callbacks.logger = fmi2CallbackLoggerTYPE(self._log)
        from fmpy.fmi2 import calloc, free
        self._callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
        self._callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
        _CALLBACKS.append(self._callbacks)
        addLoggerProxy(byref(self._callbacks))
        self.fmu = FMU2Slave(guid=self.md.guid, unzipDirectory=unzip(fmu),
                             modelIdentifier=self.md.coSimulation.modelIdentifier, instanceName=name)
        self.fmu.instantiate(callbacks=self._callbacks, loggingOn=True)
        self.fmu.setupExperiment(startTime=start_time)
        self.fmu.enterInitializationMode()
        self.set(**(start or {}))
        self.fmu.exitInitializationMode()

    def _log(self, component, instance, status, category, message) -> None:
        self.messages.append((int(status), (category or b"").decode(), (message or b"").decode()))

    def set(self, **values) -> None:
        """Set variables by name (bool -> Boolean, int -> Integer for Integer variables, else Real)."""
        for key, value in values.items():
            var = self.vars[key]
            vr = [var.valueReference]
            if var.type == "Boolean":
                self.fmu.setBoolean(vr, [bool(value)])
            elif var.type == "Integer":
                self.fmu.setInteger(vr, [int(value)])
            else:
                self.fmu.setReal(vr, [float(value)])

    def get(self, *names: str) -> list:
        """Values of the named variables."""
        out = []
        for key in names:
            var = self.vars[key]
            vr = [var.valueReference]
            getter = {"Boolean": self.fmu.getBoolean, "Integer": self.fmu.getInteger}.get(var.type,
                                                                                        self.fmu.getReal)
            out.append(getter(vr)[0])
        return out

    def step(self, t: float, h: float) -> None:
        """One ``fmi2DoStep`` from ``t`` of length ``h`` in s (raises FMICallException if not OK).

        Callers compute ``t`` from an integer step counter, never by accumulating ``h``.
        """
        self.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h)

    def refused_step(self, t: float, h: float) -> tuple[int, str]:
        """A ``doStep`` that must fail: its FMI status and the instance's log messages, joined by ``' | '``.

        Raises
        ------
        AssertionError
            If the step succeeds.
        """
        try:
            self.step(t, h)
        except FMICallException as exc:
            return exc.status, " | ".join(m[2] for m in self.messages)
        raise AssertionError(f"doStep({t}, {h}) was expected to be refused but returned OK")

    def close(self) -> None:
        self.fmu.terminate()
        self.fmu.freeInstance()


def run_samples(fmu: Path, inputs: dict, outs, start: dict | None = None, *, name: str = "inst",
                Ts: float = 1e-3) -> dict:
    """Step ``fmu`` once per sample at ``Ts``: inputs set before ``do_step(k Ts)``, ``outs`` read after it.

    ``inputs`` maps variable names to equally long sequences; returns numpy arrays by output name.
    """
    import numpy as np

    n = len(next(iter(inputs.values())))
    s = Slave(fmu, start, name=name)
    rec = {o: np.empty(n) for o in outs}
    try:
        for k in range(n):
            s.set(**{key: float(val[k]) for key, val in inputs.items()})
            s.step(k * Ts, Ts)
            for o, value in zip(outs, s.get(*outs)):
                rec[o][k] = value
    finally:
        s.close()
    return rec
