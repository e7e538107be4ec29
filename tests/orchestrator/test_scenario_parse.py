"""YAML scenario parsing: every key checked, all problems reported with file and key path, includes."""
from __future__ import annotations

from fractions import Fraction

import pytest
import yaml

from lpmsm.orchestrator.errors import ScenarioError
from lpmsm.orchestrator.scenario import Constant, CsvSignal, Ramp, Sine, Step, Table, VarRef
from lpmsm.orchestrator.scenario_files import merge
from lpmsm.orchestrator.scenario_parse import load_scenario, parse_scenario

from conftest import write_scenario

MINIMAL = {
    "stop_time": 0.01,
    "fmus": {"a": {"fmu": "a.fmu", "step": "1 ms"}, "b": {"fmu": "b.fmu", "step": "1/30000"}},
}


def with_(**changes):
    return merge(MINIMAL, changes)


def test_full_example(tmp_path):
    (tmp_path / "cmd.csv").write_text("time,x\n0,0\n0.1,1e-3\n")
    path = write_scenario(tmp_path / "s.yaml", """
        name: demo
        description: every section
        stop_time: 300 ms
        master: {algorithm: gauss-seidel, order: [b, a], base_step: 1/30000}
        fmus:
          a: {fmu: a.fmu, step: 1 kHz, start: {M: 4.55, quantize: true, mode: fast}}
          b: {fmu: plant, step: 30 kHz}
        connections:
          a.x: b.x
          b.iq_ref: {from: a.iq_c, delay: 2 ms, gain: 2, offset: -0.5}
        inputs:
          a.c0: 1.5
          a.c1: {kind: step, at: 10 ms, before: 0, after: 1e-3}
          a.c2: {kind: ramp, start: 0.1, slope: 2, initial: 1, stop: 0.2}
          a.c3: {kind: sine, amplitude: 1e-3, frequency: 10 Hz, phase: 0.5, offset: 1, start: 0.01}
          a.c4: {kind: table, points: [[0, 0], [0.1, 1]], interpolation: hold}
          a.c5: {kind: csv, file: cmd.csv, column: x}
        events:
          mass: {at: 0.1, set: b.M, value: 13.65}
        record: {interval: 1 ms, variables: [b.x, a.iq_c]}
        metrics:
          rise_time_90: {signal: b.x, target: 1e-3, unit: m}
          e2: {kind: tracking_error_2norm, signal: a.e_x, start: 0.0, stop: 0.3}
        """)
    s = load_scenario(path)
    assert s.name == "demo" and s.stop_time == Fraction(3, 10)
    assert s.master.order == ("b", "a") and s.master.base_step == Fraction(1, 30000)
    a, b = s.fmus
    assert a.path == tmp_path / "a.fmu" and not a.builtin and a.step == Fraction(1, 1000)
    assert dict(a.start) == {"M": 4.55, "quantize": True, "mode": "fast"}
    assert b.builtin and b.source == "plant" and b.step == Fraction(1, 30000)
    c = {str(c.dst): c for c in s.connections}
    assert c["b.iq_ref"].src == VarRef(unit="a", var="iq_c")
    assert (c["b.iq_ref"].delay, c["b.iq_ref"].gain, c["b.iq_ref"].offset) == (Fraction(1, 500), 2.0, -0.5)
    sig = {str(i.dst): i.signal for i in s.inputs}
    assert sig["a.c0"] == Constant(value=1.5)
    assert sig["a.c1"] == Step(at=0.01, before=0.0, after=1e-3)
    assert sig["a.c2"] == Ramp(start=0.1, slope=2.0, initial=1.0, stop=0.2)
    assert sig["a.c3"] == Sine(amplitude=1e-3, frequency=10.0, phase=0.5, offset=1.0, start=0.01)
    assert sig["a.c4"] == Table(times=(0.0, 0.1), values=(0.0, 1.0), interpolation="hold")
    assert sig["a.c5"] == CsvSignal(path=tmp_path / "cmd.csv", column="x", time_column="time")
    (e,) = s.events
    assert (e.at, str(e.target), e.value) == (Fraction(1, 10), "b.M", 13.65)
    assert s.record.interval == Fraction(1, 1000) and [str(v) for v in s.record.variables] == ["b.x", "a.iq_c"]
    m = {m.label: m for m in s.metrics}
    assert m["rise_time_90"].kind == "rise_time_90" and m["rise_time_90"].unit == "m"
    assert (m["e2"].kind, m["e2"].stop) == ("tracking_error_2norm", 0.3)


