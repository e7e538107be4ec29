"""Quality bar shared by the three FMUs (issue 3): validation, metadata, instances, isolation, errors."""
from __future__ import annotations

import json
import math
import re
import shutil
import subprocess
import sys
import sysconfig
import zipfile
from pathlib import Path

import pytest
from fmpy import read_model_description
from fmpy.validation import validate_fmu

from fmpy_slave import Slave
from fmu_variants import needs_valgrind, unpatched

NAMES = ["plant", "controller", "observer", "identifier", "dq_plant"]

#: Packages the isolated interpreter may import: the three an FMU may need, plus the host (fmpy) and its deps.
ISOLATED_PACKAGES = ("numpy", "numpy.libs", "scipy", "scipy.libs", "pythonfmu",
                     "fmpy", "attr", "attrs", "lxml")


@pytest.fixture(params=NAMES)
def fmu(request) -> Path:
    """Each built FMU in turn (through the session fixtures of tests/conftest.py)."""
    return request.getfixturevalue(f"{request.param}_fmu")


def _step_size(md) -> float:
    de = md.defaultExperiment
    return float(de.stepSize) if de is not None and de.stepSize else 1e-3


def _inputs(md, scale: float) -> dict:
    """Distinct finite values for every Real input."""
    reals = [v.name for v in md.modelVariables if v.causality == "input" and v.type == "Real"]
    return {name: scale * (k + 1) for k, name in enumerate(reals)}


def _outputs(md) -> list[str]:
    return [v.name for v in md.modelVariables if v.causality == "output" and v.type == "Real"]


def test_fmpy_validate_passes(fmu):
    problems = validate_fmu(str(fmu))
    assert problems == []


def test_model_description_and_documentation(fmu):
    md = read_model_description(str(fmu))
    assert md.author and md.version and md.description
    de = md.defaultExperiment
    assert de is not None and float(de.stopTime) > 0 and float(de.stepSize) > 0
    # the plant takes any step; the sampled FMUs take whole multiples of Ts, declared in FMI 2.0 terms
    assert md.coSimulation.canHandleVariableCommunicationStepSize == (md.modelName in ("LpmsmPlant", "LpmsmDqPlant"))
    for v in md.modelVariables:
        assert v.description, f"{v.name} has no description"
        if v.type == "Real":   # the unit in brackets, e.g. [m/s] or [-] (pythonfmu has no unit attribute)
            assert "[" in v.description, f"{v.name}: description needs the unit in [...]"
    with zipfile.ZipFile(fmu) as z:
        index = z.read("documentation/index.html").decode("utf-8")
    # each variable must be the whole content of some element, e.g. <td><code>x</code></td>
    missing = [v.name for v in md.modelVariables
               if not re.search(rf">\s*{re.escape(v.name)}\s*<", index)]
    assert missing == [], f"documentation/index.html does not describe {missing}"


def test_several_instances_in_one_process(fmu):
    """Three live instances, stepped interleaved with different inputs, do not disturb each other."""
    md = read_model_description(str(fmu))
    h, n, outs = _step_size(md), 20, _outputs(md)
    drive_a, drive_b = _inputs(md, 1e-3), _inputs(md, -2e-3)
    a, b, c = (Slave(fmu, name=f"inst{k}") for k in "abc")
    alone = None
    try:
        for k in range(n):
            for inst, drive in ((a, drive_a), (b, drive_b), (c, drive_a)):
                inst.set(**drive)
                inst.step(k * h, h)
        res_a, res_b, res_c = (inst.get(*outs) for inst in (a, b, c))
        alone = Slave(fmu, name="alone")
        for k in range(n):
            alone.set(**drive_a)
            alone.step(k * h, h)
        res_alone = alone.get(*outs)
    finally:
        for inst in (a, b, c, alone):
            if inst is not None:
                inst.close()
    assert res_a == res_c == res_alone
    assert all(math.isfinite(x) for x in res_a + res_b)


