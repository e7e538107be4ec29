"""SSP 1.0 packages: ``lpmsm export-ssp``, ``lpmsm run/check system.ssp`` (docs/ssp.md).

- every shipped scenario exports to a package whose SSD and SSV files validate against the SSP 1.0
  schemas (``ssp_schema/``, see its README for where they come from);
- fmpy's SSP reader reads the Fig. 7d package; libcosim runs it and matches our Jacobi run of the
  same package;
- export -> ``lpmsm run system.ssp`` gives byte-identical ``signals.csv`` and ``metrics.json``, with
  a dead time, with gain and offset, and for a package without our annotation plus a YAML overlay;
- a package that cannot be read is one line naming it and what is wrong.
"""
from __future__ import annotations

import io
import re
import zipfile
from pathlib import Path
from xml.etree import ElementTree as ET

import pytest
import yaml

from lpmsm.orchestrator.cli import main
from lpmsm.orchestrator.errors import ScenarioError
from lpmsm.orchestrator.plugins import find_scenario, scenario_names
from lpmsm.orchestrator.results import load_result
from lpmsm.orchestrator.runner import prepare, run_scenario
from lpmsm.orchestrator.scenario_files import load_merged
from lpmsm.orchestrator.ssp_export import ANNOTATION_TYPE, NS, SSD_NAME, export_ssp
from lpmsm.orchestrator.ssp_import import load_ssp

from conftest import write_scenario

SCHEMA = Path(__file__).resolve().parent / "ssp_schema"


@pytest.fixture(scope="module")
def schemas():
    etree = pytest.importorskip("lxml.etree")
    return {name: etree.XMLSchema(etree.parse(str(SCHEMA / f"SystemStructure{name}.xsd")))
            for name in ("Description", "ParameterValues")}


@pytest.fixture(scope="module")
def fig7d_ssp(tmp_path_factory, fmu_dir) -> Path:
    out = tmp_path_factory.mktemp("ssp") / "fig7d.ssp"
    export_ssp("fig7d-proposed", out, fmu_dir=fmu_dir)
    return out


def _validate(schema, data: bytes, what: str) -> None:
    from lxml import etree

    doc = etree.fromstring(data)
    assert schema.validate(doc), f"{what}: " + "; ".join(f"line {e.line}: {e.message}" for e in schema.error_log)


def test_every_shipped_scenario_exports_to_a_package_the_ssp_schema_accepts(tmp_path, fmu_dir, schemas):
    names = scenario_names()
    assert len(names) > 20
    described: dict = {}
    for name in names:
        out = tmp_path / f"{name}.ssp"
        done = export_ssp(name, out, fmu_dir=fmu_dir)
        scn = prepare(name, fmu_dir=fmu_dir, described=described).scenario
        with zipfile.ZipFile(out) as zf:
            files = set(zf.namelist())
            ssd = zf.read(SSD_NAME)
            _validate(schemas["Description"], ssd, f"{name}: {SSD_NAME}")
            for ssv in sorted(f for f in files if f.endswith(".ssv")):
                _validate(schemas["ParameterValues"], zf.read(ssv), f"{name}: {ssv}")
        root = ET.fromstring(ssd)
        comps = root.findall("ssd:System/ssd:Elements/ssd:Component", NS)
        assert [c.get("name") for c in comps] == [f.name for f in scn.fmus]
        assert all(c.get("source") in files and c.get("type") == "application/x-fmu-sharedlibrary" for c in comps)
        assert len(root.findall("ssd:System/ssd:Connections/ssd:Connection", NS)) == len(scn.connections)
        assert done.parameters == sum(len(f.start) for f in scn.fmus)
        assert any(line.startswith("communication steps: ") for line in done.ignored)
        assert [a.get("type") for a in root.findall("ssd:Annotations/ssc:Annotation", NS)] == [ANNOTATION_TYPE]
        assert any(c.delay for c in scn.connections) == any(x.startswith("connection dead times: ") for x in done.ignored)


