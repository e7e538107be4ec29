"""pythonfmu slave ``TwoDofController``: the paper's discrete 2-DOF position controller.

This script only declares the FMI variables and calls the pure model in
``lpmsm_controller_model`` (shipped beside it, together with ``lpmsm_design``).

Timing contract: ``do_step(t, h)`` samples the inputs set before the call,
computes that sample's outputs and holds them over ``[t, t+h]``; with a
Gauss-Seidel master (controller -> observer -> plant) there is no extra delay.
After ``exit_initialization_mode`` the outputs already hold the first sample's
values for the initial inputs (a preview that does not advance the state).
``h`` must equal the parameter ``Ts`` (relative tolerance 1e-6): the filters
are discretized for ``Ts``, a different step is refused with a logged reason
and fmi2Discard rather than silently re-discretized.
"""
from __future__ import annotations

import math
from operator import attrgetter

from pythonfmu import Boolean, DefaultExperiment, Fmi2Causality, Fmi2Initial, Fmi2Slave, \
    Fmi2Variability, Real
from pythonfmu.enums import Fmi2Status

from lpmsm_controller_model import ControllerParams
from lpmsm_controller_model import TwoDofController as ControllerModel

_STEP_RTOL = 1e-6

#: (name, description, variability) of every Real parameter, in ControllerParams' units.
_REAL_PARAMETERS = (
    ("Kvp", "P velocity gain [A/V] (eq. 5; paper 2.407)", Fmi2Variability.tunable),
    ("mu_dr", "repeated pole of the reference model G_dr = (mu_dr/(s+mu_dr))^2 [rad/s] (eq. 7, 10)",
     Fmi2Variability.fixed),
    ("Kpp", "proportional gain of the position PI G_pc = Kpp + Kpi/s [V/V] (eq. 31)", Fmi2Variability.tunable),
    ("Kpi", "integral gain of the position PI G_pc [1/s] (eq. 31)", Fmi2Variability.tunable),
    ("M", "nominal moving mass used by the feedforward G_fc [kg] (eq. 11)", Fmi2Variability.tunable),
    ("D", "nominal viscous damping used by the feedforward G_fc [kg/s] (eq. 11)", Fmi2Variability.tunable),
    ("Kt", "force constant [N/A]", Fmi2Variability.tunable),
    ("Kx", "position sensing factor [V/m] (1 cm = 1 V)", Fmi2Variability.tunable),
    ("Kv", "velocity sensing factor after Kx [s] (sensed velocity Kx*Kv*v volts)", Fmi2Variability.tunable),
    ("Ts", "sample period [s]; must equal the communication step", Fmi2Variability.fixed),
    ("w", "robust compensation weight w of w(s) = w/(1+tau s) [1], used by the adapted feedforward (eq. 36-37)",
     Fmi2Variability.tunable),
)

#: Current values of every parameter, compared each step with those last applied to notice a parameter
#: set during the run.  (Custom setter closures on the pythonfmu variables were tried first: with them the
#: host interpreter crashed at exit in about half the runs when started without its site module.)
_params_now = attrgetter(*(name for name, _, _ in _REAL_PARAMETERS), "adapt_ffc")


class TwoDofController(Fmi2Slave):
    """Discrete 2-DOF position controller: reference model, realizable feedforward, position PI, velocity P."""

    author = "lpmsm-cosim project"
    version = "1.0.0"
    description = ("Su & Liaw (2006) 2-DOF position controller: reference model G_dr, adapted realizable "
                   "feedforward G_fc (eq. 11, 36-37), position PI G_pc and P velocity controller, Tustin at Ts. "
                   "SI units; volts only at the sensors (Kx, Kv).")
    default_experiment = DefaultExperiment(start_time=0.0, stop_time=0.5, step_size=1e-3)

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
        self._model = None
        self._applied = None  # parameter values the model was built or retuned with
        self._error = None

        inp = dict(causality=Fmi2Causality.input, variability=Fmi2Variability.continuous)
        self.register_variable(Real("x_cmd", description="position command [m]", **inp))
        self.register_variable(Real("x", description="measured position [m]", **inp))
        self.register_variable(Real("v", description="measured velocity [m/s]", **inp))
        self.register_variable(Real("dM_hat", description="identified mass change [kg] (adapted feedforward)", **inp))
        self.register_variable(Real("dD_hat", description="identified damping change [kg/s] (adapted feedforward)",
                                    **inp))
        out = dict(causality=Fmi2Causality.output, variability=Fmi2Variability.discrete, initial=Fmi2Initial.exact)
        self.register_variable(Real("iq_c", description="2-DOF q-axis current command [A] "
                                    "(feedforward + position PI + velocity P), held over the step", **out))
        self.register_variable(Real("x_ref", description="reference-model output G_dr(x_cmd) [m]", **out))
        self.register_variable(Real("e_x", description="tracking error x_ref - x [m]", **out))
        for name, text, variability in _REAL_PARAMETERS:
            self.register_variable(Real(name, description=text, causality=Fmi2Causality.parameter,
                                        variability=variability))
        self.register_variable(Boolean(
            "adapt_ffc", description="adapt the feedforward: M_eq = M + (1-w) dM_hat, D_eq = D + (1-w) dD_hat "
            "(eq. 36-37)", causality=Fmi2Causality.parameter, variability=Fmi2Variability.tunable))

    def _params(self) -> ControllerParams:
        values = {name: float(getattr(self, name)) for name, _, _ in _REAL_PARAMETERS}
        return ControllerParams(adapt_ffc=bool(self.adapt_ffc), **values)

    def _fail(self, reason: str) -> bool:
        self.log(f"TwoDofController: {reason}", Fmi2Status.error)
        return False

    def exit_initialization_mode(self):
        try:
            self._model = ControllerModel(self._params())
            self._applied = _params_now(self)
            self._error = None
            self._publish(commit=False)
        except Exception as exc:  # reported here and again on every do_step (pythonfmu cannot return an error)
            self._error = f"initialization failed: {exc}"
            self._fail(self._error)

    def _publish(self, *, commit: bool) -> str | None:
        """Compute the current sample's outputs from the inputs; return a reason when refused."""
        u = (self.x_cmd, self.x, self.v, self.dM_hat, self.dD_hat)
        for name, value in zip(("x_cmd", "x", "v", "dM_hat", "dD_hat"), u):
            if not math.isfinite(value):
                return f"input {name} is not finite ({value!r})"
        iq_c, x_ref, e_x = self._model.step(*u, commit=commit)
        if not math.isfinite(iq_c):
            return f"output iq_c is not finite ({iq_c!r})"
        self.iq_c, self.x_ref, self.e_x = iq_c, x_ref, e_x
        return None

    def do_step(self, current_time, step_size):
        try:
            if self._error is not None:
                return self._fail(self._error)
            Ts = self._model.params.Ts
            if abs(step_size - Ts) > _STEP_RTOL * Ts:
                return self._fail(f"communication step {step_size!r} s at t={current_time!r} s differs from "
                                  f"the sample period Ts={Ts!r} s the filters are discretized for")
            if _params_now(self) != self._applied:  # a parameter was set since the last step
                self._model.retune(self._params())
                self._applied = _params_now(self)
            reason = self._publish(commit=True)
            if reason is not None:
                return self._fail(f"{reason} at t={current_time!r} s")
            return True
        except Exception as exc:
            return self._fail(f"{type(exc).__name__}: {exc} at t={current_time!r} s")