@pytest.mark.parametrize("changes, message", [
    ({"stop_tme": 1}, r"stop_tme: unknown key; did you mean 'stop_time'\?"),
    ({"master": {"algorithm": "gauss_seidel"}}, r"master\.algorithm: expected one of gauss-seidel, jacobi, got str 'gauss_seidel'; did you mean 'gauss-seidel'"),
    ({"master": {"order": ["a"]}}, r"master\.order: must list every FMU once; missing b"),
    ({"master": {"order": ["a", "b", "c"]}}, r"master\.order: no FMU named 'c'"),
    ({"master": {"algorithm": "jacobi", "order": ["a", "b"]}}, r"master\.order: jacobi steps all due FMUs from the same values"),
    ({"fmus": {"a": {"fmu": "a.fmu", "stepp": 1}}}, r"fmus\.a\.stepp: unknown key; did you mean 'step'\?"),
    ({"fmus": {"a": {"step": None}}}, r"fmus\.a\.step: required key is missing"),
    ({"fmus": {"a": {"fmu": "plnat", "step": 1}}}, r"fmus\.a\.fmu: 'plnat' is neither a built-in FMU .* nor an \.fmu file path; did you mean 'plant', 'plant3', 'dq_plant'\?"),
    ({"fmus": {"a": {"fmu": "a.fmu", "step": "fast"}}}, r"fmus\.a\.step: cannot read 'fast' as a duration"),
    ({"fmus": {"a": {"fmu": "a.fmu", "step": 1, "start": {"M": [1]}}}}, r"fmus\.a\.start\.M: expected a number, boolean or string, got list"),
    ({"connections": {"b.u": "a"}}, r"connections\.b\.u\.from: expected FMU\.VARIABLE such as 'plant\.x', got str 'a'"),
    ({"connections": {"b.u": {"from": "c.y"}}}, r"connections\.b\.u\.from: no FMU named 'c'"),
    ({"connections": {"b.u": {"from": "a.y", "dealy": 1}}}, r"connections\.b\.u\.dealy: unknown key; did you mean 'delay'\?"),
    ({"connections": {"b.u": {"from": "a.y", "delay": -1}}}, r"connections\.b\.u\.delay: expected a non-negative duration"),
    ({"connections": {"b.u": {"from": "a.y", "gain": "two"}}}, r"connections\.b\.u\.gain: expected a number, got str 'two'"),
    ({"connections": {"b.u": "a.y"}, "inputs": {"b.u": 1.0}}, r"inputs\.b\.u: input b\.u is already driven by connections\.b\.u"),
    ({"inputs": {"a.u": {"kind": "stepp", "after": 1}}}, r"inputs\.a\.u\.kind: expected one of constant, step, ramp, sine, table, csv, got str 'stepp'; did you mean 'step'\?"),
    ({"inputs": {"a.u": {"kind": "step"}}}, r"inputs\.a\.u\.after: required key is missing"),
    ({"inputs": {"a.u": {"kind": "sine", "amplitude": 1, "frequency": 10, "phse": 0}}}, r"inputs\.a\.u\.phse: unknown key; did you mean 'phase'\?"),
    ({"inputs": {"a.u": {"kind": "table", "points": [[0, 1], [0, 2]]}}}, r"inputs\.a\.u\.points: the times must increase strictly"),
    ({"inputs": {"a.u": {"kind": "csv", "file": "missing.csv", "column": "x"}}}, r"inputs\.a\.u\.file: CSV file .*missing\.csv not found"),
    ({"events": {"e": {"at": 0.1, "set": "a.M"}}}, r"events\.e\.value: required key is missing"),
    ({"events": {"e": {"at": "soon", "set": "a.M", "value": 1}}}, r"events\.e\.at: cannot read 'soon' as a duration"),
    ({"record": {"interval": "1 ms", "variables": ["a.x", "a.x"]}}, r"record\.variables: listed more than once: a\.x"),
    ({"record": {"variables": ["ax"]}}, r"record\.variables: expected FMU\.VARIABLE"),
    ({"metrics": {"rise_time": {"signal": "a.x"}}}, r"metrics\.rise_time: unknown metric 'rise_time'; did you mean 'rise_time_90'"),
    ({"metrics": {"p": {"kind": "peak", "sgnal": "a.x"}}}, r"metrics\.p\.sgnal: unknown key; did you mean 'signal'\?"),
])
def test_problem_messages(tmp_path, changes, message):
    with pytest.raises(ScenarioError, match=message) as info:
        parse_scenario(with_(**changes), source=tmp_path / "s.yaml")
    assert all(line.startswith(f"{tmp_path / 's.yaml'}: ") for line in info.value.problems)


