"""pythonfmu slave ``ParameterIdentifier``: the identifier of eq. (39)-(41), ahead of the controller.

The mathematics is ``ParameterIdentifier`` of the observer's model module, shipped in this FMU as
``lpmsm_identifier_observer_model`` (beside ``lpmsm_identifier_observer_paper_values``); the step guard
is ``SampledSlave`` of ``lpmsm_identifier_slave``, this FMU's copy of ``fmus/lpmsm_slave_common.py``.

Timing contract: ``do_step(t, h)`` takes the measurements ``v, x`` at ``t`` and ``iq_ref``, the total
command of the sample before ``t`` (the observer's output held over ``[t - h, t]``), and holds the
estimates from the sample at ``t`` over ``[t, t + h]``.  Run it first in a Gauss-Seidel order
(identifier -> controller -> observer -> plant): it reads the observer's command before the observer
steps, and the controller uses the estimate in the same sample, with no algebraic loop.  ``h`` must be
``Ts``: with more samples per step the commands between them would be unknown, so another step is
refused with a logged reason and fmi2Discard.
"""
from __future__ import annotations

import math

try:  # inside a package: the project's lpmsm.fmus.identifier
    from .. import lpmsm_slave_common as slave
    from ..observer.lpmsm_observer_model import IDENTIFIER_PARAMETERS, PARAMETERS, ObserverParams
    from ..observer.lpmsm_observer_model import ParameterIdentifier as IdentifierModel
except ImportError:  # the FMI 2.0 FMU: top-level modules
    import lpmsm_identifier_slave as slave  # fmus/lpmsm_slave_common.py, shipped under this FMU's own name
    from lpmsm_identifier_observer_model import IDENTIFIER_PARAMETERS, PARAMETERS, ObserverParams
    from lpmsm_identifier_observer_model import ParameterIdentifier as IdentifierModel

DefaultExperiment, Real = slave.DefaultExperiment, slave.Real
Causality, Initial, Variability = slave.Causality, slave.Initial, slave.Variability

#: The observer's wording where this FMU's meaning differs (no w(s), one sample per step, identify 0).
_OWN_TEXT = {
    "tau": "time constant of the realizable differentiator and of G_sc [s]",
    "Ts": "sample period [s]; every communication step must equal it",
    "use_gsc": "signal conditioning G_sc(s) = 1/(1+tau s) on the command (false: G_sc = 1)",
    "identify": "0 = off (estimates 0), 1 = mass (eq. 41), 2 = mass and damping (eq. 39-40)",
}
#: (name, FMI type, description, variability) of every parameter: the observer's of IDENTIFIER_PARAMETERS.
_PARAMETERS = slave.parameter_table(PARAMETERS, IDENTIFIER_PARAMETERS, _OWN_TEXT)


class ParameterIdentifier(slave.SampledSlave):
    """RLS identifier of the mass and damping change from the integrated observer equation, run ahead of the controller."""

    author = "lpmsm-cosim project"
    version = "1.0.0"
    description = ("Su & Liaw (2006) parameter identifier (eq. 38-41) as its own step at the start of the sample: "
                   "from v, x of this sample and the commands before it, the estimate reaches the adapted "
                   "feedforward in the same sample. Tustin at Ts; SI units.")
    default_experiment = DefaultExperiment(start_time=0.0, stop_time=0.5, step_size=1e-3)
    model_class = IdentifierModel
    input_names = ("iq_ref", "v", "x")  # the order of the model's step arguments

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.iq_ref = 0.0
        self.v = 0.0
        self.x = 0.0
        self.dM_hat = 0.0
        self.dD_hat = 0.0

        inp = dict(causality=Causality.input, variability=Variability.continuous)
        self.register_variable(Real("iq_ref", description="total current command of the previous sample [A] "
                                    "(connect observer.iq_ref and step this FMU before the observer)", **inp))
        self.register_variable(Real("v", description="measured velocity [m/s]", **inp))
        self.register_variable(Real("x", description="measured position [m]", **inp))
        out = dict(causality=Causality.output, variability=Variability.discrete, initial=Initial.exact)
        self.register_variable(Real("dM_hat", description="identified mass change [kg]", **out))
        self.register_variable(Real("dD_hat", description="identified damping change [kg/s]", **out))
        self._declare_parameters(_PARAMETERS, ObserverParams())

    def _params(self) -> ObserverParams:
        return ObserverParams(**self._parameter_values(_PARAMETERS))

    def _publish(self, u: tuple, *, commit: bool) -> str | None:
        """Set the estimates of the sample with inputs ``u``; return a reason when refused."""
        y = self._model.step(*u, commit=commit)
        if not all(map(math.isfinite, y)):
            return f"non-finite output (dM_hat, dD_hat) = {y!r}"
        self.dM_hat, self.dD_hat = y
        return None

    def _samples(self, n: int) -> str | None:
        return (f"communication step of {n} samples: the identifier takes the command of the previous sample "
                f"as its input, so every step must be one sample Ts={self._model.params.Ts!r} s")
