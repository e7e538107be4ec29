"""Run a scenario end to end: load, check, instantiate, run the master, write the results.

This is the library entry point behind ``lpmsm run`` and ``lpmsm check``:

>>> from lpmsm.orchestrator.runner import run_scenario
>>> run = run_scenario("scenarios/fig3a-nominal-step.yaml", "results/fig3a")  # doctest: +SKIP
>>> run.metrics["rise_time_90"]["value"]                                       # doctest: +SKIP

Many runs in one process reuse their FMU instances through a :class:`Session`: each run
resets the instances it had (``fmi2Reset``/``fmi3Reset``, then start values and
initialization as for a fresh instance) instead of loading the FMUs again; an instance that
cannot reset is replaced by a fresh one. :func:`run_scenario` is a session of one run.
"""
from __future__ import annotations

import dataclasses
import datetime as _dt
import functools
import importlib.metadata
import platform
import sys
import time as _time
import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Iterable, Sequence

from lpmsm.orchestrator import metrics as _metrics
from lpmsm.orchestrator import plugins
from lpmsm.orchestrator.errors import CosimError, CosimWarning, FmuError, Interrupted, RunTimeout, ScenarioError
from lpmsm.orchestrator.fmu_unit import FmuInfo, FmuUnit, describe
from lpmsm.orchestrator.interrupts import deferred_signals
from lpmsm.orchestrator.master import Master, RunStats
from lpmsm.orchestrator.results import (METRICS, RECORD_FORMATS, RUN, SCENARIO, SIGNALS, SIGNALS_NPY, MemoryRecorder,
                                        Result, load_result, make_recorder, npy_field, scenario_text, write_json, write_refusal,
                                        write_scenario)
from lpmsm.orchestrator.scenario import Scenario
from lpmsm.orchestrator.scenario_parse import load_scenario
from lpmsm.orchestrator.timebase import fmt_seconds
from lpmsm.orchestrator.wiring import Setup, wire

__all__ = ["Evaluation", "RunResult", "Session", "metric_units", "prepare", "record_fields", "resolve_fmu_paths", "run_scenario", "version"]


def version() -> str:
    """Version of the installed ``lpmsm-cosim`` package."""
    return _pkg("lpmsm-cosim")


def resolve_fmu_paths(scenario: Scenario, fmu_dir: Path | str | None = None) -> dict[str, Path]:
    """FMU file of each instance; built-in FMUs are provided by their plug-in into ``fmu_dir``
    (default :func:`lpmsm.orchestrator.plugins.default_fmu_dir`)."""
    paths = {}
    for spec in scenario.fmus:
        if spec.builtin:
            try:
                paths[spec.name] = plugins.provide_fmu(spec.source, fmu_dir)
            except CosimError as exc:
                raise ScenarioError(f"{scenario.source}: fmus.{spec.name}.fmu: {exc}") from None
        else:
            if spec.path is None or not spec.path.is_file():
                raise ScenarioError(f"{scenario.source}: fmus.{spec.name}.fmu: FMU file {spec.path} not found")
            paths[spec.name] = spec.path
    return paths


@dataclass(frozen=True, slots=True, kw_only=True)
class RunResult:
    """What :func:`run_scenario` returns: the results directory, metrics, statistics and setup."""

    out_dir: Path
    metrics: dict
    stats: RunStats
    setup: Setup


@dataclass(frozen=True, slots=True, kw_only=True)
class Evaluation:
    """What :meth:`Session.evaluate` returns: the metrics (as ``metrics.json`` has them), statistics, setup
    and, when asked for, the recorded signals (:class:`~lpmsm.orchestrator.results.Result`, ``path`` None)."""

    metrics: dict
    stats: RunStats
    setup: Setup
    signals: Result | None = None


def prepare(scenario: Scenario | Path | str, *, overrides: Iterable[str] = (),
            fmu_dir: Path | str | None = None, described: dict | None = None) -> Setup:
    """Load (if a path), resolve the FMU files (building built-ins) and check the scenario.

    ``described`` caches the model descriptions read, by file (path, size and modification time).
    """
    if not isinstance(scenario, Scenario):
        scenario = load_scenario(scenario, overrides)
    paths = resolve_fmu_paths(scenario, fmu_dir)
    infos: dict[str, FmuInfo] = {}
    problems = []
    for spec in scenario.fmus:
        try:
            infos[spec.name] = _describe(paths[spec.name], spec.name, described)
        except CosimError as exc:
            problems.append(f"{scenario.source}: fmus.{spec.name}.fmu: {exc}")
    if problems:
        raise ScenarioError("\n".join(problems), problems=problems)
    setup = wire(scenario, infos)
    for text in setup.warnings:
        warnings.warn(text, CosimWarning, stacklevel=2)
    return setup


