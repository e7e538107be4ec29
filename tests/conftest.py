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


def _built(name: str):
    """A session fixture ``<name>_fmu``: the built-in FMU ``name``, freshly built into the session's folder."""
    @pytest.fixture(scope="session", name=f"{name}_fmu")
    def fixture(fmu_dir) -> Path:
        return fmu_build.ensure_built(name, fmu_dir)

    fixture.__doc__ = f"Freshly built {fmu_build.fmu_path(name, '.').name}."
    return fixture


# the FMI 2.0 built-ins the tests use: plant_fmu, controller_fmu, ..., dq_plant_fmu
plant_fmu = _built("plant")
controller_fmu = _built("controller")
observer_fmu = _built("observer")
identifier_fmu = _built("identifier")
two_mass_plant_fmu = _built("two_mass_plant")
dq_plant_fmu = _built("dq_plant")
