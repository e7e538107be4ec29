"""``lpmsm bench``: how fast the Fig. 7d co-simulation runs, beside a hand-written floor and libcosim.

Every case runs the scenario ``fig7d-proposed-late-estimate`` (three pythonfmu FMUs, 0.5 s simulated,
1 ms steps: 500 ticks, 1500 FMU steps) in this one process: Fig. 7d with the observer's own identifier,
the loop every measurement before issue 13 timed (``fig7d-proposed`` has since given the identifier an
FMU of its own, a fourth: 2000 FMU steps).  The repetitions are
interleaved: each round runs every case once, in turn, so that a disturbance of a shared
machine hits all cases alike; each case reports its minimum (the least disturbed run) and
its median.

Cases
-----
``floor``
    A loop written out for the plan (:func:`floor_source`) on fmpy's raw function pointers
    (``FmuUnit._f`` / ``._c``): per unit and tick one ``fmi2SetReal`` of its connected and
    external inputs, ``fmi2DoStep``, one ``fmi2GetReal`` of the outputs the connections and
    the record need, preallocated ctypes arrays, the external signals evaluated at every
    tick, ``plant.x`` appended to a list.  What any master on these FMUs must do at least.
``orchestrator-gs``, ``orchestrator-jacobi``
    :class:`~lpmsm.orchestrator.master.Master` ``.run([CsvRecorder])`` on freshly
    constructed units, the scenario as shipped (Gauss-Seidel) and the same plan with
    ``master.algorithm: jacobi``; the time is ``RunStats.wall_time``.
``orchestrator-gs-npy``
    The Gauss-Seidel case recording with :class:`~lpmsm.orchestrator.results.NpyRecorder`
    (``record.format: npy``) instead.
``libcosim``, ``libcosim-pinned``
    libcosim (libcosimpy 0.0.6) with the same FMU files, connections, start values and
    external inputs (an override manipulator holding each input's value at t = 0, refused
    unless the signal is constant from t = 0), its fixed-step algorithm at 1 ms and a time
    series observer on the recorded variables; the time is ``simulate_until(stop)`` only.
    Unpinned: the process's CPU affinity as inherited; pinned: the creating thread confined
    to one CPU before the execution (and so its worker thread pool) is created.
``cold-start``
    ``lpmsm run fig7d-proposed-late-estimate --quiet --out TMP`` as a new process, wall time.
``recorder``
    :class:`~lpmsm.orchestrator.results.CsvRecorder` writing rows of Fig. 7d's 13 recorded
    columns (values taken from the Gauss-Seidel run), microseconds per row; ``recorder-npy``:
    the same rows with :class:`~lpmsm.orchestrator.results.NpyRecorder` (including its chunk writes).

With ``memory=True`` also the growth of the resident set (``VmRSS``) from a 1 s to a
100 s Fig. 7d run recorded every 0.1 s.

Trajectory checks: each timed run's ``plant.x`` at every tick is compared with a
reference before any time is reported: the floor, the cold start and every Gauss-Seidel run
with the first Gauss-Seidel run (the ``npy`` one too), every Jacobi run with the first, bit for bit (a failure raises
:class:`BenchError`); libcosim with the orchestrator's Jacobi run: the maximum difference is
reported, and above :data:`LIBCOSIM_TOLERANCE` libcosim's time and the speedup are withheld.
"""
from __future__ import annotations

import csv
import ctypes
import gc
import importlib.metadata
import math
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Sequence

from lpmsm.orchestrator.errors import CosimError, FmuError
from lpmsm.orchestrator.fmu_unit import FmuUnit
from lpmsm.orchestrator.master import Master
import numpy as np

from lpmsm.orchestrator.results import CsvRecorder, NpyRecorder
from lpmsm.orchestrator.runner import Session, initial_inputs, prepare, record_fields
from lpmsm.orchestrator.scenario_files import load_merged
from lpmsm.orchestrator.scenario_parse import parse_scenario
from lpmsm.orchestrator.plugins import find_scenario
from lpmsm.orchestrator.timebase import tick_time
from lpmsm.orchestrator.wiring import Setup

__all__ = ["SCENARIO", "TRAJECTORY", "LIBCOSIM_TOLERANCE", "BenchError", "CaseTiming", "machine_info",
           "load_setup", "floor_source", "make_floor", "run_floor", "run_orchestrator", "libcosim_unavailable",
           "run_libcosim", "libcosim_run", "run_cold_start", "recorder_us_per_row", "memory_growth", "run_reused",
           "run_bench", "format_table"]

#: The benchmarked scenario.
SCENARIO = "fig7d-proposed-late-estimate"
#: The signal every case's trajectory is compared on.
TRAJECTORY = ("plant", "x")
#: Largest |x_libcosim - x_jacobi| [m] for which a speedup is still reported: 1e-12 m is 1e-9 of the
#: 1 mm step, room for accumulated rounding (the ulp of x ~ 1e-3 m is 2.2e-19 m: 1e-12 m is ~5e6 ulp)
#: and far below any difference of semantics (on Fig. 7d Gauss-Seidel and Jacobi differ by up to
#: 7.3e-5 m, a trajectory shifted by one step by up to 4.1e-5 m; docs/performance.md).
LIBCOSIM_TOLERANCE = 1e-12
#: Rows the recorder case writes per round.
RECORDER_ROWS = 5000
#: Simulated seconds of the two runs of the memory case, and their recording interval.
MEMORY_RUNS = (1, 100)
MEMORY_INTERVAL = "0.1 s"

