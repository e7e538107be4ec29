"""Every user-facing error: one clear line naming FMU, variable, time and status; non-zero exit; results kept."""
from __future__ import annotations

import csv
import json

import pytest

from lpmsm.orchestrator.cli import main
from lpmsm.orchestrator.errors import FmuError, ScenarioError, TimingError
from lpmsm.orchestrator.runner import prepare, run_scenario

from conftest import write_scenario


def probe_scenario(tmp_path, clock_fmu, echo_fmu, *, connections="echo.u: clock.t_end", echo_start="{}",
                   extra="", clock="", name="p.yaml", stop=0.01, master="{order: [clock, echo]}"):
    return write_scenario(tmp_path / name, f"""
        stop_time: {stop}
        master: {master}
        fmus:
          clock: {{fmu: {clock if clock else clock_fmu}, step: 1 ms}}
          echo: {{fmu: {echo_fmu}, step: 1 ms, start: {echo_start}}}
        connections:
          {connections}
        record: {{interval: 1 ms, variables: [clock.t_end, echo.y]}}
        {extra}
        """)


def cli(capsys, *argv):
    code = main(list(map(str, argv)))
    captured = capsys.readouterr()
    return code, captured.out, captured.err


def rows(out_dir):
    with open(out_dir / "signals.csv") as fh:
        return list(csv.reader(fh))


def meta(out_dir):
    return json.loads((out_dir / "run.json").read_text())


# ----------------------------------------------------------------------------- before running
@pytest.mark.parametrize("kwargs, message", [
    (dict(clock="nothere.fmu"), r"fmus\.clock\.fmu: FMU file .*nothere\.fmu not found"),
    (dict(connections="echo.uu: clock.t_end"), r"connections\.echo\.uu: FMU 'echo' \(ProbeEcho\) has no variable 'uu'; did you mean 'u'"),
    (dict(connections="echo.u: clock.t_ned"), r"connections\.echo\.u\.from: FMU 'clock' \(ProbeClock\) has no variable 't_ned'; did you mean 't_end'"),
    (dict(connections="echo.u: clock.u"), r"connections\.echo\.u\.from: clock\.u is an input of 'clock'; a connection must start at an output"),
    (dict(connections="clock.t_end: echo.y"), r"connections\.clock\.t_end: clock\.t_end is an output of 'clock'; a connection must end at an input"),
    (dict(connections="echo.k_in: clock.t_end"), r"connections\.echo\.k_in: type mismatch: clock\.t_end is Real but echo\.k_in is Integer"),
    (dict(connections="echo.s_in: {from: clock.n, gain: 2}"), r"type mismatch: clock\.n is Integer but echo\.s_in is String"),
    (dict(echo_start="{gain: yes}"), r"fmus\.echo\.start\.gain: type mismatch: echo\.gain is Real, expected a number, got True"),
    (dict(echo_start="{y: 1.0}"), r"fmus\.echo\.start\.y: echo\.y is an output of 'echo'; start values can be given only for parameters and inputs"),
    (dict(extra="events: {e: {at: 2 ms, set: echo.fail_at, value: 1.0}}"), r"events\.e\.set: echo\.fail_at is a fixed parameter: it can only be given as a start value"),
    (dict(extra="events: {e: {at: 2 ms, set: echo.u, value: 1.0}}"), r"events\.e\.set: echo\.u is driven by connections\.echo\.u"),
    (dict(extra="events: {e: {at: 20 ms, set: echo.gain, value: 1.0}}"), r"events\.e\.at: event at 0\.02 s is not before stop_time 0\.01 s"),
    (dict(extra="events: {e: {at: 1.5 ms, set: echo.gain, value: 1.0}}"), r"events\.e\.at: time of event e = 0\.0015 s is not a whole number of ticks of the base step 0\.001 s \(1\.5 ticks\)"),
    (dict(extra="metrics: {peak: {signal: echo.k_out}}"), r"metrics\.peak\.signal: echo\.k_out is not recorded; add it to record\.variables"),
    (dict(connections="echo.u: {from: clock.t_end, delay: 0.5 ms}", master="{base_step: 1 ms, order: [clock, echo]}"),
     r"connections\.echo\.u\.delay: delay of echo\.u = 0\.0005 s is not a whole number of ticks of the base step 0\.001 s \(0\.5 ticks\)"),
])
def test_scenario_errors_name_the_key_and_keep_a_run_json(tmp_path, capsys, clock_fmu, echo_fmu, kwargs, message):
    path = probe_scenario(tmp_path, clock_fmu, echo_fmu, **kwargs)
    with pytest.raises(ScenarioError, match=message):
        run_scenario(path, tmp_path / "lib")
    assert meta(tmp_path / "lib")["status"] == "invalid"
    code, out, err = cli(capsys, "run", path, "--out", tmp_path / "cli")
    assert code == 1 and out == ""
    assert err.startswith(f"lpmsm: error: {path}: ") and "Traceback" not in err
    code, _, err = cli(capsys, "check", path)
    assert code == 1 and "lpmsm: error:" in err


