"""Discrete 2-DOF position controller of Su & Liaw (2006): the mathematics of ``TwoDofController``.

Pure Python (no FMI imports, no numpy, no scipy).  Shipped inside the
controller FMU as the top-level module ``lpmsm_controller_model`` beside
``lpmsm_controller_filters`` (the runtime design functions) and
``lpmsm_controller_paper_values`` (this FMU's copy of
``fmus/lpmsm_paper_values.py``); importable in the project as
``lpmsm.fmus.controller.lpmsm_controller_model``.

The loop (SI inside, the paper's volt scaling only at the sensors)::

    x_ref = G_dr(x_cmd)                                  [m]     eq. (7)
    e_V   = Kx (x_ref - x)                               [V]
    v*_V  = G_pc(e_V) + G_fc(Kx x_cmd)                   [V]     eq. (11), G_pc = Kpp + Kpi/s
    iq_c  = Kvp (v*_V - Kx Kv v)                         [A]     P velocity controller, eq. (5)

with ``G_dr(s) = mu_dr^2/(s + mu_dr)^2`` and ``G_fc(s) = (k2 s^2 + k1 s) G_dr(s)``
(weights from :func:`lpmsm_controller_filters.ffc_derivative_weights`).  Every filter is
the Tustin transform at the sample period ``Ts``.

Feedforward with online weights (eq. 36-37)
-------------------------------------------
``G_dr``, ``s G_dr`` and ``s^2 G_dr`` have the same denominator
``(s + mu_dr)^2``, so their Tustin transforms share the denominator
polynomial in ``z`` as well.  The three filters are therefore realized in
direct form II with **one** shared state ``(w_k, w_{k-1}, w_{k-2})`` that is
driven by ``x_cmd`` alone:

.. math:: w_k = x_{cmd,k} - a_1 w_{k-1} - a_2 w_{k-2}, \\qquad
          y^{(i)}_k = b^{(i)}_0 w_k + b^{(i)}_1 w_{k-1} + b^{(i)}_2 w_{k-2}

``x_ref`` uses the numerator of ``G_dr``; the feedforward is
``Kx (k2 y^(2) + k1 y^(1))``.  Tustin is linear in the transfer function for a
fixed denominator, so this output is *exactly* the Tustin filter of
``G_fc`` with the current weights, as if those weights had been in place since
the start.  Changing ``M_eq, D_eq`` online (adapted FFC) therefore never leaves
a filter state inconsistent: the state does not depend on the weights, and the
output moves only by ``Kx (dk2 y^(2) + dk1 y^(1))``, the change of the transfer
function itself.  (Recomputing the coefficients of a single transposed-form
biquad and keeping its state would instead add a spurious transient.)

Timing
------
:meth:`TwoDofController.step` takes the inputs sampled at the start of a step
and returns that sample's outputs; the FMU holds them over the step.  All
filters start at rest (all inputs before the first sample zero), as
``scipy.signal.lfilter`` with zero initial conditions does, so an ``x_cmd``
start value other than zero acts as a step at the start time.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

try:  # inside the project package
    from . import lpmsm_controller_filters as design
    from .. import lpmsm_paper_values as paper
except ImportError:  # inside the FMU: shipped as top-level modules next to this one
    import lpmsm_controller_filters as design
    import lpmsm_controller_paper_values as paper

__all__ = ["DEFAULT_KVP", "DEFAULT_MU_DR", "DEFAULT_KPP", "DEFAULT_KPI", "ControllerParams",
           "ControllerFilters", "TwoDofController"]

#: Paper design specs: velocity-loop pole mu_v = 10/t_rc with t_rc = 0.05 s (eq. 5, 10).
DEFAULT_KVP: float = design.velocity_gain(design.PlantEstimate(), paper.VELOCITY_RATIO / paper.T_RC)  # 2.407 A/V
DEFAULT_MU_DR: float = design.reference_pole(paper.T_RC)  # 77.7944 rad/s
#: Published position PI gains, eq. (31).
DEFAULT_KPP: float = paper.KPP
DEFAULT_KPI: float = paper.KPI


def _positive(name: str, value: float, problems: list[str]) -> None:
    if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0.0):
        problems.append(f"{name}={value!r} must be a positive finite number")


@dataclass(frozen=True, slots=True, kw_only=True)
class ControllerParams:
    """Parameters of the discrete 2-DOF controller (defaults: the paper's design).

    Parameters
    ----------
    Kvp : float
        P velocity gain in A/V (eq. 5); default from ``velocity_gain`` at mu_v = 200 rad/s.
    mu_dr : float
        Repeated pole of the reference model ``G_dr`` in rad/s (eq. 7, 10).
    Kpp : float
        Proportional gain of the position PI ``G_pc`` in V/V (eq. 31).
    Kpi : float
        Integral gain of the position PI ``G_pc`` in 1/s (eq. 31).
    M : float
        Nominal moving mass in kg used by the feedforward (eq. 11).
    D : float
        Nominal viscous damping in kg/s used by the feedforward (eq. 11).
    Kt : float
        Force constant in N/A.
    Kx : float
        Position sensing factor in V/m.
    Kv : float
        Velocity sensing factor (sensed velocity ``Kx Kv v`` volts), in s.
    Ts : float
        Sample period in s (the FMU's communication step).
    adapt_ffc : bool
        Use ``M_eq = M + (1-w) dM_hat`` and ``D_eq = D + (1-w) dD_hat`` in the
        feedforward (eq. 36-37) instead of ``M`` and ``D``.
    w : float
        Weight of the robust compensation ``w(s) = w/(1+tau s)`` (dimensionless,
        in [0, 1]); only used by the adapted feedforward.

    Raises
    ------
    ValueError
        Listing every parameter that is out of range.
    """

    Kvp: float = DEFAULT_KVP
    mu_dr: float = DEFAULT_MU_DR
    Kpp: float = DEFAULT_KPP
    Kpi: float = DEFAULT_KPI
    M: float = paper.M
    D: float = paper.D
    Kt: float = paper.KT
    Kx: float = paper.KX
    Kv: float = paper.KV
    Ts: float = paper.TS
    adapt_ffc: bool = False
    w: float = paper.W
    plant: design.PlantEstimate = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        problems: list[str] = []
        for name in ("Kvp", "mu_dr", "M", "Kt", "Kx", "Kv", "Ts"):
            _positive(name, getattr(self, name), problems)
        for name in ("Kpp", "Kpi", "D"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value >= 0.0):
                problems.append(f"{name}={value!r} must be a finite number >= 0")
        if not (isinstance(self.w, (int, float)) and 0.0 <= self.w <= 1.0):
            problems.append(f"w={self.w!r} must lie in [0, 1]")
        if problems:
            raise ValueError("invalid controller parameters: " + "; ".join(problems))
        object.__setattr__(self, "plant", design.PlantEstimate(
            M=float(self.M), D=float(self.D), Kt=float(self.Kt), Kx=float(self.Kx), Kv=float(self.Kv)))


@dataclass(frozen=True, slots=True, kw_only=True)
class ControllerFilters:
    """Tustin coefficients (ascending powers of z^-1) of the controller's filters.

    Attributes
    ----------
    a : tuple of float
        Common denominator ``(1, a1, a2)`` of ``G_dr``, ``s G_dr``, ``s^2 G_dr``.
    b_dr, b_s1, b_s2 : tuple of float
        Numerators of ``G_dr(s)`` (m/m), ``s G_dr(s)`` (1/s) and ``s^2 G_dr(s)`` (1/s^2).
    """

    a: tuple[float, float, float]
    b_dr: tuple[float, float, float]
    b_s1: tuple[float, float, float]
    b_s2: tuple[float, float, float]

    @classmethod
    def design(cls, mu_dr: float, Ts: float) -> "ControllerFilters":
        """Tustin-discretize ``G_dr``, ``s G_dr`` and ``s^2 G_dr`` (eq. 7) at period ``Ts``."""
        num_dr, den = design.reference_model_continuous(mu_dr)
        m2 = num_dr[0]
        b_dr, a = design.tustin(num_dr, den, Ts)
        b_s1, a1 = design.tustin([m2, 0.0], den, Ts)
        b_s2, a2 = design.tustin([m2, 0.0, 0.0], den, Ts)
        assert a == a1 == a2, "common Tustin denominator expected"
        return cls(a=tuple(a), b_dr=tuple(b_dr), b_s1=tuple(b_s1), b_s2=tuple(b_s2))


class TwoDofController:
    """State and per-sample update of the discrete 2-DOF controller.

    Parameters
    ----------
    params : ControllerParams
        Gains, plant estimates and sample period.
    """

    __slots__ = ("params", "filters", "_w1", "_w2", "_integral", "_e_prev", "_k2", "_k1", "_g", "_gKv",
                 "_half_Ts_Kpi", "_KxKv")

    def __init__(self, params: ControllerParams) -> None:
        self.params = params
        self.filters = ControllerFilters.design(params.mu_dr, params.Ts)
        self._w1 = 0.0        # shared direct-form-II state w_{k-1} of the G_dr family, m
        self._w2 = 0.0        # w_{k-2}, m
        self._integral = 0.0  # Tustin integral of Kpi e_V up to the previous sample, V
        self._e_prev = 0.0    # previous position error e_V, V
        self._constants(params)

    def _constants(self, params: ControllerParams) -> None:
        """Products of parameters that every sample uses, computed once (the same floats as inline)."""
        plant = params.plant
        self._k2, self._k1 = design.ffc_derivative_weights(plant, params.Kvp)
        self._g = params.Kvp * plant.Kt * plant.Kx        # Kvp Kt Kx, the denominator of eq. (11)'s weights
        self._gKv = self._g * plant.Kv                    # Kvp Kt Kx Kv (evaluated left to right: the same float)
        self._half_Ts_Kpi = 0.5 * params.Ts * params.Kpi  # Tustin integral gain Kpi Ts/2
        self._KxKv = params.Kx * params.Kv                # sensed velocity per m/s, V/(m/s)

    def retune(self, params: ControllerParams) -> None:
        """Switch to new tunable parameters, keeping every filter state.

        ``params`` must keep the ``mu_dr`` and ``Ts`` the filters were designed
        for: the FMU declares them fixed, and its slave layer refuses a change
        of a fixed parameter before it reaches the model.
        """
        self.params = params
        self._constants(params)

    def ffc_weights(self, dM_hat: float, dD_hat: float) -> tuple[float, float]:
        """Feedforward weights ``(k2, k1)`` in use for the given identified changes.

        With ``adapt_ffc`` the weights of eq. (11) are evaluated at
        ``M_eq = M + (1-w) dM_hat`` [kg], ``D_eq = D + (1-w) dD_hat`` [kg/s] (eq. 36-37).

        Raises
        ------
        ValueError
            If the adapted equivalent mass ``M_eq`` is not positive.
        """
        p = self.params
        if not p.adapt_ffc:
            return self._k2, self._k1
        c = 1.0 - p.w
        M_eq = p.M + c * dM_hat
        if not M_eq > 0.0:
            raise ValueError(f"adapted equivalent mass M_eq = M + (1-w) dM_hat = {M_eq!r} kg "
                             f"is not positive (dM_hat={dM_hat!r} kg)")
        # design.ffc_derivative_weights(p.plant, p.Kvp, M_eq, D_eq), with its products precomputed
        g = self._g
        return M_eq / g, (p.D + c * dD_hat + self._gKv) / g

    def step(self, x_cmd: float, x: float, v: float, dM_hat: float = 0.0,
             dD_hat: float = 0.0, *, commit: bool = True) -> tuple[float, float, float]:
        """Outputs of the sample whose inputs are given; advance the state when ``commit``.

        Parameters
        ----------
        x_cmd : float
            Position command in m.
        x, v : float
            Measured position in m and velocity in m/s.
        dM_hat, dD_hat : float
            Identified mass change in kg and damping change in kg/s (used with ``adapt_ffc``).
        commit : bool
            False computes the outputs without changing the state (a preview).

        Returns
        -------
        iq_c : float
            Current command in A: ``Kvp (v*_V - Kx Kv v)``.
        x_ref : float
            Reference-model output in m.
        e_x : float
            Tracking error ``x_ref - x`` in m.
        """
        p = self.params
        f = self.filters
        a = f.a
        w0 = x_cmd - a[1] * self._w1 - a[2] * self._w2
        w1, w2 = self._w1, self._w2
        b = f.b_dr
        x_ref = b[0] * w0 + b[1] * w1 + b[2] * w2
        b = f.b_s1
        y1 = b[0] * w0 + b[1] * w1 + b[2] * w2
        b = f.b_s2
        y2 = b[0] * w0 + b[1] * w1 + b[2] * w2
        k2, k1 = self.ffc_weights(dM_hat, dD_hat)
        v_ff = p.Kx * (k2 * y2 + k1 * y1)
        e_x = x_ref - x
        e_v = p.Kx * e_x
        integral = self._integral + self._half_Ts_Kpi * (e_v + self._e_prev)
        v_star = v_ff + p.Kpp * e_v + integral
        iq_c = p.Kvp * (v_star - self._KxKv * v)
        if commit:
            self._w2 = w1
            self._w1 = w0
            self._integral = integral
            self._e_prev = e_v
        return iq_c, x_ref, e_x
