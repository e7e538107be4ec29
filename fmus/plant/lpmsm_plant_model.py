"""LPMSM plant with its inverter current loop: the pure mathematics of the plant FMU.

Numpy only (no scipy, no FMI imports).  Shipped inside the ``LpmsmPlant`` FMU as the
top-level module ``lpmsm_plant_model`` (a name unique to this FMU, since FMUs
share the host interpreter's ``sys.modules``), beside ``lpmsm_plant_paper_values``
(this FMU's copy of ``fmus/lpmsm_paper_values.py``, the paper's M, D, Kt and
current limit); the project imports it as ``lpmsm.fmus.plant.lpmsm_plant_model``.

Model (SI units)
----------------
Mechanics, paper eq. (1), with the load force positive against the motion:

.. math:: M \\dot v = K_t i_q - D v - f_L, \\qquad \\dot x = v

q-axis electrical circuit driven by the inverter voltage ``u`` (the paper gives no
electrical data; the defaults are chosen in :class:`PlantParameters`):

.. math:: L \\dot i_q = u - R i_q - K_e v

Inverter current controller, the paper's ``G_ci(s) = K_p + K_i/s`` (10 + 21276.6/s),
sampled at ``f_ci`` = 30 kHz and discretized by the bilinear (Tustin) transform as
the paper does for all its controllers:

.. math::
    e_k = \\mathrm{sat}_{I_{max}}(i_q^*) - i_q(t_k), \\quad
    u_k = \\mathrm{sat}_{U_{max}}\\big(w_k + (K_p + K_i T/2) e_k\\big), \\quad
    w_{k+1} = w_k + K_i T e_k

(``w`` is held while ``u`` is saturated and ``e`` pushes further into saturation:
clamping anti-windup).  ``u_k`` is held over ``[t_k, t_{k+1})`` and the linear
3-state system ``z = [x, v, i_q]`` is propagated exactly over that interval by its
zero-order-hold discretization ``z_{k+1} = Phi z_k + Gamma [u_k, f_L]`` computed
with the matrix exponential.  The only integration error is floating-point
rounding (about 1e-15 relative).

With ``ideal_current_loop`` the current follows the limited command instantly
(``i_q = sat(i_q^*)``) and only the 2-state mechanics is propagated, again exactly.

Time is an integer count of current-controller ticks ``T = 1/f_ci`` plus a
fraction of a tick: the 30 kHz sampler stays tied to absolute time for any
communication step.  A step that ends between two ticks is integrated exactly
over the partial interval with the held ``u`` (matrix exponential of the partial
length), so any step size gives the same trajectory at common instants.
"""
from __future__ import annotations

import math
import random
from dataclasses import dataclass
from itertools import repeat

import numpy as np

try:  # inside the project package
    from .. import lpmsm_paper_values as paper
except ImportError:  # inside an FMU: fmus/lpmsm_paper_values.py, shipped under a name of that FMU's own:
    # this module shipped as <prefix>_model finds it as <prefix>_paper_values (lpmsm_plant_paper_values in
    # LpmsmPlant; the two-mass plant ships this module as lpmsm_two_mass_rigid_model, see fmus/build.py)
    import importlib

    paper = importlib.import_module(__name__.removesuffix("_model") + "_paper_values")

__all__ = [
    "PlantParameterError",
    "PlantParameters",
    "Discretization",
    "PlantState",
    "discretize",
    "expm",
    "zoh",
    "step_ticks",
    "advance",
    "split_step",
    "partial_zoh",
    "ticks_in",
    "measured_outputs",
    "pi_sample",
    "TICK_SNAP",
]

#: Two tick counts closer than this (in ticks) are taken as equal.
TICK_SNAP = 1e-6


class PlantParameterError(ValueError):
    """A plant parameter or input is outside its valid range."""


