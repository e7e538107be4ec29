"""The engine's CLI subcommands, one module each (``register(subparsers)``), and their shared options."""
from __future__ import annotations

from pathlib import Path

__all__ = ["add_fmu_dir_option"]


def add_fmu_dir_option(parser, flag: str = "--fmu-dir") -> None:
    """Add the option naming the cache folder of the built-in FMUs (``args.fmu_dir``, None: the default)."""
    parser.add_argument(flag, dest="fmu_dir", metavar="DIR", type=Path, default=None,
                        help="cache folder of the built-in FMUs (default $LPMSM_FMU_DIR, "
                             "else ~/.cache/lpmsm-cosim/fmus)")
