"""Two-mass LPMSM plant: the motor's mover and a load coupled by a spring, the pure mathematics of its FMU.

Numpy only (no scipy, no FMI imports).  Shipped inside the ``LpmsmTwoMassPlant`` FMU as the
top-level module ``lpmsm_two_mass_model``; the rigid plant's model
(``fmus/plant/lpmsm_plant_model.py``) ships beside it as ``lpmsm_two_mass_rigid_model`` and
the paper's values as ``lpmsm_two_mass_rigid_paper_values`` (names unique to this FMU, see
``FmuSource.shared`` in :mod:`lpmsm.fmus.build`).  The project imports this module as
``lpmsm.fmus.two_mass.lpmsm_two_mass_model``.

What is reused from the rigid plant, not written again: the drive's parameters
(:class:`PlantParameters`: total mass ``M``, ``D``, ``Kt``, the q-axis circuit ``R``, ``L``,
``Ke``, the inverter's PI ``Kp``, ``Ki``, ``u_max``, ``i_max``, ``f_ci``), the Tustin PI
current controller sampled at every tick (:func:`pi_sample`, the same function the rigid
plant calls), the matrix exponential, and the encoder and noise model
(:func:`measured_outputs`).  What is new is the mechanics.

Model (SI units)
----------------
The total mass ``M`` is split into the motor's mover ``m1 = (1 - load_fraction) M`` and a
load ``m2 = load_fraction M``, coupled by a spring ``k`` with damping ``c``; the force acts
on the motor, the paper's viscous damping ``D`` on the motor (its guides), the load force
on the load:

.. math::

    m_1 \\dot v_1 &= K_t i_q - D v_1 - k (x_1 - x_2) - c (v_1 - v_2) \\\\
    m_2 \\dot v_2 &= k (x_1 - x_2) + c (v_1 - v_2) - f_L \\\\
    L \\dot i_q &= u - R i_q - K_e v_1

With a rigid coupling (``k -> inf``) this is the rigid plant's eq. (1) with mass ``M``.
The free, undamped coupling oscillates at

.. math:: \\omega_r = \\sqrt{k (m_1 + m_2) / (m_1 m_2)}

(256.8 rad/s, 40.9 Hz, for the defaults at ``M = 3 x 4.55 kg``), with damping ratio
``zeta = c / (2 mu omega_r)``, ``mu = m1 m2 / (m1 + m2)`` (``D = 0``).

The five states ``z = [x1, v1, x2, v2, iq]`` are propagated exactly over each 1/f_ci tick with
the held inverter voltage (zero-order hold from the matrix exponential, as in the rigid plant);
with ``ideal_current_loop`` the current is the limited command and the four mechanical states
are propagated with the held force.  Only whole ticks are taken: a communication step must be
a whole number of 1/f_ci (the FMU declares the rule in its model description).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from itertools import repeat

import numpy as np

try:  # inside the project package
    from ..plant import lpmsm_plant_model as rigid
except ImportError:  # inside the FMU: fmus/plant/lpmsm_plant_model.py, shipped under this FMU's own name
    import lpmsm_two_mass_rigid_model as rigid

__all__ = [
    "PlantParameterError",
    "PlantParameters",
    "TwoMassParameters",
    "TwoMassDiscretization",
    "TwoMassState",
    "SPRING_K",
    "COUPLING_C",
    "LOAD_FRACTION",
    "resonance",
    "discretize",
    "step_ticks",
    "measured_outputs",
    "spring_force",
]

PlantParameterError = rigid.PlantParameterError
PlantParameters = rigid.PlantParameters
measured_outputs = rigid.measured_outputs

#: Default spring stiffness [N/m].
SPRING_K = 2e5
#: Default damping of the coupling [N s/m]: damping ratio 0.19 of the resonance at M = 3 x 4.55 kg (0.33 at
#: 4.55 kg), the least round value that keeps every shipped scenario stable with the 2 ms dead time (78, ratio
#: 0.05, leaves those in a limit cycle at the current limit; docs/fmus.md).
COUPLING_C = 300.0
#: Default share of the total mass on the spring [1]: at M = 3 x 4.55 kg the motor's 4.55 kg mover
#: carries the 9.1 kg added mass of Fig. 7 through the spring.
LOAD_FRACTION = 2.0 / 3.0


@dataclass(frozen=True, slots=True, kw_only=True)
class TwoMassParameters:
    """Parameters of the two-mass plant.

    Parameters
    ----------
    drive : PlantParameters
        The rigid plant's parameters; ``drive.M`` is the total mass ``m1 + m2`` [kg],
        ``drive.D`` the viscous damping of the motor [kg/s].
    load_fraction : float
        ``m2 / M`` [1], in (0, 1).
    k : float
        Spring stiffness [N/m], > 0.
    c : float
        Damping of the coupling [N s/m], >= 0.
    """

    drive: PlantParameters = field(default_factory=PlantParameters)
    load_fraction: float = LOAD_FRACTION
    k: float = SPRING_K
    c: float = COUPLING_C

    @property
    def f_ci(self) -> int:
        """Current-controller rate [Hz] (the drive's)."""
        return self.drive.f_ci

    @property
    def m_motor(self) -> float:
        """Motor mass ``m1`` [kg]."""
        return (1.0 - self.load_fraction) * self.drive.M

    @property
    def m_load(self) -> float:
        """Load mass ``m2`` [kg]."""
        return self.load_fraction * self.drive.M

    def problems(self) -> list[str]:
        """Every invalid parameter, each as ``name=value (expected ...)``."""
        out = self.drive.problems()
        f = self.load_fraction
        if not (math.isfinite(f) and 0.0 < f < 1.0):
            out.append(f"load_fraction={f!r} (expected 0 < load_fraction < 1)")
        if not (math.isfinite(self.k) and self.k > 0.0):
            out.append(f"k={self.k!r} (expected a finite number > 0 N/m)")
        if not (math.isfinite(self.c) and self.c >= 0.0):
            out.append(f"c={self.c!r} (expected a finite number >= 0 N s/m)")
        return out

    def check(self) -> None:
        """Raise :class:`PlantParameterError` naming every invalid parameter."""
        bad = self.problems()
        if bad:
            raise PlantParameterError("invalid plant parameters: " + "; ".join(bad))


def resonance(p: TwoMassParameters) -> tuple[float, float]:
    """Undamped resonance ``omega_r = sqrt(k M / (m1 m2))`` [rad/s] and its damping ratio ``c / (2 mu omega_r)``."""
    mu = p.m_motor * p.m_load / p.drive.M
    w = math.sqrt(p.k / mu)
    return w, p.c / (2.0 * mu * w)


@dataclass(frozen=True, slots=True, kw_only=True)
class TwoMassDiscretization:
    """Exact zero-order-hold matrices over one tick, as floats.

    ``phi`` is row-major 5x5 over ``[x1, v1, x2, v2, iq]`` (ideal loop: 4x4 over the
    mechanical states), ``gam`` row-major 5x2 (4x2) for the inputs ``[u, f_L]`` (ideal loop:
    ``[Kt iq, f_L]``).  ``current_loop`` is the rigid plant's discretization of the same
    drive, whose Tustin gains :func:`pi_sample` uses.
    """

    params: TwoMassParameters
    T: float
    n: int
    phi: tuple[float, ...]
    gam: tuple[float, ...]
    current_loop: rigid.Discretization


def _system(p: TwoMassParameters) -> tuple[np.ndarray, np.ndarray]:
    """Continuous (A, B) of the equations in the module docstring (ideal loop: the mechanics with force input)."""
    d = p.drive
    m1, m2, k, c = p.m_motor, p.m_load, p.k, p.c
    mech = np.array([[0.0, 1.0, 0.0, 0.0],
                     [-k / m1, -(d.D + c) / m1, k / m1, c / m1],
                     [0.0, 0.0, 0.0, 1.0],
                     [k / m2, c / m2, -k / m2, -c / m2]])
    if d.ideal_current_loop:
        B = np.array([[0.0, 0.0], [1.0 / m1, 0.0], [0.0, 0.0], [0.0, -1.0 / m2]])
        return mech, B
    A = np.zeros((5, 5))
    A[:4, :4] = mech
    A[1, 4] = d.Kt / m1
    A[4, 1] = -d.Ke / d.L
    A[4, 4] = -d.R / d.L
    B = np.array([[0.0, 0.0], [0.0, 0.0], [0.0, 0.0], [0.0, -1.0 / m2], [1.0 / d.L, 0.0]])
    return A, B


def discretize(p: TwoMassParameters) -> TwoMassDiscretization:
    """Check ``p`` and compute the per-tick matrices (the current loop's from the rigid plant's :func:`discretize`)."""
    p.check()
    T = 1.0 / p.drive.f_ci
    A, B = _system(p)
    n, m = B.shape
    aug = np.zeros((n + m, n + m))
    aug[:n, :n], aug[:n, n:] = A, B
    E = rigid.expm(aug * T)
    return TwoMassDiscretization(params=p, T=T, n=n,
                                 phi=tuple(float(c) for c in E[:n, :n].ravel()),
                                 gam=tuple(float(c) for c in E[:n, n:].ravel()),
                                 current_loop=rigid.discretize(p.drive))


class TwoMassState:
    """Mutable plant state.

    Attributes
    ----------
    x, v : float
        Motor position [m] and velocity [m/s] (the encoder is on the motor).
    x_load, v_load : float
        Load position [m] and velocity [m/s].
    i, w, u : float
        q-axis current [A], PI integrator [V], held inverter voltage [V] (as in the rigid plant).
    tick : int
        Whole ticks since the start.
    frac : float
        Always 0: only whole ticks are taken (kept for :func:`measured_outputs` and the FMU's clock).
    """

    __slots__ = ("x", "v", "x_load", "v_load", "i", "w", "u", "tick", "frac")

    def __init__(self) -> None:
        self.x = self.v = self.x_load = self.v_load = 0.0
        self.i = self.w = self.u = 0.0
        self.tick = 0
        self.frac = 0.0


def step_ticks(s: TwoMassState, d: TwoMassDiscretization, iq_ref: float, f_load: float, n: int) -> None:
    """Advance ``s`` by ``n`` whole ticks with the current command ``iq_ref`` [A] and load force ``f_load`` [N] held.

    At each tick the inverter's PI samples (:func:`pi_sample` of the rigid plant: ``e_k =
    sat(iq_ref) - iq(t_k)``, ``u_k = sat_umax(w_k + (Kp + Ki T/2) e_k)``), then
    ``z_(k+1) = Phi z_k + Gamma [u_k, f_L]``.
    """
    p = d.params.drive
    ic = min(max(iq_ref, -p.i_max), p.i_max)
    ph, g = d.phi, d.gam
    x1, v1, x2, v2 = s.x, s.v, s.x_load, s.v_load
    if p.ideal_current_loop:
        fe = p.Kt * ic
        c0, c1, c2, c3 = (g[2 * r] * fe + g[2 * r + 1] * f_load for r in range(4))
        (a00, a01, a02, a03, a10, a11, a12, a13,
         a20, a21, a22, a23, a30, a31, a32, a33) = ph
        for _ in repeat(None, n):
            x1, v1, x2, v2 = (a00 * x1 + a01 * v1 + a02 * x2 + a03 * v2 + c0,
                              a10 * x1 + a11 * v1 + a12 * x2 + a13 * v2 + c1,
                              a20 * x1 + a21 * v1 + a22 * x2 + a23 * v2 + c2,
                              a30 * x1 + a31 * v1 + a32 * x2 + a33 * v2 + c3)
        s.i = ic
    else:
        pi, cl = rigid.pi_sample, d.current_loop
        (a00, a01, a02, a03, a04, a10, a11, a12, a13, a14, a20, a21, a22, a23, a24,
         a30, a31, a32, a33, a34, a40, a41, a42, a43, a44) = ph
        gu0, gu1, gu2, gu3, gu4 = g[0::2]
        l0, l1, l2, l3, l4 = (gl * f_load for gl in g[1::2])
        i = s.i
        for _ in repeat(None, n):
            s.i = i
            pi(s, cl, ic)   # the inverter's current controller at t_k: sets the held voltage s.u
            u = s.u
            x1, v1, x2, v2, i = (a00 * x1 + a01 * v1 + a02 * x2 + a03 * v2 + a04 * i + gu0 * u + l0,
                                 a10 * x1 + a11 * v1 + a12 * x2 + a13 * v2 + a14 * i + gu1 * u + l1,
                                 a20 * x1 + a21 * v1 + a22 * x2 + a23 * v2 + a24 * i + gu2 * u + l2,
                                 a30 * x1 + a31 * v1 + a32 * x2 + a33 * v2 + a34 * i + gu3 * u + l3,
                                 a40 * x1 + a41 * v1 + a42 * x2 + a43 * v2 + a44 * i + gu4 * u + l4)
        s.i = i
    s.x, s.v, s.x_load, s.v_load = x1, v1, x2, v2
    s.tick += n


def spring_force(s: TwoMassState, p: TwoMassParameters) -> float:
    """Force the coupling transmits to the load, ``k (x1 - x2) + c (v1 - v2)`` [N]."""
    return p.k * (s.x - s.x_load) + p.c * (s.v - s.v_load)
