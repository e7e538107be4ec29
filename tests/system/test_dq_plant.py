"""The detailed plant in the closed loop: every shipped scenario on it, and the rigid plant's trajectories without its extras.

A variant of a shipped scenario that changes only ``fmus.plant.fmu`` to ``dq_plant`` must run to the end (the
plant honours the contract of docs/fmus.md, "Replacing the plant"), stay stable and give its metrics. The list is
the shipped scenario folder itself, so scenarios added later are run too (about 0.15 s each here).
"""
from __future__ import annotations

import json
import math

import numpy as np
import pytest

from lpmsm.orchestrator.results import load_result
from lpmsm.orchestrator.runner import run_scenario
from lpmsm.orchestrator.scenario import Sine
from lpmsm.paper.plugin import SCENARIO_DIR

SHIPPED = sorted(p.name for p in SCENARIO_DIR.glob("*.yaml"))
#: The dq plant without what the rigid plant lacks: no cogging, no friction (the inverter is the average model).
PLAIN = "{f_coulomb: 0.0, f_static: 0.0, cog_amplitude: 0.0}"


def _variant(tmp_path, scenario: str, plant: str, start: str = "") -> tuple:
    variant = tmp_path / f"{plant}-{scenario}"
    extra = f", start: {start}" if start else ""
    variant.write_text(f"include: {SCENARIO_DIR / scenario}\nname: {plant}-{scenario[:-5]}\n"
                       f"fmus: {{plant: {{fmu: {plant}{extra}}}}}\n")
    out = tmp_path / f"out-{plant}-{scenario[:-5]}"
    return run_scenario(variant, out), load_result(out)


@pytest.mark.parametrize("scenario", SHIPPED)
def test_every_shipped_scenario_runs_on_the_dq_plant(scenario, tmp_path):
    run, sig = _variant(tmp_path, scenario, "dq_plant")
    assert json.loads((run.out_dir / "run.json").read_text())["status"] == "complete"
    assert run.setup.infos["plant"].model_name == "LpmsmDqPlant"
    values = {k: m["value"] for k, m in run.metrics.items()}
    # a load below the 2.5 N static friction (the 1 N cases) does not move the mover: no dip, hence no restore time
    held = values.get("max_dip") == 0.0
    assert all(math.isfinite(v) for k, v in values.items() if not (held and k == "restore_time")), values
    assert np.max(np.abs(sig["plant.iq"])) < 5.0
    if not any(isinstance(i.signal, Sine) for i in run.setup.scenario.inputs) and run.setup.scenario.stop_time >= 0.3:
        assert abs(sig["plant.v"][-1]) < 1e-3        # at rest at the end (held by static friction: exactly 0)


@pytest.mark.parametrize("scenario", ["fig7d-proposed.yaml", "fig11d-proposed.yaml", "fig3b-load-step.yaml"])
def test_without_cogging_and_friction_the_closed_loop_is_the_rigid_plants(scenario, tmp_path):
    """Every recorded signal within 1e-6 of its peak of the same scenario on LpmsmPlant.

    The plants then differ only by the coupling of the axes through the speed voltages, whose effect on iq is at
    most omega_e^2 Ld Lq di / Kp^2 (tests/fmus/test_dq_plant_model.py): at these scenarios' speeds (below 0.04
    m/s, omega_e < 4.2 rad/s) and current steps (below 2 A), 1.4e-6 A against currents near 1 A, and the loop's
    signals follow it more weakly still (measured: at most 4.7e-9 of the peak, controller.e_x). Scenarios without quantization:
    with the 1 um encoder a difference that small can still move x across a count.
    """
    rigid = _variant(tmp_path, scenario, "plant")[1]
    mine = _variant(tmp_path, scenario, "dq_plant", PLAIN)[1]
    assert rigid.signals.keys() == mine.signals.keys()
    for name, b in rigid.signals.items():
        assert np.max(np.abs(mine[name] - b)) <= 1e-6 * np.max(np.abs(b)), name
