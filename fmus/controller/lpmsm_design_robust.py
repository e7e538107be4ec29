"""Robust-control analysis of the drive with dead time (paper Section IV-A, eq. 35, Fig. 6).

Continuous-time analysis with the dead time as the exact factor ``exp(-s tau_d)``
evaluated on the imaginary axis (no Pade approximation).  Not shipped in the
FMUs (it needs nothing from them); imports the design core.

Loop model (SI, volt scaling at the sensors as in :mod:`lpmsm_design`)::

    iq_c = -C_v(s) v,             C_v = Kvp Kx (Kv + G_pc(s)/s)         2DOF feedback, x = v/s
    iq*  = iq_c + w(s) eps_d,     w(s) = w/(1 + tau s)                  compensation added to the command
    eps_d = G_sc(s) iq* - Q(s) v, Q = (Mn s + Dn)/(Kt (1 + tau s))       observer, G_sc = 1/(1 + tau s)
    v    = P(s) iq*,              P = Kt exp(-s tau_d)/(M s + D)        true plant with dead time

Eliminating the signals gives the characteristic function, affine in ``w``::

    Delta(s) = A(s) + w B(s),     A = 1 + C_v P,    B = (Q P - G_sc)/(1 + tau s)

(``A = 1`` for the observer loop alone).  At ``w = 0`` the roots are those of
the 2DOF loop; as ``w`` grows they move continuously, and the first ``w`` at
which one reaches the imaginary axis, ``w = -A(j omega)/B(j omega)`` real and
positive, is the stability limit.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
from scipy import optimize

from fmus.controller.lpmsm_design import DesignError, PlantEstimate

__all__ = [
    "LoopModel",
    "Margins",
    "BREAK_POINTS",
    "characteristic",
    "w_limit",
    "w_limit_table",
    "loop_gain",
    "margins",
    "W_SEARCH_MAX",
    "two_dof_stable",
]

#: Largest weighting factor searched for a stability limit; above it the loop counts as unbounded.
W_SEARCH_MAX = 100.0

#: Frequency grid [rad/s] for the crossing searches (refined by Brent's method).
_OMEGA = np.logspace(-1, 5.5, 60001)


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
        Whether ``G_sc = 1/(1 + tau s)`` filters the command branch of the observer.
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

    def parts(self, s: np.ndarray) -> dict[str, np.ndarray]:
        """Frequency responses ``P, Q, G_sc, F = 1/(1+tau s), C_v`` at complex ``s``."""
        n = self.nominal
        F = 1.0 / (1.0 + self.tau * s)
        return {
            "P": n.Kt * np.exp(-s * self.tau_d) / (self.M * s + self.D),
            "Q": (n.M * s + n.D) * F / n.Kt,
            "G_sc": F if self.use_gsc else np.ones_like(s),
            "F": F,
            "C_v": self.Kvp * n.Kx * (n.Kv + (self.Kpp + self.Kpi / s) / s),
        }


@dataclass(frozen=True, slots=True, kw_only=True)
class Margins:
    """Stability margins of one loop-breaking point.

    ``phase_margin_deg`` is ``180 + angle(L)`` at the gain crossover (inf if
    ``|L| < 1`` everywhere); ``gain_margin_db`` is ``-20 log10 |L|`` at the
    phase crossover (``angle L = -180``) with ``|L| < 1`` of smallest margin
    (inf if none); ``lower_gain_margin_db`` the same for phase crossovers with
    ``|L| > 1`` (a gain reduction that destabilizes; -inf if none).
    """

    point: str
    phase_margin_deg: float
    gain_crossover_rad_s: float
    gain_margin_db: float
    phase_crossover_rad_s: float
    lower_gain_margin_db: float


def characteristic(model: LoopModel, s: np.ndarray, loop: str = "full") -> tuple[np.ndarray, np.ndarray]:
    """``(A, B)`` with ``Delta = A + w B`` at ``s``; ``loop`` is ``'full'`` or ``'dob'`` (observer loop alone)."""
    p = model.parts(s)
    B = (p["Q"] * p["P"] - p["G_sc"]) * p["F"]
    if loop == "full":
        A = 1.0 + p["C_v"] * p["P"]
    elif loop == "dob":
        A = np.ones_like(s)
    else:
        raise DesignError(f"unknown loop {loop!r}: expected 'full' or 'dob'")
    return A, B


def w_limit(model: LoopModel, loop: str = "full", w_max: float = W_SEARCH_MAX) -> float:
    """Smallest ``w > 0`` at which the loop becomes unstable (``math.inf`` if none up to ``w_max``).

    Returns 0.0 if the loop is unstable already at ``w = 0`` (the 2DOF loop
    alone does not tolerate the dead time).

    Finds the frequencies where ``r(omega) = -A/B`` is real and positive (sign
    changes of ``Im r`` on a log grid, refined with Brent's method) and returns
    the smallest such ``r``.  Requires the ``w = 0`` loop to be stable, which
    is checked for ``loop='full'`` with the Nyquist criterion on ``C_v P``.
    """
    if loop == "full" and not two_dof_stable(model):
        return 0.0

    def ratio(omega):
        A, B = characteristic(model, 1j * np.atleast_1d(omega), loop)
        with np.errstate(divide="ignore", invalid="ignore"):
            return -A / B

    A, B = characteristic(model, 1j * _OMEGA, loop)
    if np.max(np.abs(B)) <= 1e-12 * np.max(np.abs(A)):
        return math.inf  # exact nominal model without dead time: the observer loop vanishes
    r = ratio(_OMEGA)
    im = np.imag(r)
    ok = np.isfinite(r)
    best = math.inf
    for i in np.nonzero(ok[:-1] & ok[1:] & (np.sign(im[:-1]) != np.sign(im[1:])))[0]:
        if not (np.real(r[i]) > 0 or np.real(r[i + 1]) > 0):
            continue
        wa, wb = _OMEGA[i], _OMEGA[i + 1]
        if im[i] == 0:
            om = wa
        else:
            om = optimize.brentq(lambda x: np.imag(ratio(x))[0], wa, wb, xtol=1e-12, rtol=1e-12)
        value = np.real(ratio(om))[0]
        if 0 < value <= w_max and abs(np.imag(ratio(om))[0]) <= 1e-6 * max(1.0, value):
            best = min(best, float(value))
    return best


def two_dof_stable(model: LoopModel) -> bool:
    """Whether the 2DOF loop without observer (w = 0) is stable.

    Nyquist: ``C_v P`` has a double pole at s = 0 and no others in the right
    half plane; the closed loop is stable when the net encirclement of -1 by
    ``C_v P(j omega)``, omega from 0+ to inf (half the full contour, the
    indentation around s = 0 closing clockwise through pi), is zero.  Counted
    here through the phase of ``1 + C_v P`` along the positive axis: for a
    stable loop it goes from -pi (the double integrator near 0+) to 0.
    """
    om = _OMEGA
    p = model.parts(1j * om)
    f = 1.0 + p["C_v"] * p["P"]
    turn = np.unwrap(np.angle(f))
    change = turn[-1] - turn[0]
    # stable: change of arg(1 + L) over (0+, inf) equals +pi (-pi at 0+ -> 0 at inf)
    return abs(change - math.pi) < 0.5


def w_limit_table(model: LoopModel, tau_d_ms=(0, 1, 2, 3, 4), mass_ratios=(1.0, 1.5, 2.0, 2.5, 3.0),
                  loop: str = "full") -> dict[str, dict[str, float]]:
    """Stability limit of ``w`` keyed by tau_d in ms and M/M_nominal (strings), as in Fig. 6.

    The true damping stays at ``model.D``; ``model.M`` and ``model.tau_d`` are replaced.
    """
    table: dict[str, dict[str, float]] = {}
    for td in tau_d_ms:
        row = {}
        for ratio in mass_ratios:
            m = replace(model, M=ratio * model.nominal.M, tau_d=td * 1e-3)
            row[f"{ratio:g}"] = w_limit(m, loop)
        table[f"{td:g}"] = row
    return table


#: Loop-breaking points for :func:`loop_gain` with a one-line description each.
BREAK_POINTS = {
    "dob": "observer loop alone, broken at the compensation current (velocity/position loops open)",
    "compensation": "compensation current, with the velocity and position loops closed",
    "controller_output": "2DOF controller output iq_c (velocity + position feedback), observer loop closed",
    "plant_input": "plant input iq* (controller and observer together as one compensator)",
    "velocity": "velocity P loop at iq_c, observer loop closed, position loop open",
    "velocity_no_dob": "velocity P loop at iq_c without observer (w = 0)",
}


def loop_gain(model: LoopModel, w: float, point: str, s: np.ndarray) -> np.ndarray:
    """Open-loop gain ``L(s)`` (negative-feedback convention, closed loop ``1 + L``) at ``point``.

    See :data:`BREAK_POINTS`.  With ``W = w/(1 + tau s)``:

    - ``dob``: ``W (Q P - G_sc)``;
    - ``compensation``: ``W (Q P - G_sc) / (1 + C_v P)``;
    - ``controller_output``: ``C_v P / (1 - W G_sc + W Q P)``;
    - ``plant_input``: ``(C_v + W Q) P / (1 - W G_sc)``;
    - ``velocity``: ``Kvp Kx Kv P / (1 - W G_sc + W Q P)``; ``velocity_no_dob``: ``Kvp Kx Kv P``.
    """
    p = model.parts(s)
    W = w * p["F"]
    dob = 1.0 - W * p["G_sc"] + W * p["Q"] * p["P"]
    kv = model.Kvp * model.nominal.Kx * model.nominal.Kv
    if point == "dob":
        return W * (p["Q"] * p["P"] - p["G_sc"])
    if point == "compensation":
        return W * (p["Q"] * p["P"] - p["G_sc"]) / (1.0 + p["C_v"] * p["P"])
    if point == "controller_output":
        return p["C_v"] * p["P"] / dob
    if point == "plant_input":
        return (p["C_v"] + W * p["Q"]) * p["P"] / (1.0 - W * p["G_sc"])
    if point == "velocity":
        return kv * p["P"] / dob
    if point == "velocity_no_dob":
        return kv * p["P"]
    raise DesignError(f"unknown loop-breaking point {point!r}: expected one of {', '.join(BREAK_POINTS)}")


def margins(model: LoopModel, w: float, point: str) -> Margins:
    """Gain and phase margins of ``loop_gain(model, w, point)`` with the exact dead time."""
    om = _OMEGA

    def L(x):
        return loop_gain(model, w, point, 1j * np.atleast_1d(x))

    g = L(om)
    mag = np.abs(g)
    pm, wc = math.inf, math.nan
    lm = np.log(mag)
    for i in np.nonzero(np.sign(lm[:-1]) != np.sign(lm[1:]))[0]:
        x = optimize.brentq(lambda t: np.log(np.abs(L(t)))[0], om[i], om[i + 1], xtol=1e-12, rtol=1e-12)
        phase = math.degrees(np.angle(L(x))[0])  # in (-180, 180]
        margin = ((phase + 360.0) % 360.0) - 180.0  # 180 + phase, wrapped to [-180, 180)
        if abs(margin) < abs(pm):
            pm, wc = margin, float(x)
    gm, wp, lower = math.inf, math.nan, -math.inf
    im = np.imag(g)
    for i in np.nonzero(np.sign(im[:-1]) != np.sign(im[1:]))[0]:
        if not (np.real(g[i]) < 0 and np.real(g[i + 1]) < 0):
            continue
        x = optimize.brentq(lambda t: np.imag(L(t))[0], om[i], om[i + 1], xtol=1e-12, rtol=1e-12)
        db = -20.0 * math.log10(abs(L(x)[0]))
        if db > 0 and db < gm:
            gm, wp = db, float(x)
        elif db <= 0 and db > lower:
            lower = db
    return Margins(point=point, phase_margin_deg=float(pm), gain_crossover_rad_s=wc, gain_margin_db=float(gm),
                   phase_crossover_rad_s=wp, lower_gain_margin_db=float(lower))
