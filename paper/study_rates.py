"""At what rate were the paper's simulations made? (issue 13, section 1), from the tables of ``sweeps/rate-*.yaml``.

Each sweep runs one simulated figure's cases (Figs. 3a, 3b, 7, 8, 11) with the controller and the
observer sampled at 1, 2, 5, 10 and 20 kHz (``controller.Ts``, ``observer.Ts`` and the steps zipped, as
``scenarios/parts/rate-*.yaml`` set them) and the plant's current loop either its 30 kHz PI loop or
ideal (``plant.ideal_current_loop``: I_q = I_q* at once, what a continuous-time simulation of the
paper's block diagram amounts to).  Two readings are named:

* **digital**: 1 kHz with the 30 kHz PI current loop, the drive of Sec. II (the report's cases);
* **near-continuous**: the highest rate simulated with the ideal current loop.

Pure functions of the DataFrames of :func:`lpmsm.orchestrator.sweep_run.run_sweep`; :func:`plot_rates`
is the only function that imports matplotlib.
"""
from __future__ import annotations

import math

import numpy as np
import pandas as pd

from lpmsm.paper.cases import PAPER_UNITS, case

__all__ = ["SWEEPS", "FIGURE_OF", "RATE_KEYS", "REDUCED_RATES", "LOOPS", "tidy", "quantity_table",
           "figure_verdicts", "table_lines", "verdict_lines", "reduce_rates", "plot_rates"]

#: The shipped sweeps this module reads, one per simulated figure, and the figure each one is.
SWEEPS = ("rate-fig3a", "rate-fig3b", "rate-fig7", "rate-fig7-known-mass", "rate-fig8", "rate-fig11")
FIGURE_OF = {"rate-fig3a": "Fig. 3a", "rate-fig3b": "Fig. 3b", "rate-fig7": "Fig. 7", "rate-fig7-known-mass": "Fig. 7, dM known in advance",
             "rate-fig8": "Fig. 8", "rate-fig11": "Fig. 11"}
#: Suffix of a rate sweep of scheme d with the mass change known from t = 0 (case ``<fig>d_oracle``).
KNOWN_MASS = "-known-mass"
#: The keys of the rate factor (one zip), and the rates [kHz] the report's reduced grid keeps of it.
RATE_KEYS = ("controller.Ts", "observer.Ts", "identifier.Ts", "fmus/controller/step", "fmus/observer/step",
             "fmus/identifier/step", "fmus/plant/step", "record/interval")
REDUCED_RATES = (1.0, 5.0, 20.0)
LOOP_KEY = "plant.ideal_current_loop"
#: Names of the two current-loop choices (``plant.ideal_current_loop`` false / true).
LOOPS = {False: "PI 30 kHz", True: "ideal"}
#: The cases with published values whose numbers are tabled even without one (``–``) and the metrics shown.
SHOWN_UNPUBLISHED = ("tracking_error_2norm", "max_dip")
#: The scheme keys the sweeps of Figs. 7, 8 and 11 zip.
SCHEME_KEYS = ("observer.w", "controller.w", "identifier.identify", "controller.adapt_ffc", "observer.use_gsc",
               "identifier.use_gsc")
_NOT_METRICS = {"case", "case_hash", "status", "error", "wall_time_s", "worker", "attempts", LOOP_KEY, *RATE_KEYS,
                *SCHEME_KEYS}


def _case_id(sweep: str, row) -> str:
    """The report's case id of one row of sweep ``sweep`` (the scheme from the observer's settings)."""
    fig = sweep.removeprefix("rate-")
    if fig.endswith(KNOWN_MASS):
        return f"{fig.removesuffix(KNOWN_MASS)}d_oracle"
    if fig in ("fig3a", "fig3b"):
        return fig
    if float(row["observer.w"]) == 0.0:
        scheme = "b"
    elif int(row["identifier.identify"]) == 0:
        scheme = "c"
    else:
        scheme = "d"
    gsc1 = "observer.use_gsc" in row and not bool(row["observer.use_gsc"])
    return f"{fig}{scheme}" + ("_gsc1" if gsc1 else "")


def _bool(v) -> bool:
    return v if isinstance(v, (bool, np.bool_)) else str(v).strip().lower() in ("true", "1", "1.0")


