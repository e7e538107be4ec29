"""``lpmsm check SCENARIO [--set ...]``: validate a scenario without running it."""
from __future__ import annotations

import argparse

from lpmsm.orchestrator.commands import add_fmu_dir_option
from lpmsm.orchestrator.runner import prepare
from lpmsm.orchestrator.timebase import fmt_seconds

__all__ = ["register", "execute"]


def register(subparsers) -> None:
    p = subparsers.add_parser("check", help="validate a scenario without running it",
                              description="Check a scenario file: every key, the FMU variables, types, timing "
                                          "and algebraic loops (built-in FMUs are built if missing).")
    p.add_argument("scenario", help="scenario YAML file or shipped scenario name")
    p.add_argument("--set", dest="overrides", metavar="FMU.VAR=VALUE", action="append", default=[],
                   help="override a start value (repeatable)")
    add_fmu_dir_option(p)
    p.set_defaults(execute=execute)


def execute(args: argparse.Namespace) -> int:
    setup = prepare(args.scenario, overrides=args.overrides, fmu_dir=args.fmu_dir)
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
