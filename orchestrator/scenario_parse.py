"""Map a merged scenario mapping onto the :class:`~lpmsm.orchestrator.scenario.Scenario` dataclasses.

:mod:`~lpmsm.orchestrator.scenario_files` reads the YAML files, merges the includes and
applies the ``--set`` overrides; this module checks every key of the result (format in
``docs/scenarios.md``).  Unknown keys are errors with the closest valid names; all
problems are collected in one :class:`~lpmsm.orchestrator.problems.Problems` and raised
together as one :class:`~lpmsm.orchestrator.errors.ScenarioError`, one line per problem
naming the file that set the key and the key path.
"""
from __future__ import annotations

import math
import re
from fractions import Fraction
from pathlib import Path
from typing import Any, Iterable

from lpmsm.orchestrator import plugins
from lpmsm.orchestrator.errors import ScenarioError, short, suggest
from lpmsm.orchestrator.problems import KeyPath, Origins, Problems, longest_prefix
from lpmsm.orchestrator.scenario import (ALGORITHMS, METRIC_KINDS, Connection, Constant, CsvSignal, EventSpec, FmuSpec,
                                   InputSpec, MasterSpec, MetricSpec, Ramp, RecordSpec, Scenario, Sine, Step, Table,
                                   VarRef)
from lpmsm.orchestrator.scenario_files import apply_overrides, load_merged
from lpmsm.orchestrator.timebase import parse_duration

__all__ = ["load_scenario", "parse_scenario"]

TOP_KEYS = ("include", "name", "description", "stop_time", "master", "fmus", "connections", "inputs",
            "events", "record", "metrics")
MASTER_KEYS = ("algorithm", "order", "base_step")
FMU_KEYS = ("fmu", "step", "start")
CONNECTION_KEYS = ("from", "delay", "gain", "offset")
SIGNAL_KEYS = {
    "constant": ("value",),
    "step": ("at", "before", "after"),
    "ramp": ("start", "slope", "initial", "stop"),
    "sine": ("amplitude", "frequency", "phase", "offset", "start"),
    "table": ("points", "interpolation"),
    "csv": ("file", "column", "time_column", "interpolation"),
}
SIGNAL_REQUIRED = {"constant": ("value",), "step": ("after",), "ramp": ("slope",),
                   "sine": ("amplitude", "frequency"), "table": ("points",), "csv": ("file", "column")}
EVENT_KEYS = ("at", "set", "value")
RECORD_KEYS = ("interval", "variables", "format")
RECORD_FORMATS = ("csv", "npy")
METRIC_KEYS = ("kind", "signal", "target", "start", "stop", "unit")
INTERPOLATIONS = ("linear", "hold")
RUN_NAME = re.compile(r"[^\W_][\w.+-]{0,99}")
"""A run ``name``: one safe path component (it names the folder ``results/<name>``)."""


def load_scenario(path: Path | str, overrides: Iterable[str] = ()) -> Scenario:
    """Read scenario ``path`` (a file, or a plug-in's scenario name) with its includes and ``--set`` overrides.

    Raises
    ------
    ScenarioError
        With every problem found, one line each.
    """
    path = plugins.find_scenario(path).resolve()
    data, files = load_merged(path)
    return _build(data, path, files, overrides)


def parse_scenario(data: dict, *, source: Path | None = None, overrides: Iterable[str] = (),
                   files: dict[KeyPath, Path] | None = None) -> Scenario:
    """Build a :class:`Scenario` from an already loaded mapping (no includes).

    ``files``: the file that set each key path (as :func:`~lpmsm.orchestrator.scenario_files.load_merged`
    returns them), for the messages; default: every key set by ``source``.
    """
    where = Path(source).resolve() if source else Path("<scenario>")
    if not isinstance(data, dict):
        raise ScenarioError(f"{where}: (top level): expected a mapping of scenario keys")
    return _build(data, where, {(): where} if files is None else files, overrides)


# --------------------------------------------------------------------------- building


