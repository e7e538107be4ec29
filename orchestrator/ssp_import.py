"""Read an SSP 1.0 package as a scenario: ``lpmsm run system.ssp`` and ``lpmsm check system.ssp``.

The package (ours, :mod:`lpmsm.orchestrator.ssp_export`, or another tool's) is read into a scenario
mapping and then goes the normal way (:func:`~lpmsm.orchestrator.scenario_parse.parse_scenario`,
then the runner), so every check and message of a YAML scenario applies, naming the ``.ssp`` file:

1. ``SystemStructure.ssd``: each ``ssd:Component`` (an FMU, ``source`` inside the package) is an
   FMU instance of the same name; its parameter bindings (an ``.ssv`` file in the package or
   inline ``ssv:ParameterSet``, ``prefix`` stripped; on the system, names ``instance.variable``)
   give its start values; each ``ssd:Connection`` between two components is a connection, an
   ``ssc:LinearTransformation`` its gain and offset; ``ssd:DefaultExperiment`` the stop time
   (the start time must be 0); libcosim's ``osp:StepSizeHint`` / ``osp:FixedStepAlgorithm``
   annotations, if present, the communication steps.
2. Our annotation (:data:`~lpmsm.orchestrator.ssp_export.ANNOTATION_TYPE`), if present, is merged on top.
3. The overlay scenario (``--scenario overlay.yaml``), if given, is merged on top of that: steps,
   inputs, recording, metrics, or anything else (a key set to null removes it, as with includes).

The package's files are extracted once into a work folder (default ``<FMU cache>/ssp/<digest>``,
:func:`~lpmsm.orchestrator.plugins.default_fmu_dir`), named by the package's sha256, and reused.
What cannot be read is one line naming the package and what is wrong (bad zip, no SSD, invalid
XML, an unknown component source, nested systems, parameter mappings, ...).
"""
from __future__ import annotations

import hashlib
import os
import shutil
import tempfile
import zipfile
from pathlib import Path, PurePosixPath
from typing import Iterable
from xml.etree import ElementTree as ET

from lpmsm.orchestrator import plugins
from lpmsm.orchestrator.errors import ScenarioError, short
from lpmsm.orchestrator.problems import KeyPath
from lpmsm.orchestrator.scenario import Scenario
from lpmsm.orchestrator.scenario_files import load_merged, merge_tracked, parse_yaml
from lpmsm.orchestrator.scenario_parse import RUN_NAME, parse_scenario
from lpmsm.orchestrator.ssp_export import ANNOTATION_NS, ANNOTATION_TYPE, FMU_TYPE, NS, OSP_TYPE, SSD_NAME

__all__ = ["load_ssp", "read_ssp", "extract_ssp"]

_PARAMETER_SET = "application/x-ssp-parameter-set"


def _q(tag: str) -> str:
    prefix, _, name = tag.partition(":")
    return f"{{{NS[prefix]}}}{name}"


class _Reader:
    """Collects the problems of one package; each is one line ``PACKAGE: FILE: what``."""

    def __init__(self, ssp: Path, zf: zipfile.ZipFile, work: Path) -> None:
        self.ssp, self.zf, self.work = ssp, zf, work
        self.names = set(zf.namelist())
        self.problems: list[str] = []

    def problem(self, where: str, text: str) -> None:
        self.problems.append(f"{self.ssp}: {where}: {text}")

    def xml(self, name: str) -> ET.Element | None:
        try:
            return ET.fromstring(self.zf.read(name))
        except ET.ParseError as exc:
            self.problem(name, f"invalid XML ({exc})")
        except KeyError:
            self.problem(name, "not in the package")
        return None


def _member(source: str | None) -> str | None:
    """The archive name a relative URI ``source`` refers to (None: not a relative path inside the package)."""
    if not source or ":" in source.split("/")[0] or source.startswith("/"):
        return None
    path = PurePosixPath(source)
    parts = [p for p in path.parts if p != "."]
    if ".." in parts or not parts:
        return None
    return "/".join(parts)


def _value(kind_el: ET.Element):
    kind = kind_el.tag.rpartition("}")[2]
    text = kind_el.get("value")
    if text is None:
        raise ValueError("no value")
    if kind == "Real":
        return float(text)
    if kind == "Integer":
        return int(text)
    if kind == "Boolean":
        if text.strip() not in ("true", "false", "1", "0"):
            raise ValueError(f"{text!r} is not a boolean")
        return text.strip() in ("true", "1")
    if kind == "String":
        return text
    raise ValueError(f"ssv:{kind} values are not supported (Real, Integer, Boolean, String)")


