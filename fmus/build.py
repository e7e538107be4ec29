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

A built FMU ``<out>/<Model>.fmu`` is stamped with the sha256 of everything it is
built from (:func:`source_digest`) in ``<out>/<Model>.fmu.sources``: it is stale
when that stamp differs, so one cache folder serves any install and any
checkout.  Each build writes a temporary file and renames it into place, so
processes building the same FMU at once never see a partial file.  pythonfmu 0.7.0's
linux64 binary is corrected in every built FMU by :mod:`lpmsm.fmus.pythonfmu_patch`
(fmi2Discard no longer reported as terminated; no use after free at process exit).
"""
from __future__ import annotations

import functools
import hashlib
import json
import os
import subprocess
import sys
import tempfile
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path

from lpmsm.fmus.pythonfmu_patch import patch_fmu

__all__ = ["FmuSource", "BUILTIN", "fmu_path", "source_digest", "is_stale", "build", "ensure_built", "build_all"]

HERE = Path(__file__).resolve().parent
STAMP_SUFFIX = ".sources"
#: Fixes applied to pythonfmu's linux64 binary in every built FMU (part of every FMU's digest).
PATCH_MODULE = HERE / "pythonfmu_patch.py"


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
        shared={"lpmsm_plant_slave": HERE / "lpmsm_slave_common.py",
                "lpmsm_plant_paper_values": HERE / "lpmsm_paper_values.py"},
    ),
    "controller": FmuSource(
        model="TwoDofController",
        script=HERE / "controller" / "lpmsm_controller_fmu.py",
        project_files=(HERE / "controller" / "lpmsm_controller_model.py",
                       HERE / "controller" / "lpmsm_controller_filters.py"),
        documentation=HERE / "controller" / "documentation",
        shared={"lpmsm_controller_slave": HERE / "lpmsm_slave_common.py",
                "lpmsm_controller_paper_values": HERE / "lpmsm_paper_values.py"},
    ),
    "observer": FmuSource(
        model="DisturbanceObserver",
        script=HERE / "observer" / "lpmsm_observer_fmu.py",
        project_files=(HERE / "observer" / "lpmsm_observer_model.py",),
        documentation=HERE / "observer" / "documentation",
        shared={"lpmsm_observer_slave": HERE / "lpmsm_slave_common.py",
                "lpmsm_observer_paper_values": HERE / "lpmsm_paper_values.py"},
    ),
    # A plant with a resonance (docs/fmus.md, "Replacing the plant"): the rigid plant's model is shipped
    # as a shared module, its current loop reused, not copied; it finds the paper values by its own name.
    "two_mass_plant": FmuSource(
        model="LpmsmTwoMassPlant",
        script=HERE / "two_mass" / "lpmsm_two_mass_fmu.py",
        project_files=(HERE / "two_mass" / "lpmsm_two_mass_model.py",),
        documentation=HERE / "two_mass" / "documentation",
        shared={"lpmsm_two_mass_slave": HERE / "lpmsm_slave_common.py",
                "lpmsm_two_mass_rigid_model": HERE / "plant" / "lpmsm_plant_model.py",
                "lpmsm_two_mass_rigid_paper_values": HERE / "lpmsm_paper_values.py"},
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


def fmu_path(name: str, out_dir: Path | str) -> Path:
    """Path of the built FMU file of built-in FMU ``name`` in ``out_dir``."""
    return Path(out_dir) / f"{_source(name).model}.fmu"


def source_digest(name: str) -> str:
    """sha256 of what FMU ``name`` is built from: pythonfmu's version, module names, file contents, binary patches."""
    src = _source(name)
    h = hashlib.sha256(f"pythonfmu {_pythonfmu_version()}\n{src.model}\n".encode())
    shipped = [(src.script.name, src.script), *((p.name, p) for p in src.project_files),
               *((f"{m}.py", p) for m, p in src.shared.items()),
               *((f"documentation/{p.relative_to(src.documentation)}", p)
                 for p in sorted(src.documentation.rglob("*")) if p.is_file()),
               ("binary patches", PATCH_MODULE)]
    for shipped_as, path in shipped:
        data = path.read_bytes()
        h.update(f"{shipped_as}\n{len(data)}\n".encode())
        h.update(data)
    return h.hexdigest()


@functools.cache
def _pythonfmu_version() -> str:
    from importlib.metadata import version

    return version("pythonfmu")


def _stamp(target: Path) -> Path:
    return target.with_name(target.name + STAMP_SUFFIX)


def is_stale(name: str, out_dir: Path | str) -> bool:
    """True when the FMU is missing or was built from other sources than the current ones."""
    target = fmu_path(name, out_dir)
    try:
        return not target.is_file() or _stamp(target).read_text().strip() != source_digest(name)
    except OSError:
        return True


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


def build(name: str, out_dir: Path | str) -> Path:
    """Build built-in FMU ``name`` into ``out_dir`` and return the FMU's path.

    Raises
    ------
    RuntimeError
        If pythonfmu fails; the message carries pythonfmu's last output line.
    """
    src = _source(name)
    target = fmu_path(name, out_dir)
    target.parent.mkdir(parents=True, exist_ok=True)
    digest = source_digest(name)
    fd, tmp = tempfile.mkstemp(prefix=f".{src.model}-", suffix=".fmu", dir=target.parent)
    os.close(fd)
    try:
        job = {"script": str(src.script), "dest": tmp, "docs": str(src.documentation),
               "files": [str(p) for p in src.project_files], "shared": {k: str(p) for k, p in src.shared.items()}}
        cmd = [sys.executable, "-c", _BUILD_CODE, json.dumps(job)]
        proc = subprocess.run(cmd, capture_output=True, text=True)
        if proc.returncode != 0 or not Path(tmp).stat().st_size:
            lines = (proc.stderr or proc.stdout).strip().splitlines() or ["no output"]
            raise RuntimeError(f"building FMU {name!r} ({src.script.name}) failed: {lines[-1]}")
        patch_fmu(tmp, src.model)
        os.replace(tmp, target)
        _write_atomic(_stamp(target), digest + "\n")
    finally:
        Path(tmp).unlink(missing_ok=True)
    return target


def _write_atomic(path: Path, text: str) -> None:
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}-", dir=path.parent)
    with os.fdopen(fd, "w") as f:
        f.write(text)
    os.replace(tmp, path)


def ensure_built(name: str, out_dir: Path | str) -> Path:
    """Return the path of FMU ``name`` in ``out_dir``, building it first if missing or stale."""
    return build(name, out_dir) if is_stale(name, out_dir) else fmu_path(name, out_dir)


def build_all(out_dir: Path | str, *, force: bool = True) -> dict[str, Path]:
    """Build every built-in FMU (only stale ones unless ``force``); return name -> path."""
    return {name: (build(name, out_dir) if force else ensure_built(name, out_dir)) for name in BUILTIN}