def _keys(node: Any, path: KeyPath, allowed: Iterable[str], problems: Problems, *,
          required: Iterable[str] = ()) -> dict:
    allowed = tuple(allowed)
    if not isinstance(node, dict):
        problems.add(path, f"expected a mapping with keys {', '.join(allowed)}, got {_kind(node)}")
        return {}
    meant = set()  # the required keys an unknown key's suggestion names: a misspelling is one problem, not two
    for key in node:
        if key not in allowed:
            hint = suggest(str(key), allowed)
            meant.update(k for k in required if f"'{k}'" in hint)
            problems.add((*path, str(key)), f"unknown key{hint} (allowed: {', '.join(allowed)})")
    for key in required:
        if key not in node and key not in meant:
            problems.add((*path, key), "required key is missing")
    return node


def _kind(value: Any) -> str:
    return "nothing" if value is None else f"{type(value).__name__} {short(value)}"


def _finite(value: int | float) -> bool:
    """Whether a number is finite as a float (an integer beyond the float range is not)."""
    try:
        return math.isfinite(value)
    except OverflowError:
        return False


def _number(node: dict, key: str, path: KeyPath, problems: Problems, default: float | None = None) -> float | None:
    if key not in node:
        return default
    value = node[key]
    number = None
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        number = value
    elif isinstance(value, str):
        try:
            number = float(value)
        except ValueError:
            pass
    if number is None:
        problems.add((*path, key), f"expected a number, got {_kind(value)}")
        return default
    if not _finite(number):
        problems.add((*path, key), f"expected a finite number, got {_kind(value)}")
        return default
    return float(number)


def _time(node: dict, key: str, path: KeyPath, problems: Problems, default: Fraction | None = None, *,
          positive: bool = False) -> Fraction | None:
    """The duration ``node[key]`` in seconds (positive: a step or interval; else zero allowed), or ``default``."""
    if key not in node:
        return default
    try:
        return parse_duration(node[key], what="", allow_zero=not positive)
    except ScenarioError as exc:
        problems.add((*path, key), str(exc).lstrip(": "))
        return default


def _varref(text: Any, path: KeyPath, problems: Problems) -> VarRef | None:
    if not isinstance(text, str) or "." not in text.strip(".") or text.startswith("."):
        problems.add(path, f"expected FMU.VARIABLE such as 'plant.x', got {_kind(text)}")
        return None
    unit, _, var = text.partition(".")
    return VarRef(unit=unit.strip(), var=var.strip())


def _scalar(value: Any, path: KeyPath, problems: Problems) -> object:
    if isinstance(value, (int, float)) and not isinstance(value, bool) and not _finite(value):
        problems.add(path, f"expected a finite number, got {_kind(value)}")
        return None
    if isinstance(value, (bool, int, float, str)):
        return value
    problems.add(path, f"expected a number, boolean or string, got {_kind(value)}")
    return None


