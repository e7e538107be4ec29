"""pythonfmu slave ``DisturbanceObserver``: robust disturbance observer, compensation and identifier.

This script only declares the FMI variables and calls the pure model in
``lpmsm_observer_model`` (shipped beside it); the step guard (initialization
errors, step check, retune, input check, logged refusals) is ``SampledSlave`` of
``lpmsm_observer_slave``, this FMU's copy of ``fmus/lpmsm_slave_common.py``.

Timing contract: ``do_step(t, h)`` samples the inputs set before the call,
computes that sample's outputs (the observer equation and the compensation of
the same sample are solved together exactly) and holds them over ``[t, t+h]``.
After ``exit_initialization_mode`` the outputs already hold the first sample's
values for the initial inputs (a preview that does not advance the state).
``h`` must be a whole multiple ``n Ts`` of the parameter ``Ts`` (within 1e-6 ``Ts``):
``n`` samples are computed with the inputs held, as ``n`` steps of ``Ts`` would; the
filters are discretized for ``Ts``, another step is refused with a logged reason
and fmi2Discard rather than silently re-discretized.
"""
from __future__ import annotations

import math

try:  # inside a package: the FMI 3.0 build (lpmsm_observer3_fmu.py), or the project's lpmsm.fmus.observer
    from .. import lpmsm_slave_common as slave
    from .lpmsm_observer_model import DisturbanceObserver as ObserverModel
    from .lpmsm_observer_model import PARAMETERS, ObserverParams
except ImportError:  # the FMI 2.0 FMU: top-level modules
    import lpmsm_observer_slave as slave  # fmus/lpmsm_slave_common.py, shipped under this FMU's own name
    from lpmsm_observer_model import DisturbanceObserver as ObserverModel
    from lpmsm_observer_model import PARAMETERS, ObserverParams

# FMI 2.0 or 3.0 (pythonfmu or pythonfmu3), as the slave module imported them (slave.FMI_VERSION)
DefaultExperiment, Real = slave.DefaultExperiment, slave.Real
Causality, Initial, Variability = slave.Causality, slave.Initial, slave.Variability

#: (name, FMI type, description, variability) of every parameter (the table is the model's, PARAMETERS).
_PARAMETERS = slave.parameter_table(PARAMETERS)


class DisturbanceObserver(slave.SampledSlave):
    """Disturbance observer with weighted compensation w(s) and RLS identifier of the mass and damping change."""

    author = "lpmsm-cosim project"
    version = "1.0.0"
    description = ("Su & Liaw (2006) robust disturbance observer: inverse nominal model (M s + D)/(Kt (1+tau s)), "
                   "signal conditioning G_sc = 1/(1+tau s), compensation w(s) = w/(1+tau s), current limit, "
                   "and RLS identifier of dM, dD from the integrated observer equation (eq. 38-41). Tustin at Ts; "
                   "SI units.")
    default_experiment = DefaultExperiment(start_time=0.0, stop_time=0.5, step_size=1e-3)
    model_class = ObserverModel
    input_names = ("iq_c", "v", "x")  # the order of ObserverModel.step's arguments

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.iq_c = 0.0
        self.v = 0.0
        self.x = 0.0
        self.iq_ref = 0.0
        self.iq_comp = 0.0
        self.eps_d = 0.0
        self.eps_id = 0.0
        self.dM_hat = 0.0
        self.dD_hat = 0.0

        inp = dict(causality=Causality.input, variability=Variability.continuous)
        self.register_variable(Real("iq_c", description="controller current command [A]", **inp))
        self.register_variable(Real("v", description="measured velocity [m/s]", **inp))
        self.register_variable(Real("x", description="measured position [m]", **inp))
        out = dict(causality=Causality.output, variability=Variability.discrete, initial=Initial.exact)
        self.register_variable(Real("iq_ref", description="total current command to the plant, iq_c + iq_comp "
                                    "after the current limit i_max [A]", **out))
        self.register_variable(Real("iq_comp", description="compensation current w(s) eps_d [A]", **out))
        self.register_variable(Real("eps_d", description="estimated disturbance current used by the compensation "
                                    "[A]", **out))
        self.register_variable(Real("eps_id", description="estimated disturbance current used by the identifier "
                                    "[A] (differs from eps_d only with gsc_placement = 1)", **out))
        self.register_variable(Real("dM_hat", description="identified mass change [kg]", **out))
        self.register_variable(Real("dD_hat", description="identified damping change [kg/s]", **out))
        self._declare_parameters(_PARAMETERS, ObserverParams())

    def _params(self) -> ObserverParams:
        return ObserverParams(**self._parameter_values(_PARAMETERS))

    def _publish(self, u: tuple, *, commit: bool) -> str | None:
        """Set the outputs of the sample with inputs ``u``; return a reason when refused."""
        y = self._model.step(*u, commit=commit)
        if not math.isfinite(sum(y)) and not all(map(math.isfinite, y)):  # the sum: one check when all are finite
            return f"non-finite output (iq_ref, iq_comp, eps_d, eps_id, dM_hat, dD_hat) = {y!r}"
        self.iq_ref, self.iq_comp, self.eps_d, self.eps_id, self.dM_hat, self.dD_hat = y
        return None
