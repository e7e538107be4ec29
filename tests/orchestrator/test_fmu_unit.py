"""The fmpy adapter directly: log routing per instance, typed access, binding."""
from __future__ import annotations

import gc

import pytest

from lpmsm.orchestrator.errors import FmuError
from lpmsm.orchestrator.fmu_unit import FmuUnit, describe


def test_log_messages_reach_their_own_instance_after_others_are_gone(c_plant_fmu):
    info = describe(c_plant_fmu)
    loud = FmuUnit("loud", info, [("fail_time", 0.0), ("fail_status", 2)], stop_time=1.0)
    quiet = FmuUnit("quiet", info, stop_time=1.0)
    for _ in range(5):  # units created and freed after: fmpy's one C-level logger must stay valid
        FmuUnit("gone", info, [("fail_time", 0.0)], stop_time=1.0).close()
    gc.collect()
    try:
        for unit in (quiet, loud):
            unit.bind(("iq_ref",), ("x",))
        quiet.step(0.0, 1e-3, (1.0,))
        with pytest.raises(FmuError, match=r"FMU 'loud': fmi2DoStep returned Discard at t = 0\.0 s; "
                                           r"FMU says: \[Discard\] requested failure at t = 0$"):
            loud.step(0.0, 1e-3, (1.0,))
        assert list(quiet.messages) == [] and list(loud.messages) == ["[Discard] requested failure at t = 0"]
    finally:
        quiet.close()
        loud.close()


def test_typed_read_and_bound_step(c_plant_fmu, echo_fmu):
    plant = FmuUnit("p", describe(c_plant_fmu), [("M", 2.0), ("D", 0.0), ("quantize", True)], stop_time=1.0)
    echo = FmuUnit("e", describe(echo_fmu), [("s_in", "abc"), ("k_in", 7), ("b_in", True)], stop_time=1.0)
    try:
        assert plant.read(["M", "quantize", "fail_status"]) == [2.0, True, 3]
        plant.bind(("iq_ref", "f_load"), ("x", "v", "iq"))
        # D = 0: v = Kt iq / M h, x = Kt iq / (2 M) h^2, quantized to 1 um
        x, v, iq = plant.step(0.0, 0.1, (1.0, 0.0))
        assert (v, iq) == (pytest.approx(35.44 / 2.0 * 0.1), 1.0)
        assert x == pytest.approx(round(35.44 / 4.0 * 0.01 / 1e-6) * 1e-6, abs=1e-12)
        echo.bind(("u", "s_in"), ("y", "s_out", "k_out", "b_out"))
        assert echo.step(0.0, 1e-3, (2.5, "xyz")) == [2.5, "xyz", 7, True]
        assert echo.outputs() == [2.5, "xyz", 7, True]
    finally:
        plant.close()
        echo.close()
