"""The paper's figure layouts (Figs. 3 and 7), as panels of the engine's plots.

Left column position (the command and reference-model output of the first run
dashed beside it), velocity and current command; right column, when recorded,
estimated disturbance current, compensation current and identified mass.
"""
from __future__ import annotations

from lpmsm.orchestrator.plotting import Layout, Panel

__all__ = ["PAPER_LAYOUT", "STEP_PANELS", "TRACKING_PANELS"]

_POSITION = Panel(signal="plant.x", title="position", unit="m", references=("controller.x_cmd", "controller.x_ref"))
_VELOCITY = Panel(signal="plant.v", title="velocity", unit="m/s")
_OBSERVER = (Panel(signal="observer.eps_d", title="estimated disturbance current", unit="A"),
             Panel(signal="observer.iq_comp", title="compensation current", unit="A"),
             Panel(signal="identifier.dM_hat", title="identified mass change", unit="kg"))

#: Default of ``lpmsm plot``: the controller's current command (recorded by every scenario).
PAPER_LAYOUT: Layout = ((_POSITION, _VELOCITY, Panel(signal="controller.iq_c", title="current command", unit="A")),
                        _OBSERVER)
#: The report's step and regulation figures: the total current command, compensation included.
STEP_PANELS: Layout = ((_POSITION, _VELOCITY, Panel(signal="observer.iq_ref", title="current command", unit="A")),
                       _OBSERVER)
#: The report's tracking figures: the tracking error in place of the disturbance estimate.
TRACKING_PANELS: Layout = (STEP_PANELS[0],
                           (Panel(signal="controller.e_x", title="tracking error x_ref - x", unit="m"), *_OBSERVER[1:]))
