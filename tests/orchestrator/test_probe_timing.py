"""Tick-exact timing through real FMUs: pythonfmu probe FMUs run by the whole orchestrator.

The probes report their own communication points (``t_start``, ``t_end``), step
count ``n`` and what they saw, so every row of the results can be predicted from
the semantics in docs/orchestrator.md and compared exactly.
"""
from __future__ import annotations

import pytest

from lpmsm.orchestrator.results import load_result
from lpmsm.orchestrator.runner import run_scenario

from conftest import write_scenario


def scenario(tmp_path, clock_fmu, echo_fmu, *, order, algorithm="gauss-seidel", clock_step="1 ms",
             echo_step="2 ms", delay="3 ms", source="t_end", interval="1 ms", stop=0.012, extra=""):
    master = f"{{algorithm: {algorithm}" + (f", order: [{', '.join(order)}]}}" if order else "}")
    return write_scenario(tmp_path / "probe.yaml", f"""
        name: probe
        stop_time: {stop}
        master: {master}
        fmus:
          clock: {{fmu: {clock_fmu}, step: {clock_step}}}
          echo: {{fmu: {echo_fmu}, step: {echo_step}, start: {{gain: 1.0}}}}
        connections:
          echo.u: {{from: clock.{source}, delay: {delay}}}
          clock.u: echo.y
        record:
          interval: {interval}
          variables: [clock.t_start, clock.t_end, clock.n, clock.u_seen, echo.y]
        {extra}
        """)


@pytest.mark.parametrize("algorithm, order", [("gauss-seidel", ["clock", "echo"]), ("gauss-seidel", ["echo", "clock"]),
                                              ("jacobi", None)])
def test_mixed_rates_delay_hold_and_lag(tmp_path, clock_fmu, echo_fmu, algorithm, order):
    """clock every 1 ms, echo every 2 ms reads clock.t_end through a 3 ms delay, clock reads echo.y back."""
    path = scenario(tmp_path, clock_fmu, echo_fmu, order=order, algorithm=algorithm)
    run = run_scenario(path, tmp_path / "out")
    r = load_result(run.out_dir)
    ms = 1e-3
    # time stamps come from the tick counter: exact
    assert list(r.time) == [m / 1000 for m in range(13)]
    assert list(r["clock.n"]) == list(range(13))
    assert r["clock.t_end"] == pytest.approx([m * ms for m in range(13)], abs=1e-15)
    assert r["clock.t_start"] == pytest.approx([-1.0] + [(m - 1) * ms for m in range(1, 13)], abs=1e-15)
    clock_first = algorithm == "gauss-seidel" and order[0] == "clock"

    def undelayed(j):  # clock.t_end as the echo would read it at tick j without delay
        if clock_first:
            return (j + 1) * ms            # clock already stepped in tick j: its output is t_{j+1}
        return j * ms                      # value from before tick j: t_j (0 = initial output at j = 0)

    def echo_y_after_step(k):             # echo steps at even k, reads the value of 3 ticks earlier
        return undelayed(k - 3) if k - 3 >= 0 else 0.0

    for m in range(1, 13):                # row m: after tick k = m - 1
        k = m - 1
        last_echo = k - k % 2
        assert r["echo.y"][m] == pytest.approx(echo_y_after_step(last_echo), abs=1e-15), m
        # the clock at tick k saw echo.y of echo's last step before tick k (echo after clock, or Jacobi)
        # or at tick k (echo before clock in Gauss-Seidel)
        echo_before = algorithm == "gauss-seidel" and order[0] == "echo"
        seen_from = k - k % 2 if echo_before else (k - 1) - (k - 1) % 2
        want = echo_y_after_step(seen_from) if seen_from >= 0 else 0.0
        assert r["clock.u_seen"][m] == pytest.approx(want, abs=1e-15), m
    meta = r.metadata
    assert meta["status"] == "complete" and meta["steps"] == {"clock": 12, "echo": 6}
    assert meta["base_step"] == "0.001 s"


