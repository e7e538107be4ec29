"""FMI 3.0 co-simulation through fmpy's FMU3Slave: a C FMU mixed with FMI 2.0 probes."""
from __future__ import annotations

import pytest

import json
import warnings

from lpmsm.orchestrator.cli import main
from lpmsm.orchestrator.errors import CosimWarning, ScenarioError
from lpmsm.orchestrator.fmu_unit import describe
from lpmsm.orchestrator.results import load_result
from lpmsm.orchestrator.runner import run_scenario

from conftest import write_scenario


def test_fmi3_description(c_fmi3_fmu):
    from fmpy.validation import validate_fmu

    assert validate_fmu(str(c_fmi3_fmu)) == []
    info = describe(c_fmi3_fmu)
    assert info.fmi_version == "3.0" and info.guid == "{5f0b7e52-1c55-4f5e-9a83-0c3f3ad7f001}"
    assert info.inputs() == ["u", "flag", "mode", "u32"]
    assert info.outputs() == ["y", "n", "flag_out", "mode_out", "y32", "big", "vec"]
    assert info.feedthrough("y") == () and info.variables["n"].kind == "integer"
    assert [(info.variables[v].kind, info.variables[v].type_text()) for v in ("mode", "u32", "big", "vec")] == [
        ("integer", "Enumeration"), ("real", "Float32"), ("integer", "Int64"), (None, "Float64 array")]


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


def types_scenario(tmp_path, clock_fmu, c_fmi3_fmu):
    return write_scenario(tmp_path / "types.yaml", f"""
        stop_time: 0.004
        master: {{order: [clock, gain]}}
        fmus:
          clock: {{fmu: {clock_fmu}, step: 1 ms}}
          gain: {{fmu: {c_fmi3_fmu}, step: 1 ms, start: {{mode: 1}}}}
        connections:
          gain.u32: clock.t_end
        events:
          boost: {{at: 2 ms, set: gain.mode, value: 7}}
        record: {{interval: 1 ms, variables: [gain.mode_out, gain.y32, gain.big]}}
        """)


def test_fmi3_enumeration_float32_and_int64_are_exchanged(tmp_path, clock_fmu, c_fmi3_fmu):
    """Enumeration through the Int64 functions (FMI 3.0), Float32 and Int64 beyond the Int32 range."""
    path = types_scenario(tmp_path, clock_fmu, c_fmi3_fmu)
    r = load_result(run_scenario(path, tmp_path / "out").out_dir)
    assert list(r["gain.mode_out"]) == [0, 1, 1, 7, 7]
    assert list(r["gain.big"]) == [0] + [2**40 + n for n in range(1, 5)]
    # u32 = t_end of the clock's step in the same tick, rounded to Float32 by the FMU
    import numpy as np

    assert list(r["gain.y32"]) == [0.0] + [float(2 * np.float32(m * 1e-3)) for m in range(1, 5)]
    with pytest.raises(ScenarioError, match=r"events\.bad\.set: gain\.vec has type Float64 array, which the master "
                                            r"does not exchange"):
        run_scenario(write_scenario(tmp_path / "bad.yaml", path.read_text().replace(
            "boost: {at: 2 ms, set: gain.mode, value: 7}", "bad: {at: 2 ms, set: gain.vec, value: 7}")), tmp_path / "b")


def test_fmi3_int64_is_stored_exactly_in_npy(tmp_path, clock_fmu, c_fmi3_fmu):
    import numpy as np

    from lpmsm.orchestrator.results import export_csv

    path = types_scenario(tmp_path, clock_fmu, c_fmi3_fmu)
    csv_run = run_scenario(path, tmp_path / "csv")
    npy_run = run_scenario(path, tmp_path / "npy", record_format="npy")
    raw = np.load(npy_run.out_dir / "signals.npy")
    assert raw.dtype["gain.big"].str == "<i8" and raw["gain.big"].tolist() == [0] + [2**40 + n for n in range(1, 5)]
    assert export_csv(npy_run.out_dir, tmp_path / "e.csv").read_bytes() == (csv_run.out_dir / "signals.csv").read_bytes()


def test_default_record_warns_about_what_it_cannot_record(tmp_path, c_fmi3_fmu, capsys):
    path = write_scenario(tmp_path / "all.yaml", f"""
        stop_time: 0.002
        fmus:
          gain: {{fmu: {c_fmi3_fmu}, step: 1 ms}}
        """)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        run = run_scenario(path, tmp_path / "out")
    text = (f"{path}: record: outputs not recorded, since the master does not exchange their type (scalars: FMI 2 "
            "Real, Integer, Enumeration, Boolean, String; FMI 3 Float32/64, (U)Int8-64, Enumeration, Boolean, String): "
            "gain.vec (Float64 array)")
    assert [(w.category, str(w.message)) for w in caught] == [(CosimWarning, text)]
    assert load_result(run.out_dir).signals.keys() == {"gain.y", "gain.n", "gain.flag_out", "gain.mode_out", "gain.y32",
                                                      "gain.big"}
    assert json.loads((tmp_path / "out" / "run.json").read_text())["warnings"] == [text]
    assert main(["check", str(path)]) == 0
    assert capsys.readouterr().err == f"lpmsm: warning: {text}\n"
