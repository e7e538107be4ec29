"""The plant contract in practice: Fig. 7d on the two-mass plant, and every shipped scenario with the plant swapped.

A variant of a shipped scenario that changes only ``fmus.plant.fmu`` to ``two_mass_plant`` must run to the end
(the replacement honours the contract of docs/fmus.md, "Replacing the plant"), stay stable and give finite metrics.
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


@pytest.fixture(scope="module")
def fig7d_both(tmp_path_factory, fmu_dir):
    out = tmp_path_factory.mktemp("fig7d")
    return {name: run_scenario(SCENARIO_DIR / f"{name}.yaml", out / name, fmu_dir=fmu_dir).metrics
            for name in ("fig7d-proposed", "fig7d-two-mass")}


def test_fig7d_two_mass_is_fig7d_on_the_other_plant():
    text = (SCENARIO_DIR / "fig7d-two-mass.yaml").read_text()
    assert [line for line in text.splitlines() if line and not line.startswith("#")] == [
        "include: fig7d-proposed.yaml", "name: fig7d-two-mass", "fmus: {plant: {fmu: two_mass_plant}}"]


def test_the_proposed_scheme_stays_stable_with_the_resonance_and_tracks_worse(fig7d_both):
    rigid, two = ({k: m["value"] for k, m in fig7d_both[n].items()} for n in ("fig7d-proposed", "fig7d-two-mass"))
    assert abs(two["final_position"] - 1e-3) < 1e-6          # settled on the 0.1 cm step (measured 2.3e-8 m off)
    assert two["overshoot"] < 0.05                           # measured 0.026 (rigid: 7e-4)
    # the spring costs tracking: 2-norm 0.0176 against 0.0044 mm s^0.5, still under the 2DOFC's 0.0314 on the
    # rigid plant; the first current peak is the motor's 4.55 kg alone, before the spring passes the load on
    assert rigid["tracking_error_2norm"] < two["tracking_error_2norm"] < 0.0314e-3
    assert two["peak_current_command"] < rigid["peak_current_command"]


@pytest.mark.parametrize("scenario", SHIPPED)
def test_every_shipped_scenario_runs_with_the_plant_swapped(scenario, tmp_path, fmu_dir):
    variant = tmp_path / "variant.yaml"
    variant.write_text(f"include: {SCENARIO_DIR / scenario}\nname: two-mass-{scenario[:-5]}\n"
                       "fmus: {plant: {fmu: two_mass_plant}}\n")
    run = run_scenario(variant, tmp_path / "out", fmu_dir=fmu_dir)
    assert json.loads((tmp_path / "out" / "run.json").read_text())["status"] == "complete"
    assert run.setup.infos["plant"].model_name == "LpmsmTwoMassPlant"
    assert all(math.isfinite(m["value"]) for m in run.metrics.values()), run.metrics
    # stable: no limit cycle at the current limit (with c = 78 N s/m the 2 ms dead-time cases cycled at 7.5 A), and
    # at rest at the end where the command ends at rest (measured: at most 5e-3 m/s, fig9b's lightly damped 2DOFC)
    sig = load_result(tmp_path / "out")
    assert np.max(np.abs(sig["plant.iq"])) < 5.0
    if not any(isinstance(i.signal, Sine) for i in run.setup.scenario.inputs) and run.setup.scenario.stop_time >= 0.3:
        tail = sig["plant.v"][-len(sig["plant.v"]) // 5:]
        assert np.max(np.abs(tail)) < 1e-2
