"""pythonfmu slave ``LpmsmPlant``: the LPMSM drive's plant with its inverter current loop.

This module only declares the FMI variables and calls the pure model
:mod:`lpmsm_plant_model` (shipped beside it in the FMU).  Every variable's
description carries its unit; ``documentation/index.html`` describes them all.

Status policy: ``do_step`` never lets a Python exception escape (that would be
fmi2Fatal).  A fixed parameter set after initialization is refused at every step
until set back (the rule of ``GuardedSlave`` in ``lpmsm_plant_slave``, this FMU's
copy of ``fmus/lpmsm_slave_common.py``; fixed or tunable is each variable's
declared variability).  Invalid parameters, non-finite inputs, a communication point that
does not continue the FMU's own clock and any unexpected exception are logged
(category ``logStatusError`` or ``logStatusDiscard``, with the reason) and the
step returns fmi2Discard; these checks run before the state changes, so a
refused step leaves the plant where it was.
"""
from __future__ import annotations

import math

try:  # inside a package: the FMI 3.0 build (lpmsm_plant3_fmu.py), or the project's lpmsm.fmus.plant
    from . import lpmsm_plant_model as model
    from .. import lpmsm_slave_common as slave
except ImportError:  # an FMI 2.0 FMU: top-level modules named after this one's own shipped name
    import importlib

    # lpmsm_plant_fmu -> lpmsm_plant_model, lpmsm_plant_slave (fmus/lpmsm_slave_common.py) in LpmsmPlant;
    # LpmsmDqPlant ships this script as lpmsm_dq_rigid_fmu beside lpmsm_dq_rigid_model, lpmsm_dq_rigid_slave,
    # LpmsmTwoMassPlant as lpmsm_two_mass_rigid_fmu beside lpmsm_two_mass_rigid_model, lpmsm_two_mass_rigid_slave
    _PREFIX = __name__.removesuffix("_fmu")
    model = importlib.import_module(_PREFIX + "_model")
    slave = importlib.import_module(_PREFIX + "_slave")

# FMI 2.0 or 3.0 (pythonfmu or pythonfmu3), as the slave module imported them (slave.FMI_VERSION)
Boolean, DefaultExperiment, Integer, Real = slave.Boolean, slave.DefaultExperiment, slave.Integer, slave.Real
Causality, Initial, Variability, Status = slave.Causality, slave.Initial, slave.Variability, slave.Status

_PAR, _TUN, _FIX = Causality.parameter, Variability.tunable, Variability.fixed

#: Parameters that a scenario may change while running (variability tunable).
TUNABLE = ("M", "D", "Kt", "i_max")
#: Parameters fixed after initialization.
FIXED = ("R", "L", "Ke", "Kp", "Ki", "u_max")

#: Real outputs and locals (continuous, initial exact), in registration order.
OUTPUTS = ("x", "v", "iq", "f_e")
LOCALS = ("x_true", "v_true", "u_q")

_DESCRIPTIONS = {
    "iq_ref": "q-axis current command [A]; clamped to +-i_max",
    "f_load": "Load force [N], positive opposes motion (eq. 1)",
    "x": "Encoder position [m]; rounded to x_resolution when quantize is on, plus noise of std sigma_x",
    "v": "Velocity [m/s], plus noise of std sigma_v",
    "iq": "Actual q-axis current [A] (ideal loop: the limited command)",
    "f_e": "Electromagnetic force Kt*iq [N]",
    "x_true": "Position without quantization or noise [m]",
    "v_true": "Velocity without noise [m/s]",
    "u_q": "q-axis inverter voltage held since the last 30 kHz tick [V]",
    "M": "Moving mass [kg] (eq. 1; paper 4.55 kg). Tunable: may change during a run",
    "D": "Viscous damping [kg/s] (eq. 1; paper 56.875 kg/s). Tunable",
    "Kt": "Force constant [N/A] (eq. 1; paper 35.44 N/A). Tunable",
    "i_max": "Current-command limit [A], symmetric clamp of iq_ref (inverter peak 7.5 A). Tunable",
    "R": "q-axis winding resistance [ohm] (chosen: L*Ki/Kp, so the PI zero cancels the pole R/L)",
    "L": "q-axis inductance [H] (chosen: 2 mH, current-loop bandwidth Kp/L = 5000 rad/s)",
    "Ke": "Back-EMF constant [V/(m/s)] (chosen: 2/3 Kt, amplitude-invariant dq frame)",
    "Kp": "Proportional gain of the current PI G_ci [V/A] (paper 10)",
    "Ki": "Integral gain of the current PI G_ci [V/(A s)] (paper 21276.6)",
    "u_max": "q-axis inverter voltage limit [V] (chosen: 150 V = 260 V DC link / sqrt(3))",
    "f_ci": "Current-controller sample rate [Hz] (paper 30 kHz)",
    "x_resolution": "Encoder resolution [m] (paper 1 um: 1 cm per 10000 counts)",
}