def _stamps(files: dict[Path, int]) -> dict[Path, int]:
    """Modification times (ns) of ``files`` now (-1 for a file that is gone)."""
    out = {}
    for f in files:
        try:
            out[f] = f.stat().st_mtime_ns
        except OSError:
            out[f] = -1
    return out


def _describe(path: Path, name: str, cache: dict | None) -> FmuInfo:
    if cache is None:
        return describe(path, name=name)
    st = path.stat()
    key = (str(path.resolve()), st.st_size, st.st_mtime_ns)
    if key not in cache:
        cache[key] = describe(path, name=name)
    return cache[key]


class Session:
    """Runs scenarios one after another on FMU instances kept from run to run.

    An instance is kept under its name in the scenario, until the session closes, and reused by the
    next run that has an instance of that name from the same FMU file (runs without it leave it
    kept: pythonfmu FMUs are better reused than freed and instantiated again): reset (``fmi2Reset`` / ``fmi3Reset``), given
    that run's start values and initialized, as a fresh one would be. It is replaced by a fresh
    instance when it cannot reset or after it failed fatally. Results are bit-identical to those
    of fresh instances (``tests/orchestrator/test_session.py``). Model descriptions are read once.

    >>> with Session() as session:                                               # doctest: +SKIP
    ...     for m in (4.55, 9.1, 13.65):
    ...         session.run("fig7d-proposed", f"out/M{m}", overrides=[f"plant.M={m}"])
    """

    def __init__(self, *, fmu_dir: Path | str | None = None) -> None:
        self.fmu_dir = fmu_dir
        self._units: dict[str, FmuUnit] = {}
        self._described: dict = {}
        self._loaded: dict[tuple, tuple[Scenario, dict[Path, int]]] = {}
        self._text: tuple[Scenario | None, str] = (None, "")
        #: Runs that reused an instance / loaded a fresh one, by instance name.
        self.reused: dict[str, int] = {}
        self.loaded: dict[str, int] = {}

    def prepare(self, scenario: Scenario | Path | str, *, overrides: Iterable[str] = ()) -> Setup:
        """:func:`prepare` with this session's FMU cache folder and model descriptions; a scenario file
        is read again only when it or a file it includes has changed since the session last read it."""
        if not isinstance(scenario, Scenario):
            scenario = self._load(scenario, tuple(overrides))
        return prepare(scenario, fmu_dir=self.fmu_dir, described=self._described)

    def _load(self, text: Path | str, overrides: tuple[str, ...]) -> Scenario:
        key = (str(plugins.find_scenario(text).resolve()), overrides)
        cached = self._loaded.get(key)
        if cached is not None and _stamps(cached[1]) == cached[1]:
            return cached[0]
        scenario = load_scenario(text, overrides)
        files = {p for p in (scenario.origins.files.values() if scenario.origins else ()) if p is not None}
        self._loaded[key] = (scenario, _stamps(dict.fromkeys(files | {Path(key[0])}, 0)))
        return scenario

    def run(self, scenario: Scenario | Path | str, out_dir: Path | str | None = None, *,
            overrides: Iterable[str] = (), progress: Callable[[float], None] | None = None,
            record_format: str | None = None) -> RunResult:
        """:func:`run_scenario` on this session's instances (same arguments, results and errors)."""
        with deferred_signals() as pending:
            return _run(scenario, out_dir, overrides, progress, pending, self, record_format)

    def evaluate(self, scenario: Scenario | Setup | Path | str, *, overrides: Iterable[str] = (),
                 timeout: float | None = None, keep_signals: bool = False,
                 interrupt: Sequence[int] = ()) -> Evaluation:
        """Run ``scenario`` on this session's instances and compute its metrics, writing nothing.

        The rows are kept in memory (:class:`~lpmsm.orchestrator.results.MemoryRecorder`); the metric
        values are bit-identical to those :meth:`run` writes to ``metrics.json`` for the same scenario.
        ``scenario`` may be a prepared :class:`~lpmsm.orchestrator.wiring.Setup`. ``timeout``: seconds of
        wall time after which the run stops between two steps with
        :class:`~lpmsm.orchestrator.errors.RunTimeout` (looked at before every tick). Signals are not
        deferred here: a caller that defers them (:func:`~lpmsm.orchestrator.interrupts.deferred_signals`) passes its list as
        ``interrupt`` and the run ends with :class:`~lpmsm.orchestrator.errors.Interrupted` between two
        steps. Other errors as :meth:`run`'s.
        """
        setup = scenario if isinstance(scenario, Setup) else self.prepare(scenario, overrides=overrides)
        watch = interrupt if timeout is None else _Deadline(interrupt, timeout)
        recorder = MemoryRecorder()
        try:
            stats = _simulate(self, setup, recorder, watch, None, masters=[])
        except Interrupted as exc:
            if exc.signum == _Deadline.SIGNUM:
                raise RunTimeout(timeout, exc.time) from None
            raise
        arrays = recorder.arrays(None if keep_signals else {str(m.signal) for m in setup.scenario.metrics})
        result = Result(path=None, time=arrays.pop("time"), signals=arrays)
        return Evaluation(metrics=_metric_values(setup, result), stats=stats, setup=setup,
                          signals=result if keep_signals else None)

    def close(self) -> None:
        """Free every kept instance."""
        units, self._units = self._units, {}
        for unit in units.values():
            unit.close()

    def __enter__(self) -> "Session":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    # ------------------------------------------------------------------ instances
    def _acquire(self, name: str, info: FmuInfo, start, inputs, stop_time: float) -> FmuUnit:
        unit = self._units.pop(name, None)
        if unit is not None and unit.info.path == info.path and unit.info.sha256 == info.sha256:
            try:
                unit.reset(start, inputs=inputs, stop_time=stop_time)
                self.reused[name] = self.reused.get(name, 0) + 1
                return unit
            except FmuError:
                pass  # cannot reset (or reinitialize): a fresh instance below
        if unit is not None:
            unit.close()
        unit = FmuUnit(name, info, start, stop_time=stop_time, inputs=inputs)
        self.loaded[name] = self.loaded.get(name, 0) + 1
        return unit

    def _release(self, units: dict[str, FmuUnit]) -> None:
        """Keep the instances of a finished run (failed or not), except those that died."""
        for name, unit in units.items():
            if unit.alive:
                self._units[name] = unit
            else:
                unit.close()

    def _scenario_text(self, scenario: Scenario) -> str:
        """``scenario.yaml``'s text, kept for the last scenario run (the YAML dump costs milliseconds)."""
        if self._text[0] is not scenario:
            self._text = (scenario, scenario_text(scenario.resolved))
        return self._text[1]



