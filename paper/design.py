"""Offline control design of the Su & Liaw (2006) 2-DOF positioning controller (Section III).

Numpy/scipy module of the paper's application, never shipped in an FMU: the
velocity gain, reference model, feedforward and their Tustin forms, the peak
current, the regulation responses and the position PI gains by the paper's
reduced-model method and on the full loop, all in one :func:`design`.  It
builds on the plain-math runtime functions the controller FMU ships,
:mod:`lpmsm.fmus.controller.lpmsm_controller_filters` (re-exported here), and
takes the paper's values from :mod:`lpmsm.fmus.lpmsm_paper_values`.

Units are SI: positions in m, velocities in m/s, currents in A, forces in N.
The paper's volt scaling appears only at the sensors (``Kx`` [V/m], ``Kx*Kv``
[V/(m/s)]); see the runtime module for the signals of ``G_fc`` and ``Kvp``.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy import optimize

from lpmsm.fmus import lpmsm_paper_values as paper_values
from lpmsm.fmus.controller.lpmsm_controller_filters import (DesignError, PlantEstimate, ffc_continuous,
                                                            ffc_derivative_weights, reference_model_continuous,
                                                            reference_pole, tustin, velocity_gain)

__all__ = [
    "DesignError",
    "PlantEstimate",
    "DesignSpec",
    "Filter",
    "RegulationResponse",
    "PiDesign",
    "Design",
    "design",
    "peak_current",
    "regulation_coefficients",
    "reduced_model",
    "regulation_response",
    "reduced_regulation_response",
    "pi_reduced",
    "pi_exact",
    "PAPER_KPP",
    "PAPER_KPI",
    "velocity_gain",
    "reference_pole",
    "ffc_continuous",
    "ffc_derivative_weights",
    "reference_model_continuous",
    "tustin",
]


# ---------------------------------------------------------------------------
# Specifications and the complete design (Section III)
# ---------------------------------------------------------------------------

#: Position PI gains published in eq. (31) of the paper (owner: :mod:`lpmsm.fmus.lpmsm_paper_values`).
PAPER_KPP = paper_values.KPP
PAPER_KPI = paper_values.KPI


@dataclass(frozen=True, slots=True, kw_only=True)
class DesignSpec:
    """Everything the design starts from; defaults are the paper's (Section III, IV).

    Parameters
    ----------
    plant : PlantEstimate
        Nominal plant estimates and sensing factors.
    t_rc : float
        Tracking spec: time in s at which the step response reaches
        ``rise_fraction`` of its final value (no overshoot), 0.05 s.
    rise_fraction : float
        Fraction defining ``t_rc`` (0.9, eq. 10).
    velocity_ratio : float
        ``mu_v = velocity_ratio / t_rc`` [rad/s]; 10 in the paper (200 rad/s).
    load_step : float
        Load-force step in N for the regulation spec (1 N).
    dip : float
        Maximum position dip in m for ``load_step`` (10e-6 m).
    restore_time : float
        Time in s at which the dip is back to ``restore_fraction`` of its
        maximum (0.1 s).
    restore_fraction : float
        Fraction of the maximum dip defining the restore time (0.1).
    tau : float
        Observer filter time constant in s (1 ms): ``s -> s/(1 + tau s)``,
        ``G_sc = 1/(1 + tau s)``, ``w(s) = w/(1 + tau s)``.
    w : float
        Robust-control weighting factor (0.5).
    Ts : float
        Controller sample period in s (1 ms); the continuous filters are
        discretized with the bilinear (Tustin) transform at this period.
    step : float
        Position command step in m for the peak-current figure (1 cm, eq. 13).
    """

    plant: PlantEstimate = field(default_factory=PlantEstimate)
    t_rc: float = paper_values.T_RC
    rise_fraction: float = 0.9
    velocity_ratio: float = paper_values.VELOCITY_RATIO
    load_step: float = 1.0
    dip: float = 10e-6
    restore_time: float = 0.1
    restore_fraction: float = 0.1
    tau: float = paper_values.TAU
    w: float = paper_values.W
    Ts: float = paper_values.TS
    step: float = 0.01

    def __post_init__(self) -> None:
        p = self.plant
        for name in ("M", "D", "Kt", "Kx", "Kv"):
            value = getattr(p, name)
            if not (math.isfinite(value) and value > 0):
                raise DesignError(f"plant estimate {name}={value!r} must be a positive finite number")
        for name in ("t_rc", "velocity_ratio", "load_step", "dip", "restore_time", "tau", "Ts", "step"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise DesignError(f"design spec {name}={value!r} must be a positive finite number")
        for name in ("rise_fraction", "restore_fraction"):
            value = getattr(self, name)
            if not 0.0 < value < 1.0:
                raise DesignError(f"design spec {name}={value!r} must lie strictly between 0 and 1")
        if not (math.isfinite(self.w) and self.w >= 0.0):
            raise DesignError(f"weighting factor w={self.w!r} must be a finite number >= 0")


@dataclass(frozen=True, slots=True, kw_only=True)
class Filter:
    """A continuous transfer function and its Tustin discretization.

    ``num``/``den`` are in descending powers of s; ``b``/``a`` in ascending
    powers of z^-1 with ``a[0] = 1`` (``y[k] = sum b_i u[k-i] - sum_{i>0} a_i y[k-i]``).
    """

    num: tuple[float, ...]
    den: tuple[float, ...]
    b: tuple[float, ...]
    a: tuple[float, ...]
    Ts: float

    @classmethod
    def from_continuous(cls, num, den, Ts: float) -> "Filter":
        """Build from a continuous (num, den), discretizing with :func:`tustin`."""
        b, a = tustin(list(num), list(den), Ts)
        return cls(num=tuple(float(x) for x in num), den=tuple(float(x) for x in den),
                   b=tuple(b), a=tuple(a), Ts=Ts)

    def continuous_response(self, f_hz) -> np.ndarray:
        """Complex frequency response of the continuous filter at ``f_hz`` [Hz]."""
        s = 2j * np.pi * np.asarray(f_hz, dtype=float)
        return np.polyval(self.num, s) / np.polyval(self.den, s)

    def discrete_response(self, f_hz) -> np.ndarray:
        """Complex frequency response of the discrete filter at ``f_hz`` [Hz]."""
        zi = np.exp(-2j * np.pi * np.asarray(f_hz, dtype=float) * self.Ts)  # z^-1
        return np.polyval(self.b[::-1], zi) / np.polyval(self.a[::-1], zi)


@dataclass(frozen=True, slots=True, kw_only=True)
class RegulationResponse:
    """Position response to a load-force step (SI).

    Attributes
    ----------
    dip : float
        Magnitude of the maximum position dip in m (the position moves by
        ``-dip``: a positive load opposes motion).
    dip_time : float
        Time of the maximum dip in s after the step.
    restore_time : float
        First time after ``dip_time`` at which the dip is back to
        ``fraction * dip``, in s.
    fraction : float
        The restore fraction used.
    overshoot : float
        Largest excursion past zero after the dip, in m (0 if none).
    """

    dip: float
    dip_time: float
    restore_time: float
    fraction: float
    overshoot: float


@dataclass(frozen=True, slots=True, kw_only=True)
class PiDesign:
    """Position PI gains ``G_pc = Kpp + Kpi/s`` (eq. 15) and what they achieve.

    ``model`` is the response on the model the gains were solved on (the
    reduced model for ``method='reduced'``); ``full`` is the response of the
    full third-order loop of eq. (16) with the same gains.
    """

    method: str
    Kpp: float
    Kpi: float
    model: RegulationResponse
    full: RegulationResponse


@dataclass(frozen=True, slots=True, kw_only=True)
class Design:
    """Result of :func:`design`: every controller parameter of Section III.

    Attributes
    ----------
    spec : DesignSpec
        The specification designed for.
    mu_v : float
        Velocity-loop pole in rad/s (``velocity_ratio / t_rc``).
    Kvp : float
        Velocity P gain in A/V (eq. 5).
    mu_dr : float
        Repeated pole of the reference model in rad/s (eq. 10).
    c1, d2 : float
        ``b Kx`` [V/(N s^2)] and ``a + Kvp Kt b Kx Kv`` [1/s] of eq. (16)-(18).
    G_dr, G_fc : Filter
        Reference model (eq. 7) and feedforward (eq. 11), continuous and Tustin at ``Ts``.
    Iq_max_step : float
        Peak current in A for a ``spec.step`` command at the nominal mass (eq. 13).
    reduced, exact : PiDesign
        Position PI gains by the reduced-model method and on the full model.
    paper_gains : RegulationResponse or None
        Full-loop load response with the published gains of eq. (31) (None if
        they do not stabilize the loop of an overridden plant).
    """

    spec: DesignSpec
    mu_v: float
    Kvp: float
    mu_dr: float
    c1: float
    d2: float
    G_dr: Filter
    G_fc: Filter
    Iq_max_step: float
    reduced: PiDesign
    exact: PiDesign
    paper_gains: RegulationResponse | None


def peak_current(plant: PlantEstimate, mu_dr: float, step: float, M: float | None = None) -> float:
    """Peak current command [A] for an ideally followed position step of ``step`` m.

    .. math:: I_{q,max} = M \\mu_{dr}^2 \\, (K_x \\Delta x^*) / (K_t K_x) = M \\mu_{dr}^2 \\Delta x^* / K_t
              \\qquad (13), (34)

    The paper writes it for a 1 V (1 cm) command, ``M mu_dr^2 / (Kt Kx)``.  ``M``
    is the actual mass (eq. 34), the nominal estimate by default (eq. 13).
    """
    M = plant.M if M is None else M
    return M * mu_dr * mu_dr * step / plant.Kt


def regulation_coefficients(plant: PlantEstimate, Kvp: float, Kpp: float,
                            Kpi: float) -> tuple[float, float, float, float]:
    """Coefficients ``(c1, d2, d1, d0)`` of the regulation transfer function, eq. (16)-(20).

    .. math:: H_{dd}(s) = \\frac{\\Delta x_V}{\\Delta F_{Ld}} = \\frac{-c_1 s}{s^3 + d_2 s^2 + d_1 s + d_0}

    with ``c1 = b Kx``, ``d2 = a + Kvp Kt b Kx Kv``, ``d1 = Kpp Kvp Kt b Kx``,
    ``d0 = Kpi Kvp Kt b Kx`` (``a = D/M``, ``b = 1/M``).  ``H_dd`` gives the
    position in volts (``Kx x``) per newton: divide by ``Kx`` for metres.
    """
    a = plant.D / plant.M
    b = 1.0 / plant.M
    g = Kvp * plant.Kt * b * plant.Kx
    return b * plant.Kx, a + g * plant.Kv, Kpp * g, Kpi * g


def reduced_model(c1: float, d2: float, d1: float, d0: float, omega: float) -> tuple[float, float, float]:
    """Second-order model of ``H_dd`` matched at ``s = j omega`` (eq. 21-24).

    Returns ``(b1, s1, s0)`` with ``H'_dd(s) = -b1 s / (s^2 + s1 s + s0)``,
    ``s1 = a1 + a2 = d1/d2'``, ``s0 = a1 a2 = d0/d2'``, ``b1 = c1'/d2'`` and

    .. math:: c_1' = \\frac{c_1 d_1}{d_1 - \\omega^2}, \\quad d_2' = \\frac{d_0 - d_1 d_2}{\\omega^2 - d_1} \\qquad (23)
    """
    if not d1 > omega * omega:
        raise DesignError(
            f"reduced model undefined: d1={d1:.6g} must exceed omega_n^2={omega * omega:.6g} (eq. 23)"
        )
    c1p = c1 * d1 / (d1 - omega * omega)
    d2p = (d0 - d1 * d2) / (omega * omega - d1)
    if not d2p > 0:
        raise DesignError(f"reduced model has d2'={d2p:.6g} <= 0: the PI gains give no valid reduced model")
    return c1p / d2p, d1 / d2p, d0 / d2p


def _root(f, lo: float, hi: float, what: str) -> float:
    """Brent's method on a bracketed root; numerical failure becomes a DesignError."""
    try:
        with np.errstate(over="raise", invalid="raise", divide="raise"):
            return float(optimize.brentq(f, lo, hi, xtol=1e-15, rtol=1e-13))
    except (RuntimeError, ValueError, FloatingPointError) as exc:
        raise DesignError(f"load response: {what} not found ({exc})") from None


