"""Acceptance on the scenarios as shipped: the paper's Fig. 3a closed loop through the three project FMUs.

The FMUs are built into the session's temporary folder (``fmu_dir`` fixture), not build/fmus.
"""
from __future__ import annotations

import numpy as np
import pytest

from lpmsm.orchestrator.results import load_result
from lpmsm.orchestrator.runner import run_scenario

from conftest import SCENARIOS

STEP = 1e-3  # the 0.1 cm position command [m]


@pytest.fixture(scope="module")
def nominal(fmu_dir, tmp_path_factory):
    return run_scenario(SCENARIOS / "fig3a-nominal-step.yaml", tmp_path_factory.mktemp("fig3a"), fmu_dir=fmu_dir)


@pytest.fixture(scope="module")
def deadtime(fmu_dir, tmp_path_factory):
    return run_scenario(SCENARIOS / "fig3a-deadtime-2ms.yaml", tmp_path_factory.mktemp("fig3a_dt"), fmu_dir=fmu_dir)


def test_nominal_step_meets_the_reference_model(nominal):
    m = {k: v["value"] for k, v in nominal.metrics.items()}
    assert m["rise_time_90"] == pytest.approx(0.05, rel=0.02)   # t_rc of G_dr, paper Section III
    assert m["overshoot"] < 0.01
    assert m["final_position"] == pytest.approx(STEP, rel=0.01)
    # eq. (13): I_q,max = M mu_dr^2 / (K_t K_x) per volt of step; 0.1 V here -> 0.777 A
    assert m["peak_current_command"] == pytest.approx(4.55 * 77.7944**2 / (35.44 * 100) * 0.1, rel=0.05)
    assert nominal.metrics["rise_time_90"]["unit"] == "s"


def test_two_ms_dead_time_on_the_current_command_stays_stable(nominal, deadtime):
    link = [lk for lk in deadtime.setup.plan.links if lk.dst_unit == "plant" and lk.dst_var == "iq_ref"]
    assert [(lk.src_unit, lk.src_var, lk.delay) for lk in link] == [("observer", "iq_ref", 2)]  # 2 ms = 2 ticks of 1 ms
    r = load_result(deadtime.out_dir)
    # the plant's input is the observer's output of exactly 2 ms before (rows every 1 ms), initial output before
    iq_obs, iq_plant = r["observer.iq_ref"], r["plant.iq_ref"]
    assert list(iq_plant[3:]) == list(iq_obs[1:-2]) and list(iq_plant[:3]) == [iq_obs[0]] * 3
    assert np.max(np.abs(iq_obs)) > 0.5
    nom = load_result(nominal.out_dir)   # without delay: the same sample, no shift
    assert list(nom["plant.iq_ref"][1:]) == list(nom["observer.iq_ref"][1:])
    e = r["plant.x"] - STEP
    late = r.time >= 0.15
    assert np.max(np.abs(e[late])) < 0.01 * STEP                 # settled within 1 % and stays there
    assert np.max(np.abs(r["controller.iq_c"])) < 7.5            # below the current limit
    assert deadtime.metrics["overshoot"]["value"] < 0.05
    # the delay acts: the tracking error grows against the run without it
    assert deadtime.metrics["tracking_error_2norm"]["value"] > 2 * nominal.metrics["tracking_error_2norm"]["value"]