LIBCOSIM_HINT = "pip install -e '.[bench]' (libcosimpy==0.0.6)"


class BenchError(CosimError, ValueError):
    """A plan the bench cannot run, or a trajectory that differs from its reference."""


@dataclass(frozen=True, slots=True, kw_only=True)
class CaseTiming:
    """The timed runs of one case, in seconds (or microseconds per row for the recorder)."""

    name: str
    label: str
    runs: tuple[float, ...]
    unit: str = "s"
    fmu_steps: int = 0
    note: str = ""
    check: dict = field(default_factory=dict)

    @property
    def min(self) -> float:
        return min(self.runs)

    @property
    def median(self) -> float:
        return statistics.median(self.runs)


# ----------------------------------------------------------------------------- machine

def _version(dist: str) -> str | None:
    try:
        return importlib.metadata.version(dist)
    except importlib.metadata.PackageNotFoundError:
        return None


def _cpu_model() -> str | None:
    try:
        for line in Path("/proc/cpuinfo").read_text(encoding="utf-8", errors="replace").splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or None


def _affinity() -> list[int] | None:
    try:
        return sorted(os.sched_getaffinity(0))
    except (AttributeError, OSError):
        return None


def machine_info() -> dict:
    """Which machine and Python the bench ran on."""
    coretype = os.environ.get("OPENBLAS_CORETYPE")
    return {
        "platform": platform.platform(), "machine": platform.machine(), "cpu_model": _cpu_model(),
        "cpu_count": os.cpu_count(), "cpu_affinity": _affinity(),
        "load_average": list(os.getloadavg()) if hasattr(os, "getloadavg") else None,
        "python": platform.python_version(), "python_implementation": platform.python_implementation(),
        "versions": {d: _version(d) for d in ("lpmsm-cosim", "numpy", "fmpy", "pythonfmu", "libcosimpy")},
        "openblas_coretype_set": coretype is not None, "openblas_coretype": coretype,
    }


# ----------------------------------------------------------------------------- setups

def load_setup(algorithm: str = "gauss-seidel", *, fmu_dir: Path | str | None = None,
               changes: Callable[[dict], None] | None = None) -> Setup:
    """The Fig. 7d setup; with ``algorithm="jacobi"`` (``master.order`` dropped) or other ``changes``
    to the merged scenario data, through the public parse/prepare path."""
    if algorithm == "gauss-seidel" and changes is None:
        return prepare(SCENARIO, fmu_dir=fmu_dir)
    path = find_scenario(SCENARIO).resolve()
    data, _ = load_merged(path)
    master = data.setdefault("master", {})
    master["algorithm"] = algorithm
    if algorithm == "jacobi":
        master.pop("order", None)
    if changes is not None:
        changes(data)
    return prepare(parse_scenario(data, source=path), fmu_dir=fmu_dir)


def _units(setup: Setup) -> dict[str, FmuUnit]:
    """Instantiated, initialized units as ``run_scenario`` makes them."""
    scn, plan = setup.scenario, setup.plan
    units: dict[str, FmuUnit] = {}
    try:
        for spec in scn.fmus:
            units[spec.name] = FmuUnit(spec.name, setup.infos[spec.name], spec.start,
                                       stop_time=float(scn.stop_time), inputs=initial_inputs(plan, spec.name))
    except BaseException:
        _close(units)
        raise
    return units


def _close(units: dict[str, FmuUnit]) -> None:
    for unit in units.values():
        unit.close()


# ----------------------------------------------------------------------------- the floor

def _exchange(setup: Setup) -> dict[str, tuple[list[str], list[str]]]:
    """Per unit (inputs, outputs) in the master's order: connected inputs then external ones; the
    connections' sources then the recorded variables.  Refuses what the floor does not write out."""
    plan = setup.plan
    problems = []
    if plan.actions:
        problems.append(f"{len(plan.actions)} scenario event(s)")
    for link in plan.links:
        if link.delay:
            problems.append(f"delay of {link.delay} ticks on {link.dst_unit}.{link.dst_var}")
        if (link.gain, link.offset) != (1.0, 0.0):
            problems.append(f"gain/offset on {link.dst_unit}.{link.dst_var}")
    for name, n in plan.steps:
        if n != 1:
            problems.append(f"{name} steps every {n} ticks (the floor steps every unit every tick)")
    if plan.record_every != 1:
        problems.append(f"recording every {plan.record_every} ticks (the trajectory check needs every tick)")
    exchange: dict[str, tuple[list[str], list[str]]] = {name: ([], []) for name, _ in plan.steps}
    for link in plan.links:
        _append(exchange[link.src_unit][1], link.src_var)
        exchange[link.dst_unit][0].append(link.dst_var)
    for drive in plan.drives:
        exchange[drive.dst_unit][0].append(drive.dst_var)
    for unit, var in plan.record:
        _append(exchange[unit][1], var)
    for name, (ins, outs) in exchange.items():
        info = setup.infos[name]
        if not info.fmi_version.startswith("2"):
            problems.append(f"{name} is FMI {info.fmi_version} (the floor calls the FMI 2 functions)")
        other = [v for v in (*ins, *outs) if info.variables[v].kind != "real"]
        if other:
            problems.append(f"{name}: non-Real variables {', '.join(other)}")
    unit, var = TRAJECTORY
    if unit not in exchange or var not in exchange[unit][1]:
        problems.append(f"{unit}.{var} is neither connected nor recorded")
    if problems:
        raise BenchError(f"{setup.scenario.source}: the raw floor loop does not handle: {'; '.join(problems)}")
    return exchange


