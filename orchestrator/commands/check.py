"""``lpmsm check SCENARIO [--set ...]``: validate a scenario without running it; ``lpmsm check SWEEP``: a sweep
and every case it expands to."""
from __future__ import annotations

import argparse

from pathlib import Path

from lpmsm.orchestrator import plugins
from lpmsm.orchestrator.commands import add_fmu_dir_option, add_overlay_option, ssp_or_path
from lpmsm.orchestrator.scenario_files import read_yaml
from lpmsm.orchestrator.runner import prepare
from lpmsm.orchestrator.timebase import fmt_seconds

__all__ = ["register", "execute", "is_sweep"]


def register(subparsers) -> None:
    p = subparsers.add_parser("check", help="validate a scenario or a sweep without running it",
                              description="Check a scenario file: every key, the FMU variables, types, timing "
                                          "and algebraic loops (built-in FMUs are built if missing). Given a "
                                          "sweep file (one with a 'base' key), check the sweep and every case "
                                          "it expands to.")
    p.add_argument("scenario", help="scenario or sweep YAML file, a shipped scenario or sweep name, or an SSP package (.ssp)")
    add_overlay_option(p)
    p.add_argument("--set", dest="overrides", metavar="FMU.VAR=VALUE", action="append", default=[],
                   help="override a start value (repeatable)")
    add_fmu_dir_option(p)
    p.set_defaults(execute=execute)


def is_sweep(text: str) -> bool:
    """Whether ``text`` names a sweep: a YAML file with a top-level ``base`` key, or a shipped sweep's name
    (a shipped scenario of the same name wins)."""
    path = Path(text)
    if path.is_file():
        data = read_yaml(path)
        return isinstance(data, dict) and "base" in data
    return text in plugins.sweep_names() and text not in plugins.scenario_names()


def execute(args: argparse.Namespace) -> int:
    target = ssp_or_path(args)
    if target is args.scenario and is_sweep(args.scenario):
        return _check_sweep(args)
    setup = prepare(target, overrides=args.overrides, fmu_dir=args.fmu_dir)
    plan, scn = setup.plan, setup.scenario
    print(f"{scn.source}: ok ({scn.name})")
    print(f"  base step {fmt_seconds(plan.base)}, stop {fmt_seconds(scn.stop_time)} = {plan.stop} ticks, "
          f"{plan.algorithm} ({setup.order_source} order: {' -> '.join(n for n, _ in plan.steps)})")
    for name, n in plan.steps:
        info = setup.infos[name]
        print(f"  {name}: {info.model_name} (FMI {info.fmi_version}), step {n} ticks = {fmt_seconds(n * plan.base)}")
    delayed = [link for link in plan.links if link.delay]
    for link in delayed:
        print(f"  delay {link.src_unit}.{link.src_var} -> {link.dst_unit}.{link.dst_var}: {link.delay} ticks "
              f"= {fmt_seconds(link.delay * plan.base)}")
    print(f"  {len(plan.links)} connections, {len(plan.drives)} external inputs, {len(plan.actions)} events, "
          f"{len(plan.record)} recorded variables every {plan.record_every} ticks, {len(scn.metrics)} metrics")
    return 0


def _check_sweep(args: argparse.Namespace) -> int:
    from lpmsm.orchestrator.sweep_run import check_sweep

    if args.overrides:
        raise SystemExit("lpmsm check: error: --set applies to scenarios; a sweep sets values with 'set' and 'vary'")
    plan = check_sweep(args.scenario, fmu_dir=args.fmu_dir)
    sweep = plan.sweep
    print(f"{sweep.source}: ok ({sweep.name}): {len(plan.tasks)} cases of {sweep.base.name}, every one checked")
    print(f"  varied: {', '.join(sweep.columns) or 'nothing'}")
    print(f"  metrics: {', '.join(f'{m} [{u}]' if u else m for m, u in plan.units.items())}")
    if sweep.unstable:
        print(f"  unstable when: {'; '.join(map(str, sweep.unstable))}")
    print(f"  signals kept: {'yes' if sweep.signals else 'no'}; timeout per case: "
          f"{'none' if sweep.timeout_s is None else f'{sweep.timeout_s:g} s'}; retries: {sweep.retries}; "
          f"{len(plan.files)} files shipped to the workers")
    return 0
