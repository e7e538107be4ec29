"""The FMI 3.0 builds (plant3, controller3, observer3, identifier3, pythonfmu3): valid, declared as the FMI 2.0 FMUs are,
and every paper case run on them bit-identical to the same case on the FMI 2.0 FMUs; their binary is
pythonfmu3's with the use after free at exit corrected (lpmsm.fmus.pythonfmu_patch).

The 27 cases of :data:`lpmsm.paper.cases.CASES` on the paper's plant run in one :class:`~lpmsm.orchestrator.runner.Session`:
first all on the FMI 2.0 FMUs (the reference), then all on the FMI 3.0 FMUs, through a two-line variant
scenario that includes the case and sets ``fmus.<instance>.fmu``.  The first FMI 3.0 case runs on fresh
instances, every later one on instances reset with ``fmi3Reset``; the first case is run once more at the
end, on reset instances, and compared with its fresh run.
"""
from __future__ import annotations

import xml.etree.ElementTree as ET
import zipfile
from fractions import Fraction
from pathlib import Path

import subprocess
import sys

import numpy as np
import pytest

from lpmsm.fmus import build as fmu_build
from lpmsm.fmus import pythonfmu_patch as patch
from lpmsm.orchestrator.fmu_unit import describe
from lpmsm.orchestrator.runner import Session
from lpmsm.orchestrator.scenario_parse import load_scenario
from lpmsm.paper.cases import CASES as ALL_CASES
from lpmsm.paper.plugin import SCENARIO_DIR

from fmu_variants import needs_valgrind

FMI3 = {"plant": "plant3", "controller": "controller3", "observer": "observer3", "identifier": "identifier3"}
#: FMI 2.0 type -> the FMI 3.0 type the same variable is declared with.
TYPES = {"Real": "Float64", "Integer": "Int32", "Boolean": "Boolean"}


@pytest.fixture(scope="module")
def fmi3_fmus(fmu_dir) -> dict[str, Path]:
    """FMI 2.0 instance name -> freshly built FMI 3.0 FMU."""
    return {inst: fmu_build.ensure_built(name, fmu_dir) for inst, name in FMI3.items()}


@pytest.fixture(scope="module")
def fmi2_fmus(plant_fmu, controller_fmu, observer_fmu, identifier_fmu) -> dict[str, Path]:
    return {"plant": plant_fmu, "controller": controller_fmu, "observer": observer_fmu, "identifier": identifier_fmu}


def _variant(folder: Path, scenario: str, fmus: dict[str, str]) -> Path:
    """A scenario that includes shipped ``scenario`` and sets the FMU of those instances in ``fmus`` it has."""
    fmus = {i: f for i, f in fmus.items() if i in _instances(scenario)}
    path = folder / f"{Path(scenario).stem}-{'-'.join(fmus.values())}.yaml"
    lines = [f"include: [{SCENARIO_DIR / scenario}]", "fmus:", *(f"  {i}: {{fmu: {f}}}" for i, f in fmus.items())]
    path.write_text("\n".join(lines) + "\n")
    return path


def _instances(scenario: str) -> set[str]:
    return {f.name for f in load_scenario(SCENARIO_DIR / scenario).fmus}


def _assert_identical(got, ref, what: str) -> None:
    a, b = got.signals, ref.signals
    assert np.array_equal(a.time, b.time), what
    assert a.signals.keys() == b.signals.keys(), what
    for name in b.signals:
        assert np.array_equal(a.signals[name], b.signals[name]), f"{what}: {name}"
    assert got.metrics == ref.metrics, what


def _versions(evaluation) -> dict[str, str]:
    return {name: info.fmi_version for name, info in evaluation.setup.infos.items()}