_ISOLATED = r"""
import json, sys, tempfile
site, fmu, h, n = sys.argv[1], sys.argv[2], float(sys.argv[3]), int(sys.argv[4])
drive = json.loads(sys.argv[5])
sys.path.append(site)
leaks = []
for mod in ("fmus", "orchestrator", "matplotlib", "yaml", "pytest",
            "lpmsm_paper_values", "lpmsm_controller_filters", "lpmsm_plant_model", "lpmsm_controller_model", "lpmsm_observer_model"):
    try:
        __import__(mod)
        leaks.append(mod)
    except ImportError:
        pass
from fmpy import read_model_description, extract
from fmpy.fmi2 import FMU2Slave
md = read_model_description(fmu)
vr = {v.name: v.valueReference for v in md.modelVariables}
outs = [v.name for v in md.modelVariables if v.causality == "output" and v.type == "Real"]
d = extract(fmu, unzipdir=tempfile.mkdtemp())
s = FMU2Slave(guid=md.guid, unzipDirectory=d, modelIdentifier=md.coSimulation.modelIdentifier,
              instanceName="isolated")
s.instantiate()
s.setupExperiment(startTime=0.0)
s.enterInitializationMode()
s.exitInitializationMode()
for k in range(n):
    if drive:
        s.setReal([vr[k_] for k_ in drive], list(drive.values()))
    s.doStep(k * h, h)
values = s.getReal([vr[o] for o in outs])
s.terminate()
s.freeInstance()
own = {m: getattr(mod, "__file__", None) for m, mod in sys.modules.items() if m.startswith("lpmsm_")}
print(json.dumps({"leaks": leaks, "outputs": dict(zip(outs, values)), "modules": own, "unzip": str(d)}))
sys.stdout.flush()
# Skip interpreter finalization: after fmi2FreeInstance, pythonfmu 0.7.0's teardown at exit sometimes
# aborts the process (seen for DisturbanceObserver, 7 of 20 runs, never for the plant); this test is about
# loading, and test_runs_in_a_non_python_host checks a clean exit.
import os
os._exit(0)
"""


@pytest.fixture(scope="module")
def isolated_site(tmp_path_factory) -> Path:
    """A site folder holding links to only numpy, scipy, pythonfmu and the host fmpy (with its deps)."""
    site = tmp_path_factory.mktemp("isolated_site")
    purelib = Path(sysconfig.get_paths()["purelib"])
    for name in ISOLATED_PACKAGES:
        src = purelib / name
        if src.exists():
            (site / name).symlink_to(src)
    return site


def test_loads_alone_in_a_fresh_interpreter(fmu, isolated_site):
    """``python -I -S``: no site-packages, no .pth files (so no editable project), no PYTHON* variables."""
    md = read_model_description(str(fmu))
    h, n, drive = _step_size(md), 10, _inputs(md, 1e-3)
    proc = subprocess.run(
        [sys.executable, "-I", "-S", "-c", _ISOLATED, str(isolated_site), str(fmu), repr(h), str(n),
         json.dumps(drive)],
        capture_output=True, text=True, timeout=120, cwd=isolated_site)
    assert proc.returncode == 0, proc.stderr[-2000:]
    report = json.loads(proc.stdout.strip().splitlines()[-1])
    assert report["leaks"] == []
    assert report["modules"], "the FMU imported none of its lpmsm_* modules"
    for mod, path in report["modules"].items():
        assert path and path.startswith(report["unzip"]), f"{mod} came from {path}, not from the FMU"
    ref = Slave(fmu, name="reference")
    try:
        for k in range(n):
            ref.set(**drive)
            ref.step(k * h, h)
        expected = dict(zip(_outputs(md), ref.get(*_outputs(md))))
    finally:
        ref.close()
    assert report["outputs"] == expected


@pytest.fixture(scope="module")
def c_host(tmp_path_factory) -> Path:
    """The minimal C FMI host of ``fmi2_c_host.c``, compiled with the machine's C compiler."""
    cc = shutil.which("gcc") or shutil.which("cc")
    if cc is None:
        pytest.skip("no C compiler on this machine: cannot build the C host")
    exe = tmp_path_factory.mktemp("c_host") / "fmi2_c_host"
    subprocess.run([cc, "-O1", "-Wall", "-Werror", "-o", str(exe), str(Path(__file__).with_name("fmi2_c_host.c")),
                    "-ldl"], check=True, capture_output=True)
    return exe


def _libpython() -> Path:
    lib = Path(sysconfig.get_config_var("LIBDIR") or "") / (sysconfig.get_config_var("LDLIBRARY") or "")
    if not sysconfig.get_config_var("Py_ENABLE_SHARED") or not lib.is_file():
        pytest.skip(f"this Python has no shared libpython ({lib}); a non-Python host cannot embed it")
    return lib


