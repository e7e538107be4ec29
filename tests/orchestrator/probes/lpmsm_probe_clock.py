"""Probe FMU for the master's timing tests: reports when and how it was stepped.

After ``do_step(t, h)``: ``t_start = t``, ``t_end = t + h``, ``n`` = number of steps so far,
``u_seen`` = the input ``u`` as it was during that step.  Before the first step:
``t_start = -1``, ``t_end = 0``, ``n = 0``, ``u_seen = u``'s start value (0).
"""
from pythonfmu import Fmi2Causality, Fmi2Initial, Fmi2Slave, Fmi2Variability, Integer, Real


class ProbeClock(Fmi2Slave):
    author = "lpmsm-cosim tests"
    description = "timing probe: outputs its last communication point and step count"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.u = 0.0
        self.t_start = -1.0
        self.t_end = 0.0
        self.n = 0
        self.u_seen = 0.0
        self.register_variable(Real("u", causality=Fmi2Causality.input, description="probe input [1]"))
        for name, desc in (("t_start", "start of the last step [s]"), ("t_end", "end of the last step [s]"),
                           ("u_seen", "input during the last step [1]")):
            self.register_variable(Real(name, causality=Fmi2Causality.output, initial=Fmi2Initial.exact,
                                        variability=Fmi2Variability.continuous, description=desc))
        self.register_variable(Integer("n", causality=Fmi2Causality.output, initial=Fmi2Initial.exact,
                                       variability=Fmi2Variability.discrete, description="steps done [1]"))

    def do_step(self, current_time, step_size):
        self.t_start = current_time
        self.t_end = current_time + step_size
        self.u_seen = self.u
        self.n += 1
        return True