def test_fmpy_reads_the_fig7d_package(fig7d_ssp):
    from fmpy.ssp.ssd import read_ssd

    ssd = read_ssd(str(fig7d_ssp), validate=True)  # fmpy validates against its own copy of the SSP 1.0 schema
    comps = {c.name: c for c in ssd.system.elements}
    assert {n: c.source for n, c in comps.items()} == {
        "plant": "resources/LpmsmPlant.fmu", "controller": "resources/TwoDofController.fmu",
        "observer": "resources/DisturbanceObserver.fmu", "identifier": "resources/ParameterIdentifier.fmu"}
    links = {(c.startElement, c.startConnector, c.endElement, c.endConnector) for c in ssd.system.connections}
    assert ("observer", "iq_ref", "plant", "iq_ref") in links and len(links) == 11
    values = {p.name: (p.type, p.value) for b in comps["plant"].parameterBindings
              for s in b.parameterValues for p in s.parameters}
    assert values == {"M": ("Real", "13.65")}
    kinds = {c.name: c.kind for c in comps["plant"].connectors}
    assert kinds["iq_ref"] == "input" and kinds["x"] == "output" and kinds["M"] == "parameter"


def test_libcosim_runs_the_fig7d_package_as_our_jacobi_run(fig7d_ssp, tmp_path, fmu_dir):
    """libcosim's fixed-step algorithm reads every FMU's outputs of the previous step: our Jacobi.

    libcosim has no signal generator and ignores our annotation: the external inputs of Fig. 7d (a step
    at t = 0 from 0 to 1 mm, so constant 1 mm at every step, and f_load = 0) are applied as
    paper/bench.py applies them, initial values plus an override manipulator. Tolerance: the bench's,
    1e-12 m on plant.x (1e-9 of the step)."""
    from lpmsm.paper.bench import LIBCOSIM_TOLERANCE, _libcosim_samples, libcosim_unavailable

    skip = libcosim_unavailable()
    if skip:
        pytest.skip(skip)
    from libcosimpy.CosimEnums import CosimVariableType
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimManipulator import CosimManipulator
    from libcosimpy.CosimObserver import CosimObserver

    overlay = write_scenario(tmp_path / "jacobi.yaml", "master: {algorithm: jacobi, order: null}\n")
    ours = prepare(load_ssp(fig7d_ssp, overlay=overlay, fmu_dir=fmu_dir))
    plan = ours.plan
    assert plan.algorithm == "jacobi" and not plan.actions and all(not link.delay for link in plan.links)
    run = run_scenario(ours.scenario, tmp_path / "jacobi")
    xs_ours = load_result(run.out_dir)["plant.x"].tolist()

    log_output_level(CosimLogLevel.ERROR)
    execution = CosimExecution.from_ssp_file(str(fig7d_ssp))  # steps from the osp:StepSizeHint annotations
    index = {s.name.decode(): s.index for s in execution.slave_infos()}
    assert set(index) == {"plant", "controller", "observer", "identifier"}

    def vr(unit, var):
        return ours.infos[unit].variables[var].vr

    override = CosimManipulator.create_override()
    assert execution.add_manipulator(override)
    for drive in plan.drives:
        value = float(drive.fn(0.0))
        assert all(drive.fn(k * float(plan.base)) == value for k in range(plan.stop))  # constant from t = 0
        assert execution.real_initial_value(index[drive.dst_unit], vr(drive.dst_unit, drive.dst_var), value)
        assert override.slave_real_values(index[drive.dst_unit], [vr(drive.dst_unit, drive.dst_var)], [value])
    observer = CosimObserver.create_time_series(plan.stop + 16)
    assert execution.add_observer(observer)
    assert observer.start_time_series(index["plant"], vr("plant", "x"), CosimVariableType.REAL)
    base_ns = int(plan.base * 10**9)
    assert execution.simulate_until(plan.stop * base_ns)
    xs_cosim = _libcosim_samples(observer, index["plant"], vr("plant", "x"), plan.stop, base_ns)
    assert len(xs_cosim) == len(xs_ours) == plan.stop + 1
    worst = max(abs(a - b) for a, b in zip(xs_cosim, xs_ours))
    print(f"max |x_libcosim - x_jacobi| = {worst:.3g} m over {len(xs_ours)} samples")
    assert worst <= LIBCOSIM_TOLERANCE, f"max |x_libcosim - x_jacobi| = {worst:.3g} m"
    assert max(xs_ours) > 0.9e-3  # the step response happened