def _append(names: list[str], var: str) -> None:
    if var not in names:
        names.append(var)


def floor_source(setup: Setup) -> str:
    """Python source of the floor loop for ``setup``'s plan (Gauss-Seidel or Jacobi).

    Names: per unit ``i`` (in the plan's order) ``c<i>`` its component, ``s<i>``/``d<i>``/``g<i>``
    fmi2SetReal/fmi2DoStep/fmi2GetReal, ``vi<i>``/``ai<i>`` its input value references and
    values, ``vo<i>``/``ao<i>`` its outputs', ``h<i>`` its step in seconds; ``f<j>`` the external
    signals; ``xs`` receives the trajectory.
    """
    exchange = _exchange(setup)
    plan = setup.plan
    index = {name: i for i, (name, _) in enumerate(plan.steps)}
    drives = {(d.dst_unit, d.dst_var): j for j, d in enumerate(plan.drives)}
    links = {(link.dst_unit, link.dst_var): link for link in plan.links}
    fills: list[list[str]] = []  # per unit: its inputs' values written into its array
    calls: list[list[str]] = []  # per unit: set, step, get
    for name, _ in plan.steps:
        i = index[name]
        ins, outs = exchange[name]
        fill, call = [], []
        for p, var in enumerate(ins):
            link = links.get((name, var))
            if link is not None:
                src = exchange[link.src_unit][1].index(link.src_var)
                fill.append(f"ai{i}[{p}] = ao{index[link.src_unit]}[{src}]")
            else:
                fill.append(f"ai{i}[{p}] = f{drives[(name, var)]}(t)")
        if ins:
            call.append(f"if s{i}(c{i}, vi{i}, {len(ins)}, ai{i}) > 1: fail({name!r}, 'fmi2SetReal', t)")
        call.append(f"if d{i}(c{i}, t, h{i}, 1) > 1: fail({name!r}, 'fmi2DoStep', t)")
        if outs:
            call.append(f"if g{i}(c{i}, vo{i}, {len(outs)}, ao{i}) > 1: fail({name!r}, 'fmi2GetReal', t + h{i})")
        fills.append(fill)
        calls.append(call)
    if plan.algorithm == "gauss-seidel":  # each unit reads the newest values, then steps
        body = [line for fill, call in zip(fills, calls) for line in (*fill, *call)]
    else:  # Jacobi: every unit's inputs are read before any unit steps
        body = [line for fill in fills for line in fill] + [line for call in calls for line in call]
    unit, var = TRAJECTORY
    body.append(f"append(ao{index[unit]}[{exchange[unit][1].index(var)}])")
    return ("def loop(stop, num, den, append, fail):\n"
            "    for k in range(stop):\n"
            "        t = (k * num) / den\n" + "".join(f"        {line}\n" for line in body))


def make_floor(setup: Setup, units: dict[str, FmuUnit]) -> Callable[[], tuple[float, list[float]]]:
    """The floor loop bound to ``units`` (constructed, not yet stepped): a callable returning
    (seconds of the loop, ``plant.x`` at every tick from 0)."""
    exchange = _exchange(setup)
    plan = setup.plan
    env: dict[str, Any] = {}
    for i, (name, n) in enumerate(plan.steps):
        unit, info = units[name], setup.infos[name]
        ins, outs = exchange[name]
        f = unit._f
        env.update({f"c{i}": unit._c, f"s{i}": f["fmi2SetReal"], f"d{i}": f["fmi2DoStep"], f"g{i}": f["fmi2GetReal"],
                    f"vi{i}": (ctypes.c_uint * len(ins))(*(info.variables[v].vr for v in ins)),
                    f"ai{i}": (ctypes.c_double * len(ins))(),
                    f"vo{i}": (ctypes.c_uint * len(outs))(*(info.variables[v].vr for v in outs)),
                    f"ao{i}": (ctypes.c_double * len(outs))(), f"h{i}": tick_time(n, plan.base)})
    env.update({f"f{j}": d.fn for j, d in enumerate(plan.drives)})
    exec(compile(floor_source(setup), "<lpmsm bench floor>", "exec"), env)  # noqa: S102 - our own generated loop
    loop = env["loop"]

    def fail(unit: str, function: str, t: float) -> None:
        raise FmuError(f"FMU {unit!r}: {function} failed at t = {t!r} s (bench floor loop)",
                       unit=unit, function=function, time=t)

    for i, (name, _) in enumerate(plan.steps):  # the outputs after initialization, as Master() reads them
        if exchange[name][1] and env[f"g{i}"](env[f"c{i}"], env[f"vo{i}"], len(exchange[name][1]), env[f"ao{i}"]) > 1:
            fail(name, "fmi2GetReal", 0.0)
    unit, var = TRAJECTORY
    i_traj = [n for n, _ in plan.steps].index(unit)
    xs = [env[f"ao{i_traj}"][exchange[unit][1].index(var)]]
    num, den = plan.base.numerator, plan.base.denominator

    def run() -> tuple[float, list[float]]:
        append = xs.append
        t0 = time.perf_counter()
        loop(plan.stop, num, den, append, fail)
        return time.perf_counter() - t0, xs

    return run


def run_floor(setup: Setup) -> tuple[float, list[float]]:
    """One timed floor run on fresh units (construction outside the time)."""
    units = _units(setup)
    try:
        return make_floor(setup, units)()
    finally:
        _close(units)