def _build(data: dict, source: Path, files: dict[KeyPath, Path], overrides: Iterable[str]) -> Scenario:
    problems = Problems()
    data, options = apply_overrides(data, overrides, problems)
    origins = Origins(files=files, options=options)
    if not data:
        problems.add((), "empty scenario: expected a mapping with at least stop_time and fmus")
        problems.raise_if_any(origins)
    _keys(data, (), TOP_KEYS, problems, required=("stop_time", "fmus"))
    name = _name(data, source, problems, inherited=_set_elsewhere(files, ("name",), source))
    if name != data.get("name", name):  # the resolved scenario says the name the run has
        data = {**data, "name": name}
    description = data.get("description", "")
    if not isinstance(description, str):
        problems.add(("description",), f"expected a string, got {_kind(description)}")
        description = ""
    stop = _time(data, "stop_time", (), problems, Fraction(0), positive=True)

    fmus = _fmus(data["fmus"], source, problems) if "fmus" in data else []
    # the instance names as written; without a valid fmus mapping, names are not checked (one problem, not one per use)
    given = [str(n) for n in data["fmus"]] if isinstance(data.get("fmus"), dict) and data["fmus"] else None
    names = [f.name for f in fmus]
    master = _master(data.get("master", {}), given, problems)
    connections = _connections(data.get("connections", {}), problems)
    inputs = _inputs(data.get("inputs", {}), source, problems)
    events = _events(data.get("events", {}), problems)
    record = _record(data.get("record", {}), problems)
    metrics = _metrics(data.get("metrics", {}), problems)

    known = set(given or ())
    refs: list[tuple[KeyPath, VarRef]] = []
    refs += [(("connections", str(c.dst)), c.dst) for c in connections]
    refs += [(("connections", str(c.dst), "from"), c.src) for c in connections]
    refs += [(("inputs", str(i.dst)), i.dst) for i in inputs]
    refs += [(("events", e.label, "set"), e.target) for e in events]
    refs += [(("record", "variables"), v) for v in (record.variables or ())]
    refs += [(("metrics", m.label, "signal"), m.signal) for m in metrics]
    unknown: dict[str, list[tuple[KeyPath, VarRef]]] = {}
    for path, ref in refs:
        if given is not None and ref.unit not in known:
            unknown.setdefault(ref.unit, []).append((path, ref))
    for unit, uses in unknown.items():  # one problem per unknown name, at its first use
        (path, ref), more = uses[0], len(uses) - 1
        also = f"; {more} more use{'s' if more > 1 else ''} of {short(unit)}" if more else ""
        problems.add(path, f"no FMU named {short(unit)} (in {short(str(ref))}{also}){suggest(unit, known)}")
    driven: dict[str, KeyPath] = {}
    for path, ref in [(p, r) for p, r in refs if p[0] in ("connections", "inputs") and len(p) == 2]:
        if str(ref) in driven and driven[str(ref)] != path:
            problems.add(path, f"input {ref} is already driven by {'.'.join(driven[str(ref)])}")
        driven.setdefault(str(ref), path)
    problems.raise_if_any(origins)
    return Scenario(name=name, description=description, source=source, stop_time=stop, master=master,
                    fmus=tuple(fmus), connections=tuple(connections), inputs=tuple(inputs), events=tuple(events),
                    record=record, metrics=tuple(metrics), resolved=data, origins=origins)


def _set_elsewhere(files: dict[KeyPath, Path], path: KeyPath, source: Path) -> bool:
    """True if the key at ``path`` comes from another file than ``source`` (an included one)."""
    where = longest_prefix(files, path)
    return where is not None and files[where] is not None and Path(files[where]).resolve() != Path(source).resolve()


def _name(data: dict, source: Path, problems: Problems, *, inherited: bool = False) -> str:
    """The run name: the ``name`` key or the file stem, one safe path component (:data:`RUN_NAME`).

    A ``name`` only inherited from an included file does not name this scenario's runs: a variant that
    includes a case and changes, say, its plant gets its own results folder (the file stem), not the
    case's."""
    name = source.stem if inherited else data.get("name", source.stem)
    if not isinstance(name, str):
        problems.add(("name",), f"expected a string, got {_kind(name)}")
        return source.stem
    if RUN_NAME.fullmatch(name) is None:
        given = "" if "name" in data else f" (the file name {source.name} gives it; set name)"
        problems.add(("name",), "expected a run name that is one folder name: up to 100 letters, digits, "
                                f"'.', '_', '+' or '-', starting with a letter or digit, got {_kind(name)}{given}")
    return name


