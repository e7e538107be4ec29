"""pythonfmu slave ``LpmsmTwoMassPlant``: the LPMSM drive with its load on a spring (a plant with a resonance).

A drop-in replacement for ``LpmsmPlant``: the same inputs (``iq_ref``, ``f_load``), outputs
(``x``, ``v``, ``iq``, ``f_e``) and parameters, with the same names, units and meaning; ``M``
is the total mass, ``x`` and ``v`` are measured on the motor (the encoder is on the mover).
Extra: the outputs ``x_load``, ``v_load``, and the parameters ``load_fraction``, ``k``, ``c``.
This module only declares the variables and calls the pure model :mod:`lpmsm_two_mass_model`.

Status policy as in ``LpmsmPlant``: ``do_step`` never lets an exception escape; invalid
parameters, non-finite inputs, a communication point off the FMU's clock, a step that is not a
whole number of 1/f_ci ticks and any exception are logged and give fmi2Discard with the state
unchanged; a fixed parameter set after initialization is refused (``GuardedSlave``).
"""
from __future__ import annotations

import math

from pythonfmu import Boolean, DefaultExperiment, Fmi2Causality, Fmi2Initial, Fmi2Variability, Integer, Real
from pythonfmu.enums import Fmi2Status

import lpmsm_two_mass_model as model
import lpmsm_two_mass_slave as slave  # fmus/lpmsm_slave_common.py, shipped under this FMU's own name

_PAR, _TUN, _FIX = Fmi2Causality.parameter, Fmi2Variability.tunable, Fmi2Variability.fixed

#: Parameters of the drive (as in LpmsmPlant) that a scenario may change while running.
TUNABLE = ("M", "D", "Kt", "i_max")
#: Parameters of the coupling, tunable too.
COUPLING = ("load_fraction", "k", "c")
#: Parameters fixed after initialization.
FIXED = ("R", "L", "Ke", "Kp", "Ki", "u_max")

_DESCRIPTIONS = {
    "M": "Total moving mass m1 + m2 [kg] (eq. 1; paper 4.55 kg). Tunable",
    "D": "Viscous damping of the motor [kg/s] (eq. 1; paper 56.875 kg/s). Tunable",
    "Kt": "Force constant [N/A] (eq. 1; paper 35.44 N/A). Tunable",
    "i_max": "Current-command limit [A], symmetric clamp of iq_ref (inverter peak 7.5 A). Tunable",
    "load_fraction": "Share of M on the spring, m2/M [1], in (0, 1) (default 2/3). Tunable",
    "k": "Spring stiffness between motor and load [N/m] (default 2e5). Tunable",
    "c": "Damping of the coupling [N s/m] (default 300: damping ratio 0.19 at M = 13.65 kg). Tunable",
    "R": "q-axis winding resistance [ohm] (as LpmsmPlant)",
    "L": "q-axis inductance [H] (as LpmsmPlant)",
    "Ke": "Back-EMF constant [V/(m/s)] (as LpmsmPlant)",
    "Kp": "Proportional gain of the current PI G_ci [V/A] (paper 10)",
    "Ki": "Integral gain of the current PI G_ci [V/(A s)] (paper 21276.6)",
    "u_max": "q-axis inverter voltage limit [V] (as LpmsmPlant)",
}


