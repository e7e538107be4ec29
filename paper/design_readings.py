"""Readings of the printed paper's PI design (eq. 18-31), to find what produced eq. (31).

Not part of the design: these functions reproduce the paper's text literally,
misprints included, so that ``lpmsm design`` can show which reading gives the
published ``Kpp = 11.7927, Kpi = 300.7061``.  Not shipped in the FMUs.
"""
from __future__ import annotations

from dataclasses import replace

import numpy as np
from scipy import optimize

from lpmsm.paper import design as core

__all__ = ["literal_eq29_30", "printed_coefficients_design", "paper_readings"]


def literal_eq29_30(plant: core.PlantEstimate, Kvp: float, omega: float, dip_volts: float,
                    t_rd: float) -> tuple[float, float] | None:
    """Solve eq. (29)-(30) exactly as printed: the impulse response (25), its extremum (26)-(27), 0.9 (28).

    ``dip_volts`` is the dip in the paper's volt units (``Kx`` times metres),
    the units of ``H_dd`` with ``c1 = b Kx``.  Returns ``(Kpp, Kpi)`` or None
    if the equations have no solution near the published gains.
    """
    def reduced(kpp, kpi):
        b1, s1, s0 = core.reduced_model(*core.regulation_coefficients(plant, Kvp, kpp, kpi), omega)
        root = np.sqrt(complex(s1 * s1 - 4 * s0))
        return (s1 + root) / 2, (s1 - root) / 2, b1

    def f(p):
        try:
            a1, a2, b1 = reduced(*np.exp(p))
        except core.DesignError:
            return [1.0, 1.0]
        r = a1 / a2
        x_m = -b1 / (a1 - a2) * (a1 * r ** (-2 * a1 / (a1 - a2)) - a2 * r ** (-2 * a2 / (a1 - a2)))  # (26)
        x_r = -b1 / (a1 - a2) * (a1 * np.exp(-a1 * t_rd) - a2 * np.exp(-a2 * t_rd))                # (28)
        return [(x_m.real - dip_volts) / dip_volts, (0.9 * x_m.real - x_r.real) / dip_volts]       # (29)-(30)

    with np.errstate(all="ignore"):
        sol = optimize.root(f, np.log([core.PAPER_KPP, core.PAPER_KPI]), method="hybr")
        residual = f(sol.x)
    if not sol.success or not all(np.isfinite(residual)) or max(abs(v) for v in residual) > 1e-9:
        return None
    kpp, kpi = np.exp(sol.x)
    return float(kpp), float(kpi)


def printed_coefficients_design(spec: core.DesignSpec) -> core.PiDesign:
    """Reduced-model design with the printed eq. (18)-(20), d2 = 171.4647 and d1/Kpp = 1589.6465.

    Those numbers follow from eq. (16) with ``Kvp = 1589.6465/(Kt b Kx)``
    (about 2.041, not 2.407); the design is run with that gain.
    """
    p = spec.plant
    kvp_printed = 1589.6465 * p.M / (p.Kt * p.Kx)
    return core.pi_reduced(p, kvp_printed, core.reference_pole(spec.t_rc, spec.rise_fraction), spec)


def _gains_or_none(spec: core.DesignSpec, d: core.Design) -> dict | None:
    """Reduced-model gains for ``spec`` (correct step response), or None if unmeetable."""
    try:
        pi = core.pi_reduced(spec.plant, d.Kvp, d.mu_dr, spec)
    except core.DesignError:
        return None
    return {"Kpp": pi.Kpp, "Kpi": pi.Kpi}


def paper_readings(spec: core.DesignSpec | None = None, d: core.Design | None = None) -> dict:
    """Gains and responses of the readings of the printed design (SI, dip in m).

    ``d`` is ``core.design(spec)`` if already computed.  A reading without a
    solution for ``spec`` is None.
    """
    spec = core.DesignSpec() if spec is None else spec
    d = core.design(spec) if d is None else d
    p = spec.plant
    try:
        r = core.reduced_regulation_response(p, d.Kvp, core.PAPER_KPP, core.PAPER_KPI, d.mu_dr,
                                             spec.load_step, spec.restore_fraction)
        on_reduced = {"dip_m": r.dip, "dip_time_s": r.dip_time, "restore_s": r.restore_time}
    except core.DesignError:
        on_reduced = None
    literal = literal_eq29_30(p, d.Kvp, d.mu_dr, spec.dip * p.Kx, spec.restore_time)
    try:
        printed = printed_coefficients_design(spec)
        printed_gains = {"Kvp": 1589.6465 * p.M / (p.Kt * p.Kx), "Kpp": printed.Kpp, "Kpi": printed.Kpi}
    except core.DesignError:
        printed_gains = None
    return {
        "paper_gains_on_reduced_model": on_reduced,
        "literal_eq29_30": None if literal is None else {"Kpp": literal[0], "Kpi": literal[1]},
        "printed_d2_171": printed_gains,
        "step_response_restore_0p9": _gains_or_none(replace(spec, restore_fraction=0.9), d),
        "step_response_Kvp_2407": {"Kpp": d.reduced.Kpp, "Kpi": d.reduced.Kpi,
                                   "Kpp_rel": d.reduced.Kpp / core.PAPER_KPP - 1,
                                   "Kpi_rel": d.reduced.Kpi / core.PAPER_KPI - 1},
    }


if __name__ == "__main__":  # pragma: no cover
    import json
    print(json.dumps(paper_readings(), indent=1))