def _fmus(node: Any, source: Path, problems: Problems) -> list[FmuSpec]:
    if not isinstance(node, dict) or not node:
        what = "at least one FMU instance" if node == {} else "a mapping of FMU instance names to FMU specs"
        problems.add(("fmus",), f"expected {what}, got {_kind(node)}")
        return []
    result = []
    for name, spec in node.items():
        path = ("fmus", str(name))
        if not isinstance(name, str) or not name.isidentifier():
            problems.add(path, "an FMU instance name must be an identifier (letters, digits, _)")
            continue
        spec = _keys(spec, path, FMU_KEYS, problems, required=("fmu", "step"))
        fmu = spec.get("fmu")
        builtin_names = plugins.builtin_fmus()
        builtin = False
        fmu_file = None
        if not isinstance(fmu, str) or not fmu:
            if "fmu" in spec:
                problems.add((*path, "fmu"), f"expected a built-in FMU name ({', '.join(builtin_names) or 'none installed'}) or a path to an .fmu file, got {_kind(fmu)}")
            fmu = ""
        elif fmu in builtin_names:
            builtin = True
        elif not fmu.isprintable():
            problems.add((*path, "fmu"), f"expected a file path without control characters, got {short(fmu)}")
        else:
            fmu_file = (source.parent / fmu).resolve()
            if not fmu.endswith(".fmu"):
                problems.add((*path, "fmu"), f"{short(fmu)} is neither a built-in FMU ({', '.join(builtin_names) or 'none installed'}) nor an .fmu file path{suggest(fmu, builtin_names)}")
        step = _time(spec, "step", path, problems, Fraction(0), positive=True)
        start = spec.get("start", {})
        pairs: list[tuple[str, object]] = []
        if not isinstance(start, dict):
            problems.add((*path, "start"), f"expected a mapping of variable names to values, got {_kind(start)}")
        else:
            for var, value in start.items():
                value = _scalar(value, (*path, "start", str(var)), problems)
                pairs.append((str(var), value))
        result.append(FmuSpec(name=name, source=fmu, builtin=builtin, path=fmu_file, step=step, start=tuple(pairs)))
    return result


def _master(node: Any, names: list[str] | None, problems: Problems) -> MasterSpec:
    """The master section; ``names``: the FMU instance names (None: fmus is invalid, the order is not checked)."""
    node = _keys(node, ("master",), MASTER_KEYS, problems)
    algorithm = node.get("algorithm", "gauss-seidel")
    if algorithm not in ALGORITHMS:
        problems.add(("master", "algorithm"), f"expected one of {', '.join(ALGORITHMS)}, got {_kind(algorithm)}{suggest(str(algorithm), ALGORITHMS)}")
        algorithm = "gauss-seidel"
    order = node.get("order")
    if order is not None:
        if not isinstance(order, list) or not all(isinstance(o, str) for o in order):
            problems.add(("master", "order"), f"expected a list of FMU instance names, got {_kind(order)}")
            order = None
        elif names is not None:  # one problem for the whole list
            parts = [f"no FMU named {short(o)}{suggest(o, names)}" for o in dict.fromkeys(order) if o not in names]
            missing = [n for n in names if n not in order]
            dupes = sorted({o for o in order if order.count(o) > 1})
            if missing:
                parts.append(f"must list every FMU once; missing {', '.join(missing)}")
            if dupes:
                parts.append(f"must list every FMU once; repeated {', '.join(dupes)}")
            if parts:
                problems.add(("master", "order"), "; ".join(parts))
        if order is not None:
            if algorithm == "jacobi":
                problems.add(("master", "order"), "jacobi steps all due FMUs from the same values: an order has no meaning; remove it")
            order = tuple(order)
    base = _time(node, "base_step", ("master",), problems, positive=True)
    return MasterSpec(algorithm=algorithm, order=order, base_step=base)


def _connections(node: Any, problems: Problems) -> list[Connection]:
    if not isinstance(node, dict):
        problems.add(("connections",), f"expected a mapping 'FMU.input: FMU.output' (or input: {{from: ..., delay: ...}}), got {_kind(node)}")
        return []
    result = []
    for dst_text, spec in node.items():
        path = ("connections", str(dst_text))
        dst = _varref(dst_text, path, problems)
        if isinstance(spec, str):
            spec = {"from": spec}
        spec = _keys(spec, path, CONNECTION_KEYS, problems, required=("from",))
        src = _varref(spec["from"], (*path, "from"), problems) if "from" in spec else None
        delay = _time(spec, "delay", path, problems, Fraction(0))
        gain = _number(spec, "gain", path, problems, 1.0)
        offset = _number(spec, "offset", path, problems, 0.0)
        if dst and src:
            result.append(Connection(src=src, dst=dst, delay=delay, gain=gain, offset=offset))
    return result