# ----------------------------------------------------------------------------- the orchestrator

def _csv_column(path: Path, column: str) -> list[float]:
    with open(path, newline="", encoding="utf-8") as fh:
        reader = csv.reader(fh)
        j = next(reader).index(column)
        return [float(row[j]) for row in reader]


def _csv_rows(path: Path) -> list[list[float]]:
    with open(path, newline="", encoding="utf-8") as fh:
        reader = csv.reader(fh)
        next(reader)
        return [[float(v) for v in row[1:]] for row in reader]


def run_orchestrator(setup: Setup, csv_path: Path, *, npy: bool = False) -> tuple[float, list[float]]:
    """``Master(units, plan).run([CsvRecorder(csv_path)])`` on fresh units: (wall time, plant.x rows);
    ``npy``: with ``NpyRecorder`` writing ``csv_path`` (an ``.npy`` file) instead."""
    units = _units(setup)
    try:
        master = Master(units, setup.plan)
        recorder = NpyRecorder(csv_path, record_fields(setup)) if npy else CsvRecorder(csv_path)
        try:
            stats = master.run([recorder])
        finally:
            recorder.close()
    finally:
        _close(units)
    if npy:
        return stats.wall_time, np.load(csv_path)[".".join(TRAJECTORY)].tolist()
    return stats.wall_time, _csv_column(csv_path, ".".join(TRAJECTORY))


def run_reused(session: Session, out: Path) -> tuple[float, float, list[float]]:
    """One whole run of the scenario on ``session``'s kept FMU instances (reset, not reloaded):
    (seconds of the whole ``session.run``, seconds of its master loop, the plant's x)."""
    t0 = time.perf_counter()
    run = session.run(SCENARIO, out)
    whole = time.perf_counter() - t0
    return whole, run.stats.wall_time, _csv_column(out / "signals.csv", ".".join(TRAJECTORY))


# ----------------------------------------------------------------------------- libcosim

def libcosim_unavailable() -> str | None:
    """Why the libcosim case cannot run here, or None if it can."""
    version = _version("libcosimpy")
    if version is None:
        return f"libcosimpy is not installed ({LIBCOSIM_HINT})"
    if version != "0.0.6":
        return f"libcosimpy {version} is installed; the bench is written against 0.0.6 ({LIBCOSIM_HINT})"
    try:
        from libcosimpy import CosimExecution  # noqa: F401
    except Exception as exc:  # noqa: BLE001 - a broken native library is a reason to skip, said in one line
        return f"libcosimpy does not load: {type(exc).__name__}: {exc}"
    return None


def _constant_from_zero(fn: Callable[[float], float], plan) -> bool:
    """True if the signal has its t = 0 value at every tick (what one override can reproduce)."""
    v0 = fn(0.0)
    return all(fn(tick_time(k, plan.base)) == v0 for k in range(plan.stop))


def run_libcosim(setup: Setup, *, pin: bool) -> tuple[float, list[float], dict]:
    """One timed libcosim run of the Fig. 7d system: (seconds of ``simulate_until``, plant.x at
    every step from 0, notes on CPU placement)."""
    seconds, signals, placement = libcosim_run(setup, pin=pin)
    return seconds, signals[".".join(TRAJECTORY)], placement


