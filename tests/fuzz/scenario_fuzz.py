"""Property-based fuzzing of the scenario reader and checker: mutations of the shipped scenarios.

Shared by the short run in CI (``tests/fuzz/test_scenario_fuzz.py``) and the long run
(``python tests/fuzz/fuzz_scenarios.py --examples 10000``).  Each example takes one shipped
scenario, mutates its own file (the includes stay as shipped) and checks it in-process as
``lpmsm check`` does (:func:`lpmsm.orchestrator.runner.prepare`: load, describe the FMUs,
wire), the model descriptions read once.  The properties:

- the checker returns a :class:`~lpmsm.orchestrator.wiring.Setup` or raises a
  :class:`~lpmsm.orchestrator.errors.CosimError`, never anything else (no traceback), within
  a deadline (no hang);
- a refusal is one line per problem, ``FILE: key.path: message``, short, with short numbers;
- a scenario that passes holds exactly the values it was given: the stop time, steps, base
  step, delays, gains, start values, event times and values, signal parameters and recording
  interval of the Setup equal those of the merged mapping, read independently here, and every
  number is finite; the run name is one safe folder name.
"""
from __future__ import annotations

import contextlib
import functools
import math
import re
import shutil
from fractions import Fraction
from pathlib import Path
from typing import Any

import yaml
from hypothesis import strategies as st

from lpmsm.orchestrator import runner
from lpmsm.orchestrator.errors import CosimError
from lpmsm.orchestrator.scenario_files import load_merged
from lpmsm.orchestrator.scenario import Constant, CsvSignal, Ramp, Sine, Step, Table
from lpmsm.orchestrator.wiring import Setup

REPO = Path(__file__).resolve().parents[2]
SCENARIOS = REPO / "scenarios"
SHIPPED = sorted(p.name for p in SCENARIOS.glob("*.yaml"))

MAX_LINE = 400
"""Longest problem line accepted."""
MAX_DIGITS = 30
"""Longest run of digits in a message (generated strings are shorter, so a longer run is a number printed long)."""

# ----------------------------------------------------------------------------- the workspace


def workspace(root: Path) -> Path:
    """A copy of ``scenarios/`` (with ``parts/``) under ``root``, for mutated files to include from,
    plus ``flat-<name>``: each shipped scenario with its includes merged in, so that a mutation of
    one file reaches every key (the start values and events live in the included parts)."""
    dest = root / "scenarios"
    if not dest.is_dir():
        shutil.copytree(SCENARIOS, dest, ignore=shutil.ignore_patterns("__pycache__", "*.py"))
        for name in SHIPPED:
            merged, _ = load_merged(SCENARIOS / name)
            (dest / f"flat-{name}").write_text(yaml.safe_dump(merged, sort_keys=False), encoding="utf-8")
    return dest


@contextlib.contextmanager
def described_once():
    """Patch the runner's ``describe`` to read each model description once (it is pure for a given file)."""
    original = runner.describe
    cached = functools.lru_cache(maxsize=None)(lambda path, name: original(path, name=name))
    runner.describe = lambda path, *, name: cached(Path(path), name)
    try:
        yield
    finally:
        runner.describe = original


def check(path: Path, fmu_dir: Path) -> Setup | CosimError:
    """``lpmsm check`` in-process: the Setup, or the refusal (any other exception propagates)."""
    try:
        return runner.prepare(path, fmu_dir=fmu_dir)
    except CosimError as exc:
        return exc


# ----------------------------------------------------------------------------- mutations

_DURATIONS = ["1 ms", "1 mss", "-1 ms", "1/0", "1/30000", "30 kHz", "0 Hz", "1e400", "'1e400'", "1e-400", "1e999999",
              "0", "0.0", "3.3333333333333335e-05", "2 min", "1/3 ms", "ms", "", " ", "1//2", "5 us", "nan", "inf"]
_NUMBERS = [math.nan, math.inf, -math.inf, 1e308, -1e308, 5e-324, 0.0, -0.0, -1.0, 1e-3, 10**15, 10**20, 10**400,
            -10**300, 2**31, -2**31 - 1, 2**53 + 1, 0, -1, 1, True, False]
