"""The report's studies (issue 11): Fig. 6 by simulation, the Monte Carlo of the schemes, the w trade-off.

Each study is a shipped sweep (``sweeps/*.yaml``, run in full with ``lpmsm sweep NAME``) and a module
of pure analysis functions (:mod:`lpmsm.paper.study_fig6`, :mod:`lpmsm.paper.study_robustness`,
:mod:`lpmsm.paper.study_tradeoff`).  ``lpmsm report`` runs them on the **reduced grids** of
:data:`REDUCED` by default, so that the README's main command stays short: the reduced sweep
files are written beside the results (``OUT/studies/NAME.reduced.yaml``), so the report's numbers
can be re-run as they are; ``--studies full`` runs the shipped sweeps unchanged.

:func:`run_studies` runs the sweeps (the sweep engine, :func:`lpmsm.orchestrator.sweep_run.run_sweep`)
and :func:`write_studies` turns their tables into figures, markdown and JSON; the second is a pure
function of the tables and is what the tests exercise on synthetic ones.
"""
from __future__ import annotations

import contextlib

import math
import time
from pathlib import Path
from typing import Callable

import numpy as np
import pandas as pd
import yaml

from lpmsm.orchestrator.plugins import find_sweep
from lpmsm.paper import study_fig6 as fig6
from lpmsm.paper import study_rates as rates
from lpmsm.paper import study_robustness as robustness
from lpmsm.paper import study_tradeoff as tradeoff

__all__ = ["STUDIES", "MODES", "REDUCED", "FIG6_CURVE_MASSES", "RATE_REDUCED_SWEEPS", "reduced_sweep", "run_studies",
           "write_studies", "reduced_rate_sweep", "run_rate_study", "write_rate_study"]

#: The studies' sweeps, in the report's order.
STUDIES = (fig6.SWEEP, robustness.SWEEP, tradeoff.SWEEP)
#: What ``lpmsm report --studies`` accepts.
MODES = ("reduced", "full", "none")
#: The report's reduced grids: per sweep, the ``vary`` entries replaced, each named by its key (which
#: must name one entry; a ``sample`` entry is updated key by key).  Fig. 6: masses M, 2M, 3M and w in steps of 0.05 (2 x 3 x 5 x 21 = 630 cases, of 2050);
#: Monte Carlo: 100 draws (100 cases per scheme, 300 of 1500); trade-off: in full
#: (152 cases).
REDUCED = {
    fig6.SWEEP: {"plant.M": [4.55, 9.1, 13.65], "observer.w": {"linspace": [0.0, 1.0, 21]}},
    robustness.SWEEP: {"sample": {"n": 100}},
    tradeoff.SWEEP: {},
}
#: Masses (M/M_nominal) of the analytic curves drawn in fig6.png (with the simulated ones).
FIG6_CURVE_MASSES = tuple(float(x) for x in np.round(np.linspace(1.0, 3.0, 9), 6))


def reduced_sweep(name: str, out_dir: Path) -> Path:
    """Write the reduced grid of shipped sweep ``name`` (:data:`REDUCED`) to ``out_dir/NAME.reduced.yaml``."""
    data = yaml.safe_load(find_sweep(name).read_text(encoding="utf-8"))
    changes = REDUCED[name]
    keys = [next(iter(item)) for item in data["vary"]]
    for key in changes:
        if keys.count(key) != 1:
            raise ValueError(f"reduced grid of {name}: {key!r} names {keys.count(key)} factors of vary, not one")
    for item, key in zip(data["vary"], keys):
        if key in changes:
            item[key] = {**item[key], **changes[key]} if key == "sample" else changes[key]
    return _write_reduced(name, data, out_dir, "the reduced grid of lpmsm.paper.studies.REDUCED")


def _write_reduced(name: str, data: dict, out_dir: Path, what: str) -> Path:
    """Write the reduced mapping ``data`` of sweep ``name`` to ``out_dir/NAME.reduced.yaml`` (``what``: from what)."""
    data["name"] = f"{name}-reduced"
    data["description"] = f"{data.get('description', name)} (the report's reduced grid)"
    out_dir.mkdir(parents=True, exist_ok=True)
    path = out_dir / f"{name}.reduced.yaml"
    path.write_text(f"# Written by lpmsm report from the shipped sweep {name} with {what}.\n"
                    + yaml.safe_dump(data, sort_keys=False), encoding="utf-8")
    return path


def run_studies(out: Path, *, mode: str = "reduced", workers: int | None = 2, client=None,
                fmu_dir: Path | str | None = None, progress: Callable[[str], None] = print) -> dict[str, pd.DataFrame]:
    """Run the studies' sweeps into ``out/studies/NAME`` and return their tables by sweep name.

    ``mode``: ``reduced`` (:data:`REDUCED`), ``full`` (the shipped sweeps) or ``none`` (nothing);
    ``workers``, ``client`` and ``fmu_dir`` as :func:`lpmsm.orchestrator.sweep_run.run_sweep` takes them.
    """
    return _run(out, STUDIES, reduced_sweep, mode=mode, workers=workers, client=client, fmu_dir=fmu_dir,
                progress=progress)


