"""The multirate co-simulation master: integer ticks, one loop, one documented order.

This module knows nothing of YAML or FMI; it drives objects that follow the
:class:`Unit` protocol according to a :class:`Plan`.  The semantics are those of
``docs/orchestrator.md``; in short, with the tick counter :math:`k`, the base
step :math:`\\Delta`, :math:`t_k = k\\Delta` and unit :math:`u` stepping every
:math:`n_u` ticks:

Order within tick :math:`k`
    1. every scenario event with tick :math:`\\le k` not yet applied is applied
       (in time order, then in file order);
    2. each unit with :math:`k \\bmod n_u = 0` ("due") reads its inputs, is stepped
       with ``do_step(t_k, n_u \\Delta)`` and its outputs are read back, in the
       algorithm's order;
    3. if :math:`(k+1) \\bmod r = 0` the observers read one row stamped
       :math:`t_{k+1}` (a row stamped 0 is read after initialization).

Gauss-Seidel
    units step in ``plan.order``; a unit reads the newest values, so an output of
    a unit earlier in the order reaches a later unit in the same tick.
Jacobi
    every due unit reads its inputs before any of them steps: values from before
    the tick.
Hold and sampling
    the master holds each output from one step of its unit to the next
    (zero-order hold); a slower unit samples a faster one at its own instants.
Delay
    a connection with delay :math:`D` ticks delivers at tick :math:`k` exactly the
    value it would have delivered without delay at tick :math:`k - D`; before the
    start it delivers the source's output after initialization.
Gain and offset
    ``dst = gain * src + offset``.
Ending early
    before tick :math:`k` (before its events) the master looks at the ``interrupt``
    list given to :meth:`Master.run`; if a signal number is there it raises
    :class:`~lpmsm.orchestrator.errors.Interrupted` at :math:`t_k`.  A unit whose step
    at tick :math:`k` raises :class:`~lpmsm.orchestrator.errors.TerminationRequest`
    ends the run normally at :math:`t_k`: the rest of tick :math:`k` is not done and
    no row stamped :math:`t_{k+1}` is read.
"""
from __future__ import annotations

import math
import operator
import time as _time
from collections import deque
from dataclasses import dataclass, field
from fractions import Fraction
from typing import Any, Callable, Mapping, Protocol, Sequence

from lpmsm.orchestrator.errors import Interrupted, TerminationRequest, TimingError
from lpmsm.orchestrator.timebase import MAX_HYPERPERIOD, tick_time

__all__ = ["Unit", "Observer", "Link", "Drive", "Action", "Plan", "Master", "RunStats"]


class Unit(Protocol):
    """What the master needs of a co-simulation unit (an FMU or a mock).

    ``bind`` fixes, once, which inputs ``step`` receives (in that order) and which
    variables ``outputs``/``step`` return (in that order).
    """

    name: str

    def bind(self, inputs: Sequence[str], outputs: Sequence[str]) -> None: ...

    def outputs(self) -> Sequence[Any]: ...

    def step(self, t: float, h: float, inputs: Sequence[Any]) -> Sequence[Any]:
        """Set the bound inputs, advance from ``t`` by ``h`` seconds, return the bound outputs."""

    def set_value(self, var: str, value: Any, t: float) -> None: ...


class Observer(Protocol):
    """Reads rows; never writes to units."""

    def start(self, columns: Sequence[str]) -> None: ...

    def observe(self, t: float, row: Sequence[Any]) -> None: ...


@dataclass(frozen=True, slots=True, kw_only=True)
class Link:
    """``dst_unit.dst_var = gain * src_unit.src_var(delayed by delay ticks) + offset``."""

    src_unit: str
    src_var: str
    dst_unit: str
    dst_var: str
    delay: int = 0
    gain: float = 1.0
    offset: float = 0.0


@dataclass(frozen=True, slots=True, kw_only=True)
class Drive:
    """An external signal ``fn(t)`` (t in seconds) into ``dst_unit.dst_var``."""

    dst_unit: str
    dst_var: str
    fn: Callable[[float], Any]


@dataclass(frozen=True, slots=True, kw_only=True)
class Action:
    """At tick ``tick`` set ``unit.var = value`` (a scenario event)."""

    tick: int
    unit: str
    var: str
    value: Any
    label: str = ""


