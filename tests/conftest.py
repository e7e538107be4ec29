"""Shared fixtures: the project's FMUs are built once per test session into a temporary folder."""
from __future__ import annotations

from pathlib import Path

import pytest

from lpmsm.fmus import build as fmu_build

REPO = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="session")
def fmu_dir(tmp_path_factory) -> Path:
    """Folder into which the session's FMUs are built (each on first use)."""
    return tmp_path_factory.mktemp("fmus")


@pytest.fixture(scope="session")
def plant_fmu(fmu_dir) -> Path:
    """Freshly built LpmsmPlant.fmu."""
    return fmu_build.ensure_built("plant", fmu_dir)


@pytest.fixture(scope="session")
def controller_fmu(fmu_dir) -> Path:
    """Freshly built TwoDofController.fmu."""
    return fmu_build.ensure_built("controller", fmu_dir)


@pytest.fixture(scope="session")
def observer_fmu(fmu_dir) -> Path:
    """Freshly built DisturbanceObserver.fmu."""
    return fmu_build.ensure_built("observer", fmu_dir)


@pytest.fixture(scope="session")
def identifier_fmu(fmu_dir) -> Path:
    """Freshly built ParameterIdentifier.fmu."""
    return fmu_build.ensure_built("identifier", fmu_dir)


@pytest.fixture(scope="session")
def two_mass_plant_fmu(fmu_dir) -> Path:
    """Freshly built LpmsmTwoMassPlant.fmu (the example of a replacement plant)."""
    return fmu_build.ensure_built("two_mass_plant", fmu_dir)


@pytest.fixture(scope="session")
def dq_plant_fmu(fmu_dir) -> Path:
    """Freshly built LpmsmDqPlant.fmu (the detailed plant: dq frame, inverter, cogging, friction)."""
    return fmu_build.ensure_built("dq_plant", fmu_dir)