def _same_results(a: Path, b: Path) -> None:
    for name in ("signals.csv", "metrics.json"):
        assert (a / name).read_bytes() == (b / name).read_bytes(), name


@pytest.mark.parametrize("name", ["fig7d-proposed", "fig3a-deadtime-2ms"])
def test_round_trip_through_ssp_gives_the_same_results(name, tmp_path, fmu_dir, capsys):
    ssp = tmp_path / f"{name}.ssp"
    assert main(["export-ssp", name, "-o", str(ssp), "--fmu-dir", str(fmu_dir)]) == 0
    printed = capsys.readouterr().out
    assert ("connection dead times: plant.iq_ref <- observer.iq_ref 0.002 s" in printed) == ("deadtime" in name)
    assert main(["run", str(ssp), "--out", str(tmp_path / "ssp"), "--fmu-dir", str(fmu_dir), "--quiet"]) == 0
    run_scenario(name, tmp_path / "yaml", fmu_dir=fmu_dir)
    _same_results(tmp_path / "ssp", tmp_path / "yaml")
    assert main(["check", str(ssp), "--fmu-dir", str(fmu_dir)]) == 0
    assert f"{ssp}: ok ({name})" in capsys.readouterr().out


def test_round_trip_with_gain_offset_dead_time_csv_input_and_event(tmp_path, clock_fmu, echo_fmu, schemas):
    (tmp_path / "u.csv").write_text("time,u\n0,0\n0.01,1\n0.02,3\n", encoding="utf-8")
    yaml_file = write_scenario(tmp_path / "s.yaml", f"""
        name: gain-offset
        stop_time: 0.02
        master: {{order: [clock, echo]}}
        fmus:
          clock: {{fmu: {clock_fmu}, step: 1 ms}}
          echo: {{fmu: {echo_fmu}, step: 2 ms, start: {{gain: 2, k_in: 3, b_in: true, s_in: "a <b> & c"}}}}
        connections:
          echo.u: {{from: clock.t_end, delay: 4 ms, gain: 1000, offset: 0.25}}
        inputs:
          clock.u: {{kind: csv, file: u.csv, column: u}}
        events:
          gain_up: {{at: 0.01, set: echo.gain, value: 3.0}}
        record: {{interval: 1 ms, variables: [clock.t_end, clock.u, echo.y]}}
        metrics:
          final: {{signal: echo.y}}
        """)
    ssp = tmp_path / "s.ssp"
    done = export_ssp(yaml_file, ssp)
    assert "events: gain_up (set echo.gain at 0.01 s)" in done.ignored
    with zipfile.ZipFile(ssp) as zf:
        link = ET.fromstring(zf.read(SSD_NAME)).find("ssd:System/ssd:Connections/ssd:Connection", NS)
        assert zf.read("resources/clock.u.csv") == (tmp_path / "u.csv").read_bytes()
        _validate(schemas["ParameterValues"], zf.read("resources/echo.ssv"), "echo.ssv")
    assert link.find("ssc:LinearTransformation", NS).attrib == {"factor": "1000.0", "offset": "0.25"}
    (tmp_path / "u.csv").unlink()  # the package's copy is used
    run_scenario(load_ssp(ssp, work_dir=tmp_path / "work"), tmp_path / "ssp")
    (tmp_path / "u.csv").write_text("time,u\n0,0\n0.01,1\n0.02,3\n", encoding="utf-8")
    run_scenario(yaml_file, tmp_path / "yaml")
    _same_results(tmp_path / "ssp", tmp_path / "yaml")
    assert (tmp_path / "work" / "resources" / clock_fmu.name).is_file()


