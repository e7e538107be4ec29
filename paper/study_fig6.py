"""The paper's Fig. 6 by co-simulation: the stability limit of ``w`` from a sweep's table.

Pure functions of the DataFrame that :func:`lpmsm.orchestrator.sweep_run.run_sweep` returns
for ``sweeps/fig6-stability-map.yaml`` (one row per case: the varied values as columns, SI
units, a ``status`` per case), set beside the analytic limits of
:mod:`lpmsm.paper.design_robust`; :func:`plot_fig6` is the only function that imports matplotlib.

How a case counts: :mod:`lpmsm.paper.study_status` (unstable: the sweep's criterion, or a run
that diverged to a non-finite value; undecided: any other failure or a time-out).

The limit of one curve (:func:`stability_limits`): on the sorted ``w`` grid of one (reading,
mass, dead time), ``w_unstable`` is the first unstable ``w`` and ``w_stable`` the largest stable
``w`` below it; the true limit lies in ``(w_stable, w_unstable]``.  No unstable ``w`` on the grid
(``censored``): the limit is above the largest ``w`` simulated, ``w_stable`` is that ``w`` and
``w_unstable`` is NaN.  Stable cases above ``w_unstable`` (``n_stable_above``) would mean the
criterion is not monotone in ``w``; an undecided case below ``w_unstable`` makes the bracket
uncertain (``determined`` False).
"""
from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pandas as pd

from lpmsm.fmus import lpmsm_paper_values as values
from lpmsm.paper import design as core
from lpmsm.paper import design_report
from lpmsm.paper import design_robust as robust
from lpmsm.paper.study_status import stable_cases, undecided_cases, unstable_cases

__all__ = ["SWEEP", "READING", "MASS", "DELAY", "W", "READINGS", "stability_limits", "analytic_limits", "compare",
           "limits_table", "plot_fig6"]

#: The shipped sweep this module reads.
SWEEP = "fig6-stability-map"
#: Columns of the sweep's table: where G_sc acts, true mass [kg], dead time [s], weighting factor [1].
READING, MASS, DELAY, W = "observer.gsc_placement", "plant.M", "connections/plant.iq_ref/delay", "observer.w"
#: Names of the two readings of where G_sc acts (the observer FMU's ``gsc_placement``).
READINGS = {1: "identifier only", 0: "command branch"}


def _bracket(group: pd.DataFrame, w: str) -> dict:
    g = group.sort_values(w)
    ws = g[w].to_numpy(dtype=float)
    unstable = unstable_cases(g).to_numpy()
    undecided = undecided_cases(g).to_numpy()
    stable = stable_cases(g).to_numpy()
    first = int(np.argmax(unstable)) if unstable.any() else len(ws)
    below = stable[:first]
    w_stable = float(ws[:first][below].max()) if below.any() else math.nan
    steps = np.diff(ws)
    return {
        "w_stable": w_stable,
        "w_unstable": float(ws[first]) if first < len(ws) else math.nan,
        "w_max": float(ws.max()),
        "grid_step": float(steps.max()) if steps.size else math.nan,
        "censored": first == len(ws),
        "n_cases": len(ws),
        "n_unstable": int(unstable.sum()),
        "n_undecided": int(undecided.sum()),
        "n_stable_above": int(stable[first:].sum()),
        "determined": not undecided[:first].any(),
    }


def stability_limits(df: pd.DataFrame, *, w: str = W, by: tuple[str, ...] = (READING, MASS, DELAY),
                     nominal_mass: float = values.M) -> pd.DataFrame:
    """The bracket ``(w_stable, w_unstable]`` of the stability limit of ``w`` per group of ``by``.

    Returns one row per group with the ``by`` columns, ``mass_ratio`` (``plant.M / nominal_mass``),
    ``delay_ms`` and the bracket's columns (module docstring): ``w_stable``, ``w_unstable``,
    ``w_max``, ``grid_step`` (largest step of that group's ``w`` grid), ``censored``, ``n_cases``,
    ``n_unstable``, ``n_undecided``, ``n_stable_above``, ``determined``.
    """
    rows = []
    for key, group in df.groupby(list(by), sort=True):
        key = key if isinstance(key, tuple) else (key,)
        row = dict(zip(by, key))
        row.update(_bracket(group, w))
        rows.append(row)
    out = pd.DataFrame(rows)
    if MASS in out:
        out["mass_ratio"] = (out[MASS] / nominal_mass).round(6)
    if DELAY in out:
        out["delay_ms"] = (out[DELAY] * 1e3).round(6)
    return out


def analytic_limits(mass_ratios, delays_ms, readings=(1, 0), *, gains: str = "paper") -> pd.DataFrame:
    """The design library's limits of ``w``: continuous (exact dead time) and sampled at the controller's Ts.

    ``gains`` names the position PI gains (:func:`lpmsm.paper.design_report.pi_gains`); the FMUs run
    the published ones, ``'paper'``.  Damping nominal; full loop (controller, observer and plant).
    Columns ``reading``, ``mass_ratio``, ``delay_ms``, ``continuous``, ``sampled`` (inf: unbounded).
    """
    d = core.design()
    rows = []
    for reading in readings:
        for td in delays_ms:
            models = {kind: design_report.loop_model(d, td * 1e-3, discrete=kind == "sampled", gains=gains,
                                                     gsc_placement=reading)
                      for kind in ("continuous", "sampled")}
            for ratio in mass_ratios:
                row = {"reading": reading, "mass_ratio": float(ratio), "delay_ms": float(td)}
                for kind, m in models.items():
                    row[kind] = robust.w_limit(replace(m, M=ratio * m.nominal.M))
                rows.append(row)
    return pd.DataFrame(rows)