@dataclass(frozen=True, slots=True, kw_only=True)
class PlantParameters:
    """Physical and inverter parameters of the plant.

    Parameters
    ----------
    M : float
        Moving mass in kg (paper: 4.55 kg).
    D : float
        Viscous damping in kg/s (paper: 56.875 kg/s).
    Kt : float
        Force constant in N/A (paper: 35.44 N/A).
    R : float
        q-axis winding resistance in ohm.  Default ``L * Ki / Kp`` = 4.2553 ohm:
        the paper's PI zero ``Ki/Kp = 2127.66 rad/s`` (time constant 0.47 ms)
        then cancels the electrical pole ``R/L``, which is how such a PI is tuned.
    L : float
        q-axis inductance in H.  Default 2 mH, giving a current-loop bandwidth
        ``Kp/L = 5000 rad/s`` (about 800 Hz) for the continuous loop.
    Ke : float
        Back-EMF constant in V/(m/s).  Default ``2/3 Kt`` = 23.627 V/(m/s): the
        amplitude-invariant dq frame, in which ``i_q`` is the phase-current peak
        (the inverter's 7.5 A is a peak value) and ``F = 3/2 Ke i_q``.
    Kp : float
        Proportional gain of ``G_ci`` in V/A (paper: 10).
    Ki : float
        Integral gain of ``G_ci`` in V/(A s) (paper: 21276.6).
    u_max : float
        q-axis voltage limit in V.  Default 150 V, the linear SVPWM range
        ``V_dc/sqrt(3)`` of an assumed 260 V DC link; a 7.5 A command step needs
        77.7 V, so the loop never saturates in the paper's operating range.
    i_max : float
        Current-command limit in A (inverter peak rating 7.5 A).
    f_ci : int
        Current-controller sample rate in Hz (paper: 30 kHz).
    ideal_current_loop : bool
        If true, ``i_q`` equals the limited command at once (no electrical model).
    """

    M: float = paper.M
    D: float = paper.D
    Kt: float = paper.KT
    R: float = 4.25532
    L: float = 2e-3
    Ke: float = 2.0 / 3.0 * paper.KT
    Kp: float = 10.0
    Ki: float = 21276.6
    u_max: float = 150.0
    i_max: float = paper.I_MAX
    f_ci: int = 30000
    ideal_current_loop: bool = False

    def problems(self) -> list[str]:
        """Every invalid parameter, each as ``name=value (expected ...)``."""
        out = []
        positive = ("M", "Kt", "L", "Kp", "u_max", "i_max")
        non_negative = ("D", "R", "Ke", "Ki")
        for name in positive + non_negative:
            value = getattr(self, name)
            if not math.isfinite(value):
                out.append(f"{name}={value!r} (expected a finite number)")
            elif name in positive and value <= 0.0:
                out.append(f"{name}={value!r} (expected > 0)")
            elif value < 0.0:
                out.append(f"{name}={value!r} (expected >= 0)")
        if int(self.f_ci) != self.f_ci or self.f_ci <= 0:
            out.append(f"f_ci={self.f_ci!r} (expected a positive integer in Hz)")
        return out

    def check(self) -> None:
        """Raise :class:`PlantParameterError` naming every invalid parameter."""
        bad = self.problems()
        if bad:
            raise PlantParameterError("invalid plant parameters: " + "; ".join(bad))


@dataclass(frozen=True, slots=True, kw_only=True)
class Discretization:
    """Exact zero-order-hold matrices over one current-controller tick, as floats.

    ``phi`` is row-major 3x3 (``[x, v, i]``; 2x2 in the ideal-loop mode, padded),
    ``gam`` is row-major 3x2 for the inputs ``[u, f_L]`` (ideal mode: inputs
    ``[F_net]`` in column 0, ``F_net = Kt i - f_L``).  Plain floats: per-tick
    arithmetic on a 3-state system is faster in Python scalars than in numpy.
    """

    params: PlantParameters
    T: float
    phi: tuple[float, ...]
    gam: tuple[float, ...]
    kp_tustin: float
    ki_T: float


def _system(p: PlantParameters) -> tuple[np.ndarray, np.ndarray]:
    """Continuous (A, B) of eq. (1) plus the q-axis circuit, or of eq. (1) alone."""
    a, b = p.D / p.M, 1.0 / p.M
    if p.ideal_current_loop:
        A = np.array([[0.0, 1.0], [0.0, -a]])
        B = np.array([[0.0], [b]])
    else:
        A = np.array([[0.0, 1.0, 0.0],
                      [0.0, -a, p.Kt * b],
                      [0.0, -p.Ke / p.L, -p.R / p.L]])
        B = np.array([[0.0, 0.0], [0.0, -b], [1.0 / p.L, 0.0]])
    return A, B


