"""Sweep files: a base scenario, the settings all cases share, and the factors whose product are the cases.

The format is in ``docs/sweeps.md``.  :func:`load_sweep` reads and checks a sweep file
and expands it into its :class:`Case` records (plain data: key paths and values);
:func:`case_data` and :func:`case_scenario` apply one case to the base scenario.  Nothing
here runs an FMU or knows how the cases are scheduled.

Every problem is collected and raised together as one
:class:`~lpmsm.orchestrator.errors.ScenarioError`, one line each,
``FILE: key.path: what is wrong``, where a list item's key path holds its index from 0
(``vary.2.observer.w.linspace``).
"""
from __future__ import annotations

import copy
import gc
import itertools
import math
from collections.abc import Callable
from dataclasses import dataclass
from fractions import Fraction
from pathlib import Path
from typing import Any

from lpmsm.orchestrator import plugins
from lpmsm.orchestrator.errors import ScenarioError, short, suggest
from lpmsm.orchestrator.problems import KeyPath, Origins, Problems
from lpmsm.orchestrator.scenario_files import load_merged, merge, read_yaml
from lpmsm.orchestrator.scenario_parse import RUN_NAME, TOP_KEYS as _SCENARIO_TOP, _build, _finite, _keys, _kind
from lpmsm.orchestrator.timebase import parse_duration

__all__ = ["Case", "UnstableIf", "Sweep", "load_sweep", "case_data", "case_prefix", "case_scenario", "MAX_CASES"]

MAX_CASES = 1_000_000
"""Most cases one sweep may expand to."""

TOP_KEYS = ("name", "description", "base", "set", "vary", "metrics", "unstable", "signals", "timeout", "retries")
FACTOR_KINDS = ("zip", "sample", "seeds")
GRID_FORMS = ("values", "linspace", "logspace")
SAMPLE_KEYS = ("n", "seed", "method")
METHODS = ("random", "latin-hypercube")
DISTRIBUTIONS = {"uniform": "[low, high]", "normal": "[mean, std]", "lognormal": "[mu, sigma]"}
UNSTABLE_KEYS = ("metric", "above", "below")
SCENARIO_KEYS = tuple(k for k in _SCENARIO_TOP if k != "include")
"""The scenario keys a sweep may set (the base's includes are already merged)."""
DURATION_KEYS = (("stop_time",), ("master", "base_step"), ("fmus", "*", "step"), ("connections", "*", "delay"),
                 ("record", "interval"), ("events", "*", "at"), ("inputs", "*", "at"), ("inputs", "*", "start"),
                 ("inputs", "*", "stop"), ("metrics", "*", "start"), ("metrics", "*", "stop"))
"""Scenario keys that hold a duration: varied values may be written as scenarios accept them
(``2 ms``), and go into the results table as float seconds."""
RATE_KEYS = (("inputs", "*", "frequency"),)
"""Scenario keys that hold a frequency: a number of Hz or a rate (``10 Hz``), tabulated in Hz."""
FILE_KEYS = (("fmus", "*", "fmu"), ("inputs", "*", "file"))
"""Scenario keys that name a file: a relative name the sweep file writes is taken relative to the sweep file."""


@dataclass(frozen=True, slots=True, kw_only=True)
class Case:
    """One case of a sweep.

    Parameters
    ----------
    index : int
        Position in expansion order, from 0.
    values : dict of str to object
        Column (a varied key as written) -> value for the results table, in factor order;
        durations in float seconds, frequencies in Hz.
    settings : tuple of (key path, value)
        What to write into the base scenario's merged mapping, ``set`` entries first.
    """

    index: int
    values: dict[str, object]
    settings: tuple[tuple[tuple[str, ...], object], ...]


@dataclass(frozen=True, slots=True, kw_only=True)
class UnstableIf:
    """A case is unstable when metric ``metric`` is above ``above`` or below ``below`` (strictly)."""

    metric: str
    above: float | None = None
    below: float | None = None

    def holds(self, value: float) -> bool:
        """Whether ``value`` (of :attr:`metric`) makes the case unstable; NaN never does."""
        return (self.above is not None and value > self.above) or (self.below is not None and value < self.below)


