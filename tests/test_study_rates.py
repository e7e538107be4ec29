"""The rate study (issue 13, section 1): the analysis on a synthetic table, the rate parts on a real case,
the shipped rate sweeps loading and checking against the FMUs."""
from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest
import yaml

from lpmsm.orchestrator.results import load_result
from lpmsm.orchestrator.runner import run_scenario
from lpmsm.orchestrator.sweep_run import check_sweep
from lpmsm.orchestrator.sweep_spec import load_sweep
from lpmsm.paper import studies
from lpmsm.paper import study_rates as rates
from lpmsm.paper.plugin import SCENARIO_DIR, SWEEP_DIR

RATES = (1.0, 20.0)


def _fig7_table() -> pd.DataFrame:
    """Synthetic rows of rate-fig7: schemes b, c, d, d with G_sc = 1 x 1 and 20 kHz x both current loops.
    The 2-norm is the paper's x (1 + 1/rate) with the ideal loop, x (1.2 + 1/rate) with the PI loop, except
    d with G_sc = 1, which is 5 x the paper everywhere (no reading reproduces it)."""
    paper = {"b": 0.0314e-3, "c": 0.0141e-3, "d": 0.0016e-3, "g": 0.0028e-3}
    rows = []
    for scheme, (w, ident, gsc) in {"b": (0.0, 0, True), "c": (0.5, 0, True), "d": (0.5, 1, True),
                                    "g": (0.5, 1, False)}.items():
        for khz in RATES:
            for ideal in (False, True):
                f = 5.0 if scheme == "g" else (1.0 if ideal else 1.2) + 1.0 / khz
                rows.append({"case": len(rows), "case_hash": "x", "observer.w": w, "controller.w": w,
                             "identifier.identify": ident, "controller.adapt_ffc": bool(ident),
                             "observer.use_gsc": gsc, "controller.Ts": 1e-3 / khz, "observer.Ts": 1e-3 / khz,
                             "fmus/controller/step": 1e-3 / khz, "fmus/observer/step": 1e-3 / khz,
                             "fmus/plant/step": 1e-3 / khz, "record/interval": 1e-3 / khz,
                             "plant.ideal_current_loop": ideal, "tracking_error_2norm": paper[scheme] * f,
                             "peak_current_command": 2.0, "dM_hat_0.1s": 9.1 if ident else 0.0,
                             "status": "ok", "error": "", "wall_time_s": 0.1, "worker": "local", "attempts": 1})
    return pd.DataFrame(rows)


def test_the_analysis_names_the_cases_the_readings_and_the_closest_one():
    t = rates.tidy({"rate-fig7": _fig7_table()})
    assert set(t["case"]) == {"fig7b", "fig7c", "fig7d", "fig7d_gsc1"}
    assert set(t["rate_khz"]) == set(RATES) and set(t["loop"]) == set(rates.LOOPS.values())
    assert "observer.w" not in set(t["quantity"]) and "dM_hat_0.1s" in set(t["quantity"])
    q = rates.quantity_table(t)
    norm = q[q["quantity"] == "tracking_error_2norm"].set_index("case")
    assert norm.loc["fig7b", "paper"] == pytest.approx(0.0314e-3)
    assert norm.loc["fig7b", "digital"] == pytest.approx(0.0314e-3 * 2.2)
    assert norm.loc["fig7b", "continuous"] == pytest.approx(0.0314e-3 * 1.05)
    assert (norm.loc[["fig7b", "fig7c", "fig7d"], "closest"] == "ideal @ 20 kHz").all()
    v = rates.figure_verdicts(q).set_index("figure").loc["Fig. 7"]
    assert v["n"] == 4 and v["best"] == "ideal @ 20 kHz"
    assert (v["continuous_within"], v["digital_within"]) == (3, 0)
    assert v["continuous_median"] == pytest.approx(np.median([0.05, 0.05, 0.05, 4.0]))
    lines = rates.table_lines(q)
    assert lines[0].startswith("| case | quantity | unit | paper | PI 30 kHz @ 1 kHz | PI 30 kHz @ 20 kHz | ideal @ 1")
    assert any(line.startswith("| fig7b | tracking_error_2norm | mm*s^0.5 | 0.0314 (simulated) |") and "**0.03297**"
               in line for line in lines)
    assert "| Fig. 7 |" in "\n".join(rates.verdict_lines(rates.figure_verdicts(q)))