def _variables(root: ET.Element) -> dict[str, tuple]:
    """name -> (type, causality, variability, initial, start, description), FMI 2.0 or 3.0."""
    out = {}
    for sv in root.iterfind("ModelVariables/ScalarVariable"):  # FMI 2.0
        out[sv.get("name")] = (TYPES[sv[0].tag], sv.get("causality"), sv.get("variability"), sv.get("initial"),
                               sv[0].get("start"), sv.get("description"))
    if root.get("fmiVersion") == "3.0":
        for v in root.find("ModelVariables"):
            out[v.get("name")] = (v.tag, v.get("causality"), v.get("variability"), v.get("initial"), v.get("start"),
                                  v.get("description"))
    return out


def _description(fmu: Path) -> ET.Element:
    with zipfile.ZipFile(fmu) as zf:
        return ET.fromstring(zf.read("modelDescription.xml"))


def test_fmi3_builds_validate(fmi3_fmus):
    from fmpy.validation import validate_fmu

    for inst, fmu in fmi3_fmus.items():
        assert validate_fmu(str(fmu)) == [], inst
        info = describe(fmu)
        assert info.fmi_version == "3.0" and info.model_name == info.model_identifier == fmu.stem
    # the step rule of the sampled FMUs is read from FMI 3.0's <Annotations> as from FMI 2.0's VendorAnnotations
    for inst in ("controller", "observer", "identifier"):
        info = describe(fmi3_fmus[inst])
        assert (info.step_multiple_of, info.step_parameter, info.can_handle_variable_step) == (
            Fraction(1, 1000), "Ts", False)
    assert describe(fmi3_fmus["plant"]).can_handle_variable_step  # pythonfmu3 alone would declare false


def test_fmi3_builds_declare_what_the_fmi2_fmus_declare(fmi2_fmus, fmi3_fmus):
    for inst in FMI3:
        r2, r3 = _description(fmi2_fmus[inst]), _description(fmi3_fmus[inst])
        v2, v3 = _variables(r2), _variables(r3)
        # the same variables in the same order, plus FMI 3.0's independent variable
        assert v3.pop("time")[:3] == ("Float64", "independent", "continuous")
        assert list(v3.items()) == list(v2.items()), inst
        assert r3.get("description") and r3.get("author") and r3.get("version")
        for attr in ("description", "author", "version", "license", "copyright"):
            assert r3.get(attr) == r2.get(attr), (inst, attr)
        assert r3.find("DefaultExperiment").attrib == r2.find("DefaultExperiment").attrib
        step = "canHandleVariableCommunicationStepSize"
        assert r3.find("CoSimulation").get(step) == r2.find("CoSimulation").get(step)
        outputs2 = {u.get("index"): u.get("dependencies") for u in r2.iterfind("ModelStructure/Outputs/Unknown")}
        outputs3 = [u.get("dependencies") for u in r3.iterfind("ModelStructure/Output")]
        assert outputs3 == list(outputs2.values())  # the plant: "" (no feedthrough); the others undeclared


def test_fmi3_builds_ship_modules_of_their_own(fmi2_fmus, fmi3_fmus):
    """Every top-level module differs between the six FMUs (they share one sys.modules in a Python host)."""
    tops = {}
    for fmu in (*fmi2_fmus.values(), *fmi3_fmus.values()):
        with zipfile.ZipFile(fmu) as zf:
            names = {n.split("/")[1].removesuffix(".py") for n in zf.namelist()
                     if n.startswith("resources/") and n.count("/") >= 1 and n != "resources/slavemodule.txt"}
        tops[fmu.stem] = names - {"pythonfmu", "pythonfmu3", ""}
    assert tops["LpmsmPlant3"] == {"lpmsm_plant3_fmu", "lpmsm_plant3"}
    every = [m for names in tops.values() for m in names]
    assert len(every) == len(set(every))


#: The paper's cases on the paper's plant (not the example two-mass plant, which has no FMI 3.0 twin).
CASES = tuple(c for c in ALL_CASES if load_scenario(SCENARIO_DIR / c.scenario).fmu("plant").source == "plant")