def test_all_problems_are_collected(tmp_path):
    data = with_(stop_tme=1, master={"algorithm": "x"}, inputs={"a.u": {"kind": "step"}})
    with pytest.raises(ScenarioError) as info:
        parse_scenario(data, source=tmp_path / "s.yaml")
    keys = [line.split(": ")[1] for line in info.value.problems]
    assert keys == ["stop_tme", "master.algorithm", "inputs.a.u.after"]
    assert str(info.value).count("\n") == 2


def test_missing_required_top_keys(tmp_path):
    with pytest.raises(ScenarioError, match=r"stop_time: required key is missing") as info:
        parse_scenario({"name": "x"}, source=tmp_path / "s.yaml")
    assert any("fmus: required key is missing" in p for p in info.value.problems)


@pytest.mark.parametrize("text, message", [
    ("a: [1, 2", r"s\.yaml: invalid YAML at line 1, column 9: expected ','"),
    ("- 1\n- 2\n", r"s\.yaml: \(top level\): expected a mapping of scenario keys, got list"),
    ("include: nothere.yaml\nstop_time: 1\n", r"s\.yaml: include: included scenario .*nothere\.yaml not found"),
])
def test_file_level_errors(tmp_path, text, message):
    (tmp_path / "s.yaml").write_text(text)
    with pytest.raises(ScenarioError, match=message):
        load_scenario(tmp_path / "s.yaml")


def test_missing_file(tmp_path):
    with pytest.raises(ScenarioError, match=r"nope\.yaml: scenario file not found"):
        load_scenario(tmp_path / "nope.yaml")


def test_circular_include(tmp_path):
    (tmp_path / "a.yaml").write_text("include: b.yaml\n")
    (tmp_path / "b.yaml").write_text("include: a.yaml\n")
    with pytest.raises(ScenarioError, match=r"include: circular include a\.yaml -> b\.yaml -> a\.yaml"):
        load_scenario(tmp_path / "a.yaml")


def test_include_deep_merge_replace_and_delete(tmp_path):
    write_scenario(tmp_path / "base.yaml", """
        name: base
        stop_time: 0.1
        fmus:
          a: {fmu: a.fmu, step: 1 ms, start: {M: 1.0, D: 2.0}}
          b: {fmu: b.fmu, step: 1 ms}
        connections:
          b.u: a.y
          a.u: b.y
        record: {variables: [a.y, b.y]}
        events:
          load: {at: 0.05, set: a.f, value: 1.0}
        """)
    write_scenario(tmp_path / "variant.yaml", """
        include: base.yaml
        name: variant
        fmus:
          a: {start: {M: 3.0}}
        connections:
          b.u: {from: a.y, delay: 2 ms}
          a.u: null
        record: {variables: [a.y]}
        events: {load: {value: 5.316}}
        """)
    s = load_scenario(tmp_path / "variant.yaml")
    assert s.name == "variant"
    assert dict(s.fmu("a").start) == {"M": 3.0, "D": 2.0}                 # mappings merge
    assert [(str(c.dst), c.delay) for c in s.connections] == [("b.u", Fraction(1, 500))]  # null deletes
    assert [str(v) for v in s.record.variables] == ["a.y"]                # lists replace
    assert s.events[0].value == 5.316 and s.events[0].at == Fraction(1, 20)
    assert s.fmu("a").path == tmp_path / "a.fmu"                          # paths relative to the file
    assert s.resolved["connections"] == {"b.u": {"from": "a.y", "delay": "2 ms"}}