def _step_features(gain: float, den: list[float], fraction: float) -> RegulationResponse:
    """Dip, dip time and restore time of ``y(t) = gain * h(t)``, ``h`` the impulse response of ``1/den(s)``.

    The step response of ``-b s/den(s)`` is ``-b`` times the impulse response of
    ``1/den(s)``, written with the residues ``r_i = 1/den'(p_i)``:
    ``h(t) = sum_i r_i exp(p_i t)``.  The dip is the first maximum of ``h``,
    found by Brent's method on ``h'``; the restore time is the first later
    root of ``h(t) - fraction h(t_m)``.
    """
    den = np.asarray(den, dtype=float) / den[0]
    poles = np.roots(den)
    if np.any(poles.real >= 0):
        raise DesignError(f"regulation loop is unstable (poles {np.array2string(poles, precision=4)})")
    gap = min(abs(p - q) for i, p in enumerate(poles) for q in poles[i + 1:])
    scale = max(abs(poles))
    if gap < 1e-7 * scale:  # (near-)repeated pole: split it symmetrically, an O(gap) change
        poles = poles + 1e-6 * scale * np.exp(2j * np.pi * np.arange(len(poles)) / len(poles))
    dden = np.polyder(np.poly(poles))
    res = 1.0 / np.polyval(dden, poles)

    def h(t):
        return np.real(np.exp(np.multiply.outer(np.atleast_1d(t), poles)) @ res)

    def dh(t):
        return np.real(np.exp(np.multiply.outer(np.atleast_1d(t), poles)) @ (res * poles))

    slow = min(-poles.real)
    t_end = 12.0 / slow
    grid = np.linspace(0.0, t_end, 6001)
    slope = dh(grid)
    down = np.nonzero((slope[:-1] > 0) & (slope[1:] <= 0))[0]
    if len(down) == 0:
        raise DesignError("load response has no dip (no maximum of the impulse response found)")
    i = down[0]
    t_m = _root(lambda t: dh(t)[0], grid[i], grid[i + 1], "dip time")
    h_m = h(t_m)[0]
    target = fraction * h_m
    after = grid > t_m
    g = h(grid[after]) - target
    cross = np.nonzero((g[:-1] > 0) & (g[1:] <= 0))[0]
    if len(cross) == 0:
        raise DesignError(f"load response never returns to {fraction:g} of its dip")
    ga = grid[after]
    j = cross[0]
    lo = t_m if j == 0 and g[0] <= 0 else ga[j]
    t_r = _root(lambda t: h(t)[0] - target, lo, ga[j + 1], "restore time")
    over = max(0.0, float(-(h(ga[j:]).min())) * abs(gain))
    return RegulationResponse(dip=float(abs(gain * h_m)), dip_time=float(t_m), restore_time=float(t_r),
                              fraction=fraction, overshoot=float(over))


