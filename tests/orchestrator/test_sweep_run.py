"""The sweep engine end to end: in this process, on local Dask clusters and on a real `dask scheduler` with
`dask worker` processes; failing, crashing and slow cases; resumption after a killed sweep."""
from __future__ import annotations

import csv
import json
import os
import shutil
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest

from lpmsm.orchestrator.errors import ScenarioError
from lpmsm.orchestrator.results import load_result
from lpmsm.orchestrator.runner import run_scenario
from lpmsm.orchestrator.sweep_run import check_sweep, run_sweep
from lpmsm.orchestrator.sweep_table import read_rows

LPMSM = Path(sys.executable).with_name("lpmsm")
DASK = Path(sys.executable).with_name("dask")
METRICS = ["tracking_error_2norm", "peak_current_command", "dM_hat_final"]


def _metrics(df) -> list[tuple]:
    """(case, metric values) by case, for comparisons bit for bit."""
    df = df.sort_values("case")
    return [tuple(r) for r in df[["case", *[c for c in df.columns if c in METRICS or c == "y_final"]]].itertuples(
        index=False)]


@pytest.fixture
def paper_sweep(tmp_path) -> Path:
    """Fig. 7d over three masses and two weightings: six cases on the paper's FMUs."""
    path = tmp_path / "paper.yaml"
    path.write_text("base: fig7d-proposed\n"
                    "vary:\n  - plant.M: [4.55, 9.1, 13.65]\n  - observer.w: [0.0, 0.5]\n"
                    f"metrics: [{', '.join(METRICS)}]\n", encoding="utf-8")
    return path


def _fault_scenario(folder: Path, fmu: Path, stop: str = "0.05") -> Path:
    path = folder / "fault.yaml"
    path.write_text(f"name: fault\nstop_time: {stop}\nfmus:\n  probe: {{fmu: {fmu}, step: 1 ms}}\n"
                    "record: {variables: [probe.y]}\n"
                    "metrics:\n  y_final: {kind: final, signal: probe.y}\n", encoding="utf-8")
    return path


def _fault_sweep(folder: Path, fmu: Path, faults, *, extra: str = "", stop: str = "0.05") -> Path:
    _fault_scenario(folder, fmu, stop)
    path = folder / "faults.yaml"
    path.write_text(f"base: fault.yaml\nvary:\n  - zip:\n      probe.fault: {list(faults)}\n"
                    f"      probe.gain: {[float(i + 1) for i in range(len(faults))]}\n{extra}", encoding="utf-8")
    return path


# --------------------------------------------------------------------------- results


def test_a_case_gives_the_metrics_of_the_same_single_run(paper_sweep, tmp_path):
    df = run_sweep(paper_sweep, tmp_path / "out", workers=0)
    assert list(df["status"]) == ["ok"] * 6
    for case in (1, 4):
        row = df[df.case == case].iloc[0]
        run = run_scenario("fig7d-proposed", tmp_path / f"single{case}",
                           overrides=[f"plant.M={float(row['plant.M'])!r}", f"observer.w={float(row['observer.w'])!r}"])
        assert [row[m] for m in METRICS] == [run.metrics[m]["value"] for m in METRICS]  # bit for bit
    # Fig. 7d itself (3M, w = 0.5) is the shipped case: 0.00298 mm*s^0.5 (docs/reproduction.md)
    assert df[df.case == 5].iloc[0]["tracking_error_2norm"] == pytest.approx(2.978e-6, rel=5e-3)
    assert df.attrs["units"]["tracking_error_2norm"] == "m*s^0.5"


def test_the_table_files(paper_sweep, tmp_path):
    import pyarrow.parquet as pq

    out = tmp_path / "out"
    df = run_sweep(paper_sweep, out, workers=0)
    header, rows = read_rows(out / "results.csv")
    assert header == ["case", "case_hash", "plant.M", "observer.w", *METRICS, "status", "error", "wall_time_s",
                      "worker", "attempts"]
    assert sorted(r["case"] for r in rows) == list(range(6))
    by_case = {r["case"]: r for r in rows}
    for _, r in df.iterrows():
        assert [by_case[r["case"]][m] for m in METRICS] == [r[m] for m in METRICS]  # repr: read back exactly
    table = pq.read_table(out / "results.parquet")
    assert table.column_names == header
    assert table.schema.field("tracking_error_2norm").metadata == {b"unit": b"m*s^0.5"}
    assert table.to_pandas()["tracking_error_2norm"].tolist() == df["tracking_error_2norm"].tolist()
    assert json.loads((out / "units.json").read_text())["peak_current_command"] == "A"
    assert len(set(df["case_hash"])) == 6