def expm(a: np.ndarray) -> np.ndarray:
    """Matrix exponential by scaling and squaring of a Taylor series (numpy only).

    ``a`` is scaled by ``2**-s`` until its infinity norm is at most 1/4; the
    Taylor series is then summed to 20 terms (truncation below 1e-30 relative)
    and squared ``s`` times.  The plant needs no scipy: scipy's Fortran runtime
    aborts some non-Python hosts at exit after the embedded interpreter ends.
    """
    norm = float(np.max(np.sum(np.abs(a), axis=1))) if a.size else 0.0
    if not math.isfinite(norm):
        raise PlantParameterError("matrix exponential of a non-finite matrix")
    s = max(0, math.ceil(math.log2(norm / 0.25))) if norm > 0.25 else 0
    a = a / 2.0 ** s
    result = np.eye(a.shape[0])
    term = np.eye(a.shape[0])
    for k in range(1, 21):
        term = term @ a / k
        result = result + term
    for _ in range(s):
        result = result @ result
    return result


def zoh(p: PlantParameters, dt: float) -> tuple[tuple[float, ...], tuple[float, ...]]:
    """Exact ZOH matrices over ``dt`` seconds, padded to 3x3 and 3x2 row-major floats.

    .. math:: \\exp\\left(\\begin{bmatrix} A & B \\\\ 0 & 0 \\end{bmatrix} dt\\right)
              = \\begin{bmatrix} \\Phi & \\Gamma \\\\ 0 & I \\end{bmatrix}
    """
    A, B = _system(p)
    n, m = B.shape
    aug = np.zeros((n + m, n + m))
    aug[:n, :n], aug[:n, n:] = A, B
    E = expm(aug * dt)
    phi = np.zeros((3, 3))
    gam = np.zeros((3, 2))
    phi[:n, :n], gam[:n, :m] = E[:n, :n], E[:n, n:]
    return tuple(float(c) for c in phi.ravel()), tuple(float(c) for c in gam.ravel())


def discretize(p: PlantParameters) -> Discretization:
    """Check ``p`` and precompute the per-tick matrices and the Tustin PI gains."""
    p.check()
    T = 1.0 / p.f_ci
    phi, gam = zoh(p, T)
    return Discretization(params=p, T=T, phi=phi, gam=gam,
                          kp_tustin=p.Kp + p.Ki * T / 2.0, ki_T=p.Ki * T)


class PlantState:
    """Mutable plant state.

    Attributes
    ----------
    x, v, i : float
        Position [m], velocity [m/s], q-axis current [A].
    w : float
        Integrator state of the Tustin PI [V].
    u : float
        Inverter voltage held since the last tick [V].
    tick : int
        Number of whole current-controller ticks since the start.
    frac : float
        Fraction of the current tick already elapsed, in [0, 1).
    """

    __slots__ = ("x", "v", "i", "w", "u", "tick", "frac")

    def __init__(self) -> None:
        self.x = self.v = self.i = self.w = self.u = 0.0
        self.tick = 0
        self.frac = 0.0


def ticks_in(step_size: float, f_ci: int) -> float:
    """Length of a communication step in current-controller ticks, snapped to an integer when within :data:`TICK_SNAP`."""
    n = step_size * f_ci
    r = round(n)
    return float(r) if abs(n - r) < TICK_SNAP else n


def pi_sample(s: PlantState, d: Discretization, ic: float) -> None:
    """Tustin PI sample at a tick: set the held voltage ``u`` and update ``w`` (clamping anti-windup).

    Duck-typed: ``s`` needs ``i``, ``w``, ``u`` and ``d`` needs ``kp_tustin``, ``ki_T``,
    ``params.u_max``, so the two-mass plant (``lpmsm_two_mass_model``) runs the same
    current loop on its own state.
    """
    e = ic - s.i
    u = s.w + d.kp_tustin * e
    umax = d.params.u_max
    if u > umax:
        u, integrate = umax, e < 0.0
    elif u < -umax:
        u, integrate = -umax, e > 0.0
    else:
        integrate = True
    if integrate:
        s.w += d.ki_T * e
    s.u = u