def regulation_response(plant: PlantEstimate, Kvp: float, Kpp: float, Kpi: float,
                        load: float = 1.0, fraction: float = 0.1) -> RegulationResponse:
    """Response of the full third-order loop (eq. 16) to a ``load`` N step, in metres.

    .. math:: \\Delta x(s) = \\frac{-b\\, F_L}{s^3 + d_2 s^2 + d_1 s + d_0}
    """
    c1, d2, d1, d0 = regulation_coefficients(plant, Kvp, Kpp, Kpi)
    return _step_features(-c1 / plant.Kx * load, [1.0, d2, d1, d0], fraction)


def reduced_regulation_response(plant: PlantEstimate, Kvp: float, Kpp: float, Kpi: float,
                                omega: float, load: float = 1.0,
                                fraction: float = 0.1) -> RegulationResponse:
    """Response of the reduced model (eq. 21-24) to a ``load`` N step, in metres.

    The unit-step response of ``-b1 s/((s + a1)(s + a2))`` is
    ``-b1 (exp(-a2 t) - exp(-a1 t))/(a1 - a2)`` (not eq. 25, which is the
    impulse response); its dip is at ``t_m = ln(a1/a2)/(a1 - a2)`` (not the
    factor 2 of eq. 27).  Complex ``a1, a2`` are handled by the same formula.
    """
    b1, s1, s0 = reduced_model(*regulation_coefficients(plant, Kvp, Kpp, Kpi), omega)
    return _step_features(-b1 / plant.Kx * load, [1.0, s1, s0], fraction)


