"""pythonfmu slave ``LpmsmTwoMassPlant``: the LPMSM drive with its load on a spring (a plant with a resonance).

A drop-in replacement for ``LpmsmPlant`` (its subclass: the same inputs ``iq_ref``, ``f_load``, outputs
``x``, ``v``, ``iq``, ``f_e`` and parameters, with the same names, units and meaning, the FMI guard, the
clock, the encoder and noise), on the model :mod:`lpmsm_two_mass_model`.  ``M`` is the total mass, ``x``
and ``v`` are measured on the motor (the encoder is on the mover).  Its own: the outputs ``x_load``,
``v_load``, the local ``f_spring`` and the parameters ``load_fraction``, ``k``, ``c``.

Status policy as in ``LpmsmPlant``; in addition, a step that is not a whole number of 1/f_ci ticks is
refused (logged, fmi2Discard, the state unchanged), the rule its model description declares.
"""
from __future__ import annotations

try:  # the project's lpmsm.fmus.two_mass
    from . import lpmsm_two_mass_model as model
    from ..plant import lpmsm_plant_fmu as rigid_fmu
except ImportError:  # the FMU: top-level modules (the rigid plant's script shipped as lpmsm_two_mass_rigid_fmu)
    import lpmsm_two_mass_model as model
    import lpmsm_two_mass_rigid_fmu as rigid_fmu

slave = rigid_fmu.slave

#: Parameters of the coupling, tunable like the drive's M and D.
COUPLING = ("load_fraction", "k", "c")

_DESCRIPTIONS = {
    **rigid_fmu.LpmsmPlant.DESCRIPTIONS,
    "f_load": "Load force on the load mass [N], positive opposes motion",
    "x": "Encoder position of the motor [m]; rounded to x_resolution when quantize is on, plus noise of std sigma_x",
    "v": "Motor velocity [m/s], plus noise of std sigma_v",
    "x_load": "Load position [m] (true, no sensor)",
    "v_load": "Load velocity [m/s] (true, no sensor)",
    "x_true": "Motor position without quantization or noise [m]",
    "v_true": "Motor velocity without noise [m/s]",
    "f_spring": "Force of the coupling on the load, k (x - x_load) + c (v - v_load) [N]",
    "M": "Total moving mass m1 + m2 [kg] (eq. 1; paper 4.55 kg). Tunable",
    "D": "Viscous damping of the motor [kg/s] (eq. 1; paper 56.875 kg/s). Tunable",
    "load_fraction": "Share of M on the spring, m2/M [1], in (0, 1) (default 2/3). Tunable",
    "k": "Spring stiffness between motor and load [N/m] (default 2e5). Tunable",
    "c": "Damping of the coupling [N s/m] (default 300: damping ratio 0.19 at M = 13.65 kg). Tunable",
    "R": "q-axis winding resistance [ohm] (as LpmsmPlant)",
    "L": "q-axis inductance [H] (as LpmsmPlant)",
    "Ke": "Back-EMF constant [V/(m/s)] (as LpmsmPlant)",
    "u_max": "q-axis inverter voltage limit [V] (as LpmsmPlant)",
    "f_ci": "Current-controller sample rate [Hz] (paper 30 kHz); steps are whole 1/f_ci",
    "x_resolution": "Encoder resolution [m] (paper 1 um)",
}


class LpmsmTwoMassPlant(rigid_fmu.LpmsmPlant):
    """LPMSM drive whose mover carries its load through a spring, with the 30 kHz PI current loop of LpmsmPlant."""

    description = ("Two-mass variant of the LPMSM plant of Su & Liaw (IEEE TPEL 2006): motor mover and load "
                   "coupled by a damped spring, encoder on the motor, the same inverter PI current loop "
                   "(30 kHz) and interface as LpmsmPlant. SI units.")
    TUNABLE = (*rigid_fmu.LpmsmPlant.TUNABLE, *COUPLING)
    OUTPUTS = (*rigid_fmu.LpmsmPlant.OUTPUTS, "x_load", "v_load")
    LOCALS = (*rigid_fmu.LpmsmPlant.LOCALS, "f_spring")
    DESCRIPTIONS = _DESCRIPTIONS
    WHOLE_TICKS = True

    def to_xml(self, model_options=None):
        """Model description: no direct feedthrough (as LpmsmPlant) and the step rule, whole 1/f_ci ticks.

        The rule is the vendor annotation ``<Tool name="lpmsm-cosim"><CommunicationStep
        multipleOf="1/30000"/>`` that lpmsm's wiring checks (no ``parameter``: ``f_ci`` is a rate).
        """
        from xml.etree.ElementTree import Element, SubElement

        root = super().to_xml(model_options)
        annotations = Element("VendorAnnotations")
        tool = SubElement(annotations, "Tool", name=slave.STEP_ANNOTATION_TOOL)
        SubElement(tool, "CommunicationStep", multipleOf=f"1/{int(self.f_ci)}")
        children = list(root)
        root.insert(children.index(root.find("ModelVariables")), annotations)
        return root

    # -- the model -----------------------------------------------------------------
    def _defaults(self) -> dict[str, float]:
        coupling = model.TwoMassParameters()
        return {**super()._defaults(), **{n: float(getattr(coupling, n)) for n in COUPLING}}

    def _new_state(self) -> model.TwoMassState:
        return model.TwoMassState()

    def _parameters(self) -> model.TwoMassParameters:
        return model.TwoMassParameters(drive=super()._parameters(), **{n: float(getattr(self, n)) for n in COUPLING})

    def _discretize(self, params):
        return model.discretize(params)

    def _advance(self, s, d, iq_ref: float, f_load: float) -> None:
        model.step_ticks(s, d, iq_ref, f_load, self._step_whole)   # whole ticks: WHOLE_TICKS refuses the rest

    def _publish(self) -> None:
        super()._publish()
        s = self._state
        self.x_load, self.v_load = s.x_load, s.v_load
        self.f_spring = model.spring_force(s, self._disc.params)
