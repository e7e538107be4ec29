"""The trade-off of the weighting factor ``w``, from the table of ``sweeps/w-tradeoff.yaml``.

Pure functions of the DataFrame of :func:`lpmsm.orchestrator.sweep_run.run_sweep`;
:func:`plot_tradeoff` is the only function that imports matplotlib.  Each curve is one scheme
(``identifier.identify`` 0: 2DOFC + robust, 1: proposed), one true mass and one dead time, traced by
``w``: the tracking-error 2-norm against the peak current command and against its peak rate, the
largest change of the command in one 1 ms sample per second, over the whole run
(``peak_current_rate``: mostly the first sample's jump from 0 to the feedforward's answer to the
step) and from 1 ms on (``peak_current_rate_after_1ms``: what the feedback and the observer add).
Unstable cases (:mod:`lpmsm.paper.study_status`) are kept and marked: their numbers are those of
a limit cycle at the current limit.
"""
from __future__ import annotations

import math

import numpy as np
import pandas as pd

from lpmsm.fmus import lpmsm_paper_values as values
from lpmsm.paper.cases import PAPER_UNITS
from lpmsm.paper.study_status import undecided_cases, unstable_cases

__all__ = ["SWEEP", "SCHEME_NAMES", "CURVE", "curves", "best_w", "best_w_lines", "plot_tradeoff"]

SWEEP = "w-tradeoff"
SCHEME_NAMES = {0: "2DOFC + robust", 1: "proposed"}
#: Columns that name one curve of the trade-off (w runs along it).
CURVE = ("scheme", "mass_ratio", "delay_ms")
_NORM_UNIT, _NORM_FACTOR = PAPER_UNITS["tracking_error_2norm"]


def curves(df: pd.DataFrame, *, nominal_mass: float = values.M) -> pd.DataFrame:
    """A copy sorted by curve and ``w`` with ``scheme``, ``mass_ratio``, ``delay_ms``, ``w``,
    ``unstable`` and ``undecided`` columns, and the peak current as a magnitude."""
    out = df.copy()
    out["scheme"] = out["identifier.identify"].astype(int).map(SCHEME_NAMES)
    out["mass_ratio"] = (out["plant.M"] / nominal_mass).round(6)
    out["delay_ms"] = (out["connections/plant.iq_ref/delay"] * 1e3).round(6)
    out["w"] = out["observer.w"].astype(float)
    out["peak_current_command"] = out["peak_current_command"].abs()
    out["unstable"] = unstable_cases(out)
    out["undecided"] = undecided_cases(out)
    return out.sort_values([*CURVE, "w"]).reset_index(drop=True)


def best_w(c: pd.DataFrame) -> pd.DataFrame:
    """Per curve of a :func:`curves` table: the stable ``w`` of least 2-norm with its peak current
    and rate, the 2-norm at ``w = 0`` for reference, and the largest stable ``w`` below the first
    unstable one (NaN where none)."""
    rows = []
    for key, g in c.groupby(list(CURVE), sort=False):
        stable = g[~g["unstable"] & ~g["undecided"]]
        first = g.loc[g["unstable"], "w"].min() if g["unstable"].any() else math.inf
        below = stable[stable["w"] < first]
        row = dict(zip(CURVE, key))
        row["norm_w0"] = float(g.loc[g["w"] == g["w"].min(), "tracking_error_2norm"].iloc[0])
        if len(below):
            b = below.loc[below["tracking_error_2norm"].idxmin()]
            row.update(w_best=float(b["w"]), norm_best=float(b["tracking_error_2norm"]),
                       peak_best=float(b["peak_current_command"]), rate_best=float(b["peak_current_rate"]),
                       late_rate_best=float(b["peak_current_rate_after_1ms"]), w_stable_max=float(below["w"].max()))
        else:
            row.update(w_best=math.nan, norm_best=math.nan, peak_best=math.nan, rate_best=math.nan,
                       late_rate_best=math.nan, w_stable_max=math.nan)
        row["w_first_unstable"] = first if math.isfinite(first) else math.nan
        rows.append(row)
    return pd.DataFrame(rows)


def best_w_lines(b: pd.DataFrame) -> list[str]:
    """Markdown lines of :func:`best_w`."""
    lines = [f"| scheme | M/M_n | dead time [ms] | 2-norm at w = 0 [{_NORM_UNIT}] | best stable w | "
             f"its 2-norm [{_NORM_UNIT}] | its peak current [A] | its peak rate [A/s] | from 1 ms on [A/s] | "
             "first unstable w |", "|---|---|---|---|---|---|---|---|---|---|"]
    f = lambda x, fmt: "–" if math.isnan(x) else format(x, fmt)  # noqa: E731
    for r in b.itertuples():
        lines.append(f"| {r.scheme} | {r.mass_ratio:g} | {r.delay_ms:g} | {r.norm_w0 * _NORM_FACTOR:.4g} | "
                     f"{f(r.w_best, 'g')} | {f(r.norm_best * _NORM_FACTOR, '.4g')} | {f(r.peak_best, '.4g')} | "
                     f"{f(r.rate_best, '.4g')} | {f(r.late_rate_best, '.4g')} | {f(r.w_first_unstable, 'g')} |")
    return lines


def plot_tradeoff(c: pd.DataFrame, path) -> None:
    """One row of panels per scheme: 2-norm against peak current, peak current rate and that rate from
    1 ms on, one line per (mass, dead time) traced by ``w``; unstable cases as crosses."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    schemes = [s for s in SCHEME_NAMES.values() if s in set(c["scheme"])]
    xs = {"peak_current_command": "peak current command [A]", "peak_current_rate": "peak current rate [A/s]",
          "peak_current_rate_after_1ms": "peak current rate from 1 ms on [A/s]"}
    fig, axes = plt.subplots(len(schemes), len(xs), figsize=(5.5 * len(xs), 4 * len(schemes)), squeeze=False)
    for row, scheme in zip(axes, schemes):
        part = c[c["scheme"] == scheme]
        for k, ((ratio, td), g) in enumerate(part.groupby(["mass_ratio", "delay_ms"], sort=True)):
            ok = g[~g["unstable"] & ~g["undecided"]]
            bad = g[g["unstable"]]
            for ax, x in zip(row, xs):
                ax.plot(ok[x], ok["tracking_error_2norm"] * _NORM_FACTOR, "o-", ms=3, color=f"C{k}",
                        label=f"M/M_n = {ratio:g}, {td:g} ms")
                ax.plot(bad[x], bad["tracking_error_2norm"] * _NORM_FACTOR, "x", ms=5, color=f"C{k}")
                for _, p in ok[np.isclose(ok["w"] * 10, np.round(ok["w"] * 10))].iterrows():
                    if p["w"] in (0.0, 0.5) or np.isclose(p["w"], ok["w"].max()):
                        ax.annotate(f"{p['w']:g}", (p[x], p["tracking_error_2norm"] * _NORM_FACTOR), fontsize=6)
        for ax, xlabel in zip(row, xs.values()):
            ax.set_yscale("log")
            ax.set_xlabel(xlabel)
            ax.set_ylabel(f"2-norm [{_NORM_UNIT}]")
            ax.set_title(scheme, fontsize=10)
            ax.grid(True, alpha=0.3)
        row[0].legend(fontsize=7)
    fig.suptitle("w trade-off, w = 0..0.9 along each line (labels: w), crosses: unstable (limit cycle at 7.5 A)",
                 fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