@pytest.fixture(scope="module")
def runs(tmp_path_factory, fmu_dir, fmi2_fmus, fmi3_fmus):
    """Every paper case on the FMI 2.0 FMUs, then on the FMI 3.0 ones, then mixed; in one session."""
    folder = tmp_path_factory.mktemp("fmi3-variants")
    with Session(fmu_dir=fmu_dir) as session:
        ref = {c.id: session.evaluate(SCENARIO_DIR / c.scenario, keep_signals=True) for c in CASES}
        fmi3 = {c.id: session.evaluate(_variant(folder, c.scenario, FMI3), keep_signals=True) for c in CASES}
        again = session.evaluate(_variant(folder, CASES[0].scenario, FMI3), keep_signals=True)
        counts = (dict(session.loaded), dict(session.reused))
        fig7d = next(c for c in CASES if c.id == "fig7d").scenario
        mixed = [session.evaluate(_variant(folder, fig7d, fmus), keep_signals=True)
                 for fmus in ({"plant": "plant3"}, {"controller": "controller3", "observer": "observer3",
                                                       "identifier": "identifier3"})]
    return ref, fmi3, again, counts, mixed


def test_every_paper_case_is_bit_identical_on_the_fmi3_builds(runs):
    ref, fmi3, _, _, _ = runs
    assert len(CASES) == 27
    for case in CASES:
        assert set(_versions(ref[case.id]).values()) == {"2.0"}
        assert set(_versions(fmi3[case.id]).values()) == {"3.0"}
        _assert_identical(fmi3[case.id], ref[case.id], case.id)


def test_reset_fmi3_instances_give_the_fresh_result(runs):
    ref, fmi3, again, (loaded, reused), _ = runs
    # one fresh instance per FMI version and instance name; every other run reset a kept one (fmi3Reset)
    uses = {name: sum(name in _instances(c.scenario) for c in CASES) for name in FMI3}
    assert loaded == {name: 2 for name in FMI3}
    assert reused == {name: 2 * uses[name] - 2 + (name in _instances(CASES[0].scenario)) for name in FMI3}
    _assert_identical(again, fmi3[CASES[0].id], "after fmi3Reset")


def test_fmi2_and_fmi3_units_mix(runs):
    ref, _, _, _, mixed = runs
    assert [_versions(m) for m in mixed] == [
        {"plant": "3.0", "controller": "2.0", "observer": "2.0", "identifier": "2.0"},
        {"plant": "2.0", "controller": "3.0", "observer": "3.0", "identifier": "3.0"}]
    for m in mixed:
        _assert_identical(m, ref["fig7d"], str(_versions(m)))


def _pythonfmu3_binary() -> Path:
    from importlib.metadata import distribution

    # not pythonfmu3.__file__: once an FMU has run, that may be the copy shipped in its resources
    return Path(distribution("pythonfmu3").locate_file("pythonfmu3/resources/binaries/x86_64-linux/"
                                                       "libpythonfmu-export.so"))


def test_fmi3_builds_carry_pythonfmu3s_binary_corrected(fmi3_fmus):
    data = _pythonfmu3_binary().read_bytes()
    fixed = patch.patch_binary(data)
    assert [i for i, (a, b) in enumerate(zip(data, fixed)) if a != b] == [0x16b80]  # onLibraryUnload -> ret
    for fmu in fmi3_fmus.values():
        with zipfile.ZipFile(fmu) as zf:
            assert zf.read(f"binaries/x86_64-linux/{fmu.stem}.so") == fixed


#: fmpy alone (no engine, which releases pythonfmu's state itself): instantiate, step, reset, free; exit.
_CYCLES3 = """
import shutil, sys, tempfile, fmpy
from fmpy.fmi3 import FMU3Slave
fmu = sys.argv[1]
md = fmpy.read_model_description(fmu)
for k in range(2):
    top = tempfile.mkdtemp()
    s = FMU3Slave(guid=md.guid, unzipDirectory=fmpy.extract(fmu, unzipdir=top),
                  modelIdentifier=md.coSimulation.modelIdentifier, instanceName=f"i{k}")
    s.instantiate(); s.enterInitializationMode(); s.exitInitializationMode(); s.doStep(0.0, 1e-3)
    s.reset(); s.enterInitializationMode(); s.exitInitializationMode(); s.doStep(0.0, 1e-3)
    s.terminate(); s.freeInstance()
    shutil.rmtree(top, ignore_errors=True)
"""


