"""The Fig. 7d closed loop in libcosim (libcosimpy, the `bench` extra) against the orchestrator's Jacobi run.

libcosim's fixed-step algorithm at 1 ms steps every simulator on the values transferred after the
previous step: the orchestrator's `master.algorithm: jacobi`. libcosim has no signal generator, so the
external step x_cmd = 1 mm from t = 0 is given by an override manipulator, which libcosim applies from
the first step on. Two ways of giving it, two results:

* also as the input's initial value (`real_initial_value`, set before initialization, as the
  orchestrator sets inputs in initialization mode): all 13 recorded signals at all 501 steps are
  bit-identical;
* by the override alone: the outputs after initialization (the sample at t = 0) do not see the
  command yet, so the current command for x_cmd = 0 (none) goes out first and the whole response
  starts one step late, with another history: |x difference| up to 4.4e-5 m at
  14 ms, below 2e-7 m after 0.2 s, and the identified mass ends within 0.01 kg. That is the
  initial-value difference (docs/fmus.md, "Hosts").
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from lpmsm.orchestrator.master import Master
from lpmsm.orchestrator.results import MemoryRecorder
from lpmsm.paper import bench

pytestmark = pytest.mark.skipif(bench.libcosim_unavailable() is not None, reason=str(bench.libcosim_unavailable()))


def _jacobi_run(setup):
    """The orchestrator's Jacobi run of ``setup``: every recorded signal at every step by name."""
    units = bench._units(setup)
    recorder = MemoryRecorder()
    try:
        Master(units, setup.plan).run([recorder])
    finally:
        bench._close(units)
    arrays = recorder.arrays()
    return {name: arrays[name].tolist() for name in arrays if name != "time"}


@pytest.fixture(scope="module")
def jacobi(fmu_dir):
    setup = bench.load_setup("jacobi", fmu_dir=fmu_dir)
    return setup, _jacobi_run(setup)


def test_libcosim_gives_the_jacobi_run_bit_for_bit(jacobi):
    setup, ours = jacobi
    _, theirs, placement = bench.libcosim_run(setup, inputs_at_initialization=True)
    assert set(theirs) == set(ours) and len(ours) == 13
    for name in ours:
        assert len(theirs[name]) == len(ours[name]) == 501
        assert theirs[name] == ours[name], name  # bit for bit, every step
    assert placement["libcosim_version"]
    # the run is the Fig. 7d one: a 1 mm step settled (not a trivially equal flat signal)
    assert ours["plant.x"][-1] == pytest.approx(1e-3, rel=1e-3) and max(ours["plant.iq"]) > 1.0


def test_with_the_step_given_from_the_first_step_only_the_start_differs(jacobi):
    setup, ours = jacobi
    _, theirs, _ = bench.libcosim_run(setup, inputs_at_initialization=False)
    assert theirs["controller.x_cmd"][0] == 0.0 and ours["controller.x_cmd"][0] == 1e-3
    assert theirs["controller.x_cmd"][1:] == ours["controller.x_cmd"][1:]
    assert theirs["controller.iq_c"][0] == 0.0 and ours["controller.iq_c"][0] > 0.5  # no command yet
    # Jacobi: the command reaches the plant through the controller and the observer, one step each; the plant
    # is driven from its second step in the orchestrator's run, from its third in libcosim's
    assert ours["plant.iq"][:2] == [0.0, 0.0] and ours["plant.iq"][2] > 0.5
    assert theirs["plant.iq"][:3] == [0.0, 0.0, 0.0] and theirs["plant.iq"][3] > 0.5
    dx = np.abs(np.array(theirs["plant.x"]) - np.array(ours["plant.x"]))
    assert 3e-5 < dx.max() < 5e-5 and int(dx.argmax()) == 14
    assert dx[200:].max() < 2e-7  # the difference dies out with the transient
    assert theirs["observer.dM_hat"][-1] == pytest.approx(ours["observer.dM_hat"][-1], abs=0.01)


def test_the_dq_plant_in_libcosim_is_the_jacobi_run_bit_for_bit(fmu_dir):
    """Fig. 7d with the plant swapped for LpmsmDqPlant (its defaults: cogging and friction on), as the rigid plant."""
    setup = bench.load_setup("jacobi", fmu_dir=fmu_dir,
                             changes=lambda data: data["fmus"]["plant"].update(fmu="dq_plant"))
    assert setup.infos["plant"].model_name == "LpmsmDqPlant"
    ours = _jacobi_run(setup)
    _, theirs, _ = bench.libcosim_run(setup, inputs_at_initialization=True)
    assert set(theirs) == set(ours)
    for name in ours:
        assert theirs[name] == ours[name], name
    assert ours["plant.x"][-1] == pytest.approx(1e-3, rel=1e-2) and max(ours["plant.iq"]) > 1.0
