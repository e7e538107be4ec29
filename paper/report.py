"""``lpmsm report``: run every published case through the orchestrator and set our numbers beside the paper's.

Each case of :data:`lpmsm.paper.cases.CASES` is run with
:meth:`lpmsm.orchestrator.runner.Session.run` (one session: the results of fresh instances) into
``OUT/runs/<case id>``.  Then

* ``report.json``: one entry per case id with its metrics (SI units), the
  published values and the comparisons the acceptance criteria name;
* ``report.md``: one table per figure (quantity, paper, ours, difference) and a
  discussion of every difference over 10 %;
* ``<figure id>.png``: the curves of one figure overlaid, in the paper's layout;
* "the proposed scheme on a plant with a resonance": Fig. 7d on the rigid and the two-mass plant,
  a table (``resonance`` in ``report.json``) and ``fig7d-two-mass.png``;
* the experimental figures on the detailed plant (issue 14, :mod:`lpmsm.paper.study_dq_plant`): the cases
  of Figs. 4, 9, 10, 12 on LpmsmDqPlant too, beside the measured values (``studies.dq_plant`` in
  ``report.json``, ``dq-plant-fig4b.png``, the variants in ``OUT/dq-plant/``);
* the studies of :mod:`lpmsm.paper.studies` (Fig. 6 by simulation, the Monte Carlo of the
  schemes, the w trade-off): a section of ``report.md``, ``studies`` in ``report.json``,
  ``fig6.png``, ``robustness.png``, ``w-tradeoff.png`` and ``studies/NAME/`` per sweep;
* the rate study (issue 13: the controller and observer at 1 to 20 kHz, the plant's current loop PI or
  ideal), ``rates`` under ``studies`` in ``report.json`` and ``rates.png``;
* where the paper's 48.7 deg phase margin is (:mod:`lpmsm.paper.study_margins`, every loop-breaking point,
  both readings of Fig. 2, continuous and sampled), ``phase_margin`` under ``studies``.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

from lpmsm.fmus import build as fmu_build
from lpmsm.orchestrator.errors import CosimError
from lpmsm.paper.cases import CASES, FIGURES, PAPER_UNITS, RESONANCE, Case
from lpmsm.orchestrator.results import load_result, write_json
from lpmsm.orchestrator.plugins import default_fmu_dir
from lpmsm.orchestrator.runner import Session
from lpmsm.paper.plugin import SCENARIO_DIR

__all__ = ["SCENARIO_DIR", "CaseResult", "run_cases", "comparisons", "write_report", "build_report"]

DISCUSS_ABOVE = 0.10


@dataclass(frozen=True, slots=True, kw_only=True)
class CaseResult:
    """The outcome of one case: its definition, results directory, metrics and wall time."""

    case: Case
    out_dir: Path
    metrics: dict
    wall_time: float


def run_cases(out: Path, *, cases=CASES, fmu_dir: Path | str | None = None,
              progress: Callable[[str], None] = print) -> dict[str, CaseResult]:
    """Run ``cases`` into ``out/runs/<id>`` in one :class:`~lpmsm.orchestrator.runner.Session` (instances reset,
    not loaded again: the results of fresh ones); report each one's progress through ``progress``."""
    results: dict[str, CaseResult] = {}
    with Session(fmu_dir=fmu_dir) as session:
        for i, c in enumerate(cases, 1):
            t0 = time.perf_counter()
            run = session.run(SCENARIO_DIR / c.scenario, out / "runs" / c.id)
            wall = time.perf_counter() - t0
            results[c.id] = CaseResult(case=c, out_dir=run.out_dir, metrics=run.metrics, wall_time=wall)
            progress(f"[{i:2d}/{len(cases)}] {c.id:<18} {c.scenario:<34} {wall:5.2f} s")
    return results


def _value(results: dict[str, CaseResult], case_id: str, metric: str) -> float:
    return float(results[case_id].metrics[metric]["value"])


