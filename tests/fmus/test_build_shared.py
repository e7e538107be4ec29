"""fmus.build: a shared module ships into each FMU under that FMU's own module name."""
from __future__ import annotations

import zipfile
from pathlib import Path

import pytest

from lpmsm.fmus import build as fmu_build

SHARED = Path(fmu_build.__file__).resolve().with_name("lpmsm_slave_common.py")
VALUES = Path(fmu_build.__file__).resolve().with_name("lpmsm_paper_values.py")
RIGID = Path(fmu_build.__file__).resolve().parent / "plant" / "lpmsm_plant_model.py"
OBSERVER_MODEL = Path(fmu_build.__file__).resolve().parent / "observer" / "lpmsm_observer_model.py"


def _resources(fmu: Path) -> dict[str, bytes]:
    with zipfile.ZipFile(fmu) as z:
        return {Path(n).name: z.read(n) for n in z.namelist()
                if n.startswith("resources/") and n.count("/") == 1 and n.endswith(".py")}


@pytest.mark.parametrize("name, module, shared", [
    ("plant", "lpmsm_plant_slave", SHARED),
    ("controller", "lpmsm_controller_slave", SHARED),
    ("observer", "lpmsm_observer_slave", SHARED),
    ("plant", "lpmsm_plant_paper_values", VALUES),
    ("controller", "lpmsm_controller_paper_values", VALUES),
    ("observer", "lpmsm_observer_paper_values", VALUES),
    ("identifier", "lpmsm_identifier_slave", SHARED),
    ("identifier", "lpmsm_identifier_observer_paper_values", VALUES),
    ("identifier", "lpmsm_identifier_observer_model", OBSERVER_MODEL),
    ("two_mass_plant", "lpmsm_two_mass_rigid_slave", SHARED),
    ("two_mass_plant", "lpmsm_two_mass_rigid_paper_values", VALUES),
    ("two_mass_plant", "lpmsm_two_mass_rigid_model", RIGID),
    ("two_mass_plant", "lpmsm_two_mass_rigid_fmu", RIGID.with_name("lpmsm_plant_fmu.py")),
    ("dq_plant", "lpmsm_dq_rigid_slave", SHARED),
    ("dq_plant", "lpmsm_dq_rigid_paper_values", VALUES),
    ("dq_plant", "lpmsm_dq_rigid_model", RIGID),
    ("dq_plant", "lpmsm_dq_rigid_fmu", RIGID.with_name("lpmsm_plant_fmu.py")),
])
def test_the_shared_source_ships_under_the_fmus_own_name(request, name, module, shared):
    files = _resources(request.getfixturevalue(f"{name}_fmu"))
    assert files[f"{module}.py"] == shared.read_bytes()
    assert shared.name not in files
    assert shared in fmu_build.BUILTIN[name].sources()  # so an edit of it makes the FMU stale


@pytest.mark.parametrize("name, modules", [
    ("plant", ["lpmsm_plant_fmu", "lpmsm_plant_model", "lpmsm_plant_paper_values", "lpmsm_plant_slave"]),
    ("controller", ["lpmsm_controller_filters", "lpmsm_controller_fmu", "lpmsm_controller_model",
                    "lpmsm_controller_paper_values", "lpmsm_controller_slave"]),
    ("observer", ["lpmsm_observer_fmu", "lpmsm_observer_model", "lpmsm_observer_paper_values",
                  "lpmsm_observer_slave"]),
    ("identifier", ["lpmsm_identifier_fmu", "lpmsm_identifier_observer_model",
                    "lpmsm_identifier_observer_paper_values", "lpmsm_identifier_slave"]),
    ("two_mass_plant", ["lpmsm_two_mass_fmu", "lpmsm_two_mass_model", "lpmsm_two_mass_rigid_fmu",
                        "lpmsm_two_mass_rigid_model", "lpmsm_two_mass_rigid_paper_values",
                        "lpmsm_two_mass_rigid_slave"]),
    ("dq_plant", ["lpmsm_dq_plant_fmu", "lpmsm_dq_plant_model", "lpmsm_dq_plant_pwm", "lpmsm_dq_rigid_fmu",
                  "lpmsm_dq_rigid_model", "lpmsm_dq_rigid_paper_values", "lpmsm_dq_rigid_slave"]),
])
def test_each_fmu_ships_exactly_its_modules(request, name, modules):
    """Nothing else rides along (the controller ships no offline design module, no numpy/scipy code)."""
    assert sorted(_resources(request.getfixturevalue(f"{name}_fmu"))) == [f"{m}.py" for m in modules]


def test_no_module_name_is_shipped_by_two_fmus():
    names = [m for src in fmu_build.BUILTIN.values() for m in src.module_names()]
    assert len(names) == len(set(names))
    doc = Path("doc")
    a = fmu_build.FmuSource(model="A", script=Path("lpmsm_a_fmu.py"), project_files=(), documentation=doc,
                            shared={"lpmsm_slave": SHARED})
    b = fmu_build.FmuSource(model="B", script=Path("lpmsm_b_fmu.py"), project_files=(), documentation=doc,
                            shared={"lpmsm_slave": SHARED})
    with pytest.raises(ValueError, match="module 'lpmsm_slave' is shipped by FMU 'a' and by 'b'"):
        fmu_build._check_module_names({"a": a, "b": b})
    with pytest.raises(ValueError, match="shared module name 'lpmsm-slave' is not a Python identifier"):
        fmu_build.FmuSource(model="C", script=Path("c.py"), project_files=(), documentation=doc,
                            shared={"lpmsm-slave": SHARED})