def _parameter_set(r: _Reader, where: str, pset: ET.Element, prefix: str) -> list[tuple[str, object]]:
    out = []
    for p in pset.findall("ssv:Parameters/ssv:Parameter", NS):
        name = p.get("name", "")
        typed = next((child for child in p if child.tag != _q("ssv:Annotations")), None)
        try:
            if typed is None:
                raise ValueError("no typed value")
            value = _value(typed)
        except ValueError as exc:
            r.problem(where, f"parameter {short(name)}: {exc}")
            continue
        if prefix and name.startswith(prefix):
            name = name[len(prefix):]
        out.append((name, value))
    return out


def _bindings(r: _Reader, where: str, element: ET.Element) -> list[tuple[str, object]]:
    """Start values of the parameter bindings of ``element`` (a component or the system)."""
    out = []
    for b in element.findall("ssd:ParameterBindings/ssd:ParameterBinding", NS):
        if b.get("type", _PARAMETER_SET) != _PARAMETER_SET:
            r.problem(where, f"parameter binding of type {short(b.get('type'))}: only {_PARAMETER_SET} is supported")
            continue
        if b.find("ssd:ParameterMapping", NS) is not None:
            r.problem(where, "parameter mappings (ssm) are not supported: bind the values by connector name")
            continue
        if b.get("sourceBase", "SSD") != "SSD":
            r.problem(where, "a parameter binding with sourceBase 'component' is not supported")
            continue
        prefix = b.get("prefix", "")
        source = b.get("source")
        if source is not None:
            name = _member(source)
            if name is None or name not in r.names:
                r.problem(where, f"parameter binding source {short(source)} is not a file in the package")
                continue
            root = r.xml(name)
            if root is None:
                continue
            if root.tag != _q("ssv:ParameterSet"):
                r.problem(name, f"expected an ssv:ParameterSet, got {short(root.tag)}")
                continue
            out += _parameter_set(r, name, root, prefix)
        for pset in b.findall("ssd:ParameterValues/ssv:ParameterSet", NS):
            out += _parameter_set(r, where, pset, prefix)
    return out


def _osp_value(element: ET.Element, path: str, attr: str) -> str | None:
    for a in element.findall("ssd:Annotations/ssc:Annotation", NS):
        if a.get("type") == OSP_TYPE:
            node = a.find(path, NS)
            if node is not None and node.get(attr) is not None:
                return node.get(attr)
    return None


def _seconds(text: str):
    """An xs:double of seconds as the scenario takes it: a number (floats with 15+ digits snap to the simplest ratio)."""
    value = float(text)
    return int(value) if value.is_integer() else value


def read_ssp(ssp: Path | str, work_dir: Path) -> dict:
    """The scenario mapping a package says (SSD, then our annotation), its files extracted into ``work_dir``.

    FMU and CSV paths in the mapping are absolute (inside ``work_dir``).

    Raises
    ------
    ScenarioError
        Every problem of the package, one line each.
    """
    ssp = Path(ssp)
    try:
        zf = zipfile.ZipFile(ssp)
    except FileNotFoundError:
        raise ScenarioError(f"{ssp}: SSP package not found") from None
    except (zipfile.BadZipFile, OSError) as exc:
        raise ScenarioError(f"{ssp}: not an SSP package: not a readable zip file ({exc})") from None
    with zf:
        r = _Reader(ssp, zf, work_dir)
        if SSD_NAME not in r.names:
            raise ScenarioError(f"{ssp}: not an SSP package: no {SSD_NAME} at its top level "
                                f"({len(r.names)} file{'' if len(r.names) == 1 else 's'}: {short(', '.join(sorted(r.names)))})")
        root = r.xml(SSD_NAME)
        if root is None:
            raise ScenarioError("\n".join(r.problems), problems=r.problems)
        if root.tag != _q("ssd:SystemStructureDescription"):
            raise ScenarioError(f"{ssp}: {SSD_NAME}: expected an SSP 1.0 ssd:SystemStructureDescription "
                                f"(namespace {NS['ssd']}), got {short(root.tag)}")
        data = _system(r, root)
        if r.problems:
            raise ScenarioError("\n".join(r.problems), problems=r.problems)
        extract_ssp(ssp, zf, work_dir)
    return data


