"""Which loop-breaking point gives the paper's 48.7 deg phase margin at (M, 2 ms, w = 0.5)? (issue 13, section 3)

The paper states the margin without saying where its loop is broken.  This study computes the phase margin at
every point of :data:`lpmsm.paper.design_robust.BREAK_POINTS`, for both readings of the missing Fig. 2 (where
``G_sc`` acts), for the continuous loop (exact dead time, and the first-order Pade of eq. 35, as the paper
models it) and for the sampled loop at the rates of the rate study (1 to 20 kHz: the near-continuous model
at 20 kHz), and names the (reading, point) pairs within :data:`CLOSE` of the published value.  Pure
functions of the design library; no simulation.
"""
from __future__ import annotations

import math
from dataclasses import replace

from lpmsm.paper import design as core
from lpmsm.paper import design_robust as robust
from lpmsm.paper.design_choices import GSC_PLACEMENTS
from lpmsm.paper.design_report import loop_model

__all__ = ["PUBLISHED_DEG", "CLOSE", "RATES_KHZ", "MODELS", "margin_rows", "closest", "margin_section"]

#: The paper's phase margin at (M, tau_d = 2 ms, w = 0.5), Sec. IV-A.
PUBLISHED_DEG = 48.7
#: A margin within this many degrees of the published one counts as giving it.
CLOSE = 1.0
#: Rates of the sampled loop [kHz], as in the rate study.
RATES_KHZ = (1.0, 2.0, 5.0, 10.0, 20.0)
#: The loop models, column names of the table: continuous (exact dead time, Pade), sampled per rate.
MODELS = ("continuous", "Pade-1 (eq. 35)", *(f"sampled {k:g} kHz" for k in RATES_KHZ))


#: Short names of the readings of Fig. 2 (:data:`GSC_PLACEMENTS` has the long ones).
_READING = {0: "G_sc on the command branch", 1: "G_sc on the identifier only"}


def _models(base: robust.LoopModel) -> dict[str, robust.LoopModel]:
    return {"continuous": base, "Pade-1 (eq. 35)": replace(base, delay="pade1"),
            **{f"sampled {k:g} kHz": replace(base, Ts=1e-3 / k) for k in RATES_KHZ}}


def margin_rows(*, tau_d: float = 2e-3, w: float = 0.5) -> list[dict]:
    """One row per (reading, point): ``placement``, ``point`` and the phase margin [deg] per model of
    :data:`MODELS` (``inf``: |L| < 1 everywhere, no gain crossover)."""
    d = core.design()
    rows = []
    for placement in GSC_PLACEMENTS:
        models = _models(loop_model(d, tau_d, gsc_placement=placement))
        for point in robust.BREAK_POINTS:
            rows.append({"placement": placement, "point": point,
                         **{name: robust.margins(m, w, point).phase_margin_deg for name, m in models.items()}})
    return rows


def _gives_it(deg: float) -> bool:
    return math.isfinite(deg) and abs(deg - PUBLISHED_DEG) <= CLOSE


def closest(rows: list[dict]) -> list[tuple[int, str, str, float]]:
    """(placement, point, model, margin) of every margin within :data:`CLOSE` of the published one."""
    return [(r["placement"], r["point"], name, r[name]) for r in rows for name in MODELS if _gives_it(r[name])]


def margin_section(rows: list[dict] | None = None) -> tuple[list[str], dict]:
    """The report's markdown lines and JSON data of the study."""
    rows = margin_rows() if rows is None else rows
    hits = closest(rows)
    lines = [f"### Where is the paper's {PUBLISHED_DEG} deg phase margin? (M, 2 ms dead time, w = 0.5)", "",
             "Phase margin [deg] at every loop-breaking point (`lpmsm.paper.design_robust.BREAK_POINTS`), for both "
             "readings of the missing Fig. 2, the continuous loop (exact dead time; the first-order Pade of eq. 35) "
             "and the sampled loop (controller and observer at the rate, plant behind a zero-order hold; 20 kHz is "
             "the near-continuous model). 'inf': |L| < 1 at every frequency (no crossover); a negative margin: the "
             "loop is unstable there. Bold: within "
             f"{CLOSE:g} deg of the paper.", "",
             "| reading | point | " + " | ".join(MODELS) + " |", "|---|---|" + "---|" * len(MODELS)]
    for r in rows:
        cells = [f"**{r[n]:.2f}**" if _gives_it(r[n]) else f"{r[n]:.2f}" for n in MODELS]
        lines.append(f"| {r['placement']} ({_READING[r['placement']]}) | {r['point']} | " + " | ".join(cells) + " |")
    where = sorted({(p, pt) for p, pt, _, _ in hits})
    verdict = ("No loop-breaking point gives it in either reading." if not where else
               "Only " + "; ".join(f"the {pt} point with reading {p}" for p, pt in where) + " gives it: "
               + ", ".join(f"{m} {v:.2f} deg" for _, _, m, v in hits) + ".")
    lines += ["", verdict, ""]
    return lines, {"published_deg": PUBLISHED_DEG, "close_deg": CLOSE, "rows": rows,
                   "within": [{"placement": p, "point": pt, "model": m, "deg": v} for p, pt, m, v in hits]}
