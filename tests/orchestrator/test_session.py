"""Runs that reuse their FMU instances (``Session``): bit-identical to runs on fresh instances, after
other scenarios, after start-value changes, after a failed run; a fresh instance where reset fails."""
from __future__ import annotations

import pytest

from lpmsm.orchestrator.errors import FmuError
from lpmsm.orchestrator.runner import Session, run_scenario

from conftest import SCENARIOS, write_scenario

RESULTS = ("signals.csv", "metrics.json", "scenario.yaml")


def same_results(a, b) -> bool:
    return all((a / f).read_bytes() == (b / f).read_bytes() for f in RESULTS if (a / f).exists() or (b / f).exists())


def test_reused_runs_of_the_paper_loop_equal_fresh_ones(tmp_path, fmu_dir):
    cases = [("fig7d-proposed", ()), ("fig3b-load-step", ()), ("fig7d-proposed", ("plant.M=9.1",)),
             ("fig7d-proposed", ())]
    with Session(fmu_dir=fmu_dir) as session:
        for i, (name, overrides) in enumerate(cases):
            session.run(name, tmp_path / f"reused{i}", overrides=overrides)
        # the identifier is kept through fig3b-load-step, which has none, and reused after it
        assert session.loaded == {"plant": 1, "controller": 1, "observer": 1, "identifier": 1}
        assert session.reused == {"plant": 3, "controller": 3, "observer": 3, "identifier": 2}
    for i, (name, overrides) in enumerate(cases):
        run_scenario(name, tmp_path / f"fresh{i}", overrides=overrides, fmu_dir=fmu_dir)
        assert same_results(tmp_path / f"reused{i}", tmp_path / f"fresh{i}"), cases[i]
    # the override changed the run, and the run after it is back to the file's start values
    assert not same_results(tmp_path / "reused0", tmp_path / "reused2")
    assert same_results(tmp_path / "reused0", tmp_path / "reused3")


def probe(tmp_path, clock_fmu, echo_fmu, name, echo_start="{gain: 3.0}"):
    return write_scenario(tmp_path / f"{name}.yaml", f"""
        name: {name}
        stop_time: 0.01
        master: {{order: [clock, echo]}}
        fmus:
          clock: {{fmu: {clock_fmu}, step: 1 ms}}
          echo: {{fmu: {echo_fmu}, step: 2 ms, start: {echo_start}}}
        connections:
          echo.u: clock.t_end
          clock.u: echo.y
        record: {{interval: 1 ms, variables: [clock.t_end, clock.n, clock.u_seen, echo.y]}}
        """)


@pytest.mark.parametrize("mode", [4, 3])  # 4: a refused step (Discard, error logged); 3: Fatal (the FMU raised)
def test_a_run_after_a_failed_one_equals_a_fresh_run(tmp_path, clock_fmu, echo_fmu, mode):
    good = probe(tmp_path, clock_fmu, echo_fmu, "good")
    bad = probe(tmp_path, clock_fmu, echo_fmu, "bad", echo_start=f"{{fail_at: 0.004, fail_mode: {mode}}}")
    run_scenario(good, tmp_path / "fresh")
    with Session() as session:
        session.run(good, tmp_path / "first")
        with pytest.raises(FmuError, match="FMU 'echo': fmi2DoStep returned"):
            session.run(bad, tmp_path / "failed")
        session.run(good, tmp_path / "after")
        # the clock is reset every time; the echo too after a Discard, a fresh one after Fatal
        assert session.reused == {"clock": 2, "echo": 2 if mode == 4 else 1}
        assert session.loaded == {"clock": 1, "echo": 1 if mode == 4 else 2}
    for out in ("first", "after"):
        assert same_results(tmp_path / out, tmp_path / "fresh"), out


def test_an_fmu_that_cannot_reset_gets_a_fresh_instance(tmp_path, clock_fmu, c_fmi3_fmu):
    path = write_scenario(tmp_path / "g.yaml", f"""
        stop_time: 0.005
        master: {{order: [clock, gain]}}
        fmus:
          clock: {{fmu: {clock_fmu}, step: 1 ms}}
          gain: {{fmu: {c_fmi3_fmu}, step: 1 ms, start: {{k: 2.0}}}}
        connections:
          gain.u: clock.t_end
        record: {{interval: 1 ms, variables: [clock.t_end, gain.y, gain.n]}}
        """)
    run_scenario(path, tmp_path / "fresh")
    with Session() as session:
        for i in range(3):
            session.run(path, tmp_path / f"r{i}")
        assert session.reused == {"clock": 2} and session.loaded == {"clock": 1, "gain": 3}  # its fmi3Reset says Error
    for i in range(3):
        assert same_results(tmp_path / f"r{i}", tmp_path / "fresh")


def test_instances_a_run_does_not_use_are_kept_for_a_later_run_and_freed_at_close(tmp_path, fmu_dir, clock_fmu,
                                                                                  echo_fmu):
    with Session(fmu_dir=fmu_dir) as session:
        session.run(SCENARIOS / "fig3a-nominal-step.yaml", tmp_path / "a")
        session.run(probe(tmp_path, clock_fmu, echo_fmu, "p"), tmp_path / "b")
        assert sorted(session._units) == ["clock", "controller", "echo", "observer", "plant"]
        session.run(SCENARIOS / "fig3a-nominal-step.yaml", tmp_path / "c")
        assert session.loaded == {"plant": 1, "controller": 1, "observer": 1, "clock": 1, "echo": 1}
        assert session.reused == {"plant": 1, "controller": 1, "observer": 1}
    assert session._units == {}
    assert same_results(tmp_path / "a", tmp_path / "c")


def test_a_scenario_file_is_read_again_when_it_or_an_include_changes(tmp_path, clock_fmu, echo_fmu):
    import os

    base = probe(tmp_path, clock_fmu, echo_fmu, "base")
    top = write_scenario(tmp_path / "top.yaml", "include: base.yaml\nname: top\n")
    with Session() as session:
        first = session.run(top, tmp_path / "a").setup.scenario
        assert session.run(top, tmp_path / "b").setup.scenario is first   # unchanged: not read again
        base.write_text(base.read_text().replace("gain: 3.0", "gain: 5.0"))
        os.utime(base, ns=(base.stat().st_atime_ns, base.stat().st_mtime_ns + 10**9))
        changed = session.run(top, tmp_path / "c").setup.scenario
    assert changed is not first and changed.fmu("echo").start == (("gain", 5.0),)
