"""The slaves' batched fmi2GetReal/fmi2SetReal (one attrgetter per value-reference list instead of
pythonfmu's closure per variable) give what pythonfmu's own path gives.

A non-Real value reference in fmi2GetReal falls back to pythonfmu's own ``get_real``, which raises
TypeError as before; pythonfmu 0.7.0's C wrapper mishandles that exception and corrupts the host's
memory (a segfault within 30 such calls, reproduction in docs/fmus.md), so that call is made in a
child process only."""
from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from fmpy_slave import Slave


@pytest.mark.parametrize("fixture", ["plant_fmu", "controller_fmu", "observer_fmu"])
def test_a_batch_reads_what_each_variable_reads_alone(request, fixture):
    s = Slave(request.getfixturevalue(fixture))
    try:
        reals = [v for v in s.md.modelVariables if v.type == "Real"]
        s.step(0.0, 1e-3)
        vrs = [v.valueReference for v in reals]
        batch = s.fmu.getReal(vrs)
        assert batch == [s.fmu.getReal([vr])[0] for vr in vrs]
        assert s.fmu.getReal(vrs[::-1]) == batch[::-1]            # another list, another cached getter
        assert all(type(x) is float for x in batch)
    finally:
        s.close()


#: The child's script: fmi2GetReal of a batch with a non-Real variable fails (pythonfmu's TypeError).
_MIXED_BATCH = '''
import sys
sys.path.insert(0, sys.argv[2])
from fmpy_slave import FMICallException, Slave
s = Slave(sys.argv[1])
reals = [v.valueReference for v in s.md.modelVariables if v.type == "Real"]
others = [v.valueReference for v in s.md.modelVariables if v.type != "Real"]
s.step(0.0, 1e-3)
try:
    s.fmu.getReal([reals[0], others[0]])
except FMICallException as exc:
    print("refused", exc.status)
else:
    print("accepted")
'''


@pytest.mark.parametrize("fixture", ["plant_fmu", "controller_fmu", "observer_fmu"])
def test_a_batch_with_a_non_real_variable_is_refused(request, fixture):
    """In a child process: after pythonfmu 0.7.0's C wrapper turns the TypeError of ``get_real``
    into an error status, the process's heap is corrupted (a segfault in a later garbage collection,
    in most runs), so the check must not run inside the test session."""
    fmu = request.getfixturevalue(fixture)
    out = subprocess.run([sys.executable, "-c", _MIXED_BATCH, str(fmu), str(Path(__file__).parent)],
                         capture_output=True, text=True, timeout=120)
    assert out.stdout.splitlines()[:1] and out.stdout.splitlines()[0].startswith("refused"), out


def test_a_batch_sets_what_each_variable_sets_alone(plant_fmu):
    s = Slave(plant_fmu)
    try:
        vr = {v.name: v.valueReference for v in s.md.modelVariables}
        s.fmu.setReal([vr["iq_ref"], vr["f_load"]], [1.5, -2.0])
        assert s.fmu.getReal([vr["iq_ref"], vr["f_load"]]) == [1.5, -2.0]
        s.fmu.setReal([vr["f_load"]], [0.25])
        assert s.fmu.getReal([vr["iq_ref"], vr["f_load"]]) == [1.5, 0.25]
    finally:
        s.close()


def test_parameters_set_in_a_batch_with_inputs_are_checked_at_the_next_step(plant_fmu):
    """The step guard checks parameters only after a set call that reached one: a batch mixing
    inputs and parameters must arm it, the first time and after steps that set inputs only."""
    ref, s = Slave(plant_fmu, name="ref"), Slave(plant_fmu, name="batched")
    try:
        vr = {v.name: v.valueReference for v in s.md.modelVariables}
        both = [vr["iq_ref"], vr["M"]]
        for k in range(8):
            mass = 4.55 if k < 2 else (9.1 if k < 5 else 13.65)   # changed at k = 2 and again at k = 5
            ref.set(M=mass, iq_ref=1.0)
            ref.step(k * 1e-3, 1e-3)
            s.fmu.setReal(both if k in (2, 5) else [vr["iq_ref"]], [1.0, mass] if k in (2, 5) else [1.0])
            s.step(k * 1e-3, 1e-3)
            assert s.get("x", "v", "iq") == ref.get("x", "v", "iq")
        s.fmu.setReal([vr["iq_ref"], vr["R"]], [1.0, 5.0])          # a fixed parameter in the batch
        status, log = s.refused_step(8e-3, 1e-3)
        assert status == 2 and "R (4.25532 -> 5.0)" in log
        status, _ = s.refused_step(8e-3, 1e-3)                       # refused again: still differs
        assert status == 2
        s.fmu.setReal([vr["R"]], [4.25532])
        s.step(8e-3, 1e-3)
    finally:
        ref.close()
        s.close()
