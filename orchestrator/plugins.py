"""Plug-ins: what an application adds to the generic engine.

An application (here the paper's, :mod:`lpmsm.paper`) declares one :class:`Plugin`
under the entry-point group ``lpmsm.plugins`` in its ``pyproject.toml``::

    [project.entry-points."lpmsm.plugins"]
    paper = "lpmsm.paper.plugin:PLUGIN"

A plug-in contributes built-in FMU names (a scenario may then write ``fmu: plant``
instead of a path), a folder of named scenarios (``lpmsm run fig7d-proposed``) and
CLI subcommands.  The engine never imports an application: it finds plug-ins
through the installed package metadata, so any distribution can add its own.

Built-in FMUs are provided into one cache folder, :func:`default_fmu_dir`.
"""
from __future__ import annotations

import os
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path

from lpmsm.orchestrator.errors import CosimError, ScenarioError, suggest

__all__ = ["GROUP", "Plugin", "plugins", "register", "builtin_fmus", "provide_fmu", "default_fmu_dir",
           "scenario_names", "find_scenario"]

#: Entry-point group under which applications declare their :class:`Plugin`.
GROUP = "lpmsm.plugins"

#: Environment variable overriding the FMU cache folder.
FMU_DIR_ENV = "LPMSM_FMU_DIR"


@dataclass(frozen=True, slots=True, kw_only=True)
class Plugin:
    """What one application adds to the engine.

    Parameters
    ----------
    name : str
        Name of the plug-in (its entry-point name).
    fmus : mapping of str to callable
        Built-in FMU name -> ``provide(fmu_dir) -> Path``, which returns the ``.fmu`` file in
        ``fmu_dir``, building or extracting it there first when missing or stale.  It raises
        ``RuntimeError`` or ``OSError`` with a one-line message when it cannot.
    scenarios : Path, optional
        Folder whose ``*.yaml`` files are scenarios addressable by their stem.
    sweeps : Path, optional
        Folder whose ``*.yaml`` files are sweeps (``lpmsm sweep``) addressable by their stem.
    commands : tuple of str
        Modules each defining ``register(subparsers)`` for a CLI subcommand.
    plot_layouts : tuple of Layout
        Default layouts of ``lpmsm plot`` (:class:`lpmsm.orchestrator.plotting.Panel` columns):
        the first one with a signal recorded in the first run is drawn.
    """

    name: str
    fmus: Mapping[str, Callable[[Path], Path]] = field(default_factory=dict)
    scenarios: Path | None = None
    sweeps: Path | None = None
    commands: tuple[str, ...] = ()
    plot_layouts: tuple = ()


_LOADED: list[Plugin] | None = None


def plugins() -> tuple[Plugin, ...]:
    """The installed plug-ins (loaded once per process, then those added by :func:`register`)."""
    global _LOADED
    if _LOADED is None:
        from importlib.metadata import entry_points

        loaded = []
        for ep in sorted(entry_points(group=GROUP), key=lambda e: e.name):
            plugin = ep.load()
            if not isinstance(plugin, Plugin):
                raise CosimError(f"entry point {ep.name} = {ep.value} in group {GROUP} is not an "
                                 f"lpmsm.orchestrator.plugins.Plugin")
            loaded.append(plugin)
        _LOADED = loaded
    return tuple(_LOADED)


def register(plugin: Plugin) -> None:
    """Add ``plugin`` for this process (for applications used without installing them)."""
    plugins()
    _LOADED[:] = [p for p in _LOADED if p.name != plugin.name] + [plugin]


def builtin_fmus() -> dict[str, Callable[[Path], Path]]:
    """Every built-in FMU name and its provider (a later plug-in's name wins)."""
    return {name: provide for p in plugins() for name, provide in p.fmus.items()}


def default_fmu_dir() -> Path:
    """Cache folder of built-in FMUs: ``$LPMSM_FMU_DIR``, else ``$XDG_CACHE_HOME/lpmsm-cosim/fmus``
    (``~/.cache/lpmsm-cosim/fmus`` when ``XDG_CACHE_HOME`` is unset)."""
    env = os.environ.get(FMU_DIR_ENV)
    if env:
        return Path(env).expanduser()
    cache = os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache"
    return Path(cache) / "lpmsm-cosim" / "fmus"


def provide_fmu(name: str, fmu_dir: Path | str | None = None) -> Path:
    """The ``.fmu`` file of built-in FMU ``name`` in ``fmu_dir`` (default :func:`default_fmu_dir`).

    Raises
    ------
    CosimError
        For an unknown name, or when the provider cannot build or extract it (one line).
    """
    fmus = builtin_fmus()
    if name not in fmus:
        raise CosimError(f"no built-in FMU named {name!r}{suggest(name, fmus)}")
    target = Path(fmu_dir) if fmu_dir is not None else default_fmu_dir()
    try:
        return fmus[name](target)
    except (RuntimeError, OSError) as exc:
        text = exc.strerror if isinstance(exc, OSError) and exc.strerror else str(exc)
        raise CosimError(f"cannot provide built-in FMU {name!r} in {target}: {text}") from None


def _named(folder: str) -> dict[str, Path]:
    found: dict[str, Path] = {}
    for p in plugins():
        where = getattr(p, folder)
        if where is not None:
            found.update({f.stem: f for f in sorted(Path(where).glob("*.yaml"))})
    return found


def scenario_names() -> dict[str, Path]:
    """Named scenarios of every plug-in: name -> file."""
    return _named("scenarios")


def sweep_names() -> dict[str, Path]:
    """Named sweeps of every plug-in: name -> file."""
    return _named("sweeps")


def _find(text: str | Path, named: dict[str, Path], what: str, lister: str) -> Path:
    path = Path(text)
    if path.is_file():
        return path
    stem = path.name[:-5] if path.name.endswith(".yaml") else path.name
    if str(text) == stem and stem in named:
        return named[stem]
    hint = suggest(stem, named)
    known = "" if hint else f" (`lpmsm {lister}` lists the shipped ones)"
    raise ScenarioError(f"{path.resolve()}: {what} file not found{hint or known}")


def find_scenario(text: str | Path) -> Path:
    """The scenario file ``text`` names: an existing path, else a plug-in's scenario name.

    Raises
    ------
    ScenarioError
        When it is neither (with the closest scenario names).
    """
    return _find(text, scenario_names(), "scenario", "scenarios")


def find_sweep(text: str | Path) -> Path:
    """The sweep file ``text`` names: an existing path, else a plug-in's sweep name (as :func:`find_scenario`)."""
    return _find(text, sweep_names(), "sweep", "sweeps")