def step_ticks(s: PlantState, d: Discretization, iq_ref: float, f_load: float, n: int) -> None:
    """Advance ``s`` by ``n`` whole ticks starting on a tick boundary (the fast path).

    Parameters
    ----------
    s : PlantState
        State on a tick boundary (``s.frac == 0``); updated in place.
    d : Discretization
        Per-tick matrices.
    iq_ref : float
        Current command in A, held over the ``n`` ticks (limited to ``i_max``).
    f_load : float
        Load force in N, held (positive opposes motion, eq. 1).
    n : int
        Number of 1/f_ci ticks.
    """
    p = d.params
    ic = min(max(iq_ref, -p.i_max), p.i_max)
    _, p01, p02, _, p11, p12, _, p21, p22 = d.phi   # phi's first column is [1, 0, 0]: x does not feed back
    g00, g01, g10, g11, g20, g21 = d.gam
    x, v, i = s.x, s.v, s.i
    # The products of held inputs with Gamma are the same at every tick: computed once, they are
    # the same floats, added in the same order, so the result is bit-identical to the plain loop.
    if p.ideal_current_loop:
        fn = p.Kt * ic - f_load
        gx, gv = g00 * fn, g10 * fn          # Gamma [F_net]
        for _ in repeat(None, n):
            x, v = x + p01 * v + gx, p11 * v + gv
        i = ic
    else:
        w, u = s.w, s.u
        kp, kiT, umax = d.kp_tustin, d.ki_T, p.u_max
        umin = -umax
        lx, lv, li = g01 * f_load, g11 * f_load, g21 * f_load   # Gamma[:, 1] f_L
        for _ in repeat(None, n):
            e = ic - i                        # e_k = sat(iq*) - iq(t_k)
            u = w + kp * e                    # u_k = w_k + (Kp + Ki T/2) e_k, then sat_umax
            if u > umax:
                u = umax
                if e < 0.0:                   # clamping anti-windup: integrate only out of saturation
                    w += kiT * e
            elif u < umin:
                u = umin
                if e > 0.0:
                    w += kiT * e
            else:
                w += kiT * e                  # w_(k+1) = w_k + Ki T e_k
            # z_(k+1) = Phi z_k + Gamma [u_k, f_L]
            x, v, i = (x + p01 * v + p02 * i + g00 * u + lx,
                       p11 * v + p12 * i + g10 * u + lv,
                       p21 * v + p22 * i + g20 * u + li)
        s.w, s.u = w, u
    s.x, s.v, s.i = x, v, i
    s.tick += n


class _PartialCache:
    """Matrices for partial ticks, keyed by the fraction; bounded in size."""

    def __init__(self, size: int = 64) -> None:
        self.size = size
        self.table: dict[tuple[PlantParameters, float], tuple] = {}

    def get(self, p: PlantParameters, dt: float) -> tuple:
        key = (p, dt)
        hit = self.table.get(key)
        if hit is None:
            if len(self.table) >= self.size:
                self.table.clear()
            hit = self.table[key] = zoh(p, dt)
        return hit


_PARTIAL = _PartialCache()


def partial_zoh(p: PlantParameters, dt: float) -> tuple:
    """:func:`zoh` over ``dt`` seconds, from a small cache keyed by ``(p, dt)`` (partial ticks recur)."""
    return _PARTIAL.get(p, dt)


def _propagate(s: PlantState, d: Discretization, frac_len: float, ic: float, f_load: float) -> None:
    """Propagate over ``frac_len`` of a tick with the held input (exact, matrix exponential)."""
    p = d.params
    phi, gam = partial_zoh(p, frac_len * d.T)
    x, v, i = s.x, s.v, s.i
    if p.ideal_current_loop:
        fn = p.Kt * ic - f_load
        s.x, s.v = x + phi[1] * v + gam[0] * fn, phi[4] * v + gam[2] * fn
        s.i = ic
    else:
        u = s.u
        s.x = x + phi[1] * v + phi[2] * i + gam[0] * u + gam[1] * f_load
        s.v = phi[4] * v + phi[5] * i + gam[2] * u + gam[3] * f_load
        s.i = phi[7] * v + phi[8] * i + gam[4] * u + gam[5] * f_load