def _solve_pi(residual, guesses, what: str) -> tuple[float, float]:
    """Solve ``residual(Kpp, Kpi) = (0, 0)`` (relative spec errors) from the first guess that converges.

    The solver works on ``log(Kpp), log(Kpi)`` so both gains stay positive.
    Gains for which the model is not defined or not stable count as a large
    residual.  If no start point converges, the closest attempt is reported.
    """
    best = (math.inf, "")
    for guess in guesses:
        def fun(q):
            try:
                return residual(math.exp(q[0]), math.exp(q[1]))
            except (DesignError, OverflowError):
                return [1e3, 1e3]
        sol = optimize.root(fun, np.log(guess), method="hybr", options={"xtol": 1e-13})
        kpp, kpi = np.exp(sol.x)
        try:
            r = residual(kpp, kpi)
        except (DesignError, OverflowError) as exc:
            norm, text = 1e6, f"Kpp={kpp:.4g}, Kpi={kpi:.4g}: {exc}"
        else:
            norm = math.hypot(r[0], r[1])
            text = (f"closest: Kpp={kpp:.4g}, Kpi={kpi:.4g} miss the dip by {100 * r[0]:+.1f}% "
                    f"and the restore time by {100 * r[1]:+.1f}%")
        if norm < 1e-9:
            return float(kpp), float(kpi)
        if norm < best[0]:
            best = (norm, text)
    raise DesignError(f"{what}: no position PI gains meet the dip and restore specs ({best[1]})")