def tidy(frames: dict[str, pd.DataFrame]) -> pd.DataFrame:
    """One row per (case, rate, current loop, metric): ``sweep``, ``figure``, ``case``, ``rate_khz``,
    ``loop``, ``quantity``, ``value`` (SI), ``status``."""
    rows = []
    for sweep, df in frames.items():
        metrics = [c for c in df.columns if c not in _NOT_METRICS]
        for _, r in df.iterrows():
            base = {"sweep": sweep, "figure": FIGURE_OF.get(sweep, sweep), "case": _case_id(sweep, r),
                    "rate_khz": round(1e-3 / float(r["controller.Ts"]), 6), "loop": LOOPS[_bool(r[LOOP_KEY])],
                    "status": r["status"]}
            for m in metrics:
                rows.append({**base, "quantity": m, "value": float(r[m])})
    return pd.DataFrame(rows)


def _rel(value: float, paper: float) -> float:
    """|value - paper| / |paper| (the absolute difference where the paper's value is 0)."""
    return abs(value - paper) / abs(paper) if paper != 0.0 else abs(value - paper)


def quantity_table(t: pd.DataFrame) -> pd.DataFrame:
    """One row per (case, quantity) published (and the :data:`SHOWN_UNPUBLISHED` ones): ``figure``, ``case``,
    ``quantity``, ``kind``, ``paper`` (NaN if none), one column per reading ``"LOOP @ R kHz"``, ``closest``
    (the reading nearest the paper) and ``digital`` / ``continuous`` (the two named readings' values)."""
    readings = sorted({(lp, r) for lp, r in zip(t["loop"], t["rate_khz"])}, key=lambda k: (k[0] != LOOPS[False], k[1]))
    names = [f"{lp} @ {r:g} kHz" for lp, r in readings]
    top = max(r for _, r in readings)
    rows = []
    for (fig, cid, q), g in t.groupby(["figure", "case", "quantity"], sort=False):
        pub = case(cid).paper.get(q) if _known(cid) else None
        if pub is None and q not in SHOWN_UNPUBLISHED:
            continue
        row = {"figure": fig, "case": cid, "quantity": q, "kind": pub.kind if pub else "",
               "paper": pub.value if pub else math.nan}
        vals = {}
        for (lp, r), name in zip(readings, names):
            v = g.loc[(g["loop"] == lp) & (g["rate_khz"] == r), "value"]
            vals[name] = float(v.iloc[0]) if len(v) else math.nan
        row.update(vals)
        row["digital"] = vals.get(f"{LOOPS[False]} @ 1 kHz", math.nan)
        row["continuous"] = vals.get(f"{LOOPS[True]} @ {top:g} kHz", math.nan)
        finite = {k: v for k, v in vals.items() if math.isfinite(v)}
        row["closest"] = (min(finite, key=lambda k: _rel(finite[k], pub.value)) if pub and finite else "")
        rows.append(row)
    return pd.DataFrame(rows)


def _known(cid: str) -> bool:
    try:
        case(cid)
    except KeyError:
        return False
    return True


def _scored(q: pd.DataFrame) -> pd.DataFrame:
    """The rows a figure's verdict is scored on: its simulated published values if it has any, else every
    published value that is not 0."""
    pub = q[q["paper"].notna() & (q["paper"] != 0.0)]
    sim = pub[pub["kind"] == "simulated"]
    return sim if len(sim) else pub


def figure_verdicts(q: pd.DataFrame, *, within: float = 0.10) -> pd.DataFrame:
    """Per figure, on the :func:`_scored` quantities: for the ``digital`` and the ``continuous`` reading and the
    ``best`` one, how many quantities are within ``within`` of the paper (``*_within``) and the median |relative
    difference| (``*_median``); ``best`` is the reading with the most quantities within ``within``, ties broken
    by the least median (a median, so that one quantity no reading reproduces does not decide); ``n``."""
    readings = [c for c in q.columns if " @ " in c]
    top = max(float(c.split(" @ ")[1].split()[0]) for c in readings)
    named = {"digital": f"{LOOPS[False]} @ 1 kHz", "continuous": f"{LOOPS[True]} @ {top:g} kHz"}
    rows = []
    for fig, g in q.groupby("figure", sort=False):
        s = _scored(g)
        row = {"figure": fig, "n": len(s), "quantities": ", ".join(f"{a} {b}" for a, b in zip(s["case"], s["quantity"]))}
        if not len(s):
            rows.append({**row, "best": "", **{f"{k}_{m}": math.nan for k in (*named, "best")
                                                for m in ("within", "median")}})
            continue
        errs = {c: [_rel(v, p) for v, p in zip(s[c], s["paper"])] for c in readings}
        score = {c: (sum(e <= within for e in errs[c]), float(np.median(errs[c]))) for c in readings}
        best = min(readings, key=lambda c: (-score[c][0], score[c][1]))
        row["best"] = best
        for k, c in {**named, "best": best}.items():
            row[f"{k}_within"], row[f"{k}_median"] = score[c]
        rows.append(row)
    return pd.DataFrame(rows)