@needs_valgrind
def test_fmi3_build_reads_no_freed_memory_at_exit(fmi3_fmus, tmp_path):
    """Before the correction valgrind showed "Invalid read ... at finalizePythonInterpreter" at exit."""
    log = tmp_path / "valgrind.log"
    proc = subprocess.run(["valgrind", f"--log-file={log}", sys.executable, "-c", _CYCLES3,
                           str(fmi3_fmus["controller"])], capture_output=True, timeout=600,
                          env={"PYTHONMALLOC": "malloc", "PATH": "/usr/bin:/bin"})
    assert proc.returncode == 0, proc.stderr[-1500:]
    text = log.read_text()
    assert "ERROR SUMMARY" in text and "finalizePythonInterpreter" not in text


def test_a_refused_fmi3_step_is_discard_with_the_reason_and_the_run_goes_on(fmi3_fmus, tmp_path):
    import fmpy
    from fmpy.fmi1 import FMICallException
    from fmpy.fmi3 import FMU3Slave

    fmu = str(fmi3_fmus["controller"])
    md = fmpy.read_model_description(fmu)
    messages = []
    s = FMU3Slave(guid=md.guid, unzipDirectory=fmpy.extract(fmu, unzipdir=tmp_path / "x"),
                  modelIdentifier=md.coSimulation.modelIdentifier, instanceName="c")
    s.instantiate(loggingOn=True, logMessage=lambda env, status, category, text: messages.append((status, text)))
    try:
        s.enterInitializationMode()
        s.exitInitializationMode()
        with pytest.raises(FMICallException, match=r"fmi3DoStep failed with status 2 \(discard\)"):
            s.doStep(0.0, 1.5e-3)
        assert messages == [(3, b"TwoDofController3: communication step 0.0015 s at t=0.0 s is not a whole "
                                b"multiple of the sample period Ts=0.001 s the filters are discretized for")]
        assert s.doStep(0.0, 1e-3) == (False, False, False, 1e-3)  # (event, terminate, early return, time)
        time = next(v for v in md.modelVariables if v.causality == "independent")
        assert time.name == "time" and s.getFloat64([time.valueReference]) == [1e-3]
        s.terminate()
    finally:
        s.freeInstance()


def test_the_dq_plant_has_its_fmi3_build_too(fmu_dir, tmp_path):
    """LpmsmDqPlant3: valid, the variables of LpmsmDqPlant, and Fig. 4b on it (average and PWM) bit-identical."""
    from fmpy.validation import validate_fmu

    dq2, dq3 = (fmu_build.ensure_built(name, fmu_dir) for name in ("dq_plant", "dq_plant3"))
    assert validate_fmu(str(dq3)) == []
    v2, v3 = _variables(_description(dq2)), _variables(_description(dq3))
    assert v3.pop("time")[:3] == ("Float64", "independent", "continuous")
    assert list(v3.items()) == list(v2.items())
    with Session(fmu_dir=fmu_dir) as session:
        for start in ("", ", start: {pwm: true}"):
            runs = []
            for fmu in ("dq_plant", "dq_plant3"):
                path = tmp_path / f"fig4b-{fmu}-{'pwm' if start else 'average'}.yaml"
                path.write_text(f"include: [{SCENARIO_DIR / 'fig4b-exp-load.yaml'}]\nname: {path.stem}\n"
                                f"fmus: {{plant: {{fmu: {fmu}{start}}}}}\n")
                runs.append(session.evaluate(path, keep_signals=True))
            assert _versions(runs[1])["plant"] == "3.0"
            _assert_identical(runs[1], runs[0], f"fig4b on dq_plant3{start}")
