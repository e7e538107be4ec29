"""Write a scenario as an SSP 1.0 package (System Structure and Parameterization): ``lpmsm export-ssp``.

The package is a zip holding

- ``SystemStructure.ssd``: one ``ssd:System`` with one ``ssd:Component`` per FMU instance
  (``application/x-fmu-sharedlibrary``, ``source="resources/<file>.fmu"``), its connectors (every
  input, output, parameter and calculated parameter of the FMU, with its ``ssc`` type and unit),
  the connections (gain and offset as ``ssc:LinearTransformation``: SSP's ``end = factor * start +
  offset`` is the scenario's ``dst = gain * src + offset``), a parameter binding per component
  with start values, ``ssd:Units`` for the declared units and ``ssd:DefaultExperiment``
  (start 0, stop time);
- ``resources/<file>.fmu``: the FMUs (built-in ones provided by their plug-in, as for a run);
- ``resources/<instance>.ssv``: the start values of each instance (``ssv:ParameterSet``);
- ``resources/<instance>.<variable>.csv``: the CSV files of ``csv`` inputs, if any.

What SSP 1.0 cannot say is kept in an annotation of our own, :data:`ANNOTATION_TYPE`, on the
SSD's root: the rest of the scenario as YAML (name, description, the exact stop time, master,
communication steps, connection dead times, external inputs, events, record, metrics), which
:mod:`lpmsm.orchestrator.ssp_import` merges back on top of what the SSD says. Tools other than
this one ignore it; :attr:`SspExport.ignored` says what they lose, one line each. The
communication steps and base step are also written as libcosim's ``com.opensimulationplatform``
annotations (``osp:StepSizeHint``, ``osp:FixedStepAlgorithm``), which libcosim reads.
Format and mapping: ``docs/ssp.md``.
"""
from __future__ import annotations

import os
import re
import tempfile
import zipfile
from dataclasses import dataclass
from pathlib import Path
from typing import Iterable
from xml.etree import ElementTree as ET

import yaml

from lpmsm.orchestrator.errors import ScenarioError
from lpmsm.orchestrator.runner import prepare
from lpmsm.orchestrator.scenario import CsvSignal, Scenario
from lpmsm.orchestrator.timebase import fmt_seconds

__all__ = ["ANNOTATION_TYPE", "ANNOTATION_NS", "OSP_TYPE", "OSP_NS", "NS", "SSD_NAME", "FMU_TYPE",
           "SspExport", "export_ssp", "unit_exponents"]

#: Type of our annotation holding what SSP cannot say (reverse domain name, as SSP asks).
ANNOTATION_TYPE = "org.lpmsm-cosim.scenario"
#: Namespace of its one element, ``<lpmsm:Scenario version="1">YAML</lpmsm:Scenario>``.
ANNOTATION_NS = "urn:lpmsm-cosim:ssp:scenario:1"
#: libcosim's annotation type and namespace (``osp:StepSizeHint``, ``osp:FixedStepAlgorithm``).
OSP_TYPE = "com.opensimulationplatform"
OSP_NS = "http://opensimulationplatform.com/SSP/OSPAnnotations"
NS = {"ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription",
      "ssc": "http://ssp-standard.org/SSP1/SystemStructureCommon",
      "ssv": "http://ssp-standard.org/SSP1/SystemStructureParameterValues",
      "ssm": "http://ssp-standard.org/SSP1/SystemStructureParameterMapping",
      "ssb": "http://ssp-standard.org/SSP1/SystemStructureSignalDictionary",
      "osp": OSP_NS, "lpmsm": ANNOTATION_NS}
SSD_NAME = "SystemStructure.ssd"
FMU_TYPE = "application/x-fmu-sharedlibrary"
#: SSC type element of each exchanged kind.
_SSC_TYPE = {"real": "Real", "integer": "Integer", "boolean": "Boolean", "string": "String"}
#: FMI causality -> SSP connector kind (other causalities are not connectors).
_CONNECTOR_KIND = {"input": "input", "output": "output", "parameter": "parameter",
                   "calculatedParameter": "calculatedParameter"}

for _prefix, _uri in NS.items():
    ET.register_namespace(_prefix, _uri)


@dataclass(frozen=True, slots=True, kw_only=True)
class SspExport:
    """What :func:`export_ssp` wrote.

    ``ignored``: one line per kind of scenario content that only this tool reads back (from
    :data:`ANNOTATION_TYPE`): other SSP tools ignore it.
    """

    path: Path
    components: int
    connections: int
    parameters: int
    ignored: tuple[str, ...]