def _run(out: Path, names, reduce: Callable[[str, Path], Path], *, mode: str, workers, client, fmu_dir,
         progress: Callable[[str], None]) -> dict[str, pd.DataFrame]:
    """Run the sweeps ``names`` (``reduce(name, dir)`` writes a reduced one) on one cluster; see :func:`run_studies`."""
    if mode not in MODES:
        raise ValueError(f"studies mode {mode!r}: expected one of {', '.join(MODES)}")
    if mode == "none":
        return {}
    from lpmsm.orchestrator.sweep_run import dask_client, run_sweep

    root = Path(out) / "studies"
    frames = {}
    shared = dask_client(workers, client=client) if workers != 0 or client is not None else contextlib.nullcontext()
    with shared as dc:  # one cluster for all the sweeps of one call
        for name in names:
            sweep = reduce(name, root) if mode == "reduced" else find_sweep(name)
            t0 = time.perf_counter()
            frames[name] = df = run_sweep(sweep, root / name, workers=workers, client=dc, fmu_dir=fmu_dir)
            counts = ", ".join(f"{n} {status}" for status, n in df["status"].value_counts().items())
            progress(f"study {name:<22} {len(df):5d} cases ({mode}: {counts}) {time.perf_counter() - t0:6.1f} s")
    return frames


def _records(df: pd.DataFrame) -> list[dict]:
    """JSON-ready rows: NaN and inf as None."""
    def clean(v):
        if isinstance(v, (float, np.floating)):
            return float(v) if math.isfinite(v) else None
        return v.item() if isinstance(v, np.generic) else v
    return [{k: clean(v) for k, v in row.items()} for row in df.to_dict(orient="records")]


def _section(title: str, image: str, text: str, table: list[str], *after: str) -> list[str]:
    """Markdown of one study: heading, figure ``image``.png, text, table and closing lines."""
    return [f"### {title}", "", f"![{image}]({image}.png)", "", text, "", *table, "", *after]


def _fig6(df: pd.DataFrame, out: Path, plots: bool) -> tuple[list[str], dict]:
    limits = fig6.stability_limits(df)
    readings = tuple(sorted(set(limits[fig6.READING]), reverse=True))
    delays = sorted(set(limits["delay_ms"]))
    masses = sorted(set(limits["mass_ratio"]) | (set(FIG6_CURVE_MASSES) if plots else set()))
    analytic = fig6.analytic_limits(masses, delays, readings)
    cmp = fig6.compare(limits, analytic)
    if plots:
        fig6.plot_fig6(cmp, analytic, out / "fig6.png")
    beyond = int(cmp["beyond_step_sampled"].sum())
    lines = _section(f"Fig. 6 by co-simulation: the stability limit of w ({len(df)} cases)", "fig6",
                     "Each simulated limit is a bracket (last stable w, first unstable w] on the sweep's grid of w; "
                     "'> 1': stable at every w simulated (the observer FMU accepts w up to 1). Analytic limits from "
                     "the design library with the FMUs' published PI gains, full loop, nominal damping. "
                     "docs/studies.md explains the criterion and every difference.", fig6.limits_table(cmp),
                     "Points where the sampled analysis lies outside the simulated bracket by more than the grid "
                     f"step: {beyond} of {len(cmp)}.", "")
    return lines, {"limits": _records(cmp)}


def _robustness(df: pd.DataFrame, out: Path, plots: bool) -> tuple[list[str], dict]:
    t = robustness.with_scheme(df)
    table = robustness.percentile_table(t)
    if plots:
        robustness.plot_cdfs(t, out / "robustness.png")
    per = int((t["scheme"] == next(iter(robustness.SCHEMES))).sum())
    lines = _section(f"Robustness of the three schemes, Monte Carlo ({per} cases per scheme)", "robustness",
                     "M uniform in [M, 3M], D in [0.5 D, 1.5 D], the plant's Kt in [0.9 Kt, 1.1 Kt] (controller "
                     "and observer keep the nominal values), a load step of 0..5 N at 0.1 s, dead time in "
                     "[0, 3] ms rounded to 1 ms; 0.1 cm step at t = 0, 0.5 s; the same plants for the three schemes. "
                     "Percentiles over the stable and unstable cases (the mass error: over the stable ones); "
                     "'unstable': share of cases whose velocity envelope did not decay (limit cycle at the current "
                     "limit).",
                     robustness.percentile_lines(table))
    return lines, {"percentiles": _records(table)}


def _tradeoff(df: pd.DataFrame, out: Path, plots: bool) -> tuple[list[str], dict]:
    c = tradeoff.curves(df)
    best = tradeoff.best_w(c)
    if plots:
        tradeoff.plot_tradeoff(c, out / "w-tradeoff.png")
    lines = _section(f"The w trade-off ({len(df)} cases)", "w-tradeoff",
                     "Along each curve w runs from 0 to 0.9. Peak current rate: the largest change of the current "
                     "command in one 1 ms sample, per second (from 1 ms on: without the first sample's jump from 0 "
                     "to the feedforward's answer to the step).", tradeoff.best_w_lines(best))
    return lines, {"best_w": _records(best)}