def test_same_values_on_zero_one_and_two_workers(paper_sweep, tmp_path):
    here = run_sweep(paper_sweep, tmp_path / "w0", workers=0)
    one = run_sweep(paper_sweep, tmp_path / "w1", workers=1)
    two = run_sweep(paper_sweep, tmp_path / "w2", workers=2)
    assert _metrics(here) == _metrics(one) == _metrics(two)
    assert set(one["worker"]) != set(two["worker"]) and len(set(two["worker"])) == 2 and len(set(one["worker"])) == 1
    assert list(here["case_hash"]) == list(two["case_hash"])


def test_signals_kept_per_case(paper_sweep, tmp_path):
    text = paper_sweep.read_text().replace("vary:", "signals: true\nvary:")
    paper_sweep.write_text(text)
    out = tmp_path / "out"
    df = run_sweep(paper_sweep, out, workers=0)
    single = run_scenario("fig7d-proposed", tmp_path / "single", overrides=["plant.M=13.65", "observer.w=0.5"])
    kept = load_result(out / "cases" / "5")
    assert np.array_equal(kept["plant.x"], load_result(single.out_dir)["plant.x"])
    assert json.loads((out / "cases" / "5" / "metrics.json").read_text())["tracking_error_2norm"]["value"] == \
        df[df.case == 5].iloc[0]["tracking_error_2norm"]


# --------------------------------------------------------------------------- faults


@pytest.mark.parametrize("workers", [0, 2])
def test_a_failing_case_is_recorded_and_the_sweep_goes_on(fault_fmu, tmp_path, workers):
    sweep = _fault_sweep(tmp_path, fault_fmu, [0, 2, 0])
    df = run_sweep(sweep, tmp_path / "out", workers=workers)
    assert list(df["status"]) == ["ok", "failed", "ok"]
    assert "fmi2DoStep" in df.iloc[1]["error"] and "probe" in df.iloc[1]["error"]
    assert df.iloc[2]["y_final"] == 3.0 * 0.05  # the case after the failure ran on a fresh instance
    assert df.iloc[1]["y_final"] != df.iloc[1]["y_final"]  # NaN: no metric for a failed case


def test_a_crashing_case_is_retried_then_failed(fault_fmu, tmp_path):
    sweep = _fault_sweep(tmp_path, fault_fmu, [0, 1, 0, 0], extra="retries: 1\n")
    df = run_sweep(sweep, tmp_path / "out", workers=2)
    assert list(df["status"]) == ["ok", "failed", "ok", "ok"]
    assert df.iloc[1]["error"] == "worker process died 2 time(s) running this case"
    assert df.iloc[1]["attempts"] == 2
    assert list(df["y_final"].iloc[[0, 2, 3]]) == [0.05, 3 * 0.05, 4 * 0.05]


def test_a_case_past_its_time_limit_is_timed_out(fault_fmu, tmp_path):
    # fault 3 spins 10 ms per step: 1000 steps would take 10 s; the limit is 0.3 s
    sweep = _fault_sweep(tmp_path, fault_fmu, [0, 3, 0], stop="1.0", extra="timeout: 0.3 s\n")
    text = sweep.read_text() + "set:\n  probe.spin: 0.01\n"
    sweep.write_text(text)
    t0 = time.perf_counter()
    df = run_sweep(sweep, tmp_path / "out", workers=0)
    assert time.perf_counter() - t0 < 8
    assert list(df["status"]) == ["ok", "timeout", "ok"]
    assert df.iloc[1]["error"].startswith("timed out after 0.3 s of wall time, at t = ")


def _worker_pids() -> list[int]:
    """Dask worker processes started by this process (children running multiprocessing's spawn_main)."""
    pids = []
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                stat = (entry / "stat").read_text().rsplit(")", 1)[1].split()
                cmd = (entry / "cmdline").read_bytes()
            except OSError:
                continue
            if int(stat[1]) == os.getpid() and b"spawn_main" in cmd:
                pids.append(int(entry.name))
    return pids


