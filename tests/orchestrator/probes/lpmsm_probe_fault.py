"""Probe FMU for the sweep tests: fails on purpose, by its parameter ``fault``.

``fault`` 0: a well-behaved integrator (``y`` = integral of ``u`` + ``gain`` * t);
1: the process kills itself (SIGKILL) in its first step (a crashing FMU takes its worker with it);
2: its first step raises (the FMU returns fmi2Fatal); 3: every step busy-waits ``spin`` seconds of
wall time (a case that runs too long).
"""
import os
import signal
import time

from pythonfmu import Fmi2Causality, Fmi2Initial, Fmi2Slave, Fmi2Variability, Integer, Real


class ProbeFault(Fmi2Slave):
    author = "lpmsm-cosim tests"
    description = "fault probe: integrates, or crashes, raises or spins on request"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.fault = 0
        self.gain = 1.0
        self.spin = 0.0
        self.y = 0.0
        par = dict(causality=Fmi2Causality.parameter, variability=Fmi2Variability.fixed)
        self.register_variable(Integer("fault", description="0 none, 1 SIGKILL, 2 raise, 3 spin", **par))
        self.register_variable(Real("gain", description="slope of y [1/s]", **par))
        self.register_variable(Real("spin", description="wall time per step with fault 3 [s]", **par))
        self.register_variable(Real("y", causality=Fmi2Causality.output, initial=Fmi2Initial.exact,
                                    variability=Fmi2Variability.continuous, description="gain * t [1]"))

    def do_step(self, current_time, step_size):
        if self.fault == 1:
            os.kill(os.getpid(), signal.SIGKILL)
        if self.fault == 2:
            raise RuntimeError("fault probe: failing on purpose")
        if self.fault == 3:
            end = time.perf_counter() + self.spin
            while time.perf_counter() < end:
                pass
        self.y = self.gain * (current_time + step_size)
        return True