_NAMES = ["../escaped", "/abs", "a/b", "", ".", "..", "ok-name", "x" * 200, "con", "a b", "名前"]


def scalars() -> st.SearchStrategy:
    """Replacement values: other types, NaN/inf, huge, negative, strings, durations, names."""
    return st.one_of(
        st.sampled_from(_NUMBERS),
        st.floats(allow_nan=True, allow_infinity=True),
        st.integers(min_value=-2**70, max_value=2**70),
        st.none(),
        st.text(max_size=20),
        st.sampled_from(_DURATIONS), st.sampled_from(_NAMES),
        st.lists(st.integers(-3, 3), max_size=3),
        st.dictionaries(st.sampled_from(["a", "kind", "from", "value"]), st.integers(-3, 3), max_size=2),
    )


def _paths(node: Any, path: tuple = ()) -> list[tuple]:
    """Every key path of ``node`` (list items by index), parents before children."""
    found = [path] if path else []
    if isinstance(node, dict):
        for key, value in node.items():
            found += _paths(value, (*path, key))
    elif isinstance(node, list):
        for i, value in enumerate(node):
            found += _paths(value, (*path, i))
    return found


def _parent(data: Any, path: tuple) -> Any:
    for key in path[:-1]:
        data = data[key]
    return data


@st.composite
def tree_mutation(draw, data: dict) -> tuple[dict, str]:
    """``data`` (a scenario file's own mapping) with one mutation: a value replaced, a key deleted,
    renamed or added; and a description of it."""
    paths = _paths(data)
    op = draw(st.sampled_from(["replace", "replace", "replace", "number", "number", "delete", "rename", "add"]))
    # half of the time a leaf holding a number or a duration: where a wrong value would go unnoticed
    leaves = [p for p in paths if isinstance(_parent(data, p)[p[-1]], (int, float, str)) and p[-1] != "description"]
    numbers = [p for p in leaves if not isinstance(_parent(data, p)[p[-1]], str)]
    pool = numbers if op == "number" and numbers else leaves if leaves and draw(st.booleans()) else paths
    path = draw(st.sampled_from(pool)) if pool else ()
    if not path:
        op = "add"
    parent = _parent(data, path) if path else data
    if op == "number":  # a number changed to another number: special, huge, negative, of another type
        parent[path[-1]] = draw(st.one_of(st.sampled_from([math.nan, math.inf, -math.inf]), st.sampled_from(_NUMBERS),
                                          st.floats(), st.integers()))
    elif op == "replace":
        parent[path[-1]] = draw(scalars())
    elif op == "delete":
        if isinstance(parent, dict):
            del parent[path[-1]]
        else:
            parent.pop(path[-1])
    elif op == "rename" and isinstance(parent, dict):
        key = str(path[-1])
        new = draw(st.one_of(st.text(max_size=12), st.just(key[:-1]), st.just(key + "s"), st.just(key.upper()),
                             st.integers(-3, 3)))
        if new not in parent:
            parent[new] = parent.pop(path[-1])
    else:
        target = parent[path[-1]] if path and isinstance(parent[path[-1]], dict) else data
        target[draw(st.text(min_size=1, max_size=12))] = draw(scalars())
    return data, f"{op} {'.'.join(map(str, path))}"


@st.composite
def text_mutation(draw, raw: bytes) -> tuple[bytes, str]:
    """``raw`` with a line duplicated or deleted, bytes inserted (non-UTF-8 among them) or the file truncated."""
    lines = raw.splitlines(keepends=True)
    op = draw(st.sampled_from(["duplicate", "delete", "bytes", "truncate"]))
    if op == "truncate":
        at = draw(st.integers(0, len(raw)))
        return raw[:at], f"truncate at {at}"
    i = draw(st.integers(0, max(len(lines) - 1, 0)))
    if op == "duplicate" and lines:
        return b"".join(lines[:i + 1] + lines[i:]), f"duplicate line {i + 1}"
    if op == "delete" and lines:
        return b"".join(lines[:i] + lines[i + 1:]), f"delete line {i + 1}"
    at = draw(st.integers(0, len(raw)))
    junk = draw(st.one_of(st.sampled_from([b"\xff", b"\xe9", b"\xc3", b"\x00", b"\xef\xbb\xbf", b"\t", b"\r", b":", b"- "]),
                          st.binary(min_size=1, max_size=4)))
    return raw[:at] + junk + raw[at:], f"insert {junk!r} at {at}"


