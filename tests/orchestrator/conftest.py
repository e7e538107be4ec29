"""Fixtures of the orchestrator tests: probe FMUs built with pythonfmu and a C FMU built with gcc.

Everything is built once per session into a temporary folder and run through fmpy.
"""
from __future__ import annotations

import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

HERE = Path(__file__).resolve().parent
PROBES = HERE / "probes"
C_PLANT = HERE / "c_plant"
C_FMI3 = HERE / "c_fmi3"
C_STAIR = HERE / "c_stair"
REPO = HERE.parents[1]
SCENARIOS = REPO / "scenarios"

_BUILD = """
import sys
from pythonfmu.builder import FmuBuilder
FmuBuilder.build_FMU(sys.argv[1], dest=sys.argv[2])
"""


def build_probe(module: str, out: Path) -> Path:
    """Build ``probes/<module>.py`` with pythonfmu into ``out`` (in a child interpreter)."""
    proc = subprocess.run([sys.executable, "-c", _BUILD, str(PROBES / f"{module}.py"), str(out)],
                          capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    fmus = {"lpmsm_probe_clock": "ProbeClock", "lpmsm_probe_echo": "ProbeEcho", "lpmsm_probe_fault": "ProbeFault"}
    return out / f"{fmus[module]}.fmu"


def build_c_fmu(source_dir: Path, sources: list[str], identifier: str, out: Path, *, fmi3: bool = False) -> Path:
    """Compile C ``sources`` against the FMI headers fmpy ships (fmpy/c-code) and zip ``identifier.fmu``."""
    import fmpy

    headers = Path(fmpy.__file__).parent / "c-code"
    assert (headers / "fmi2Functions.h").is_file() and (headers / "fmi3Functions.h").is_file()
    platform = fmpy.platform_tuple if fmi3 else fmpy.platform  # x86_64-linux (FMI 3) / linux64 (FMI 2)
    binaries = out / f"{identifier}_build" / "binaries" / platform
    binaries.mkdir(parents=True, exist_ok=True)
    library = binaries / f"{identifier}{fmpy.sharedLibraryExtension}"
    proc = subprocess.run(["gcc", "-shared", "-fPIC", "-O2", "-Wall", "-Werror", f"-I{headers}",
                           *(str(source_dir / s) for s in sources), "-o", str(library), "-lm"],
                          capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    fmu = out / f"{identifier}.fmu"
    with zipfile.ZipFile(fmu, "w") as zf:
        zf.write(source_dir / "modelDescription.xml", "modelDescription.xml")
        zf.write(library, f"binaries/{platform}/{library.name}")
    return fmu


def build_c_plant(out: Path) -> Path:
    """CMassDamper.fmu (FMI 2.0) from ``c_plant/``."""
    return build_c_fmu(C_PLANT, ["c_mass_damper.c", "c_fmi2_unused.c"], "CMassDamper", out)


def build_c_fmi3(out: Path) -> Path:
    """CGain3.fmu (FMI 3.0) from ``c_fmi3/``."""
    return build_c_fmu(C_FMI3, ["c_gain3.c", "c_gain3_unused.c"], "CGain3", out, fmi3=True)


def build_c_stair(out: Path) -> Path:
    """CStair.fmu (FMI 2.0) from ``c_stair/``: asks to terminate when its counter reaches ``limit``."""
    return build_c_fmu(C_STAIR, ["c_stair.c", "../c_plant/c_fmi2_unused.c"], "CStair", out)


@pytest.fixture(scope="session")
def probe_dir(tmp_path_factory) -> Path:
    return tmp_path_factory.mktemp("probes")


@pytest.fixture(scope="session")
def clock_fmu(probe_dir) -> Path:
    """ProbeClock.fmu: outputs t_start, t_end, n, u_seen of its last step."""
    return build_probe("lpmsm_probe_clock", probe_dir)


@pytest.fixture(scope="session")
def echo_fmu(probe_dir) -> Path:
    """ProbeEcho.fmu: echoes u, k_in, b_in, s_in; fails on request."""
    return build_probe("lpmsm_probe_echo", probe_dir)


@pytest.fixture(scope="session")
def fault_fmu(probe_dir) -> Path:
    """ProbeFault.fmu: integrates, or kills its process, raises or spins, by its parameter ``fault``."""
    return build_probe("lpmsm_probe_fault", probe_dir)


@pytest.fixture(scope="session")
def c_plant_fmu(tmp_path_factory) -> Path:
    """CMassDamper.fmu compiled with gcc; the tests using it skip when gcc is absent."""
    if shutil.which("gcc") is None:
        pytest.skip("gcc is not installed: cannot compile the C test FMU")
    return build_c_plant(tmp_path_factory.mktemp("c_fmu"))


@pytest.fixture(scope="session")
def c_fmi3_fmu(tmp_path_factory) -> Path:
    """CGain3.fmu, an FMI 3.0 co-simulation FMU compiled with gcc."""
    if shutil.which("gcc") is None:
        pytest.skip("gcc is not installed: cannot compile the C test FMU")
    return build_c_fmi3(tmp_path_factory.mktemp("c_fmi3"))


@pytest.fixture(scope="session")
def c_stair_fmu(tmp_path_factory) -> Path:
    """CStair.fmu, an FMI 2.0 FMU that ends the simulation itself, compiled with gcc."""
    if shutil.which("gcc") is None:
        pytest.skip("gcc is not installed: cannot compile the C test FMU")
    return build_c_stair(tmp_path_factory.mktemp("c_stair"))


def write_scenario(path: Path, text: str) -> Path:
    """Write a scenario file (dedented) and return its path."""
    import textwrap

    path.write_text(textwrap.dedent(text).lstrip(), encoding="utf-8")
    return path
