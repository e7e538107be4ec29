"""Run a scenario end to end: load, check, instantiate, run the master, write the results.

This is the library entry point behind ``lpmsm run`` and ``lpmsm check``:

>>> from lpmsm.orchestrator.runner import run_scenario
>>> run = run_scenario("scenarios/fig3a-nominal-step.yaml", "results/fig3a")  # doctest: +SKIP
>>> run.metrics["rise_time_90"]["value"]                                       # doctest: +SKIP
"""
from __future__ import annotations

import datetime as _dt
import importlib.metadata
import platform
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Iterable

from lpmsm.orchestrator import metrics as _metrics
from lpmsm.orchestrator import plugins
from lpmsm.orchestrator.errors import CosimError, ScenarioError
from lpmsm.orchestrator.fmu_unit import FmuInfo, FmuUnit, describe
from lpmsm.orchestrator.master import Master, RunStats
from lpmsm.orchestrator.results import (METRICS, RUN, SCENARIO, SIGNALS, CsvRecorder, load_result, write_json,
                                        write_refusal, write_scenario)
from lpmsm.orchestrator.scenario import Scenario
from lpmsm.orchestrator.scenario_parse import load_scenario
from lpmsm.orchestrator.timebase import fmt_seconds
from lpmsm.orchestrator.wiring import Setup, wire

__all__ = ["RunResult", "prepare", "resolve_fmu_paths", "run_scenario", "version"]


def version() -> str:
    """Version of the installed ``lpmsm-cosim`` package."""
    try:
        return importlib.metadata.version("lpmsm-cosim")
    except importlib.metadata.PackageNotFoundError:
        return "unknown"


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


def prepare(scenario: Scenario | Path | str, *, overrides: Iterable[str] = (),
            fmu_dir: Path | str | None = None) -> Setup:
    """Load (if a path), resolve the FMU files (building built-ins) and check the scenario."""
    if not isinstance(scenario, Scenario):
        scenario = load_scenario(scenario, overrides)
    paths = resolve_fmu_paths(scenario, fmu_dir)
    infos: dict[str, FmuInfo] = {}
    problems = []
    for spec in scenario.fmus:
        try:
            infos[spec.name] = describe(paths[spec.name], name=spec.name)
        except CosimError as exc:
            problems.append(f"{scenario.source}: fmus.{spec.name}.fmu: {exc}")
    if problems:
        raise ScenarioError("\n".join(problems), problems=problems)
    return wire(scenario, infos)


def _fmu_meta(setup: Setup) -> dict:
    return {name: {"path": str(info.path), "model_name": info.model_name, "guid": info.guid,
                   "sha256": info.sha256, "fmi_version": info.fmi_version, "generation_tool": info.generation_tool,
                   "step": fmt_seconds(setup.scenario.fmu(name).step)}
            for name, info in setup.infos.items()}


def run_scenario(scenario: Scenario | Path | str, out_dir: Path | str | None = None, *,
                 overrides: Iterable[str] = (), fmu_dir: Path | str | None = None,
                 progress: Callable[[float], None] | None = None) -> RunResult:
    """Run a scenario and write its results directory.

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

    Raises
    ------
    ScenarioError
        Before anything runs, for an invalid scenario (``run.json`` in an explicit ``out_dir``
        then says ``invalid`` with the problems, unless ``out_dir`` holds an earlier run's
        results, which are left untouched: :func:`~lpmsm.orchestrator.results.write_refusal`).
    FmuError
        When an FMU fails; the results directory then holds the rows recorded so far and
        ``run.json`` says ``incomplete`` with the error.
    """
    try:
        setup = prepare(scenario, overrides=overrides, fmu_dir=fmu_dir)
    except CosimError as exc:
        if out_dir is not None:  # say in a new results directory why nothing ran; an earlier run's stays as it was
            write_refusal(Path(out_dir), {"status": "invalid", "error": str(exc).splitlines(),
                                          "orchestrator_version": version()})
        raise
    scn = setup.scenario
    out = Path(out_dir) if out_dir is not None else Path("results") / scn.name
    out.mkdir(parents=True, exist_ok=True)
    for stale in (METRICS, SIGNALS):
        (out / stale).unlink(missing_ok=True)
    write_scenario(out / SCENARIO, scn.resolved)
    plan = setup.plan
    meta = {
        "scenario": scn.name, "scenario_file": str(scn.source), "description": scn.description,
        "status": "running", "error": None, "orchestrator_version": version(),
        "python": platform.python_version(), "fmpy_version": _pkg("fmpy"),
        "started": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"),
        "algorithm": plan.algorithm, "order": [n for n, _ in plan.steps], "order_source": setup.order_source,
        "base_step": fmt_seconds(plan.base), "stop_time_s": float(scn.stop_time), "stop_ticks": plan.stop,
        "record_interval_s": float(plan.record_every * plan.base), "fmus": _fmu_meta(setup),
        "units": setup.units,
    }
    write_json(out / RUN, meta)
    units: dict[str, FmuUnit] = {}
    recorder = CsvRecorder(out / SIGNALS)
    master = None
    try:
        for spec in scn.fmus:
            units[spec.name] = FmuUnit(spec.name, setup.infos[spec.name], spec.start, stop_time=float(scn.stop_time))
        master = Master(units, plan)
        stats = master.run([recorder], progress=progress)
    except BaseException as exc:
        recorder.close()
        stats = master.stats if master is not None else RunStats()
        meta.update(status="incomplete", error=_one_line(exc), steps=stats.steps, rows=stats.rows,
                    ticks_done=stats.ticks_done, sim_time_reached_s=float(stats.ticks_done * plan.base),
                    wall_time_s=stats.wall_time)
        write_json(out / RUN, meta)
        raise
    finally:
        recorder.close()
        for unit in units.values():
            unit.close()
    result = load_result(out)
    values = {}
    for m in scn.metrics:
        unit = m.unit if m.unit is not None else setup.units.get(str(m.signal))
        values[m.label] = {"kind": m.kind, "signal": str(m.signal),
                           "value": _metrics.compute(m, result.time, result[str(m.signal)]),
                           "unit": _metrics.metric_unit(m.kind, unit)}
    write_json(out / METRICS, values)
    meta.update(status="complete", steps=stats.steps, rows=stats.rows, ticks_done=stats.ticks_done,
                sim_time_reached_s=float(scn.stop_time), wall_time_s=stats.wall_time,
                us_per_fmu_step=1e6 * stats.wall_time / max(1, sum(stats.steps.values())))
    write_json(out / RUN, meta)
    return RunResult(out_dir=out, metrics=values, stats=stats, setup=setup)


def _one_line(exc: BaseException) -> str:
    if isinstance(exc, KeyboardInterrupt):
        return "interrupted"
    text = str(exc).strip().splitlines()
    return f"{type(exc).__name__}: {text[0] if text else ''}"


def _pkg(name: str) -> str:
    try:
        return importlib.metadata.version(name)
    except importlib.metadata.PackageNotFoundError:
        return "unknown"


if __name__ == "__main__":  # pragma: no cover
    sys.exit("use the lpmsm command")
