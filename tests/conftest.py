"""Shared fixtures: the project's FMUs are built once per test session into a temporary folder."""
from __future__ import annotations

from pathlib import Path

import pytest

from fmus import build as fmu_build

REPO = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="session")
def fmu_dir(tmp_path_factory) -> Path:
    """Folder holding freshly built copies of all three built-in FMUs."""
    out = tmp_path_factory.mktemp("fmus")
    fmu_build.build_all(out, force=True)
    return out


@pytest.fixture(scope="session")
def plant_fmu(fmu_dir) -> Path:
    return fmu_build.fmu_path("plant", fmu_dir)


@pytest.fixture(scope="session")
def controller_fmu(fmu_dir) -> Path:
    return fmu_build.fmu_path("controller", fmu_dir)


@pytest.fixture(scope="session")
def observer_fmu(fmu_dir) -> Path:
    return fmu_build.fmu_path("observer", fmu_dir)
