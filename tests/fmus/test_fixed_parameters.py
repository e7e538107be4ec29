"""The FMI variability rule, in every FMU: a fixed parameter set during the run is refused, a tunable one applies.

pythonfmu cannot return an error from the set call, so the refusal comes at the
next ``fmi2DoStep``: status fmi2Discard, a message logged with status error that
names the variable and both values, and the state not advanced (setting the
value back lets the run go on as if nothing had been asked).
"""
from __future__ import annotations

import pytest
from fmpy import read_model_description

from fmpy_slave import Slave

H = 1e-3
DISCARD, ERROR = 2, 3
#: Inputs of each FMU, set before every step.
DRIVE = {
    "plant": {"iq_ref": 1.0, "f_load": 0.0},
    "controller": {"x_cmd": 1e-3, "x": 0.0, "v": 0.0, "dM_hat": 0.0, "dD_hat": 0.0},
    "observer": {"iq_c": 1.0, "v": 1e-2, "x": 0.0},
}
OUTPUTS = {"plant": ("x", "v", "iq"), "controller": ("iq_c", "x_ref", "e_x"),
           "observer": ("iq_ref", "iq_comp", "eps_d", "dM_hat")}


def _run(s: Slave, fmu_name: str, steps: range) -> None:
    for k in steps:
        s.set(**DRIVE[fmu_name])
        s.step(k * H, H)


@pytest.mark.parametrize("fmu_name, name, value, text", [
    ("plant", "R", 5.0, "R (4.25532 -> 5.0)"),
    ("plant", "quantize", True, "quantize (False -> True)"),
    ("plant", "noise_seed", 7, "noise_seed (0 -> 7)"),
    ("controller", "mu_dr", 50.0, "mu_dr (77.79"),
    ("controller", "Ts", 2e-3, "Ts (0.001 -> 0.002)"),
    ("observer", "M", 5.0, "M (4.55 -> 5.0)"),
    ("observer", "identify", 2, "identify (1 -> 2)"),
    ("observer", "use_gsc", False, "use_gsc (True -> False)"),
])
def test_a_fixed_parameter_set_during_the_run_is_refused(request, fmu_name, name, value, text):
    fmu = request.getfixturevalue(f"{fmu_name}_fmu")
    md = read_model_description(str(fmu))
    assert {v.name: v.variability for v in md.modelVariables}[name] == "fixed"
    outs = OUTPUTS[fmu_name]
    clean, faulty = Slave(fmu, name="clean"), Slave(fmu, name="faulty")
    try:
        _run(clean, fmu_name, range(6))
        _run(faulty, fmu_name, range(3))
        faulty.set(**{name: value}, **DRIVE[fmu_name])
        for _ in range(2):  # refused again while the value differs
            status, log = faulty.refused_step(3 * H, H)
            assert status == DISCARD
            assert f"fixed parameter set after initialization: {text}" in log
        refusals = [m for m in faulty.messages if "fixed parameter set after initialization" in m[2]]
        assert len(refusals) == 2 and all(m[0] == ERROR for m in refusals)
        original = clean.get(name)[0]
        faulty.set(**{name: original})
        _run(faulty, fmu_name, range(3, 6))
        assert faulty.get(*outs) == clean.get(*outs)  # the refused steps did not advance the state
    finally:
        clean.close()
        faulty.close()


@pytest.mark.parametrize("fmu_name, name, value, changed", [
    ("plant", "M", 3 * 4.55, "v"),
    ("plant", "i_max", 0.5, "iq"),
    ("controller", "Kpp", 20.0, "iq_c"),
    ("controller", "adapt_ffc", True, "iq_c"),
    ("observer", "w", 0.9, "iq_comp"),
    ("observer", "i_max", 0.5, "iq_ref"),
])
def test_a_tunable_parameter_set_during_the_run_applies(request, fmu_name, name, value, changed):
    fmu = request.getfixturevalue(f"{fmu_name}_fmu")
    md = read_model_description(str(fmu))
    assert {v.name: v.variability for v in md.modelVariables}[name] == "tunable"
    drive = dict(DRIVE[fmu_name], **({"dM_hat": 5.0} if name == "adapt_ffc" else {}))
    same, tuned = Slave(fmu, name="same"), Slave(fmu, name="tuned")
    try:
        for k in range(6):
            if k == 3:
                tuned.set(**{name: value})
            for s in (same, tuned):
                s.set(**drive)
                s.step(k * H, H)
            if k < 3:
                assert tuned.get(changed) == same.get(changed)
        assert tuned.get(changed) != same.get(changed)
        assert tuned.get(name) == [value]
        assert not [m for m in tuned.messages if m[0] >= ERROR]
    finally:
        same.close()
        tuned.close()
