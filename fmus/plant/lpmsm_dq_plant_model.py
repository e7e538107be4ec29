"""dq-frame LPMSM drive with its inverter, cogging and friction: the pure mathematics of ``LpmsmDqPlant``.

Plain floats per tick; numpy only in the rigid model's discretization that it calls.  Shipped inside the ``LpmsmDqPlant`` FMU as
``lpmsm_dq_plant_model``; the rigid plant's model (``fmus/plant/lpmsm_plant_model.py``) ships beside
it as ``lpmsm_dq_rigid_model`` and is reused, not copied: its parameters, the exact zero-order-hold
matrices of the q-axis circuit with the mechanics, the Tustin gains of ``G_ci``, the splitting of a
step at the tick instants and the encoder model.

Model (SI units; amplitude-invariant dq frame, electrical angle ``theta = pi x / tau_p``)
------------------------------------------------------------------------------------------
.. math::

    L_d \\dot i_d &= u_d - R i_d + \\omega_e L_q i_q, \\qquad \\omega_e = \\pi v / \\tau_p \\\\
    L_q \\dot i_q &= u_q - R i_q - \\omega_e L_d i_d - K_e v, \\qquad K_e = \\omega_e \\lambda / v = 2 K_t / 3 \\\\
    M \\dot v &= K_t i_q + \\tfrac{3}{2} \\tfrac{\\pi}{\\tau_p} (L_d - L_q) i_d i_q
                 + F_{cog}(x) - D v - f_L - F_{fr}, \\qquad \\dot x = v \\\\
    F_{cog}(x) &= A_{cog} \\sin(2 \\pi n_{cog} x / \\tau_p + \\varphi_{cog})

``K_t = 3/2 (pi / tau_p) lambda`` (paper eq. 1), so the flux linkage is ``lambda = 2 K_t tau_p / (3 pi)``.
The d- and q-axis PI current controllers are the paper's ``G_ci`` (Tustin, sampled at ``f_ci``),
``i_d^* = 0``, their output vector limited to ``|u_dq| <= u_max`` (clamping anti-windup per axis).

Integration.  At each tick ``t_k`` the controllers sample and everything that is not linear and
time-invariant is evaluated once and held over ``[t_k, t_k+1)``: the speed voltages, the cogging,
reluctance and friction forces (the "held terms").  The linear rest is propagated exactly with the
rigid plant's ZOH matrices (q-axis with the mechanics) and the exact scalar ZOH of the d axis.  The
error of holding is of the order of one tick of change of the held terms (e.g. ``omega_e`` moves by
``pi a T / tau_p``).  The same held terms serve any piece of the tick, so a communication step
that ends between two ticks gives, at the common instants, the same trajectory to rounding.

Friction (Karnopp-type stick-slip on the tick grid).  ``F_fr`` is chosen per tick: a moving mover
sees ``f_coulomb`` against its velocity unless that would stop it within the tick; a mover at rest
(``v == 0``, or stopped within the tick) stays at rest, exactly, while the force that holds it
there is at most ``f_static``, and breaks away with ``f_coulomb`` against the motion otherwise.  No
chatter at rest: velocity stays exactly 0 and the position exactly constant while stuck.

Inverter.  By default the average model: the phase voltages are the PI's over each tick.  With
``pwm`` the three legs are switched by a triangular carrier at ``f_ci / 2`` (sampled at its peak
and valley, as the paper's 30 kHz PI with 15 kHz PWM), with the switches' dead time
(:mod:`lpmsm_dq_plant_pwm`); such steps must be whole ticks.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from itertools import repeat

try:  # inside the project package
    from . import lpmsm_plant_model as rigid
    from . import lpmsm_dq_plant_pwm as pwm_model
except ImportError:  # inside the FMU: fmus/plant/lpmsm_plant_model.py, shipped under this FMU's own name
    import lpmsm_dq_plant_pwm as pwm_model
    import lpmsm_dq_rigid_model as rigid

__all__ = [
    "PlantParameterError",
    "PlantParameters",
    "DqParameters",
    "DqDiscretization",
    "DqState",
    "dq_drive",
    "discretize",
    "advance",
    "friction_force",
    "thrust",
    "phase_currents",
    "measured_outputs",
]

PlantParameterError = rigid.PlantParameterError
PlantParameters = rigid.PlantParameters
measured_outputs = rigid.measured_outputs

_COS_120, _SIN_120 = -0.5, math.sqrt(3.0) / 2.0


@dataclass(frozen=True, slots=True, kw_only=True)
class DqParameters:
    """Parameters of the dq plant (defaults: docs/fmus.md, "The dq-frame plant").

    Parameters
    ----------
    drive : PlantParameters
        The rigid plant's: ``M``, ``D``, ``Kt``, ``R``, ``L`` (the q-axis inductance ``L_q``),
        ``Kp``, ``Ki``, ``u_max``, ``i_max``, ``f_ci``, ``ideal_current_loop``; its ``Ke`` must be
        ``2/3 Kt`` (:func:`dq_drive` sets it).
    Ld : float
        d-axis inductance [H] (default 2 mH, = ``L_q``: surface magnets).
    tau_p : float
        Pole pitch [m] (assumed 30 mm).
    f_coulomb, f_static : float
        Coulomb and static (break-away) friction [N], ``0 <= f_coulomb <= f_static``.
    cog_amplitude : float
        Amplitude of the cogging force [N]; ``cog_harmonic`` periods per pole pitch, phase ``cog_phase`` [rad].
    pwm : bool
        Switched inverter (carrier at ``f_ci / 2``) instead of the average model.
    V_dc : float
        DC-link voltage [V] (PWM only: each leg switches between +-V_dc/2).
    t_dead : float
        Dead time of the switches [s] (PWM only), ``0 <= t_dead < 1/f_ci``.
    """

    drive: PlantParameters = field(default_factory=lambda: dq_drive())
    Ld: float = 2e-3
    tau_p: float = 0.03
    f_coulomb: float = 2.0
    f_static: float = 2.5
    cog_amplitude: float = 2.0
    cog_harmonic: int = 1
    cog_phase: float = 0.0
    pwm: bool = False
    V_dc: float = 300.0
    t_dead: float = 2e-6

    @property
    def f_ci(self) -> int:
        """Current-controller rate [Hz] (the drive's)."""
        return self.drive.f_ci

    def problems(self) -> list[str]:
        """Every invalid parameter, each as ``name=value (expected ...)``."""
        out = self.drive.problems()
        if not math.isclose(self.drive.Ke, 2.0 / 3.0 * self.drive.Kt, rel_tol=1e-12):
            out.append(f"Ke={self.drive.Ke!r} (expected 2/3 Kt = {2.0 / 3.0 * self.drive.Kt!r}: one flux linkage)")
        for name in ("Ld", "tau_p", "V_dc"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0.0):
                out.append(f"{name}={value!r} (expected a finite number > 0)")
        for name in ("f_coulomb", "f_static", "cog_amplitude", "t_dead"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0.0):
                out.append(f"{name}={value!r} (expected a finite number >= 0)")
        if self.f_static < self.f_coulomb:
            out.append(f"f_static={self.f_static!r} (expected >= f_coulomb={self.f_coulomb!r})")
        if not math.isfinite(self.cog_phase):
            out.append(f"cog_phase={self.cog_phase!r} (expected a finite number)")
        if int(self.cog_harmonic) != self.cog_harmonic or self.cog_harmonic < 1:
            out.append(f"cog_harmonic={self.cog_harmonic!r} (expected an integer >= 1)")
        if self.drive.f_ci > 0 and self.t_dead * self.drive.f_ci >= 1.0:
            out.append(f"t_dead={self.t_dead!r} (expected below one tick, 1/{self.drive.f_ci} s)")
        return out

    #: Raise :class:`PlantParameterError` naming every invalid parameter (the rigid plant's rule, on these problems).
    check = rigid.PlantParameters.check


def dq_drive(**values) -> PlantParameters:
    """The rigid plant's parameters ``values`` with ``Ke = 2/3 Kt`` (the back-EMF of the same flux linkage)."""
    drive = PlantParameters(**values)
    return replace(drive, Ke=2.0 / 3.0 * drive.Kt)


@dataclass(frozen=True, slots=True, kw_only=True)
class DqDiscretization:
    """Per-tick matrices: the rigid plant's :class:`Discretization` of the q axis with the mechanics,
    the d axis's exact scalar ZOH ``id_(k+1) = ad id_k + bd u_d``, and the coefficients of the held terms."""

    params: DqParameters
    q: rigid.Discretization
    ad: float
    bd: float
    ke: float          # electrical angle per metre, pi / tau_p [rad/m]
    rel: float         # reluctance-force coefficient 3/2 (pi/tau_p) (Ld - Lq) [N/A^2]
    cog_k: float       # cogging wavenumber 2 pi n / tau_p [rad/m]
    pwm: pwm_model.PwmTables | None


def _d_axis(R: float, Ld: float, dt: float) -> tuple[float, float]:
    """Exact ZOH of ``Ld di/dt = u - R i`` over ``dt``: ``(a, b)`` with ``i' = a i + b u``."""
    a = math.exp(-R * dt / Ld)
    return a, ((1.0 - a) / R if R > 0.0 else dt / Ld)


def discretize(p: DqParameters) -> DqDiscretization:
    """Check ``p`` and compute the per-tick matrices (the q axis's from the rigid plant's :func:`discretize`)."""
    p.check()
    q = rigid.discretize(p.drive)
    ad, bd = _d_axis(p.drive.R, p.Ld, q.T)
    ke = math.pi / p.tau_p
    tables = None
    if p.pwm and not p.drive.ideal_current_loop:
        tables = pwm_model.tables(p.drive, p.Ld, q.T, V_dc=p.V_dc, t_dead=p.t_dead)
    return DqDiscretization(params=p, q=q, ad=ad, bd=bd, ke=ke, rel=1.5 * ke * (p.Ld - p.drive.L),
                            cog_k=2.0 * math.pi * p.cog_harmonic / p.tau_p, pwm=tables)


class DqState:
    """Mutable plant state.

    Attributes
    ----------
    x, v : float
        Position [m], velocity [m/s].
    i, i_d : float
        q- and d-axis currents [A] (``i`` as in the rigid plant, for its encoder model).
    w, w_d : float
        Integrators of the q and d PI [V].
    u, u_d : float
        PI output voltages of the last tick [V].
    uqe, ude, fl : float
        Held over the current tick: the voltages with the speed voltages [V], the force against
        the motion ``f_L - F_cog - F_rel + F_fr`` [N].
    f_fr : float
        Friction force of the current tick [N], against +x.
    stuck : bool
        The mover is held by static friction over the current tick.
    tick, frac : int, float
        Whole ticks since the start and the fraction of the current one, as in the rigid plant.
    """

    __slots__ = ("x", "v", "i", "i_d", "w", "w_d", "u", "u_d", "uqe", "ude", "fl", "f_fr", "stuck", "tick",
                 "frac")

    def __init__(self) -> None:
        self.x = self.v = self.i = self.i_d = self.w = self.w_d = self.u = self.u_d = 0.0
        self.uqe = self.ude = self.fl = self.f_fr = 0.0
        self.stuck = False
        self.tick = 0
        self.frac = 0.0


def friction_force(v: float, v_free: float, bv: float, f_c: float, f_s: float) -> tuple[float, bool]:
    """Friction force held over one tick (positive against +x) [N], and whether the mover sticks.

    Parameters
    ----------
    v : float
        Velocity at the tick [m/s].
    v_free : float
        Velocity the tick would end with without friction [m/s].
    bv : float
        Change of the end velocity per newton of held force against +x [m/s/N] (< 0).
    f_c, f_s : float
        Coulomb and static friction [N].

    A moving mover keeps ``f_c`` against its velocity if it still moves the same way at the
    tick's end; otherwise (and from rest) the force that ends the tick at rest, ``-v_free / bv``,
    holds it if at most ``f_s``; else it slides with ``f_c`` against its new motion.
    """
    if v != 0.0:
        f = math.copysign(f_c, v)
        if (v_free + bv * f) * v > 0.0:
            return f, False
    need = -v_free / bv
    if abs(need) <= f_s:
        return need, True
    return math.copysign(f_c, need), False


def thrust(d: DqDiscretization, s: DqState) -> float:
    """Electromagnetic force ``Kt iq + 3/2 (pi/tau_p)(Ld - Lq) id iq`` [N]."""
    return d.params.drive.Kt * s.i + d.rel * s.i_d * s.i


def phase_currents(d: DqDiscretization, s: DqState) -> tuple[float, float, float]:
    """Phase currents ``(i_a, i_b, i_c)`` [A] (inverse Park at ``theta = pi x / tau_p``)."""
    theta = d.ke * s.x
    c, sn = math.cos(theta), math.sin(theta)
    a = s.i_d * c - s.i * sn
    rot = s.i_d * sn + s.i * c                 # i_x = Re((i_d + j i_q) e^(j (theta - k))) for k = +-2 pi/3
    return a, _COS_120 * a + _SIN_120 * rot, _COS_120 * a - _SIN_120 * rot


def _run(s: DqState, d: DqDiscretization, ic: float, f_load: float, n: int, mats=None) -> None:
    """Advance ``s`` over ``n`` pieces of ticks, each from a tick instant, with the current loop.

    At each tick the d and q PIs sample and the held terms are set; ``mats`` is ``None`` for
    whole ticks, or ``(phi, gam, ad, bd)`` of one partial piece (then ``n == 1``; not with PWM).
    """
    p = d.params
    q = d.q
    _, tp01, tp02, _, tp11, tp12, _, tp21, tp22 = q.phi
    tg00, tg01, tg10, tg11, tg20, tg21 = q.gam
    if mats is None:
        p01, p02, p11, p12, p21, p22 = tp01, tp02, tp11, tp12, tp21, tp22
        g00, g01, g10, g11, g20, g21 = tg00, tg01, tg10, tg11, tg20, tg21
        ad, bd = d.ad, d.bd
    else:
        phi, gam, ad, bd = mats
        _, p01, p02, _, p11, p12, _, p21, p22 = phi
        g00, g01, g10, g11, g20, g21 = gam
    kp, kiT = q.kp_tustin, q.ki_T
    umax = p.drive.u_max
    umax2 = umax * umax
    ke, rel = d.ke, d.rel
    ked, keq = ke * p.Ld, ke * p.drive.L       # speed voltages per (m/s) and ampere
    cog_a, cog_k, cog_ph, sin = p.cog_amplitude, d.cog_k, p.cog_phase, math.sin
    fc, fs = p.f_coulomb, p.f_static
    fric = fs > 0.0
    bv_fc = tg11 * fc
    whole = mats is None
    tables = d.pwm
    switched = tables is not None
    x, v, iq, idd = s.x, s.v, s.i, s.i_d
    wq, wd = s.w, s.w_d
    ffr, stuck = (s.f_fr, s.stuck) if fric else (0.0, False)
    uq = ud = uqe = ude = fl = 0.0
    tick = s.tick
    for _ in repeat(None, n):
        eq = ic - iq                          # q: e_k = sat(iq*) - iq(t_k); d: e_k = 0 - id(t_k)
        uq = wq + kp * eq                     # u_k = w_k + (Kp + Ki T/2) e_k
        ud = wd - kp * idd
        if uq * uq + ud * ud <= umax2:
            wq += kiT * eq                    # w_(k+1) = w_k + Ki T e_k
            wd -= kiT * idd
        else:                                 # |u_dq| <= u_max; integrate only out of the limit
            scale = umax / math.sqrt(uq * uq + ud * ud)
            uq *= scale
            ud *= scale
            if eq * uq < 0.0:
                wq += kiT * eq
            if idd * ud > 0.0:
                wd -= kiT * idd
        uqe = uq - ked * v * idd              # the held terms of the tick: speed voltages and forces
        ude = ud + keq * v * iq
        fl = f_load
        if cog_a:
            fl -= cog_a * sin(cog_k * x + cog_ph)
        if rel:
            fl -= rel * idd * iq
        if switched:                          # the switched legs in place of the average voltages
            sx, sv, si, sd = pwm_model.switched_response(tables, ke * x, ud, uq, idd, iq, tick % 2 == 0)
            uqe -= uq
            ude -= ud
            tick += 1
        xn = x + p01 * v + p02 * iq + g00 * uqe + g01 * fl
        vn = p11 * v + p12 * iq + g10 * uqe + g11 * fl
        iqn = p21 * v + p22 * iq + g20 * uqe + g21 * fl
        idn = ad * idd + bd * ude
        if switched:
            xn += sx
            vn += sv
            iqn += si
            idn += sd
        if fric:                              # the friction of the tick, from the velocity it would end with
            v_free = vn if whole else tp11 * v + tp12 * iq + tg10 * uqe + tg11 * fl
            # friction_force's first case inline (sliding on in the same direction), else the call
            if v > 0.0 and v_free + bv_fc > 0.0:
                ffr, stuck = fc, False
            elif v < 0.0 and v_free - bv_fc < 0.0:
                ffr, stuck = -fc, False
            else:
                ffr, stuck = friction_force(v, v_free, tg11, fc, fs)
            iqn += g21 * ffr
            if stuck:                         # held at rest: x constant, v exactly 0
                v = 0.0
                iq = iqn
                idd = idn
                continue
            xn += g01 * ffr
            vn += g11 * ffr
        x = xn
        v = vn
        iq = iqn
        idd = idn
    s.x, s.v, s.i, s.i_d = x, v, iq, idd
    s.w, s.w_d, s.u, s.u_d = wq, wd, uq, ud
    s.uqe, s.ude, s.fl, s.f_fr, s.stuck = uqe, ude, fl + ffr, ffr, stuck


def _continue(s: DqState, d: DqDiscretization, ic: float, mats) -> None:
    """Propagate ``s`` over a piece ``mats = (phi, gam, ad, bd)`` that continues a tick, with its held terms."""
    phi, gam, ad, bd = mats
    x, v, iq, idd, fl = s.x, s.v, s.i, s.i_d, s.fl
    if d.params.drive.ideal_current_loop:
        fn = d.params.drive.Kt * ic - fl
        x, v = x + phi[1] * v + gam[0] * fn, phi[4] * v + gam[2] * fn
    else:
        uqe, ude = s.uqe, s.ude
        x, v, iq, idd = (x + phi[1] * v + phi[2] * iq + gam[0] * uqe + gam[1] * fl,
                         phi[4] * v + phi[5] * iq + gam[2] * uqe + gam[3] * fl,
                         phi[7] * v + phi[8] * iq + gam[4] * uqe + gam[5] * fl,
                         ad * idd + bd * ude)
    if not s.stuck:
        s.x, s.v = x, v
    s.i, s.i_d = iq, idd


def _run_ideal(s: DqState, d: DqDiscretization, ic: float, f_load: float, n: int, mats=None) -> None:
    """:func:`_run` with the ideal current loop: ``iq`` is the limited command, ``id = 0``, only the mechanics."""
    p = d.params
    q = d.q
    tp11, tg10 = q.phi[4], q.gam[2]
    phi, gam = (q.phi, q.gam) if mats is None else mats[:2]
    p01, p11, g00, g10 = phi[1], phi[4], gam[0], gam[2]
    fe = p.drive.Kt * ic
    cog_a, cog_k, cog_ph, sin = p.cog_amplitude, d.cog_k, p.cog_phase, math.sin
    fc, fs = p.f_coulomb, p.f_static
    fric = fs > 0.0
    x, v = s.x, s.v
    fl = s.fl
    ffr, stuck = (s.f_fr, s.stuck) if fric else (0.0, False)
    for _ in repeat(None, n):
        fl = f_load
        if cog_a:
            fl -= cog_a * sin(cog_k * x + cog_ph)
        if fric:
            ffr, stuck = friction_force(v, tp11 * v + tg10 * (fe - fl), -tg10, fc, fs)
            fl += ffr
            if stuck:
                v = 0.0
                continue
        fn = fe - fl                          # the held net force of the tick
        x, v = x + p01 * v + g00 * fn, p11 * v + g10 * fn
    s.x, s.v, s.i, s.i_d = x, v, ic, 0.0
    s.fl, s.f_fr, s.stuck = fl, ffr, stuck


def advance(s: DqState, d: DqDiscretization, iq_ref: float, f_load: float, ticks: float) -> None:
    """Advance ``s`` by ``ticks`` current-controller ticks with ``iq_ref`` [A] and ``f_load`` [N] held.

    The step is split at the absolute tick instants (:func:`rigid.split_step`); the controllers
    sample and the held terms are set at each tick.  With ``pwm`` (and the current loop on) only
    whole ticks from a tick instant are accepted.

    Raises
    ------
    PlantParameterError
        On a non-finite input or step, or a partial tick with ``pwm``; the state is then unchanged.
    """
    if not (math.isfinite(iq_ref) and math.isfinite(f_load)):
        raise PlantParameterError(f"non-finite input: iq_ref={iq_ref!r} A, f_load={f_load!r} N")
    if not (math.isfinite(ticks) and ticks > 0.0):
        raise PlantParameterError(f"communication step of {ticks!r} ticks (expected > 0)")
    p = d.params
    drive = p.drive
    ic = min(max(iq_ref, -drive.i_max), drive.i_max)
    run = _run_ideal if drive.ideal_current_loop else _run
    n = int(ticks)
    if s.frac == 0.0 and ticks == n:
        run(s, d, ic, f_load, n)
        s.tick += n
        return
    if d.pwm is not None:
        raise PlantParameterError(
            f"with pwm on, a communication step must be a whole number of current-loop ticks 1/{drive.f_ci} s "
            f"from a tick (got {ticks!r} ticks from {s.frac!r} of a tick)")
    for whole, seg in rigid.split_step(s, ticks):
        if whole:
            run(s, d, ic, f_load, whole)
            s.tick += whole
            continue
        mats = (*rigid.partial_zoh(drive, seg * d.q.T), *_d_axis(drive.R, p.Ld, seg * d.q.T))
        if s.frac == 0.0:
            run(s, d, ic, f_load, 1, mats)
        else:
            _continue(s, d, ic, mats)
