"""The experimental figures on the detailed plant: Figs. 4, 9, 10 and 12 on LpmsmPlant and on LpmsmDqPlant.

Each experimental case of :data:`lpmsm.paper.cases.CASES` is run again with its plant swapped for the dq plant
by the one-line change of docs/fmus.md ("Replacing the plant"): a variant scenario that includes the shipped
one and says ``fmus: {plant: {fmu: dq_plant}}``, written to ``OUT/dq-plant/scenarios/`` so that each can be
re-run with ``lpmsm run``.  The dq plant runs with its defaults (average inverter, cogging and friction on);
Fig. 4a and 4b also with the PWM inverter, and Fig. 4b with other Coulomb frictions, since the friction is an
assumption (docs/fmus.md, "The dq-frame plant").  The rigid plant's runs are the report's own.

:func:`run_variants` runs them; :func:`section` is the report's markdown, JSON and figure.
"""
from __future__ import annotations

import math
import time
from pathlib import Path
from typing import Callable

from lpmsm.orchestrator.results import load_result
from lpmsm.orchestrator.runner import Session
from lpmsm.paper.cases import Published, case
from lpmsm.paper.layouts import STEP_PANELS
from lpmsm.paper.plugin import SCENARIO_DIR

__all__ = ["EXPERIMENTAL", "MEASURED_TEXT", "VARIANTS", "variant_yaml", "run_variants", "section"]

#: The report's cases of the experimental figures.
EXPERIMENTAL = ("fig4a", "fig4b", "fig9b", "fig9c", "fig9d", "fig10b", "fig10c", "fig12b", "fig12c", "fig12d")
#: Measured values the paper's text gives besides those of :mod:`lpmsm.paper.cases`.
MEASURED_TEXT = {("fig4b", "peak_velocity"): Published(
    value=-5.316 * 470e-6, source="Sec. III-D: measured negative peak of dv, 470 um/s per N", kind="measured")}
#: Variant -> (the plant's start values, the cases it runs): the default dq plant on every experimental case.
VARIANTS: dict[str, tuple[dict, tuple[str, ...]]] = {
    "dq": ({}, EXPERIMENTAL),
    "dq_pwm": ({"pwm": True}, ("fig4a", "fig4b")),
    **{f"dq_coulomb_{f:g}N": ({"f_coulomb": float(f), "f_static": 1.25 * f}, ("fig4b",)) for f in (0, 1, 3)},
}
_LABELS = {"rigid": "LpmsmPlant", "dq": "LpmsmDqPlant", "dq_pwm": "LpmsmDqPlant, PWM"}
#: Shown like cases.PAPER_UNITS: (label, factor from SI).
_UNITS = {"max_dip": ("um", 1e6), "peak_velocity": ("mm/s", 1e3), "tracking_error_2norm": ("mm*s^0.5", 1e3)}


def variant_yaml(case_id: str, variant: str, start: dict) -> str:
    """The variant scenario ``<case_id>-<variant>``: the shipped one with the plant swapped (and ``start`` values)."""
    extra = ", start: {" + ", ".join(f"{k}: {str(v).lower() if isinstance(v, bool) else v}"
                                     for k, v in start.items()) + "}" if start else ""
    return (f"include: {SCENARIO_DIR / case(case_id).scenario}\nname: {case_id}-{variant}\n"
            f"fmus: {{plant: {{fmu: dq_plant{extra}}}}}\n")


def run_variants(out: Path, *, variants=VARIANTS, fmu_dir=None,
                 progress: Callable[[str], None] = print) -> dict[str, dict[str, dict]]:
    """Run ``variants`` (default :data:`VARIANTS`) into ``out/dq-plant``; variant -> case id -> {metrics, out_dir}."""
    root = out / "dq-plant"
    (root / "scenarios").mkdir(parents=True, exist_ok=True)
    runs: dict[str, dict[str, dict]] = {}
    with Session(fmu_dir=fmu_dir) as session:  # instances reset from run to run, as fresh ones
        for variant, (start, cases) in variants.items():
            for cid in cases:
                path = root / "scenarios" / f"{cid}-{variant}.yaml"
                path.write_text(variant_yaml(cid, variant, start))
                t0 = time.perf_counter()
                run = session.run(path, root / "runs" / f"{cid}-{variant}")
                runs.setdefault(variant, {})[cid] = {"metrics": run.metrics, "out_dir": run.out_dir}
                progress(f"[dq plant] {cid:<7} {variant:<16} {time.perf_counter() - t0:5.2f} s")
    return runs


def _statements(rigid: dict[str, dict], dq: dict[str, dict]) -> dict[str, tuple[str, bool, bool]]:
    """The report's cross-case statements (:func:`lpmsm.paper.report.comparisons`) that both plants' runs allow."""
    from lpmsm.paper.report import CaseResult, comparisons

    def checks(runs):
        return comparisons({cid: CaseResult(case=case(cid), out_dir=Path(r["out_dir"]), metrics=r["metrics"],
                                            wall_time=0.0) for cid, r in runs.items() if cid in EXPERIMENTAL})

    a, b = checks(rigid), checks(dq)
    return {k: (a[k]["statement"], a[k]["holds"], b[k]["holds"]) for k in a if k in b}


def _shown(name: str, value: float) -> str:
    label, factor = next((u for k, u in _UNITS.items() if name.startswith(k)), ("", 1.0))
    return "–" if value is None else f"{value * factor:.4g}"


def _unit(name: str, unit: str) -> str:
    return next((u[0] for k, u in _UNITS.items() if name.startswith(k)), unit)


