"""``lpmsm bench``: correctness only (keys, finite numbers, trajectory checks, refusals); never timings."""
from __future__ import annotations

import contextlib
import dataclasses
import io
import json
import math
import re

import numpy as np
import pytest

from lpmsm.orchestrator.cli import main
from lpmsm.orchestrator.master import Action
from lpmsm.paper import bench

LIBCOSIM_SKIP = bench.libcosim_unavailable()
KEYS = ("ratio_to_floor", "ratio_to_floor_npy", "us_per_fmu_step", "real_time_factor", "cold_start_s",
        "recorder_us_per_row", "recorder_us_per_row_npy", "reuse_run_s", "run_overhead_ratio")
LOOP_CASES = ("floor", "orchestrator-gs", "orchestrator-jacobi")


@pytest.fixture(scope="module")
def result(fmu_dir) -> dict:
    """One ``lpmsm bench --json --repeat 2`` (two rounds, so that each round is checked against round 1)."""
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        assert main(["bench", "--json", "--repeat", "2", "--fmu-dir", str(fmu_dir)]) == 0
    return json.loads(out.getvalue())


def positive(x) -> bool:
    return isinstance(x, (int, float)) and math.isfinite(x) and x > 0


def test_the_json_has_the_headline_keys_as_finite_positive_numbers(result):
    for key in KEYS:
        assert positive(result[key]), key
    assert result["repeat"] == 2 and result["interleaved"] is True
    assert result["scenario"] == "fig7d-proposed-late-estimate" and result["fmu_steps_per_run"] == 1500
    assert result["run_overhead_ratio"] == result["cases"]["reused-run"]["min"] / result["cases"]["reused-run-loop"]["min"]
    assert result["reuse_run_s"] == result["cases"]["reused-run"]["min"] and result["run_overhead_ratio"] > 1
    assert result["cases"]["reused-run"]["trajectory"]["bit_identical"]
    assert "memory_growth_mb" not in result  # only with --memory


def test_headline_numbers_are_the_cases_minima(result):
    cases = result["cases"]
    assert result["ratio_to_floor"] == cases["orchestrator-gs"]["min"] / cases["floor"]["min"]
    assert result["ratio_to_floor_npy"] == cases["orchestrator-gs-npy"]["min"] / cases["floor"]["min"]
    assert result["recorder_us_per_row_npy"] == cases["recorder-npy"]["min"]
    assert cases["orchestrator-gs-npy"]["trajectory"]["bit_identical"]
    assert result["us_per_fmu_step"] == 1e6 * cases["orchestrator-gs"]["min"] / 1500
    assert result["real_time_factor"] == 0.5 / cases["orchestrator-gs"]["min"]
    assert result["cold_start_s"] == cases["cold-start"]["min"]
    for name, case in cases.items():
        assert len(case["runs"]) == 2 and all(positive(t) for t in case["runs"]), name
        assert case["min"] == min(case["runs"]) and case["min"] <= case["median"] <= max(case["runs"]), name


def test_machine_info(result):
    m = result["machine"]
    assert m["python"] and m["cpu_count"] >= 1 and m["cpu_affinity"]
    assert set(m["versions"]) >= {"numpy", "fmpy", "pythonfmu", "libcosimpy"}
    assert m["versions"]["fmpy"] == "0.3.32" and isinstance(m["openblas_coretype_set"], bool)


@pytest.mark.parametrize("case", [*LOOP_CASES, "cold-start"])
def test_every_trajectory_is_bit_identical_to_its_reference(result, case):
    check = result["cases"][case]["trajectory"]
    assert check["bit_identical"] and check["max_abs_diff"] == 0.0 and check["samples"] == 501


def test_the_floor_is_compared_with_the_gauss_seidel_run(result):
    assert result["cases"]["floor"]["trajectory"]["reference"] == "orchestrator-gs"


@pytest.mark.skipif(LIBCOSIM_SKIP is not None, reason=f"libcosim case not runnable: {LIBCOSIM_SKIP}")
def test_libcosim_equals_the_orchestrators_jacobi_run(result):
    for name, pinned in (("libcosim", False), ("libcosim-pinned", True)):
        case = result["cases"][name]
        assert case["trajectory"]["reference"] == "orchestrator-jacobi"
        assert case["trajectory"]["bit_identical"] and case["trajectory"]["samples"] == 501
        assert case["cpu_placement"]["pinned"] is pinned and case["cpu_placement"]["libcosim_version"]
        assert case["cpu_placement"]["worker_threads"] >= 0
        if pinned:
            assert len(case["cpu_placement"]["cpus"]) == 1
    by = result["speedup_vs_libcosim_by_placement"]
    assert positive(result["speedup_vs_libcosim"]) and result["speedup_vs_libcosim"] == min(by.values())