def comparisons(results: dict[str, CaseResult]) -> dict[str, dict]:
    """The cross-case statements the paper makes, evaluated on our runs (each with its numbers)."""
    v = lambda cid, m: _value(results, cid, m)  # noqa: E731
    checks: dict[str, dict] = {}

    def add(name, holds, text, **numbers):
        checks[name] = {"holds": bool(holds), "statement": text, **numbers}

    if {"fig7b", "fig7c", "fig7d", "fig7d_gsc1"} <= results.keys():
        n = {k: v(k, "tracking_error_2norm") for k in ("fig7b", "fig7c", "fig7d", "fig7d_gsc1")}
        add("fig7_norms_ordered", n["fig7b"] > n["fig7c"] > n["fig7d"],
            "Fig. 7: 2-norm b > c > d (each scheme improves on the previous)", **n)
        add("fig7_gsc_helps", n["fig7d_gsc1"] > n["fig7d"], "Fig. 7: the proposed scheme is worse with G_sc = 1",
            fig7d=n["fig7d"], fig7d_gsc1=n["fig7d_gsc1"])
    for fig, (b, c) in {"fig8": ("fig8b", "fig8c"), "fig10": ("fig10b", "fig10c")}.items():
        if {b, c} <= results.keys():
            add(f"{fig}_robust_regulates_better",
                v(c, "max_dip") < v(b, "max_dip") and v(c, "restore_time") < v(b, "restore_time"),
                f"{fig}: with robust control the dip is smaller and the restore faster than with the 2DOFC alone",
                dip_2dofc=v(b, "max_dip"), dip_robust=v(c, "max_dip"),
                restore_2dofc=v(b, "restore_time"), restore_robust=v(c, "restore_time"))
    for fig, (b, d) in {"fig9": ("fig9b", "fig9d"), "fig12": ("fig12b", "fig12d"), "fig11": ("fig11b", "fig11d")}.items():
        if {b, d} <= results.keys():
            add(f"{fig}_proposed_improves", v(d, "tracking_error_2norm") < v(b, "tracking_error_2norm"),
                f"{fig}: the proposed scheme's 2-norm is below the 2DOFC's",
                norm_2dofc=v(b, "tracking_error_2norm"), norm_proposed=v(d, "tracking_error_2norm"))
    return checks


def _difference(ours: float, paper: float) -> tuple[str, float | None]:
    """Signed relative difference as text, and its value (None when the paper's value is 0)."""
    if not math.isfinite(ours):
        return "not reached", None
    if paper == 0.0:
        return f"{ours:+.3g} (abs.)", None
    rel = (ours - paper) / abs(paper)
    return f"{100.0 * rel:+.1f} %", rel


def _shown(metric: str, value: float, unit: str) -> tuple[str, str]:
    """Value and unit as the report shows them (the paper's unit where it has one)."""
    kind = next((k for k in PAPER_UNITS if metric.startswith(k)), None)
    if kind is not None:
        label, factor = PAPER_UNITS[kind]
        return f"{value * factor:.4g}", label
    return f"{value:.4g}", unit


def _entry(r: CaseResult) -> dict:
    c = r.case
    return {
        "scenario": f"scenarios/{c.scenario}", "label": c.label, "results": str(r.out_dir),
        "wall_time_s": r.wall_time,
        "metrics": {name: {"value": m["value"], "unit": m["unit"]} for name, m in r.metrics.items()},
        "paper": {name: {"value": p.value, "source": p.source, "kind": p.kind} for name, p in c.paper.items()},
    }