@dataclass(frozen=True, slots=True, kw_only=True)
class Sweep:
    """A checked sweep file and its cases.

    ``base_data`` and ``base_files`` are the base scenario's merged mapping and the file
    that set each of its key paths (:func:`~lpmsm.orchestrator.scenario_files.load_merged`);
    ``timeout_s`` is the per-case wall-time limit in seconds (None: none).
    """

    name: str
    description: str
    source: Path
    base: Path
    base_data: dict
    base_files: dict
    columns: tuple[str, ...]
    cases: tuple[Case, ...]
    metrics: tuple[str, ...] | None
    unstable: tuple[UnstableIf, ...]
    signals: bool
    timeout_s: float | None
    retries: int


@dataclass(frozen=True, slots=True)
class _Factor:
    """One factor: its (column, key path) pairs, its size, and how to make its values
    (per column, ``size`` pairs of (value for the data, value for the table))."""

    keys: tuple[tuple[str, KeyPath], ...]
    size: int
    draw: Callable[[], list[list[tuple[object, object]]]]


# --------------------------------------------------------------------------- public


def load_sweep(path: Path | str) -> Sweep:
    """Read and check sweep ``path`` (a file, or a plug-in's sweep name) and expand its cases.

    Raises
    ------
    ScenarioError
        With every problem found, one line each.
    """
    source = plugins.find_sweep(path).resolve()
    data = read_yaml(source)
    problems = Problems()
    origins = Origins(files={(): source})
    if data is None or data == {}:
        raise ScenarioError(f"{source}: empty sweep file: expected a mapping with at least base")
    if not isinstance(data, dict):
        raise ScenarioError(f"{source}: (top level): expected a mapping of sweep keys, got {_kind(data)}")
    _keys(data, (), TOP_KEYS, problems, required=("base",))
    name = data.get("name", source.stem)
    if not isinstance(name, str) or RUN_NAME.fullmatch(name) is None:
        given = "" if "name" in data else f" (the file name {source.name} gives it; set name)"
        problems.add(("name",), "expected a name that is one folder name: up to 100 letters, digits, '.', '_', "
                                f"'+' or '-', starting with a letter or digit, got {_kind(name)}{given}")
    description = data.get("description", "")
    if not isinstance(description, str):
        problems.add(("description",), f"expected a string, got {_kind(description)}")
    base = _base(data.get("base"), source, problems) if "base" in data else None
    try:
        base_data, base_files = load_merged(base) if base else ({}, {})
    except ScenarioError as exc:  # the base's own problems, each naming the base file
        for line in exc.problems:
            problems.add(("base",), line)
    if base is None or problems:
        problems.raise_if_any(origins)

    shared = copy.deepcopy(base_data)  # the base with `set` applied: what the varied keys must name
    settings = []
    for key, value in _mapping(data.get("set", {}), ("set",), problems).items():
        where = ("set", str(key))
        key_path = _key_path(key, shared, where, problems)
        if key_path is not None:
            settings.append((key_path, _rebase(key_path, value, source.parent)))
            _apply(shared, key_path, value)
    factors = _factors(data, shared, source.parent, problems, {p for p, _ in settings})
    metrics = _metric_list(data, shared, problems)
    unstable = _unstable(data.get("unstable", []), shared, problems)
    signals = data.get("signals", False)
    if not isinstance(signals, bool):
        problems.add(("signals",), f"expected true or false, got {_kind(signals)}")
    timeout = None
    if data.get("timeout") is not None:
        try:
            timeout = float(parse_duration(data["timeout"], what=""))
        except ScenarioError as exc:
            problems.add(("timeout",), str(exc).lstrip(": "))
    retries = data.get("retries", 2)
    if not _is_int(retries) or retries < 0:
        problems.add(("retries",), f"expected an integer >= 0, got {_kind(retries)}")
    total = math.prod(f.size for f in factors)
    if total > MAX_CASES:
        count = f"{total:,}" if total < 10**15 else short(total)
        sizes = " x ".join(str(f.size) if f.size < 10**15 else short(f.size) for f in factors)
        problems.add(("vary",), f"expands to {count} cases ({sizes}), more than the {MAX_CASES:,} a sweep may "
                                "have; split it or use fewer values")
    problems.raise_if_any(origins)
    return Sweep(name=name, description=description, source=source, base=base, base_data=base_data,
                 base_files=base_files, columns=tuple(c for f in factors for c, _ in f.keys),
                 cases=_expand(factors, tuple(settings)), metrics=metrics, unstable=unstable, signals=signals,
                 timeout_s=timeout, retries=retries)