def _inputs(node: Any, source: Path, problems: Problems) -> list[InputSpec]:
    if not isinstance(node, dict):
        problems.add(("inputs",), f"expected a mapping 'FMU.input: signal', got {_kind(node)}")
        return []
    result = []
    for dst_text, spec in node.items():
        path = ("inputs", str(dst_text))
        dst = _varref(dst_text, path, problems)
        if isinstance(spec, (int, float)) and not isinstance(spec, bool):
            spec = {"kind": "constant", "value": spec}
        if not isinstance(spec, dict):
            problems.add(path, f"expected a number or a signal mapping with 'kind', got {_kind(spec)}")
            continue
        kind = spec.get("kind")
        if not isinstance(kind, str) or kind not in SIGNAL_KEYS:
            problems.add((*path, "kind"), f"expected one of {', '.join(SIGNAL_KEYS)}, got {_kind(kind)}{suggest(str(kind), SIGNAL_KEYS)}")
            continue
        spec = _keys(spec, path, ("kind", *SIGNAL_KEYS[kind]), problems, required=SIGNAL_REQUIRED[kind])
        signal = _signal(kind, spec, path, source, problems)
        if dst and signal is not None:
            result.append(InputSpec(dst=dst, signal=signal))
    return result


def _seconds(spec: dict, key: str, path: KeyPath, problems: Problems, default: float | None) -> float | None:
    value = _time(spec, key, path, problems, None)
    return default if value is None else float(value)


def _signal(kind: str, spec: dict, path: KeyPath, source: Path, problems: Problems):
    num = lambda key, default=0.0: _number(spec, key, path, problems, default)  # noqa: E731
    if kind == "constant":
        return Constant(value=num("value"))
    if kind == "step":
        return Step(at=_seconds(spec, "at", path, problems, 0.0), before=num("before"), after=num("after"))
    if kind == "ramp":
        return Ramp(start=_seconds(spec, "start", path, problems, 0.0), slope=num("slope"), initial=num("initial"),
                    stop=_seconds(spec, "stop", path, problems, None))
    if kind == "sine":
        freq = spec.get("frequency")
        if isinstance(freq, str) and freq.strip().lower().endswith("hz"):
            period = _time(spec, "frequency", path, problems, positive=True)
            frequency = 0.0 if period is None else float(1 / period)
        else:
            frequency = num("frequency")
        return Sine(amplitude=num("amplitude"), frequency=frequency, phase=num("phase"), offset=num("offset"),
                    start=_seconds(spec, "start", path, problems, 0.0))
    interpolation = spec.get("interpolation", "linear")
    if interpolation not in INTERPOLATIONS:
        problems.add((*path, "interpolation"), f"expected one of {', '.join(INTERPOLATIONS)}, got {_kind(interpolation)}")
        interpolation = "linear"
    if kind == "table":
        points = spec.get("points")
        ok = (isinstance(points, list) and len(points) >= 1
              and all(isinstance(p, list) and len(p) == 2 and all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in p)
                      for p in points))
        if not ok:
            problems.add((*path, "points"), "expected a list of [time, value] pairs of numbers, e.g. [[0, 0], [0.1, 1e-3]]")
            return None
        bad = next((i for i, p in enumerate(points) if not all(_finite(x) for x in p)), None)
        if bad is not None:
            problems.add((*path, "points"), f"expected finite numbers, got {short(points[bad])} (point {bad + 1})")
            return None
        times = tuple(float(p[0]) for p in points)
        if any(b <= a for a, b in zip(times, times[1:])):
            problems.add((*path, "points"), "the times must increase strictly")
            return None
        return Table(times=times, values=tuple(float(p[1]) for p in points), interpolation=interpolation)
    file = spec.get("file")
    column = spec.get("column")
    time_column = spec.get("time_column", "time")
    for key, value in (("file", file), ("column", column), ("time_column", time_column)):
        if not isinstance(value, str):
            problems.add((*path, key), f"expected a string, got {_kind(value)}")
            return None
    if not file.isprintable():
        problems.add((*path, "file"), f"expected a file path without control characters, got {short(file)}")
        return None
    csv_path = (source.parent / file).resolve()
    if not csv_path.is_file():
        problems.add((*path, "file"), f"CSV file {csv_path} not found")
        return None
    return CsvSignal(path=csv_path, column=column, time_column=time_column, interpolation=interpolation)


