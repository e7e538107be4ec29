"""The studies of issue 11 on synthetic sweep tables: Monte Carlo, w trade-off, the report's section and
its reduced grids (the Fig. 6 analysis: tests/test_study_fig6.py)."""
from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest
import yaml

from lpmsm.orchestrator.sweep_spec import load_sweep
from lpmsm.paper import studies
from lpmsm.paper import study_fig6, study_robustness as rob, study_tradeoff as trade
from lpmsm.paper.plugin import SWEEP_DIR

DELAY = "connections/plant.iq_ref/delay"


@pytest.mark.parametrize("name, full, reduced", [("fig6-stability-map", 2050, 630),
                                                 ("robustness-montecarlo", 1500, 300), ("w-tradeoff", 152, 152)])
def test_the_shipped_sweeps_and_their_reduced_grids_have_the_stated_sizes(name, full, reduced, tmp_path):
    shipped = yaml.safe_load((SWEEP_DIR / f"{name}.yaml").read_text(encoding="utf-8"))
    assert shipped["name"] == name and len(load_sweep(SWEEP_DIR / f"{name}.yaml").cases) == full
    path = studies.reduced_sweep(name, tmp_path)
    assert len(load_sweep(path).cases) == reduced
    small = yaml.safe_load(path.read_text(encoding="utf-8"))
    assert small["name"] == f"{name}-reduced" and small["base"] == shipped["base"] and small["set"] == shipped["set"]
    assert small["unstable"] == shipped["unstable"] == [{"metric": "envelope_ratio", "above": 0.9}]


@pytest.mark.parametrize("name, n, reference", [("fig6-criterion-check", 630, "v_1_3"),
                                                ("criterion-load-check", 96, "v_1_3")])
def test_the_criterion_checks_compare_the_studies_window_with_a_3s_reference(name, n, reference):
    sweep = load_sweep(SWEEP_DIR / f"{name}.yaml")
    assert len(sweep.cases) == n and "v_0p1_0p5" in sweep.metrics
    (condition,) = sweep.unstable
    assert (condition.metric, condition.above) == (reference, 0.9)
    data = yaml.safe_load((SWEEP_DIR / f"{name}.yaml").read_text(encoding="utf-8"))
    assert data["set"]["stop_time"] == 3.0
    assert data["set"]["metrics/v_0p1_0p5"] == {"kind": "envelope_ratio", "signal": "plant.v", "start": 0.1, "stop": 0.5}


def test_every_study_uses_one_criterion_on_the_velocity():
    for name in studies.STUDIES:
        shipped = yaml.safe_load((SWEEP_DIR / f"{name}.yaml").read_text(encoding="utf-8"))
        assert shipped["set"]["metrics/envelope_ratio"] == {"signal": "plant.v", "start": 0.1}
        assert shipped["set"]["stop_time"] == 0.5


def montecarlo(n=40, seed=1) -> pd.DataFrame:
    rng = np.random.default_rng(seed)
    rows = []
    for scheme, (w, identify, adapt) in rob.SCHEMES.items():
        for i in range(n):
            m = 4.55 * (1 + 2 * i / (n - 1))
            unstable = scheme != "2DOFC" and i < 4
            rows.append({"observer.w": w, "identifier.identify": identify, "controller.adapt_ffc": adapt,
                         "plant.M": m, DELAY: 1e-3 * (i % 4),
                         "tracking_error_2norm": (3e-5 if scheme == "2DOFC" else 1e-5) * (1 + rng.random()),
                         "peak_current_command": -(1.0 + rng.random()) if i % 2 else 1.0 + rng.random(),
                         "dM_hat_final": (m - 4.55) + 0.1 * (i - n / 2) / n if identify else 0.0,
                         "envelope_ratio": 1.0 if unstable else 0.01,
                         "status": "unstable" if unstable else "ok", "error": ""})
    rows[0].update(status="timeout", error="")
    return pd.DataFrame(rows)


