"""The wheel, as a new user gets it: built, installed into a fresh venv (not editable) and run from an
empty directory.

One module-scoped install (about 30 s: the dependencies come from pip's cache or the package
registry), then the commands a user types, each from an empty working directory, with ``HOME``
pointed into the test's folder so that the default FMU cache can be checked.
"""
from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]


def _run(cmd, *, cwd: Path, env: dict, timeout: float = 600) -> subprocess.CompletedProcess:
    proc = subprocess.run([str(c) for c in cmd], cwd=cwd, env=env, capture_output=True, text=True, timeout=timeout)
    assert proc.returncode == 0, f"{cmd} exited {proc.returncode}:\n{proc.stdout}\n{proc.stderr}"
    return proc


@pytest.fixture(scope="module")
def installed(tmp_path_factory):
    """(bin folder, site-packages, environment) of a fresh venv with the project's wheel installed."""
    root = tmp_path_factory.mktemp("wheel")
    env = {k: v for k, v in os.environ.items() if not k.startswith(("PYTHON", "VIRTUAL_ENV", "LPMSM_", "XDG_"))}
    env["HOME"] = str(root / "home")
    _run([sys.executable, "-m", "pip", "wheel", "-q", "--no-deps", "-w", root / "dist", REPO], cwd=root, env=env)
    (wheel,) = (root / "dist").glob("lpmsm_cosim-*.whl")
    _run([getattr(sys, "_base_executable", sys.executable), "-m", "venv", root / "venv"], cwd=root, env=env)
    bin_dir = root / "venv" / "bin"
    _run([bin_dir / "pip", "install", "-q", wheel], cwd=root, env=env)
    (site,) = (root / "venv" / "lib").glob("python3*/site-packages")
    return bin_dir, site, env


def _empty_dir(tmp_path: Path, name: str) -> Path:
    d = tmp_path / name
    d.mkdir()
    return d


def test_only_the_lpmsm_namespace_is_installed(installed):
    _, site, _ = installed
    ours = {p.name for p in site.iterdir() if "lpmsm" in p.name.lower()}
    assert ours == {"lpmsm", next(p.name for p in site.glob("lpmsm_cosim-*.dist-info"))}
    assert {p.name for p in (site / "lpmsm").iterdir()} >= {"orchestrator", "fmus", "paper", "scenarios", "sweeps"}
    for generic in ("orchestrator", "fmus", "paper", "scenarios", "sweeps", "build"):
        assert not (site / generic).exists(), generic
    assert (site / "lpmsm" / "scenarios" / "fig7d-proposed.yaml").is_file()
    assert (site / "lpmsm" / "scenarios" / "parts" / "proposed.yaml").is_file()


def test_report_from_an_empty_directory(installed, tmp_path):
    bin_dir, site, env = installed
    work = _empty_dir(tmp_path, "work")
    proc = _run([bin_dir / "lpmsm", "report"], cwd=work, env=env)
    assert "report written to report/report.md (27 cases" in proc.stdout
    assert [p.name for p in work.iterdir()] == ["report"]
    assert (work / "report" / "report.md").read_text().startswith("# lpmsm-cosim against Su & Liaw (2006)")
    cache = Path(env["HOME"]) / ".cache" / "lpmsm-cosim" / "fmus"
    assert sorted(p.name for p in cache.glob("*.fmu")) == ["DisturbanceObserver.fmu", "LpmsmDqPlant.fmu",
                                                          "LpmsmPlant.fmu", "LpmsmTwoMassPlant.fmu",
                                                          "TwoDofController.fmu"]
    assert not list(site.rglob("*.fmu"))

    # a shipped scenario by name, from another empty directory: the same results as in the report
    # (whose 27 cases are the other shipped scenarios, run from site-packages)
    other = _empty_dir(tmp_path, "other")
    _run([bin_dir / "lpmsm", "run", "fig7d-proposed", "--out", "r", "--quiet"], cwd=other, env=env)
    for name in ("metrics.json", "signals.csv"):
        assert (other / "r" / name).read_bytes() == (work / "report" / "runs" / "fig7d" / name).read_bytes()
    # the one shipped scenario the report does not run
    _run([bin_dir / "lpmsm", "run", "base-closed-loop", "--out", "b", "--quiet"], cwd=other, env=env)
    assert json.loads((other / "b" / "run.json").read_text())["status"] == "complete"