class LpmsmTwoMassPlant(slave.GuardedSlave):
    """LPMSM drive whose mover carries its load through a spring, with the 30 kHz PI current loop of LpmsmPlant."""

    author = "lpmsm-cosim developers"
    description = ("Two-mass variant of the LPMSM plant of Su & Liaw (IEEE TPEL 2006): motor mover and load "
                   "coupled by a damped spring, encoder on the motor, the same inverter PI current loop "
                   "(30 kHz) and interface as LpmsmPlant. SI units.")
    version = "0.1.0"
    license = "MIT"
    default_experiment = DefaultExperiment(start_time=0.0, stop_time=0.3, step_size=1e-3)

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        defaults = model.TwoMassParameters()
        self.iq_ref = 0.0
        self.f_load = 0.0
        self.x = self.v = self.iq = self.f_e = 0.0
        self.x_load = self.v_load = 0.0
        self.x_true = self.v_true = self.u_q = self.f_spring = 0.0
        for name in TUNABLE + FIXED:
            setattr(self, name, float(getattr(defaults.drive, name)))
        for name in COUPLING:
            setattr(self, name, float(getattr(defaults, name)))
        self.f_ci = defaults.drive.f_ci
        self.ideal_current_loop = False
        self.quantize = False
        self.x_resolution = 1e-6
        self.sigma_x = 0.0
        self.sigma_v = 0.0
        self.noise_seed = 0
        self._state = model.TwoMassState()
        self._disc: model.TwoMassDiscretization | None = None
        self._t0 = 0.0
        self._failure = ""
        self._sensor = (False, 1e-6, 0.0, 0.0, 0)
        self._step_h = None   # the last communication step [s] and its whole ticks
        self._step_n = None

        reg = self.register_variable
        reg(Real("iq_ref", causality=Fmi2Causality.input, variability=Fmi2Variability.continuous,
                 description="q-axis current command [A]; clamped to +-i_max"))
        reg(Real("f_load", causality=Fmi2Causality.input, variability=Fmi2Variability.continuous,
                 description="Load force on the load mass [N], positive opposes motion"))
        out = dict(causality=Fmi2Causality.output, variability=Fmi2Variability.continuous,
                   initial=Fmi2Initial.exact)
        reg(Real("x", description="Encoder position of the motor [m]; rounded to x_resolution when quantize "
                                  "is on, plus noise of std sigma_x", **out))
        reg(Real("v", description="Motor velocity [m/s], plus noise of std sigma_v", **out))
        reg(Real("iq", description="Actual q-axis current [A] (ideal loop: the limited command)", **out))
        reg(Real("f_e", description="Electromagnetic force Kt*iq [N]", **out))
        reg(Real("x_load", description="Load position [m] (true, no sensor)", **out))
        reg(Real("v_load", description="Load velocity [m/s] (true, no sensor)", **out))
        loc = dict(causality=Fmi2Causality.local, variability=Fmi2Variability.continuous,
                   initial=Fmi2Initial.exact)
        reg(Real("x_true", description="Motor position without quantization or noise [m]", **loc))
        reg(Real("v_true", description="Motor velocity without noise [m/s]", **loc))
        reg(Real("u_q", description="q-axis inverter voltage held since the last 30 kHz tick [V]", **loc))
        reg(Real("f_spring", description="Force of the coupling on the load, k (x - x_load) + c (v - v_load) [N]",
                 **loc))
        for name in TUNABLE + COUPLING:
            reg(Real(name, causality=_PAR, variability=_TUN, description=_DESCRIPTIONS[name]))
        for name in FIXED:
            reg(Real(name, causality=_PAR, variability=_FIX, description=_DESCRIPTIONS[name]))
        reg(Integer("f_ci", causality=_PAR, variability=_FIX,
                    description="Current-controller sample rate [Hz] (paper 30 kHz); steps are whole 1/f_ci"))
        reg(Boolean("ideal_current_loop", causality=_PAR, variability=_FIX,
                    description="If true, iq equals the limited command at once (no electrical model)"))
        reg(Boolean("quantize", causality=_PAR, variability=_FIX,
                    description="If true, x is rounded to the encoder resolution x_resolution"))
        reg(Real("x_resolution", causality=_PAR, variability=_FIX,
                 description="Encoder resolution [m] (paper 1 um)"))
        reg(Real("sigma_x", causality=_PAR, variability=_FIX,
                 description="Std of the Gaussian noise added to x before quantization [m]; 0 = off"))
        reg(Real("sigma_v", causality=_PAR, variability=_FIX,
                 description="Std of the Gaussian noise added to v [m/s]; 0 = off"))
        reg(Integer("noise_seed", causality=_PAR, variability=_FIX,
                    description="Seed of the measurement noise; the noise at an instant depends only on "
                                "(seed, time)"))

    def to_xml(self, model_options=None):
        """Model description: no direct feedthrough (``dependencies=""``) and the step rule, whole 1/f_ci ticks.

        The rule is the vendor annotation ``<Tool name="lpmsm-cosim"><CommunicationStep
        multipleOf="1/30000"/>`` that lpmsm's wiring checks (no ``parameter``: ``f_ci`` is a rate).
        """
        from xml.etree.ElementTree import Element, SubElement

        root = super().to_xml({} if model_options is None else model_options)
        for unknown in root.iterfind("ModelStructure/Outputs/Unknown"):
            unknown.set("dependencies", "")
        annotations = Element("VendorAnnotations")
        tool = SubElement(annotations, "Tool", name=slave.STEP_ANNOTATION_TOOL)
        SubElement(tool, "CommunicationStep", multipleOf=f"1/{int(self.f_ci)}")
        children = list(root)
        root.insert(children.index(root.find("ModelVariables")), annotations)
        return root

    # -- helpers ---------------------------------------------------------------
    def _parameters(self) -> model.TwoMassParameters:
        drive = model.PlantParameters(**{n: float(getattr(self, n)) for n in TUNABLE + FIXED},
                                      f_ci=int(self.f_ci), ideal_current_loop=bool(self.ideal_current_loop))
        return model.TwoMassParameters(drive=drive, **{n: float(getattr(self, n)) for n in COUPLING})

    def _refresh(self) -> model.TwoMassDiscretization:
        if self._disc is None or self._tunables_changed():
            self._disc = model.discretize(self._parameters())
            self._tunables_applied()
        return self._disc

    def _publish(self) -> None:
        s = self._state
        quantize, resolution, sigma_x, sigma_v, seed = self._sensor
        if quantize or sigma_x > 0.0 or sigma_v > 0.0:
            self.x, self.v = model.measured_outputs(s, quantize=quantize, resolution=resolution,
                                                    sigma_x=sigma_x, sigma_v=sigma_v, seed=seed)
        else:
            self.x, self.v = s.x, s.v
        self.x_true, self.v_true, self.u_q = s.x, s.v, s.u
        self.x_load, self.v_load = s.x_load, s.v_load
        self.iq = s.i
        self.f_e = self.Kt * s.i
        self.f_spring = model.spring_force(s, self._disc.params)

    def _refuse(self, reason: str, status: Fmi2Status = Fmi2Status.discard) -> bool:
        category = "logStatusError" if status == Fmi2Status.error else "logStatusDiscard"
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
            self._sensor = (bool(self.quantize), float(self.x_resolution), float(self.sigma_x),
                            float(self.sigma_v), int(self.noise_seed))
            self._publish()
        except Exception as exc:  # reported at the first do_step: a raise here would be fmi2Fatal
            self._failure = f"initialization failed: {type(exc).__name__}: {exc}"
            self.log(f"{self.instance_name}: {self._failure}", Fmi2Status.error, "logStatusError")

    def do_step(self, current_time, step_size):
        try:
            if self._failure:
                return self._refuse(self._failure, Fmi2Status.error)
            if self._parameters_pending():
                reason = self._fixed_change()
                if reason is not None:
                    return self._refuse(f"{reason} (at t={current_time!r} s)", Fmi2Status.error)
                d = self._refresh()
                self._parameters_checked()
            else:
                d = self._disc
            s = self._state
            f_ci = d.params.drive.f_ci
            own = self._t0 + s.tick / f_ci
            if abs(current_time - own) * f_ci > 1e-3:
                return self._refuse(
                    f"communication point t={current_time!r} s does not continue the plant's time "
                    f"{own!r} s (FMI requires t_(n+1) = t_n + h_n)")
            if step_size != self._step_h:
                n = model.whole_ticks(step_size, f_ci)
                if n is None:
                    return self._refuse(f"communication step {step_size!r} s at t={current_time!r} s is not a "
                                        f"whole number of current-loop ticks 1/{f_ci} s")
                self._step_h, self._step_n = step_size, n
            iq_ref, f_load = self.iq_ref, self.f_load
            if not (math.isfinite(iq_ref) and math.isfinite(f_load)):
                return self._refuse(
                    f"non-finite input at t={current_time!r} s: iq_ref={iq_ref!r} A, f_load={f_load!r} N")
            model.step_ticks(s, d, iq_ref, f_load, self._step_n)
            self._publish()
            return True
        except Exception as exc:
            return self._refuse(f"do_step(t={current_time!r}, h={step_size!r}) failed: "
                                f"{type(exc).__name__}: {exc}", Fmi2Status.error)
