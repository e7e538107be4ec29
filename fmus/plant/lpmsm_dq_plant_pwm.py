"""The dq plant's switched inverter: three legs on a triangular carrier, with the switches' dead time.

Part of ``LpmsmDqPlant`` (shipped as ``lpmsm_dq_plant_pwm``).  Ramp comparison: leg ``x`` is at
``+V_dc/2`` while its reference ``m_x = u_x / (V_dc/2)`` (clamped to +-1) exceeds a triangular
carrier of period two ticks (``f_ci / 2``, 15 kHz at the paper's 30 kHz PI), at ``-V_dc/2`` otherwise.
The PI samples at the carrier's valley and peak, so within a tick the carrier is monotonic and each
leg switches at most once: on a rising tick it is high for the first ``(1 + m) T / 2``, on a falling
tick for the last ``(1 + m) T / 2``.  Dead time ``t_d``: the incoming switch turns on ``t_d`` late,
and meanwhile the diode of the current's direction conducts, so a leg whose phase current is
positive (negative) reaches ``+V_dc/2`` (``-V_dc/2``) ``t_d`` late.

Over a tick the electrical angle is held (the angle moves by ``pi v T / tau_p``, below 1e-5 rad at
the paper's speeds), so each leg's pulse enters the dq circuit with a constant direction
``2/3 (cos(theta - k), -sin(theta - k))``, ``k = 0, 2 pi/3, -2 pi/3`` (the common mode of the legs
drives no current in the isolated star).  By linearity the tick's end state gains, per leg,
``V_dc`` times the response to a unit voltage held for the pulse: ``Gamma(tau)`` for a pulse that
ends the tick, ``Phi(T - tau) Gamma(tau)`` for one that starts it.  Both are tabulated on 64 pulse
lengths per tick from the exact ZOH of the linear circuit and interpolated linearly (error below
1e-5 of the pulse's effect on the current; docs/fmus.md).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

try:  # inside the project package
    from . import lpmsm_plant_model as rigid
except ImportError:  # inside the FMU
    import lpmsm_dq_rigid_model as rigid

__all__ = ["GRID", "PwmTables", "tables", "switched_response"]

#: Pulse lengths tabulated per tick.
GRID = 64

_C, _S = -0.5, math.sqrt(3.0) / 2.0   # cos and sin of 2 pi / 3


@dataclass(frozen=True, slots=True, kw_only=True)
class PwmTables:
    """Responses at a tick's end to a unit voltage pulse of ``j/GRID`` of a tick, on each axis.

    ``start[j]`` and ``end[j]`` are ``(x, v, iq)`` per volt on the q axis and ``id`` per volt on
    the d axis, for a pulse that starts or ends the tick; ``*_slope[j]`` the differences to ``j + 1``.
    """

    V_dc: float
    dead: float                       # dead time in ticks
    start: tuple[tuple[float, float, float, float], ...]
    end: tuple[tuple[float, float, float, float], ...]
    start_slope: tuple[tuple[float, float, float, float], ...]
    end_slope: tuple[tuple[float, float, float, float], ...]


def _response(drive, Ld: float, dt: float) -> tuple[tuple[float, ...], float, float]:
    """``Phi`` (3x3 row-major) of the q circuit with the mechanics, and the q and d input responses over ``dt``."""
    if dt == 0.0:
        return (1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0), (0.0, 0.0, 0.0), (1.0, 0.0)
    phi, gam = rigid.zoh(drive, dt)
    a = math.exp(-drive.R * dt / Ld)
    b = (1.0 - a) / drive.R if drive.R > 0.0 else dt / Ld
    return phi, (gam[0], gam[2], gam[4]), (a, b)


def tables(drive, Ld: float, T: float, *, V_dc: float | None = None, t_dead: float = 0.0) -> PwmTables:
    """Tabulate the pulse responses over a tick of ``T`` s (``drive``: the rigid plant's parameters)."""
    steps = [_response(drive, Ld, j * T / GRID) for j in range(GRID + 1)]
    start, end = [], []
    for j in range(GRID + 1):
        _, gq, (_, bd) = steps[j]
        phi, _, (ad, _) = steps[GRID - j]
        end.append((gq[0], gq[1], gq[2], bd))
        start.append((sum(phi[c] * gq[c] for c in range(3)),
                      sum(phi[3 + c] * gq[c] for c in range(3)),
                      sum(phi[6 + c] * gq[c] for c in range(3)), ad * bd))

    def slope(tab):
        return tuple(tuple(b - a for a, b in zip(tab[j], tab[j + 1])) for j in range(GRID))

    return PwmTables(V_dc=float(V_dc) if V_dc is not None else 0.0, dead=t_dead / T, start=tuple(start),
                     end=tuple(end), start_slope=slope(start), end_slope=slope(end))


def switched_response(t: PwmTables, theta: float, ud: float, uq: float, i_d: float, i_q: float,
                      rising: bool) -> tuple[float, float, float, float]:
    """Change of ``(x, v, iq, id)`` at the tick's end caused by the three legs' pulses over the tick.

    ``ud``, ``uq``: the PI's voltages [V]; ``i_d``, ``i_q``: the currents at the tick [A] (their
    phase currents' signs set the dead time's effect); ``rising``: the carrier rises over this tick.
    """
    c, s = math.cos(theta), math.sin(theta)
    half = 0.5 * t.V_dc
    scale = t.V_dc * (2.0 / 3.0)
    base, grad = (t.start, t.start_slope) if rising else (t.end, t.end_slope)
    dead = t.dead
    ox = ov = oi = od = 0.0
    for cx, sx in ((c, s), (c * _C + s * _S, s * _C - c * _S), (c * _C - s * _S, s * _C + c * _S)):
        m = (ud * cx - uq * sx) / half       # the leg's reference against the carrier
        duty = 0.5 * (1.0 + (1.0 if m > 1.0 else -1.0 if m < -1.0 else m))
        if dead and 0.0 < duty < 1.0:
            i_x = i_d * cx - i_q * sx
            if rising and i_x < 0.0:         # the falling edge waits for the lower switch: high longer
                duty = min(1.0, duty + dead)
            elif not rising and i_x > 0.0:   # the rising edge waits for the upper switch: high shorter
                duty = max(0.0, duty - dead)
        pos = duty * GRID
        j = int(pos)
        if j >= GRID:
            j = GRID - 1
        f = pos - j
        bx, bv, bi, bd = base[j]
        gx, gv, gi, gd = grad[j]
        kq, kd = -scale * sx, scale * cx      # the leg's direction in dq, times V_dc
        ox += kq * (bx + f * gx)
        ov += kq * (bv + f * gv)
        oi += kq * (bi + f * gi)
        od += kd * (bd + f * gd)
    return ox, ov, oi, od
