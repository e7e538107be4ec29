"""FMI 2.0 step semantics of the three FMUs (issue 9), through fmpy.

- fmi2Discard does not mean terminated: after a refused step fmi2GetBooleanStatus(fmi2Terminated)
  is false, fmi2LastSuccessfulTime is the refused step's start, and the run goes on;
- the sampled FMUs (controller, observer) take any whole multiple n*Ts of their sample period by
  sub-stepping with the inputs held, exactly as n steps of Ts with unchanged inputs;
- they say so in their model description, and fmpy's ``simulate_fmu`` with default options runs
  them to the stop time.
"""
from __future__ import annotations

import ctypes
import math
import xml.etree.ElementTree as ET
import zipfile

import fmpy
import numpy as np
import pytest
from fmpy.fmi2 import fmi2LastSuccessfulTime, fmi2Terminated

from fmpy_slave import Slave

TS = 1e-3
DISCARD = 2
SAMPLED = {"controller": (("x_cmd", "x", "v", "dM_hat", "dD_hat"), ("iq_c", "x_ref", "e_x")),
           "observer": (("iq_c", "v", "x"), ("iq_ref", "iq_comp", "eps_d", "eps_id", "dM_hat", "dD_hat"))}
START = {"controller": {"adapt_ffc": True}, "observer": {"identify": 2, "w": 0.5}}
#: (name, start values, a refused step (t, h) after two good steps, with the event that causes it)
REFUSALS = [("plant", {}, {"iq_ref": math.nan}), ("controller", {}, {"x": math.nan}),
            ("observer", {}, {"v": math.inf})]


@pytest.fixture(params=sorted(SAMPLED))
def sampled(request):
    return request.param, request.getfixturevalue(f"{request.param}_fmu")


def _inputs(names, k: int) -> dict:
    """Inputs held over samples 3j..3j+2 (they change every third sample), distinct per input."""
    j = k // 3
    return {name: 1e-3 * (i + 1) * math.sin(0.7 * j + i) for i, name in enumerate(names)}


def test_a_step_of_n_samples_equals_n_steps_of_ts(sampled):
    name, fmu = sampled
    ins, outs = SAMPLED[name]
    n, big = 3, 12
    fine = Slave(fmu, START[name], name="fine")
    coarse = Slave(fmu, START[name], name="coarse")
    try:
        expected, got = [], []
        for k in range(n * big):
            fine.set(**_inputs(ins, k))
            fine.step(k * TS, TS)
            if k % n == n - 1:
                expected.append(fine.get(*outs))
        for j in range(big):
            coarse.set(**_inputs(ins, n * j))
            coarse.step(j * n * TS, n * TS)
            got.append(coarse.get(*outs))
        assert got == expected  # bit for bit
        assert np.ptp(np.array(got), axis=0).max() > 0
    finally:
        fine.close()
        coarse.close()


@pytest.mark.parametrize("h", [2.5e-3, 0.5e-3, 0.0, -1e-3, math.inf])
def test_a_step_that_is_not_a_multiple_of_ts_is_refused(sampled, h):
    name, fmu = sampled
    ins, outs = SAMPLED[name]
    s = Slave(fmu, START[name])
    try:
        s.set(**_inputs(ins, 0))
        s.step(0.0, 2 * TS)
        before = s.get(*outs)
        status, text = s.refused_step(2 * TS, h)
        assert status == DISCARD
        assert f"communication step {h!r} s at t=0.002 s is not a whole multiple of the sample period" in text
        assert s.get(*outs) == before
    finally:
        s.close()


@pytest.mark.parametrize("name, start, event", REFUSALS, ids=[r[0] for r in REFUSALS])
def test_discard_does_not_mean_terminated(request, name, start, event):
    s = Slave(request.getfixturevalue(f"{name}_fmu"), start)
    try:
        for k in range(2):
            s.step(k * TS, TS)
        good = {key: 0.0 for key in event}
        s.set(**event)
        assert s.refused_step(2 * TS, TS)[0] == DISCARD
        terminated, last = ctypes.c_int(7), ctypes.c_double(-1.0)
        assert s.fmu.fmi2GetBooleanStatus(s.fmu.component, fmi2Terminated, ctypes.byref(terminated)) == 0
        assert s.fmu.fmi2GetRealStatus(s.fmu.component, fmi2LastSuccessfulTime, ctypes.byref(last)) == 0
        assert (terminated.value, last.value) == (0, 2 * TS)
        s.set(**good)
        s.step(2 * TS, TS)  # the run goes on
        assert s.fmu.fmi2GetBooleanStatus(s.fmu.component, fmi2Terminated, ctypes.byref(terminated)) == 0
        assert terminated.value == 0
    finally:
        s.close()


def test_the_model_description_declares_the_step_rule(sampled, plant_fmu):
    _, fmu = sampled
    root = ET.fromstring(zipfile.ZipFile(fmu).read("modelDescription.xml"))
    assert root.find("CoSimulation").get("canHandleVariableCommunicationStepSize") == "false"
    assert root.find("DefaultExperiment").get("stepSize") == "0.001"
    step = root.find("VendorAnnotations/Tool[@name='lpmsm-cosim']/CommunicationStep")
    assert (step.get("multipleOf"), step.get("parameter")) == ("0.001", "Ts")
    assert [child.tag for child in root].index("VendorAnnotations") == \
        [child.tag for child in root].index("DefaultExperiment") + 1
    plant = ET.fromstring(zipfile.ZipFile(plant_fmu).read("modelDescription.xml"))
    assert plant.find("CoSimulation").get("canHandleVariableCommunicationStepSize") == "true"
    assert plant.find("VendorAnnotations") is None


@pytest.mark.parametrize("name", ["plant", "controller", "observer"])
def test_simulate_fmu_with_default_options_runs_to_the_stop_time(request, name):
    """fmpy picks a 2 ms output interval for 2 s (more than 1000 steps of 1 ms): two samples per step."""
    result = fmpy.simulate_fmu(str(request.getfixturevalue(f"{name}_fmu")), stop_time=2.0)
    assert len(result) == 1001
    assert result["time"][-1] == 2.0


def test_a_refused_step_of_n_samples_changes_nothing(sampled):
    name, fmu = sampled
    ins, outs = SAMPLED[name]
    clean, faulty = Slave(fmu, START[name], name="clean"), Slave(fmu, START[name], name="faulty")
    try:
        for s in (clean, faulty):
            s.set(**_inputs(ins, 0))
            s.step(0.0, 3 * TS)
        before = faulty.get(*outs)
        faulty.set(**{ins[1]: math.nan})
        status, text = faulty.refused_step(3 * TS, 3 * TS)
        assert (status, faulty.get(*outs)) == (DISCARD, before)
        assert f"input {ins[1]} is not finite (nan) at t=0.003 s" in text
        for s in (clean, faulty):
            s.set(**_inputs(ins, 3))
            s.step(3 * TS, 3 * TS)
        assert faulty.get(*outs) == clean.get(*outs)
    finally:
        clean.close()
        faulty.close()
