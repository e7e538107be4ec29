"""A multirate FMI co-simulation master driven by YAML scenarios; generic, it knows no FMU and no paper.

The public API is importable from here (each name loads its module on first use, so that
importing one engine module does not import them all)::

    from lpmsm.orchestrator import run_scenario, load_result
    run = run_scenario("fig7d-proposed", "results/fig7d", overrides=["plant.M=13.65"])
    print(run.metrics["tracking_error_2norm"]["value"], load_result(run.out_dir)["plant.x"][-1])

See ``docs/api.md``.
"""
from __future__ import annotations

import importlib

#: Public name -> module of this package defining it.
_API = {
    "run_scenario": "runner", "Session": "runner", "prepare": "runner", "RunResult": "runner", "version": "runner",
    "load_scenario": "scenario_parse", "parse_scenario": "scenario_parse",
    "Scenario": "scenario",
    "load_result": "results", "Result": "results", "export_csv": "results",
    "plot_results": "plotting", "Panel": "plotting",
    "Plugin": "plugins", "default_fmu_dir": "plugins",
    "scenario_names": "plugins", "find_scenario": "plugins", "provide_fmu": "plugins",
    "CosimError": "errors", "ScenarioError": "errors", "FmuError": "errors", "TimingError": "errors",
    "Interrupted": "errors",
    "export_ssp": "ssp_export", "load_ssp": "ssp_import",
    "run_sweep": "sweep_run", "check_sweep": "sweep_run", "dask_client": "sweep_run", "load_sweep": "sweep_spec",
    "sweep_names": "plugins", "find_sweep": "plugins", "Evaluation": "runner", "RunTimeout": "errors",
}

__all__ = sorted(_API)


def __getattr__(name: str):
    module = _API.get(name)
    if module is None:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(importlib.import_module(f"{__name__}.{module}"), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_API))
