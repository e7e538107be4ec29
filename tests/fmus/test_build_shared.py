"""fmus.build: a shared module ships into each FMU under that FMU's own module name."""
from __future__ import annotations

import zipfile
from pathlib import Path

import pytest

from lpmsm.fmus import build as fmu_build

SHARED = Path(fmu_build.__file__).resolve().with_name("lpmsm_slave_common.py")


def _resources(fmu: Path) -> dict[str, bytes]:
    with zipfile.ZipFile(fmu) as z:
        return {Path(n).name: z.read(n) for n in z.namelist()
                if n.startswith("resources/") and n.count("/") == 1 and n.endswith(".py")}


@pytest.mark.parametrize("name, module", [("controller", "lpmsm_controller_slave"),
                                          ("observer", "lpmsm_observer_slave")])
def test_the_shared_source_ships_under_the_fmus_own_name(request, name, module):
    files = _resources(request.getfixturevalue(f"{name}_fmu"))
    assert files[f"{module}.py"] == SHARED.read_bytes()
    assert SHARED.name not in files
    assert SHARED in fmu_build.BUILTIN[name].sources()  # so an edit of it makes the FMU stale


def test_the_plant_ships_no_shared_module(plant_fmu):
    assert sorted(_resources(plant_fmu)) == ["lpmsm_plant_fmu.py", "lpmsm_plant_model.py"]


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