def test_without_libcosimpy_the_case_is_skipped_with_its_reason(fmu_dir, monkeypatch):
    monkeypatch.setattr(bench, "libcosim_unavailable", lambda: "libcosimpy is not installed (test)")
    monkeypatch.setattr(bench, "run_cold_start", lambda out, fmu_dir=None: (1.0, ref))  # no process needed here
    ref = bench.run_orchestrator(bench.load_setup(fmu_dir=fmu_dir), fmu_dir / "ref.csv")[1]
    out = bench.run_bench(1, fmu_dir=fmu_dir)
    assert out["skipped"] == {"libcosim": "libcosimpy is not installed (test)"}
    assert "speedup_vs_libcosim" not in out and not any(n.startswith("libcosim") for n in out["cases"])
    assert "libcosim: skipped: libcosimpy is not installed (test)" in bench.format_table(out)


# ----------------------------------------------------------------------------- the floor loop

@pytest.fixture(scope="module")
def setup(fmu_dir):
    return bench.load_setup(fmu_dir=fmu_dir)


def test_gauss_seidel_floor_steps_each_unit_before_the_next_reads(setup):
    src = bench.floor_source(setup).splitlines()
    # controller (0) steps before the observer (1) reads its iq_c; the plant (2) last
    assert src.index("        if d0(c0, t, h0, 1) > 1: fail('controller', 'fmi2DoStep', t)") < src.index(
        "        ai1[0] = ao0[0]")
    assert src[-1] == "        append(ao2[0])"


def test_jacobi_floor_reads_every_input_before_any_step(fmu_dir):
    src = bench.floor_source(bench.load_setup("jacobi", fmu_dir=fmu_dir)).splitlines()
    fills = [i for i, line in enumerate(src) if line.lstrip().startswith("ai")]
    steps = [i for i, line in enumerate(src) if "DoStep" in line]
    assert len(steps) == 3 and max(fills) < min(steps)


def _with_plan(setup, **changes):
    return dataclasses.replace(setup, plan=dataclasses.replace(setup.plan, **changes))


def _link(setup, **changes):
    return (dataclasses.replace(setup.plan.links[0], **changes), *setup.plan.links[1:])


@pytest.mark.parametrize("change, match", [
    (lambda s: {"links": _link(s, delay=2)}, "delay of 2 ticks on observer.iq_c"),
    (lambda s: {"links": _link(s, gain=2.0)}, "gain/offset on observer.iq_c"),
    (lambda s: {"steps": (("controller", 2), *s.plan.steps[1:])}, "controller steps every 2 ticks"),
    (lambda s: {"actions": (Action(tick=3, unit="plant", var="f_load", value=1.0),)}, "1 scenario event"),
    (lambda s: {"record_every": 10}, "recording every 10 ticks"),
])
def test_the_floor_refuses_what_it_does_not_write_out(setup, change, match):
    with pytest.raises(bench.BenchError, match=match):
        bench.floor_source(_with_plan(setup, **change(setup)))


def test_the_reused_run_resets_the_instances_it_keeps(tmp_path, fmu_dir):
    from lpmsm.orchestrator.runner import Session

    with Session(fmu_dir=fmu_dir) as session:
        runs = [bench.run_reused(session, tmp_path / f"r{i}") for i in range(3)]
        assert session.loaded == {"plant": 1, "controller": 1, "observer": 1}
    assert all(whole > loop > 0 for whole, loop, _ in runs)
    assert runs[0][2] == runs[1][2] == runs[2][2] and len(runs[0][2]) == 501


# ----------------------------------------------------------------------------- checks

def test_compare_reports_the_largest_difference_and_refuses_above_the_tolerance():
    ok = bench.compare("peer", [0.0, 1.0, 2.0], [0.0, 1.0, 2.0 + 1e-15], "ref", tolerance=1e-12)
    assert not ok["bit_identical"] and ok["max_abs_diff"] == pytest.approx(1e-15, rel=0.5)
    with pytest.raises(bench.BenchError, match=r"peer: plant.x differs from ref by up to .*tolerance 0.0"):
        bench.compare("peer", [0.0, 1.0], [0.0, 1.5], "ref")
    with pytest.raises(bench.BenchError, match="peer: 1 samples of plant.x, ref has 2"):
        bench.compare("peer", [0.0], [0.0, 1.0], "ref")