def test_a_killed_worker_loses_no_case(fault_fmu, tmp_path):
    # 16 cases of 50 steps x 4 ms: about 0.2 s each; a worker is killed with SIGKILL once the first rows are in
    sweep = _fault_sweep(tmp_path, fault_fmu, [3] * 16, extra="set:\n  probe.spin: 0.004\n")
    killed = []

    def kill_one():
        deadline = time.time() + 60
        while time.time() < deadline and not killed:
            rows = tmp_path / "out" / "results.csv"
            if rows.is_file() and len(rows.read_text().splitlines()) >= 3 and _worker_pids():
                pid = _worker_pids()[0]
                os.kill(pid, signal.SIGKILL)
                killed.append(pid)
            time.sleep(0.05)

    thread = threading.Thread(target=kill_one)
    thread.start()
    df = run_sweep(sweep, tmp_path / "out", workers=2)
    thread.join()
    assert killed
    assert list(df["status"]) == ["ok"] * 16
    assert list(df["y_final"]) == [(i + 1) * 0.05 for i in range(16)]
    _, rows = read_rows(tmp_path / "out" / "results.csv")
    assert sorted(r["case"] for r in rows) == list(range(16))  # each case exactly once
    assert max(df["attempts"]) == 2  # the case the killed worker was running ran again elsewhere


# --------------------------------------------------------------------------- resumption


def _wait_for_rows(out: Path, n: int, timeout: float = 90) -> None:
    """Wait until ``out/results.csv`` holds ``n`` rows."""
    deadline = time.time() + timeout
    while time.time() < deadline:
        if (out / "results.csv").is_file() and len((out / "results.csv").read_text().splitlines()) > n:
            return
        time.sleep(0.05)
    raise AssertionError(f"{out}/results.csv: fewer than {n} rows after {timeout} s")


