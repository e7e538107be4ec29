"""Plots of recorded results, runs overlaid; the only engine module importing matplotlib.

A layout is columns of :class:`Panel` (each drawn if its signal was recorded);
applications name theirs in their plug-in (:attr:`lpmsm.orchestrator.plugins.Plugin.plot_layouts`).
Without a layout or signals, every recorded signal gets a panel of its own.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Sequence

from lpmsm.orchestrator.errors import CosimError
from lpmsm.orchestrator.results import Result

__all__ = ["Panel", "Layout", "plot_results", "matching_layout"]

#: Panels drawn by default, at most, when neither signals nor a layout are given.
MAX_DEFAULT_PANELS = 12


@dataclass(frozen=True, slots=True, kw_only=True)
class Panel:
    """One panel: a recorded ``signal`` (``fmu.var``) with ``title`` and ``unit``; ``references``
    are signals of the first run drawn dashed beside it (a command, a reference model)."""

    signal: str
    title: str
    unit: str = ""
    references: tuple[str, ...] = ()


#: Columns of panels, left to right, each top to bottom.
Layout = tuple[tuple[Panel, ...], ...]


def matching_layout(result: Result, layouts) -> Layout | None:
    """The first of ``layouts`` with at least one signal recorded in ``result``, else None."""
    for layout in layouts:
        if any(p.signal in result.signals for col in layout for p in col):
            return layout
    return None


def plot_results(results: Sequence[Result], out: Path | str, *, signals: Sequence[str] | None = None,
                 labels: Sequence[str] | None = None, layout: Layout | None = None, title: str | None = None,
                 t_max: float | None = None) -> Path:
    """Draw ``results`` overlaid into the PNG ``out``; return its path.

    Parameters
    ----------
    results : sequence of Result
        Runs to overlay.
    signals : sequence of str, optional
        Recorded column names, one panel each (instead of ``layout``).
    labels : sequence of str, optional
        One curve label per run (default: the scenario names).
    layout : Layout, optional
        Columns of :class:`Panel`; default: every recorded signal, one panel each (at most
        :data:`MAX_DEFAULT_PANELS`).
    title : str, optional
        Figure title.
    t_max : float, optional
        Right end of the time axis in s (default: the whole run).
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    figure_title = title
    if not results:
        raise CosimError("plot: no results given")
    if labels is not None and len(labels) != len(results):
        raise CosimError(f"plot: {len(labels)} labels for {len(results)} results")
    labels = list(labels) if labels else [r.label for r in results]
    first = results[0]
    units = first.metadata.get("units", {})
    if signals:
        for s in signals:
            first[s]  # raises with the closest names
        columns = [tuple(Panel(signal=s, title=s, unit=str(units.get(s) or "")) for s in signals)]
    elif layout is not None:
        columns = [c for c in (tuple(p for p in col if p.signal in first.signals) for col in layout) if c]
        if not columns:
            raise CosimError(f"{first.path}: none of the layout's signals were recorded; give --signals")
    else:
        names = list(first.signals)[:MAX_DEFAULT_PANELS]
        columns = [tuple(Panel(signal=s, title=s, unit=str(units.get(s) or "")) for s in names)]
    rows = max(len(c) for c in columns)
    fig, axes = plt.subplots(rows, len(columns), figsize=(6.0 * len(columns), 2.4 * rows), squeeze=False,
                             sharex=True)
    for j, col in enumerate(columns):
        for i in range(rows):
            ax = axes[i][j]
            if i >= len(col):
                ax.set_visible(False)
                continue
            panel = col[i]
            name, title, unit = panel.signal, panel.title, panel.unit
            for ref, style in zip(panel.references, (":", "--")):
                if ref in first.signals:
                    ax.plot(first.time, first[ref], style, lw=0.9, color="0.4", label=f"{ref} ({labels[0]})")
            for res, label in zip(results, labels):
                if name in res.signals:
                    ax.plot(res.time, res[name], lw=1.2, label=label)
            ax.set_title(f"{title}: {name}", fontsize=9)
            ax.set_ylabel(f"[{unit}]" if unit else name)
            ax.grid(True, lw=0.3)
            ax.legend(fontsize=7, loc="best")
        axes[rows - 1][j].set_xlabel("time [s]")
        if t_max is not None:
            axes[rows - 1][j].set_xlim(0.0, t_max)
    if figure_title:
        fig.suptitle(figure_title, fontsize=11)
    fig.tight_layout()
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=120)
    plt.close(fig)
    return out
