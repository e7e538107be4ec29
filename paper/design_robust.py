"""Robust-control analysis of the drive with dead time (paper Section IV-A, eq. 35, Fig. 6).

Not shipped in the FMUs; imports the design core.  Two models of the same loop:

- **continuous** (``Ts=None``, the default): every block continuous, the dead
  time the exact factor ``exp(-s tau_d)`` evaluated on the imaginary axis (no
  Pade approximation);
- **discrete** (``Ts`` given): the loop as the co-simulation runs it, the
  controller and observer at ``Ts`` with their Tustin filters, the plant seen
  through a zero-order hold and sampled (``x[k]``, ``v[k]``), the dead time
  ``z^-n`` with ``n = tau_d/Ts`` an integer, the controller output reaching
  the plant in the same sample, the observer solving its implicit equation
  within the sample (no extra delay).

Loop model (SI, volt scaling at the sensors as in :mod:`lpmsm.paper.design`), in
continuous form::

    iq_c = -C_v(s) v,             C_v = Kvp Kx (Kv + G_pc(s)/s)         2DOF feedback, x = v/s
    iq*  = iq_c + w F(s) eps_d,   F = 1/(1 + tau s)                     compensation added to the command
    eps_d = G_sc(s) iq* - Q(s) v, Q = (Mn s + Dn) F / Kt                observer
    v    = P(s) iq*,              P = Kt exp(-s tau_d)/(M s + D)        true plant with dead time

Where ``G_sc`` sits is named as in the observer FMU (``gsc_placement``; the
paper's Fig. 2 is missing): ``0``, on the observer's command branch, so the
compensation loop sees it, ``G_sc = F``; ``1``, on the identifier's signal
only, so the compensation loop has ``G_sc = 1`` (the identifier is outside
this linear loop).  ``use_gsc = False`` is ``G_sc = 1`` too.

Eliminating the signals gives the characteristic function, affine in ``w``::

    Delta = A + w B,     A = 1 + C_v P,    B = (Q P - G_sc) F

(``A = 1`` for the observer loop alone).  At ``w = 0`` the roots are those of
the 2DOF loop; as ``w`` grows they move continuously, and the first ``w`` at
which one reaches the stability boundary, ``w = -A/B`` real and positive on
the imaginary axis (unit circle), is the stability limit.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
from scipy import optimize

from lpmsm.fmus.controller.lpmsm_controller_filters import DesignError, PlantEstimate, tustin
from lpmsm.paper.design_choices import GSC_PLACEMENTS  # re-exported: the readings this analysis models

__all__ = [
    "LoopModel",
    "Margins",
    "GSC_PLACEMENTS",
    "BREAK_POINTS",
    "characteristic",
    "w_limit",
    "w_limit_table",
    "loop_gain",
    "margins",
    "two_dof_stable",
    "W_SEARCH_MAX",
]

#: Largest weighting factor searched for a stability limit; above it the loop counts as unbounded.
W_SEARCH_MAX = 100.0

_GRID_POINTS = 8001



@dataclass(frozen=True, slots=True, kw_only=True)
class LoopModel:
    """The closed loop of the module docstring.

    Parameters
    ----------
    nominal : PlantEstimate
        Nominal estimates used by the controller and observer (``Mn``, ``Dn``, ``Kt``, ``Kx``, ``Kv``).
    M, D : float
        True mass [kg] and damping [kg/s] of the plant.
    tau_d : float
        Dead time in s between the current command and the force.
    Kvp, Kpp, Kpi : float
        Velocity P gain [A/V] and position PI gains [V/V, V/(V s)].
    tau : float
        Observer filter time constant in s.
    use_gsc : bool
        Whether the observer has ``G_sc = 1/(1 + tau s)`` at all (False: ``G_sc = 1`` everywhere).
    gsc_placement : int
        Where ``G_sc`` acts, as the observer FMU's parameter: ``0`` on the command
        branch (``G_sc`` in the compensation loop, the default as in the FMU),
        ``1`` on the identifier's signal only (``G_sc = 1`` in the loop analysed here).
    Ts : float or None
        ``None`` for the continuous analysis; the sample period in s for the
        discrete one (``tau_d`` must then be a whole number of samples).
    gsc_delay : float
        Dead time in s included in ``G_sc`` (``G_sc = exp(-s gsc_delay)/(1 + tau s)``,
        as the paper suggests for known nonlinearities; 0 by default; no effect where
        ``G_sc`` is not in the loop).
    delay : str
        Continuous dead-time model: ``'exact'`` (``exp(-s tau_d)``, the
        default) or ``'pade1'``, the first-order Pade of eq. (35),
        ``(1 - tau_d s/2)/(1 + tau_d s/2)``, to compare with the paper.
    """

    nominal: PlantEstimate
    M: float
    D: float
    tau_d: float
    Kvp: float
    Kpp: float
    Kpi: float
    tau: float = 1e-3
    use_gsc: bool = True
    gsc_placement: int = 0
    Ts: float | None = None
    gsc_delay: float = 0.0
    delay: str = "exact"

    def __post_init__(self):
        if self.gsc_placement not in GSC_PLACEMENTS or isinstance(self.gsc_placement, bool):
            raise DesignError(f"gsc_placement={self.gsc_placement!r}: expected 0 (command branch) or 1 "
                              "(identifier only)")

    @property
    def gsc_in_loop(self) -> bool:
        """Whether ``G_sc`` filters ``iq*`` inside the compensation loop (``use_gsc`` and placement 0)."""
        return self.use_gsc and self.gsc_placement == 0

    def frequency_grid(self) -> np.ndarray:
        """Log grid of angular frequencies [rad/s] for the searches (up to Nyquist if discrete)."""
        top = 10 ** 5.5 if self.Ts is None else math.pi / self.Ts * (1 - 1e-9)
        return np.logspace(-1, math.log10(top), _GRID_POINTS)

    def parts(self, omega: np.ndarray) -> dict[str, np.ndarray]:
        """Loop pieces at angular frequencies ``omega`` [rad/s].

        Keys: ``CP`` (2DOF feedback times plant, ``C_v P``), ``KvP`` (velocity
        P loop alone, ``Kvp Kx Kv P``), ``QP`` (inverse nominal model times
        plant), ``G_sc`` (as seen by the compensation loop: ``F`` or 1, see
        ``gsc_placement``), ``F`` (``1/(1 + tau s)``).
        """
        omega = np.atleast_1d(np.asarray(omega, dtype=float))
        return self._discrete(omega) if self.Ts is not None else self._continuous(omega)

    def _continuous(self, omega):
        n = self.nominal
        s = 1j * omega
        F = 1.0 / (1.0 + self.tau * s)
        if self.delay == "exact":
            dead = np.exp(-s * self.tau_d)
        elif self.delay == "pade1":
            dead = (1 - 0.5 * self.tau_d * s) / (1 + 0.5 * self.tau_d * s)  # eq. (35)
        else:
            raise DesignError(f"unknown delay model {self.delay!r}: expected 'exact' or 'pade1'")
        P = n.Kt * dead / (self.M * s + self.D)
        gsc_dead = np.exp(-s * self.gsc_delay) if self.delay == "exact" else (
            (1 - 0.5 * self.gsc_delay * s) / (1 + 0.5 * self.gsc_delay * s))
        kv = self.Kvp * n.Kx * n.Kv
        return {
            "CP": self.Kvp * n.Kx * (n.Kv + (self.Kpp + self.Kpi / s) / s) * P,
            "KvP": kv * P,
            "QP": (n.M * s + n.D) * F / n.Kt * P,
            "G_sc": F * gsc_dead if self.gsc_in_loop else np.ones_like(s),
            "F": F,
        }

    def _discrete(self, omega):
        n, T = self.nominal, self.Ts
        for name in ("tau_d", "gsc_delay"):
            steps = getattr(self, name) / T
            if abs(steps - round(steps)) > 1e-9:
                raise DesignError(f"discrete analysis needs {name}={getattr(self, name):g} s to be a whole "
                                  f"number of samples of Ts={T:g} s")
        z = np.exp(1j * omega * T)
        delay = z ** (-int(round(self.tau_d / T)))
        gsc_delay = z ** (-int(round(self.gsc_delay / T)))
        a = self.D / self.M
        e = math.exp(-a * T)
        g_v = n.Kt / self.M * (1 - e) / a                       # v[k+1] = e v[k] + g_v iq[k]
        phi_xv = (1 - e) / a                                     # x[k+1] = x[k] + phi_xv v[k] + g_x iq[k]
        g_x = n.Kt / self.M * (T - (1 - e) / a) / a
        P_v = g_v / (z - e) * delay
        P_x = (phi_xv * g_v / (z - e) + g_x) / (z - 1) * delay
        G_pc = self.Kpp + self.Kpi * T / 2 * (z + 1) / (z - 1)   # Tustin of Kpp + Kpi/s
        F = _zresp(*tustin([1.0], [self.tau, 1.0], T), z)
        Q = _zresp(*tustin([n.M / n.Kt, n.D / n.Kt], [self.tau, 1.0], T), z)
        kv = self.Kvp * n.Kx * n.Kv
        return {
            "CP": self.Kvp * n.Kx * (n.Kv * P_v + G_pc * P_x),
            "KvP": kv * P_v,
            "QP": Q * P_v,
            "G_sc": F * gsc_delay if self.gsc_in_loop else np.ones_like(z),
            "F": F,
        }


def _zresp(b, a, z):
    """Response of ``sum b_i z^-i / sum a_i z^-i`` at complex ``z``."""
    zi = 1.0 / z
    return np.polyval(b[::-1], zi) / np.polyval(a[::-1], zi)


@dataclass(frozen=True, slots=True, kw_only=True)
class Margins:
    """Stability margins of one loop-breaking point.

    ``phase_margin_deg`` is ``180 + angle(L)`` at the gain crossover (inf if
    ``|L| < 1`` everywhere; the smallest if several); ``gain_margin_db`` is
    ``-20 log10 |L|`` at the phase crossover (``angle L = -180``) with
    ``|L| < 1`` of smallest margin (inf if none); ``lower_gain_margin_db`` the
    same for phase crossovers with ``|L| > 1`` (a gain reduction that
    destabilizes; -inf if none).  Frequencies in rad/s.
    """

    point: str
    phase_margin_deg: float
    gain_crossover_rad_s: float
    gain_margin_db: float
    phase_crossover_rad_s: float
    lower_gain_margin_db: float


def characteristic(model: LoopModel, omega: np.ndarray, loop: str = "full") -> tuple[np.ndarray, np.ndarray]:
    """``(A, B)`` with ``Delta = A + w B`` at ``omega`` [rad/s]; ``loop`` is ``'full'`` or ``'dob'``."""
    p = model.parts(omega)
    B = (p["QP"] - p["G_sc"]) * p["F"]
    if loop == "full":
        A = 1.0 + p["CP"]
    elif loop == "dob":
        A = np.ones_like(B)
    else:
        raise DesignError(f"unknown loop {loop!r}: expected 'full' or 'dob'")
    return A, B


def w_limit(model: LoopModel, loop: str = "full", w_max: float = W_SEARCH_MAX) -> float:
    """Smallest ``w > 0`` at which the loop becomes unstable (``math.inf`` if none up to ``w_max``).

    Returns 0.0 if the loop is unstable already at ``w = 0`` (the 2DOF loop
    alone does not tolerate the dead time; checked for ``loop='full'`` with
    :func:`two_dof_stable`).  Finds the frequencies where ``r = -A/B`` is
    real and positive (sign changes of ``Im r`` on a log grid, refined with
    Brent's method; in the discrete case also the Nyquist frequency, where
    ``r`` is real) and returns the smallest such ``r``.
    """
    if loop == "full" and not two_dof_stable(model):
        return 0.0
    om = model.frequency_grid()
    A, B = characteristic(model, om, loop)
    if np.max(np.abs(B)) <= 1e-12 * np.max(np.abs(A)):
        return math.inf  # exact nominal model without dead time: the observer loop vanishes

    def ratio(x):
        a, b = characteristic(model, x, loop)
        with np.errstate(divide="ignore", invalid="ignore"):
            return -a / b

    r = ratio(om)
    im = np.imag(r)
    ok = np.isfinite(r)
    candidates = []
    for i in np.nonzero(ok[:-1] & ok[1:] & (np.sign(im[:-1]) != np.sign(im[1:])))[0]:
        if not (np.real(r[i]) > 0 or np.real(r[i + 1]) > 0):
            continue
        x = om[i] if im[i] == 0 else optimize.brentq(lambda t: np.imag(ratio(t))[0], om[i], om[i + 1],
                                                     xtol=1e-12, rtol=1e-12)
        candidates.append(ratio(x)[0])
    if model.Ts is not None:
        candidates.append(ratio(math.pi / model.Ts)[0])
    values = [c.real for c in candidates
              if np.isfinite(c) and 0 < c.real <= w_max and abs(c.imag) <= 1e-6 * max(1.0, c.real)]
    return float(min(values)) if values else math.inf


def two_dof_stable(model: LoopModel) -> bool:
    """Whether the 2DOF loop without observer (w = 0) is stable.

    Nyquist with the argument principle: ``1 + C_v P`` has the double pole of
    ``C_v P`` at s = 0 (z = 1) and no other unstable pole.  Indenting the
    contour around it, the closed loop is stable exactly when the phase of
    ``1 + C_v P`` turns by +180 deg from omega = 0+ to the top of the grid
    (infinity, or the Nyquist frequency where the discrete response is real).
    """
    f = 1.0 + model.parts(model.frequency_grid())["CP"]
    turn = np.unwrap(np.angle(f))
    return abs((turn[-1] - turn[0]) - math.pi) < 0.5


def w_limit_table(model: LoopModel, tau_d_ms=(0, 1, 2, 3, 4), mass_ratios=(1.0, 1.5, 2.0, 2.5, 3.0),
                  loop: str = "full") -> dict[str, dict[str, float]]:
    """Stability limit of ``w`` keyed by tau_d in ms and M/M_nominal (strings), as in Fig. 6.

    The true damping stays at ``model.D``; ``model.M`` and ``model.tau_d`` are replaced.
    """
    return {f"{td:g}": {f"{ratio:g}": w_limit(replace(model, M=ratio * model.nominal.M, tau_d=td * 1e-3), loop)
                        for ratio in mass_ratios}
            for td in tau_d_ms}


#: Loop-breaking points for :func:`loop_gain` with a one-line description each.
BREAK_POINTS = {
    "dob": "observer loop alone, broken at the compensation current (velocity/position loops open)",
    "compensation": "compensation current, with the velocity and position loops closed",
    "controller_output": "2DOF controller output iq_c (velocity + position feedback), observer loop closed",
    "plant_input": "plant input iq* (controller and observer together as one compensator)",
    "velocity": "velocity P loop at iq_c, observer loop closed, position loop open",
    "velocity_no_dob": "velocity P loop at iq_c without observer (w = 0)",
}


def loop_gain(model: LoopModel, w: float, point: str, omega: np.ndarray) -> np.ndarray:
    """Open-loop gain ``L`` (negative-feedback convention, closed loop ``1 + L``) at ``point``.

    See :data:`BREAK_POINTS`.  With ``W = w F`` and ``R = 1 - W G_sc + W Q P``
    (the observer loop's return difference):

    - ``dob``: ``W (Q P - G_sc)``; ``compensation``: ``W (Q P - G_sc) / (1 + C_v P)``;
    - ``controller_output``: ``C_v P / R``;
    - ``plant_input``: ``(C_v P + W Q P) / (1 - W G_sc)``;
    - ``velocity``: ``Kvp Kx Kv P / R``; ``velocity_no_dob``: ``Kvp Kx Kv P``.
    """
    p = model.parts(omega)
    W = w * p["F"]
    R = 1.0 - W * p["G_sc"] + W * p["QP"]
    table = {
        "dob": lambda: W * (p["QP"] - p["G_sc"]),
        "compensation": lambda: W * (p["QP"] - p["G_sc"]) / (1.0 + p["CP"]),
        "controller_output": lambda: p["CP"] / R,
        "plant_input": lambda: (p["CP"] + W * p["QP"]) / (1.0 - W * p["G_sc"]),
        "velocity": lambda: p["KvP"] / R,
        "velocity_no_dob": lambda: p["KvP"],
    }
    if point not in table:
        raise DesignError(f"unknown loop-breaking point {point!r}: expected one of {', '.join(BREAK_POINTS)}")
    return table[point]()


def margins(model: LoopModel, w: float, point: str) -> Margins:
    """Gain and phase margins of ``loop_gain(model, w, point)`` (exact dead time)."""
    om = model.frequency_grid()

    def L(x):
        return loop_gain(model, w, point, x)

    g = L(om)
    if np.max(np.abs(g)) <= 1e-12:  # the loop vanishes (observer loop at the exact nominal model)
        return Margins(point=point, phase_margin_deg=math.inf, gain_crossover_rad_s=math.nan,
                       gain_margin_db=math.inf, phase_crossover_rad_s=math.nan, lower_gain_margin_db=-math.inf)
    with np.errstate(divide="ignore"):
        lm = np.log(np.abs(g))
    pm, wc = math.inf, math.nan
    for i in np.nonzero(np.sign(lm[:-1]) != np.sign(lm[1:]))[0]:
        x = optimize.brentq(lambda t: np.log(np.abs(L(t)))[0], om[i], om[i + 1], xtol=1e-12, rtol=1e-12)
        phase = math.degrees(np.angle(L(x))[0])  # in (-180, 180]
        margin = ((phase + 360.0) % 360.0) - 180.0  # 180 + phase, wrapped to [-180, 180)
        if abs(margin) < abs(pm):
            pm, wc = margin, float(x)
    gm, wp, lower = math.inf, math.nan, -math.inf
    im = np.imag(g)
    crossings = []
    for i in np.nonzero(np.sign(im[:-1]) != np.sign(im[1:]))[0]:
        if np.real(g[i]) < 0 and np.real(g[i + 1]) < 0:
            crossings.append(optimize.brentq(lambda t: np.imag(L(t))[0], om[i], om[i + 1],
                                             xtol=1e-12, rtol=1e-12))
    if model.Ts is not None and np.real(L(math.pi / model.Ts)[0]) < 0:
        crossings.append(math.pi / model.Ts)  # the discrete response is real at the Nyquist frequency
    floor = 1e-9 * float(np.max(np.abs(g)))
    for x in crossings:
        magnitude = abs(L(x)[0])
        if magnitude <= floor:  # a zero of L (e.g. the Tustin filter's at Nyquist): no phase to cross
            continue
        db = -20.0 * math.log10(magnitude)
        if 0 < db < gm:
            gm, wp = db, float(x)
        elif db <= 0 and db > lower:
            lower = db
    return Margins(point=point, phase_margin_deg=float(pm), gain_crossover_rad_s=wc, gain_margin_db=float(gm),
                   phase_crossover_rad_s=wp, lower_gain_margin_db=float(lower))