def libcosim_run(setup: Setup, *, pin: bool = False, inputs_at_initialization: bool = True
                 ) -> tuple[float, dict[str, list[float]], dict]:
    """Run ``setup``'s system in libcosim (fixed step at the base step, Jacobi-like): (seconds of
    ``simulate_until``, every recorded Real signal at every step from 0 by ``fmu.var``, notes on CPU
    placement).

    The external inputs are held by an override manipulator at their t = 0 value from the first step
    (libcosim has no signal generator: an input that is not constant from t = 0 is refused).
    ``inputs_at_initialization`` also sets them as initial values, as the orchestrator's master sets
    them in initialization mode; without it, the outputs after initialization (the sample at t = 0)
    do not see them yet.
    """
    from libcosimpy.CosimEnums import CosimVariableType
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimManipulator import CosimManipulator
    from libcosimpy.CosimObserver import CosimObserver
    from libcosimpy.CosimSlave import CosimLocalSlave

    scn, plan = setup.scenario, setup.plan
    base_ns = plan.base * 10**9
    if base_ns.denominator != 1:
        raise BenchError(f"base step {plan.base} s is not a whole number of nanoseconds (libcosim's time unit)")
    if plan.actions or any(link.delay or (link.gain, link.offset) != (1.0, 0.0) for link in plan.links):
        raise BenchError("libcosim case: events, delays, gains and offsets are not set up")
    for drive in plan.drives:
        if not _constant_from_zero(drive.fn, plan):
            raise BenchError(f"libcosim case: input {drive.dst_unit}.{drive.dst_var} is not constant from t = 0; "
                             "libcosim has no signal generator and the bench applies one override value")
    log_output_level(CosimLogLevel.ERROR)
    affinity = os.sched_getaffinity(0)
    placement = {"pinned": pin, "cpus": sorted(affinity)}
    if pin:
        cpu = min(affinity)
        os.sched_setaffinity(0, {cpu})  # the worker threads created below inherit it
        placement["cpus"] = [cpu]
    try:
        threads = _thread_count()
        execution = CosimExecution.from_step_size(int(base_ns))
        placement["worker_threads"] = _thread_count() - threads  # the fixed-step algorithm's pool
        placement["libcosim_version"] = _libcosim_version()
        slaves, index = [], {}
        for name, n in plan.steps:
            if n != 1:
                raise BenchError(f"libcosim case: {name} steps every {n} ticks; only base-rate units are set up")
            slave = CosimLocalSlave(fmu_path=str(setup.infos[name].path), instance_name=name)
            slaves.append(slave)
            index[name] = execution.add_local_slave(slave)
            if index[name] < 0:
                raise BenchError(f"libcosim could not add {name} ({setup.infos[name].path})")

        def vr(unit: str, var: str) -> int:
            return setup.infos[unit].variables[var].vr

        setters = {"real": execution.real_initial_value, "integer": execution.integer_initial_value,
                   "boolean": execution.boolean_initial_value, "string": execution.string_initial_value}
        ok = True
        for spec in scn.fmus:
            for var, value in spec.start:
                kind = setup.infos[spec.name].variables[var].kind
                ok &= setters[kind](index[spec.name], vr(spec.name, var), float(value) if kind == "real" else value)
        for link in plan.links:
            ok &= execution.connect_real_variables(index[link.src_unit], vr(link.src_unit, link.src_var),
                                                   index[link.dst_unit], vr(link.dst_unit, link.dst_var)) == 0
        override = CosimManipulator.create_override()
        ok &= execution.add_manipulator(override)
        for drive in plan.drives:  # in initialization (as the master does) and at every step
            value = float(drive.fn(0.0))
            if inputs_at_initialization:
                ok &= execution.real_initial_value(index[drive.dst_unit], vr(drive.dst_unit, drive.dst_var), value)
            ok &= override.slave_real_values(index[drive.dst_unit], [vr(drive.dst_unit, drive.dst_var)], [value])
        observer = CosimObserver.create_time_series(plan.stop + 16)
        ok &= execution.add_observer(observer)
        for unit, var in plan.record:
            ok &= observer.start_time_series(index[unit], vr(unit, var), CosimVariableType.REAL)
        if not ok:
            from libcosimpy._internal import get_last_error_message
            raise BenchError(f"libcosim set-up failed: {get_last_error_message()}")
        t0 = time.perf_counter()
        done = execution.simulate_until(int(plan.stop * base_ns))
        seconds = time.perf_counter() - t0
        if not done:
            from libcosimpy._internal import get_last_error_message
            raise BenchError(f"libcosim simulate_until failed: {get_last_error_message()}")
        signals = {f"{unit}.{var}": _libcosim_samples(observer, index[unit], vr(unit, var), plan.stop, int(base_ns))
                   for unit, var in plan.record}
        del execution, observer, override, slaves
        gc.collect()
    finally:
        if pin:
            os.sched_setaffinity(0, affinity)
    return seconds, signals, placement


def _thread_count() -> int:
    return len(os.listdir("/proc/self/task"))


def _libcosim_version() -> str:
    """The version of the libcosim inside libcosimpy's native library (``cosim_libcosim_version``)."""
    from libcosimpy._internal import libcosimc

    class Version(ctypes.Structure):
        _fields_ = [("major", ctypes.c_int), ("minor", ctypes.c_int), ("patch", ctypes.c_int)]

    fn = libcosimc().cosim_libcosim_version
    fn.restype, fn.argtypes = Version, []
    v = fn()
    return f"{v.major}.{v.minor}.{v.patch}"


def _libcosim_samples(observer, slave: int, ref: int, steps: int, base_ns: int) -> list[float]:
    """Samples 0..steps of one Real variable, checked to lie on the step grid.

    Calls ``cosim_observer_slave_get_real_samples`` directly: libcosimpy 0.0.6's
    ``time_series_real_samples`` trims its result by counting step numbers equal to 0,
    which drops the last sample once step 0 is among them.
    """
    from libcosimpy._internal import libcosimc

    n = steps + 1
    values, numbers, times = (ctypes.c_double * n)(), (ctypes.c_int64 * n)(), (ctypes.c_int64 * n)()
    fn = libcosimc().cosim_observer_slave_get_real_samples
    fn.restype = ctypes.c_int64
    fn.argtypes = [ctypes.c_void_p, ctypes.c_int, ctypes.c_uint32, ctypes.c_int64, ctypes.c_size_t,
                   ctypes.c_void_p, ctypes.c_void_p, ctypes.c_void_p]
    got = fn(ctypes.cast(observer.ptr(), ctypes.c_void_p), slave, ref, 0, n, values, numbers, times)
    if got != n or list(numbers) != list(range(n)) or list(times) != [k * base_ns for k in range(n)]:
        raise BenchError(f"libcosim's time series has {got} samples, steps {list(numbers[:3])}...; "
                         f"expected {n} samples at steps 0..{steps}")
    return list(values)


# ----------------------------------------------------------------------------- process, recorder, memory

def lpmsm_command() -> list[str]:
    """The ``lpmsm`` command of this interpreter: the script next to it, else ``python -m``."""
    script = Path(sys.executable).with_name("lpmsm")
    return [str(script)] if script.is_file() else [sys.executable, "-m", "lpmsm.orchestrator.cli"]