def _fmt(quantity: str, value: float) -> str:
    if not math.isfinite(value):
        return "–"
    kind = next((k for k in PAPER_UNITS if quantity.startswith(k)), None)
    return f"{value * PAPER_UNITS[kind][1]:.4g}" if kind else f"{value:.4g}"


def _unit(quantity: str) -> str:
    kind = next((k for k in PAPER_UNITS if quantity.startswith(k)), None)
    if kind:
        return PAPER_UNITS[kind][0]
    return {"rise_time_90": "s", "restore_time": "s", "overshoot": "1", "dM_hat": "kg"}.get(
        quantity if not quantity.startswith("dM_hat") else "dM_hat", "A")


def table_lines(q: pd.DataFrame) -> list[str]:
    """Markdown table of :func:`quantity_table`: quantity, unit, paper, every reading, closest reading."""
    readings = [c for c in q.columns if " @ " in c]
    lines = ["| case | quantity | unit | paper | " + " | ".join(readings) + " | closest |",
             "|---|---|---|---|" + "---|" * len(readings) + "---|"]
    for r in q.itertuples(index=False):
        row = [r.case, r.quantity, _unit(r.quantity), _fmt(r.quantity, r.paper) + (f" ({r.kind})" if r.kind else "")]
        for c in readings:
            v = q.loc[(q["case"] == r.case) & (q["quantity"] == r.quantity), c].iloc[0]
            cell = _fmt(r.quantity, v)
            row.append(f"**{cell}**" if c == r.closest else cell)
        row.append(r.closest or "–")
        lines.append("| " + " | ".join(row) + " |")
    return lines


def verdict_lines(v: pd.DataFrame, *, within: float = 0.10) -> list[str]:
    """Markdown table of :func:`figure_verdicts`: per reading, quantities within ``within`` of n, median difference."""
    lines = [f"| figure | quantities scored | digital (PI 30 kHz @ 1 kHz): within {100 * within:g} %, median diff. | "
             "near-continuous: within, median | best reading | within, median |", "|---|---|---|---|---|---|"]

    def cell(r, k):
        w, m = getattr(r, f"{k}_within"), getattr(r, f"{k}_median")
        return "–" if not math.isfinite(m) else f"{int(w)} of {r.n}, {100 * m:.1f} %"
    for r in v.itertuples(index=False):
        lines.append(f"| {r.figure} | {r.quantities or 'none published'} | {cell(r, 'digital')} | "
                     f"{cell(r, 'continuous')} | {r.best or '–'} | {cell(r, 'best')} |")
    return lines


def reduce_rates(data: dict, rates=REDUCED_RATES) -> dict:
    """A rate sweep's mapping with its rate zip cut to ``rates`` [kHz] (the report's reduced grid)."""
    for item in data["vary"]:
        z = item.get("zip") if isinstance(item, dict) else None
        if z and "controller.Ts" in z:
            keep = [i for i, ts in enumerate(z["controller.Ts"]) if round(1e-3 / float(ts), 6) in rates]
            item["zip"] = {k: [v[i] for i in keep] for k, v in z.items()}
            return data
    raise ValueError("no zip factor with controller.Ts in the sweep: not a rate sweep")


def plot_rates(t: pd.DataFrame, q: pd.DataFrame, path) -> None:
    """One panel per published quantity: ours / paper against the rate (log), one line per current loop."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    pub = q[q["paper"].notna() & (q["paper"] != 0.0)]
    n = max(len(pub), 1)
    cols = min(4, n)
    rows = math.ceil(n / cols)
    fig, axes = plt.subplots(rows, cols, figsize=(4.2 * cols, 3.2 * rows), squeeze=False)
    for ax, r in zip(axes.flat, pub.itertuples(index=False)):
        g = t[(t["case"] == r.case) & (t["quantity"] == r.quantity)]
        for k, lp in enumerate(LOOPS.values()):
            s = g[g["loop"] == lp].sort_values("rate_khz")
            ax.plot(s["rate_khz"], s["value"] / r.paper, "o-", ms=4, color=f"C{k}", label=f"current loop {lp}")
        ax.axhline(1.0, color="k", lw=0.8, ls="--")
        ax.set_xscale("log")
        ax.set_title(f"{r.case} {r.quantity} ({r.kind})", fontsize=8)
        ax.set_xlabel("controller/observer rate [kHz]", fontsize=8)
        ax.set_ylabel("ours / paper", fontsize=8)
        ax.grid(True, alpha=0.3)
    for ax in list(axes.flat)[len(pub):]:
        ax.axis("off")
    axes.flat[0].legend(fontsize=7)
    fig.suptitle("Published quantities against the sampling rate of the controller and observer (1 = the paper)",
                 fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