def _figure_table(fig, results: dict[str, CaseResult], discussion: list[str], shown: set[str]) -> list[str]:
    """Rows of the cases of ``fig`` not yet in ``shown`` (a reference run appears once)."""
    lines = [f"### {fig.title}", "", f"![{fig.id}]({fig.id}.png)", "",
             "| case | quantity | paper | ours | unit | difference |", "|---|---|---|---|---|---|"]
    for cid in fig.cases:
        if cid in shown:
            lines.append(f"| {cid} | (curve {results[cid].case.label!r}, tabled above) | | | | |")
            continue
        shown.add(cid)
        r = results[cid]
        for name, m in r.metrics.items():
            value = float(m["value"])
            if name.startswith("dM_hat") and value == 0.0 and name not in r.case.paper:
                continue  # no identifier in this scheme
            ours, unit = _shown(name, value, m["unit"])
            pub = r.case.paper.get(name)
            if pub is None:
                lines.append(f"| {cid} | {name} | – | {ours} | {unit} | |")
                continue
            paper, _ = _shown(name, pub.value, m["unit"])
            diff, rel = _difference(value, pub.value)
            lines.append(f"| {cid} | {name} | {paper} ({pub.kind}) | {ours} | {unit} | {diff} |")
            if rel is None or abs(rel) > DISCUSS_ABOVE:
                note = r.case.notes.get(name, "no explanation recorded: an open question.")
                item = f"- **{cid} {name}** ({diff}): {note}"
                if item not in discussion:
                    discussion.append(item)
    return lines + [""]


def _resonance_section(out: Path, results: dict[str, CaseResult], plots: bool) -> tuple[list[str], dict]:
    """Fig. 7d on the rigid and the two-mass plant side by side: markdown lines, JSON data, ``fig7d-two-mass.png``."""
    rigid, two = RESONANCE.cases
    if not {rigid, two} <= results.keys():
        return [], {}
    if plots:
        from lpmsm.orchestrator.plotting import plot_results

        plot_results([load_result(results[cid].out_dir) for cid in RESONANCE.cases], out / f"{RESONANCE.id}.png",
                     layout=RESONANCE.panels, title=RESONANCE.title, t_max=RESONANCE.t_max,
                     labels=["rigid plant (LpmsmPlant)", "two-mass plant (LpmsmTwoMassPlant)"])
    lines = [f"## {RESONANCE.title}", "",
             f"`{results[two].case.scenario}`: Fig. 7d with the plant FMU swapped for the two-mass plant (motor "
             "4.55 kg, load 9.1 kg, k = 2e5 N/m, c = 300 N s/m: resonance 40.9 Hz, damping ratio 0.19; "
             "docs/fmus.md, 'Replacing the plant'). Position and velocity are the motor's.", "",
             f"![{RESONANCE.id}]({RESONANCE.id}.png)", "",
             "| quantity | rigid plant | two-mass plant | unit |", "|---|---|---|---|"]
    data = {}
    for name in ("tracking_error_2norm", "peak_current_command", "overshoot", "rise_time_90", "dM_hat_0.1s"):
        if name in results[rigid].metrics and name in results[two].metrics:
            a, b = _value(results, rigid, name), _value(results, two, name)
            (sa, unit), (sb, _) = (_shown(name, a, results[rigid].metrics[name]["unit"]),
                                   _shown(name, b, results[rigid].metrics[name]["unit"]))
            lines.append(f"| {name} | {sa} | {sb} | {unit} |")
            data[name] = {"rigid": a, "two_mass": b, "unit": results[rigid].metrics[name]["unit"]}
    return lines + [""], data