# SI base-unit exponents (kg, m, s, A, K, mol, cd, rad) of the unit symbols an ssc:Unit can be built from.
_BASE = ("kg", "m", "s", "A", "K", "mol", "cd", "rad")
_SYMBOLS = {
    "kg": (1, 0, 0, 0, 0, 0, 0, 0), "m": (0, 1, 0, 0, 0, 0, 0, 0), "s": (0, 0, 1, 0, 0, 0, 0, 0),
    "A": (0, 0, 0, 1, 0, 0, 0, 0), "K": (0, 0, 0, 0, 1, 0, 0, 0), "mol": (0, 0, 0, 0, 0, 1, 0, 0),
    "cd": (0, 0, 0, 0, 0, 0, 1, 0), "rad": (0, 0, 0, 0, 0, 0, 0, 1), "Hz": (0, 0, -1, 0, 0, 0, 0, 0),
    "N": (1, 1, -2, 0, 0, 0, 0, 0), "J": (1, 2, -2, 0, 0, 0, 0, 0), "W": (1, 2, -3, 0, 0, 0, 0, 0),
    "V": (1, 2, -3, -1, 0, 0, 0, 0), "Ohm": (1, 2, -3, -2, 0, 0, 0, 0), "Wb": (1, 2, -2, -1, 0, 0, 0, 0),
    "H": (1, 2, -2, -2, 0, 0, 0, 0), "T": (1, 0, -2, -1, 0, 0, 0, 0), "Pa": (1, -1, -2, 0, 0, 0, 0, 0),
    "C": (0, 0, 1, 1, 0, 0, 0, 0), "1": (0,) * 8,
}
_FACTOR = {"g": 1e-3, "mm": 1e-3, "cm": 1e-2, "um": 1e-6, "ms": 1e-3, "mA": 1e-3, "kN": 1e3, "mV": 1e-3}
_FACTOR_OF = {"g": "kg", "mm": "m", "cm": "m", "um": "m", "ms": "s", "mA": "A", "kN": "N", "mV": "V"}


def unit_exponents(unit: str) -> tuple[dict[str, int], float] | None:
    """SI base-unit exponents and factor of a unit string such as ``m/s2``, ``N.m``, ``kg.m2``, ``mm``
    (Modelica/FMI notation: factors joined by ``.``, one ``/``, powers as trailing digits); None
    for a unit it cannot read (the connector is then written without a unit)."""
    num, slash, den = unit.strip().partition("/")
    exps = [0] * 8
    factor = 1.0
    for part, sign in ((num, 1), (den, -1)):
        if slash and not part:
            return None
        for token in filter(None, re.split(r"[.*]", part)):
            m = re.fullmatch(r"([A-Za-z]+|1)(-?\d+)?", token)
            if not m:
                return None
            symbol, power = m.group(1), int(m.group(2) or 1)
            if symbol in _FACTOR:
                factor *= _FACTOR[symbol] ** (sign * power)
                symbol = _FACTOR_OF[symbol]
            if symbol not in _SYMBOLS:
                return None
            for i, e in enumerate(_SYMBOLS[symbol]):
                exps[i] += sign * power * e
    return {b: e for b, e in zip(_BASE, exps) if e}, factor


def _el(parent: ET.Element | None, tag: str, **attrs: str) -> ET.Element:
    prefix, _, name = tag.partition(":")
    qname = f"{{{NS[prefix]}}}{name}"
    return ET.Element(qname, attrs) if parent is None else ET.SubElement(parent, qname, attrs)


def _float_text(value: float) -> str:
    """An xs:double written so that ``float`` reads back the same number."""
    return repr(float(value))


def _value_text(kind: str, value: object) -> str:
    if kind == "real":
        return _float_text(value)
    if kind == "boolean":
        return "true" if value else "false"
    return str(int(value)) if kind == "integer" else str(value)


def _annotation(parent: ET.Element, type_: str) -> ET.Element:
    annotations = parent.find(f"{{{NS['ssd']}}}Annotations")
    if annotations is None:
        annotations = _el(parent, "ssd:Annotations")
    return _el(annotations, "ssc:Annotation", type=type_)