@pytest.mark.skipif(LIBCOSIM_SKIP is not None, reason=f"libcosim case not runnable: {LIBCOSIM_SKIP}")
def test_libcosim_refuses_an_input_that_is_not_constant_from_zero(fmu_dir):
    def later_step(data):
        data["inputs"]["controller.x_cmd"] = {"kind": "step", "at": 0.1, "before": 0.0, "after": 1e-3}

    with pytest.raises(bench.BenchError, match="controller.x_cmd is not constant from t = 0"):
        bench.run_libcosim(bench.load_setup("jacobi", fmu_dir=fmu_dir, changes=later_step), pin=False)


def test_recorder_rows_are_written(tmp_path):
    columns = [f"u.v{i}" for i in range(13)]
    assert bench.recorder_us_per_row(tmp_path / "r.csv", columns, [[0.1 * i for i in range(13)]], n=50) > 0
    lines = (tmp_path / "r.csv").read_text().splitlines()
    assert len(lines) == 51 and lines[0].split(",") == ["time", *columns]
    assert bench.recorder_us_per_row(tmp_path / "r.npy", columns, [[0.1 * i for i in range(13)]], n=50, npy=True) > 0
    data = np.load(tmp_path / "r.npy")
    assert data.dtype.names == ("time", *columns) and data["u.v3"].tolist() == [0.1 * 3] * 50


@pytest.mark.skipif(LIBCOSIM_SKIP is not None, reason=f"libcosim case not runnable: {LIBCOSIM_SKIP}")
def test_a_libcosim_trajectory_beyond_the_tolerance_withholds_its_time_and_the_speedup(fmu_dir, monkeypatch):
    real = bench.run_libcosim

    def off(setup, *, pin):
        seconds, xs, placement = real(setup, pin=pin)
        return seconds, [x + (1e-9 if pin else 0.0) for x in xs], placement  # the pinned one off by 1e-9 m

    monkeypatch.setattr(bench, "run_libcosim", off)
    monkeypatch.setattr(bench, "run_cold_start", lambda out, fmu_dir=None: (1.0, ref))
    ref = bench.run_orchestrator(bench.load_setup(fmu_dir=fmu_dir), fmu_dir / "ref.csv")[1]
    out = bench.run_bench(1, fmu_dir=fmu_dir)
    pinned = out["cases"]["libcosim-pinned"]
    assert "min" not in pinned and not pinned["trajectory"]["within_tolerance"]
    assert re.fullmatch(r"plant.x differs from orchestrator-jacobi by up to [0-9.e-]+ m \(tolerance 1e-12 m\)",
                        pinned["refused"])
    assert set(out["speedup_vs_libcosim_by_placement"]) == {"unpinned"}
    assert "libcosim-pinned: plant.x differs" in out["not_measured"]["speedup_vs_libcosim"]
    assert "time withheld: plant.x differs" in bench.format_table(out)


def test_bench_sweep_reports_every_way_with_its_numbers(fmu_dir):
    """``lpmsm bench --sweep 6 --repeat 2 --json``: the keys, consistent numbers and the table; no timing asserted."""
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        assert main(["bench", "--sweep", "6", "--repeat", "2", "--json", "--fmu-dir", str(fmu_dir)]) == 0
    r = json.loads(out.getvalue())
    assert r["cases"] == 6 and r["repeat"] == 2 and r["interleaved"] is True
    assert set(r["ways"]) == {"in-process", "dask-1", "dask-2"}
    for way in r["ways"].values():
        assert 0 < way["execution_s"]["min"] <= way["execution_s"]["median"]
        assert way["execution_s"]["min"] <= way["whole_s"]["min"]
        assert way["cases_per_s"] == pytest.approx(6 / way["execution_s"]["min"])
    assert r["scaling_2_over_1"] == pytest.approx(r["cases_per_s_2_workers"] / r["cases_per_s_1_worker"])
    assert 0 < r["loop_s"]["min"] < r["in_process_case_s"]
    assert math.isfinite(r["dask_overhead_per_case_s"]) and math.isfinite(r["dask_overhead_ratio_to_loop"])
    from lpmsm.paper.bench_sweep import format_sweep_table

    table = format_sweep_table(r)
    assert "2 workers / 1 worker:" in table and "Dask overhead per case" in table