def write_report(out: Path, results: dict[str, CaseResult], *, plots: bool = True,
                 studies: tuple[list[str], dict] = ((), {})) -> dict:
    """Write ``report.json``, ``report.md`` and the figures into ``out``; return the JSON data.

    ``studies``: the studies' section as :func:`lpmsm.paper.studies.write_studies` returns it
    (markdown lines, JSON data), appended to ``report.md`` and under ``studies`` in the JSON.
    """
    out.mkdir(parents=True, exist_ok=True)
    checks = comparisons(results)
    data = {cid: _entry(r) for cid, r in results.items()}
    data["comparisons"] = checks
    resonance_lines, resonance = _resonance_section(out, results, plots)
    if resonance:
        data["resonance"] = resonance
    study_lines, study_data = studies
    if study_data:
        data["studies"] = study_data
    write_json(out / "report.json", data)
    if plots:
        from lpmsm.orchestrator.plotting import plot_results

        for fig in FIGURES:
            if set(fig.cases) <= results.keys():
                runs = [load_result(results[cid].out_dir) for cid in fig.cases]
                plot_results(runs, out / f"{fig.id}.png", layout=fig.panels, title=fig.title, t_max=fig.t_max,
                             labels=[results[cid].case.label for cid in fig.cases])
    lines = ["# lpmsm-cosim against Su & Liaw (2006)", "",
             "Generated by `lpmsm report`: every case below was run through the orchestrator from its "
             "scenario in `scenarios/`; per-run results are in `runs/<case>/`. Values in SI units except "
             "where the paper's unit is shown (2-norms in mm*s^0.5, dips in um, velocities in um/s: the "
             "units that reproduce the published figures, see docs/reproduction.md). 'paper' marks what the "
             "value is: simulated or measured in the paper, a design specification, or a formula of the paper.",
             ""]
    discussion: list[str] = []
    shown: set[str] = set()
    for fig in FIGURES:
        if set(fig.cases) <= results.keys():
            lines += _figure_table(fig, results, discussion, shown)
    lines += resonance_lines
    lines += ["## The paper's statements, checked", "", "| statement | holds | numbers |", "|---|---|---|"]
    for name, chk in checks.items():
        nums = ", ".join(f"{k} = {val:.4g}" for k, val in chk.items() if isinstance(val, float))
        lines.append(f"| {chk['statement']} | {'yes' if chk['holds'] else '**no**'} | {nums} |")
    lines += ["", "## Differences over 10 %", ""] + (discussion or ["None."]) + [""]
    lines += list(study_lines)
    (out / "report.md").write_text("\n".join(lines), encoding="utf-8")
    return data


def build_report(out: Path | str = "report", *, fmu_dir: Path | str | None = None, plots: bool = True,
                 progress: Callable[[str], None] = print, studies: str = "reduced", workers: int = 2) -> dict:
    """Run every case and the studies and write the report into ``out``; return the ``report.json`` data.

    ``studies``: ``reduced`` (the default grids of :data:`lpmsm.paper.studies.REDUCED`), ``full`` or
    ``none``; ``workers``: the sweep engine's worker processes for them.
    """
    out = Path(out)
    target = Path(fmu_dir) if fmu_dir is not None else default_fmu_dir()
    for name in fmu_build.names(2):  # up front, so that the build shows as progress (the cases use FMI 2.0)
        if fmu_build.is_stale(name, target):
            progress(f"building the {name} FMU into {target}")
            try:
                fmu_build.build(name, target)
            except (RuntimeError, OSError) as exc:
                raise CosimError(f"cannot build built-in FMU {name!r} into {target}: {exc}") from None
    results = run_cases(out, fmu_dir=target, progress=progress)
    from lpmsm.paper import study_dq_plant  # issue 14: the experimental figures on the detailed plant as well
    dq_lines, dq_data = study_dq_plant.section(
        out, {cid: {"metrics": r.metrics, "out_dir": r.out_dir} for cid, r in results.items()},
        study_dq_plant.run_variants(out, fmu_dir=target, progress=progress), plots=plots)
    from lpmsm.paper import studies as study

    frames = study.run_studies(out, mode=studies, workers=workers, fmu_dir=target, progress=progress)
    rate_frames = study.run_rate_study(out, mode=studies, workers=workers, fmu_dir=target, progress=progress)
    lines, data = study.write_studies(out, frames, mode=studies, plots=plots)
    lines, data = [*dq_lines, *lines], {**data, "dq_plant": dq_data}
    rate_lines, rate_data = study.write_rate_study(out, rate_frames, mode=studies, plots=plots)
    if rate_data:
        lines, data = [*lines, *rate_lines], {**data, "rates": rate_data}
    from lpmsm.paper import study_margins

    margin_lines, margin_data = study_margins.margin_section()
    lines, data = [*lines, *margin_lines], {**data, "phase_margin": margin_data}
    return write_report(out, results, plots=plots, studies=(lines, data))
