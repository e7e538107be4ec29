"""pythonfmu slave ``LpmsmDqPlant``: the LPMSM drive in the dq frame, with inverter, cogging and friction.

A drop-in replacement for ``LpmsmPlant`` (its subclass: the same inputs ``iq_ref``, ``f_load``, outputs
``x``, ``v``, ``iq``, ``f_e``, the FMI guard, the clock that takes any step, the encoder and noise), on
the model :mod:`lpmsm_dq_plant_model`.  Its own: the outputs ``id``, ``f_cog``, ``f_fr`` and the
locals ``u_d``, ``theta_e``, ``i_a``, ``i_b``, ``i_c``; the parameters ``Ld``, ``tau_p``, the friction
and cogging, ``pwm``, ``V_dc``, ``t_dead``.  ``L`` is the q-axis inductance; there is no ``Ke`` (the
back-EMF constant is ``2/3 Kt``, from the same flux linkage as the force).

Status policy as in ``LpmsmPlant``; in addition, with ``pwm`` on, a step that is not a whole number of
current-loop ticks from a tick instant is refused (logged, fmi2Discard, the state unchanged).
"""
from __future__ import annotations

import math

try:  # the project's lpmsm.fmus.plant
    from . import lpmsm_dq_plant_model as model
    from . import lpmsm_plant_fmu as rigid_fmu
except ImportError:  # the FMU: top-level modules (the rigid plant's script shipped as lpmsm_dq_rigid_fmu)
    import lpmsm_dq_plant_model as model
    import lpmsm_dq_rigid_fmu as rigid_fmu

slave = rigid_fmu.slave
Boolean, DefaultExperiment, Integer, Real = slave.Boolean, slave.DefaultExperiment, slave.Integer, slave.Real
Causality, Initial, Variability = slave.Causality, slave.Initial, slave.Variability
_PAR, _TUN, _FIX = Causality.parameter, Variability.tunable, Variability.fixed

#: The stage's own parameters (tunable, like M and D): friction and cogging.
STAGE = ("f_coulomb", "f_static", "cog_amplitude", "cog_phase")
#: The motor's and inverter's parameters (fixed).
MOTOR = ("Ld", "tau_p", "V_dc", "t_dead")

_DESCRIPTIONS = {
    **rigid_fmu.LpmsmPlant.DESCRIPTIONS,
    "R": "Phase winding resistance [ohm] (chosen as in LpmsmPlant: L*Ki/Kp, the PI zero cancels R/L)",
    "L": "q-axis inductance Lq [H] (chosen as in LpmsmPlant: 2 mH)",
    "u_max": "Limit of the PI voltage vector |u_dq| [V] (default V_dc/2, the linear range of ramp comparison)",
    "Ld": "d-axis inductance [H] (default 2 mH = Lq: surface magnets)",
    "tau_p": "Pole pitch [m] (assumed 30 mm); electrical angle pi x / tau_p",
    "V_dc": "DC-link voltage [V] (300 V: 220 V three-phase rectified); PWM legs switch +-V_dc/2",
    "t_dead": "Dead time of the inverter's switches [s] (2 us); PWM only",
    "f_coulomb": "Coulomb friction [N] (assumed 2 N). Tunable",
    "f_static": "Static (break-away) friction [N], >= f_coulomb (assumed 2.5 N). Tunable",
    "cog_amplitude": "Amplitude of the cogging force [N] (assumed 2 N, 0.6 % of the 356 N rated force). Tunable",
    "cog_phase": "Phase of the cogging force at x = 0 [rad]. Tunable",
}