def _pi_guesses() -> list[tuple[float, float]]:
    """Start points for the PI solvers: the published gains, then a coarse log grid."""
    grid = [(kp, ki) for kp in (30.0, 5.0, 100.0, 300.0) for ki in (30.0, 300.0, 3000.0, 3.0)]
    return [(PAPER_KPP, PAPER_KPI)] + grid


def pi_reduced(plant: PlantEstimate, Kvp: float, omega: float, spec: DesignSpec) -> PiDesign:
    """Position PI gains by the paper's method: specs solved on the reduced model (eq. 21-31).

    ``omega`` is the matching frequency (``omega_n = mu_dr``, eq. 14 and 22).
    The two equations are ``dip(Kpp, Kpi) = spec.dip`` and
    ``t_rd(Kpp, Kpi) = spec.restore_time`` with the correct step response of
    the reduced model (see :func:`reduced_regulation_response`).
    """
    def residual(kpp, kpi):
        r = reduced_regulation_response(plant, Kvp, kpp, kpi, omega, spec.load_step, spec.restore_fraction)
        return [r.dip / spec.dip - 1.0, r.restore_time / spec.restore_time - 1.0]

    kpp, kpi = _solve_pi(residual, _pi_guesses(), "reduced-model design")
    model = reduced_regulation_response(plant, Kvp, kpp, kpi, omega, spec.load_step, spec.restore_fraction)
    full = regulation_response(plant, Kvp, kpp, kpi, spec.load_step, spec.restore_fraction)
    _check_overshoot(full, kpp, kpi, spec, "reduced-model design")
    return PiDesign(method="reduced", Kpp=kpp, Kpi=kpi, model=model, full=full)


def _check_overshoot(r: RegulationResponse, kpp: float, kpi: float, spec: DesignSpec, what: str) -> None:
    """The regulation spec asks for no overshoot: refuse gains whose full loop overshoots past the restore band."""
    if r.overshoot > spec.restore_fraction * spec.dip:
        raise DesignError(
            f"{what}: Kpp={kpp:.4g}, Kpi={kpi:.4g} (dip={spec.dip:g} m, restore={spec.restore_time:g} s) make the "
            f"full loop overshoot by {r.overshoot:.3g} m (spec: none, at most {spec.restore_fraction:g} of the dip)"
        )