def _events(node: Any, problems: Problems) -> list[EventSpec]:
    if not isinstance(node, dict):
        problems.add(("events",), f"expected a mapping of event labels to {{at, set, value}}, got {_kind(node)}")
        return []
    result = []
    for label, spec in node.items():
        path = ("events", str(label))
        spec = _keys(spec, path, EVENT_KEYS, problems, required=EVENT_KEYS)
        at = _time(spec, "at", path, problems, None)
        target = _varref(spec["set"], (*path, "set"), problems) if "set" in spec else None
        value = _scalar(spec["value"], (*path, "value"), problems) if "value" in spec else None
        if at is not None and target is not None and value is not None:
            result.append(EventSpec(label=str(label), at=at, target=target, value=value))
    result.sort(key=lambda e: e.at)
    return result


def _record(node: Any, problems: Problems) -> RecordSpec:
    node = _keys(node, ("record",), RECORD_KEYS, problems)
    interval = _time(node, "interval", ("record",), problems, positive=True)
    variables = None
    if "variables" in node:
        raw = node["variables"]
        if not isinstance(raw, list) or not raw:
            problems.add(("record", "variables"), f"expected a non-empty list of FMU.VARIABLE names, got {_kind(raw)}")
        else:
            refs = [_varref(v, ("record", "variables"), problems) for v in raw]
            variables = tuple(r for r in refs if r is not None)
            dupes = sorted({str(r) for r in variables if [str(x) for x in variables].count(str(r)) > 1})
            if dupes:
                problems.add(("record", "variables"), f"listed more than once: {', '.join(dupes)}")
    fmt = node.get("format", "csv")
    if fmt not in RECORD_FORMATS:
        problems.add(("record", "format"), f"expected one of {', '.join(RECORD_FORMATS)}, got {_kind(fmt)}"
                                           f"{suggest(str(fmt), RECORD_FORMATS)}")
        fmt = "csv"
    return RecordSpec(interval=interval, variables=variables, format=fmt)


def _metrics(node: Any, problems: Problems) -> list[MetricSpec]:
    if not isinstance(node, dict):
        problems.add(("metrics",), f"expected a mapping of metric labels to {{kind, signal, ...}}, got {_kind(node)}")
        return []
    result = []
    for label, spec in node.items():
        path = ("metrics", str(label))
        spec = _keys(spec, path, METRIC_KEYS, problems, required=("signal",))
        kind = spec.get("kind", label)
        if kind not in METRIC_KINDS:
            what = "kind" if "kind" in spec else None
            hint = suggest(str(kind), METRIC_KINDS)
            problems.add((*path, what) if what else path,
                         f"unknown metric {short(kind)}{hint} (expected one of {', '.join(METRIC_KINDS)}; "
                         "give 'kind' when the label is not a metric name)")
            continue
        signal = _varref(spec["signal"], (*path, "signal"), problems) if "signal" in spec else None
        unit = spec.get("unit")
        if unit is not None and not isinstance(unit, str):
            problems.add((*path, "unit"), f"expected a unit string such as 'm', got {_kind(unit)}")
            unit = None
        target = _number(spec, "target", path, problems, None)
        start = _seconds(spec, "start", path, problems, 0.0)
        stop = _seconds(spec, "stop", path, problems, None)
        if signal is not None:
            result.append(MetricSpec(label=str(label), kind=kind, signal=signal, target=target, start=start,
                                     stop=stop, unit=unit))
    return result
