"""FMI 3.0 co-simulation through fmpy's FMU3Slave: a C FMU mixed with FMI 2.0 probes."""
from __future__ import annotations

import pytest

from lpmsm.orchestrator.fmu_unit import describe
from lpmsm.orchestrator.results import load_result
from lpmsm.orchestrator.runner import run_scenario

from conftest import write_scenario


def test_fmi3_description(c_fmi3_fmu):
    from fmpy.validation import validate_fmu

    assert validate_fmu(str(c_fmi3_fmu)) == []
    info = describe(c_fmi3_fmu)
    assert info.fmi_version == "3.0" and info.guid == "{5f0b7e52-1c55-4f5e-9a83-0c3f3ad7f001}"
    assert info.inputs() == ["u", "flag"] and info.outputs() == ["y", "n", "flag_out"]
    assert info.feedthrough("y") == () and info.variables["n"].kind == "integer"


def scenario(tmp_path, clock_fmu, c_fmi3_fmu, start="{k: 2.0}"):
    return write_scenario(tmp_path / "fmi3.yaml", f"""
        stop_time: 0.005
        master: {{order: [clock, gain]}}
        fmus:
          clock: {{fmu: {clock_fmu}, step: 1 ms}}
          gain: {{fmu: {c_fmi3_fmu}, step: 1 ms, start: {start}}}
        connections:
          gain.u: clock.t_end
        events:
          flag: {{at: 2 ms, set: gain.flag, value: true}}
          gain: {{at: 3 ms, set: gain.k, value: -1.0}}
        record: {{interval: 1 ms, variables: [clock.t_end, gain.y, gain.n, gain.flag_out]}}
        """)


def test_fmi3_fmu_runs_with_fmi2_fmus(tmp_path, clock_fmu, c_fmi3_fmu):
    run = run_scenario(scenario(tmp_path, clock_fmu, c_fmi3_fmu), tmp_path / "out")
    r = load_result(run.out_dir)
    assert list(r["gain.n"]) == [0, 1, 2, 3, 4, 5]
    assert list(r["gain.flag_out"]) == [0, 0, 0, 1, 1, 1]
    # gain at tick k reads clock.t_end = t_{k+1} (clock first); k = 2 until the event at 3 ms, then -1
    assert r["gain.y"] == pytest.approx([0, 2e-3, 4e-3, 6e-3, -4e-3, -5e-3], abs=1e-15)
    assert r.metadata["fmus"]["gain"]["fmi_version"] == "3.0"