def _rest(scenario: Scenario, csv_names: dict[str, str]) -> dict:
    """The scenario content SSP cannot say, as a scenario mapping (keys as written in the scenario)."""
    data = scenario.resolved or {}
    rest: dict = {"name": scenario.name}
    if scenario.description:
        rest["description"] = scenario.description
    rest["stop_time"] = data.get("stop_time", fmt_seconds(scenario.stop_time))
    if data.get("master"):
        rest["master"] = data["master"]
    rest["fmus"] = {spec.name: {"step": data["fmus"][spec.name]["step"]} for spec in scenario.fmus}
    delays = {str(c.dst): {"delay": data["connections"][str(c.dst)]["delay"]}
              for c in scenario.connections if c.delay}
    if delays:
        rest["connections"] = delays
    inputs = dict(data.get("inputs") or {})
    for dst, name in csv_names.items():
        inputs[dst] = {**inputs[dst], "file": f"resources/{name}"}
    for key, value in (("inputs", inputs), ("events", data.get("events")), ("record", data.get("record")),
                       ("metrics", data.get("metrics"))):
        if value:
            rest[key] = value
    return rest


def _ignored(scenario: Scenario, setup) -> list[str]:
    """One line per kind of content other SSP tools ignore."""
    lines = []
    delayed = [c for c in scenario.connections if c.delay]
    if delayed:
        lines.append("connection dead times: " + ", ".join(f"{c.dst} <- {c.src} {fmt_seconds(c.delay)}" for c in delayed))
    steps = ", ".join(f"{s.name} {fmt_seconds(s.step)}" for s in scenario.fmus)
    lines.append(f"communication steps: {steps} (libcosim reads them from the {OSP_TYPE} step-size hints)")
    plan = setup.plan
    if plan.algorithm == "jacobi":
        lines.append("stepping order: jacobi (every due FMU from the values before the tick)")
    else:
        lines.append(f"stepping order: gauss-seidel {' -> '.join(n for n, _ in plan.steps)} ({setup.order_source})")
    if scenario.inputs:
        lines.append("external input signals: " + ", ".join(
            f"{i.dst} ({type(i.signal).__name__.lower().replace('csvsignal', 'csv')})" for i in scenario.inputs))
    if scenario.events:
        lines.append("events: " + ", ".join(f"{e.label} (set {e.target} at {fmt_seconds(e.at)})" for e in scenario.events))
    lines.append(f"record: {len(plan.record)} variables every {fmt_seconds(plan.record_every * plan.base)}"
                 f" as {scenario.record.format}")
    if scenario.metrics:
        lines.append("metrics: " + ", ".join(m.label for m in scenario.metrics))
    return lines