_WRITERS = {fig6.SWEEP: _fig6, robustness.SWEEP: _robustness, tradeoff.SWEEP: _tradeoff}


def write_studies(out: Path, frames: dict[str, pd.DataFrame], *, mode: str = "reduced",
                  plots: bool = True) -> tuple[list[str], dict]:
    """Figures into ``out`` and the report's section (markdown lines, JSON data) for the tables ``frames``."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    if not frames:
        return [], {}
    how = ("the report's reduced grids (lpmsm.paper.studies.REDUCED; the sweep files actually run are in "
           "studies/NAME.reduced.yaml)" if mode == "reduced" else "the shipped sweeps in full")
    lines = ["## Studies (issue 11)", "",
             f"Run on {how}. The full sweeps: `lpmsm sweep fig6-stability-map`, `lpmsm sweep robustness-montecarlo`, "
             "`lpmsm sweep w-tradeoff` (or `lpmsm report --studies full`). Per-case tables: "
             "studies/NAME/results.csv.", ""]
    data = {"mode": mode}
    for name, df in frames.items():
        section, numbers = _WRITERS[name](df, out, plots)
        lines += section
        data[name] = {"cases": len(df), "status": {str(k): int(v) for k, v in df["status"].value_counts().items()},
                      **numbers}
    return lines, data


#: The rate study (issue 13, section 1: :mod:`lpmsm.paper.study_rates`), run by the report after the three
#: studies above: its reduced grid keeps the rates :data:`lpmsm.paper.study_rates.REDUCED_RATES` (1, 5 and
#: 20 kHz) and leaves out Fig. 8, which publishes no value (``--studies full``: every sweep, every rate).
RATE_REDUCED_SWEEPS = ("rate-fig3a", "rate-fig3b", "rate-fig7", "rate-fig7-known-mass", "rate-fig11")


def reduced_rate_sweep(name: str, out_dir: Path) -> Path:
    """Write rate sweep ``name`` with its rates cut to the reduced ones to ``out_dir/NAME.reduced.yaml``."""
    data = rates.reduce_rates(yaml.safe_load(find_sweep(name).read_text(encoding="utf-8")))
    return _write_reduced(name, data, out_dir, "the rates of lpmsm.paper.study_rates.REDUCED_RATES")


def run_rate_study(out: Path, *, mode: str = "reduced", workers: int | None = 2, client=None,
                   fmu_dir: Path | str | None = None, progress: Callable[[str], None] = print) -> dict[str, pd.DataFrame]:
    """Run the rate sweeps into ``out/studies/NAME`` (``mode`` and the rest as :func:`run_studies`; reduced:
    :data:`RATE_REDUCED_SWEEPS` at the reduced rates)."""
    names = RATE_REDUCED_SWEEPS if mode == "reduced" else rates.SWEEPS
    return _run(out, names, reduced_rate_sweep, mode=mode, workers=workers, client=client, fmu_dir=fmu_dir,
                progress=progress)


def write_rate_study(out: Path, frames: dict[str, pd.DataFrame], *, mode: str = "reduced",
                     plots: bool = True) -> tuple[list[str], dict]:
    """``rates.png`` into ``out`` and the rate study's section (markdown lines, JSON data) for ``frames``."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    if not frames:
        return [], {}
    t = rates.tidy(frames)
    q = rates.quantity_table(t)
    v = rates.figure_verdicts(q)
    if plots:
        rates.plot_rates(t, q, out / "rates.png")
    how = ("the reduced grid (1, 5 and 20 kHz; Figs. 3a, 3b, 7, 11; studies/NAME.reduced.yaml)" if mode == "reduced"
           else "the shipped sweeps in full")
    lines = _section(f"At what rate were the paper's simulations made? ({sum(len(f) for f in frames.values())} cases)",
                     "rates",
                     f"Issue 13, section 1, run on {how}; in full: `lpmsm sweep rate-fig3a` (and rate-fig3b, "
                     "rate-fig7, rate-fig7-known-mass, rate-fig8, rate-fig11). The controller, the observer and the "
                     "identifier are sampled at the rate "
                     "shown (`scenarios/parts/rate-*.yaml`), the plant keeps its 30 kHz PI current loop ('PI 30 "
                     "kHz') or follows the command at once ('ideal', `scenarios/parts/ideal-current-loop.yaml`: "
                     "what a continuous-time simulation of the block diagram amounts to). Two readings are kept: "
                     "the **digital** drive of Sec. II (PI 30 kHz @ 1 kHz, the report's cases above) and the "
                     "**near-continuous** simulation (ideal @ the highest rate). Bold: the reading closest to "
                     "the paper. docs/studies.md discusses the result.",
                     rates.table_lines(q), "Per figure (its simulated published values, else every published "
                     "value that is not 0):", "", *rates.verdict_lines(v), "")
    return lines, {"mode": mode, "cases": {k: len(f) for k, f in frames.items()},
                   "table": _records(q), "verdicts": _records(v)}