def _c_host_run(c_host: Path, fmu: Path, isolated_site: Path, where: Path, *, wrapper=(),
                env: dict | None = None) -> tuple[int, str, list]:
    """Extract ``fmu`` into ``where``, run the C host on it with stdout and stderr sent to regular files.

    ``env`` replaces the environment of docs/fmus.md's first recipe (libpython preloaded, PYTHONHOME the
    base prefix, PYTHONPATH a folder with numpy). Returns the exit code, the stderr text and the outputs
    printed (floats).
    """
    md = read_model_description(str(fmu))
    h, n, drive = _step_size(md), 10, _inputs(md, 1e-3)
    with zipfile.ZipFile(fmu) as z:
        z.extractall(where)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    lib = where / "binaries" / "linux64" / f"{md.coSimulation.modelIdentifier}.so"
    if env is None:
        env = {"PATH": "/usr/bin:/bin", "LD_PRELOAD": str(_libpython()), "PYTHONHOME": sys.base_prefix,
               "PYTHONPATH": str(isolated_site),
               "PYTHONNOUSERSITE": "1"}
    out, err = where / "stdout.txt", where / "stderr.txt"
    with open(out, "w") as fo, open(err, "w") as fe:
        code = subprocess.run(
            [*wrapper, str(c_host), str(lib), md.guid, (where / "resources").as_uri(), repr(h), str(n),
             ",".join(f"{vr[k]}={v!r}" for k, v in drive.items()), ",".join(str(vr[o]) for o in _outputs(md))],
            stdout=fo, stderr=fe, timeout=600, env=env).returncode
    return code, err.read_text(), [float(line) for line in out.read_text().split()]


def test_runs_in_a_non_python_host(fmu, c_host, isolated_site, tmp_path):
    """A C program loads the FMU's shared library with libpython preloaded (docs/fmus.md), steps it,
    gets the same outputs as fmpy, and exits cleanly (no crash when the embedded interpreter ends),
    with its output going to regular files, ten times from extraction folders of different lengths
    (the plant used to abort at exit for some: "free(): corrupted unsorted chunks", exit 134)."""
    md = read_model_description(str(fmu))
    h, n, drive = _step_size(md), 10, _inputs(md, 1e-3)
    ref = Slave(fmu, name="reference")
    try:
        for k in range(n):
            ref.set(**drive)
            ref.step(k * h, h)
        expected = ref.get(*_outputs(md))
    finally:
        ref.close()
    for k in range(10):
        code, err, got = _c_host_run(c_host, fmu, isolated_site, tmp_path / f"run{k}{'x' * (7 * k)}")
        assert code == 0, f"run {k}: exit {code}: {err[-1500:]}"
        assert got == expected


def _fmpy_outputs(fmu: Path, md, h: float, n: int, drive: dict) -> list[float]:
    ref = Slave(fmu, name="reference")
    try:
        for k in range(n):
            ref.set(**drive)
            ref.step(k * h, h)
        return ref.get(*_outputs(md))
    finally:
        ref.close()


def test_a_non_python_host_with_a_venv_first_on_path(plant_fmu, c_host, isolated_site, tmp_path):
    """docs/fmus.md's second C-host recipe: libpython preloaded and the venv's bin first on PATH, no
    PYTHONHOME or PYTHONPATH: the embedded interpreter finds its home and the venv's numpy from the
    ``python3`` on PATH (the venv's pyvenv.cfg). The plant (numpy) gives fmpy's outputs."""
    venv_bin = Path(sys.executable).parent
    if sys.prefix == sys.base_prefix:
        pytest.skip("the tests do not run in a virtual environment")
    md = read_model_description(str(plant_fmu))
    expected = _fmpy_outputs(plant_fmu, md, _step_size(md), 10, _inputs(md, 1e-3))
    env = {"PATH": f"{venv_bin}:/usr/bin:/bin", "LD_PRELOAD": str(_libpython()), "PYTHONNOUSERSITE": "1"}
    code, err, got = _c_host_run(c_host, plant_fmu, isolated_site, tmp_path / "run", env=env)
    assert code == 0, err[-1500:]
    assert got == expected


_SIMULATE_REFUSED = """
import os, sys
from fmpy import simulate_fmu
def logger(env, instance, status, category, message):
    print(message.decode(), flush=True)
    os._exit(3)  # fmpy 0.3.32 would retry the refused step for ever
simulate_fmu(sys.argv[1], stop_time=0.01, output_interval=1.5e-3, debug_logging=True, logger=logger)
"""


def test_fmpy_simulate_fmu_with_the_sample_period_and_logging(controller_fmu):
    """docs/fmus.md's fmpy recipe: ``simulate_fmu`` with ``output_interval`` the sample period runs. Any
    other step is refused (fmi2Discard), and fmpy 0.3.32's ``simulate_fmu`` then retries the same step
    for ever: with ``debug_logging`` the refusal's message reaches the logger (here the child ends there)."""
    from fmpy import simulate_fmu

    result = simulate_fmu(str(controller_fmu), stop_time=0.01, output_interval=1e-3, start_values={"x_cmd": 1e-3})
    assert len(result) == 11 and result["time"][-1] == pytest.approx(0.01)
    proc = subprocess.run([sys.executable, "-c", _SIMULATE_REFUSED, str(controller_fmu)], capture_output=True,
                          text=True, timeout=120)
    assert proc.returncode == 3, proc.stderr[-1500:]
    assert "communication step 0.0015 s at t=0.0 s is not a whole multiple of the sample period Ts=0.001 s" \
        in proc.stdout


