"""Plots of results, in the layout of the paper's figures; the only module importing matplotlib.

Default layout (each panel drawn if its signal was recorded), as in the paper's
Figs. 3 and 7: left column position (with command and reference-model output of
the first run, dashed), velocity and current command; right column, when
recorded, estimated disturbance current, compensation current and identified
mass.  Several runs are overlaid, one labelled curve each.
"""
from __future__ import annotations

from pathlib import Path
from typing import Sequence

from lpmsm.orchestrator.errors import CosimError
from lpmsm.orchestrator.results import Result

__all__ = ["PAPER_LAYOUT", "plot_results"]

PAPER_LAYOUT: tuple[tuple[tuple[str, str, str], ...], ...] = (
    (("plant.x", "position", "m"), ("plant.v", "velocity", "m/s"), ("controller.iq_c", "current command", "A")),
    (("observer.eps_d", "estimated disturbance current", "A"),
     ("observer.iq_comp", "compensation current", "A"),
     ("observer.dM_hat", "identified mass change", "kg")),
)
_REFERENCES = {"plant.x": ("controller.x_cmd", "controller.x_ref")}


def plot_results(results: Sequence[Result], out: Path | str, *, signals: Sequence[str] | None = None,
                 labels: Sequence[str] | None = None, layout=None, title: str | None = None,
                 t_max: float | None = None) -> Path:
    """Draw ``results`` overlaid into the PNG ``out``; return its path.

    Parameters
    ----------
    results : sequence of Result
        Runs to overlay.
    signals : sequence of str, optional
        Recorded column names, one panel each; default :data:`PAPER_LAYOUT`.
    labels : sequence of str, optional
        One curve label per run (default: the scenario names).
    layout : sequence of columns, optional
        Panels as :data:`PAPER_LAYOUT` (columns of ``(signal, title, unit)``), instead of it.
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
    if signals:
        for s in signals:
            first[s]  # raises with the closest names
        columns = [tuple((s, s, str(first.metadata.get("units", {}).get(s) or "")) for s in signals)]
    else:
        columns = [tuple(p for p in col if p[0] in first.signals) for col in (layout or PAPER_LAYOUT)]
        columns = [c for c in columns if c]
        if not columns:
            raise CosimError(f"{first.path}: none of the paper's signals were recorded; give --signals")
    rows = max(len(c) for c in columns)
    fig, axes = plt.subplots(rows, len(columns), figsize=(6.0 * len(columns), 2.4 * rows), squeeze=False,
                             sharex=True)
    for j, col in enumerate(columns):
        for i in range(rows):
            ax = axes[i][j]
            if i >= len(col):
                ax.set_visible(False)
                continue
            name, title, unit = col[i]
            for ref, style in zip(_REFERENCES.get(name, ()) if not signals else (), (":", "--")):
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
