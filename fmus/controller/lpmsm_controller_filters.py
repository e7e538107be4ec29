"""Runtime design functions of the 2-DOF controller: what ``TwoDofController`` computes its filters with.

Pure Python floats (no numpy, no scipy, no FMI imports): shipped inside the
controller FMU as the top-level module ``lpmsm_controller_filters`` beside
``lpmsm_controller_model``; importable in the project as
``lpmsm.fmus.controller.lpmsm_controller_filters``.  The offline design of
Section III that needs numpy and scipy (PI gains, regulation responses, the
whole :func:`~lpmsm.paper.design.design`) is :mod:`lpmsm.paper.design`, which
builds on these functions.

Units are SI: positions in m, velocities in m/s, currents in A, forces in N.
The paper's volt scaling appears only at the sensors: ``Kx`` [V/m] turns a
position into the paper's position signal, ``Kx*Kv`` [V/(m/s)] a velocity
into the sensed velocity signal.  The feedforward filter ``G_fc`` of eq. (11)
maps a position command in volts (``Kx * x_cmd``) to a velocity command in
volts; the P velocity controller ``Kvp`` [A/V] turns a velocity error in
volts into a current command in A.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

try:  # inside the project package
    from .. import lpmsm_paper_values as paper
except ImportError:  # inside the FMU: fmus/lpmsm_paper_values.py, shipped under this FMU's own name
    import lpmsm_controller_paper_values as paper

__all__ = [
    "DesignError",
    "PlantEstimate",
    "velocity_gain",
    "reference_pole",
    "reference_model_continuous",
    "ffc_derivative_weights",
    "ffc_continuous",
    "tustin",
]


class DesignError(ValueError):
    """A design specification cannot be met (raised instead of returning NaN)."""


@dataclass(frozen=True, slots=True, kw_only=True)
class PlantEstimate:
    """Nominal plant estimates and sensing factors (paper eq. 2-3).

    Parameters
    ----------
    M : float
        Moving mass in kg.
    D : float
        Viscous damping in kg/s (N s/m).
    Kt : float
        Force constant in N/A.
    Kx : float
        Position sensing factor in V/m (1 cm -> 1 V).
    Kv : float
        Velocity sensing factor applied after ``Kx`` (sensed velocity is
        ``Kx*Kv*v`` volts, so 10 cm/s -> 1 V), dimensionless [s].
    """

    M: float = paper.M
    D: float = paper.D
    Kt: float = paper.KT
    Kx: float = paper.KX
    Kv: float = paper.KV


def velocity_gain(plant: PlantEstimate, mu_v: float) -> float:
    """P velocity gain ``Kvp`` [A/V] placing the velocity-loop pole at ``mu_v``.

    .. math:: \\mu_v = D/M + K_t K_{vp} K_x K_v / M  \\qquad (5)
    """
    a = plant.D / plant.M
    if mu_v <= a:
        raise DesignError(
            f"velocity-loop pole mu_v={mu_v:g} rad/s must exceed the open-loop pole D/M={a:g} rad/s"
        )
    return (mu_v - a) * plant.M / (plant.Kt * plant.Kx * plant.Kv)


def reference_pole(t_rc: float, fraction: float = 0.9) -> float:
    """Repeated pole ``mu_dr`` [rad/s] of ``G_dr = (mu/(s+mu))^2`` reaching ``fraction`` at ``t_rc``.

    Solves eq. (10), ``fraction = 1 - (1 + u) exp(-u)`` with ``u = mu_dr t_rc``,
    by Newton iteration on ``u`` (the left side is monotonic in ``u``).
    """
    if not t_rc > 0:
        raise DesignError(f"tracking time t_rc={t_rc!r} s must be positive")
    if not 0.0 < fraction < 1.0:
        raise DesignError(f"response fraction {fraction!r} must lie in (0, 1)")
    u = 4.0
    for _ in range(100):
        g = 1.0 - (1.0 + u) * math.exp(-u) - fraction
        dg = u * math.exp(-u)
        step = g / dg
        u -= step
        u = max(u, 1e-9)
        if abs(step) < 1e-14 * u:
            break
    return u / t_rc


def reference_model_continuous(mu_dr: float) -> tuple[list[float], list[float]]:
    """Reference model ``G_dr(s) = mu_dr^2 / (s + mu_dr)^2`` (eq. 7) as (num, den), descending powers of s."""
    return [mu_dr * mu_dr], [1.0, 2.0 * mu_dr, mu_dr * mu_dr]


def ffc_derivative_weights(plant: PlantEstimate, Kvp: float, M: float | None = None,
                           D: float | None = None) -> tuple[float, float]:
    """Weights ``(k2, k1)`` with ``G_fc(s) = (k2 s^2 + k1 s) G_dr(s)``, eq. (11).

    ``k2 = M / (Kvp Kt Kx)`` and ``k1 = (D + Kvp Kt Kx Kv) / (Kvp Kt Kx)``, both
    in V s^2/V and V s/V.  ``M`` and ``D`` default to the nominal estimates;
    the adapted feedforward (eq. 36-37) passes ``M_eq`` and ``D_eq``.
    """
    M = plant.M if M is None else M
    D = plant.D if D is None else D
    g = Kvp * plant.Kt * plant.Kx
    return M / g, (D + Kvp * plant.Kt * plant.Kx * plant.Kv) / g


def ffc_continuous(plant: PlantEstimate, Kvp: float, mu_dr: float, M: float | None = None,
                   D: float | None = None) -> tuple[list[float], list[float]]:
    """Realizable command feedforward ``G_fc(s)`` of eq. (11) as (num, den).

    .. math:: G_{fc}(s) = \\frac{\\mu_{dr}^2 [M s^2 + (D + K_{vp} K_t K_x K_v) s]}
              {K_{vp} K_t K_x (s + \\mu_{dr})^2}

    Input: position command in volts; output: velocity command in volts.
    """
    k2, k1 = ffc_derivative_weights(plant, Kvp, M, D)
    m2 = mu_dr * mu_dr
    return [m2 * k2, m2 * k1, 0.0], [1.0, 2.0 * mu_dr, m2]


def tustin(num: list[float], den: list[float], Ts: float) -> tuple[list[float], list[float]]:
    """Bilinear (Tustin) transform of a proper ``num(s)/den(s)`` of order <= 2.

    Substitutes ``s = (2/Ts) (z - 1)/(z + 1)`` and returns ``(b, a)`` in
    descending powers of z (equivalently ascending powers of z^-1) with
    ``a[0] = 1`` and ``len(b) == len(a) == len(den)``.
    """
    n = len(den) - 1
    if n not in (1, 2) or len(num) > len(den):
        raise DesignError(f"tustin() handles proper transfer functions of order 1 or 2, got num={num}, den={den}")
    num = [0.0] * (len(den) - len(num)) + list(num)
    k = 2.0 / Ts
    if n == 1:
        def sub(c):
            c1, c0 = c
            return [c1 * k + c0, -c1 * k + c0]
    else:
        def sub(c):
            c2, c1, c0 = c
            kk = k * k
            return [c2 * kk + c1 * k + c0, 2.0 * c0 - 2.0 * c2 * kk, c2 * kk - c1 * k + c0]
    b, a = sub(num), sub(den)
    a0 = a[0]
    return [x / a0 for x in b], [x / a0 for x in a]