def test_resume_after_the_sweep_process_is_killed(fault_fmu, tmp_path):
    sweep = _fault_sweep(tmp_path, fault_fmu, [3] * 30, extra="set:\n  probe.spin: 0.004\n")
    out = tmp_path / "out"
    proc = subprocess.Popen([str(LPMSM), "sweep", str(sweep), "--out", str(out), "--workers", "2", "--quiet"],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    _wait_for_rows(out, 5)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    _, before = read_rows(out / "results.csv")
    assert 5 <= len(before) < 30
    done = subprocess.run([str(LPMSM), "sweep", str(sweep), "--out", str(out), "--workers", "0", "--resume",
                           "--quiet"], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert f"{len(before)} kept from an earlier run" in done.stdout
    _, after = read_rows(out / "results.csv")
    assert sorted(r["case"] for r in after) == list(range(30))  # every case exactly once
    assert [r["y_final"] for r in sorted(after, key=lambda r: r["case"])] == [(i + 1) * 0.05 for i in range(30)]


def test_resume_reruns_exactly_the_changed_and_failed_cases(fault_fmu, tmp_path):
    sweep = _fault_sweep(tmp_path, fault_fmu, [0, 2, 0, 0])
    out = tmp_path / "out"
    first = run_sweep(sweep, out, workers=0)
    assert first.attrs["summary"]["ran"] == 4
    again = run_sweep(sweep, out, workers=0, resume=True)
    assert again.attrs["summary"]["ran"] == 1  # the failed case only
    assert _metrics(again) == _metrics(first) or list(again["status"]) == ["ok", "failed", "ok", "ok"]
    sweep.write_text(sweep.read_text().replace("probe.gain: [1.0, 2.0, 3.0, 4.0]", "probe.gain: [1.0, 2.0, 3.0, 5.0]"))
    edited = run_sweep(sweep, out, workers=0, resume=True)
    assert edited.attrs["summary"]["ran"] == 2  # case 3 changed, case 1 still fails
    assert list(edited["y_final"].iloc[[0, 2, 3]]) == [0.05, 3 * 0.05, 5 * 0.05]
    assert list(edited["attempts"]) == [1, 1, 1, 1]


# --------------------------------------------------------------------------- a real cluster


@pytest.fixture
def dask_cluster(tmp_path):
    """A `dask scheduler` and one `dask worker` command with two worker processes, on 127.0.0.1."""
    info = tmp_path / "scheduler.json"
    env = {**os.environ, "DASK_DISTRIBUTED__WORKER__DAEMON": "False"}
    procs = [subprocess.Popen([str(DASK), "scheduler", "--host", "127.0.0.1", "--port", "0", "--no-dashboard",
                               "--scheduler-file", str(info)], cwd=tmp_path, env=env,
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)]
    try:
        deadline = time.time() + 60
        while not info.is_file() and time.time() < deadline:
            time.sleep(0.1)
        address = json.loads(info.read_text())["address"]
        procs.append(subprocess.Popen([str(DASK), "worker", address, "--nworkers", "2", "--nthreads", "1",
                                       "--host", "127.0.0.1", "--no-dashboard"], cwd=tmp_path, env=env,
                                      stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
        from distributed import Client

        with Client(address, timeout="30s") as client:
            client.wait_for_workers(2, timeout=60)
        yield address
    finally:
        for p in reversed(procs):
            p.send_signal(signal.SIGTERM)
        for p in reversed(procs):
            try:
                p.wait(timeout=20)
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait()


def test_a_real_scheduler_and_two_workers_give_the_local_results(paper_sweep, tmp_path, dask_cluster):
    here = run_sweep(paper_sweep, tmp_path / "here", workers=0)
    there = run_sweep(paper_sweep, tmp_path / "there", scheduler=dask_cluster)
    assert _metrics(there) == _metrics(here)
    assert len(set(there["worker"])) == 2 and all(w.startswith("tcp://127.0.0.1:") for w in there["worker"])
    # from Python with the user's own client: the same again
    from distributed import Client

    with Client(dask_cluster) as client:
        again = run_sweep(paper_sweep, tmp_path / "client", client=client)
    assert _metrics(again) == _metrics(here)


# --------------------------------------------------------------------------- the command


def test_check_a_sweep_checks_every_case(fault_fmu, tmp_path):
    sweep = _fault_sweep(tmp_path, fault_fmu, [0, 0])
    proc = subprocess.run([str(LPMSM), "check", str(sweep)], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    assert "2 cases of fault.yaml, every one checked" in proc.stdout
    # a value that only one case sets wrong is found before anything runs
    sweep.write_text(sweep.read_text().replace("probe.fault: [0, 0]", "probe.fault: [0, 0.5]"))
    proc = subprocess.run([str(LPMSM), "check", str(sweep)], capture_output=True, text=True)
    assert proc.returncode == 1
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in proc.stderr, proc.stderr
    assert str(sweep) in lines[0] and "case 1" in lines[0] and "probe.fault" in lines[0], lines[0]
    with pytest.raises(ScenarioError, match="case 1"):
        check_sweep(sweep)


def test_interrupting_a_sweep_keeps_its_rows(fault_fmu, tmp_path):
    sweep = _fault_sweep(tmp_path, fault_fmu, [3] * 40, extra="set:\n  probe.spin: 0.004\n")
    out = tmp_path / "out"
    proc = subprocess.Popen([str(LPMSM), "sweep", str(sweep), "--out", str(out), "--workers", "0", "--quiet"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    _wait_for_rows(out, 2)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err
    assert "interrupted" in err and "Traceback" not in err
    _, rows = read_rows(out / "results.csv")
    assert 2 <= len(rows) < 40 and all(r["status"] == "ok" for r in rows)  # an interrupt is not a failed case
    import pandas as pd

    assert len(pd.read_parquet(out / "results.parquet")) == len(rows)


def test_a_case_stuck_inside_one_fmu_call_is_timed_out_and_its_worker_restarted(fault_fmu, tmp_path):
    # fault 3 with a 1000 s spin: the first step never returns; the limit (0.5 s) cannot stop it between steps
    sweep = _fault_sweep(tmp_path, fault_fmu, [0, 3, 0, 0], extra="timeout: 0.5 s\nset:\n  probe.spin: 1000\n")
    t0 = time.perf_counter()
    df = run_sweep(sweep, tmp_path / "out", workers=2)
    assert time.perf_counter() - t0 < 60
    assert list(df["status"]) == ["ok", "timeout", "ok", "ok"]
    assert "inside one FMU call; its worker was restarted" in df.iloc[1]["error"]
    assert list(df["y_final"].iloc[[0, 2, 3]]) == [0.05, 3 * 0.05, 4 * 0.05]
    _, rows = read_rows(tmp_path / "out" / "results.csv")
    assert sorted(r["case"] for r in rows) == [0, 1, 2, 3]


def test_a_problem_every_case_shares_is_said_once(fault_fmu, tmp_path):
    sweep = _fault_sweep(tmp_path, fault_fmu, [0, 0, 0], extra="set:\n  fmus/probe/step: 3 ms\n  stop_time: 0.05\n")
    with pytest.raises(ScenarioError) as info:
        check_sweep(sweep)
    assert len(info.value.problems) == 1, info.value.problems
    assert info.value.problems[0].startswith(f"{sweep}: every case: "), info.value.problems[0]
    assert "not a whole number" in info.value.problems[0] or "multiple" in info.value.problems[0]