def test_commands_from_an_empty_directory(installed, tmp_path):
    bin_dir, _, env = installed
    work = _empty_dir(tmp_path, "work")
    listed = _run([bin_dir / "lpmsm", "scenarios"], cwd=work, env=env).stdout.splitlines()
    assert len(listed) == 29 and any(line.startswith("fig7d-proposed ") for line in listed)
    checked = _run([bin_dir / "lpmsm", "check", "fig3a-deadtime-2ms"], cwd=work, env=env).stdout
    assert "fig3a-deadtime-2ms.yaml: ok (fig3a-deadtime-2ms)" in checked
    design = json.loads(_run([bin_dir / "lpmsm", "design", "--json"], cwd=work, env=env).stdout)
    assert design["Kvp"] == pytest.approx(2.40724, abs=1e-5)
    built = _run([bin_dir / "lpmsm", "build", "--out", "fmus"], cwd=work, env=env).stdout
    assert sorted(p.name for p in (work / "fmus").glob("*.fmu")) == ["DisturbanceObserver.fmu", "LpmsmDqPlant.fmu",
                                                                   "LpmsmPlant.fmu", "LpmsmTwoMassPlant.fmu",
                                                                   "TwoDofController.fmu"]
    assert "fmus/LpmsmPlant.fmu" in built
    env_dir = dict(env, LPMSM_FMU_DIR=str(tmp_path / "via-env"))
    _run([bin_dir / "lpmsm", "run", "fig3a-nominal-step", "--out", "r", "--quiet"], cwd=work, env=env_dir)
    assert (tmp_path / "via-env" / "LpmsmPlant.fmu").is_file()
    assert sorted(p.name for p in work.iterdir()) == ["fmus", "r"]


def test_a_sweep_from_an_empty_directory(installed, tmp_path):
    """`lpmsm sweep` on two local Dask workers from the installed package: the same metric as `lpmsm run`."""
    bin_dir, _, env = installed
    work = _empty_dir(tmp_path, "work")
    (work / "masses.yaml").write_text("base: fig7d-proposed\nvary:\n  - plant.M: [4.55, 13.65]\n"
                                      "metrics: [tracking_error_2norm]\n")
    out = _run([bin_dir / "lpmsm", "sweep", "masses.yaml", "--workers", "2", "--out", "s", "--quiet"],
               cwd=work, env=env).stdout
    assert "masses: 2 cases (2 ok)" in out
    rows = (work / "s" / "results.csv").read_text().splitlines()
    assert rows[0].startswith("case,case_hash,plant.M,tracking_error_2norm,status,")
    _run([bin_dir / "lpmsm", "run", "fig7d-proposed", "--out", "r", "--quiet"], cwd=work, env=env)
    single = json.loads((work / "r" / "metrics.json").read_text())["tracking_error_2norm"]["value"]
    case1 = next(r for r in rows[1:] if r.startswith("1,"))
    assert case1.split(",")[3] == repr(single)  # bit for bit, through the workers
    assert (work / "s" / "results.parquet").is_file()


def test_ssp_and_fmi3_from_an_empty_directory(installed, tmp_path):
    """`lpmsm export-ssp`, `lpmsm run system.ssp` and `lpmsm build --fmi 3` from the installed package."""
    bin_dir, _, env = installed
    work = _empty_dir(tmp_path, "work")
    _run([bin_dir / "lpmsm", "export-ssp", "fig7d-proposed", "-o", "fig7d.ssp"], cwd=work, env=env)
    _run([bin_dir / "lpmsm", "run", "fig7d.ssp", "--out", "from-ssp", "--quiet"], cwd=work, env=env)
    _run([bin_dir / "lpmsm", "run", "fig7d-proposed", "--out", "from-yaml", "--quiet"], cwd=work, env=env)
    for name in ("signals.csv", "metrics.json"):
        assert (work / "from-ssp" / name).read_bytes() == (work / "from-yaml" / name).read_bytes()
    _run([bin_dir / "lpmsm", "build", "--fmi", "3", "--out", "fmus3"], cwd=work, env=env)
    assert sorted(p.name for p in (work / "fmus3").glob("*.fmu")) == ["DisturbanceObserver3.fmu", "LpmsmPlant3.fmu",
                                                                    "TwoDofController3.fmu"]
