"""LpmsmTwoMassPlant.fmu: built by lpmsm's build, valid, the rigid plant's interface, the step rule declared."""
from __future__ import annotations

from fractions import Fraction

import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.validation import validate_fmu

from lpmsm.fmus.plant import lpmsm_plant_model as rigid
from lpmsm.fmus.two_mass import lpmsm_two_mass_model as tm
from lpmsm.orchestrator.fmu_unit import describe

from fmpy_slave import Slave


def test_fmpy_validate_passes(two_mass_plant_fmu):
    assert validate_fmu(str(two_mass_plant_fmu)) == []


def test_it_has_every_variable_of_the_rigid_plant_with_the_same_causality_and_type(two_mass_plant_fmu, plant_fmu):
    two = {v.name: v for v in read_model_description(str(two_mass_plant_fmu)).modelVariables}
    for v in read_model_description(str(plant_fmu)).modelVariables:
        assert v.name in two, v.name
        w = two[v.name]
        assert (w.causality, w.variability, w.type) == (v.causality, v.variability, v.type), v.name
    assert {n for n, v in two.items() if v.causality == "output"} == {"x", "v", "iq", "f_e", "x_load", "v_load"}
    assert {n for n, v in two.items() if v.causality == "parameter" and v.variability == "tunable"} == {
        "M", "D", "Kt", "i_max", "load_fraction", "k", "c"}


def test_the_step_rule_is_whole_current_loop_ticks(two_mass_plant_fmu):
    info = describe(two_mass_plant_fmu)
    assert info.step_multiple_of == Fraction(1, 30000) and info.step_parameter is None
    assert all(info.variables[o].depends_on == () for o in info.outputs())   # no direct feedthrough


def test_through_fmpy_it_is_the_model_and_refuses_a_partial_tick(two_mass_plant_fmu):
    res = simulate_fmu(str(two_mass_plant_fmu), start_time=0.0, stop_time=0.02, step_size=1e-3, output_interval=1e-3,
                       start_values={"M": 13.65, "iq_ref": 1.5}, output=["x", "v", "iq", "x_load"])
    d = tm.discretize(tm.TwoMassParameters(drive=rigid.PlantParameters(M=13.65)))
    s = tm.TwoMassState()
    for row in res[1:]:
        tm.step_ticks(s, d, 1.5, 0.0, 30)
        assert (row["x"], row["v"], row["iq"], row["x_load"]) == (s.x, s.v, s.i, s.x_load)
    plant = Slave(two_mass_plant_fmu)
    try:
        plant.step(0.0, 1e-3)
        status, log = plant.refused_step(1e-3, 1 / 12000)   # 2.5 ticks
        assert status == 2 and "is not a whole number of current-loop ticks 1/30000 s" in log   # fmi2Discard
        plant.step(1e-3, 1 / 30000)                          # the state was left where it was
    finally:
        plant.close()
