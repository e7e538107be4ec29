"""Robustness of the three schemes to plant uncertainty, from the table of ``sweeps/robustness-montecarlo.yaml``.

Pure functions of the DataFrame of :func:`lpmsm.orchestrator.sweep_run.run_sweep`; :func:`plot_cdfs`
is the only function that imports matplotlib.  The scheme of a row is read from its zipped start
values (:data:`SCHEMES`); the identified mass error is

.. math:: \\epsilon_M = \\widehat{\\Delta M}(t_{end}) - (M - M_n)

in kg (the identifier's final estimate against the true mass change; only the proposed scheme
identifies, the others' ``dM_hat`` stays 0 and their error is not shown).  Cases count as stable,
unstable or undecided as :mod:`lpmsm.paper.study_status` says; percentiles are over the stable and
unstable cases together (an unstable case's 2-norm and peak current are outcomes too), with the
share of unstable cases beside them, except for the quantities of :data:`STABLE_ONLY` (the mass
error: over the stable cases).
"""
from __future__ import annotations

import math

import numpy as np
import pandas as pd

from lpmsm.fmus import lpmsm_paper_values as values
from lpmsm.paper.cases import PAPER_UNITS
from lpmsm.paper.study_status import undecided_cases, unstable_cases

__all__ = ["SWEEP", "SCHEMES", "SCHEME_KEYS", "METRICS", "PERCENTILES", "STABLE_ONLY", "with_scheme", "percentile_table",
           "percentile_lines", "plot_cdfs"]

SWEEP = "robustness-montecarlo"
#: Start values that select each scheme, in the order of :data:`SCHEME_KEYS`.
SCHEME_KEYS = ("observer.w", "identifier.identify", "controller.adapt_ffc")
SCHEMES = {"2DOFC": (0.0, 0, False), "2DOFC + robust": (0.5, 0, False), "proposed": (0.5, 1, True)}
#: Quantities of the study: column, label, unit shown, factor from SI.
METRICS = {
    "tracking_error_2norm": ("tracking-error 2-norm", *PAPER_UNITS["tracking_error_2norm"]),
    "peak_current_command": ("peak current command", "A", 1.0),
    "dM_error": ("identified mass error (proposed)", "kg", 1.0),
}
PERCENTILES = (5, 50, 95, 100)
#: Quantities whose percentiles are over the stable cases only (an identifier in a limit cycle
#: estimates nothing).
STABLE_ONLY = frozenset({"dM_error"})


def with_scheme(df: pd.DataFrame, *, nominal_mass: float = values.M) -> pd.DataFrame:
    """A copy with ``scheme`` (name from :data:`SCHEMES`, '' if none matches), ``dM_error`` [kg]
    (NaN where the scheme does not identify), ``unstable`` and ``undecided`` columns; the peak
    current as a magnitude."""
    out = df.copy()
    out["scheme"] = ""
    for name, settings in SCHEMES.items():
        hit = np.ones(len(out), dtype=bool)
        for key, value in zip(SCHEME_KEYS, settings):
            hit &= (out[key].astype(float) == float(value)).to_numpy()
        out.loc[hit, "scheme"] = name
    identifies = out["identifier.identify"].astype(float) > 0
    out["dM_error"] = np.where(identifies, out["dM_hat_final"] - (out["plant.M"] - nominal_mass), math.nan)
    out["peak_current_command"] = out["peak_current_command"].abs()
    out["unstable"] = unstable_cases(out)
    out["undecided"] = undecided_cases(out)
    return out


def percentile_table(df: pd.DataFrame, *, percentiles=PERCENTILES) -> pd.DataFrame:
    """Percentiles per scheme and quantity of a :func:`with_scheme` table (SI units), the case count
    ``n`` (decided cases with a finite value) and the share of unstable cases ``unstable``."""
    rows = []
    for scheme in SCHEMES:
        decided = df[(df["scheme"] == scheme) & ~df["undecided"]]
        for column in METRICS:
            part = decided[~decided["unstable"]] if column in STABLE_ONLY else decided
            x = part[column].to_numpy(dtype=float)
            x = x[np.isfinite(x)]
            if x.size == 0:
                continue
            row = {"scheme": scheme, "quantity": column, "n": int(x.size),
                   "unstable": float(decided["unstable"].mean()),
                   "undecided": int((df["scheme"] == scheme).sum() - len(decided))}
            row.update({f"p{p:g}": float(np.percentile(x, p)) for p in percentiles})
            rows.append(row)
    return pd.DataFrame(rows)


def percentile_lines(table: pd.DataFrame) -> list[str]:
    """Markdown lines of :func:`percentile_table`, in the report's units."""
    ps = [c for c in table.columns if c.startswith("p")]
    head = " | ".join("max" if c == "p100" else c.replace("p", "P") for c in ps)
    lines = [f"| scheme | quantity | unit | n | unstable | {head} |", "|---|---|---|---|---|" + "---|" * len(ps)]
    for r in table.itertuples():
        label, unit, factor = METRICS[r.quantity]
        cells = " | ".join(f"{getattr(r, c) * factor:.4g}" for c in ps)
        lines.append(f"| {r.scheme} | {label} | {unit} | {r.n} | {100 * r.unstable:.1f} % | {cells} |")
    return lines


def plot_cdfs(df: pd.DataFrame, path) -> None:
    """Empirical CDFs of the study's quantities, one panel each, one line per scheme (:func:`with_scheme` table)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, len(METRICS), figsize=(5 * len(METRICS), 4))
    for ax, (column, (label, unit, factor)) in zip(axes, METRICS.items()):
        for k, scheme in enumerate(SCHEMES):
            part = df[(df["scheme"] == scheme) & ~df["undecided"]]
            share = 100 * part["unstable"].mean()
            if column in STABLE_ONLY:
                part = part[~part["unstable"]]
            x = np.sort(part[column].to_numpy(dtype=float) * factor)
            x = x[np.isfinite(x)]
            if x.size == 0:
                continue
            ax.step(x, np.arange(1, x.size + 1) / x.size, where="post", color=f"C{k}",
                    label=f"{scheme} ({share:.0f} % unstable)")
        if column == "tracking_error_2norm":
            ax.set_xscale("log")
        ax.set_xlabel(f"{label} [{unit}]")
        ax.set_ylabel("fraction of cases")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7, loc="lower right")
    n = int((df["scheme"] == next(iter(SCHEMES))).sum())
    fig.suptitle(f"Monte Carlo over M in [M, 3M], D +-50 %, Kt +-10 %, load 0..5 N, dead time 0..3 ms "
                 f"({n} cases per scheme)", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