def advance(s: PlantState, d: Discretization, iq_ref: float, f_load: float, ticks: float) -> None:
    """Advance ``s`` by ``ticks`` current-controller ticks (any positive real number).

    Whole ticks from a tick boundary take :func:`step_ticks`; otherwise the step is
    split at the absolute tick instants: the PI samples at each tick it reaches,
    and the pieces before the first and after the last tick are integrated
    exactly with the held voltage.  Holding ``iq_ref`` and ``f_load`` over the
    step, the result at any instant does not depend on how time was split.

    Raises
    ------
    PlantParameterError
        If ``iq_ref``, ``f_load`` or ``ticks`` is not finite, or ``ticks <= 0``.
    """
    if not (math.isfinite(iq_ref) and math.isfinite(f_load)):
        raise PlantParameterError(f"non-finite input: iq_ref={iq_ref!r} A, f_load={f_load!r} N")
    if not (math.isfinite(ticks) and ticks > 0.0):
        raise PlantParameterError(f"communication step of {ticks!r} ticks (expected > 0)")
    p = d.params
    n = int(ticks)
    if s.frac == 0.0 and ticks == n:
        step_ticks(s, d, iq_ref, f_load, n)
        return
    ic = min(max(iq_ref, -p.i_max), p.i_max)
    for whole, seg in split_step(s, ticks):
        if whole:
            step_ticks(s, d, iq_ref, f_load, whole)
            continue
        if s.frac == 0.0 and not p.ideal_current_loop:
            pi_sample(s, d, ic)
        _propagate(s, d, seg, ic, f_load)


def split_step(s, ticks: float):
    """Split a step of ``ticks`` ticks at the absolute tick instants, advancing ``s.tick`` and ``s.frac``.

    Yields ``(n, 0.0)`` for a run of ``n`` whole ticks from a tick instant (the caller
    advances the state and ``s.tick`` by ``n``) and ``(0, seg)`` for a piece of ``seg``
    of a tick (the caller propagates over it from ``s.frac``; this generator then moves
    ``s.frac`` on, and ``s.tick`` when the piece ends on a tick).  Duck-typed on ``s``
    (``tick``, ``frac``), so the dq plant splits its steps the same way.
    """
    remaining = ticks
    while remaining > TICK_SNAP:
        if s.frac == 0.0:
            whole = int(remaining + TICK_SNAP)
            if whole >= 1:
                yield whole, 0.0
                remaining -= whole
                continue
        seg = min(1.0 - s.frac, remaining)
        yield 0, seg
        s.frac += seg
        remaining -= seg
        if s.frac > 1.0 - TICK_SNAP:
            s.frac = 0.0
            s.tick += 1
    if remaining < -TICK_SNAP:  # pragma: no cover - guarded by the loop
        raise PlantParameterError(f"internal tick bookkeeping error ({remaining!r})")


def measured_outputs(s: PlantState, *, quantize: bool, resolution: float,
                     sigma_x: float, sigma_v: float, seed: int) -> tuple[float, float]:
    """Encoder position and sensed velocity at the state's instant.

    Gaussian measurement noise (standard deviations ``sigma_x`` [m], ``sigma_v``
    [m/s]) is drawn from a generator keyed by ``(seed, tick, fraction)``, so the
    noise at an instant does not depend on the communication step.  The position
    (with its noise) is then rounded to the nearest multiple of ``resolution``
    [m] when ``quantize`` is on (an encoder of 1 um per count).
    """
    x, v = s.x, s.v
    if sigma_x > 0.0 or sigma_v > 0.0:
        key = ((int(seed) & 0xFFFF_FFFF) << 80) | (s.tick << 24) | int(round(s.frac * (1 << 24)))
        rng = random.Random(key)
        x += sigma_x * rng.gauss(0.0, 1.0)
        v += sigma_v * rng.gauss(0.0, 1.0)
    if quantize:
        x = round(x / resolution) * resolution
    return x, v
