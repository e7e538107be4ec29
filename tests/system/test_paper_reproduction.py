"""Issue 5 acceptance: the shipped scenarios, run by ``lpmsm report``, against the paper's published values.

One module fixture runs the report through the CLI (``lpmsm report --studies none``, every case
through the orchestrator, as a user runs it, without the sweeps of the studies); the tests read its ``report.json``.  Tolerances are the issue's; where the paper's
value is not reached the test says so as a strict xfail, and report.md explains the gap.
"""
from __future__ import annotations

import json

import pytest

from lpmsm.orchestrator.cli import main
from lpmsm.paper.cases import CASES, FIGURES

TRUE_DM_SIM = 2 * 4.55          # Fig. 7: M = 3 x 4.55 kg
TRUE_DM_EXP = 11.08             # Figs. 9-12: the added mass
EQ13_0P1CM = 4.55 * 77.7944 ** 2 / (35.44 * 100.0) / 10.0     # 0.777 A, eq. (13) for 0.1 cm
EQ34_0P1CM_3M = 3 * EQ13_0P1CM                                  # 2.331 A, eq. (34)


@pytest.fixture(scope="module")
def report(tmp_path_factory, fmu_dir):
    out = tmp_path_factory.mktemp("report")
    # the studies' sweeps are tested on their own (tests/test_studies.py): here the paper's cases only
    assert main(["report", "--out", str(out), "--fmu-dir", str(fmu_dir), "--studies", "none"]) == 0
    return out, json.loads((out / "report.json").read_text())


def metric(report, case_id, name):
    return report[1][case_id]["metrics"][name]["value"]


def test_the_report_has_every_case_its_figures_and_tables(report):
    out, data = report
    assert {c.id for c in CASES} <= data.keys()
    for fig in FIGURES:
        assert (out / f"{fig.id}.png").stat().st_size > 10_000
    text = (out / "report.md").read_text()
    for fig in FIGURES:
        assert fig.title in text
    assert data["fig7b"]["metrics"]["tracking_error_2norm"]["unit"] == "m*s^0.5"
    assert data["fig7d"]["metrics"]["dM_hat_final"]["unit"] == "kg"


def test_fig3a_tracks_the_reference_model(report):
    assert metric(report, "fig3a", "rise_time_90") == pytest.approx(0.05, rel=0.02)
    assert metric(report, "fig3a", "overshoot") < 0.01


def test_fig3b_dip_of_the_published_gains_is_the_papers_9_um(report):
    assert metric(report, "fig3b", "max_dip") == pytest.approx(9e-6, rel=0.10)


@pytest.mark.parametrize("case_id, published", [("fig7b", 0.0314e-3), ("fig7c", 0.0141e-3)])
def test_fig7_two_norms_of_schemes_b_and_c(report, case_id, published):
    # The paper's 2-norms are in mm*s^0.5 (0.0314 mm s^0.5 = 3.14e-5 m s^0.5).
    assert metric(report, case_id, "tracking_error_2norm") == pytest.approx(published, rel=0.15)


def test_fig7d_two_norm_at_1khz_is_at_most_0p0030(report):
    """Issue 13's target for the digital drive: the identifier ahead of the controller (0.00298; 0.00443 with
    the estimate one sample later, fig7d_late, whose loop is otherwise the same)."""
    d, late = metric(report, "fig7d", "tracking_error_2norm"), metric(report, "fig7d_late", "tracking_error_2norm")
    assert d <= 0.0030e-3
    assert late == pytest.approx(4.433e-6, rel=1e-3) and d < 0.7 * late


def test_fig7d_improves_on_b_and_c_and_gsc_matters(report):
    n = {k: metric(report, k, "tracking_error_2norm") for k in ("fig7b", "fig7c", "fig7d", "fig7d_gsc1")}
    assert n["fig7b"] > n["fig7c"] > n["fig7d"]
    assert n["fig7d_gsc1"] > n["fig7d"]


def test_fig7d_identifies_dm_within_1_percent_by_0p1_s(report):
    assert metric(report, "fig7d", "dM_hat_0.1s") == pytest.approx(TRUE_DM_SIM, rel=0.01)


