"""LpmsmDqPlant.fmu through fmpy: LpmsmPlant's interface, the pure model's trajectories, its refusals."""
from __future__ import annotations

import pytest
from fmpy import read_model_description

from lpmsm.fmus.plant import lpmsm_dq_plant_model as dq

from fmpy_slave import Slave

DISCARD = 2


def test_it_has_the_rigid_plants_variables_but_ke_with_the_same_causality_and_type(dq_plant_fmu, plant_fmu):
    """Ke is left out: the dq plant's back-EMF constant is 2/3 Kt, from the flux linkage of the force."""
    mine = {v.name: v for v in read_model_description(str(dq_plant_fmu)).modelVariables}
    for v in read_model_description(str(plant_fmu)).modelVariables:
        if v.name == "Ke":
            assert v.name not in mine
            continue
        assert (mine[v.name].causality, mine[v.name].variability, mine[v.name].type) == \
            (v.causality, v.variability, v.type), v.name
    assert {n for n, v in mine.items() if v.causality == "output"} == {"x", "v", "iq", "f_e", "id", "f_cog", "f_fr"}
    assert {n for n, v in mine.items() if v.causality == "parameter" and v.variability == "tunable"} == {
        "M", "D", "Kt", "i_max", "f_coulomb", "f_static", "cog_amplitude", "cog_phase"}


def _model_run(p: dq.DqParameters, iq_ref, f_load, n: int, ticks: int = 30):
    d, s = dq.discretize(p), dq.DqState()
    out = []
    for k in range(n):
        dq.advance(s, d, iq_ref(k), f_load, float(ticks))
        out.append((s.x, s.v, s.i, s.i_d, dq.thrust(d, s), s.f_fr))
    return out


@pytest.mark.parametrize("start", [{}, {"pwm": True}, {"ideal_current_loop": True}], ids=["average", "pwm", "ideal"])
def test_through_fmpy_it_is_the_pure_model(dq_plant_fmu, start):
    """30 ms of a current reversal against 1 N: fmpy's outputs are the model's, bit for bit, at every 1 ms step."""
    command = lambda k: 1.0 if k < 15 else -1.0   # noqa: E731
    drive = dq.dq_drive(ideal_current_loop=start.get("ideal_current_loop", False))
    expected = _model_run(dq.DqParameters(drive=drive, pwm=start.get("pwm", False)), command, 1.0, 30)
    s = Slave(dq_plant_fmu, {**start, "f_load": 1.0})
    try:
        for k in range(30):
            s.set(iq_ref=command(k))
            s.step(k * 1e-3, 1e-3)
            assert tuple(s.get("x", "v", "iq", "id", "f_e", "f_fr")) == expected[k], k
    finally:
        s.close()


def test_with_pwm_a_partial_tick_is_refused_and_the_state_kept(dq_plant_fmu):
    s = Slave(dq_plant_fmu, {"pwm": True, "iq_ref": 1.0})
    try:
        s.step(0.0, 1e-3)
        before = s.get("x", "v", "iq")
        status, log = s.refused_step(1e-3, 1 / 20000)         # 1.5 ticks
        assert status == DISCARD
        assert "with pwm on, a communication step must be a whole number of current-loop ticks 1/30000 s" in log
        assert s.get("x", "v", "iq") == before
        s.step(1e-3, 1 / 10000)                               # 3 ticks: accepted
    finally:
        s.close()


def test_the_average_model_takes_any_step_like_lpmsmplant(dq_plant_fmu):
    """Steps of 1/20000 s (1.5 ticks, one of the rate sweeps' plant steps) give the 1 ms trajectory to rounding."""
    ref, fine = Slave(dq_plant_fmu, {"iq_ref": 1.0}, name="ref"), Slave(dq_plant_fmu, {"iq_ref": 1.0}, name="fine")
    try:
        for k in range(20):
            ref.step(k * 1e-3, 1e-3)
            for j in range(20):
                fine.step(k * 1e-3 + j / 20000, 1 / 20000)
            for a, b in zip(ref.get("x", "v", "iq"), fine.get("x", "v", "iq")):
                assert a == pytest.approx(b, rel=1e-11, abs=1e-15)
    finally:
        ref.close()
        fine.close()


@pytest.mark.parametrize("start, event, expected", [
    ({"f_coulomb": 3.0}, {}, "initialization failed: PlantParameterError: invalid plant parameters: "
                             "f_static=2.5 (expected >= f_coulomb=3.0)"),
    ({"tau_p": 0.0}, {}, "tau_p=0.0 (expected a finite number > 0)"),
    ({}, {"cog_amplitude": -1.0}, "cog_amplitude=-1.0 (expected a finite number >= 0)"),
    ({}, {"pwm": True}, "fixed parameter set after initialization: pwm (False -> True)"),
], ids=["coulomb-above-static", "zero-pole-pitch", "negative-cogging", "fixed-pwm-set-in-run"])
def test_bad_parameters_are_logged_discards(dq_plant_fmu, start, event, expected):
    s = Slave(dq_plant_fmu, start)
    try:
        k = 0
        if not start:
            s.step(0.0, 1e-3)
            k = 1
        before = s.get("x", "v", "iq")
        s.set(**event)
        status, text = s.refused_step(k * 1e-3, 1e-3)
        assert status == DISCARD and expected in text
        assert s.get("x", "v", "iq") == before
    finally:
        s.close()


def test_tunable_friction_takes_effect_at_the_next_step(dq_plant_fmu):
    """A 2 N push holds the mover at rest (static 2.5 N) until the friction is tuned down to 1 N."""
    s = Slave(dq_plant_fmu, {"f_load": -2.0, "cog_amplitude": 0.0})
    try:
        for k in range(5):
            s.step(k * 1e-3, 1e-3)
        assert s.get("v_true", "f_fr") == [0.0, 2.0]
        s.set(f_coulomb=1.0, f_static=1.0)
        s.step(5e-3, 1e-3)
        v, f_fr = s.get("v_true", "f_fr")
        assert v > 0.0 and f_fr == 1.0
    finally:
        s.close()