def run_cold_start(out: Path, *, fmu_dir: Path | str | None = None) -> tuple[float, list[float]]:
    """Wall time of one ``lpmsm run SCENARIO --quiet --out OUT`` process, and its plant.x."""
    cmd = [*lpmsm_command(), "run", SCENARIO, "--quiet", "--out", str(out)]
    if fmu_dir is not None:
        cmd += ["--fmu-dir", str(fmu_dir)]
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, capture_output=True, text=True, check=False)
    seconds = time.perf_counter() - t0
    if proc.returncode != 0:
        raise BenchError(f"{' '.join(cmd)} exited with {proc.returncode}: {proc.stderr.strip()[-500:]}")
    return seconds, _csv_column(out / "signals.csv", ".".join(TRAJECTORY))


def recorder_us_per_row(path: Path, columns: Sequence[str], rows: Sequence[Sequence[float]],
                        n: int = RECORDER_ROWS, *, npy: bool = False) -> float:
    """Microseconds per row of :class:`CsvRecorder` (``npy``: :class:`NpyRecorder`, float64 columns)
    writing ``n`` rows (``rows`` cycled) to ``path``, from the first row to the last one written to the file."""
    recorder = NpyRecorder(path, ["<f8"] * len(columns)) if npy else CsvRecorder(path)
    try:
        recorder.start(columns)
        width = len(rows)
        t0 = time.perf_counter()
        for k in range(n):
            recorder.observe(k * 1e-3, rows[k % width])
        recorder.close()
        seconds = time.perf_counter() - t0
    finally:
        recorder.close()
    return 1e6 * seconds / n


def _rss_mb() -> float:
    for line in Path("/proc/self/status").read_text(encoding="ascii").splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) / 1024
    raise BenchError("/proc/self/status has no VmRSS line")


def memory_growth(tmp: Path, *, fmu_dir: Path | str | None = None) -> dict:
    """Resident set [MB] right after a 1 s and a 100 s Fig. 7d run recorded every 0.1 s (units
    still open), and the difference."""
    out: dict[str, Any] = {"runs_s": list(MEMORY_RUNS), "record_interval": MEMORY_INTERVAL, "source": "VmRSS"}
    rss = []
    for stop in MEMORY_RUNS:
        def changes(data: dict, stop: int = stop) -> None:
            data["stop_time"] = stop
            data["metrics"] = {}
            data.setdefault("record", {})["interval"] = MEMORY_INTERVAL

        setup = load_setup("gauss-seidel", fmu_dir=fmu_dir, changes=changes)
        units = _units(setup)
        recorder = CsvRecorder(tmp / f"memory-{stop}s.csv")
        try:
            gc.collect()
            Master(units, setup.plan).run([recorder])
            gc.collect()
            rss.append(_rss_mb())
        finally:
            recorder.close()
            _close(units)
    out.update(rss_mb=dict(zip((f"{s}s" for s in MEMORY_RUNS), rss)), growth_mb=rss[-1] - rss[0])
    return out


# ----------------------------------------------------------------------------- checks

def compare(name: str, got: Sequence[float], ref: Sequence[float], ref_name: str, *,
            tolerance: float = 0.0, strict: bool = True) -> dict:
    """The check of one trajectory against its reference.

    Above ``tolerance`` (or a non-finite difference) a ``strict`` check raises :class:`BenchError`;
    otherwise the result says ``within_tolerance: False`` and the caller withholds the time.
    """
    if len(got) != len(ref):
        raise BenchError(f"{name}: {len(got)} samples of {'.'.join(TRAJECTORY)}, {ref_name} has {len(ref)}")
    diff = max((abs(a - b) for a, b in zip(got, ref)), default=0.0)
    identical = list(got) == list(ref)
    within = math.isfinite(diff) and diff <= tolerance
    if strict and not within:
        raise BenchError(f"{name}: {'.'.join(TRAJECTORY)} differs from {ref_name} by up to {diff!r} "
                         f"(tolerance {tolerance!r}); its time is not comparable")
    return {"reference": ref_name, "samples": len(got), "bit_identical": identical, "max_abs_diff": diff,
            "tolerance": tolerance, "within_tolerance": within}


# ----------------------------------------------------------------------------- the bench