def test_fig7_peak_currents_beside_eq34(report):
    # The 2DOFC's feedforward uses the nominal mass, so its peak is eq. (13)'s nominal value
    # (Tustin's first sample: +2.4 %), a third of eq. (34) at 3 M.
    assert metric(report, "fig7b", "peak_current_command") == pytest.approx(EQ13_0P1CM, rel=0.03)
    # The proposed scheme adapts after the first samples and stays below ideal model following.
    assert EQ13_0P1CM < metric(report, "fig7d", "peak_current_command") < EQ34_0P1CM_3M
    assert report[1]["fig7d"]["paper"]["peak_current_command"]["value"] == pytest.approx(2.331, abs=5e-4)


def test_fig8_robust_control_regulates_better(report):
    for b, c in (("fig8b", "fig8c"), ("fig10b", "fig10c")):
        assert metric(report, c, "max_dip") < metric(report, b, "max_dip")
        assert metric(report, c, "restore_time") < metric(report, b, "restore_time")


def test_experimental_conditions(report):
    # 2 ms dead time injected on the current command, 1 um encoder, dM = 11.08 kg.
    assert metric(report, "fig9d", "tracking_error_2norm") < metric(report, "fig9b", "tracking_error_2norm")
    assert metric(report, "fig12d", "tracking_error_2norm") < metric(report, "fig12b", "tracking_error_2norm")
    assert metric(report, "fig9d", "dM_hat_final") == pytest.approx(TRUE_DM_EXP, rel=0.01)
    # Stable with the dead time: the step settles to the command, the load step is rejected.
    for cid in ("fig4a", "fig9c", "fig9d"):      # (2DOFC alone at 3.4 M rings for longer: fig9b)
        assert abs(metric(report, cid, "final_position") - 1e-3) <= 1e-6      # one encoder count
    for cid in ("fig4b", "fig10b", "fig10c"):
        assert abs(metric(report, cid, "final_position")) <= 1e-6
    assert all(c["holds"] for c in report[1]["comparisons"].values())


def test_the_proposed_scheme_on_a_plant_with_a_resonance(report):
    """The report's two-mass section: Fig. 7d on the rigid and the two-mass plant (one extra run)."""
    from lpmsm.paper.cases import RESONANCE

    out, data = report
    assert RESONANCE.title in (out / "report.md").read_text()
    assert (out / f"{RESONANCE.id}.png").stat().st_size > 10_000
    r = data["resonance"]
    assert r["tracking_error_2norm"]["rigid"] == data["fig7d"]["metrics"]["tracking_error_2norm"]["value"]
    assert r["tracking_error_2norm"]["rigid"] < r["tracking_error_2norm"]["two_mass"] < 0.0314e-3
    assert r["peak_current_command"]["two_mass"] < r["peak_current_command"]["rigid"]


@pytest.fixture(scope="module")
def near_continuous(tmp_path_factory, fmu_dir):
    """Figs. 7b, c, d in the near-continuous reading (20 kHz, ideal current loop): the paper's own condition
    (docs/studies.md, rate study)."""
    from lpmsm.orchestrator.runner import run_scenario
    from lpmsm.paper.plugin import SCENARIO_DIR

    out = tmp_path_factory.mktemp("near-continuous")
    norms = {}
    for case, scenario, rate in (("fig7b", "fig7b-2dofc", "rate-20kHz"), ("fig7c", "fig7c-robust", "rate-20kHz"),
                                 ("fig7d", "fig7d-proposed", "rate-20kHz-proposed")):
        path = out / f"{case}.yaml"
        path.write_text(f"include: [{SCENARIO_DIR / scenario}.yaml, {SCENARIO_DIR}/parts/{rate}.yaml, "
                        f"{SCENARIO_DIR}/parts/ideal-current-loop.yaml]\nname: {case}-near-continuous\n")
        norms[case] = run_scenario(path, out / case, fmu_dir=fmu_dir).metrics["tracking_error_2norm"]["value"]
    return norms


def test_near_continuously_fig7d_is_at_most_0p0016_and_7b_7c_within_3_percent(near_continuous):
    assert near_continuous["fig7d"] <= 0.0016e-3                    # 0.001539
    assert near_continuous["fig7b"] == pytest.approx(0.0314e-3, rel=0.03)   # 0.03146
    assert near_continuous["fig7c"] == pytest.approx(0.0141e-3, rel=0.03)   # 0.01412
