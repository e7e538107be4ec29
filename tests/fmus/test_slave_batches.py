"""The slaves' batched fmi2GetReal/fmi2SetReal (one attrgetter per value-reference list instead of
pythonfmu's closure per variable) give what pythonfmu's own path gives.

Not exercised here: a non-Real value reference in fmi2GetReal. The batch then falls back to
pythonfmu's own ``get_real``, which raises TypeError as before; pythonfmu 0.7.0's C wrapper
mishandles that exception and corrupts the host's memory (a segfault within 30 such calls,
reproduction in docs/fmus.md), so no in-process test makes that call."""
from __future__ import annotations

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
