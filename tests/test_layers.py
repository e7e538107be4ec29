"""The import direction: the generic engine imports nothing of the paper's application or of the FMU sources.

Imports are read from the source with :mod:`ast` (``import``/``from`` at any depth, relative ones
resolved), so a lazy import inside a function counts as much as one at the top.
"""
from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
#: Folder -> import name of the package it holds (pyproject.toml's package-dir).
PACKAGES = {"orchestrator": "lpmsm.orchestrator", "fmus": "lpmsm.fmus", "paper": "lpmsm.paper"}


def imports(path: Path, package: str) -> set[str]:
    """Every module name imported by ``path`` (a module of ``package``)."""
    found = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            found.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[: len(package.split(".")) - node.level + 1]
                module = ".".join(base + ([node.module] if node.module else []))
            else:
                module = node.module
            found.add(module)
            found.update(f"{module}.{a.name}" for a in node.names)
    return found


def package_of(path: Path) -> str:
    rel = path.relative_to(REPO)
    return ".".join([PACKAGES[rel.parts[0]], *rel.parts[1:-1]])


def modules(folder: str) -> list[Path]:
    return sorted((REPO / folder).rglob("*.py"))


def offending(folder: str, forbidden: tuple[str, ...]) -> dict[str, list[str]]:
    out = {}
    for path in modules(folder):
        bad = sorted(m for m in imports(path, package_of(path))
                     if any(m == f or m.startswith(f + ".") or (f.endswith("_") and m.startswith(f)) for f in forbidden))
        if bad:
            out[str(path.relative_to(REPO))] = bad
    return out


def test_imports_are_read_from_the_source():
    path = REPO / "paper" / "plugin.py"
    found = imports(path, package_of(path))
    assert "lpmsm.fmus.build" in found and "lpmsm.orchestrator.plugins.Plugin" in found
    assert offending("paper", ("lpmsm.fmus",))["paper/plugin.py"] == ["lpmsm.fmus", "lpmsm.fmus.build"]


def test_the_engine_imports_neither_the_application_nor_the_fmu_sources():
    assert modules("orchestrator")
    # lpmsm_* are the FMUs' own top-level module names (lpmsm_plant_model, ...)
    assert offending("orchestrator", ("lpmsm.paper", "lpmsm.fmus", "lpmsm_")) == {}


def test_the_fmu_sources_import_neither_the_engine_nor_the_application():
    assert offending("fmus", ("lpmsm.orchestrator", "lpmsm.paper")) == {}


@pytest.mark.parametrize("module", ["lpmsm.orchestrator.runner", "lpmsm.orchestrator.cli",
                                    "lpmsm.orchestrator.plotting", "lpmsm.orchestrator.fmu_unit"])
def test_importing_the_engine_loads_no_application(module):
    code = (f"import sys, {module}; "
            "print(sorted(m for m in sys.modules if m.startswith(('lpmsm.paper', 'lpmsm.fmus', 'scipy'))))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "[]"