def run_bench(repeat: int = 5, *, memory: bool = False, fmu_dir: Path | str | None = None,
              progress: Callable[[str], None] | None = None) -> dict:
    """Run every case ``repeat`` times, interleaved, and return the results (one JSON-able dict).

    Raises
    ------
    BenchError
        A trajectory differs from its reference, or the plan is one the floor does not write out.
    """
    if repeat < 1:
        raise BenchError(f"repeat must be at least 1, got {repeat}")
    say = progress or (lambda line: None)
    gs, jacobi = load_setup("gauss-seidel", fmu_dir=fmu_dir), load_setup("jacobi", fmu_dir=fmu_dir)
    plan = gs.plan
    steps = plan.stop * len(plan.steps)
    sim_s = float(plan.stop * plan.base)
    skip = libcosim_unavailable()
    names = ["floor", "orchestrator-gs", "orchestrator-gs-npy", "orchestrator-jacobi", "libcosim", "libcosim-pinned",
             "reused-run", "reused-run-loop", "cold-start", "recorder", "recorder-npy"]
    times: dict[str, list[float]] = {name: [] for name in names if skip is None or not name.startswith("libcosim")}
    checks: dict[str, dict] = {}
    placements: dict[str, dict] = {}
    ref_gs = ref_jacobi = None
    rows: list[list[float]] = []
    with tempfile.TemporaryDirectory(prefix="lpmsm-bench-") as tmp_name, Session(fmu_dir=fmu_dir) as session:
        tmp = Path(tmp_name)
        session.run(SCENARIO, tmp / "reused")  # loads the instances the timed runs reset

        def check(name: str, xs: list[float], ref: list[float], ref_name: str, tolerance: float = 0.0,
                  strict: bool = True) -> None:
            result = compare(name, xs, ref, ref_name, tolerance=tolerance, strict=strict)
            old = checks.get(name)
            if old is None or not result["max_abs_diff"] <= old["max_abs_diff"]:  # the worst round (NaN too)
                checks[name] = result

        for r in range(repeat):
            say(f"round {r + 1}/{repeat}")
            seconds, xs = run_orchestrator(gs, tmp / "gs.csv")
            if ref_gs is None:
                ref_gs, rows = xs, _csv_rows(tmp / "gs.csv")
            check("orchestrator-gs", xs, ref_gs, "round 1")
            times["orchestrator-gs"].append(seconds)

            seconds, xs = run_floor(gs)
            check("floor", xs, ref_gs, "orchestrator-gs")
            times["floor"].append(seconds)

            seconds, xs = run_orchestrator(gs, tmp / "gs.npy", npy=True)
            check("orchestrator-gs-npy", xs, ref_gs, "orchestrator-gs")
            times["orchestrator-gs-npy"].append(seconds)

            seconds, xs = run_orchestrator(jacobi, tmp / "jacobi.csv")
            ref_jacobi = xs if ref_jacobi is None else ref_jacobi
            check("orchestrator-jacobi", xs, ref_jacobi, "round 1")
            times["orchestrator-jacobi"].append(seconds)

            if skip is None:
                for name, pin in (("libcosim", False), ("libcosim-pinned", True)):
                    seconds, xs, placements[name] = run_libcosim(jacobi, pin=pin)
                    check(name, xs, ref_jacobi, "orchestrator-jacobi", LIBCOSIM_TOLERANCE, strict=False)
                    times[name].append(seconds)

            whole, loop, xs = run_reused(session, tmp / "reused")
            check("reused-run", xs, ref_gs, "orchestrator-gs")
            times["reused-run"].append(whole)
            times["reused-run-loop"].append(loop)

            seconds, xs = run_cold_start(tmp / "cold", fmu_dir=fmu_dir)
            check("cold-start", xs, ref_gs, "orchestrator-gs")
            times["cold-start"].append(seconds)

            columns = [f"{u}.{v}" for u, v in plan.record]
            times["recorder"].append(recorder_us_per_row(tmp / "recorder.csv", columns, rows))
            times["recorder-npy"].append(recorder_us_per_row(tmp / "recorder.npy", columns, rows, npy=True))
        mem = None
        if memory:
            say("memory: 1 s and 100 s runs")
            mem = memory_growth(tmp, fmu_dir=fmu_dir)

    labels = {"floor": "raw floor (fmpy pointers, GS)", "orchestrator-gs": "orchestrator Gauss-Seidel",
              "orchestrator-gs-npy": "orchestrator Gauss-Seidel, npy",
              "orchestrator-jacobi": "orchestrator Jacobi", "libcosim": "libcosim fixed-step, unpinned",
              "libcosim-pinned": "libcosim fixed-step, pinned to 1 CPU",
              "reused-run": "whole reused run (Session.run)", "reused-run-loop": "its master loop",
              "cold-start": "cold start `lpmsm run`",
              "recorder": "CsvRecorder, 13 columns", "recorder-npy": "NpyRecorder, 13 columns"}
    cases = {}
    floor_min = min(times["floor"])
    for name, runs in times.items():
        traj = checks.get(name, {})
        if traj and not traj["within_tolerance"]:  # its time is not comparable: withheld
            cases[name] = {"label": labels[name], "unit": "s", "trajectory": traj,
                           "refused": f"{'.'.join(TRAJECTORY)} differs from {traj['reference']} by up to "
                                      f"{traj['max_abs_diff']!r} m (tolerance {traj['tolerance']!r} m)"}
            if name in placements:
                cases[name]["cpu_placement"] = placements[name]
            continue
        per_row = name.startswith("recorder")
        timing = CaseTiming(name=name, label=labels[name], runs=tuple(runs), unit="us/row" if per_row else "s",
                            fmu_steps=0 if per_row or name == "cold-start" else steps, check=checks.get(name, {}))
        entry = {"label": timing.label, "unit": timing.unit, "min": timing.min, "median": timing.median,
                 "runs": list(timing.runs)}
        if timing.fmu_steps:
            entry.update(fmu_steps=steps, us_per_fmu_step=1e6 * timing.min / steps,
                         ratio_to_floor=timing.min / floor_min)
        if name == "cold-start":
            entry["command"] = " ".join([*lpmsm_command(), "run", SCENARIO, "--quiet", "--out", "TMP"])
        if per_row:
            entry["rows_per_run"] = RECORDER_ROWS
        if timing.check:
            entry["trajectory"] = timing.check
        if name in placements:
            entry["cpu_placement"] = placements[name]
        cases[name] = entry

    gs_min, jacobi_min = cases["orchestrator-gs"]["min"], cases["orchestrator-jacobi"]["min"]
    result: dict[str, Any] = {
        "scenario": SCENARIO, "simulated_s": sim_s, "fmu_steps_per_run": steps, "repeat": repeat,
        "interleaved": True, "machine": machine_info(),
        "ratio_to_floor": gs_min / floor_min,
        "ratio_to_floor_npy": cases["orchestrator-gs-npy"]["min"] / floor_min,
        "us_per_fmu_step": 1e6 * gs_min / steps,
        "real_time_factor": sim_s / gs_min,
        "cold_start_s": cases["cold-start"]["min"],
        "recorder_us_per_row": cases["recorder"]["min"],
        "recorder_us_per_row_npy": cases["recorder-npy"]["min"],
        "reuse_run_s": cases["reused-run"]["min"],
        "run_overhead_ratio": cases["reused-run"]["min"] / cases["reused-run-loop"]["min"],
        "cases": cases,
        "orchestrator_cpu_placement": {"pinned": False, "cpus": _affinity()},
        "not_measured": {},
    }
    if skip is None:
        by = {placement: cases[name]["min"] / jacobi_min
              for placement, name in (("unpinned", "libcosim"), ("pinned", "libcosim-pinned")) if "min" in cases[name]}
        if by:  # the speedup against libcosim's best placement (the smaller ratio), both kept
            result["speedup_vs_libcosim"] = min(by.values())
            result["speedup_vs_libcosim_by_placement"] = by
        if len(by) < 2:
            result["not_measured"]["speedup_vs_libcosim"] = "; ".join(
                f"{n}: {cases[n]['refused']}" for n in ("libcosim", "libcosim-pinned") if "refused" in cases[n])
    else:
        result["skipped"] = {"libcosim": skip}
    if mem is not None:
        result["memory_growth_mb"] = mem["growth_mb"]
        result["memory"] = mem
    return result


