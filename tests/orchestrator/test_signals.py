"""SIGINT and SIGTERM end a real ``lpmsm run`` cleanly at any moment; a closed stdout ends it quietly.

Each try starts ``lpmsm run`` on the paper's closed loop (the project's three pythonfmu FMUs)
made 60 s long, waits until the run's handlers are installed (the SIGTERM bit in the
``SigCgt`` mask of ``/proc/PID/status``: nothing else in the process catches SIGTERM) or,
for most tries, until it has recorded rows, then waits a random time (so a few land during
start-up: loading, checking, extracting, instantiating; the others while the master steps,
where the signal mostly lands inside a pythonfmu callback),
sends the signal to that process only, and checks: exit 130 / 143, the one-line message,
``run.json`` ``interrupted`` with the rows on disk, and nothing left in the process's own
``TMPDIR`` (where the FMUs are extracted).  The tries run a few at a time.
"""
from __future__ import annotations

import json
import os
import random
import re
import shutil
import signal
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import pytest

from conftest import SCENARIOS, write_scenario

pytestmark = pytest.mark.skipif(not Path("/proc/self/status").is_file(), reason="needs Linux /proc")

TRIES = {signal.SIGINT: 12, signal.SIGTERM: 12}
STARTUP_TRIES = 3  # of each signal's tries: sent 0-0.3 s after the handlers are installed (start-up takes ~0.4 s)
PARALLEL = 4


def lpmsm() -> list[str]:
    script = Path(sys.executable).with_name("lpmsm")
    return [str(script)] if script.is_file() else [sys.executable, "-m", "lpmsm.orchestrator.cli"]


@pytest.fixture(scope="module")
def long_run(tmp_path_factory, fmu_dir, plant_fmu, controller_fmu, observer_fmu) -> Path:
    folder = tmp_path_factory.mktemp("long")
    return write_scenario(folder / "long.yaml", f"""
        include: {SCENARIOS / 'fig3a-nominal-step.yaml'}
        name: long
        stop_time: 60
        """)


def handlers_installed(pid: int) -> bool:
    """Whether process ``pid`` catches SIGTERM (what ``deferred_signals`` installs)."""
    try:
        status = Path(f"/proc/{pid}/status").read_text()
    except OSError:
        return False
    mask = int(re.search(r"^SigCgt:\s*([0-9a-f]+)", status, re.M).group(1), 16)
    return bool(mask >> (signal.SIGTERM - 1) & 1)


def stepping(out: Path) -> bool:
    """Whether the run writing ``out`` has recorded rows (the master is stepping)."""
    try:
        return (out / "signals.csv").stat().st_size > 0
    except OSError:
        return False


def interrupt(cmd: list[str], work: Path, signum: int, delay: float, fmu_dir: Path, startup: bool) -> dict:
    """Run ``cmd`` with TMPDIR = ``work/tmp``; send ``signum`` ``delay`` s after its handlers are up
    (``startup``) or after it recorded its first rows."""
    tmp = work / "tmp"
    tmp.mkdir(parents=True)
    env = dict(os.environ, TMPDIR=str(tmp), LPMSM_FMU_DIR=str(fmu_dir))
    proc = subprocess.Popen([*cmd, "--out", str(work / "out"), "--quiet"], env=env, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 60
    ready = (lambda: handlers_installed(proc.pid)) if startup else (lambda: stepping(work / "out"))
    while not ready() and proc.poll() is None and time.monotonic() < deadline:
        time.sleep(0.002)
    time.sleep(delay)
    proc.send_signal(signum)
    out, err = proc.communicate(timeout=120)
    return dict(signum=signum, delay=delay, code=proc.returncode, out=out, err=err, work=work,
                left=sorted(p.name for p in tmp.iterdir()))


def test_signals_end_the_run_cleanly_at_random_moments(tmp_path, long_run, fmu_dir):
    rng = random.Random(9)
    plan = []
    for signum, n in TRIES.items():
        for i in range(n):
            startup = i < STARTUP_TRIES
            plan.append((signum, rng.uniform(0.0, 0.3 if startup else 0.8), startup, tmp_path / f"{signum.name}-{i}"))
    cmd = [*lpmsm(), "run", str(long_run)]
    with ThreadPoolExecutor(PARALLEL) as pool:
        results = list(pool.map(lambda p: interrupt(cmd, p[3], p[0], p[1], fmu_dir, p[2]), plan))
    phases = {"start-up": 0, "running": 0}
    for r in results:
        name, why = r["signum"].name, f"{r['signum'].name} after {r['delay']:.3f} s: {r['err']!r}"
        assert r["code"] == 128 + r["signum"], why
        assert re.fullmatch(rf"lpmsm: interrupted at t = [0-9.e-]+ s \({name}(, during start-up)?\)\n", r["err"]), why
        assert r["out"] == "" and r["left"] == [], why
        meta = json.loads((r["work"] / "out" / "run.json").read_text())
        assert meta["status"] == "interrupted" and meta["error"] is None, why
        assert meta["stop_reason"] == r["err"].strip().removeprefix("lpmsm: "), why
        lines = (r["work"] / "out" / "signals.csv").read_text().splitlines()
        assert len(lines) == (1 + meta["rows"] if meta["rows"] else 0), why  # header + rows, all flushed
        if meta["rows"]:  # the last row is the last recording instant up to the time reached
            last = float(lines[-1].split(",")[0])
            assert last <= meta["sim_time_reached_s"] < last + meta["record_interval_s"], why
        phases["start-up" if "during start-up" in r["err"] else "running"] += 1
    assert phases["start-up"] >= 2 and phases["running"] >= 18, phases


def test_a_closed_stdout_ends_quietly(tmp_path, fmu_dir, plant_fmu, controller_fmu, observer_fmu):
    """``lpmsm run ... | head -1``: the reader is gone before the run prints; exit 141, nothing on stderr."""
    scenario = write_scenario(tmp_path / "short.yaml", f"""
        include: {SCENARIOS / 'fig3a-nominal-step.yaml'}
        stop_time: 0.01
        """)
    env = dict(os.environ, LPMSM_FMU_DIR=str(fmu_dir))
    proc = subprocess.Popen([*lpmsm(), "run", str(scenario), "--out", str(tmp_path / "out")], env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    proc.stdout.close()
    err = proc.stderr.read().decode()
    assert proc.wait(timeout=120) == 141 and err == ""
    assert json.loads((tmp_path / "out" / "run.json").read_text())["status"] == "complete"


def test_head_1_pipeline(tmp_path, fmu_dir, plant_fmu, controller_fmu, observer_fmu):
    """The shell pipeline itself: the first line arrives, and no traceback."""
    if shutil.which("head") is None:
        pytest.skip("no head")
    scenario = write_scenario(tmp_path / "short.yaml", f"""
        include: {SCENARIOS / 'fig3a-nominal-step.yaml'}
        stop_time: 0.01
        """)
    cmd = " ".join([*lpmsm(), "run", str(scenario), "--out", str(tmp_path / "out"), "--quiet"])
    proc = subprocess.run(["bash", "-c", f"{cmd} | head -1"], capture_output=True, text=True, timeout=120,
                          env=dict(os.environ, LPMSM_FMU_DIR=str(fmu_dir)))
    assert proc.returncode == 0 and proc.stdout.count("\n") == 1 and " FMU steps in " in proc.stdout and proc.stderr == ""
