"""Check a scenario against the FMUs' model descriptions and turn it into the master's plan.

Input: a :class:`~lpmsm.orchestrator.scenario.Scenario` and one
:class:`~lpmsm.orchestrator.fmu_unit.FmuInfo` per instance (plain data, nothing
instantiated).  Output: a :class:`Setup` holding the :class:`~lpmsm.orchestrator.master.Plan`
in ticks.  Every problem is collected and reported with the file and key path:
unknown variables (with the closest names), a connection from an input or to an
output, type mismatches, start values or events on variables that cannot take them,
timing that does not fit the tick grid, and algebraic loops.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from fractions import Fraction
from pathlib import Path

from lpmsm.orchestrator.errors import ScenarioError, TimingError, short, suggest
from lpmsm.orchestrator.fmu_unit import FmuInfo
from lpmsm.orchestrator.graph import derive_order
from lpmsm.orchestrator.master import Action, Drive, Link, Plan
from lpmsm.orchestrator.results import npy_field
from lpmsm.orchestrator.problems import KeyPath, Origins, Problems
from lpmsm.orchestrator.scenario import Scenario, VarRef
from lpmsm.orchestrator.signals import make_signal
from lpmsm.orchestrator.timebase import MAX_HYPERPERIOD, fmt_seconds, gcd_all, to_ticks

__all__ = ["Setup", "wire"]


@dataclass(frozen=True, slots=True, kw_only=True)
class Setup:
    """A checked scenario, ready to run.

    ``order_source`` says where the Gauss-Seidel order came from (``explicit``,
    ``derived``) or ``jacobi``; ``units`` maps each recorded column to its SI unit
    as the model description declares it (None if undeclared); ``warnings`` are
    one-line messages about what the run will leave out, naming the file and key.
    """

    scenario: Scenario
    infos: dict[str, FmuInfo]
    plan: Plan
    order_source: str
    units: dict[str, str | None]
    warnings: tuple[str, ...] = ()


#: The types the master exchanges, for messages.
_EXCHANGED = "scalars: FMI 2 Real, Integer, Enumeration, Boolean, String; FMI 3 Float32/64, (U)Int8-64, Enumeration, Boolean, String"

_PY_TYPE = {"real": "a number", "integer": "an integer", "boolean": "true or false", "string": "a string"}


def _type_ok(kind: str, value: object) -> bool:
    if kind == "real":
        return isinstance(value, (int, float)) and not isinstance(value, bool)
    if kind == "integer":
        return isinstance(value, int) and not isinstance(value, bool)
    if kind == "boolean":
        return isinstance(value, bool)
    return isinstance(value, str)


def _value_problem(ref: VarRef | str, var, value: object) -> str | None:
    """What is wrong with setting ``value`` on ``var`` (a start value or an event), or None."""
    if not _type_ok(var.kind, value):
        return f"type mismatch: {ref} is {var.type}, expected {_PY_TYPE[var.kind]}, got {short(value)}"
    if var.kind == "integer" and not -2**31 <= value < 2**31:
        return f"{ref} is {var.type}, a 32-bit integer: {short(value)} is out of its range -2147483648 to 2147483647"
    if var.kind == "real" and isinstance(value, int) and not _exact_float(value):
        return f"{ref} is {var.type}: the integer {short(value)} has no exact 64-bit float value"
    if var.kind == "string" and "\0" in value:
        return f"{ref} is {var.type}: a string value cannot contain a NUL character"
    return None


def _exact_float(value: int) -> bool:
    try:
        return float(value) == value
    except OverflowError:
        return False


def _var(infos: dict[str, FmuInfo], ref: VarRef, key: KeyPath, problems: Problems, *,
         causality: tuple[str, ...] | None = None, role: str = ""):
    info = infos.get(ref.unit)
    if info is None:
        problems.add(key, f"no FMU named {ref.unit!r}{suggest(ref.unit, infos)}")
        return None
    var = info.variables.get(ref.var)
    if var is None:
        pool = [v.name for v in info.variables.values() if causality is None or v.causality in causality]
        problems.add(key, f"FMU {ref.unit!r} ({info.model_name}) has no variable {short(ref.var)}"
                          f"{suggest(ref.var, pool) or suggest(ref.var, info.variables)}")
        return None
    if var.kind is None:
        problems.add(key, f"{ref} has type {var.type_text()}, which the master does not exchange "
                          f"({_EXCHANGED})")
        return None
    if causality is not None and var.causality not in causality:
        names = [v.name for v in info.variables.values() if v.causality in causality]
        problems.add(key, f"{ref} is {_article(var.causality)} {var.causality} of {ref.unit!r}; {role} "
                          f"(candidates: {', '.join(names[:12]) or 'none'})")
        return None
    return var


def _article(word: str) -> str:
    return "an" if word[:1] in "aeiou" else "a"


def wire(scenario: Scenario, infos: dict[str, FmuInfo]) -> Setup:
    """Check ``scenario`` against ``infos`` (one per FMU instance) and build its :class:`Setup`.

    Raises
    ------
    ScenarioError
        With every problem found (a :class:`TimingError` if all are about timing).
    """
    problems = Problems()
    origins = scenario.origins or Origins(files={(): scenario.source})
    seen: dict[Path, str] = {}
    for spec in scenario.fmus:
        info = infos[spec.name]
        if info.only_once_per_process and info.path in seen:
            problems.add(("fmus", spec.name, "fmu"), f"{info.path.name} can be instantiated only once per process "
                                                  f"(canBeInstantiatedOnlyOncePerProcess) and is also used by {seen[info.path]!r}")
        seen.setdefault(info.path, spec.name)
        for var_name, value in spec.start:
            key = ("fmus", spec.name, "start", var_name)
            var = _var(infos, VarRef(unit=spec.name, var=var_name), key, problems,
                       causality=("parameter", "input"), role="start values can be given only for parameters and inputs")
            if var is None:
                continue
            if var.variability == "constant":
                problems.add(key, f"{spec.name}.{var_name} is a constant and cannot be set")
            elif value is not None and (problem := _value_problem(f"{spec.name}.{var_name}", var, value)):
                problems.add(key, problem)

    links, driven = [], {}
    for c in scenario.connections:
        key = ("connections", str(c.dst))
        src = _var(infos, c.src, (*key, "from"), problems, causality=("output",),
                   role="a connection must start at an output")
        dst = _var(infos, c.dst, key, problems, causality=("input",), role="a connection must end at an input")
        driven[str(c.dst)] = ".".join(key)
        if src is None or dst is None:
            continue
        if src.kind != dst.kind:
            problems.add(key, f"type mismatch: {c.src} is {src.type} but {c.dst} is {dst.type}")
            continue
        if (c.gain, c.offset) != (1.0, 0.0) and src.kind != "real":
            problems.add(key, f"gain and offset apply to Real connections only; {c.src} is {src.type}")
        links.append(c)

    drives = []
    for i in scenario.inputs:
        key = ("inputs", str(i.dst))
        dst = _var(infos, i.dst, key, problems, causality=("input",), role="an external signal must drive an input")
        driven[str(i.dst)] = ".".join(key)
        if dst is None:
            continue
        if dst.kind != "real":
            problems.add(key, f"type mismatch: external signals are Real but {i.dst} is {dst.type}; "
                              "set it with a start value or an event")
            continue
        try:
            fn = make_signal(i.signal)
        except ScenarioError as exc:
            problems.add(key, str(exc))
            continue
        drives.append(Drive(dst_unit=i.dst.unit, dst_var=i.dst.var, fn=fn))

    for e in scenario.events:
        key = ("events", e.label, "set")
        var = _var(infos, e.target, key, problems, causality=("parameter", "input"),
                   role="an event can set only a tunable parameter or an input")
        if var is None:
            continue
        if var.causality == "parameter" and var.variability != "tunable":
            problems.add(key, f"{e.target} is a {var.variability} parameter: it can only be given as a start value "
                              "(an event needs variability='tunable')")
        elif var.causality == "input" and str(e.target) in driven:
            problems.add(key, f"{e.target} is driven by {driven[str(e.target)]}; an event may set only an undriven input")
        elif problem := _value_problem(e.target, var, e.value):
            problems.add(("events", e.label, "value"), problem)

    warnings = []
    if scenario.record.variables is None:
        outputs = [(s.name, infos[s.name].variables[o]) for s in scenario.fmus for o in infos[s.name].outputs()]
        record = [VarRef(unit=unit, var=v.name) for unit, v in outputs if v.kind is not None]
        left_out = [f"{unit}.{v.name} ({v.type_text()})" for unit, v in outputs if v.kind is None]
        if left_out:
            file, key = origins.locate(("record",))
            warnings.append(f"{file}: {key}: outputs not recorded, since the master does not exchange their type "
                            f"({_EXCHANGED}): {', '.join(left_out)}")
    else:
        record = [r for r in scenario.record.variables
                  if _var(infos, r, ("record", "variables"), problems) is not None]
    if scenario.record.format == "npy":
        for r in record:
            var = infos[r.unit].variables[r.var]
            if npy_field(var.kind, var.type) is None:
                problems.add(("record", "format"), f"npy cannot record {r} ({var.type_text()}): "
                                                   "record it with format csv, or leave it out of record.variables")
    recorded = {str(r) for r in record}
    units = {str(r): infos[r.unit].variables[r.var].unit for r in record}
    for m in scenario.metrics:
        key = ("metrics", m.label, "signal")
        var = _var(infos, m.signal, key, problems)
        if var is None:
            continue
        if str(m.signal) not in recorded:
            problems.add(key, f"{m.signal} is not recorded; add it to record.variables")
        elif var.kind not in ("real", "integer"):
            problems.add(key, f"metrics need a numeric signal; {m.signal} is {var.type}")

    plan_args = _timing(scenario, infos, problems)
    order_source = "jacobi"
    order = tuple(s.name for s in scenario.fmus)
    if scenario.master.algorithm == "gauss-seidel":
        if scenario.master.order is not None:
            order, order_source = scenario.master.order, "explicit"
        elif not problems:
            edges = [(c.src.unit, c.src.var, c.dst.unit, c.dst.var) for c in links if c.delay == 0]
            try:
                order = derive_order(order, edges, lambda u, v: infos[u].feedthrough(v))
                order_source = "derived"
            except ScenarioError as exc:
                problems.add(("master", "order"), str(exc))
    problems.raise_if_any(origins)

    base, stop, steps, delays, events, record_every = plan_args
    plan = Plan(base=base, stop=stop, steps=tuple((n, steps[n]) for n in order),
                algorithm=scenario.master.algorithm,
                links=tuple(Link(src_unit=c.src.unit, src_var=c.src.var, dst_unit=c.dst.unit, dst_var=c.dst.var,
                                 delay=delays[str(c.dst)], gain=c.gain, offset=c.offset) for c in links),
                drives=tuple(drives),
                actions=tuple(Action(tick=events[e.label], unit=e.target.unit, var=e.target.var, value=e.value,
                                     label=e.label) for e in scenario.events),
                record_every=record_every, record=tuple((r.unit, r.var) for r in record))
    return Setup(scenario=scenario, infos=infos, plan=plan, order_source=order_source, units=units,
                 warnings=tuple(warnings))


def _timing(scenario: Scenario, infos: dict[str, FmuInfo], problems: Problems):
    """Base step, stop, steps, delays, event ticks and recording interval, in ticks."""
    steps_s = {s.name: s.step for s in scenario.fmus}
    delays_s = {str(c.dst): c.delay for c in scenario.connections}
    if scenario.master.base_step is not None:
        base = scenario.master.base_step
        where = "the master.base_step"
    else:
        base = gcd_all([*steps_s.values(), *(d for d in delays_s.values() if d > 0)])
        where = "the base step"
    steps, delays, events = {}, {}, {}
    if base <= 0:
        return base, 0, steps, delays, events, 1
    for name, value in steps_s.items():
        try:
            steps[name] = to_ticks(value, base, what=f"step of {name}", allow_zero=False)
        except TimingError as exc:
            problems.add(("fmus", name, "step"), str(exc), timing=True)
    for dst, value in delays_s.items():
        try:
            delays[dst] = to_ticks(value, base, what=f"delay of {dst}")
        except TimingError as exc:
            problems.add(("connections", dst, "delay"), str(exc), timing=True)
    stop = 0
    try:
        stop = to_ticks(scenario.stop_time, base, what="stop_time", allow_zero=False)
    except TimingError as exc:
        problems.add(("stop_time",), str(exc), timing=True)
    for name, n in steps.items():
        if stop and stop % n and not infos[name].can_handle_variable_step:
            problems.add(("stop_time",), f"stop_time = {fmt_seconds(scenario.stop_time)} is not a whole number of "
                                      f"steps of {name} ({fmt_seconds(scenario.fmu(name).step)}), and {name} cannot "
                                      "shorten its last step (canHandleVariableCommunicationStepSize is false)",
                         timing=True)
    _step_multiples(scenario, infos, problems)
    for e in scenario.events:
        try:
            events[e.label] = to_ticks(e.at, base, what=f"time of event {e.label}")
        except TimingError as exc:
            problems.add(("events", e.label, "at"), str(exc), timing=True)
            continue
        if stop and events[e.label] >= stop:
            problems.add(("events", e.label, "at"), f"event at {fmt_seconds(e.at)} is not before stop_time "
                                                 f"{fmt_seconds(scenario.stop_time)}", timing=True)
    interval = scenario.record.interval
    if interval is None:
        interval = min(steps_s.values())
    record_every = 1
    try:
        record_every = to_ticks(interval, base, what="record.interval", allow_zero=False)
    except TimingError as exc:
        problems.add(("record", "interval"), str(exc), timing=True)
    period = record_every
    for n in steps.values():
        period = period * n // math.gcd(period, n)
    if period > MAX_HYPERPERIOD:
        problems.add(("master",), f"{where} {fmt_seconds(base)} is too fine to run: the schedule repeats only every "
                               f"{period} ticks (limit {MAX_HYPERPERIOD}); choose steps that are simple multiples "
                               "of one another", timing=True)
    if stop > 2**53:
        problems.add(("stop_time",), f"{stop} ticks of {fmt_seconds(base)} exceed the exact range of the time stamps",
                     timing=True)
    return base, stop, steps, delays, events, record_every


def _step_multiples(scenario: Scenario, infos: dict[str, FmuInfo], problems: Problems) -> None:
    """Each FMU that declares a step rule (``FmuInfo.step_multiple_of``) gets a whole multiple of it.

    The period is the start value the scenario gives the rule's parameter (e.g. ``Ts``),
    else the annotation's default.
    """
    for spec in scenario.fmus:
        info = infos.get(spec.name)
        if info is None or info.step_multiple_of is None:
            continue
        period, source = info.step_multiple_of, "its default"
        given = dict(spec.start).get(info.step_parameter) if info.step_parameter else None
        if isinstance(given, (int, float)) and not isinstance(given, bool) and math.isfinite(given) and given > 0:
            period, source = Fraction(repr(float(given))), "its start value"
        if spec.step % period:
            what = info.step_parameter or "its sample period"
            problems.add(("fmus", spec.name, "step"),
                         f"step of {spec.name} ({fmt_seconds(spec.step)}) is not a whole multiple of {what} = "
                         f"{fmt_seconds(period)} ({source}); the FMU takes only steps n*{what} (its model "
                         "description's CommunicationStep annotation)", timing=True)