def _fmu_meta(setup: Setup) -> dict:
    return {name: {"path": str(info.path), "model_name": info.model_name, "guid": info.guid,
                   "sha256": info.sha256, "fmi_version": info.fmi_version, "generation_tool": info.generation_tool,
                   "step": fmt_seconds(setup.scenario.fmu(name).step)}
            for name, info in setup.infos.items()}


def run_scenario(scenario: Scenario | Path | str, out_dir: Path | str | None = None, *,
                 overrides: Iterable[str] = (), fmu_dir: Path | str | None = None,
                 progress: Callable[[float], None] | None = None, record_format: str | None = None) -> RunResult:
    """Run a scenario and write its results directory.

    SIGINT and SIGTERM are deferred while it runs (:func:`lpmsm.orchestrator.interrupts.deferred_signals`,
    from the main thread): they end the run between two steps, or between the phases of
    start-up, never inside an FMU call.

    Parameters
    ----------
    scenario : Scenario or path
        The scenario, or its YAML file.
    out_dir : path, optional
        Results directory (default ``results/<scenario name>``); created if needed.
    overrides : iterable of str
        ``fmu.var=value`` start-value overrides (only when ``scenario`` is a path).
    fmu_dir : path, optional
        Cache folder of the built-in FMUs (default :func:`lpmsm.orchestrator.plugins.default_fmu_dir`).
    progress : callable, optional
        Called with the fraction done about once a second.
    record_format : {'csv', 'npy'}, optional
        Replaces the scenario's ``record.format`` (default: the scenario's, itself default ``csv``):
        ``signals.csv`` or ``signals.npy`` (:mod:`lpmsm.orchestrator.results`).

    Returns
    -------
    RunResult
        Also when an FMU asked to end the simulation early: ``run.json`` then says
        ``terminated`` with ``stop_reason`` ``terminated by FMU 'name' at t = ... s`` and the
        metrics are computed on the rows recorded (``stats.terminated`` holds the reason).

    Raises
    ------
    ScenarioError
        Before anything runs, for an invalid scenario (``run.json`` in an explicit ``out_dir``
        then says ``invalid`` with the problems, unless ``out_dir`` holds an earlier run's
        results, which are left untouched: :func:`~lpmsm.orchestrator.results.write_refusal`).
    FmuError
        When an FMU fails; the results directory then holds the rows recorded so far and
        ``run.json`` says ``incomplete`` with the error.
    Interrupted
        On SIGINT or SIGTERM (a :class:`KeyboardInterrupt`); the results directory holds the
        rows recorded so far and ``run.json`` says ``interrupted`` (``stop_reason``
        ``interrupted at t = ... s (SIGINT)``).
    """
    with Session(fmu_dir=fmu_dir) as session:
        return session.run(scenario, out_dir, overrides=overrides, progress=progress, record_format=record_format)