class LpmsmDqPlant(rigid_fmu.LpmsmPlant):
    """LPMSM drive in the dq frame: d and q PI current loops at 30 kHz, average or PWM inverter, cogging, friction."""

    description = ("Detailed LPMSM plant for Su & Liaw (IEEE TPEL 2006): dq-frame motor (R, Ld, Lq, back-EMF and "
                   "thrust from Kt and the pole pitch), d- and q-axis PI current loops G_ci at 30 kHz with "
                   "id* = 0, voltage-limited average inverter or 15 kHz ramp-comparison PWM with dead time, "
                   "cogging, Coulomb and static friction, 1 um encoder. Interface of LpmsmPlant. SI units.")
    TUNABLE = (*rigid_fmu.LpmsmPlant.TUNABLE, *STAGE)
    FIXED = tuple(n for n in rigid_fmu.LpmsmPlant.FIXED if n != "Ke") + MOTOR
    DESCRIPTIONS = _DESCRIPTIONS

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        defaults = model.DqParameters()
        self.cog_harmonic = defaults.cog_harmonic
        self.pwm = False
        self.id = self.f_cog = self.f_fr = 0.0
        self.u_d = self.theta_e = self.i_a = self.i_b = self.i_c = 0.0
        reg = self.register_variable
        out = dict(causality=Causality.output, variability=Variability.continuous, initial=Initial.exact)
        reg(Real("id", description="d-axis current [A] (its command is 0)", **out))
        reg(Real("f_cog", description="Cogging force on the mover [N], +x positive (held over the tick)", **out))
        reg(Real("f_fr", description="Friction force [N], positive against +x (held over the tick)", **out))
        loc = dict(causality=Causality.local, variability=Variability.continuous, initial=Initial.exact)
        reg(Real("u_d", description="d-axis PI voltage of the last tick [V]", **loc))
        reg(Real("theta_e", description="Electrical angle pi x / tau_p [rad]", **loc))
        for phase in "abc":
            reg(Real(f"i_{phase}", description=f"Phase current of phase {phase} [A]", **loc))
        reg(Integer("cog_harmonic", causality=_PAR, variability=_FIX,
                    description="Periods of the cogging force per pole pitch (default 1)"))
        reg(Boolean("pwm", causality=_PAR, variability=_FIX,
                    description="If true, the legs switch on a f_ci/2 (15 kHz) triangular carrier with dead time "
                                "t_dead (steps must then be whole 1/f_ci ticks); else the average inverter"))

    # -- the model -----------------------------------------------------------------
    def _defaults(self) -> dict[str, float]:
        p = model.DqParameters()
        values = {n: float(getattr(p.drive, n)) for n in rigid_fmu.LpmsmPlant.TUNABLE + rigid_fmu.LpmsmPlant.FIXED}
        values.update({n: float(getattr(p, n)) for n in STAGE + MOTOR})
        values["u_max"] = p.V_dc / 2.0
        del values["Ke"]
        return values

    def _new_state(self) -> model.DqState:
        return model.DqState()

    def _parameters(self) -> model.DqParameters:
        drive = {n: float(getattr(self, n)) for n in rigid_fmu.LpmsmPlant.TUNABLE + self.FIXED if n not in MOTOR}
        return model.DqParameters(
            drive=model.dq_drive(**drive, f_ci=int(self.f_ci), ideal_current_loop=bool(self.ideal_current_loop)),
            **{n: float(getattr(self, n)) for n in STAGE + MOTOR},
            cog_harmonic=int(self.cog_harmonic), pwm=bool(self.pwm))

    def _discretize(self, params):
        return model.discretize(params)

    def _advance(self, s, d, iq_ref: float, f_load: float) -> None:
        model.advance(s, d, iq_ref, f_load, self._step_ticks)

    def _publish(self) -> None:
        super()._publish()
        s, d = self._state, self._disc
        p = d.params
        self.f_e = model.thrust(d, s)
        self.id, self.u_d = s.i_d, s.u_d
        self.f_cog = p.cog_amplitude * math.sin(d.cog_k * s.x + p.cog_phase)
        self.f_fr = s.f_fr
        self.theta_e = d.ke * s.x
        self.i_a, self.i_b, self.i_c = model.phase_currents(d, s)