class LpmsmPlant(slave.GuardedSlave):
    """LPMSM positioning plant, eq. (1), with the 30 kHz PI current loop of its inverter.

    A subclass with another model (``LpmsmDqPlant``, ``LpmsmTwoMassPlant``) sets :attr:`TUNABLE`,
    :attr:`FIXED`, :attr:`DESCRIPTIONS` (and may extend :attr:`OUTPUTS`, :attr:`LOCALS` or set
    :attr:`WHOLE_TICKS`) and overrides :meth:`_defaults`, :meth:`_new_state`, :meth:`_parameters`,
    :meth:`_discretize`, :meth:`_advance` and :meth:`_publish`; the FMI guard, the clock and the
    sensors stay here.
    """

    #: Real parameters (tunable, fixed), outputs and locals, each registered with its description.
    TUNABLE, FIXED, OUTPUTS, LOCALS, DESCRIPTIONS = TUNABLE, FIXED, OUTPUTS, LOCALS, _DESCRIPTIONS
    #: If true, a communication step that is not a whole number of 1/f_ci ticks is refused.
    WHOLE_TICKS = False

    author = "lpmsm-cosim developers"
    description = ("LPMSM plant of Su & Liaw (IEEE TPEL 2006): mechanics of eq. (1) integrated exactly, "
                   "inverter PI current loop G_ci(s) = 10 + 21276.6/s sampled at 30 kHz on an R-L q-axis "
                   "circuit, current limit, 1 um encoder quantization, optional seeded measurement noise. "
                   "SI units.")
    version = "0.1.0"
    license = "MIT"
    default_experiment = DefaultExperiment(start_time=0.0, stop_time=0.3, step_size=1e-3)

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        for name in ("iq_ref", "f_load", *self.OUTPUTS, *self.LOCALS):
            setattr(self, name, 0.0)
        for name, value in self._defaults().items():
            setattr(self, name, value)
        self.f_ci = model.PlantParameters().f_ci
        self.ideal_current_loop = False
        self.quantize = False
        self.x_resolution = 1e-6
        self.sigma_x = 0.0
        self.sigma_v = 0.0
        self.noise_seed = 0
        self._state = self._new_state()
        self._disc: model.Discretization | None = None
        self._t0 = 0.0
        self._failure = ""
        self._sensor = (False, 1e-6, 0.0, 0.0, 0)  # (quantize, x_resolution, sigma_x, sigma_v, noise_seed)
        self._step_h = None  # the last communication step [s], its length in ticks, and the whole ticks (or 0)
        self._step_ticks = 0.0
        self._step_whole = 0

        reg, text = self.register_variable, self.DESCRIPTIONS
        for name in ("iq_ref", "f_load"):
            reg(Real(name, causality=Causality.input, variability=Variability.continuous, description=text[name]))
        for names, causality in ((self.OUTPUTS, Causality.output), (self.LOCALS, Causality.local)):
            for name in names:
                reg(Real(name, causality=causality, variability=Variability.continuous, initial=Initial.exact,
                         description=text[name]))
        for names, variability in ((self.TUNABLE, _TUN), (self.FIXED, _FIX)):
            for name in names:
                reg(Real(name, causality=_PAR, variability=variability, description=text[name]))
        reg(Integer("f_ci", causality=_PAR, variability=_FIX, description=text["f_ci"]))
        reg(Boolean("ideal_current_loop", causality=_PAR, variability=_FIX,
                    description="If true, iq equals the limited command at once (no electrical model)"))
        reg(Boolean("quantize", causality=_PAR, variability=_FIX,
                    description="If true, x is rounded to the encoder resolution x_resolution"))
        reg(Real("x_resolution", causality=_PAR, variability=_FIX, description=text["x_resolution"]))
        reg(Real("sigma_x", causality=_PAR, variability=_FIX,
                 description="Std of the Gaussian noise added to x before quantization [m]; 0 = off"))
        reg(Real("sigma_v", causality=_PAR, variability=_FIX,
                 description="Std of the Gaussian noise added to v [m/s]; 0 = off"))
        reg(Integer("noise_seed", causality=_PAR, variability=_FIX,
                    description="Seed of the measurement noise; the noise at an instant depends only on "
                                "(seed, time)"))

    def to_xml(self, model_options=None):
        """Model description, with ``dependencies=""`` on every output: no direct feedthrough.

        The outputs at the end of a step depend on the inputs held during the step,
        not on the inputs at the communication point, so a master need not step
        the plant after its sources within a communication point (pythonfmu would
        otherwise declare nothing, which FMI reads as "depends on every input").
        """
        root = super().to_xml({} if model_options is None else model_options)
        slave.declare_no_feedthrough(root)
        return root

    # -- the model (a subclass's own) ----------------------------------------------
    def _defaults(self) -> dict[str, float]:
        """Default values of the rigid plant's Real parameters (a subclass adds or replaces its own)."""
        defaults = model.PlantParameters()
        return {name: float(getattr(defaults, name)) for name in TUNABLE + FIXED}

    def _new_state(self) -> model.PlantState:
        return model.PlantState()

    def _parameters(self) -> model.PlantParameters:
        values = {n: float(getattr(self, n)) for n in TUNABLE + FIXED}
        return model.PlantParameters(**values, f_ci=int(self.f_ci),
                                     ideal_current_loop=bool(self.ideal_current_loop))

    def _discretize(self, params):
        return model.discretize(params)

    def _advance(self, s, d, iq_ref: float, f_load: float) -> None:
        """Advance the state over the communication step whose ticks :meth:`do_step` has set."""
        if self._step_whole and s.frac == 0.0:  # whole ticks from a tick boundary: what advance runs
            model.step_ticks(s, d, iq_ref, f_load, self._step_whole)
        else:
            model.advance(s, d, iq_ref, f_load, self._step_ticks)

    # -- helpers ---------------------------------------------------------------
    def _refresh(self):
        """Rebuild the discrete matrices when a tunable parameter changed (fixed ones are refused before)."""
        if self._disc is None or self._tunables_changed():
            self._disc = self._discretize(self._parameters())
            self._tunables_applied()
        return self._disc

    def _publish(self) -> None:
        s = self._state
        quantize, resolution, sigma_x, sigma_v, seed = self._sensor
        if quantize or sigma_x > 0.0 or sigma_v > 0.0:
            self.x, self.v = model.measured_outputs(s, quantize=quantize, resolution=resolution,
                                                    sigma_x=sigma_x, sigma_v=sigma_v, seed=seed)
        else:  # what measured_outputs returns without noise and quantization
            self.x, self.v = s.x, s.v
        self.x_true, self.v_true, self.u_q = s.x, s.v, s.u
        self.iq = s.i
        self.f_e = self.Kt * s.i

    def _refuse(self, reason: str, status: Status = Status.discard) -> bool:
        category = "logStatusError" if status == Status.error else "logStatusDiscard"
        self.log(f"{self.instance_name}: {reason}", status, category)
        return False

    # -- FMI callbacks -----------------------------------------------------------
    def setup_experiment(self, start_time, stop_time=None, tolerance=None):
        self._t0 = float(start_time)

    def exit_initialization_mode(self):
        try:
            self._failure = ""
            self._freeze_parameters()
            self._parameters_checked()
            self._step_h = None
            self._disc = None
            self._refresh()
            if self.x_resolution <= 0.0 or not math.isfinite(self.x_resolution):
                raise model.PlantParameterError(f"x_resolution={self.x_resolution!r} (expected > 0 m)")
            if ((self.sigma_x < 0.0 or self.sigma_v < 0.0)
                    or not (math.isfinite(self.sigma_x) and math.isfinite(self.sigma_v))):
                raise model.PlantParameterError(
                    f"sigma_x={self.sigma_x!r}, sigma_v={self.sigma_v!r} (expected finite, >= 0)")
            # fixed parameters: a change after initialization is refused before _publish runs
            self._sensor = (bool(self.quantize), float(self.x_resolution), float(self.sigma_x),
                            float(self.sigma_v), int(self.noise_seed))
            self._publish()
        except Exception as exc:  # reported at the first do_step: a raise here would be fmi2Fatal
            self._failure = f"initialization failed: {type(exc).__name__}: {exc}"
            self.log(f"{self.instance_name}: {self._failure}", Status.error, "logStatusError")

    def do_step(self, current_time, step_size):
        try:
            if self._failure:
                return self._refuse(self._failure, Status.error)
            if self._parameters_pending():
                reason = self._fixed_change()
                if reason is not None:
                    return self._refuse(f"{reason} (at t={current_time!r} s)", Status.error)
                d = self._refresh()
                self._parameters_checked()
            else:
                d = self._disc
            s = self._state
            f_ci = d.params.f_ci
            own = self._t0 + (s.tick + s.frac) / f_ci
            if abs(current_time - own) * f_ci > 1e-3:
                return self._refuse(
                    f"communication point t={current_time!r} s does not continue the plant's time "
                    f"{own!r} s (FMI requires t_(n+1) = t_n + h_n)")
            if not (0.0 < step_size < math.inf):
                return self._refuse(f"communication step {step_size!r} s (expected finite and > 0)")
            iq_ref, f_load = self.iq_ref, self.f_load
            if not (math.isfinite(iq_ref) and math.isfinite(f_load)):
                return self._refuse(
                    f"non-finite input at t={current_time!r} s: iq_ref={iq_ref!r} A, f_load={f_load!r} N")
            if step_size != self._step_h:  # a new step length: its ticks, once
                ticks = model.ticks_in(step_size, f_ci)
                whole = int(ticks) if math.isfinite(ticks) and ticks >= 1.0 and ticks == int(ticks) else 0
                if self.WHOLE_TICKS and not whole:
                    return self._refuse(f"communication step {step_size!r} s at t={current_time!r} s is not a "
                                        f"whole number of current-loop ticks 1/{f_ci} s")
                self._step_h, self._step_ticks, self._step_whole = step_size, ticks, whole
            self._advance(s, d, iq_ref, f_load)
            self._publish()
            return True
        except Exception as exc:
            return self._refuse(f"do_step(t={current_time!r}, h={step_size!r}) failed: "
                                f"{type(exc).__name__}: {exc}", Status.error)
