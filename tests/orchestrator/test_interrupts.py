"""deferred_signals: SIGINT/SIGTERM only noted inside, handlers put back, a late signal delivered again."""
from __future__ import annotations

import json
import os
import signal
import threading

import pytest

from lpmsm.orchestrator.errors import Interrupted
from lpmsm.orchestrator.interrupts import deferred_signals
from lpmsm.orchestrator.runner import run_scenario

from conftest import write_scenario


@pytest.fixture
def recorded():
    """SIGINT and SIGTERM handlers that record what they receive (the 'previous' handlers)."""
    got = []
    before = {s: signal.signal(s, lambda signum, frame: got.append(signum)) for s in (signal.SIGINT, signal.SIGTERM)}
    yield got
    for s, h in before.items():
        signal.signal(s, h)


def test_signals_are_noted_and_the_handlers_put_back(recorded):
    handlers = {s: signal.getsignal(s) for s in (signal.SIGINT, signal.SIGTERM)}
    with pytest.raises(Interrupted):
        with deferred_signals() as pending:
            os.kill(os.getpid(), signal.SIGTERM)
            signal.raise_signal(signal.SIGINT)
            assert pending == [signal.SIGTERM, signal.SIGINT]
            raise Interrupted(pending[0], 0.0)
    assert {s: signal.getsignal(s) for s in handlers} == handlers and recorded == []  # consumed


def test_a_signal_after_the_last_look_is_delivered_again(recorded):
    with deferred_signals() as pending:
        signal.raise_signal(signal.SIGTERM)
        assert recorded == []
    assert pending == [signal.SIGTERM] and recorded == [signal.SIGTERM]


def test_outside_the_main_thread_nothing_is_installed(recorded):
    seen = []

    def worker():
        before = signal.getsignal(signal.SIGINT)
        with deferred_signals() as pending:
            seen.append((pending, signal.getsignal(signal.SIGINT) is before))

    thread = threading.Thread(target=worker)
    thread.start()
    thread.join()
    assert seen == [([], True)]


def test_run_scenario_raises_interrupted_and_says_so_in_run_json(tmp_path, clock_fmu, echo_fmu):
    path = write_scenario(tmp_path / "p.yaml", f"""
        stop_time: 100
        master: {{order: [clock, echo]}}
        fmus:
          clock: {{fmu: {clock_fmu}, step: 1 ms}}
          echo: {{fmu: {echo_fmu}, step: 1 ms}}
        connections: {{echo.u: clock.t_end}}
        record: {{interval: 1 ms, variables: [clock.t_end, echo.y]}}
        """)
    previous = signal.getsignal(signal.SIGINT)
    with pytest.raises(Interrupted, match=r"^interrupted at t = [0-9.]+ s \(SIGINT\)$") as info:
        run_scenario(path, tmp_path / "out", progress=lambda f: signal.raise_signal(signal.SIGINT))
    assert isinstance(info.value, KeyboardInterrupt) and info.value.exit_code == 130
    assert signal.getsignal(signal.SIGINT) is previous
    meta = json.loads((tmp_path / "out" / "run.json").read_text())
    assert meta["status"] == "interrupted" and meta["stop_reason"] == str(info.value) and meta["error"] is None
    assert meta["sim_time_reached_s"] == info.value.time > 0
    lines = (tmp_path / "out" / "signals.csv").read_text().splitlines()
    assert len(lines) == 1 + meta["rows"] and float(lines[-1].split(",")[0]) == info.value.time