def test_problem_in_an_included_file_names_that_file(tmp_path):
    write_scenario(tmp_path / "base.yaml", """
        stop_time: 0.1
        fmus: {a: {fmu: a.fmu, step: 1 ms, stpe: 2}}
        """)
    write_scenario(tmp_path / "variant.yaml", "include: base.yaml\nname: v\nmaster: {algoritm: jacobi}\n")
    with pytest.raises(ScenarioError) as info:
        load_scenario(tmp_path / "variant.yaml")
    assert info.value.problems == (
        f"{tmp_path / 'base.yaml'}: fmus.a.stpe: unknown key; did you mean 'step'? (allowed: fmu, step, start)",
        f"{tmp_path / 'variant.yaml'}: master.algoritm: unknown key; did you mean 'algorithm'? (allowed: algorithm, order, base_step)",
    )


@pytest.mark.parametrize("override, message", [
    ("plant.M", r"--set plant\.M: expected FMU\.VARIABLE=VALUE"),
    ("c.M=1", r"--set c\.M=1: no FMU named 'c' in the scenario"),
    ("a.M=[1]", r"--set a\.M=\[1\]: expected a number, boolean or string value"),
])
def test_override_errors(tmp_path, override, message):
    with pytest.raises(ScenarioError, match=message):
        parse_scenario(MINIMAL, source=tmp_path / "s.yaml", overrides=[override])


def test_overrides_set_start_values(tmp_path):
    s = parse_scenario(MINIMAL, source=tmp_path / "s.yaml", overrides=["a.M=13.65", "b.quantize=true", "b.mode=x"])
    assert dict(s.fmu("a").start) == {"M": 13.65}
    assert dict(s.fmu("b").start) == {"quantize": True, "mode": "x"}


def test_exponent_numbers_without_a_dot_are_floats(tmp_path):
    # YAML 1.1 (PyYAML) would read 2e-4 as a string; users write it as a number.
    s = parse_scenario(MINIMAL, source=tmp_path / "s.yaml", overrides=["a.tau=2e-4", "a.big=1E3", "b.mode=2e-3 s"])
    assert dict(s.fmu("a").start) == {"tau": 2e-4, "big": 1000.0}
    assert dict(s.fmu("b").start) == {"mode": "2e-3 s"}
    path = write_scenario(tmp_path / "t.yaml", """
stop_time: 0.01
fmus:
  a: {fmu: a.fmu, step: 1 ms, start: {tau: 2e-4}}
""")
    assert dict(load_scenario(path).fmu("a").start) == {"tau": 2e-4}


def test_shipped_scenarios_parse():
    from conftest import SCENARIOS

    for path in sorted(SCENARIOS.glob("*.yaml")):
        s = load_scenario(path)
        assert yaml.safe_load(path.read_text()) is not None and s.fmus


def test_the_documented_example_parses(tmp_path):
    from conftest import REPO

    text = (REPO / "docs" / "scenarios.md").read_text()
    example = text.split("```yaml\n", 1)[1].split("```", 1)[0]
    data = yaml.safe_load(example)
    data.pop("include")
    s = parse_scenario(data, source=tmp_path / "demo.yaml")
    assert [f.name for f in s.fmus] == ["plant", "controller", "observer"]
    assert {str(c.dst): c.delay for c in s.connections}["plant.iq_ref"] == Fraction(1, 500)


def test_a_name_only_inherited_from_an_include_is_not_the_variants(tmp_path):
    """A two-line variant of a case gets its own results folder (its file stem), not the case's name."""
    from lpmsm.orchestrator.plugins import find_scenario
    from lpmsm.orchestrator.scenario_parse import load_scenario

    case = find_scenario("fig7d-proposed")
    variant = tmp_path / "fig7d-heavier.yaml"
    variant.write_text(f"include: {case}\nfmus: {{plant: {{start: {{M: 20.0}}}}}}\n")
    scn = load_scenario(variant)
    assert scn.name == "fig7d-heavier" and scn.resolved["name"] == "fig7d-heavier"
    named = tmp_path / "named.yaml"
    named.write_text(f"include: {case}\nname: my-run\n")
    assert load_scenario(named).name == "my-run"
    assert load_scenario(case).name == "fig7d-proposed"  # a case that names itself keeps its name