@st.composite
def mutated_file(draw, folder: Path) -> tuple[Path, str]:
    """Write one mutated shipped scenario into ``folder`` (the :func:`workspace`); its path and what was done."""
    name = draw(st.sampled_from(SHIPPED))
    name = draw(st.sampled_from([name, f"flat-{name}"]))
    raw = (folder / name).read_bytes()
    rounds = draw(st.sampled_from([1, 1, 1, 2]))
    what = [name]
    for _ in range(rounds):
        if draw(st.booleans()):
            try:
                data = yaml.safe_load(raw.decode("utf-8"))
            except (UnicodeDecodeError, yaml.YAMLError):
                data = None
            if isinstance(data, dict):
                data, op = draw(tree_mutation(data))
                raw = yaml.safe_dump(data, sort_keys=False, allow_unicode=True).encode("utf-8")
                what.append(op)
                continue
        raw, op = draw(text_mutation(raw))
        what.append(op)
    path = folder / f"fuzz-{name}"
    path.write_bytes(raw)
    return path, "; ".join(what)


# ----------------------------------------------------------------------------- the properties

_UNITS = {"s": 1.0, "ms": 1e-3, "us": 1e-6, "µs": 1e-6, "ns": 1e-9, "min": 60.0}
_RATES = {"hz": 1.0, "khz": 1e3, "mhz": 1e6}


def _seconds(value: Any) -> float:
    """A duration as given, read independently of the timebase (float arithmetic)."""
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        return float(value)
    match = re.fullmatch(r"\s*([^/\sa-zA-Zµ]+)(?:\s*/\s*([^\sa-zA-Zµ]+))?\s*([a-zA-Zµ]*)\s*", str(value))
    assert match, f"accepted a duration {value!r} that is not a number, ratio or number with a unit"
    num, den, unit = match.groups()
    number = float(num) / (float(den) if den else 1.0)
    if unit.lower() in _RATES and unit not in _UNITS:
        return 1.0 / (number * _RATES[unit.lower()])
    return number * _UNITS[unit or "s"]


def _same_time(got: Fraction | float, given: Any, what: str) -> None:
    expected = _seconds(given)
    assert math.isfinite(float(got)) and abs(float(got) - expected) <= 1e-9 * abs(expected), \
        f"{what}: the Setup holds {float(got)!r} s, the scenario gave {given!r}"


def _same_number(got: float, given: Any, what: str) -> None:
    assert math.isfinite(got) and got == float(given), f"{what}: the Setup holds {got!r}, the scenario gave {given!r}"


def _same_value(got: Any, given: Any, what: str) -> None:
    assert type(got) is type(given) and got == given, f"{what}: the Setup holds {got!r}, the scenario gave {given!r}"
    if isinstance(got, float):
        assert math.isfinite(got), f"{what}: non-finite {got!r} accepted"


def assert_refusal_is_clear(exc: CosimError) -> None:
    """One line per problem, ``FILE: key: message``, short, numbers short."""
    lines = str(exc).split("\n")
    assert list(getattr(exc, "problems", lines)) == lines, "problems and message differ"
    for line in lines:
        assert line.strip(), "an empty problem line"
        assert len(line) <= MAX_LINE, f"a {len(line)}-character line: {line[:120]}..."
        assert re.match(r"^[^\s:][^:]*: ", line), f"not FILE: ...: {line!r}"
        assert "Traceback" not in line
        longest = max((len(m) for m in re.findall(r"\d+", line)), default=0)
        assert longest <= MAX_DIGITS, f"a {longest}-digit number in {line[:160]}..."


