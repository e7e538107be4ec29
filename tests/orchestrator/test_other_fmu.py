"""A scenario with the plant replaced by an FMU of another implementation (C, gcc) runs unchanged but for the path."""
from __future__ import annotations

import shutil

import numpy as np
import pytest

from lpmsm.orchestrator.errors import ScenarioError
from lpmsm.orchestrator.results import load_result
from lpmsm.orchestrator.runner import run_scenario

from conftest import SCENARIOS


@pytest.fixture
def c_scenarios(tmp_path, c_plant_fmu):
    """Copies of the shipped scenarios in which only the plant's FMU path differs."""
    for path in SCENARIOS.glob("*.yaml"):
        shutil.copy(path, tmp_path / path.name)
    base = tmp_path / "base-closed-loop.yaml"
    text = base.read_text()
    assert text.count("    fmu: plant\n") == 1
    base.write_text(text.replace("    fmu: plant\n", f"    fmu: {c_plant_fmu}\n"))
    return tmp_path


def test_c_plant_is_a_valid_fmu(c_plant_fmu):
    from fmpy.validation import validate_fmu

    assert validate_fmu(str(c_plant_fmu)) == []


def test_fig3a_with_a_c_plant(c_scenarios, fmu_dir, tmp_path):
    run = run_scenario(c_scenarios / "fig3a-nominal-step.yaml", tmp_path / "c", fmu_dir=fmu_dir)
    meta = load_result(run.out_dir).metadata
    assert meta["fmus"]["plant"]["model_name"] == "CMassDamper"
    assert meta["fmus"]["plant"]["generation_tool"].startswith("gcc")
    assert run.metrics["rise_time_90"]["value"] == pytest.approx(0.05, rel=0.02)
    assert run.metrics["overshoot"]["value"] < 0.01
    # the same loop with the project's plant: the ideal-current-loop C plant follows within 2 % of the step
    ref = run_scenario(SCENARIOS / "fig3a-nominal-step.yaml", tmp_path / "py", fmu_dir=fmu_dir)
    xc, xp = load_result(run.out_dir)["plant.x"], load_result(ref.out_dir)["plant.x"]
    assert np.max(np.abs(xc - xp)) < 0.02 * 1e-3


def test_declared_dependencies_are_used_for_loop_detection(c_scenarios, fmu_dir, tmp_path):
    """Without master.order the pythonfmu controller and observer (no declared dependencies: all inputs)
    form a real algebraic loop through dM_hat; the C plant (x, v without feedthrough) is not part of it."""
    path = c_scenarios / "base-closed-loop.yaml"
    path.write_text(path.read_text().replace("  order: [controller, observer, plant]\n", ""))
    with pytest.raises(ScenarioError, match=r"algebraic loop among direct-feedthrough FMUs: "
                                            r"controller\.iq_c -> observer\.iq_c -> observer\.d[MD]_hat -> "
                                            r"controller\.d[MD]_hat -> controller\.iq_c") as info:
        run_scenario(path, tmp_path / "out", fmu_dir=fmu_dir)
    assert "plant" not in str(info.value).split("FMUs: ")[1].split(";")[0]