def test_the_report_section_and_its_figure(tmp_path):
    lines, data = studies.write_rate_study(tmp_path, {"rate-fig7": _fig7_table()}, mode="reduced")
    text = "\n".join(lines)
    assert "### At what rate were the paper's simulations made? (16 cases)" in text and "![rates](rates.png)" in text
    assert (tmp_path / "rates.png").stat().st_size > 10_000
    assert data["cases"] == {"rate-fig7": 16} and len(data["table"]) == 7  # 4 norms, peak current of d, dM_hat of d and d(G_sc = 1)
    assert data["verdicts"][0]["best"] == "ideal @ 20 kHz"
    assert studies.write_rate_study(tmp_path, {}) == ([], {})


def test_the_reduced_grid_keeps_the_reduced_rates_of_every_rate_key(tmp_path):
    for name in rates.SWEEPS:
        assert len(load_sweep(SWEEP_DIR / f"{name}.yaml").cases) % 10 == 0
    path = studies.reduced_rate_sweep("rate-fig7", tmp_path)
    small = yaml.safe_load(path.read_text(encoding="utf-8"))
    z = next(item["zip"] for item in small["vary"] if "zip" in item and "controller.Ts" in item["zip"])
    assert set(z) == set(rates.RATE_KEYS)
    assert z["controller.Ts"] == [0.001, 0.0002, 0.00005] and z["fmus/plant/step"] == ["1/1000", "1/5000", "1/20000"]
    assert len(load_sweep(path).cases) == 4 * 3 * 2
    with pytest.raises(ValueError, match="not a rate sweep"):
        rates.reduce_rates({"vary": [{"plant.M": [1.0]}]})


@pytest.mark.parametrize("name", rates.SWEEPS)
def test_the_rate_sweeps_check_against_the_fmus(name, fmu_dir):
    plan = check_sweep(SWEEP_DIR / f"{name}.yaml", fmu_dir=fmu_dir)
    assert len(plan.tasks) == len(load_sweep(SWEEP_DIR / f"{name}.yaml").cases) > 0


def _with_rate(tmp_path, *parts: str) -> "pathlib.Path":  # noqa: F821
    """Fig. 7d cut to 20 ms with the parts ``parts`` included."""
    name = "-".join(("fig7d", *parts))
    path = tmp_path / f"{name}.yaml"
    path.write_text(yaml.safe_dump({"include": [str(SCENARIO_DIR / "fig7d-proposed.yaml"),
                                                *(str(SCENARIO_DIR / "parts" / f"{p}.yaml") for p in parts)],
                                    "name": name, "stop_time": 0.02}), encoding="utf-8")
    return path


def test_a_rate_part_runs_a_real_case_at_its_rate(tmp_path, fmu_dir):
    """Fig. 7d, 20 ms: the 1 kHz part is the shipped case bit for bit; the 10 kHz part steps and records at
    0.1 ms, and with the ideal current loop the plant's current is the command."""
    base = run_scenario(_with_rate(tmp_path), tmp_path / "base", fmu_dir=fmu_dir)
    one = run_scenario(_with_rate(tmp_path, "rate-1kHz-proposed"), tmp_path / "one", fmu_dir=fmu_dir)
    assert ({k: repr(m["value"]) for k, m in one.metrics.items()}
            == {k: repr(m["value"]) for k, m in base.metrics.items()})
    fast = run_scenario(_with_rate(tmp_path, "rate-10kHz-proposed"), tmp_path / "fast", fmu_dir=fmu_dir)
    r = load_result(fast.out_dir)
    t = np.asarray(r.time)
    assert len(t) == 201 and np.allclose(np.diff(t), 1e-4)
    assert math.isfinite(fast.metrics["tracking_error_2norm"]["value"])
    assert fast.metrics["tracking_error_2norm"]["value"] < base.metrics["tracking_error_2norm"]["value"]
    ideal = load_result(run_scenario(_with_rate(tmp_path, "rate-10kHz-proposed", "ideal-current-loop"), tmp_path / "ideal",
                                     fmu_dir=fmu_dir).out_dir)
    assert np.allclose(np.asarray(ideal["plant.iq"]), np.asarray(ideal["plant.iq_ref"]), atol=1e-12)