def _without_our_annotations(ssp: Path, out: Path) -> Path:
    """``ssp`` as another tool would write it: no org.lpmsm-cosim nor com.opensimulationplatform annotation."""
    with zipfile.ZipFile(ssp) as zf, zipfile.ZipFile(out, "w") as zo:
        for name in zf.namelist():
            data = zf.read(name)
            if name == SSD_NAME:
                root = ET.fromstring(data)
                for parent in root.iter():
                    for ann in parent.findall("ssd:Annotations", NS):
                        parent.remove(ann)
                data = ET.tostring(root, xml_declaration=True, encoding="UTF-8")
            zo.writestr(name, data)
    return out


def test_a_package_without_our_annotation_runs_with_a_yaml_overlay(fig7d_ssp, tmp_path, fmu_dir):
    foreign = _without_our_annotations(fig7d_ssp, tmp_path / "foreign.ssp")
    with pytest.raises(ScenarioError, match=r"foreign\.ssp: fmus\.plant\.step: required key is missing"):
        load_ssp(foreign, fmu_dir=fmu_dir)
    data, _ = load_merged(find_scenario("fig7d-proposed"))
    overlay = {"name": "fig7d-proposed", "stop_time": data["stop_time"], "master": data["master"],
               "fmus": {n: {"step": f["step"]} for n, f in data["fmus"].items()},
               "inputs": data["inputs"], "record": data["record"], "metrics": data["metrics"]}
    (tmp_path / "overlay.yaml").write_text(yaml.safe_dump(overlay, sort_keys=False), encoding="utf-8")
    assert main(["run", str(foreign), "--scenario", str(tmp_path / "overlay.yaml"), "--out", str(tmp_path / "ssp"),
                 "--fmu-dir", str(fmu_dir), "--quiet"]) == 0
    run_scenario("fig7d-proposed", tmp_path / "yaml", fmu_dir=fmu_dir)
    _same_results(tmp_path / "ssp", tmp_path / "yaml")


def _ssd(body: str, *, experiment: str = '<ssd:DefaultExperiment startTime="0" stopTime="0.01"/>') -> str:
    return (f'<?xml version="1.0"?><ssd:SystemStructureDescription xmlns:ssd="{NS["ssd"]}" xmlns:ssc="{NS["ssc"]}" '
            f'xmlns:ssv="{NS["ssv"]}" version="1.0" name="t"><ssd:System name="t"><ssd:Elements>{body}'
            f'</ssd:Elements></ssd:System>{experiment}</ssd:SystemStructureDescription>')


_COMPONENT = '<ssd:Component name="clock" source="resources/ProbeClock.fmu"/>'


@pytest.mark.parametrize("files, expected", [
    (None, r"not an SSP package: not a readable zip file"),
    ({"other.xml": "<a/>"}, r"not an SSP package: no SystemStructure.ssd at its top level \(1 file: 'other.xml'\)"),
    ({SSD_NAME: "<ssd:Sys"}, r"SystemStructure.ssd: invalid XML"),
    ({SSD_NAME: "<a/>"}, r"expected an SSP 1.0 ssd:SystemStructureDescription"),
    ({SSD_NAME: _ssd('<ssd:Component name="p" source="http://example.com/p.fmu"/>')},
     r"component 'p': unknown component source 'http://example.com/p.fmu'"),
    ({SSD_NAME: _ssd('<ssd:Component name="p" source="resources/missing.fmu"/>')},
     r"component 'p': unknown component source 'resources/missing.fmu'"),
    ({SSD_NAME: _ssd('<ssd:Component name="p" type="application/x-ssp-package" source="a.ssp"/>')},
     r"component 'p': type 'application/x-ssp-package' is not an FMU"),
    ({SSD_NAME: _ssd('<ssd:System name="sub"/>')}, r"System 'sub': nested systems .* are not supported"),
    ({SSD_NAME: _ssd(_COMPONENT, experiment='<ssd:DefaultExperiment startTime="1"/>')},
     r"DefaultExperiment startTime 1: runs start at 0"),
    ({SSD_NAME: _ssd(_COMPONENT.replace("/>", '><ssd:ParameterBindings><ssd:ParameterBinding source="p.ssv"/>'
                                              '</ssd:ParameterBindings></ssd:Component>'))},
     r"component 'clock': parameter binding source 'p.ssv' is not a file in the package"),
])
def test_a_package_that_cannot_be_read_is_one_line(files, expected, tmp_path, clock_fmu, capsys):
    ssp = tmp_path / "bad.ssp"
    if files is None:
        ssp.write_text("not a zip", encoding="utf-8")
    else:
        buf = io.BytesIO()
        with zipfile.ZipFile(buf, "w") as zf:
            for name, text in files.items():
                zf.writestr(name, text)
            if SSD_NAME in files:
                zf.write(clock_fmu, "resources/ProbeClock.fmu")
        ssp.write_bytes(buf.getvalue())
    assert main(["check", str(ssp)]) == 1
    err = capsys.readouterr().err
    assert len(err.splitlines()) == 1 and "Traceback" not in err, err
    assert err.startswith(f"lpmsm: error: {ssp}: ")
    assert re.search(expected, err), err