def _measured(cid: str, name: str) -> Published | None:
    pub = case(cid).paper.get(name) or MEASURED_TEXT.get((cid, name))
    return pub if pub is not None and pub.kind == "measured" else None


def section(out: Path, rigid: dict[str, dict], runs: dict[str, dict[str, dict]], *,
            plots: bool = True) -> tuple[list[str], dict]:
    """The report's section: both plants per experimental case, beside what the paper measured.

    ``rigid``: case id -> {metrics, out_dir} of the report's own runs on LpmsmPlant; ``runs``: :func:`run_variants`.
    Returns the markdown lines and the JSON data (``dq_plant`` in ``report.json``); draws
    ``dq-plant-fig4b.png`` (Fig. 4b on the three plants) when ``plots``.
    """
    dq, pwm = runs.get("dq", {}), runs.get("dq_pwm", {})
    lines = ["## The experimental figures on the detailed plant (LpmsmDqPlant)", "",
             "Each experimental case run on the rigid plant (the tables above) and on the dq-frame plant with its "
             "defaults: d and q PI current loops at 30 kHz with the average inverter, cogging 2 N, Coulomb friction "
             "2 N, static 2.5 N (assumed values: docs/fmus.md, 'The dq-frame plant'); Fig. 4a/4b also with the "
             "15 kHz PWM inverter and its 2 us dead time. The variants are the shipped scenarios with the plant's "
             "FMU name changed (`dq-plant/scenarios/`). 'toward' says whether the dq plant is closer to the "
             "measured value than the rigid plant.", "",
             "| case | quantity | measured | LpmsmPlant | LpmsmDqPlant | LpmsmDqPlant, PWM | unit | toward |",
             "|---|---|---|---|---|---|---|---|"]
    data: dict = {"cases": {}}
    for cid in EXPERIMENTAL:
        if cid not in rigid or cid not in dq:
            continue
        entry = data["cases"].setdefault(cid, {})
        for name, m in rigid[cid]["metrics"].items():
            a, b = float(m["value"]), float(dq[cid]["metrics"][name]["value"])
            c = float(pwm[cid]["metrics"][name]["value"]) if cid in pwm else None
            if name.startswith("dM_hat") and a == 0.0 and b == 0.0:
                continue   # no identifier in this scheme
            pub = _measured(cid, name)
            toward = ""
            if pub is not None and math.isfinite(a) and math.isfinite(b):
                toward = "yes" if abs(b - pub.value) < abs(a - pub.value) else "**no**"
            lines.append(f"| {cid} | {name} | {_shown(name, pub.value) if pub else '–'} | {_shown(name, a)} | "
                         f"{_shown(name, b)} | {_shown(name, c) if c is not None else ''} | "
                         f"{_unit(name, m['unit'])} | {toward} |")
            entry[name] = {"rigid": a, "dq": b, "dq_pwm": c, "unit": m["unit"],
                           "measured": pub.value if pub else None, "toward": toward.strip("*") or None}
    sens = {f"{float(v['f_coulomb']):g}": runs[k]["fig4b"]["metrics"] for k, (v, _) in VARIANTS.items()
            if "f_coulomb" in v and "fig4b" in runs.get(k, {})}
    if "fig4b" in dq:
        sens["2 (default)"] = dq["fig4b"]["metrics"]
    if sens:
        lines += ["", "Fig. 4b against the assumed Coulomb friction (static = 1.25 x Coulomb; measured dip 43.6 um, "
                  "final current command 0.149 A):", "",
                  "| Coulomb friction [N] | max_dip [um] | peak_velocity [mm/s] | final_current_command [A] |",
                  "|---|---|---|---|"]
        for label in sorted(sens, key=lambda s: float(s.split()[0])):
            m = sens[label]
            lines.append(f"| {label} | {_shown('max_dip', m['max_dip']['value'])} | "
                         f"{_shown('peak_velocity', m['peak_velocity']['value'])} | "
                         f"{m['final_current_command']['value']:.4g} |")
        data["fig4b_coulomb"] = {k: {n: m[n]["value"] for n in ("max_dip", "peak_velocity", "final_current_command")}
                                 for k, m in sens.items()}
    statements = _statements(rigid, dq)
    if statements:
        lines += ["", "The paper's statements on its experiments, on each plant:", "",
                  "| statement | LpmsmPlant | LpmsmDqPlant |", "|---|---|---|"]
        lines += [f"| {text} | {'yes' if a else '**no**'} | {'yes' if b else '**no**'} |"
                  for text, a, b in statements.values()]
        data["statements"] = {k: {"statement": s, "rigid": a, "dq": b} for k, (s, a, b) in statements.items()}
    if plots and "fig4b" in dq and "fig4b" in rigid:
        from lpmsm.orchestrator.plotting import plot_results

        curves = [load_result(rigid["fig4b"]["out_dir"]), load_result(dq["fig4b"]["out_dir"])]
        labels = [_LABELS["rigid"], _LABELS["dq"]]
        if "fig4b" in pwm:
            curves.append(load_result(pwm["fig4b"]["out_dir"]))
            labels.append(_LABELS["dq_pwm"])
        plot_results(curves, out / "dq-plant-fig4b.png", layout=STEP_PANELS[:1], labels=labels, t_max=0.25,
                     title="Fig. 4b conditions (5.316 N at 20 ms): rigid and dq-frame plant")
        lines += ["", "![dq-plant-fig4b](dq-plant-fig4b.png)"]
    return lines + [""], data