def _with_format(scenario: Scenario, record_format: str) -> Scenario:
    """``scenario`` recording in ``record_format`` (its resolved mapping saying so)."""
    if record_format not in RECORD_FORMATS:
        raise ScenarioError(f"{scenario.source}: record.format: expected one of {', '.join(RECORD_FORMATS)}, "
                            f"got {record_format!r}")
    resolved = dict(scenario.resolved or {})
    resolved["record"] = {**(resolved.get("record") or {}), "format": record_format}
    return dataclasses.replace(scenario, record=dataclasses.replace(scenario.record, format=record_format),
                               resolved=resolved)


def _run(scenario, out_dir, overrides, progress, pending: list[int], session: Session,
         record_format: str | None = None) -> RunResult:
    try:
        setup = session.prepare(scenario, overrides=overrides)
        if record_format is not None and record_format != setup.scenario.record.format:
            setup = session.prepare(_with_format(setup.scenario, record_format))
    except CosimError as exc:
        stopped = _startup_interrupt(pending)  # e.g. an FMU build child killed by the same Ctrl-C
        if out_dir is not None:  # say in a new results directory why nothing ran; an earlier run's stays as it was
            write_refusal(Path(out_dir), {"status": "invalid" if stopped is None else "interrupted",
                                          "error": str(exc).splitlines() if stopped is None else None,
                                          "stop_reason": None if stopped is None else str(stopped),
                                          "orchestrator_version": version()})
        if stopped is not None:
            raise stopped from None
        raise
    scn = setup.scenario
    out = Path(out_dir) if out_dir is not None else Path("results") / scn.name
    out.mkdir(parents=True, exist_ok=True)
    for stale in (METRICS, SIGNALS, SIGNALS_NPY):
        (out / stale).unlink(missing_ok=True)
    write_scenario(out / SCENARIO, scn.resolved, session._scenario_text(scn))
    plan = setup.plan
    meta = {
        "scenario": scn.name, "scenario_file": str(scn.source), "description": scn.description,
        "status": "running", "error": None, "stop_reason": None, "orchestrator_version": version(),
        "python": platform.python_version(), "fmpy_version": _pkg("fmpy"),
        "started": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"),
        "algorithm": plan.algorithm, "order": [n for n, _ in plan.steps], "order_source": setup.order_source,
        "base_step": fmt_seconds(plan.base), "stop_time_s": float(scn.stop_time), "stop_ticks": plan.stop,
        "record_interval_s": float(plan.record_every * plan.base), "record_format": scn.record.format,
        "fmus": _fmu_meta(setup),
        "units": setup.units, "warnings": list(setup.warnings),
    }
    write_json(out / RUN, meta)
    recorder = make_recorder(out, scn.record.format, record_fields(setup))
    masters: list[Master] = []
    try:
        stats = _simulate(session, setup, recorder, pending, progress, masters=masters)
    except BaseException as exc:
        stats = masters[0].stats if masters else RunStats()
        reached = float(stats.ticks_done * plan.base)
        if isinstance(exc, KeyboardInterrupt):  # Interrupted, or raised by a progress callback
            meta.update(status="interrupted", stop_reason=str(exc) if isinstance(exc, Interrupted) else
                        f"interrupted at t = {reached!r} s")
        else:
            meta.update(status="incomplete", error=_one_line(exc))
        meta.update(steps=stats.steps, rows=stats.rows, ticks_done=stats.ticks_done, sim_time_reached_s=reached,
                    wall_time_s=stats.wall_time)
        write_json(out / RUN, meta)
        raise
    result = load_result(out)
    values = _metric_values(setup, result)
    write_json(out / METRICS, values)
    reached = float(stats.ticks_done * plan.base)
    meta.update(status="complete" if stats.terminated is None else "terminated", stop_reason=stats.terminated,
                steps=stats.steps, rows=stats.rows, ticks_done=stats.ticks_done, sim_time_reached_s=reached,
                wall_time_s=stats.wall_time,
                us_per_fmu_step=1e6 * stats.wall_time / max(1, sum(stats.steps.values())))
    write_json(out / RUN, meta)
    return RunResult(out_dir=out, metrics=values, stats=stats, setup=setup)


