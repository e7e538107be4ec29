"""Build the project's three FMUs with pythonfmu, and rebuild them when stale.

Each built-in FMU is described by one :class:`FmuSource`: the pythonfmu script
that declares the ``Fmi2Slave`` subclass, the pure-math helper modules shipped
beside it as project files, modules shared between FMUs, and a
``documentation/`` folder.  Every module name is unique to its FMU, since
pythonfmu FMUs share the host's ``sys.modules``: a shared module has one
source file in the project and is copied into each FMU under a name of that
FMU's own (e.g. ``fmus/lpmsm_slave_common.py`` becomes
``lpmsm_controller_slave`` in the controller and ``lpmsm_observer_slave`` in
the observer).

Builds run in a child interpreter, so building never imports FMU code into
the caller's process.
"""
from __future__ import annotations

import json
import subprocess
import sys
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path

__all__ = ["FmuSource", "BUILTIN", "DEFAULT_OUT", "fmu_path", "is_stale", "build", "ensure_built", "build_all"]

HERE = Path(__file__).resolve().parent
DEFAULT_OUT = Path("build") / "fmus"


@dataclass(frozen=True, slots=True, kw_only=True)
class FmuSource:
    """Sources of one built-in FMU.

    Parameters
    ----------
    model : str
        Model name of the FMU (the ``Fmi2Slave`` class name and FMU file stem).
    script : Path
        The pythonfmu script declaring the slave class.
    project_files : tuple of Path
        Helper modules shipped inside the FMU next to the script, under their own names.
    documentation : Path
        Folder copied to the FMU's ``documentation/`` (must hold ``index.html``).
    shared : mapping of str to Path
        Modules whose source is shared with other FMUs: module name inside this
        FMU -> source file.  Each is shipped as ``<name>.py``; the name must be
        unique to this FMU.
    """

    model: str
    script: Path
    project_files: tuple[Path, ...]
    documentation: Path
    shared: Mapping[str, Path] = field(default_factory=dict)

    def __post_init__(self) -> None:
        for name in self.shared:
            if not name.isidentifier():
                raise ValueError(f"FMU {self.model}: shared module name {name!r} is not a Python identifier")

    def module_names(self) -> tuple[str, ...]:
        """Names of the top-level modules the FMU ships (script, project files, shared modules)."""
        return (self.script.stem, *(p.stem for p in self.project_files), *self.shared)

    def sources(self) -> tuple[Path, ...]:
        """All files whose change makes a built FMU stale."""
        docs = tuple(sorted(p for p in self.documentation.rglob("*") if p.is_file()))
        return (self.script, *self.project_files, *self.shared.values(), *docs)


BUILTIN: dict[str, FmuSource] = {
    "plant": FmuSource(
        model="LpmsmPlant",
        script=HERE / "plant" / "lpmsm_plant_fmu.py",
        project_files=(HERE / "plant" / "lpmsm_plant_model.py",),
        documentation=HERE / "plant" / "documentation",
    ),
    "controller": FmuSource(
        model="TwoDofController",
        script=HERE / "controller" / "lpmsm_controller_fmu.py",
        project_files=(HERE / "controller" / "lpmsm_controller_model.py",
                       HERE / "controller" / "lpmsm_design.py"),
        documentation=HERE / "controller" / "documentation",
        shared={"lpmsm_controller_slave": HERE / "lpmsm_slave_common.py"},
    ),
    "observer": FmuSource(
        model="DisturbanceObserver",
        script=HERE / "observer" / "lpmsm_observer_fmu.py",
        project_files=(HERE / "observer" / "lpmsm_observer_model.py",),
        documentation=HERE / "observer" / "documentation",
        shared={"lpmsm_observer_slave": HERE / "lpmsm_slave_common.py"},
    ),
}


def _check_module_names(sources: Mapping[str, FmuSource]) -> None:
    """Raise ValueError when one module name is shipped twice, in one FMU or by two."""
    owner: dict[str, str] = {}
    for fmu, src in sources.items():
        for module in src.module_names():
            if module in owner:
                raise ValueError(f"module {module!r} is shipped by FMU {owner[module]!r} and by {fmu!r}; "
                                 "pythonfmu FMUs share sys.modules, so every module name must be unique")
            owner[module] = fmu


_check_module_names(BUILTIN)


def _source(name: str) -> FmuSource:
    try:
        return BUILTIN[name]
    except KeyError:
        raise ValueError(f"unknown built-in FMU {name!r}; expected one of {sorted(BUILTIN)}") from None


def fmu_path(name: str, out_dir: Path | str = DEFAULT_OUT) -> Path:
    """Path of the built FMU file of built-in FMU ``name`` in ``out_dir``."""
    return Path(out_dir) / f"{_source(name).model}.fmu"


def is_stale(name: str, out_dir: Path | str = DEFAULT_OUT) -> bool:
    """True when the FMU is missing or older than any of its sources."""
    target = fmu_path(name, out_dir)
    if not target.exists():
        return True
    built = target.stat().st_mtime
    return any(p.stat().st_mtime > built for p in _source(name).sources())


# Run in the child interpreter.  Shared modules are copied under their FMU-specific names into a
# temporary folder on sys.path: pythonfmu imports the script (and so its imports) before packing.
_BUILD_CODE = """
import json, shutil, sys, tempfile
from pathlib import Path
from pythonfmu.builder import FmuBuilder
job = json.loads(sys.argv[1])
with tempfile.TemporaryDirectory(prefix="lpmsm_shared_") as tmp:
    files = list(job["files"])
    for name, source in job["shared"].items():
        target = Path(tmp) / (name + ".py")
        shutil.copyfile(source, target)
        files.append(str(target))
    sys.path.insert(0, tmp)
    FmuBuilder.build_FMU(job["script"], dest=job["dest"], project_files=files, documentation_folder=job["docs"])
"""


def build(name: str, out_dir: Path | str = DEFAULT_OUT) -> Path:
    """Build built-in FMU ``name`` into ``out_dir`` and return the FMU's path.

    Raises
    ------
    RuntimeError
        If pythonfmu fails; the message carries pythonfmu's last output line.
    """
    src = _source(name)
    target = fmu_path(name, out_dir)
    target.parent.mkdir(parents=True, exist_ok=True)
    job = {"script": str(src.script), "dest": str(target), "docs": str(src.documentation),
           "files": [str(p) for p in src.project_files], "shared": {k: str(p) for k, p in src.shared.items()}}
    cmd = [sys.executable, "-c", _BUILD_CODE, json.dumps(job)]
    proc = subprocess.run(cmd, capture_output=True, text=True)
    if proc.returncode != 0 or not target.exists():
        lines = (proc.stderr or proc.stdout).strip().splitlines() or ["no output"]
        raise RuntimeError(f"building FMU {name!r} ({src.script.name}) failed: {lines[-1]}")
    return target


def ensure_built(name: str, out_dir: Path | str = DEFAULT_OUT) -> Path:
    """Return the path of FMU ``name``, building it first if missing or stale."""
    return build(name, out_dir) if is_stale(name, out_dir) else fmu_path(name, out_dir)


def build_all(out_dir: Path | str = DEFAULT_OUT, *, force: bool = True) -> dict[str, Path]:
    """Build every built-in FMU (only stale ones unless ``force``); return name -> path."""
    return {name: (build(name, out_dir) if force else ensure_built(name, out_dir)) for name in BUILTIN}