@needs_valgrind
def test_a_non_python_host_reads_no_freed_memory_at_exit(controller_fmu, c_host, isolated_site, tmp_path):
    """Under valgrind: pythonfmu's exit-time release of freed memory (``finalizePythonInterpreter``,
    lpmsm.fmus.pythonfmu_patch) is gone from the built FMU; the unpatched binary still shows it."""

    for fmu, name, present in ((controller_fmu, "patched", False),
                               (unpatched(controller_fmu, tmp_path / "TwoDofController.fmu"), "unpatched", True)):
        log = tmp_path / f"{name}.valgrind"
        code, err, _ = _c_host_run(c_host, fmu, isolated_site, tmp_path / name,
                                   wrapper=("valgrind", f"--log-file={log}", "--num-callers=8"))
        assert code == 0, err[-1500:]
        assert ("finalizePythonInterpreter" in log.read_text()) == present, name


# -- errors become logged messages and fmi2Discard, never a silent fmi2Fatal (plant) ----------

DISCARD = 2


@pytest.mark.parametrize("start, event, expected", [
    ({}, {"iq_ref": math.nan}, "non-finite input at t=0.003 s: iq_ref=nan A"),
    ({}, {"f_load": math.inf}, "f_load=inf N"),
    ({}, {"M": 0.0}, "PlantParameterError: invalid plant parameters: M=0.0 (expected > 0)"),
    ({}, {"D": -1.0, "Kt": math.nan}, "Kt=nan (expected a finite number); D=-1.0 (expected >= 0)"),
    ({"L": -2e-3}, {}, "initialization failed: PlantParameterError: invalid plant parameters: L=-0.002"),
    ({"x_resolution": 0.0}, {}, "initialization failed: PlantParameterError: x_resolution=0.0"),
], ids=["nan-iq_ref", "inf-f_load", "zero-mass", "two-bad-parameters", "bad-L-at-init", "bad-resolution"])
def test_plant_errors_are_logged_discards(plant_fmu, start, event, expected):
    s = Slave(plant_fmu, start)
    try:
        h = 1e-3
        for k in range(3):
            if start:
                break
            s.set(iq_ref=1.0)
            s.step(k * h, h)
        k = 0 if start else 3
        before = s.get("x", "v", "iq")
        s.set(**event)
        status, text = s.refused_step(k * h, h)
        assert status == DISCARD
        assert expected in text
        assert s.get("x", "v", "iq") == before
        assert any(m[1] in ("logStatusError", "logStatusDiscard") for m in s.messages)
    finally:
        s.close()


@pytest.mark.parametrize("name", ["plant", "two_mass_plant", "dq_plant"])
@pytest.mark.parametrize("h", [0.0, -1e-3, math.inf, math.nan])
def test_every_plant_refuses_a_step_that_is_not_finite_and_positive(request, name, h):
    s = Slave(request.getfixturevalue(f"{name}_fmu"), name=f"{name}-step")
    try:
        s.step(0.0, 1e-3)
        before = s.get("x", "v", "iq")
        status, text = s.refused_step(1e-3, h)
        assert status == DISCARD and f"communication step {h!r} s (expected finite and > 0)" in text
        assert s.get("x", "v", "iq") == before
    finally:
        s.close()


def test_plant_recovers_after_a_refused_step(plant_fmu):
    """A Discard leaves the state untouched: fixing the input lets the run continue as if nothing happened."""
    h = 1e-3
    clean, faulty = Slave(plant_fmu, name="clean"), Slave(plant_fmu, name="faulty")
    try:
        for k in range(6):
            clean.set(iq_ref=1.0)
            clean.step(k * h, h)
            faulty.set(iq_ref=1.0)
            if k == 3:
                faulty.set(M=-4.55)
                assert faulty.refused_step(k * h, h)[0] == DISCARD
                faulty.set(M=4.55)
            faulty.step(k * h, h)
        assert faulty.get("x", "v", "iq") == clean.get("x", "v", "iq")
    finally:
        clean.close()
        faulty.close()


def test_plant_refuses_a_communication_point_off_its_clock(plant_fmu):
    s = Slave(plant_fmu)
    try:
        s.step(0.0, 1e-3)
        status, text = s.refused_step(0.5, 1e-3)
        assert status == DISCARD
        assert "communication point t=0.5 s does not continue the plant's time 0.001 s" in text
    finally:
        s.close()
