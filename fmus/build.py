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
(fmi2Discard no longer reported as terminated; no use after free at process exit), and so is
pythonfmu3 0.3.4's x86_64-linux binary (the same use after free).

The FMI 3.0 builds (``plant3``, ``controller3``, ``observer3``; :func:`names` ``(3)``) are built with
pythonfmu3 from the same files: a thin script per FMU (``fmus/<fmu>/lpmsm_<fmu>3_fmu.py``) whose
class subclasses the FMI 2.0 slave, which it imports from a package of its own
(``FmuSource.package``, e.g. ``lpmsm_plant3``) holding the FMI 2.0 script, the model modules and
the shared modules at their paths in ``fmus/``; that package's ``__init__`` sets ``FMI_VERSION = 3``,
which makes its ``lpmsm_slave_common`` build on pythonfmu3.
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

__all__ = ["FmuSource", "BUILTIN", "names", "fmu_path", "source_digest", "is_stale", "build", "ensure_built",
           "build_all"]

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
    fmi_version : int
        2 (built with pythonfmu) or 3 (built with pythonfmu3).
    package : str
        FMI 3.0 builds: the project files are shipped inside a package of this name, at their
        paths relative to ``fmus/`` (so the FMI 2.0 scripts and models import each other as in
        ``lpmsm.fmus``), with an ``__init__.py`` saying ``FMI_VERSION = 3``; the name must be
        unique to this FMU.
    """

    model: str
    script: Path
    project_files: tuple[Path, ...]
    documentation: Path
    shared: Mapping[str, Path] = field(default_factory=dict)
    fmi_version: int = 2
    package: str = ""

    def __post_init__(self) -> None:
        for name in self.shared:
            if not name.isidentifier():
                raise ValueError(f"FMU {self.model}: shared module name {name!r} is not a Python identifier")

    def module_names(self) -> tuple[str, ...]:
        """Names of the top-level modules the FMU ships (script, project files or package, shared modules)."""
        if self.package:
            return (self.script.stem, self.package, *self.shared)
        return (self.script.stem, *(p.stem for p in self.project_files), *self.shared)

    def shipped_names(self) -> tuple[tuple[str, Path], ...]:
        """(path inside the FMU's resources, source file) of the project files and shared modules."""
        files = tuple((f"{self.package}/{p.relative_to(HERE).as_posix()}" if self.package else p.name, p)
                      for p in self.project_files)
        return (*files, *((f"{m}.py", p) for m, p in self.shared.items()))

    def sources(self) -> tuple[Path, ...]:
        """All files whose change makes a built FMU stale."""
        docs = tuple(sorted(p for p in self.documentation.rglob("*") if p.is_file()))
        return (self.script, *self.project_files, *self.shared.values(), *docs)


def _rigid_plant(prefix: str) -> dict[str, Path]:
    """The shared modules of a plant that subclasses LpmsmPlant's slave: the rigid plant's script, model, slave
    layer and paper values as ``<prefix>_fmu``, ``_model``, ``_slave``, ``_paper_values``."""
    return {f"{prefix}_fmu": HERE / "plant" / "lpmsm_plant_fmu.py",
            f"{prefix}_model": HERE / "plant" / "lpmsm_plant_model.py",
            f"{prefix}_slave": HERE / "lpmsm_slave_common.py",
            f"{prefix}_paper_values": HERE / "lpmsm_paper_values.py"}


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
    # The observer's identifier as its own step ahead of the controller (issue 13): the observer's model
    # module is shipped as a shared module under this FMU's own name, not copied.
    "identifier": FmuSource(
        model="ParameterIdentifier",
        script=HERE / "identifier" / "lpmsm_identifier_fmu.py",
        project_files=(),
        documentation=HERE / "identifier" / "documentation",
        shared={"lpmsm_identifier_slave": HERE / "lpmsm_slave_common.py",
                "lpmsm_identifier_observer_model": HERE / "observer" / "lpmsm_observer_model.py",
                "lpmsm_identifier_observer_paper_values": HERE / "lpmsm_paper_values.py"},
    ),
    # A plant with a resonance (docs/fmus.md, "Replacing the plant"): a subclass of the rigid plant's slave,
    # whose model reuses the rigid model's current loop; the rigid script, model, slave layer and paper values
    # are shipped under names of its own, so nothing is copied.
    "two_mass_plant": FmuSource(
        model="LpmsmTwoMassPlant",
        script=HERE / "two_mass" / "lpmsm_two_mass_fmu.py",
        project_files=(HERE / "two_mass" / "lpmsm_two_mass_model.py",),
        documentation=HERE / "two_mass" / "documentation",
        shared=_rigid_plant("lpmsm_two_mass_rigid"),
    ),
    # The detailed plant (docs/fmus.md, "The dq-frame plant"): a subclass of the rigid plant's slave, whose
    # script, model, slave layer and paper values it ships under names of its own, so nothing is copied.
    "dq_plant": FmuSource(
        model="LpmsmDqPlant",
        script=HERE / "plant" / "lpmsm_dq_plant_fmu.py",
        project_files=(HERE / "plant" / "lpmsm_dq_plant_model.py", HERE / "plant" / "lpmsm_dq_plant_pwm.py"),
        documentation=HERE / "plant" / "dq_documentation",
        shared=_rigid_plant("lpmsm_dq_rigid"),
    ),
}