@dataclass(frozen=True, slots=True, kw_only=True)
class Plan:
    """Everything the master needs, in ticks.

    Parameters
    ----------
    base : Fraction
        Base step in seconds.
    stop : int
        Stop time in ticks.
    steps : tuple of (str, int)
        Communication step of each unit in ticks, in stepping order.
    algorithm : str
        ``gauss-seidel`` (units step in the order of ``steps``) or ``jacobi``.
    links, drives, actions
        Connections, external inputs and events.
    record_every : int
        Recording interval in ticks.
    record : tuple of (str, str)
        Recorded (unit, variable) pairs; a variable can be any the unit can read.
    """

    base: Fraction
    stop: int
    steps: tuple[tuple[str, int], ...]
    algorithm: str = "gauss-seidel"
    links: tuple[Link, ...] = ()
    drives: tuple[Drive, ...] = ()
    actions: tuple[Action, ...] = ()
    record_every: int = 1
    record: tuple[tuple[str, str], ...] = ()


@dataclass(slots=True, kw_only=True)
class RunStats:
    """What a run did: steps per unit, ticks done, wall time in seconds.

    ``terminated`` is the message of the :class:`~lpmsm.orchestrator.errors.TerminationRequest`
    that ended the run before its stop time, or ``None``.
    """

    steps: dict[str, int] = field(default_factory=dict)
    ticks_done: int = 0
    rows: int = 0
    wall_time: float = 0.0
    terminated: str | None = None


class _Slot:
    """One unit's compiled data for the hot loop."""

    __slots__ = ("name", "unit", "step", "n", "h", "tail_k", "tail_h", "a", "b", "read", "taps", "count",
                 "outputs", "inputs")

    def __init__(self, name: str, unit: Unit, n: int) -> None:
        self.name = name
        self.unit = unit
        self.step = unit.step
        self.n = n
        self.h = 0.0
        self.tail_k = -1
        self.tail_h = 0.0
        self.a = self.b = 0
        self.read: Callable[[int, float], Sequence[Any]] = lambda k, t: ()
        self.taps: list[tuple[deque, int]] = []
        self.count = 0
        self.outputs: list[str] = []
        self.inputs: list[str] = []


_NEVER = -(10**18)


