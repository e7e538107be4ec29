"""The report's section on the detailed plant: variants that change one line, the table against the measured values."""
from __future__ import annotations

from lpmsm.orchestrator.runner import run_scenario
from lpmsm.paper import study_dq_plant as study
from lpmsm.paper.plugin import SCENARIO_DIR


def test_a_variant_is_the_shipped_scenario_with_the_plants_fmu_changed():
    text = study.variant_yaml("fig4b", "dq", {})
    assert text.splitlines() == [f"include: {SCENARIO_DIR / 'fig4b-exp-load.yaml'}", "name: fig4b-dq",
                                 "fmus: {plant: {fmu: dq_plant}}"]
    assert study.variant_yaml("fig4a", "dq_pwm", {"pwm": True}).splitlines()[1:] == [
        "name: fig4a-dq_pwm", "fmus: {plant: {fmu: dq_plant, start: {pwm: true}}}"]


def test_fig4b_on_both_plants_beside_the_measured_dip(tmp_path, fmu_dir):
    rigid_run = run_scenario(SCENARIO_DIR / "fig4b-exp-load.yaml", tmp_path / "runs" / "fig4b", fmu_dir=fmu_dir)
    rigid = {"fig4b": {"metrics": rigid_run.metrics, "out_dir": rigid_run.out_dir}}
    variants = {"dq": ({}, ("fig4b",)), "dq_coulomb_0N": ({"f_coulomb": 0.0, "f_static": 0.0}, ("fig4b",))}
    runs = study.run_variants(tmp_path, variants=variants, fmu_dir=fmu_dir, progress=lambda _: None)
    assert (tmp_path / "dq-plant" / "scenarios" / "fig4b-dq.yaml").is_file()
    lines, data = study.section(tmp_path, rigid, runs, plots=True)
    dip = data["cases"]["fig4b"]["max_dip"]
    assert dip["measured"] == 5.316 * 8.2e-6
    # the rigid plant's 56 um against the measured 43.6 um; friction makes the dq plant's dip smaller (35 um)
    assert dip["dq"] < dip["rigid"] and dip["toward"] == "yes"
    assert any(line.startswith("| fig4b | max_dip | 43.59 | 56 | 35 |") for line in lines), lines
    # without friction the dq plant's dip is the rigid plant's within one 1 um encoder count (measured 57 against
    # 56 um: its 2 N of cogging acts over the motion)
    assert abs(data["fig4b_coulomb"]["0"]["max_dip"] - dip["rigid"]) < 1.5e-6
    assert (tmp_path / "dq-plant-fig4b.png").stat().st_size > 10_000
