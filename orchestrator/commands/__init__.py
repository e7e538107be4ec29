"""The engine's CLI subcommands, one module each (``register(subparsers)``), and their shared options."""
from __future__ import annotations

from pathlib import Path

__all__ = ["add_fmu_dir_option", "add_overlay_option", "is_ssp", "ssp_or_path"]


def add_fmu_dir_option(parser, flag: str = "--fmu-dir") -> None:
    """Add the option naming the cache folder of the built-in FMUs (``args.fmu_dir``, None: the default)."""
    parser.add_argument(flag, dest="fmu_dir", metavar="DIR", type=Path, default=None,
                        help="cache folder of the built-in FMUs (default $LPMSM_FMU_DIR, "
                             "else ~/.cache/lpmsm-cosim/fmus)")


def add_overlay_option(parser) -> None:
    """Add ``--scenario OVERLAY.yaml``, merged on top of an SSP package's scenario (``args.overlay``)."""
    parser.add_argument("--scenario", dest="overlay", metavar="OVERLAY.yaml", type=Path, default=None,
                        help="with an SSP package: a scenario YAML merged on top of what the package says "
                             "(steps, inputs, record, metrics, ...; docs/ssp.md)")


def is_ssp(text) -> bool:
    """Whether ``text`` names an SSP package (by its ``.ssp`` suffix)."""
    return str(text).lower().endswith(".ssp")


def ssp_or_path(args):
    """``args.scenario`` as given, or, for an ``.ssp`` package, its scenario (``--set`` and ``--scenario`` applied).

    A ``--scenario`` overlay without an ``.ssp`` package is a usage error. The SSP reader is imported only
    for a package, not on every ``lpmsm run`` of a YAML scenario."""
    if not is_ssp(args.scenario):
        if args.overlay is not None:
            raise SystemExit("lpmsm: error: --scenario OVERLAY applies to an SSP package (.ssp); "
                             "a YAML scenario includes its bases with 'include'")
        return args.scenario
    from lpmsm.orchestrator.ssp_import import load_ssp

    return load_ssp(args.scenario, overlay=args.overlay, overrides=args.overrides, fmu_dir=args.fmu_dir)