def test_timing_only_problems_raise_timing_error(tmp_path, clock_fmu, echo_fmu):
    path = probe_scenario(tmp_path, clock_fmu, echo_fmu, master="{base_step: 0.3 ms, order: [clock, echo]}")
    with pytest.raises(TimingError, match=r"fmus\.clock\.step: step of clock = 0\.001 s is not a whole number of "
                                          r"ticks of the base step 0\.0003 s \(3\.33333333 ticks\)"):
        run_scenario(path, tmp_path / "out")


def test_algebraic_loop_of_pythonfmu_units_is_named(tmp_path, echo_fmu):
    path = write_scenario(tmp_path / "loop.yaml", f"""
        stop_time: 0.01
        fmus:
          e1: {{fmu: {echo_fmu}, step: 1 ms}}
          e2: {{fmu: {echo_fmu}, step: 1 ms}}
        connections: {{e2.u: e1.y, e1.u: e2.y}}
        """)
    with pytest.raises(ScenarioError, match=r"master\.order: algebraic loop among direct-feedthrough FMUs: "
                                            r"e1\.y -> e2\.u -> e2\.y -> e1\.u -> e1\.y; break it"):
        run_scenario(path, tmp_path / "out")
    # a delay on one connection breaks it; the order is derived
    text = path.read_text().replace("e1.u: e2.y", "e1.u: {from: e2.y, delay: 1 ms}")
    path.write_text(text)
    run = run_scenario(path, tmp_path / "out")
    assert run.setup.order_source == "derived" and [n for n, _ in run.setup.plan.steps] == ["e1", "e2"]


# ----------------------------------------------------------------------------- while running
@pytest.mark.parametrize("mode, message", [
    (1, r"^FMU 'echo': variable y is nan \(non-finite\) at t = 0\.006 s \(fmi2GetReal after fmi2DoStep\)$"),
    (4, r"^FMU 'echo': fmi2DoStep returned Discard at t = 0\.005 s; FMU says: \[Error\] step refused on request$"),
    (3, r"^FMU 'echo': fmi2DoStep returned Fatal at t = 0\.005 s; FMU says: .*probe failure requested"),
])
def test_fmu_failures_keep_partial_results(tmp_path, capsys, clock_fmu, echo_fmu, mode, message):
    path = probe_scenario(tmp_path, clock_fmu, echo_fmu, echo_start=f"{{fail_at: 0.005, fail_mode: {mode}}}")
    with pytest.raises(FmuError, match=message) as info:
        run_scenario(path, tmp_path / "lib")
    assert (info.value.unit, info.value.time) == ("echo", 0.006 if mode == 1 else 0.005)
    for out in ("lib", "cli"):
        if out == "cli":
            code, _, err = cli(capsys, "run", path, "--out", tmp_path / out, "--quiet")
            assert code == 1 and err.count("\n") == 1 and "lpmsm: error: FMU 'echo'" in err
        data = rows(tmp_path / out)
        assert data[0] == ["time", "clock.t_end", "echo.y"]
        assert [float(r[0]) for r in data[1:]] == [0.0, 0.001, 0.002, 0.003, 0.004, 0.005]
        info_ = meta(tmp_path / out)
        assert info_["status"] == "incomplete" and "FmuError: FMU 'echo'" in info_["error"]
        assert info_["steps"] == {"clock": 6, "echo": 5} and info_["ticks_done"] == 5
        assert not (tmp_path / out / "metrics.json").exists()


