"""``record.format: npy``: the same results as ``csv`` bit for bit, kept when a run fails, exported to the same CSV bytes."""
from __future__ import annotations

import json

import numpy as np
import pytest

from lpmsm.orchestrator.cli import main
from lpmsm.orchestrator.errors import CosimError, FmuError, ScenarioError
from lpmsm.orchestrator.results import CsvRecorder, NpyRecorder, export_csv, load_result
from lpmsm.orchestrator.runner import run_scenario

from conftest import write_scenario


def probe(tmp_path, clock_fmu, echo_fmu, *, echo_start="{gain: 0.5}", variables="[clock.t_end, clock.n, echo.y, "
          "echo.k_out, echo.b_out]", fmt="", name="p.yaml", metrics=True):
    return write_scenario(tmp_path / name, f"""
        stop_time: 0.01
        master: {{order: [clock, echo]}}
        fmus:
          clock: {{fmu: {clock_fmu}, step: 1 ms}}
          echo: {{fmu: {echo_fmu}, step: 1 ms, start: {echo_start}}}
        connections:
          echo.u: clock.t_end
          echo.k_in: clock.n
        events:
          flag: {{at: 4 ms, set: echo.b_in, value: true}}
        record: {{interval: 1 ms, variables: {variables}{fmt}}}
        {"metrics: {peak: {kind: peak, signal: echo.y}, final: {kind: final, signal: echo.k_out}}" if metrics else ""}
        """)


def same_arrays(a: np.ndarray, b: np.ndarray) -> bool:
    return a.dtype == b.dtype == np.float64 and a.shape == b.shape and a.tobytes() == b.tobytes()


def test_npy_and_csv_give_the_same_result_metrics_and_csv_bytes(tmp_path, clock_fmu, echo_fmu):
    path = probe(tmp_path, clock_fmu, echo_fmu)
    csv_run = run_scenario(path, tmp_path / "csv")
    npy_run = run_scenario(path, tmp_path / "npy", record_format="npy")
    assert sorted(p.name for p in npy_run.out_dir.iterdir()) == ["metrics.json", "run.json", "scenario.yaml",
                                                                 "signals.npy"]
    a, b = load_result(csv_run.out_dir), load_result(npy_run.out_dir)
    assert same_arrays(a.time, b.time) and list(a.signals) == list(b.signals)
    assert all(same_arrays(a.signals[k], b.signals[k]) for k in a.signals)
    assert list(b["echo.b_out"]) == [0.0] * 5 + [1.0] * 6 and list(b["clock.n"]) == list(range(11))
    assert csv_run.metrics == npy_run.metrics and a.metrics == b.metrics
    assert (b.metadata["record_format"], a.metadata["record_format"]) == ("npy", "csv")
    raw = np.load(npy_run.out_dir / "signals.npy")
    assert raw.dtype.names == ("time", "clock.t_end", "clock.n", "echo.y", "echo.k_out", "echo.b_out")
    assert [raw.dtype[n].str for n in raw.dtype.names] == ["<f8", "<f8", "<i8", "<f8", "<i8", "|b1"]
    exported = export_csv(npy_run.out_dir, tmp_path / "exported.csv")
    assert exported.read_bytes() == (csv_run.out_dir / "signals.csv").read_bytes()
    # the scenario key selects it as well, and the CLI exports into the results directory
    run_scenario(probe(tmp_path, clock_fmu, echo_fmu, fmt=", format: npy", name="q.yaml"), tmp_path / "key")
    assert main(["export-csv", str(tmp_path / "key")]) == 0
    assert (tmp_path / "key" / "signals.csv").read_bytes() == (csv_run.out_dir / "signals.csv").read_bytes()
    assert main(["run", str(path), "--out", str(tmp_path / "cli"), "--format", "npy", "--quiet"]) == 0
    assert (tmp_path / "cli" / "signals.npy").read_bytes() == (npy_run.out_dir / "signals.npy").read_bytes()
    # a csv run into the same directory leaves no stale signals.npy behind
    run_scenario(path, tmp_path / "npy")
    assert not (tmp_path / "npy" / "signals.npy").exists() and (tmp_path / "npy" / "signals.csv").is_file()


@pytest.mark.parametrize("mode", [1, 3, 4])
def test_a_failed_run_keeps_its_rows_in_signals_npy(tmp_path, clock_fmu, echo_fmu, mode):
    path = probe(tmp_path, clock_fmu, echo_fmu, echo_start=f"{{fail_at: 0.005, fail_mode: {mode}}}",
                 variables="[clock.t_end, echo.y]", fmt=", format: npy", metrics=False)
    with pytest.raises(FmuError):
        run_scenario(path, tmp_path / "out")
    assert json.loads((tmp_path / "out" / "run.json").read_text())["status"] == "incomplete"
    raw = np.load(tmp_path / "out" / "signals.npy")
    assert raw["time"].tolist() == [0.0, 0.001, 0.002, 0.003, 0.004, 0.005]
    assert load_result(tmp_path / "out").time.tolist() == raw["time"].tolist()


def test_rows_written_in_chunks_are_readable_while_recording(tmp_path):
    rec = NpyRecorder(tmp_path / "signals.npy", ["<f8", "<i8"], chunk=3)
    rec.start(["a.x", "a.n"])
    for k in range(7):
        rec.observe(k * 1e-3, [0.1 * k, k])
        # what a process killed now leaves: every full chunk, a valid .npy
        assert np.load(tmp_path / "signals.npy")["a.n"].tolist() == list(range(3 * ((k + 1) // 3)))
    rec.close()
    assert np.load(tmp_path / "signals.npy")["a.n"].tolist() == list(range(7))


def test_strings_are_refused_for_npy(tmp_path, clock_fmu, echo_fmu):
    path = probe(tmp_path, clock_fmu, echo_fmu, variables="[echo.y, echo.s_out]", fmt=", format: npy",
                 metrics=False)
    with pytest.raises(ScenarioError, match=r"^\S+p\.yaml: record\.format: npy cannot record echo\.s_out \(String\): "
                                            r"record it with format csv, or leave it out of record\.variables$"):
        run_scenario(path, tmp_path / "out")
    csv_path = probe(tmp_path, clock_fmu, echo_fmu, variables="[echo.y, echo.s_out]", name="c.yaml", metrics=False)
    with pytest.raises(ScenarioError, match=r"record\.format: npy cannot record echo\.s_out"):
        run_scenario(csv_path, tmp_path / "over", record_format="npy")
    run_scenario(csv_path, tmp_path / "csv")  # csv records them


@pytest.mark.parametrize("value, message", [
    ("parquet", r"p\.yaml: record\.format: expected one of csv, npy, got str 'parquet'$"),
    ("npz", r"p\.yaml: record\.format: expected one of csv, npy, got str 'npz'; did you mean 'npy'\?$"),
])
def test_unknown_formats_are_refused(tmp_path, clock_fmu, echo_fmu, value, message):
    with pytest.raises(ScenarioError, match=message):
        run_scenario(probe(tmp_path, clock_fmu, echo_fmu, fmt=f", format: {value}"), tmp_path / "out")


def test_export_needs_a_signals_npy(tmp_path):
    rec = CsvRecorder(tmp_path / "signals.csv")
    rec.start(["a.x"])
    rec.close()
    with pytest.raises(CosimError, match=r"no signals\.npy to export"):
        export_csv(tmp_path)
    with pytest.raises(CosimError, match=r"not a results directory \(no signals\.npy or signals\.csv\)"):
        load_result(tmp_path / "nothing")