def _system(r: _Reader, root: ET.Element) -> dict:
    system = root.find("ssd:System", NS)
    if system is None:
        r.problem(SSD_NAME, "no ssd:System")
        return {}
    data: dict = {}
    name = root.get("name") or system.get("name")
    if name and RUN_NAME.fullmatch(name):  # else the run is named after the package file
        data["name"] = name
    if root.get("description") or system.get("description"):
        data["description"] = root.get("description") or system.get("description")
    experiment = root.find("ssd:DefaultExperiment", NS)
    base = None
    if experiment is not None:
        try:
            if float(experiment.get("startTime", "0")) != 0.0:
                r.problem(SSD_NAME, f"DefaultExperiment startTime {experiment.get('startTime')}: runs start at 0")
            if experiment.get("stopTime") is not None:
                data["stop_time"] = _seconds(experiment.get("stopTime"))
        except ValueError as exc:
            r.problem(SSD_NAME, f"DefaultExperiment: {exc}")
        base = _osp_value(experiment, "osp:Algorithm/osp:FixedStepAlgorithm", "baseStepSize")
    fmus: dict = {}
    elements = system.find("ssd:Elements", NS)
    for el in [] if elements is None else list(elements):
        kind = el.tag.rpartition("}")[2]
        cname = el.get("name", "")
        where = f"{SSD_NAME}: component {short(cname)}"
        if kind != "Component":
            r.problem(f"{SSD_NAME}: {kind} {short(cname)}",
                      "nested systems and signal dictionaries are not supported: one system of FMU components")
            continue
        if el.get("type", FMU_TYPE) != FMU_TYPE:
            r.problem(where, f"type {short(el.get('type'))} is not an FMU ({FMU_TYPE})")
            continue
        if el.get("implementation", "any") == "ModelExchange":
            r.problem(where, "implementation ModelExchange: the master runs co-simulation FMUs")
        member = _member(el.get("source"))
        if member is None or member not in r.names:
            r.problem(where, f"unknown component source {short(el.get('source'))}: expected the path of an .fmu "
                             "file in the package, e.g. resources/plant.fmu")
            continue
        spec: dict = {"fmu": str(r.work / member)}
        step = _osp_value(el, "osp:StepSizeHint", "value") or base
        if step is not None:
            try:
                spec["step"] = _seconds(step)
            except ValueError:
                r.problem(where, f"step size hint {short(step)} is not a number")
        start = dict(_bindings(r, where, el))
        if start:
            spec["start"] = start
        fmus[cname] = spec
    for name, value in _bindings(r, f"{SSD_NAME}: system", system):
        unit, dot, var = name.partition(".")
        if not dot or unit not in fmus:
            r.problem(f"{SSD_NAME}: system", f"parameter {short(name)}: expected COMPONENT.CONNECTOR of a component")
            continue
        fmus[unit].setdefault("start", {})[var] = value
    data["fmus"] = fmus
    connections: dict = {}
    for c in system.findall("ssd:Connections/ssd:Connection", NS):
        src = f"{c.get('startElement')}.{c.get('startConnector')}"
        dst = f"{c.get('endElement')}.{c.get('endConnector')}"
        where = f"{SSD_NAME}: connection {src} -> {dst}"
        if not c.get("startElement") or not c.get("endElement"):
            r.problem(where, "a connection to the system's own connectors is not supported: connect components")
            continue
        if dst in connections:
            r.problem(where, f"input {dst} is already connected from {connections[dst]['from']}")
            continue
        link: dict = {"from": src}
        for t in c:
            kind = t.tag.rpartition("}")[2]
            if t.tag == _q("ssc:LinearTransformation"):
                try:
                    link["gain"] = float(t.get("factor", "1.0"))
                    link["offset"] = float(t.get("offset", "0.0"))
                except ValueError as exc:
                    r.problem(where, f"LinearTransformation: {exc}")
            elif kind.endswith("Transformation"):
                r.problem(where, f"{kind} is not supported (only ssc:LinearTransformation)")
        connections[dst] = link
    if connections:
        data["connections"] = connections
    for a in root.findall("ssd:Annotations/ssc:Annotation", NS):
        if a.get("type") == ANNOTATION_TYPE:
            data = _merge_annotation(r, a, data)
    return data