@pytest.mark.parametrize("status, label", [(2, "Discard"), (3, "Error"), (4, "Fatal")])
def test_c_fmu_status_codes(tmp_path, clock_fmu, c_plant_fmu, status, label):
    path = write_scenario(tmp_path / "c.yaml", f"""
        stop_time: 0.01
        fmus:
          plant: {{fmu: {c_plant_fmu}, step: 1 ms, start: {{fail_time: 0.004, fail_status: {status}}}}}
        inputs: {{plant.iq_ref: 1.0, plant.f_load: 0.0}}
        record: {{variables: [plant.x, plant.v]}}
        """)
    with pytest.raises(FmuError, match=rf"^FMU 'plant': fmi2DoStep returned {label} at t = 0\.004 s; "
                                       rf"FMU says: \[{label}\] requested failure at t = 0\.004$"):
        run_scenario(path, tmp_path / "out")
    assert len(rows(tmp_path / "out")) == 1 + 5
    assert meta(tmp_path / "out")["status"] == "incomplete"


def test_c_fmu_without_variable_step_refuses_a_short_last_step(tmp_path, c_plant_fmu):
    path = write_scenario(tmp_path / "c.yaml", f"""
        stop_time: 0.0105
        master: {{base_step: 0.5 ms}}
        fmus: {{plant: {{fmu: {c_plant_fmu}, step: 1 ms}}}}
        """)
    with pytest.raises(TimingError, match=r"stop_time: stop_time = 0\.0105 s is not a whole number of steps of plant "
                                          r"\(0\.001 s\), and plant cannot shorten its last step "
                                          r"\(canHandleVariableCommunicationStepSize is false\)"):
        run_scenario(path, tmp_path / "out")


def test_interrupt_marks_the_run_interrupted(tmp_path, clock_fmu, echo_fmu, monkeypatch):
    from lpmsm.orchestrator import master as master_mod

    path = probe_scenario(tmp_path, clock_fmu, echo_fmu, stop=3.0)

    def interrupted(fraction):
        raise KeyboardInterrupt

    clock = iter(range(0, 10**6, 10))  # wall clock advancing 10 s per reading
    monkeypatch.setattr(master_mod, "_time", type("T", (), {"perf_counter": staticmethod(lambda: next(clock))}))
    with pytest.raises(KeyboardInterrupt):
        run_scenario(path, tmp_path / "out", progress=interrupted)
    info = meta(tmp_path / "out")
    assert info["status"] == "interrupted" and info["error"] is None
    assert info["stop_reason"] == "interrupted at t = 1.024 s"
    assert info["ticks_done"] == 1024 and len(rows(tmp_path / "out")) == 1 + 1025


# ----------------------------------------------------------------------------- capability flags
def _variant(src, dst, old, new):
    """Copy FMU ``src`` to ``dst`` with ``old`` replaced by ``new`` in its modelDescription.xml."""
    import zipfile

    with zipfile.ZipFile(src) as zin, zipfile.ZipFile(dst, "w") as zout:
        for item in zin.infolist():
            data = zin.read(item.filename)
            if item.filename == "modelDescription.xml":
                assert old.encode() in data
                data = data.replace(old.encode(), new.encode())
            zout.writestr(item, data)
    return dst


@pytest.mark.parametrize("old, new, message", [
    ('<CoSimulation modelIdentifier="CMassDamper" canHandleVariableCommunicationStepSize="false"/>',
     '<ModelExchange modelIdentifier="CMassDamper"/>',
     r"has no co-simulation interface \(Model Exchange only\); the master runs co-simulation FMUs"),
    ('fmiVersion="2.0"', 'fmiVersion="1.0"', r"is FMI 1\.0; the master runs FMI 2\.0 and 3\.0"),
    ("<ModelVariables>", "<ModelVariables", r"v\.fmu is not a readable FMU"),
])
def test_unsupported_fmu_kinds(tmp_path, c_plant_fmu, old, new, message):
    from lpmsm.orchestrator.fmu_unit import describe

    with pytest.raises(ScenarioError, match=message):
        describe(_variant(c_plant_fmu, tmp_path / "v.fmu", old, new))


