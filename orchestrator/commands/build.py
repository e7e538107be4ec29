"""Build the three FMUs (plant, controller, observer) and print their paths: ``lpmsm build [--out DIR]``.

The work is done by :func:`fmus.build.build_all`; this module only parses the
options and turns a failed build into a one-line :class:`~orchestrator.errors.FmuError`.
"""
from __future__ import annotations

from pathlib import Path

from fmus import build as fmu_build
from orchestrator.errors import FmuError

__all__ = ["register", "build_fmus"]


def register(subparsers) -> None:
    """Add the ``build`` subcommand."""
    p = subparsers.add_parser("build", help="build the plant, controller and observer FMUs",
                              description=__doc__.split("\n\n")[0])
    p.add_argument("--out", metavar="DIR", type=Path, default=fmu_build.DEFAULT_OUT,
                   help=f"folder for the .fmu files (default {fmu_build.DEFAULT_OUT})")
    p.add_argument("--stale-only", action="store_true",
                   help="rebuild only FMUs that are missing or older than their sources")
    p.set_defaults(execute=_execute)


def build_fmus(out: Path | str = fmu_build.DEFAULT_OUT, *, stale_only: bool = False) -> dict[str, Path]:
    """Build every built-in FMU into ``out``; return name -> path of the ``.fmu`` file.

    Raises
    ------
    FmuError
        If pythonfmu fails for an FMU (the message names it and pythonfmu's last output line).
    """
    try:
        return fmu_build.build_all(out, force=not stale_only)
    except RuntimeError as exc:
        raise FmuError(str(exc), function="build") from exc
    except OSError as exc:
        raise FmuError(f"cannot write FMUs to {out}: {exc.strerror or exc}", function="build") from exc


def _execute(args) -> int:
    for name, path in build_fmus(args.out, stale_only=args.stale_only).items():
        print(f"{name:<11} {path}")
    return 0