#: The FMI 3.0 builds of the three (``lpmsm build --fmi 3``; scenarios: ``fmu: plant3`` ...), built with
#: pythonfmu3 from the same sources: the FMI 2.0 script and the model, shipped in a package of their own.
#: The identifier's package also holds the observer's model, and the dq plant's the rigid plant's script and
#: model, which their FMI 2.0 builds ship as shared modules.
_FMI3_EXTRA = {"identifier": (HERE / "observer" / "lpmsm_observer_model.py",),
               "dq_plant": (HERE / "plant" / "lpmsm_plant_fmu.py", HERE / "plant" / "lpmsm_plant_model.py")}
for _name in ("plant", "controller", "observer", "identifier", "dq_plant"):
    _src = BUILTIN[_name]
    _dir = _src.script.parent
    BUILTIN[f"{_name}3"] = FmuSource(
        model=f"{_src.model}3", script=_dir / f"lpmsm_{_name}3_fmu.py",
        project_files=(_src.script, *_src.project_files, *_FMI3_EXTRA.get(_name, ()),
                       HERE / "lpmsm_slave_common.py", HERE / "lpmsm_paper_values.py"),
        documentation=_src.documentation, fmi_version=3, package=f"lpmsm_{_name}3")
del _name, _src, _dir

#: ``__init__.py`` of every package of an FMI 3.0 build (read by ``lpmsm_slave_common``).
FMI3_PACKAGE_INIT = '"""The modules of one FMI 3.0 build (lpmsm.fmus.build)."""\nFMI_VERSION = 3\n'


def names(fmi_version: int = 2) -> tuple[str, ...]:
    """Names of the built-in FMUs of one FMI version (2: plant, controller, observer; 3: plant3, ...)."""
    return tuple(name for name, src in BUILTIN.items() if src.fmi_version == fmi_version)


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
    tool = _BUILDER[src.fmi_version]
    h = hashlib.sha256(f"{tool} {_pythonfmu_version(tool)}\n{src.model}\n".encode())
    shipped = [(src.script.name, src.script), *src.shipped_names(),
               *((f"documentation/{p.relative_to(src.documentation)}", p)
                 for p in sorted(src.documentation.rglob("*")) if p.is_file()),
               ("binary patches", PATCH_MODULE)]
    for shipped_as, path in shipped:
        data = path.read_bytes()
        h.update(f"{shipped_as}\n{len(data)}\n".encode())
        h.update(data)
    if src.package:
        h.update(f"{src.package}/__init__.py\n{FMI3_PACKAGE_INIT}".encode())
    return h.hexdigest()


#: The package that builds the FMUs of each FMI version.
_BUILDER = {2: "pythonfmu", 3: "pythonfmu3"}


@functools.cache
def _pythonfmu_version(tool: str = "pythonfmu") -> str:
    from importlib.metadata import version

    return version(tool)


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
# FMI 3.0 builds: the project files go into the package folder job["package"] (at their paths inside
# fmus/, with an __init__.py in every folder), which is then the one project file.
_BUILD_CODE = """
import importlib, json, shutil, sys, tempfile
from pathlib import Path
job = json.loads(sys.argv[1])
FmuBuilder = importlib.import_module(job["builder"] + ".builder").FmuBuilder
with tempfile.TemporaryDirectory(prefix="lpmsm_shared_") as tmp:
    files = list(job["files"])
    if job["package"]:
        root = Path(tmp) / job["package"]
        root.mkdir()
        (root / "__init__.py").write_text(job["init"])
        for inside, source in job["packaged"]:
            target = root / inside
            target.parent.mkdir(parents=True, exist_ok=True)
            (target.parent / "__init__.py").touch()
            shutil.copyfile(source, target)
        files = [str(root)]
    for name, source in job["shared"].items():
        target = Path(tmp) / (name + ".py")
        shutil.copyfile(source, target)
        files.append(str(target))
    sys.path.insert(0, tmp)
    if job["package"]:  # pythonfmu3 writes <dest folder>/<model>.fmu
        built = FmuBuilder.build_FMU(job["script"], dest=Path(tmp) / "out", project_files=files,
                                     documentation_folder=job["docs"])
        shutil.move(built, job["dest"])
    else:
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
               "files": [] if src.package else [str(p) for p in src.project_files],
               "shared": {k: str(p) for k, p in src.shared.items()}, "builder": _BUILDER[src.fmi_version],
               "package": src.package, "init": FMI3_PACKAGE_INIT,
               "packaged": [(p.relative_to(HERE).as_posix(), str(p)) for p in src.project_files] if src.package else []}
        cmd = [sys.executable, "-c", _BUILD_CODE, json.dumps(job)]
        proc = subprocess.run(cmd, capture_output=True, text=True)
        if proc.returncode != 0 or not Path(tmp).stat().st_size:
            lines = (proc.stderr or proc.stdout).strip().splitlines() or ["no output"]
            raise RuntimeError(f"building FMU {name!r} ({src.script.name}) failed: {lines[-1]}")
        patch_fmu(tmp, src.model, "linux64" if src.fmi_version == 2 else "x86_64-linux")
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


def build_all(out_dir: Path | str, *, force: bool = True, fmi_version: int = 2) -> dict[str, Path]:
    """Build every built-in FMU of ``fmi_version`` (only stale ones unless ``force``); return name -> path."""
    return {name: (build(name, out_dir) if force else ensure_built(name, out_dir)) for name in names(fmi_version)}