def test_only_once_per_process_refuses_a_second_instance(tmp_path, c_plant_fmu):
    fmu = _variant(c_plant_fmu, tmp_path / "once.fmu", 'canHandleVariableCommunicationStepSize="false"',
                   'canHandleVariableCommunicationStepSize="false" canBeInstantiatedOnlyOncePerProcess="true"')
    path = write_scenario(tmp_path / "twice.yaml", f"""
        stop_time: 0.01
        fmus:
          p1: {{fmu: {fmu}, step: 1 ms}}
          p2: {{fmu: {fmu}, step: 1 ms}}
        """)
    with pytest.raises(ScenarioError, match=r"fmus\.p2\.fmu: once\.fmu can be instantiated only once per process "
                                            r"\(canBeInstantiatedOnlyOncePerProcess\) and is also used by 'p1'"):
        run_scenario(path, tmp_path / "out")


def test_incommensurate_steps_make_a_base_too_fine_to_run(tmp_path, clock_fmu, echo_fmu):
    path = probe_scenario(tmp_path, clock_fmu, echo_fmu, connections="echo.u: clock.t_end")
    path.write_text(path.read_text().replace("step: 1 ms}", "step: 1.009 ms}", 1).replace("stop_time: 0.01", "stop_time: 1.009"))
    path.write_text(path.read_text().replace("step: 1 ms,", "step: 1.013 ms,", 1))
    with pytest.raises(TimingError, match=r"master: the base step 1e-06 s is too fine to run: the schedule repeats only "
                                          r"every \d+ ticks \(limit 1000000\)"):
        run_scenario(path, tmp_path / "out")


# ----------------------------------------------------------------------------- the file that set the key
MISTAKES = {  # name: (YAML setting the mistake, error class, expected problem after "FILE: ")
    "start value": ("fmus: {echo: {start: {gian: 2.0}}}", ScenarioError,
                    "fmus.echo.start.gian: FMU 'echo' (ProbeEcho) has no variable 'gian'; did you mean 'gain'?"),
    "connection": ("connections: {echo.u: clock.t_ned}", ScenarioError,
                   "connections.echo.u.from: FMU 'clock' (ProbeClock) has no variable 't_ned'; did you mean 't_end'?"),
    "input": ("inputs: {echo.uu: 1.0}", ScenarioError,
              "inputs.echo.uu: FMU 'echo' (ProbeEcho) has no variable 'uu'; did you mean 'u'?"),
    "delay": ("master: {base_step: 1 ms}\nconnections: {echo.u: {from: clock.t_end, delay: 0.5 ms}}", TimingError,
              "connections.echo.u.delay: delay of echo.u = 0.0005 s is not a whole number of ticks of the base step "
              "0.001 s (0.5 ticks)"),
}


@pytest.mark.parametrize("where", ["base", "including"])
@pytest.mark.parametrize("mistake", MISTAKES)
def test_a_problem_names_the_file_that_set_the_key(tmp_path, capsys, clock_fmu, echo_fmu, mistake, where):
    # variant.yaml includes base.yaml (a correct scenario) and part.yaml; the mistake is in part.yaml or in variant.yaml
    text, error, problem = MISTAKES[mistake]
    probe_scenario(tmp_path, clock_fmu, echo_fmu, name="base.yaml")
    (tmp_path / "part.yaml").write_text(text + "\n" if where == "base" else "{}\n")
    variant = tmp_path / "variant.yaml"
    variant.write_text("include: [base.yaml, part.yaml]\n" + (text + "\n" if where == "including" else ""))
    named = tmp_path / ("part.yaml" if where == "base" else "variant.yaml")
    with pytest.raises(error) as info:
        prepare(variant)
    assert type(info.value) is error and info.value.problems == (f"{named}: {problem}",)
    code, _, err = cli(capsys, "check", variant)
    assert code == 1 and err == f"lpmsm: error: {named}: {problem}\n"


def test_an_override_of_a_key_set_in_a_base_file_names_the_option(tmp_path, capsys, clock_fmu, echo_fmu):
    probe_scenario(tmp_path, clock_fmu, echo_fmu, name="base.yaml", echo_start="{gian: 2.0}")
    variant = write_scenario(tmp_path / "variant.yaml", "include: base.yaml\n")
    problem = "FMU 'echo' (ProbeEcho) has no variable 'gian'; did you mean 'gain'?"
    with pytest.raises(ScenarioError) as info:
        prepare(variant)
    assert info.value.problems == (f"{tmp_path / 'base.yaml'}: fmus.echo.start.gian: {problem}",)
    code, _, err = cli(capsys, "check", variant, "--set", "echo.gian=3")
    assert code == 1 and err == f"lpmsm: error: {variant}: --set echo.gian: {problem}\n"
