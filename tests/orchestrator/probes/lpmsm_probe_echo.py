"""Probe FMU: echoes its inputs of each FMI type, and fails on request.

After ``do_step(t, h)`` the outputs equal the inputs set before that step
(sample at the start, hold over the step); after initialization they equal the
inputs set until then (start values and values set in initialization mode).  ``fail_at >= 0`` makes the first
step with ``t >= fail_at`` fail the way ``fail_mode`` says:
1 output ``y = NaN``; 2 return False (pythonfmu: Discard, and ``fmi2Terminated`` true: a
request to end the simulation); 3 raise (pythonfmu returns Fatal); 4 log an error and
return False (a refused step).
"""
import math

from pythonfmu import Boolean, Fmi2Causality, Fmi2Initial, Fmi2Slave, Fmi2Variability, Integer, Real, String
from pythonfmu.enums import Fmi2Status


class ProbeEcho(Fmi2Slave):
    author = "lpmsm-cosim tests"
    description = "echo probe with fault injection"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.u = 0.0
        self.k_in = 0
        self.b_in = False
        self.s_in = ""
        self.y = 0.0
        self.k_out = 0
        self.b_out = False
        self.s_out = ""
        self.gain = 1.0
        self.fail_at = -1.0
        self.fail_mode = 0
        self.register_variable(Real("u", causality=Fmi2Causality.input, description="input [1]"))
        self.register_variable(Integer("k_in", causality=Fmi2Causality.input, description="integer input"))
        self.register_variable(Boolean("b_in", causality=Fmi2Causality.input, description="boolean input"))
        self.register_variable(String("s_in", causality=Fmi2Causality.input, description="string input"))
        out = dict(causality=Fmi2Causality.output, initial=Fmi2Initial.exact)
        self.register_variable(Real("y", variability=Fmi2Variability.continuous, description="gain * u [1]", **out))
        self.register_variable(Integer("k_out", variability=Fmi2Variability.discrete, description="k_in", **out))
        self.register_variable(Boolean("b_out", variability=Fmi2Variability.discrete, description="b_in", **out))
        self.register_variable(String("s_out", variability=Fmi2Variability.discrete, description="s_in", **out))
        par = dict(causality=Fmi2Causality.parameter)
        self.register_variable(Real("gain", variability=Fmi2Variability.tunable, description="gain [1]", **par))
        self.register_variable(Real("fail_at", variability=Fmi2Variability.fixed, description="fail time [s]", **par))
        self.register_variable(Integer("fail_mode", variability=Fmi2Variability.fixed, description="1 nan, 2 return False, 3 raise, 4 log error and return False", **par))

    def exit_initialization_mode(self):
        self._echo()

    def _echo(self):
        self.y = self.gain * self.u
        self.k_out = self.k_in
        self.b_out = self.b_in
        self.s_out = self.s_in

    def do_step(self, current_time, step_size):
        if 0 <= self.fail_at <= current_time + 1e-12:
            if self.fail_mode == 2:
                return False
            if self.fail_mode == 4:
                self.log("step refused on request", Fmi2Status.error)
                return False
            if self.fail_mode == 3:
                raise RuntimeError("probe failure requested")
        self._echo()
        if 0 <= self.fail_at <= current_time + 1e-12 and self.fail_mode == 1:
            self.y = math.nan
        return True