def case_data(sweep: Sweep, case: Case) -> dict:
    """A deep copy of the base scenario's merged mapping with the settings of ``case`` applied.

    A setting below a shorthand expands it: a connection ``dst: src`` becomes
    ``{from: src}``, a constant input ``dst: 1.0`` becomes ``{kind: constant, value: 1.0}``.
    A mapping value merges into a mapping it replaces (as an include does; ``null``
    removes a key); any other value replaces the old one.
    """
    data = copy.deepcopy(sweep.base_data)
    for path, value in case.settings:
        _apply(data, path, value)
    return data


def case_prefix(sweep: Sweep, case: Case) -> str:
    """What a problem of ``case`` starts with: ``SWEEP: case 17 (plant.M=9.1, observer.w=0.5): ``."""
    label = ", ".join(f"{k}={v if isinstance(v, str) else short(v)}" for k, v in case.values.items())
    return f"{sweep.source}: case {case.index}{f' ({label})' if label else ''}: "


def case_scenario(sweep: Sweep, case: Case):
    """The :class:`~lpmsm.orchestrator.scenario.Scenario` of ``case`` (parsed only: no FMU is built).

    Relative files inside the base resolve against the base scenario, as when it runs alone.

    Raises
    ------
    ScenarioError
        With every problem of the case's scenario, one line each, prefixed with the sweep
        file and the case: ``SWEEP: case 17 (plant.M=9.1): FILE: key.path: ...``.
    """
    files = dict(sweep.base_files)
    for path, value in case.settings:
        _claim(files, path, value, sweep.source)
    try:
        return _build(case_data(sweep, case), sweep.base, files, ())
    except ScenarioError as exc:
        prefix = case_prefix(sweep, case)
        lines = [prefix + line for line in exc.problems]
        raise type(exc)("\n".join(lines), problems=lines) from None


# --------------------------------------------------------------------------- the sweep's keys


def _is_int(value: Any) -> bool:
    return isinstance(value, int) and not isinstance(value, bool)