def test_montecarlo_names_the_schemes_and_derives_the_mass_error():
    t = rob.with_scheme(montecarlo())
    assert (t["scheme"].value_counts() == 40).all() and set(t["scheme"]) == set(rob.SCHEMES)
    prop = t[t["scheme"] == "proposed"]
    assert np.allclose(prop["dM_error"], 0.1 * (np.arange(40) - 20) / 40)
    assert t.loc[t["scheme"] != "proposed", "dM_error"].isna().all()
    assert (t["peak_current_command"] > 0).all()
    table = rob.percentile_table(t)
    assert set(table["quantity"]) == set(rob.METRICS)
    assert len(table[table["quantity"] == "dM_error"]) == 1  # only the proposed scheme identifies
    b = table[(table["scheme"] == "2DOFC") & (table["quantity"] == "tracking_error_2norm")].iloc[0]
    assert b.n == 39 and b.unstable == 0.0  # the time-out is left out
    p = table[(table["scheme"] == "proposed") & (table["quantity"] == "dM_error")].iloc[0]
    stable = prop.loc[~prop["unstable"], "dM_error"]  # the mass error: over the stable cases only
    assert p.unstable == pytest.approx(0.1) and p.n == 36 and p.p50 == pytest.approx(np.percentile(stable, 50))
    lines = rob.percentile_lines(table)
    assert lines[0].startswith("| scheme | quantity | unit | n | unstable | P5 | P50 | P95 | max |")
    assert any(line.startswith("| proposed | identified mass error (proposed) | kg | 36 | 10.0 % |") for line in lines)
    assert any(line.startswith("| proposed | tracking-error 2-norm | mm*s^0.5 | 40 | 10.0 % |") for line in lines)


def tradeoff_table() -> pd.DataFrame:
    rows = []
    for identify in (0, 1):
        for m in (4.55, 13.65):
            for td in (0.0, 2e-3):
                limit = 0.5 if (m == 4.55 and td) else 2.0
                for w in np.round(np.linspace(0.0, 0.9, 19), 10):
                    unstable = w >= limit
                    rows.append({"identifier.identify": identify, "controller.adapt_ffc": bool(identify),
                                 "plant.M": m, DELAY: td, "observer.w": w, "controller.w": w,
                                 "tracking_error_2norm": 1e-4 if unstable else 3e-5 * (1 - w) + 1e-6 * (w - 0.6) ** 2,
                                 "peak_current_command": 7.5 if unstable else 1 + w,
                                 "peak_current_rate": 7500.0 if unstable else 500 * (1 + w),
                                 "peak_current_rate_after_1ms": 7000.0 if unstable else 300 * (1 + w),
                                 "envelope_ratio": 1.0 if unstable else 0.0,
                                 "status": "unstable" if unstable else "ok", "error": ""})
    return pd.DataFrame(rows)


def test_tradeoff_best_w_is_the_stable_w_of_least_norm_below_the_first_unstable():
    c = trade.curves(tradeoff_table())
    assert list(c.columns[-6:]) == ["scheme", "mass_ratio", "delay_ms", "w", "unstable", "undecided"]
    best = trade.best_w(c)
    assert len(best) == 8
    limited = best[(best["mass_ratio"] == 1.0) & (best["delay_ms"] == 2.0)]
    assert (limited["w_best"] == 0.45).all() and (limited["w_first_unstable"] == 0.5).all()
    free = best[(best["mass_ratio"] == 3.0) & (best["delay_ms"] == 0.0)]
    assert (free["w_best"] == 0.9).all() and free["w_first_unstable"].isna().all()
    assert free.iloc[0].rate_best == pytest.approx(950.0)
    lines = trade.best_w_lines(best)
    assert len(lines) == 10 and lines[3] == "| 2DOFC + robust | 1 | 2 | 0.03036 | 0.45 | 0.01652 | 1.45 | 725 | 435 | 0.5 |"


def fig6_table() -> pd.DataFrame:
    rows = []
    for reading in (1, 0):
        for m in (4.55, 13.65):
            for td in (0.0, 2e-3):
                limit = {(1, 0.0): 9.0, (1, 2e-3): 0.45 + 0.4 * (m > 5), (0, 0.0): 9.0, (0, 2e-3): 0.62}[(reading, td)]
                for w in np.round(np.linspace(0.0, 1.0, 11), 10):
                    unstable = w >= limit
                    rows.append({study_fig6.READING: reading, study_fig6.MASS: m, DELAY: td, study_fig6.W: w,
                                 "envelope_ratio": 1.0 if unstable else 0.0,
                                 "tracking_error_2norm": 1e-5, "peak_current_command": 1.0,
                                 "status": "unstable" if unstable else "ok", "error": ""})
    return pd.DataFrame(rows)