@pytest.mark.parametrize("order, shift", [(["clock", "echo"], 60), (["echo", "clock"], 61)])
def test_two_millisecond_dead_time_at_30_kHz(tmp_path, clock_fmu, echo_fmu, order, shift):
    """echo (1 kHz) reads clock (30 kHz) t_start through 2 ms = 60 ticks of 1/30000 s: exactly t - 2 ms."""
    path = scenario(tmp_path, clock_fmu, echo_fmu, order=order, clock_step="1/30000", echo_step="1 ms",
                    delay="2 ms", source="t_start", stop=0.01)
    run = run_scenario(path, tmp_path / "out")
    r = load_result(run.out_dir)
    assert run.setup.plan.base.denominator == 30000 and run.stats.steps == {"clock": 300, "echo": 10}
    for m in range(1, 11):                 # echo stepped at tick 30 (m - 1)
        k = 30 * (m - 1)
        want = (k - shift) / 30000 if k - shift >= 0 else -1.0
        assert r["echo.y"][m] == pytest.approx(want, abs=1e-15), m


def test_types_events_and_start_values_through_fmus(tmp_path, clock_fmu, echo_fmu):
    """Integer connection clock.n -> echo.k_in, Boolean input set by an event, String start value."""
    path = write_scenario(tmp_path / "types.yaml", f"""
        stop_time: 0.006
        master: {{order: [clock, echo]}}
        fmus:
          clock: {{fmu: {clock_fmu}, step: 1 ms}}
          echo: {{fmu: {echo_fmu}, step: 1 ms, start: {{s_in: hello, gain: 2.0}}}}
        connections:
          echo.k_in: clock.n
        inputs:
          echo.u: {{kind: ramp, start: 0, slope: 1000}}
        events:
          flag: {{at: 3 ms, set: echo.b_in, value: true}}
          gain: {{at: 4 ms, set: echo.gain, value: -1.0}}
        record: {{interval: 1 ms, variables: [echo.k_out, echo.b_out, echo.s_out, echo.y]}}
        """)
    r = load_result(run_scenario(path, tmp_path / "out").out_dir)
    assert list(r["echo.k_out"]) == [0, 1, 2, 3, 4, 5, 6]
    assert list(r["echo.b_out"]) == [0, 0, 0, 0, 1, 1, 1]
    assert list(r["echo.s_out"]) == ["hello"] * 7  # the start value is in effect after initialization
    # u(t) = 1000 t sampled at the echo's step starts; gain 2 until the event at 4 ms, then -1
    assert r["echo.y"] == pytest.approx([0, 0, 2, 4, 6, -4, -5], abs=1e-12)


def test_recording_every_third_tick_of_a_fast_unit(tmp_path, clock_fmu, echo_fmu):
    path = scenario(tmp_path, clock_fmu, echo_fmu, order=["clock", "echo"], clock_step="1/3 ms",
                    echo_step="1 ms", delay="0", interval="1 ms", stop=0.005)
    r = load_result(run_scenario(path, tmp_path / "out").out_dir)
    assert list(r.time) == [0.0, 0.001, 0.002, 0.003, 0.004, 0.005]
    assert list(r["clock.n"]) == [0, 3, 6, 9, 12, 15]
    # echo at tick 3j reads clock.t_end after the clock's step at that tick: t + 1/3 ms
    assert r["echo.y"][1:] == pytest.approx([(j + 1 / 3) * 1e-3 for j in range(5)], abs=1e-15)


def test_external_inputs_are_set_in_initialization_mode(tmp_path, clock_fmu, echo_fmu):
    """The row at t = 0 holds the outputs after initialization, which already see the external
    signals' values at t = 0 (set in initialization mode, as FMI does with inputs); connections are
    first exchanged at tick 0, so echo.k_out, fed by the clock, is still its start value there."""
    path = write_scenario(tmp_path / "t0.yaml", f"""
        name: t0
        stop_time: 0.004
        master: {{order: [clock, echo]}}
        fmus:
          clock: {{fmu: {clock_fmu}, step: 1 ms}}
          echo: {{fmu: {echo_fmu}, step: 1 ms, start: {{gain: 2.0, k_in: 7}}}}
        connections:
          echo.k_in: clock.n
        inputs:
          echo.u: {{kind: step, at: 0, before: -1.0, after: 5.0}}
        record: {{interval: 1 ms, variables: [echo.y, echo.k_out]}}
        """)
    r = load_result(run_scenario(path, tmp_path / "out").out_dir)
    assert list(r["echo.y"]) == [10.0] * 5
    assert list(r["echo.k_out"]) == [7, 1, 2, 3, 4]