class Master:
    """Run a :class:`Plan` over a set of units.

    Parameters
    ----------
    units : mapping of str to Unit
        The units by name, already instantiated and initialized.
    plan : Plan
        Timing, wiring and recording.
    """

    def __init__(self, units: Mapping[str, Unit], plan: Plan) -> None:
        self.plan = plan
        self.units = units
        self.stats = RunStats()
        self.time = 0.0
        self._compile()

    # ------------------------------------------------------------------ compile
    def _compile(self) -> None:
        plan = self.plan
        if plan.algorithm not in ("gauss-seidel", "jacobi"):
            raise ValueError(f"unknown algorithm {plan.algorithm!r}")
        self.slots = [_Slot(name, self.units[name], n) for name, n in plan.steps]
        by_name = {s.name: s for s in self.slots}
        position = {s.name: i for i, s in enumerate(self.slots)}
        # each unit's inputs: first those read straight from the signal table (one itemgetter),
        # then delayed or scaled connections and external signals (a function each)
        for link in sorted(plan.links, key=lambda link: not _is_plain(link)):  # stable: file order kept
            _add(by_name[link.src_unit].outputs, link.src_var)
            by_name[link.dst_unit].inputs.append(link.dst_var)
        for drive in plan.drives:
            by_name[drive.dst_unit].inputs.append(drive.dst_var)
        for unit, var in plan.record:
            _add(by_name[unit].outputs, var)

        self.sig: list[Any] = []
        index: dict[tuple[str, str], int] = {}
        for slot in self.slots:
            slot.unit.bind(tuple(slot.inputs), tuple(slot.outputs))
            slot.step = slot.unit.step
            slot.a = len(self.sig)
            values = list(slot.unit.outputs())
            self.sig.extend(values)
            slot.b = len(self.sig)
            for i, var in enumerate(slot.outputs):
                index[(slot.name, var)] = slot.a + i
        self._record_get = _getter([index[r] for r in plan.record], self.sig)
        self.columns = tuple(f"{u}.{v}" for u, v in plan.record)

        base = plan.base
        for slot in self.slots:
            slot.h = tick_time(slot.n, base)
            last = ((plan.stop - 1) // slot.n) * slot.n
            if last + slot.n > plan.stop:
                slot.tail_k = last
                slot.tail_h = tick_time(plan.stop - last, base)

        sig = self.sig
        gs = plan.algorithm == "gauss-seidel"
        readers: dict[str, dict[str, Callable]] = {s.name: {} for s in self.slots}
        direct: dict[str, dict[str, int]] = {s.name: {} for s in self.slots}
        for link in plan.links:
            i = index[(link.src_unit, link.src_var)]
            src, dst = by_name[link.src_unit], by_name[link.dst_unit]
            g, o = link.gain, link.offset
            if link.delay:
                lag = 0 if gs and position[src.name] < position[dst.name] else 1
                history: deque = deque([(_NEVER, sig[i])])
                src.taps.append((history, i - src.a))
                fn = _delayed(history, link.delay + lag)
                readers[dst.name][link.dst_var] = fn if (g, o) == (1.0, 0.0) else _scaled_fn(fn, g, o)
            elif _is_plain(link):
                direct[dst.name][link.dst_var] = i
            else:
                readers[dst.name][link.dst_var] = _scaled(sig, i, g, o)
        for drive in plan.drives:
            fn = drive.fn
            readers[drive.dst_unit][drive.dst_var] = lambda k, t, fn=fn: fn(t)
        for slot in self.slots:
            if all(var in direct[slot.name] for var in slot.inputs):
                slot.read = _direct_reader(sig, [direct[slot.name][v] for v in slot.inputs])
            else:
                first = [direct[slot.name][v] for v in slot.inputs if v in direct[slot.name]]
                fns = [readers[slot.name][v] for v in slot.inputs if v not in direct[slot.name]]
                slot.read = _mixed_reader(sig, first, fns)

        self._schedule = self._build_schedule(gs)

    def _build_schedule(self, gs: bool) -> list[tuple[int, tuple[_Slot, ...], bool]]:
        plan = self.plan
        period = plan.record_every
        for slot in self.slots:
            period = period * slot.n // math.gcd(period, slot.n)
            if period > MAX_HYPERPERIOD:
                break
        if period > MAX_HYPERPERIOD:
            rates = ", ".join(f"{s.name} {s.n}" for s in self.slots)
            raise TimingError(f"base step {plan.base} s is too fine to run: the schedule repeats only every "
                              f"{period} ticks or more (limit {MAX_HYPERPERIOD}; steps in ticks: {rates}, "
                              f"recording {plan.record_every}); choose commensurate steps")
        self.period = period
        r = plan.record_every
        active = set(range(r - 1, period, r))
        for slot in self.slots:
            active.update(range(0, period, slot.n))
        return [(off, tuple(s for s in self.slots if off % s.n == 0), (off + 1) % r == 0) for off in sorted(active)]

    # ------------------------------------------------------------------ run
    def run(self, observers: Sequence[Observer] = (), progress: Callable[[float], None] | None = None,
            progress_every: float = 1.0, interrupt: Sequence[int] = ()) -> RunStats:
        """Run from tick 0 to ``plan.stop``; return the statistics.

        ``progress(fraction)`` is called about every ``progress_every`` seconds of wall time.
        ``interrupt`` is looked at before every tick: once it holds a signal number (appended
        by a handler, :func:`lpmsm.orchestrator.interrupts.deferred_signals`), the run raises
        :class:`~lpmsm.orchestrator.errors.Interrupted` at that tick's time.  A unit's
        :class:`~lpmsm.orchestrator.errors.TerminationRequest` ends the run early and
        normally (``stats.terminated``).  Errors from units propagate; ``self.stats`` and
        ``self.time`` tell how far the run got.
        """
        plan = self.plan
        sig = self.sig
        stop = plan.stop
        num, den = plan.base.numerator, plan.base.denominator
        gs = plan.algorithm == "gauss-seidel"
        actions = sorted(plan.actions, key=lambda a: a.tick)
        ia = 0
        next_action = actions[0].tick if actions else stop + 1
        record = self._record_get
        stats = self.stats
        wall0 = _time.perf_counter()
        next_report = wall0 + progress_every
        for obs in observers:
            obs.start(self.columns)
        for obs in observers:
            obs.observe(0.0, record())
        stats.rows = 1
        check = 0
        try:
            for cycle in range(0, stop, self.period):
                for off, due, rec in self._schedule:
                    k = cycle + off
                    if k >= stop:
                        break
                    t = (k * num) / den
                    self.time = t
                    if interrupt:
                        raise Interrupted(interrupt[0], t)
                    while k >= next_action:
                        act = actions[ia]
                        self.units[act.unit].set_value(act.var, act.value, (act.tick * num) / den)
                        ia += 1
                        next_action = actions[ia].tick if ia < len(actions) else stop + 1
                    if gs:
                        for s in due:
                            out = s.step(t, s.h if k != s.tail_k else s.tail_h, s.read(k, t))
                            sig[s.a:s.b] = out
                            s.count += 1
                            for history, j in s.taps:
                                history.append((k, out[j]))
                    else:
                        ins = [s.read(k, t) for s in due]
                        for s, vals in zip(due, ins):
                            out = s.step(t, s.h if k != s.tail_k else s.tail_h, vals)
                            sig[s.a:s.b] = out
                            s.count += 1
                            for history, j in s.taps:
                                history.append((k, out[j]))
                    stats.ticks_done = k + 1
                    if rec:
                        row = record()
                        t1 = ((k + 1) * num) / den
                        for obs in observers:
                            obs.observe(t1, row)
                        stats.rows += 1
                    check += 1
                    if progress is not None and check & 1023 == 0:
                        now = _time.perf_counter()
                        if now >= next_report:
                            progress(stats.ticks_done / stop)
                            next_report = now + progress_every
            stats.ticks_done = stop
        except TerminationRequest as request:
            stats.terminated = str(request)
        finally:
            stats.wall_time = _time.perf_counter() - wall0
            stats.steps = {s.name: s.count for s in self.slots}
        return stats


def _add(names: list[str], var: str) -> None:
    if var not in names:
        names.append(var)


def _getter(indices: list[int], sig: list) -> Callable[[], list]:
    if not indices:
        return lambda: []
    get = operator.itemgetter(*indices)
    if len(indices) == 1:
        return lambda: [get(sig)]
    return lambda: list(get(sig))


def _direct_reader(sig: list, indices: list[int]) -> Callable[[int, float], Sequence[Any]]:
    if not indices:
        return lambda k, t: ()
    get = operator.itemgetter(*indices)
    if len(indices) == 1:
        return lambda k, t: (get(sig),)
    return lambda k, t: get(sig)


def _is_plain(link: Link) -> bool:
    """A connection read straight from the signal table: no delay, gain 1, offset 0."""
    return not link.delay and (link.gain, link.offset) == (1.0, 0.0)


def _mixed_reader(sig: list, indices: list[int], fns: list[Callable]) -> Callable[[int, float], Sequence[Any]]:
    """Reader of the table entries ``indices`` followed by the values of ``fns(k, t)``."""
    if not indices:
        if len(fns) == 1:
            f = fns[0]
            return lambda k, t: (f(k, t),)
        return lambda k, t: [f(k, t) for f in fns]
    get = operator.itemgetter(*indices)
    if len(indices) == 1:
        i = indices[0]
        if len(fns) == 1:
            f = fns[0]
            return lambda k, t: (sig[i], f(k, t))
        return lambda k, t: (sig[i], *[f(k, t) for f in fns])
    if len(fns) == 1:
        f = fns[0]
        return lambda k, t: (*get(sig), f(k, t))
    return lambda k, t: (*get(sig), *[f(k, t) for f in fns])


def _scaled(sig: list, i: int, g: float, o: float) -> Callable[[int, float], Any]:
    return lambda k, t: g * sig[i] + o


def _scaled_fn(fn: Callable[[int, float], Any], g: float, o: float) -> Callable[[int, float], Any]:
    return lambda k, t: g * fn(k, t) + o


def _delayed(history: deque, shift: int) -> Callable[[int, float], Any]:
    """Value of the source's last step at tick <= k - shift (the initial output before any)."""

    def read(k: int, t: float) -> Any:
        threshold = k - shift
        while len(history) > 1 and history[1][0] <= threshold:
            history.popleft()
        return history[0][1]

    return read
