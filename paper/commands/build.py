"""Build the three FMUs (plant, controller, observer) and print their paths: ``lpmsm build [--out DIR] [--fmi 3]``.

``--fmi 3`` builds their FMI 3.0 versions instead (plant3, controller3, observer3, with pythonfmu3).

The work is done by :func:`lpmsm.fmus.build.build_all`; this module only parses the
options and turns a failed build into a one-line :class:`~lpmsm.orchestrator.errors.FmuError`.
"""
from __future__ import annotations

from pathlib import Path

from lpmsm.fmus import build as fmu_build
from lpmsm.orchestrator.commands import add_fmu_dir_option
from lpmsm.orchestrator.errors import FmuError
from lpmsm.orchestrator.plugins import default_fmu_dir

__all__ = ["register", "build_fmus"]


def register(subparsers) -> None:
    """Add the ``build`` subcommand."""
    p = subparsers.add_parser("build", help="build the plant, controller and observer FMUs",
                              description=__doc__.split("\n\n")[0])
    add_fmu_dir_option(p, "--out")
    p.add_argument("--stale-only", action="store_true",
                   help="rebuild only FMUs that are missing or built from other sources")
    p.add_argument("--fmi", type=int, choices=(2, 3), default=2,
                   help="FMI version: 2 (default; pythonfmu) or 3 (plant3, controller3, observer3; pythonfmu3)")
    p.set_defaults(execute=_execute)


def build_fmus(out: Path | str | None = None, *, stale_only: bool = False, fmi_version: int = 2) -> dict[str, Path]:
    """Build the built-in FMUs of ``fmi_version`` (2 or 3) into ``out`` (default: the FMU cache); return
    name -> path of the ``.fmu`` file.

    Raises
    ------
    FmuError
        If pythonfmu fails for an FMU (the message names it and pythonfmu's last output line).
    """
    out = Path(out) if out is not None else default_fmu_dir()
    try:
        return fmu_build.build_all(out, force=not stale_only, fmi_version=fmi_version)
    except RuntimeError as exc:
        raise FmuError(str(exc), function="build") from exc
    except OSError as exc:
        raise FmuError(f"cannot write FMUs to {out}: {exc.strerror or exc}", function="build") from exc


def _execute(args) -> int:
    for name, path in build_fmus(args.fmu_dir, stale_only=args.stale_only, fmi_version=args.fmi).items():
        print(f"{name:<11} {path}")
    return 0
