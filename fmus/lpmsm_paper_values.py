"""The values Su & Liaw (2006) publish or specify for the drive: the one owner of these numbers.

Plain Python floats (no numpy, no FMI imports).  One source file, shipped into
each FMU whose model takes its defaults from it, under a module name of that
FMU's own (``lpmsm_plant_paper_values``, ``lpmsm_controller_paper_values``,
``lpmsm_observer_paper_values``; see ``FmuSource.shared`` in
:mod:`lpmsm.fmus.build`); the project imports it as
``lpmsm.fmus.lpmsm_paper_values``.  The model modules, the runtime filters of
the controller, the offline design (:mod:`lpmsm.paper.design`), the design
report and the paper's cases all take these numbers from here.

SI units throughout; the paper's volt scaling appears only in the sensing
factors ``KX`` and ``KV``.
"""
from __future__ import annotations

__all__ = ["M", "D", "KT", "KX", "KV", "I_MAX", "T_RC", "VELOCITY_RATIO", "TS", "TAU", "W",
           "KPP", "KPI", "MU_DR"]

# -- the plant (eq. 1-3, Section IV) ------------------------------------------------------------
#: Nominal moving mass [kg] (eq. 1).
M = 4.55
#: Nominal viscous damping [kg/s] (eq. 1).
D = 56.875
#: Force constant [N/A] (eq. 1).
KT = 35.44
#: Position sensing factor [V/m]: 1 cm of position is 1 V.
KX = 100.0
#: Velocity sensing factor after ``KX`` [s]: the sensed velocity is ``KX * KV * v`` volts (10 cm/s -> 1 V).
KV = 0.1
#: Peak current rating of the inverter [A], the limit of the current command.
I_MAX = 7.5

# -- the design specifications (Section III) --------------------------------------------------
#: Tracking spec [s]: the step response reaches 90 % at ``T_RC`` without overshoot (eq. 10).
T_RC = 0.05
#: Velocity-loop pole ``mu_v = VELOCITY_RATIO / T_RC`` [rad/s] (eq. 5): 200 rad/s.
VELOCITY_RATIO = 10.0
#: Controller sample period [s] (1 kHz).
TS = 1e-3
#: Time constant [s] of the observer's filters ``s/(1+tau s)``, ``G_sc`` and ``w(s)`` (Section IV).
TAU = 1e-3
#: Robust compensation weight ``w`` of ``w(s) = w/(1+tau s)`` [1].
W = 0.5

# -- published design results -----------------------------------------------------------------
#: Published proportional gain of the position PI ``G_pc = Kpp + Kpi/s`` [V/V] (eq. 31).
KPP = 11.7927
#: Published integral gain of the position PI [1/s] (eq. 31).
KPI = 300.7061
#: Published repeated pole of the reference model ``G_dr`` [rad/s] (eq. 10).
MU_DR = 77.7944