def format_table(result: dict) -> str:
    """The bench's results as a plain-text table."""
    m = result["machine"]
    lines = [f"lpmsm bench: {result['scenario']}, {result['simulated_s']:g} s simulated, "
             f"{result['fmu_steps_per_run']} FMU steps per run, {result['repeat']} interleaved round(s)",
             f"machine: {m['cpu_model']}, {m['cpu_count']} CPUs (affinity {m['cpu_affinity']}), "
             f"load {', '.join(f'{x:.2f}' for x in m['load_average'] or [])}; Python {m['python']}, "
             + ", ".join(f"{k} {v}" for k, v in m["versions"].items() if k != "lpmsm-cosim")
             + f"; OPENBLAS_CORETYPE {'set' if m['openblas_coretype_set'] else 'unset'}",
             "",
             f"{'case':38s} {'min':>9s} {'median':>9s} {'unit':6s} {'us/FMU step':>11s} {'/ floor':>7s}  trajectory"]
    for name, c in result["cases"].items():
        scale, unit = (1e3, "ms") if c["unit"] == "s" and "fmu_steps" in c else (1.0, c["unit"])
        per = f"{c['us_per_fmu_step']:11.2f}" if "us_per_fmu_step" in c else f"{'':11s}"
        ratio = f"{c['ratio_to_floor']:7.2f}" if "ratio_to_floor" in c else f"{'':7s}"
        traj = c.get("trajectory")
        text = ""
        if traj:
            text = ("== " if traj["bit_identical"] else f"~= (max |dx| {traj['max_abs_diff']:.3g} m) ") + traj["reference"]
        if "refused" in c:
            lines.append(f"{c['label']:38s} time withheld: {c['refused']}")
            continue
        lines.append(f"{c['label']:38s} {c['min'] * scale:9.3f} {c['median'] * scale:9.3f} {unit:6s} {per} {ratio}  "
                     f"{text}".rstrip())
    lines += ["",
              f"ratio to floor (orchestrator GS min / floor min): {result['ratio_to_floor']:.2f} recording CSV, "
              f"{result['ratio_to_floor_npy']:.2f} recording npy",
              f"recorder: {result['recorder_us_per_row']:.2f} us/row CSV, {result['recorder_us_per_row_npy']:.2f} us/row npy",
              f"real-time factor (GS): {result['real_time_factor']:.2f} simulated s per wall s; "
              f"{result['us_per_fmu_step']:.2f} us per FMU step"]
    if "skipped" in result:
        lines.append(f"libcosim: skipped: {result['skipped']['libcosim']}")
    else:
        if "speedup_vs_libcosim" in result:
            by = ", ".join(f"libcosim {k} {v:.2f}" for k, v in result["speedup_vs_libcosim_by_placement"].items())
            lines.append(f"speedup vs libcosim (libcosim min / orchestrator Jacobi min): "
                         f"{result['speedup_vs_libcosim']:.2f} ({by}); the orchestrator cases ran unpinned")
        if "speedup_vs_libcosim" in result["not_measured"]:
            lines.append(f"speedup vs libcosim withheld for: {result['not_measured']['speedup_vs_libcosim']}")
        for name in ("libcosim", "libcosim-pinned"):
            p = result["cases"][name]["cpu_placement"]
            lines.append(f"  {name}: libcosim {p['libcosim_version']}, {p['worker_threads']} worker thread(s), "
                         f"CPUs {p['cpus']}{' (pinned)' if p['pinned'] else ' (as inherited)'}")
    if "memory" in result:
        mem = result["memory"]
        rss = ", ".join(f"{k} {v:.1f} MB" for k, v in mem["rss_mb"].items())
        lines.append(f"memory (VmRSS after a run, recorded every {mem['record_interval']}): {rss}; "
                     f"growth {mem['growth_mb']:+.1f} MB")
    lines.append(f"reused run (Session.run, FMUs reset): {1e3 * result['reuse_run_s']:.2f} ms whole, "
                 f"run_overhead_ratio (whole / its loop) {result['run_overhead_ratio']:.2f}")
    return "\n".join(lines)