def _outside(limit: float, lo: float, hi: float) -> float:
    """Distance of ``limit`` from the bracket ``(lo, hi]`` (hi NaN: open above; lo NaN: from 0)."""
    lo = 0.0 if math.isnan(lo) else lo
    if limit <= lo:
        return lo - limit
    if not math.isnan(hi) and limit > hi:
        return limit - hi
    return 0.0


def compare(limits: pd.DataFrame, analytic: pd.DataFrame) -> pd.DataFrame:
    """Simulated brackets beside the analytic limits of the same reading, mass ratio and dead time.

    Adds ``continuous`` and ``sampled`` and, for each, ``off_<kind>``: how far the analytic
    limit lies outside the simulated bracket (0 inside it), and ``beyond_step_<kind>``: whether
    that distance exceeds the grid step (the differences docs/studies.md explains).
    """
    keys = ["reading", "mass_ratio", "delay_ms"]
    left, right = limits.rename(columns={READING: "reading"}), analytic.copy()
    right["mass_ratio"], right["delay_ms"] = right["mass_ratio"].round(6), right["delay_ms"].round(6)
    out = left.merge(right, on=keys, how="left", validate="one_to_one")
    for kind in ("continuous", "sampled"):
        off = [_outside(a, lo, hi) for a, lo, hi in zip(out[kind], out["w_stable"], out["w_unstable"])]
        out[f"off_{kind}"] = off
        out[f"beyond_step_{kind}"] = out[f"off_{kind}"] > out["grid_step"] + 1e-12
    return out


def _w(value: float) -> str:
    return "–" if math.isnan(value) else ("inf" if math.isinf(value) else f"{value:.4g}")


def limits_table(cmp: pd.DataFrame) -> list[str]:
    """Markdown lines: simulated bracket against both analytic limits, one row per curve point."""
    lines = ["| reading | M/M_n | dead time [ms] | simulated limit in | continuous | sampled 1 kHz | "
             "sampled outside bracket by |", "|---|---|---|---|---|---|---|"]
    for r in cmp.sort_values(["reading", "delay_ms", "mass_ratio"], ascending=[False, True, True]).itertuples():
        if r.censored:
            bracket = f"> {_w(r.w_max)}"
        elif math.isnan(r.w_stable):
            bracket = f"[0, {_w(r.w_unstable)}]"
        else:
            bracket = f"({_w(r.w_stable)}, {_w(r.w_unstable)}]"
        if not r.determined:
            bracket += " (undecided cases)"
        off = "–" if r.off_sampled == 0 else f"{r.off_sampled:.3f}" + (" **> step**" if r.beyond_step_sampled else "")
        lines.append(f"| {READINGS.get(r.reading, r.reading)} | {r.mass_ratio:g} | {r.delay_ms:g} | {bracket} | "
                     f"{_w(r.continuous)} | {_w(r.sampled)} | {off} |")
    return lines


def plot_fig6(cmp: pd.DataFrame, curves: pd.DataFrame, path, *, w_design: float = values.W) -> None:
    """Draw Fig. 6: one panel per reading; analytic curves (solid continuous, dashed sampled) per dead
    time from ``curves`` (:func:`analytic_limits` on a fine mass grid), the simulated bracket of each
    point of ``cmp`` as a dot with a bar from ``w_stable`` to ``w_unstable`` (a triangle: stable up to ``w_max``)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    readings = [r for r in READINGS if r in set(cmp["reading"])]
    fig, axes = plt.subplots(1, len(readings), figsize=(5.5 * len(readings), 4.5), sharey=True, squeeze=False)
    delays = sorted(set(cmp["delay_ms"]))
    top = 2.2
    for ax, reading in zip(axes[0], readings):
        for k, td in enumerate(delays):
            colour = f"C{k}"
            c = curves[(curves["reading"] == reading) & (curves["delay_ms"] == td)].sort_values("mass_ratio")
            ax.plot(c["mass_ratio"], np.minimum(c["continuous"], 10), "-", color=colour, lw=1.2,
                    label=f"{td:g} ms")
            ax.plot(c["mass_ratio"], np.minimum(c["sampled"], 10), "--", color=colour, lw=1.0)
            s = cmp[(cmp["reading"] == reading) & (cmp["delay_ms"] == td)].sort_values("mass_ratio")
            shift = (k - (len(delays) - 1) / 2) * 0.02  # keep bars of equal masses apart
            for r in s.itertuples():
                x = r.mass_ratio + shift
                if r.censored:
                    ax.plot([x], [r.w_max], marker="^", color=colour, ms=6, ls="none")
                else:
                    lo = 0.0 if math.isnan(r.w_stable) else r.w_stable
                    ax.errorbar([x], [(lo + r.w_unstable) / 2], yerr=[(r.w_unstable - lo) / 2], fmt="o", ms=4,
                                capsize=2, color=colour)
        ax.axhline(w_design, color="k", lw=0.8, ls=":")
        ax.set_xlim(0.9, 3.1)
        ax.set_ylim(0, top)
        ax.set_xlabel("M / M_nominal")
        ax.set_title(f"gsc_placement {reading}: G_sc on the {READINGS[reading]}", fontsize=10)
        ax.grid(True, alpha=0.3)
    axes[0][0].set_ylabel("stability limit of w")
    axes[0][0].legend(title="dead time", fontsize=8, loc="upper right")
    fig.suptitle("Fig. 6 by co-simulation: dots = simulated bracket (bar: last stable to first unstable w; "
                 "triangle: stable at every w simulated);\nlines = analytic limit (solid continuous, dashed sampled "
                 "at 1 kHz); dotted w = 0.5", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