def pi_exact(plant: PlantEstimate, Kvp: float, spec: DesignSpec,
             start: tuple[float, float] | None = None) -> PiDesign:
    """Position PI gains meeting the dip and restore specs on the full third-order loop (eq. 16)."""
    def residual(kpp, kpi):
        r = regulation_response(plant, Kvp, kpp, kpi, spec.load_step, spec.restore_fraction)
        return [r.dip / spec.dip - 1.0, r.restore_time / spec.restore_time - 1.0]

    guesses = ([start] if start else []) + _pi_guesses()
    kpp, kpi = _solve_pi(residual, guesses, "full-model design")
    full = regulation_response(plant, Kvp, kpp, kpi, spec.load_step, spec.restore_fraction)
    _check_overshoot(full, kpp, kpi, spec, "full-model design")
    return PiDesign(method="exact", Kpp=kpp, Kpi=kpi, model=full, full=full)


def _check_sampling(plant: PlantEstimate, Kvp: float, pi: PiDesign, spec: DesignSpec) -> None:
    """Refuse PI gains whose closed-loop poles (eq. 16) are too fast for the sample period.

    The continuous design holds for the 1 kHz redesign only if every pole
    satisfies ``|p| Ts <= 0.5`` (the same rule as for ``mu_v`` and ``mu_dr``).
    """
    _, d2, d1, d0 = regulation_coefficients(plant, Kvp, pi.Kpp, pi.Kpi)
    fastest = float(max(abs(np.roots([1.0, d2, d1, d0]))))
    if fastest * spec.Ts > 0.5:
        raise DesignError(
            f"{pi.method} design: Kpp={pi.Kpp:.4g}, Kpi={pi.Kpi:.4g} meet dip={spec.dip:g} m and "
            f"restore={spec.restore_time:g} s only with a closed-loop pole at {fastest:.4g} rad/s, too fast "
            f"for Ts={spec.Ts:g} s (need |p|*Ts <= 0.5): the dip spec is too tight for this velocity loop"
        )


def design(spec: DesignSpec | None = None) -> Design:
    """Run the whole Section III design for ``spec`` (the paper's by default).

    Order: velocity pole ``mu_v = velocity_ratio/t_rc`` and ``Kvp`` (eq. 5);
    reference pole ``mu_dr`` (eq. 10); reference model and feedforward
    (eq. 7, 11) with their Tustin forms at ``Ts``; peak current (eq. 13);
    position PI gains by the reduced-model method and on the full model.

    Raises
    ------
    DesignError
        If a specification cannot be met (the message says which).
    """
    spec = DesignSpec() if spec is None else spec
    plant = spec.plant
    mu_v = spec.velocity_ratio / spec.t_rc
    Kvp = velocity_gain(plant, mu_v)
    mu_dr = reference_pole(spec.t_rc, spec.rise_fraction)
    for name, pole in (("velocity-loop pole mu_v", mu_v), ("reference pole mu_dr", mu_dr)):
        if pole * spec.Ts > 0.5:
            raise DesignError(f"{name}={pole:.4g} rad/s is too fast for the sample period Ts={spec.Ts:g} s "
                              f"(need pole*Ts <= 0.5 for the Tustin redesign to hold)")
    c1, d2, _, _ = regulation_coefficients(plant, Kvp, 0.0, 0.0)
    G_dr = Filter.from_continuous(*reference_model_continuous(mu_dr), spec.Ts)
    G_fc = Filter.from_continuous(*ffc_continuous(plant, Kvp, mu_dr), spec.Ts)
    reduced = pi_reduced(plant, Kvp, mu_dr, spec)
    exact = pi_exact(plant, Kvp, spec, start=(reduced.Kpp, reduced.Kpi))
    for pi in (reduced, exact):
        _check_sampling(plant, Kvp, pi, spec)
    try:
        paper = regulation_response(plant, Kvp, PAPER_KPP, PAPER_KPI, spec.load_step, spec.restore_fraction)
    except DesignError:  # the published gains need not suit an overridden plant
        paper = None
    return Design(spec=spec, mu_v=mu_v, Kvp=Kvp, mu_dr=mu_dr, c1=c1, d2=d2, G_dr=G_dr, G_fc=G_fc,
                  Iq_max_step=peak_current(plant, mu_dr, spec.step), reduced=reduced, exact=exact,
                  paper_gains=paper)