def _is_number(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def _mapping(node: Any, path: KeyPath, problems: Problems) -> dict:
    if isinstance(node, dict):
        return node
    problems.add(path, f"expected a mapping of scenario keys to values, got {_kind(node)}")
    return {}


def _base(text: Any, source: Path, problems: Problems) -> Path | None:
    """The base scenario: a path relative to the sweep file, else a plug-in's scenario name."""
    if not isinstance(text, str) or not text or not text.isprintable():
        problems.add(("base",), f"expected a scenario file (relative to the sweep file) or name, got {_kind(text)}")
        return None
    path = source.parent / text
    if path.is_file():
        return path.resolve()
    named = plugins.scenario_names()
    stem = text[:-5] if text.endswith(".yaml") else text
    if text == stem and stem in named:
        return named[stem].resolve()
    problems.add(("base",), f"no scenario file {path.resolve()} and no shipped scenario named {short(text)}"
                            f"{suggest(stem, named)}")
    return None


def _metric_list(data: dict, shared: dict, problems: Problems) -> tuple[str, ...] | None:
    if "metrics" not in data:
        return None
    labels = data["metrics"]
    if not isinstance(labels, list) or not labels or not all(isinstance(m, str) for m in labels):
        problems.add(("metrics",), f"expected a non-empty list of metric labels, got {_kind(labels)}")
        return None
    known = _scenario_metrics(shared)
    for i, label in enumerate(labels):
        if label not in known:
            problems.add(("metrics", str(i)), _no_metric(label, known))
        elif label in labels[:i]:
            problems.add(("metrics", str(i)), f"metric {short(label)} is listed twice")
    return tuple(labels)


def _scenario_metrics(shared: dict) -> list[str]:
    return [str(m) for m in shared.get("metrics", {})] if isinstance(shared.get("metrics"), dict) else []


def _no_metric(label: str, known: list[str]) -> str:
    return (f"the scenario has no metric {short(label)}{suggest(label, known)} "
            f"(its metrics: {', '.join(known) or 'none'})")


def _unstable(node: Any, shared: dict, problems: Problems) -> tuple[UnstableIf, ...]:
    if not isinstance(node, list):
        problems.add(("unstable",), f"expected a list of {{metric, above or below}}, got {_kind(node)}")
        return ()
    known, found = _scenario_metrics(shared), []
    for i, spec in enumerate(node):
        where = ("unstable", str(i))
        if not isinstance(spec, dict):
            problems.add(where, f"expected a mapping {{metric: LABEL, above: X}} or {{..., below: X}}, got {_kind(spec)}")
            continue
        _keys(spec, where, UNSTABLE_KEYS, problems, required=("metric",))
        metric, bounds = spec.get("metric"), {}
        if "metric" in spec and (not isinstance(metric, str) or metric not in known):
            problems.add((*where, "metric"), _no_metric(str(metric), known))
        for key in ("above", "below"):
            if key in spec:
                bounds[key] = _number(spec[key], (*where, key), problems)
        if not bounds:
            problems.add(where, "expected above or below (or both)")
        found.append(UnstableIf(metric=str(metric), **bounds))
    return tuple(found)


def _number(value: Any, where: KeyPath, problems: Problems, kind: str = "number") -> float | None:
    """``value`` as a float: a finite number, or for a duration key also a duration (seconds),
    for a rate key a rate (Hz); None (and a problem) if it is not."""
    if kind == "duration" and (isinstance(value, str) or _is_number(value)):
        try:
            return float(parse_duration(value, what="", allow_zero=True))
        except ScenarioError as exc:
            problems.add(where, str(exc).lstrip(": "))
            return None
    if kind == "rate" and isinstance(value, str) and value.strip().lower().endswith("hz"):
        try:
            return float(1 / parse_duration(value, what=""))
        except ScenarioError as exc:
            problems.add(where, str(exc).lstrip(": "))
            return None
    if not _is_number(value) or not _finite(value):
        finite = "finite " if _is_number(value) else ""
        also = {"duration": " or a duration such as '2 ms'", "rate": " or a rate such as '10 Hz'"}.get(kind, "")
        problems.add(where, f"expected a {finite}number{also}, got {_kind(value)}")
        return None
    return float(value)


# --------------------------------------------------------------------------- scenario key paths


def _matches(path: KeyPath, patterns: tuple[KeyPath, ...]) -> bool:
    return any(len(p) == len(path) and all(a in ("*", b) for a, b in zip(p, path)) for p in patterns)


def _key_path(key: Any, data: dict, where: KeyPath, problems: Problems) -> KeyPath | None:
    """The key path in the merged scenario ``data`` that ``key`` names (``FMU.VAR`` or ``a/b/c``), or None."""
    if not isinstance(key, str) or not key:
        problems.add(where, f"expected a scenario key (FMU.VARIABLE or a key path a/b/c), got {_kind(key)}")
        return None
    fmus = data.get("fmus") if isinstance(data.get("fmus"), dict) else {}
    if "/" not in key and "." in key:
        unit, _, var = key.partition(".")
        if unit in fmus and var:
            return ("fmus", unit, "start", var)
        problems.add(where, f"no FMU named {short(unit)} in the base scenario{suggest(unit, [str(f) for f in fmus])}"
                            " (a start value is FMU.VARIABLE; any other key a path such as fmus/plant/step)")
        return None
    path = tuple(key.split("/"))
    if "" in path:
        problems.add(where, "expected a key path a/b/c without empty parts")
        return None
    if path[0] not in SCENARIO_KEYS:
        problems.add(where, f"not a scenario key{suggest(path[0], SCENARIO_KEYS)} (a scenario's keys: "
                            f"{', '.join(SCENARIO_KEYS)}; a start value: FMU.VARIABLE)")
        return None
    node = data
    for i in range(len(path) - 1):
        node = _child(node, path, i, create=False)
        if isinstance(node, str):
            problems.add(where, node)
            return None
    return path


def _child(parent: dict, path: KeyPath, i: int, *, create: bool) -> dict | str:
    """The mapping at ``path[:i + 1]`` in ``parent``, a shorthand expanded (in ``parent`` when
    ``create``), an absent ``fmus/F/start`` made empty; or a message saying why there is none."""
    key, head = path[i], path[:i + 1]
    value = parent.get(key)
    if isinstance(value, dict):
        return value
    if key not in parent and _matches(head, (("fmus", "*", "start"),)):
        value = {}
    elif key not in parent:
        return f"the base scenario has no {'/'.join(head)}{suggest(key, [str(k) for k in parent])}"
    elif isinstance(value, str) and _matches(head, (("connections", "*"),)):
        value = {"from": value}
    elif _is_number(value) and _matches(head, (("inputs", "*"),)):
        if path[i + 1:] != ("value",):
            return (f"the base's input {key} is the constant {short(value)}: only {'/'.join(head)}/value can be "
                    f"set below it (or set the whole input, {'/'.join(head)}: {{kind: ..., ...}})")
        value = {"kind": "constant", "value": value}
    else:
        return f"{'/'.join(head)} is {_kind(value)} in the base scenario, not a mapping: nothing below it can be set"
    if create:
        parent[key] = value
    return value


def _apply(data: dict, path: KeyPath, value: Any) -> None:
    """Write ``value`` at ``path`` into ``data`` (rules in :func:`case_data`)."""
    node = data
    for i in range(len(path) - 1):
        node = _child(node, path, i, create=True)
    old = node.get(path[-1])
    if value is None:
        node.pop(path[-1], None)
    elif isinstance(value, dict) and isinstance(old, dict):
        node[path[-1]] = merge(old, value)
    else:
        node[path[-1]] = copy.deepcopy(value)


def _claim(files: dict, path: KeyPath, value: Any, source: Path) -> None:
    """Record in ``files`` (key path -> file) that ``source`` set ``value`` at ``path``."""
    if isinstance(value, dict) and value:
        for key, sub in value.items():
            _claim(files, (*path, str(key)), sub, source)
        return
    for key in [k for k in files if k[:len(path)] == path]:
        del files[key]
    if value is not None:
        files[path] = source


def _rebase(path: KeyPath, value: Any, folder: Path) -> Any:
    """``value`` with the relative file names it sets (:data:`FILE_KEYS`) made absolute from ``folder``."""
    if isinstance(value, dict):
        return {k: _rebase((*path, str(k)), v, folder) for k, v in value.items()}
    if (isinstance(value, str) and value.isprintable() and _matches(path, FILE_KEYS)
            and (path[-1] == "file" or value.endswith(".fmu"))):
        return str((folder / value).resolve())
    return value


# --------------------------------------------------------------------------- factors


def _factors(data: dict, shared: dict, folder: Path, problems: Problems, set_paths: set[KeyPath]) -> list[_Factor]:
    if "vary" not in data:
        return []
    vary = data["vary"]
    if not isinstance(vary, list) or not vary:
        problems.add(("vary",), "expected a non-empty list of factors (leave vary out for a single case), "
                                f"got {_kind(vary)}")
        return []
    factors, seen = [], {}
    for i, item in enumerate(vary):
        where = ("vary", str(i))
        if not isinstance(item, dict) or len(item) != 1:
            problems.add(where, "expected one factor: a mapping of one key (KEY: values, zip: {...}, sample: {...} "
                                f"or seeds: {{KEY: n}}), got {_kind(item)}")
            continue
        (key, spec), = item.items()
        where = (*where, str(key))
        if key == "zip":
            factor = _zip(spec, shared, folder, where, problems)
        elif key == "sample":
            factor = _sample(spec, shared, where, problems)
        elif key == "seeds":
            factor = _seeds(spec, shared, where, problems)
        else:
            path = _key_path(key, shared, where, problems)
            factor = _grid(spec, key, path, folder, where, problems) if path else None
        for column, path in factor.keys if factor else ():
            clash = next((p for p in seen if p[:len(path)] == path or path[:len(p)] == p), None) or next(
                (p for p in set_paths if p[:len(path)] == path), None)
            if clash in seen:
                what = "is varied twice" if clash == path else f"overlaps {'/'.join(clash)}"
                problems.add(where, f"{column} {what} (at {seen[clash]} and vary.{i})")
            elif clash is not None:
                problems.add(where, f"{column} is also given in set ({'/'.join(clash)}): vary it or set it, not both")
            seen[path] = f"vary.{i}"
        if factor is not None:
            factors.append(factor)
    return factors


def _value_kind(path: KeyPath) -> str:
    return "duration" if _matches(path, DURATION_KEYS) else "rate" if _matches(path, RATE_KEYS) else "value"


def _grid(spec: Any, column: str, path: KeyPath, folder: Path, where: KeyPath, problems: Problems) -> _Factor | None:
    """A list of values, ``{values: [...]}``, ``{linspace: [start, stop, num]}`` or ``{logspace: [...]}``."""
    kind = _value_kind(path)
    if isinstance(spec, list):
        form, args = "values", spec
    elif isinstance(spec, dict) and len(spec) == 1 and next(iter(spec)) in GRID_FORMS:
        (form, args), = spec.items()
        where = (*where, form)
    else:
        hint = suggest(str(next(iter(spec))), GRID_FORMS) if isinstance(spec, dict) and len(spec) == 1 else ""
        problems.add(where, "expected a list of values, {values: [...]}, {linspace: [start, stop, num]} or "
                            f"{{logspace: [start, stop, num]}}, got {_kind(spec)}{hint}")
        return None
    if form == "values":
        if not isinstance(args, list) or not args:
            problems.add(where, f"expected a non-empty list of values, got {_kind(args)}")
            return None
        cells = [_cell(v, kind, (*where, str(j)), problems) for j, v in enumerate(args)]
        if None in cells:
            return None
        cells = [(_rebase(path, v, folder), t) for v, t in cells]
        return _Factor(keys=((column, path),), size=len(cells), draw=lambda: [cells])
    if not isinstance(args, list) or len(args) != 3:
        problems.add(where, f"expected [start, stop, num], got {_kind(args)}")
        return None
    start, stop = (_number(a, where, problems, kind if form == "linspace" else "number") for a in args[:2])
    num = _count(args[2], where, problems, "num, the number of values")
    if start is None or stop is None or num is None:
        return None

    def draw() -> list[list[tuple[object, object]]]:
        import numpy as np

        values = (np.linspace if form == "linspace" else np.logspace)(start, stop, num).tolist()
        return [[(v, v) for v in values]]
    return _Factor(keys=((column, path),), size=num, draw=draw)


def _cell(value: Any, kind: str, where: KeyPath, problems: Problems) -> tuple[object, object] | None:
    """(value for the data, value for the table) of one listed value, or None."""
    if kind != "value":
        number = _number(value, where, problems, kind)
        return None if number is None else (value, number)
    if isinstance(value, (bool, str)) or (_is_number(value) and _finite(value)):
        return value, value
    problems.add(where, f"expected a {'finite ' if _is_number(value) else ''}number, boolean or string, "
                        f"got {_kind(value)}")
    return None


def _count(value: Any, where: KeyPath, problems: Problems, what: str = "") -> int | None:
    if _is_int(value) and value >= 1:
        return value
    problems.add(where, f"expected an integer >= 1{f' ({what})' if what else ''}, got {_kind(value)}")
    return None


def _zip(spec: Any, shared: dict, folder: Path, where: KeyPath, problems: Problems) -> _Factor | None:
    """Lists of the same length, varied together."""
    if not isinstance(spec, dict) or not spec:
        problems.add(where, f"expected a mapping KEY: values of lists of the same length, got {_kind(spec)}")
        return None
    parts = []
    for key, values in spec.items():
        path = _key_path(key, shared, (*where, str(key)), problems)
        parts.append(_grid(values, key, path, folder, (*where, str(key)), problems) if path else None)
    if None in parts:
        return None
    if len({p.size for p in parts}) > 1:
        sizes = ", ".join(f"{c}: {p.size}" for p in parts for c, _ in p.keys)
        problems.add(where, f"the zipped lists must have the same length, got {sizes}")
        return None
    return _Factor(keys=tuple(k for p in parts for k in p.keys), size=parts[0].size,
                   draw=lambda: [column for p in parts for column in p.draw()])


def _seeds(spec: Any, shared: dict, where: KeyPath, problems: Problems) -> _Factor | None:
    """``{KEY: n}``: the integers 1..n."""
    if not isinstance(spec, dict) or len(spec) != 1:
        problems.add(where, f"expected one KEY: n (the seeds 1..n), got {_kind(spec)}")
        return None
    (key, n), = spec.items()
    path = _key_path(key, shared, (*where, str(key)), problems)
    n = _count(n, (*where, str(key)), problems, "the number of seeds")
    if path is None or n is None:
        return None
    return _Factor(keys=((key, path),), size=n, draw=lambda: [[(s, s) for s in range(1, n + 1)]])


def _sample(spec: Any, shared: dict, where: KeyPath, problems: Problems) -> _Factor | None:
    """``n`` random cases of the distributions given per key, by ``method`` from ``seed``.

    ``random``: for each key in order, ``n`` draws of :class:`numpy.random.Generator`
    (``PCG64(seed)``).  ``latin-hypercube``: one ``n x d`` sample ``u`` of
    :class:`scipy.stats.qmc.LatinHypercube` seeded the same way, column ``j`` mapped through the
    inverse CDF of key ``j``'s distribution: :math:`low + (high - low) u`,
    :math:`mean + std\\,\\Phi^{-1}(u)`, :math:`\\exp(mu + sigma\\,\\Phi^{-1}(u))`.
    """
    if not isinstance(spec, dict):
        problems.add(where, f"expected a mapping with n, seed, method and KEY: {{distribution: [a, b]}}, got {_kind(spec)}")
        return None
    meant, keys, dists, ok = set(), [], [], True
    for key, dist in spec.items():
        if key in SAMPLE_KEYS:
            continue
        sub = (*where, str(key))
        hint = suggest(str(key), SAMPLE_KEYS) if isinstance(key, str) and not {".", "/"} & set(key) else ""
        if hint:
            meant.update(k for k in SAMPLE_KEYS if f"'{k}'" in hint)
            problems.add(sub, f"unknown key{hint} (n, seed, method or a scenario key)")
            ok = False
            continue
        path = _key_path(key, shared, sub, problems)
        dist = _distribution(dist, _value_kind(path) if path else "value", sub, problems)
        keys.append((key, path))
        dists.append(dist)
        ok = ok and path is not None and dist is not None
    for key in ("n", "seed"):
        if key not in spec and key not in meant:
            problems.add((*where, key), "required key is missing")
            ok = False
    n = _count(spec["n"], (*where, "n"), problems) if "n" in spec else None
    seed = spec.get("seed")
    if "seed" in spec and (not _is_int(seed) or seed < 0):
        problems.add((*where, "seed"), f"expected an integer >= 0, got {_kind(seed)}")
        ok = False
    method = spec.get("method", "random")
    if method not in METHODS:
        problems.add((*where, "method"), f"expected one of {', '.join(METHODS)}, got {_kind(method)}"
                                         f"{suggest(str(method), METHODS)}")
        ok = False
    if not keys and ok:
        problems.add(where, "expected at least one KEY: {distribution: [a, b]} to sample")
    if not (ok and keys and n is not None):
        return None

    def draw() -> list[list[tuple[object, object]]]:
        import numpy as np

        rng = np.random.Generator(np.random.PCG64(seed))
        if method == "random":
            columns = [getattr(rng, name)(a, b, n) for name, a, b, *_ in dists]
        else:
            from scipy.stats import qmc

            try:
                lhs = qmc.LatinHypercube(len(dists), rng=rng)
            except TypeError:  # scipy < 1.15
                lhs = qmc.LatinHypercube(len(dists), seed=rng)
            u = lhs.random(n)
            columns = [_inverse_cdf(name, a, b, u[:, j]) for j, (name, a, b, *_) in enumerate(dists)]
        return [_quantized(column.tolist(), step, duration) for column, (*_, step, duration) in zip(columns, dists)]
    return _Factor(keys=tuple(keys), size=n, draw=draw)


def _inverse_cdf(name: str, a: float, b: float, u):
    """The values of distribution ``name`` (parameters ``a``, ``b``) at the probabilities ``u`` (an array)."""
    if name == "uniform":
        return a + (b - a) * u
    import numpy as np
    from scipy.stats import norm

    z = a + b * norm.ppf(u)
    return z if name == "normal" else np.exp(z)


def _distribution(spec: Any, kind: str, where: KeyPath, problems: Problems) -> tuple | None:
    """``{uniform: [low, high]}``, ``{normal: [mean, std]}`` or ``{lognormal: [mu, sigma]}``, each with an
    optional ``step: Q`` (each draw rounded to the nearest multiple of ``Q``; a duration for a duration key):
    (name, a, b, step as a Fraction or None, whether the key is a duration)."""
    forms = ", ".join(f"{{{k}: {v}}}" for k, v in DISTRIBUTIONS.items())
    step = None
    if isinstance(spec, dict) and "step" in spec:
        spec = dict(spec)
        text = spec.pop("step")
        step = _number(text, (*where, "step"), problems, kind)
        if step is not None and step <= 0:
            problems.add((*where, "step"), f"expected a step > 0, got {short(text)}")
        if step is None or step <= 0:
            return None
        step = parse_duration(text, what="") if kind == "duration" else Fraction(str(text)) \
            if isinstance(text, (int, float)) else Fraction(step)
    if not isinstance(spec, dict) or len(spec) != 1 or next(iter(spec)) not in DISTRIBUTIONS:
        hint = suggest(str(next(iter(spec))), DISTRIBUTIONS) if isinstance(spec, dict) and len(spec) == 1 else ""
        problems.add(where, f"expected one of {forms} (with an optional step: Q), got {_kind(spec)}{hint}")
        return None
    (name, args), = spec.items()
    where = (*where, name)
    if not isinstance(args, list) or len(args) != 2:
        problems.add(where, f"expected {DISTRIBUTIONS[name]}, got {_kind(args)}")
        return None
    a, b = (_number(x, where, problems, "number" if name == "lognormal" else kind) for x in args)
    if a is None or b is None:
        return None
    if name == "uniform" and a > b:
        problems.add(where, f"expected low <= high, got {short(args[0])} > {short(args[1])}")
        return None
    if name != "uniform" and b < 0:
        problems.add(where, f"expected {'std' if name == 'normal' else 'sigma'} >= 0, got {short(args[1])}")
        return None
    return name, a, b, step, kind == "duration"


def _quantized(values: list[float], step: Fraction | None, duration: bool) -> list[tuple[object, object]]:
    """(value for the data, value for the table) of each draw, rounded to a whole multiple of ``step``
    when given: a duration goes into the data as the exact ratio in seconds (``'3/1000'``), so that it
    is a whole number of ticks of any base step it is a multiple of."""
    if step is None:
        return [(v, v) for v in values]
    out = []
    for v in values:
        exact = round(Fraction(v) / step) * step
        text = str(exact.numerator) if exact.denominator == 1 else f"{exact.numerator}/{exact.denominator}"
        out.append((text if duration else float(exact), float(exact)))
    return out


def _expand(factors: list[_Factor], shared: tuple[tuple[KeyPath, object], ...]) -> tuple[Case, ...]:
    """The product of the factors, first factor slowest, as cases."""
    rows = []  # per factor, per value: (table items, settings) of that row
    for factor in factors:
        columns = [c for c, _ in factor.keys]
        paths = [p for _, p in factor.keys]
        rows.append([(tuple(zip(columns, (table for _, table in cells))),
                      tuple(zip(paths, (data for data, _ in cells)))) for cells in zip(*factor.draw())])
    enabled = gc.isenabled()
    gc.disable()  # a million cases hold no cycles: collecting while they are made would triple the time
    try:
        return tuple(Case(index=index, values=dict(itertools.chain.from_iterable(items for items, _ in combo)),
                          settings=shared + tuple(itertools.chain.from_iterable(sets for _, sets in combo)))
                     for index, combo in enumerate(itertools.product(*rows)))
    finally:
        if enabled:
            gc.enable()