def export_ssp(scenario: Scenario | Path | str, out: Path | str, *, overrides: Iterable[str] = (),
               fmu_dir: Path | str | None = None) -> SspExport:
    """Write ``scenario`` (a :class:`Scenario`, a YAML file or a shipped scenario name) as the SSP package ``out``.

    The scenario is checked first as for a run (:func:`~lpmsm.orchestrator.runner.prepare`: built-in FMUs
    are provided into ``fmu_dir``); the package is written to a temporary file and renamed into place.

    Raises
    ------
    ScenarioError
        For an invalid scenario (every problem, as ``lpmsm check`` says them) or an ``out`` that cannot be written.
    """
    setup = prepare(scenario, overrides=overrides, fmu_dir=fmu_dir)
    scn = setup.scenario
    out = Path(out)
    if out.suffix != ".ssp":
        raise ScenarioError(f"{out}: an SSP package is a file ending in .ssp")

    files: dict[str, Path] = {}  # archive name -> file
    fmu_names: dict[Path, str] = {}
    for spec in scn.fmus:
        path = setup.infos[spec.name].path.resolve()
        if path not in fmu_names:
            name = path.name if f"resources/{path.name}" not in files else f"{spec.name}-{path.name}"
            fmu_names[path] = name
            files[f"resources/{name}"] = path
    csv_names = {}
    for item in scn.inputs:
        if isinstance(item.signal, CsvSignal):
            csv_names[str(item.dst)] = f"{item.dst}.csv"
            files[f"resources/{item.dst}.csv"] = item.signal.path

    root = _el(None, "ssd:SystemStructureDescription", version="1.0", name=scn.name,
               generationTool="lpmsm-cosim")
    if scn.description:
        root.set("description", scn.description)
    system = _el(root, "ssd:System", name=scn.name)
    elements = _el(system, "ssd:Elements")
    units: dict[str, tuple[dict[str, int], float]] = {}
    ssv_files: dict[str, bytes] = {}
    n_params = 0
    for spec in scn.fmus:
        info = setup.infos[spec.name]
        comp = _el(elements, "ssd:Component", name=spec.name, type=FMU_TYPE,
                   source=f"resources/{fmu_names[info.path.resolve()]}", implementation="CoSimulation")
        connectors = [v for v in info.variables.values()
                      if v.causality in _CONNECTOR_KIND and v.kind in _SSC_TYPE and not v.array]
        if connectors:
            node = _el(comp, "ssd:Connectors")
            for v in connectors:
                c = _el(node, "ssd:Connector", name=v.name, kind=_CONNECTOR_KIND[v.causality])
                if v.description:
                    c.set("description", v.description)
                t = _el(c, f"ssc:{_SSC_TYPE[v.kind]}")
                if v.kind == "real" and v.unit:
                    parsed = unit_exponents(v.unit)
                    if parsed is not None:
                        t.set("unit", v.unit)
                        units[v.unit] = parsed
        if spec.start:
            bindings = _el(comp, "ssd:ParameterBindings")
            source = f"resources/{spec.name}.ssv"
            _el(bindings, "ssd:ParameterBinding", type="application/x-ssp-parameter-set", source=source)
            pset = _el(None, "ssv:ParameterSet", version="1.0", name=spec.name, generationTool="lpmsm-cosim")
            params = _el(pset, "ssv:Parameters")
            for var, value in spec.start:
                kind = info.variables[var].kind
                p = _el(params, "ssv:Parameter", name=var)
                _el(p, f"ssv:{_SSC_TYPE[kind]}", value=_value_text(kind, value))
                n_params += 1
            ssv_files[source] = _xml_bytes(pset)
        _el(_annotation(comp, OSP_TYPE), "osp:StepSizeHint", value=_float_text(spec.step))
    if scn.connections:
        conns = _el(system, "ssd:Connections")
        for c in scn.connections:
            node = _el(conns, "ssd:Connection", startElement=c.src.unit, startConnector=c.src.var,
                       endElement=c.dst.unit, endConnector=c.dst.var)
            if (c.gain, c.offset) != (1.0, 0.0):
                _el(node, "ssc:LinearTransformation", factor=_float_text(c.gain), offset=_float_text(c.offset))
    if units:
        node = _el(root, "ssd:Units")
        for name, (exps, factor) in units.items():
            u = _el(node, "ssc:Unit", name=name)
            base = _el(u, "ssc:BaseUnit", **{k: str(e) for k, e in exps.items()})
            if factor != 1.0:
                base.set("factor", _float_text(factor))
    experiment = _el(root, "ssd:DefaultExperiment", startTime="0.0", stopTime=_float_text(scn.stop_time))
    algorithm = _el(_el(experiment, "ssd:Annotations"), "ssc:Annotation", type=OSP_TYPE)
    _el(_el(algorithm, "osp:Algorithm"), "osp:FixedStepAlgorithm", baseStepSize=_float_text(setup.plan.base))
    rest = _el(_annotation(root, ANNOTATION_TYPE), "lpmsm:Scenario", version="1", format="yaml")
    rest.text = "\n" + yaml.safe_dump(_rest(scn, csv_names), sort_keys=False, allow_unicode=True)

    out.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{out.name}.", dir=out.parent)
    os.close(fd)
    try:
        with zipfile.ZipFile(tmp, "w", zipfile.ZIP_DEFLATED) as zf:
            zf.writestr(SSD_NAME, _xml_bytes(root))
            for name, data in ssv_files.items():
                zf.writestr(name, data)
            for name, path in files.items():
                # an FMU is a zip already: stored, not compressed again
                zf.write(path, name, zipfile.ZIP_STORED if name.endswith(".fmu") else zipfile.ZIP_DEFLATED)
        os.replace(tmp, out)
    except OSError as exc:
        Path(tmp).unlink(missing_ok=True)
        raise ScenarioError(f"{out}: cannot write the SSP package ({exc.strerror or exc})") from None
    return SspExport(path=out, components=len(scn.fmus), connections=len(scn.connections), parameters=n_params,
                     ignored=tuple(_ignored(scn, setup)))


def _xml_bytes(root: ET.Element) -> bytes:
    ET.indent(root, space="  ")
    return ET.tostring(root, encoding="UTF-8", xml_declaration=True)