def assert_holds_what_it_was_given(setup: Setup) -> None:
    """Every value of the Setup equals the merged mapping's, read independently."""
    scn, plan = setup.scenario, setup.plan
    r = scn.resolved
    base = plan.base
    assert re.fullmatch(r"[^\W_][\w.+-]{0,99}", scn.name) and scn.name not in (".", ".."), f"unsafe name {scn.name!r}"
    assert scn.name == r.get("name", scn.source.stem)
    _same_time(plan.stop * base, r["stop_time"], "stop_time")
    if "base_step" in (r.get("master") or {}):
        _same_time(base, r["master"]["base_step"], "master.base_step")
    for name, n in plan.steps:
        _same_time(n * base, r["fmus"][name]["step"], f"fmus.{name}.step")
    for spec in scn.fmus:
        start = r["fmus"][spec.name].get("start") or {}
        assert [k for k, _ in spec.start] == [str(k) for k in start], f"fmus.{spec.name}.start keys"
        for (var, got), given in zip(spec.start, start.values()):
            _same_value(got, given, f"fmus.{spec.name}.start.{var}")
    connections = r.get("connections") or {}
    assert len(plan.links) == len(connections)
    for link in plan.links:
        given = connections[f"{link.dst_unit}.{link.dst_var}"]
        given = {"from": given} if isinstance(given, str) else given
        what = f"connections.{link.dst_unit}.{link.dst_var}"
        assert f"{link.src_unit}.{link.src_var}" == given["from"].strip() or given["from"] == f"{link.src_unit}.{link.src_var}"
        if "delay" in given:
            _same_time(link.delay * base, given["delay"], f"{what}.delay")
        else:
            assert link.delay == 0
        _same_number(link.gain, given.get("gain", 1.0), f"{what}.gain")
        _same_number(link.offset, given.get("offset", 0.0), f"{what}.offset")
    inputs = r.get("inputs") or {}
    assert len(scn.inputs) == len(inputs)
    for spec in scn.inputs:
        given = inputs[str(spec.dst)]
        given = {"kind": "constant", "value": given} if not isinstance(given, dict) else given
        _check_signal(spec.signal, given, f"inputs.{spec.dst}")
    events = r.get("events") or {}
    assert len(plan.actions) == len(events)
    for action in plan.actions:
        given = events[action.label]
        _same_time(action.tick * base, given["at"], f"events.{action.label}.at")
        _same_value(action.value, given["value"], f"events.{action.label}.value")
        assert f"{action.unit}.{action.var}" == given["set"]
    record = r.get("record") or {}
    if "interval" in record:
        _same_time(plan.record_every * base, record["interval"], "record.interval")
    else:
        assert plan.record_every * base == min(s.step for s in scn.fmus)


def _check_signal(signal, given: dict, what: str) -> None:
    numbers = {Constant: {"value": None}, Step: {"before": 0.0, "after": None},
               Ramp: {"slope": None, "initial": 0.0}, Sine: {"amplitude": None, "phase": 0.0, "offset": 0.0}}
    times = {Step: {"at": 0.0}, Ramp: {"start": 0.0, "stop": None}, Sine: {"start": 0.0}}
    for key, default in numbers.get(type(signal), {}).items():
        _same_number(getattr(signal, key), given.get(key, default), f"{what}.{key}")
    for key, default in times.get(type(signal), {}).items():
        if key in given:
            _same_time(getattr(signal, key), given[key], f"{what}.{key}")
        else:
            assert getattr(signal, key) == default
    if isinstance(signal, Sine):
        freq = given["frequency"]
        if isinstance(freq, str) and freq.strip().lower().endswith("hz"):
            _same_time(1 / signal.frequency, freq, f"{what}.frequency")
        else:
            _same_number(signal.frequency, freq, f"{what}.frequency")
    if isinstance(signal, Table):
        for (t, y), (gt, gy) in zip(zip(signal.times, signal.values), given["points"], strict=True):
            _same_number(t, gt, f"{what}.points")
            _same_number(y, gy, f"{what}.points")
    if isinstance(signal, CsvSignal):
        assert signal.column == given["column"]


def check_example(path: Path, fmu_dir: Path) -> Setup | CosimError:
    """The properties for one mutated file; returns the checker's result."""
    result = check(path, fmu_dir)
    if isinstance(result, CosimError):
        assert_refusal_is_clear(result)
    else:
        assert_holds_what_it_was_given(result)
    return result