def test_an_overlay_needs_a_package(tmp_path, capsys):
    with pytest.raises(SystemExit, match="--scenario OVERLAY applies to an SSP package"):
        main(["run", "fig7d-proposed", "--scenario", str(tmp_path / "o.yaml")])


def test_a_plant_with_declared_units_gets_ssd_units(tmp_path, c_plant_fmu, fmu_dir, schemas):
    """The C plant declares units (A, N, m/s, N/A, ...): its connectors carry them and ssd:Units defines each; the
    package validates, runs, and gives the YAML's results."""
    yaml_file = write_scenario(tmp_path / "c.yaml", f"""
        include: {find_scenario("fig3a-nominal-step")}
        name: fig3a-c-plant
        stop_time: 0.05
        fmus:
          plant: {{fmu: {c_plant_fmu}}}
        """)
    ssp = tmp_path / "c.ssp"
    export_ssp(yaml_file, ssp, fmu_dir=fmu_dir)
    with zipfile.ZipFile(ssp) as zf:
        ssd = zf.read(SSD_NAME)
    _validate(schemas["Description"], ssd, SSD_NAME)
    root = ET.fromstring(ssd)
    units = {u.get("name"): u.find("ssc:BaseUnit", NS).attrib for u in root.findall("ssd:Units/ssc:Unit", NS)}
    assert {n: units[n] for n in ("A", "N", "m/s", "N/A")} == {
        "A": {"A": "1"}, "N": {"kg": "1", "m": "1", "s": "-2"}, "m/s": {"m": "1", "s": "-1"},
        "N/A": {"kg": "1", "m": "1", "s": "-2", "A": "-1"}}
    plant = root.find("ssd:System/ssd:Elements/ssd:Component[@name='plant']", NS)
    assert plant.find("ssd:Connectors/ssd:Connector[@name='v']/ssc:Real", NS).get("unit") == "m/s"
    run_scenario(load_ssp(ssp, fmu_dir=fmu_dir), tmp_path / "ssp")
    run_scenario(yaml_file, tmp_path / "yaml", fmu_dir=fmu_dir)
    _same_results(tmp_path / "ssp", tmp_path / "yaml")


@pytest.mark.parametrize("unit, expected", [
    ("m/s2", ({"m": 1, "s": -2}, 1.0)),
    ("N.m", ({"kg": 1, "m": 2, "s": -2}, 1.0)),
    ("kg.m2", ({"kg": 1, "m": 2}, 1.0)),
    ("mm", ({"m": 1}, 1e-3)),
    ("1/s", ({"s": -1}, 1.0)),
    ("V/A", ({"kg": 1, "m": 2, "s": -3, "A": -2}, 1.0)),
    ("V/(m/s)", None),
    ("furlong", None),
])
def test_unit_exponents(unit, expected):
    from lpmsm.orchestrator.ssp_export import unit_exponents

    assert unit_exponents(unit) == expected