def test_the_report_section_has_the_three_studies_their_figures_and_json(tmp_path):
    frames = {"fig6-stability-map": fig6_table(), "robustness-montecarlo": montecarlo(),
              "w-tradeoff": tradeoff_table()}
    lines, data = studies.write_studies(tmp_path, frames, mode="reduced")
    text = "\n".join(lines)
    for heading in ("## Studies (issue 11)", "### Fig. 6 by co-simulation", "### Robustness of the three schemes",
                    "### The w trade-off"):
        assert heading in text
    assert "`lpmsm sweep fig6-stability-map`" in text and "reduced.yaml" in text
    for png in ("fig6.png", "robustness.png", "w-tradeoff.png"):
        assert (tmp_path / png).stat().st_size > 10_000
    assert data["mode"] == "reduced" and data["fig6-stability-map"]["cases"] == 88
    limits = data["fig6-stability-map"]["limits"]
    assert len(limits) == 8
    at = next(r for r in limits if r["reading"] == 1 and r["mass_ratio"] == 1.0 and r["delay_ms"] == 2.0)
    assert (at["w_stable"], at["w_unstable"]) == pytest.approx((0.4, 0.5))
    assert at["sampled"] == pytest.approx(0.4885, abs=2e-4)  # the published gains of the FMUs
    censored = next(r for r in limits if r["reading"] == 1 and r["delay_ms"] == 0.0)
    assert censored["censored"] and censored["w_unstable"] is None
    assert data["robustness-montecarlo"]["status"] == {"ok": 111, "unstable": 8, "timeout": 1}
    assert studies.write_studies(tmp_path, {}) == ([], {})


def test_a_reduced_grid_names_one_factor(tmp_path, monkeypatch):
    monkeypatch.setitem(studies.REDUCED, "w-tradeoff", {"zip": {"identifier.identify": [0], "controller.adapt_ffc": [0]}})
    with pytest.raises(ValueError, match="reduced grid of w-tradeoff: 'zip' names 2 factors of vary, not one"):
        studies.reduced_sweep("w-tradeoff", tmp_path)


def test_run_studies_refuses_an_unknown_mode(tmp_path):
    with pytest.raises(ValueError, match="expected one of reduced, full, none"):
        studies.run_studies(tmp_path, mode="half")
    assert studies.run_studies(tmp_path, mode="none") == {}
    assert not (tmp_path / "studies").exists()
    assert math.isclose(studies.FIG6_CURVE_MASSES[-1], 3.0)


def test_the_studies_run_through_the_sweep_engine_into_the_report_section(tmp_path, monkeypatch, fmu_dir):
    """Tiny grids of the three shipped sweeps, in this process: the analyses read the engine's tables."""
    monkeypatch.setattr(studies, "REDUCED", {
        "fig6-stability-map": {"observer.gsc_placement": [1], "plant.M": [4.55],
                               "connections/plant.iq_ref/delay": ["2 ms"], "observer.w": [0.35, 0.45, 0.55, 0.65]},
        "robustness-montecarlo": {"sample": {"n": 2}},
        "w-tradeoff": {"plant.M": [13.65], "connections/plant.iq_ref/delay": ["2 ms"]},
    })
    frames = studies.run_studies(tmp_path, mode="reduced", workers=0, fmu_dir=fmu_dir, progress=lambda line: None)
    assert [len(frames[n]) for n in studies.STUDIES] == [4, 6, 2 * 19]
    fig6 = frames["fig6-stability-map"]
    assert list(fig6["status"]) == ["ok", "ok", "unstable", "unstable"]  # sampled limit 0.4885 (docs/design.md)
    lines, data = studies.write_studies(tmp_path, frames, plots=False)
    (limit,) = data["fig6-stability-map"]["limits"]
    assert (limit["w_stable"], limit["w_unstable"]) == (0.45, 0.55) and limit["off_sampled"] == 0.0
    assert {r["scheme"] for r in data["robustness-montecarlo"]["percentiles"]} == set(rob.SCHEMES)
    assert len(data["w-tradeoff"]["best_w"]) == 2
    assert "| identifier only | 1 | 2 | (0.45, 0.55] | 0.5727 | 0.4885 | – |" in lines


def test_the_report_command_offers_the_studies_modes():
    import argparse

    from lpmsm.paper.commands import report as command

    parser = argparse.ArgumentParser()
    command.register(parser.add_subparsers())
    (studies_option,) = [a for a in parser._subparsers._group_actions[0].choices["report"]._actions
                         if a.dest == "studies"]
    assert tuple(studies_option.choices) == studies.MODES and studies_option.default == "reduced"
