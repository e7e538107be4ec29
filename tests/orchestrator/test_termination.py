"""An FMU that asks to end the simulation ends the run normally, at the start of that step.

FMI 2.0: ``fmi2DoStep`` returns Discard and ``fmi2GetBooleanStatus(fmi2Terminated)`` is true
(CStair, after the Reference FMU Stair); FMI 3.0: ``fmi3DoStep`` sets ``terminateSimulation``
(CGain3).  A Discard without the terminated flag stays an FMU error.
"""
from __future__ import annotations

import json

import pytest

from lpmsm.orchestrator.cli import main
from lpmsm.orchestrator.errors import FmuError
from lpmsm.orchestrator.results import load_result
from lpmsm.orchestrator.runner import run_scenario

from conftest import write_scenario


def stair_scenario(tmp_path, c_stair_fmu, start="{period: 0.001}"):
    return write_scenario(tmp_path / "stair.yaml", f"""
        stop_time: 0.02
        fmus:
          stair: {{fmu: {c_stair_fmu}, step: 1 ms, start: {start}}}
        record: {{interval: 1 ms, variables: [stair.counter]}}
        metrics:
          last: {{kind: final, signal: stair.counter}}
          top: {{kind: peak, signal: stair.counter}}
        """)


def gain_scenario(tmp_path, clock_fmu, c_fmi3_fmu):
    return write_scenario(tmp_path / "gain.yaml", f"""
        stop_time: 0.01
        master: {{order: [clock, gain]}}
        fmus:
          clock: {{fmu: {clock_fmu}, step: 1 ms}}
          gain: {{fmu: {c_fmi3_fmu}, step: 1 ms, start: {{k: 2.0, stop_at: 0.003}}}}
        connections:
          gain.u: clock.t_end
        record: {{interval: 1 ms, variables: [clock.t_end, gain.y, gain.n]}}
        metrics:
          steps: {{kind: final, signal: gain.n}}
        """)


def test_fmi2_terminated_ends_the_run_normally(tmp_path, c_stair_fmu):
    # the step from 8 ms would bring the counter to 10 = limit: Discard + fmi2Terminated
    run = run_scenario(stair_scenario(tmp_path, c_stair_fmu), tmp_path / "out")
    r = load_result(run.out_dir)
    assert run.stats.terminated == "terminated by FMU 'stair' at t = 0.008 s"  # Stair logs no reason
    assert r.metadata["status"] == "terminated" and r.metadata["stop_reason"] == run.stats.terminated
    assert r.metadata["error"] is None and r.metadata["ticks_done"] == 8 and r.metadata["sim_time_reached_s"] == 0.008
    assert list(r.time) == [k / 1000 for k in range(9)] and list(r["stair.counter"]) == list(range(1, 10))
    assert r.metadata["rows"] == 9 and r.metadata["steps"] == {"stair": 8}
    assert run.metrics["last"]["value"] == 9 and run.metrics["top"]["value"] == 9
    assert json.loads((run.out_dir / "metrics.json").read_text())["last"]["value"] == 9


def test_fmi2_discard_without_terminated_is_an_error(tmp_path, c_stair_fmu):
    path = stair_scenario(tmp_path, c_stair_fmu, start="{period: 0.001, refuse_at: 0.003}")
    with pytest.raises(FmuError, match=r"^FMU 'stair': fmi2DoStep returned Discard at t = 0\.003 s$"):
        run_scenario(path, tmp_path / "out")
    r = load_result(tmp_path / "out")
    assert r.metadata["status"] == "incomplete" and r.metadata["stop_reason"] is None
    assert list(r["stair.counter"]) == [1, 2, 3, 4] and not (tmp_path / "out" / "metrics.json").exists()


def test_fmi3_terminate_simulation_ends_the_run_normally(tmp_path, clock_fmu, c_fmi3_fmu):
    run = run_scenario(gain_scenario(tmp_path, clock_fmu, c_fmi3_fmu), tmp_path / "out")
    r = load_result(run.out_dir)
    reason = "terminated by FMU 'gain' at t = 0.003 s; FMU says: [OK] stop_at reached"
    assert r.metadata["status"] == "terminated" and r.metadata["stop_reason"] == reason
    assert list(r["gain.n"]) == [0, 1, 2, 3] and list(r.time) == [0.0, 0.001, 0.002, 0.003]
    # clock (first in the order) stepped at the tick of the request; gain's asking step is not counted
    assert r.metadata["steps"] == {"clock": 4, "gain": 3} and r.metadata["ticks_done"] == 3
    assert run.metrics["steps"]["value"] == 3


def test_cli_exits_0_and_says_who_terminated(tmp_path, capsys, c_stair_fmu):
    assert main(["run", str(stair_scenario(tmp_path, c_stair_fmu)), "--out", str(tmp_path / "out"), "--quiet"]) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[0].startswith("stair: 8 FMU steps in ") and out[1] == "terminated by FMU 'stair' at t = 0.008 s"
    assert out[2].split() == ["metric", "value", "unit", "signal"] and out[3].split()[:2] == ["last", "9"]


def test_pythonfmu_do_step_false_is_a_request_to_end(tmp_path, clock_fmu, echo_fmu):
    # pythonfmu turns do_step returning False into Discard with fmi2Terminated true; without
    # an error logged, that is the FMU ending the simulation (with one, test_run_errors.py)
    path = write_scenario(tmp_path / "p.yaml", f"""
        stop_time: 0.01
        master: {{order: [clock, echo]}}
        fmus:
          clock: {{fmu: {clock_fmu}, step: 1 ms}}
          echo: {{fmu: {echo_fmu}, step: 1 ms, start: {{fail_at: 0.005, fail_mode: 2}}}}
        connections: {{echo.u: clock.t_end}}
        record: {{interval: 1 ms, variables: [clock.t_end, echo.y]}}
        """)
    run = run_scenario(path, tmp_path / "out")
    r = load_result(run.out_dir)
    assert run.stats.terminated == "terminated by FMU 'echo' at t = 0.005 s"
    assert r.metadata["status"] == "terminated" and list(r.time) == [0.0, 0.001, 0.002, 0.003, 0.004, 0.005]