def _merge_annotation(r: _Reader, annotation: ET.Element, data: dict) -> dict:
    node = annotation.find(f"{{{ANNOTATION_NS}}}Scenario")
    where = f"{SSD_NAME}: annotation {ANNOTATION_TYPE}"
    if node is None or node.get("version") != "1":
        r.problem(where, "expected one lpmsm:Scenario element of version 1")
        return data
    try:
        rest = parse_yaml(node.text or "", r.ssp)
    except ScenarioError as exc:
        r.problem(where, str(exc).partition(": ")[2])
        return data
    if not isinstance(rest, dict):
        r.problem(where, "expected a mapping of scenario keys")
        return data
    for spec in (rest.get("inputs") or {}).values():  # CSV files shipped in the package
        if isinstance(spec, dict) and isinstance(spec.get("file"), str):
            member = _member(spec["file"])
            if member is None or member not in r.names:
                r.problem(where, f"CSV file {short(spec['file'])} is not in the package")
            else:
                spec["file"] = str(r.work / member)
    return merge_tracked(data, {(): r.ssp}, rest, {(): r.ssp})[0]


def extract_ssp(ssp: Path, zf: zipfile.ZipFile, work_dir: Path) -> None:
    """Extract every file of the package into ``work_dir`` (once: a complete folder is reused)."""
    done = work_dir / ".complete"
    if done.is_file():
        return
    for name in zf.namelist():
        if not name.endswith("/") and _member(name) is None:
            raise ScenarioError(f"{ssp}: {short(name)}: a file name that leaves the package folder")
    if work_dir.exists():  # left by an extraction that did not finish
        shutil.rmtree(work_dir, ignore_errors=True)
    work_dir.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{work_dir.name}.", dir=work_dir.parent))
    try:
        zf.extractall(tmp)
        (tmp / ".complete").write_text(str(ssp) + "\n", encoding="utf-8")
        try:
            os.replace(tmp, work_dir)
        except OSError:  # another process extracted the same package first
            if not done.is_file():
                raise
    except OSError as exc:
        raise ScenarioError(f"{ssp}: cannot extract the package into {work_dir} ({exc.strerror or exc})") from None
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def _digest(path: Path) -> str:
    with open(path, "rb") as fh:
        return hashlib.file_digest(fh, "sha256").hexdigest()


def _absolute(data: dict, base: Path) -> dict:
    """``data`` with its relative FMU and CSV paths made absolute against ``base`` (the overlay's folder)."""
    builtin = plugins.builtin_fmus()
    for spec in (data.get("fmus") or {}).values() if isinstance(data.get("fmus"), dict) else ():
        if isinstance(spec, dict) and isinstance(spec.get("fmu"), str) and spec["fmu"] not in builtin:
            spec["fmu"] = str((base / spec["fmu"]).resolve())
    for spec in (data.get("inputs") or {}).values() if isinstance(data.get("inputs"), dict) else ():
        if isinstance(spec, dict) and isinstance(spec.get("file"), str):
            spec["file"] = str((base / spec["file"]).resolve())
    return data


def load_ssp(ssp: Path | str, *, overlay: Path | str | None = None, overrides: Iterable[str] = (),
             work_dir: Path | str | None = None, fmu_dir: Path | str | None = None) -> Scenario:
    """The scenario of SSP package ``ssp``, with the YAML ``overlay`` (its includes merged) on top.

    Parameters
    ----------
    ssp : path
        The ``.ssp`` file.
    overlay : path, optional
        A scenario YAML file merged on top (``lpmsm run system.ssp --scenario overlay.yaml``); messages
        name it for the keys it sets.
    overrides : iterable of str
        ``fmu.var=value`` start values (``--set``).
    work_dir : path, optional
        Where the package's files are extracted (default ``<fmu_dir>/ssp/<first 16 hex digits of its sha256>``).
    fmu_dir : path, optional
        The FMU cache folder (:func:`~lpmsm.orchestrator.plugins.default_fmu_dir` when None).

    Raises
    ------
    ScenarioError
        For a package that cannot be read, or a scenario that is invalid (every problem, one line each).
    """
    ssp = Path(ssp).resolve()
    if not ssp.is_file():
        raise ScenarioError(f"{ssp}: SSP package not found")
    if work_dir is None:
        cache = Path(fmu_dir) if fmu_dir is not None else plugins.default_fmu_dir()
        work_dir = cache / "ssp" / _digest(ssp)[:16]
    data = read_ssp(ssp, Path(work_dir).resolve())
    files: dict[KeyPath, Path] = {(): ssp}
    if overlay is not None:
        over, over_files = load_merged(Path(overlay))
        data, files = merge_tracked(data, files, _absolute(over, Path(overlay).resolve().parent), over_files)
    return parse_scenario(data, source=ssp, overrides=overrides, files=files)
