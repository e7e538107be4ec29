"""pythonfmu slave ``TwoDofController``: the paper's discrete 2-DOF position controller.

This script only declares the FMI variables and calls the pure model in
``lpmsm_controller_model`` (shipped beside it, together with its runtime design functions
``lpmsm_controller_filters`` and ``lpmsm_controller_paper_values``, this FMU's copy of
``fmus/lpmsm_paper_values.py``);
the step guard (initialization errors, step check, retune, input check, logged refusals) is
``SampledSlave`` of ``lpmsm_controller_slave``, this FMU's copy of
``fmus/lpmsm_slave_common.py``.

Timing contract: ``do_step(t, h)`` samples the inputs set before the call,
computes that sample's outputs and holds them over ``[t, t+h]``; with a
Gauss-Seidel master (controller -> observer -> plant) there is no extra delay.
After ``exit_initialization_mode`` the outputs already hold the first sample's
values for the initial inputs (a preview that does not advance the state).
``h`` must be a whole multiple ``n Ts`` of the parameter ``Ts`` (within 1e-6 ``Ts``):
``n`` samples are computed with the inputs held, as ``n`` steps of ``Ts`` would; the
filters are discretized for ``Ts``, another step is refused with a logged reason
and fmi2Discard rather than silently re-discretized.
"""
from __future__ import annotations

import math

try:  # inside a package: the FMI 3.0 build (lpmsm_controller3_fmu.py), or the project's lpmsm.fmus.controller
    from .. import lpmsm_slave_common as slave
    from .lpmsm_controller_model import ControllerParams
    from .lpmsm_controller_model import TwoDofController as ControllerModel
except ImportError:  # the FMI 2.0 FMU: top-level modules
    import lpmsm_controller_slave as slave  # fmus/lpmsm_slave_common.py, shipped under this FMU's own name
    from lpmsm_controller_model import ControllerParams
    from lpmsm_controller_model import TwoDofController as ControllerModel

# FMI 2.0 or 3.0 (pythonfmu or pythonfmu3), as the slave module imported them (slave.FMI_VERSION)
Boolean, DefaultExperiment, Real = slave.Boolean, slave.DefaultExperiment, slave.Real
Causality, Initial, Variability = slave.Causality, slave.Initial, slave.Variability

#: (name, description, variability) of every Real parameter, in ControllerParams' units.
_REAL_PARAMETERS = (
    ("Kvp", "P velocity gain [A/V] (eq. 5; paper 2.407)", Variability.tunable),
    ("mu_dr", "repeated pole of the reference model G_dr = (mu_dr/(s+mu_dr))^2 [rad/s] (eq. 7, 10)",
     Variability.fixed),
    ("Kpp", "proportional gain of the position PI G_pc = Kpp + Kpi/s [V/V] (eq. 31)", Variability.tunable),
    ("Kpi", "integral gain of the position PI G_pc [1/s] (eq. 31)", Variability.tunable),
    ("M", "nominal moving mass used by the feedforward G_fc [kg] (eq. 11)", Variability.tunable),
    ("D", "nominal viscous damping used by the feedforward G_fc [kg/s] (eq. 11)", Variability.tunable),
    ("Kt", "force constant [N/A]", Variability.tunable),
    ("Kx", "position sensing factor [V/m] (1 cm = 1 V)", Variability.tunable),
    ("Kv", "velocity sensing factor after Kx [s] (sensed velocity Kx*Kv*v volts)", Variability.tunable),
    ("Ts", "sample period [s]; every communication step is a whole multiple of it", Variability.fixed),
    ("w", "robust compensation weight w of w(s) = w/(1+tau s) [1], used by the adapted feedforward (eq. 36-37)",
     Variability.tunable),
)


class TwoDofController(slave.SampledSlave):
    """Discrete 2-DOF position controller: reference model, realizable feedforward, position PI, velocity P."""

    author = "lpmsm-cosim project"
    version = "1.0.0"
    description = ("Su & Liaw (2006) 2-DOF position controller: reference model G_dr, adapted realizable "
                   "feedforward G_fc (eq. 11, 36-37), position PI G_pc and P velocity controller, Tustin at Ts. "
                   "SI units; volts only at the sensors (Kx, Kv).")
    default_experiment = DefaultExperiment(start_time=0.0, stop_time=0.5, step_size=1e-3)
    model_class = ControllerModel
    input_names = ("x_cmd", "x", "v", "dM_hat", "dD_hat")  # the order of ControllerModel.step's arguments

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        defaults = ControllerParams()
        for name, _, _ in _REAL_PARAMETERS:
            setattr(self, name, getattr(defaults, name))
        self.adapt_ffc = defaults.adapt_ffc
        self.x_cmd = 0.0
        self.x = 0.0
        self.v = 0.0
        self.dM_hat = 0.0
        self.dD_hat = 0.0
        self.iq_c = 0.0
        self.x_ref = 0.0
        self.e_x = 0.0

        inp = dict(causality=Causality.input, variability=Variability.continuous)
        self.register_variable(Real("x_cmd", description="position command [m]", **inp))
        self.register_variable(Real("x", description="measured position [m]", **inp))
        self.register_variable(Real("v", description="measured velocity [m/s]", **inp))
        self.register_variable(Real("dM_hat", description="identified mass change [kg] (adapted feedforward)", **inp))
        self.register_variable(Real("dD_hat", description="identified damping change [kg/s] (adapted feedforward)",
                                    **inp))
        out = dict(causality=Causality.output, variability=Variability.discrete, initial=Initial.exact)
        self.register_variable(Real("iq_c", description="2-DOF q-axis current command [A] "
                                    "(feedforward + position PI + velocity P), held over the step", **out))
        self.register_variable(Real("x_ref", description="reference-model output G_dr(x_cmd) [m]", **out))
        self.register_variable(Real("e_x", description="tracking error x_ref - x [m]", **out))
        for name, text, variability in _REAL_PARAMETERS:
            self.register_variable(Real(name, description=text, causality=Causality.parameter,
                                        variability=variability))
        self.register_variable(Boolean(
            "adapt_ffc", description="adapt the feedforward: M_eq = M + (1-w) dM_hat, D_eq = D + (1-w) dD_hat "
            "(eq. 36-37)", causality=Causality.parameter, variability=Variability.tunable))

    def _params(self) -> ControllerParams:
        values = {name: float(getattr(self, name)) for name, _, _ in _REAL_PARAMETERS}
        return ControllerParams(adapt_ffc=bool(self.adapt_ffc), **values)

    def _publish(self, u: tuple, *, commit: bool) -> str | None:
        """Set the outputs of the sample with inputs ``u``; return a reason when refused."""
        iq_c, x_ref, e_x = self._model.step(*u, commit=commit)
        if not math.isfinite(iq_c):
            return f"output iq_c is not finite ({iq_c!r})"
        self.iq_c, self.x_ref, self.e_x = iq_c, x_ref, e_x
        return None