class _Deadline:
    """An interrupt list (as the master looks at it before every tick) that also fills when ``limit`` seconds of
    wall time have passed: then its first entry is :attr:`SIGNUM`, which :meth:`Session.evaluate` turns into
    :class:`~lpmsm.orchestrator.errors.RunTimeout`."""

    SIGNUM = -1

    def __init__(self, pending, limit: float) -> None:
        self.pending = pending
        self.end = _time.perf_counter() + limit

    def __bool__(self) -> bool:
        return bool(self.pending) or _time.perf_counter() > self.end

    def __getitem__(self, i: int) -> int:
        return self.pending[i] if self.pending else self.SIGNUM


def _simulate(session: Session, setup: Setup, recorder, pending, progress, progress_every: float = 1.0, *,
              masters: list) -> RunStats:
    """Acquire the session's instances for ``setup``, run the master into ``recorder``, keep the instances.

    The master is appended to ``masters`` once made (its ``stats`` tell how far a failed run got)."""
    scn, plan = setup.scenario, setup.plan
    units: dict[str, FmuUnit] = {}
    try:
        for spec in scn.fmus:
            _check(pending)
            units[spec.name] = session._acquire(spec.name, setup.infos[spec.name], spec.start,
                                                initial_inputs(plan, spec.name), float(scn.stop_time))
        _check(pending)
        master = Master(units, plan)
        masters.append(master)
        stats = master.run([recorder], progress=progress, progress_every=progress_every, interrupt=pending)
        _check(pending, float(stats.ticks_done * plan.base))
        return stats
    finally:
        recorder.close()
        session._release(units)


def metric_units(setup: Setup) -> dict[str, str]:
    """The SI unit of each of the scenario's metrics, by label (its ``unit``, else its signal's declared one)."""
    return {m.label: _metrics.metric_unit(m.kind, m.unit if m.unit is not None else setup.units.get(str(m.signal)))
            for m in setup.scenario.metrics}


def _metric_values(setup: Setup, result) -> dict:
    """``metrics.json``'s mapping: ``{label: {kind, signal, value, unit}}`` of the scenario's metrics."""
    units = metric_units(setup)
    return {m.label: {"kind": m.kind, "signal": str(m.signal),
                      "value": _metrics.compute(m, result.time, result[str(m.signal)]), "unit": units[m.label]}
            for m in setup.scenario.metrics}


def record_fields(setup: Setup) -> list[str | None]:
    """NumPy type of each recorded column in ``signals.npy`` (:func:`~lpmsm.orchestrator.results.npy_field`)."""
    return [npy_field(v.kind, v.type) for v in (setup.infos[u].variables[n] for u, n in setup.plan.record)]


def initial_inputs(plan, unit: str) -> tuple[tuple[str, object], ...]:
    """The external signals into ``unit`` at t = 0: set in initialization mode, as FMI does with inputs,
    so that the outputs after initialization (the row stamped 0) already see them."""
    return tuple((d.dst_var, d.fn(0.0)) for d in plan.drives if d.dst_unit == unit)


def _startup_interrupt(pending: list[int]) -> Interrupted | None:
    return Interrupted(pending[0], 0.0, during="start-up") if pending else None


def _check(pending: list[int], t: float | None = None) -> None:
    """Raise :class:`Interrupted` if a deferred signal came (``t`` None: during start-up)."""
    if pending:
        raise _startup_interrupt(pending) if t is None else Interrupted(pending[0], t)


def _one_line(exc: BaseException) -> str:
    text = str(exc).strip().splitlines()
    return f"{type(exc).__name__}: {text[0] if text else ''}"


@functools.cache
def _pkg(name: str) -> str:
    """Installed version of distribution ``name`` (looked up once per process: the lookup scans every
    installed distribution's metadata, milliseconds per call)."""
    try:
        return importlib.metadata.version(name)
    except importlib.metadata.PackageNotFoundError:
        return "unknown"


if __name__ == "__main__":  # pragma: no cover
    sys.exit("use the lpmsm command")
