"""Robust disturbance observer and parameter identifier of Su & Liaw (2006): the mathematics of ``DisturbanceObserver``.

Pure Python (no FMI imports, no numpy in the per-sample path).  Shipped inside
the observer FMU as the top-level module ``lpmsm_observer_model``, beside
``lpmsm_observer_paper_values`` (this FMU's copy of ``fmus/lpmsm_paper_values.py``,
the defaults); importable in the project as
``lpmsm.fmus.observer.lpmsm_observer_model``.

Continuous equations (Section IV-A), nominal ``M, D, Kt``::

    eps_d  = G_sc(s) iq_ref - (M s + D) / (Kt (1 + tau s)) v        [A]   estimated disturbance current
    iq_comp = w(s) eps_d,  w(s) = w / (1 + tau s)                    [A]   compensation current
    iq_ref = sat(iq_c + iq_comp, +-i_max)                             [A]   total command to the plant

with ``G_sc(s) = 1/(1 + tau s)`` (or 1).  For the true plant
``Kt iq = M_true dv/dt + D_true v + f_load`` and ``G_sc`` on the command branch
this gives eq. (38): ``Kt eps_d + Kt tau d(eps_d)/dt = dM dv/dt + dD v + f_load``.

Discretization and the same-sample solution
--------------------------------------------
Every filter is the Tustin transform at ``Ts`` in transposed direct form,
``y_k = b0 u_k + s_k``.  All three have direct feedthrough, so within one
sample ``eps_d``, ``iq_comp`` and ``iq_ref`` are coupled by

.. math:: \\varepsilon = g_0 i_{ref} + s_G - h_v, \\quad
          i_{comp} = f_0 w \\varepsilon + s_W, \\quad i_{ref} = i_c + i_{comp}

(``h_v = h_0 v_k + s_H`` is the inverse-model output), a scalar linear
equation solved exactly each sample:

.. math:: \\varepsilon = \\frac{g_0 (i_c + s_W) + s_G - h_v}{1 - g_0 f_0 w}

If ``|i_c + i_comp| > i_max`` the command is the limit ``+-i_max`` and
``eps_d`` is computed from it (no loop then); since the loop gain
``g_0 f_0 w < 1``, the limited values still satisfy
``iq_ref = sat(iq_c + iq_comp)`` exactly.

Where ``G_sc`` acts (``gsc_placement``; Fig. 2 of the paper is missing)
------------------------------------------------------------------------
0. on the observer's command branch: compensation and identifier use the same
   ``G_sc``-filtered estimate (the reading of eq. 38);
1. on the identifier's signal only: the compensation uses the estimate with
   ``G_sc = 1``, the identifier its own ``G_sc``-filtered estimate ``eps_id``.

``use_gsc = False`` means ``G_sc = 1`` everywhere.

Dead time in ``G_sc`` (``gsc_delay``)
-------------------------------------
The paper adds the transfer function of any known dead time of the drive to
``G_sc`` (Section III).  ``gsc_delay = n`` samples makes
``G_sc(z) = z^-n Tustin{1/(1+tau s)}`` wherever ``G_sc`` acts, so the
observer compares the velocity with the command the plant actually received
``n`` samples ago; the hold correction below uses that delayed command too.
With ``n > 0`` the ``G_sc`` branch has no direct feedthrough, so the
same-sample equation loses that term (``g_0 = 0``).

Identifier (eq. 39-41)
----------------------
Integrated form of eq. (38).  Like the filters, the identifier takes the
drive to be at rest before the first sample (index 0: every signal zero, the
position ``x_0``), and integrates with the trapezoidal rule that matches the
Tustin filters::

    y_k   = Kt * I_k + Kt tau eps_id,k - [hold_correction] Kt (Ts/2) iq_ref,k     [N s]
    I_k   = sum_{j=0..k} (Ts/2) (eps_id,j + eps_id,j-1),   eps_id,-1 = 0          [A s]
    Psi_k = [v_k, x_k - x_0]        (mass only: [v_k])
    y_k   = [dM, dD] . Psi_k + e_k

estimated by recursive least squares with forgetting factor ``lam``; no
derivative of ``v`` is used.

Why the hold correction: the Tustin observer implies the trapezoidal
integral of the command, ``sum (Ts/2)(iq_j + iq_j-1)``, but the plant holds
each command over its sample (zero-order hold), so the force it actually
integrates is ``Ts sum_{j<k} iq_j``.  The two differ by ``(Ts/2) iq_ref,k``,
which would enter ``y`` as a model error ``Kt (Ts/2) iq_ref`` (the same kind of
error that ``G_sc = 1`` leaves with ``tau`` in place of ``Ts/2``).  Subtracting
it makes the integrated equation exact up to O(Ts^2) for a plant that follows
the held command.  Set ``hold_correction = False`` for a plant whose current is
not held over the sample.

The update is skipped (estimates held) while ``|v_k| <= excitation``: at
rest the regression holds no new information and the covariance would wind
up under forgetting.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

try:  # inside the project package
    from .. import lpmsm_paper_values as paper
except ImportError:  # inside an FMU: fmus/lpmsm_paper_values.py, shipped under a name of that FMU's own:
    # this module shipped as <prefix>_model finds it as <prefix>_paper_values (lpmsm_observer_paper_values in
    # DisturbanceObserver; the identifier FMU ships this module as lpmsm_identifier_observer_model)
    import importlib

    paper = importlib.import_module(__name__.removesuffix("_model") + "_paper_values")

__all__ = ["ObserverParams", "DisturbanceObserver", "ParameterIdentifier", "PARAMETERS", "IDENTIFIER_PARAMETERS",
           "IDENTIFY_OFF", "IDENTIFY_MASS",
           "IDENTIFY_MASS_AND_DAMPING"]

#: (name, FMI type, description, tunable) of every parameter of :class:`ObserverParams`, in its units: the
#: observer FMU declares them all, the identifier FMU those of :data:`IDENTIFIER_PARAMETERS`.
PARAMETERS = (
    ("M", "Real", "nominal moving mass of the inverse model [kg]", False),
    ("D", "Real", "nominal viscous damping of the inverse model [kg/s]", False),
    ("Kt", "Real", "nominal force constant [N/A]", False),
    ("tau", "Real", "time constant of the realizable differentiator s/(1+tau s), of G_sc and of w(s) [s]", False),
    ("w", "Real", "compensation weight w of w(s) = w/(1+tau s) [1], in [0, 1]", True),
    ("Ts", "Real", "sample period [s]; every communication step is a whole multiple of it", False),
    ("use_gsc", "Boolean", "signal conditioning G_sc(s) = 1/(1+tau s) on (false: G_sc = 1 everywhere)", False),
    ("gsc_placement", "Integer", "where G_sc acts: 0 = observer command branch (compensation and identifier, "
     "eq. 38), 1 = identifier signal only", False),
    ("identify", "Integer", "parameter identifier: 0 = off, 1 = mass (eq. 41), 2 = mass and damping (eq. 39-40)",
     False),
    ("p0_M", "Real", "initial RLS covariance of the mass estimate [(s/m)^2]", False),
    ("p0_D", "Real", "initial RLS covariance of the damping estimate [1/m^2]", False),
    ("lam", "Real", "RLS forgetting factor per updating sample [1], in (0, 1]", False),
    ("excitation", "Real", "velocity threshold [m/s]: estimates are held while |v| <= excitation", True),
    ("i_max", "Real", "current limit on the total command iq_ref [A] (inverter peak 7.5 A)", True),
    ("hold_correction", "Boolean", "identifier: correct the trapezoidal integral of the command for the plant's "
     "zero-order hold, y -= Kt*Ts/2*iq_ref", False),
    ("gsc_delay", "Integer", "known dead time of the drive [samples], included in G_sc = z^-n/(1+tau s) "
     "wherever G_sc acts (0 = none)", False),
)
#: The parameters the identifier uses (``ParameterIdentifier``; the other fields keep their defaults).
IDENTIFIER_PARAMETERS = ("M", "D", "Kt", "tau", "Ts", "use_gsc", "identify", "p0_M", "p0_D", "lam", "excitation",
                         "hold_correction", "gsc_delay")

IDENTIFY_OFF = 0
IDENTIFY_MASS = 1
IDENTIFY_MASS_AND_DAMPING = 2



@dataclass(frozen=True, slots=True, kw_only=True)
class ObserverParams:
    """Parameters of the disturbance observer and identifier (defaults: the paper's).

    Parameters
    ----------
    M : float
        Nominal mass in kg of the inverse model.
    D : float
        Nominal viscous damping in kg/s of the inverse model.
    Kt : float
        Nominal force constant in N/A.
    tau : float
        Time constant in s of the realizable differentiator, of ``G_sc`` and of ``w(s)``.
    w : float
        Compensation weight of ``w(s) = w/(1+tau s)``, in [0, 1].
    Ts : float
        Sample period in s.
    use_gsc : bool
        ``G_sc(s) = 1/(1+tau s)`` when True, ``G_sc = 1`` everywhere when False.
    gsc_placement : int
        0: ``G_sc`` on the observer's command branch (compensation and identifier);
        1: on the identifier's signal only.
    identify : int
        0 off, 1 mass only (eq. 41), 2 mass and damping (eq. 39-40).
    p0_M : float
        Initial RLS covariance of the mass estimate, in (s/m)^2.
    p0_D : float
        Initial RLS covariance of the damping estimate, in 1/m^2.
    lam : float
        RLS forgetting factor in (0, 1] per updating sample.
    excitation : float
        Velocity threshold in m/s: the estimates are held while ``|v| <= excitation``.
    i_max : float
        Current limit in A applied to the total command ``iq_ref``.
    hold_correction : bool
        Correct the identifier's integral for the zero-order hold of the
        command by the plant (see the module notes).
    gsc_delay : int
        Known dead time of the drive in samples, included in ``G_sc`` (0: none;
        ignored when ``use_gsc`` is False, since then ``G_sc = 1``).

    Raises
    ------
    ValueError
        Listing every parameter that is out of range.
    """

    M: float = paper.M
    D: float = paper.D
    Kt: float = paper.KT
    tau: float = paper.TAU
    w: float = paper.W
    Ts: float = paper.TS
    use_gsc: bool = True
    gsc_placement: int = 0
    identify: int = IDENTIFY_MASS
    p0_M: float = 1e6
    p0_D: float = 1e10
    lam: float = 0.999
    excitation: float = 1e-3
    i_max: float = paper.I_MAX
    hold_correction: bool = True
    gsc_delay: int = 0

    def __post_init__(self) -> None:
        problems: list[str] = []

        def finite(name):
            value = getattr(self, name)
            ok = isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)
            if not ok:
                problems.append(f"{name}={value!r} must be a finite number")
            return ok

        for name in ("M", "Kt", "tau", "Ts", "p0_M", "p0_D", "i_max"):
            if finite(name) and not getattr(self, name) > 0.0:
                problems.append(f"{name}={getattr(self, name)!r} must be > 0")
        for name in ("D", "excitation"):
            if finite(name) and getattr(self, name) < 0.0:
                problems.append(f"{name}={getattr(self, name)!r} must be >= 0")
        if finite("w") and not 0.0 <= self.w <= 1.0:
            problems.append(f"w={self.w!r} must lie in [0, 1]")
        if finite("lam") and not 0.0 < self.lam <= 1.0:
            problems.append(f"lam={self.lam!r} must lie in (0, 1]")
        if self.gsc_placement not in (0, 1):
            problems.append(f"gsc_placement={self.gsc_placement!r} must be 0 (command branch) or 1 (identifier only)")
        if self.identify not in (IDENTIFY_OFF, IDENTIFY_MASS, IDENTIFY_MASS_AND_DAMPING):
            problems.append(f"identify={self.identify!r} must be 0 (off), 1 (mass) or 2 (mass and damping)")
        if not (isinstance(self.gsc_delay, int) and not isinstance(self.gsc_delay, bool) and self.gsc_delay >= 0):
            problems.append(f"gsc_delay={self.gsc_delay!r} must be a whole number of samples >= 0")
        if problems:
            raise ValueError("invalid observer parameters: " + "; ".join(problems))


    def lowpass(self) -> tuple[float, float]:
        """Tustin of ``1/(1+tau s)``: ``(b0, a1)``, with ``b1 = b0``, ascending powers of z^-1."""
        k = 2.0 * self.tau / self.Ts
        return 1.0 / (1.0 + k), (1.0 - k) / (1.0 + k)

    def inverse_model(self) -> tuple[float, float, float]:
        """Tustin of ``(M s + D)/(Kt (1+tau s))``: ``(b0, b1, a1)``, in A/(m/s)."""
        k = 2.0 / self.Ts
        den = 1.0 + self.tau * k
        return ((self.M * k + self.D) / (self.Kt * den), (self.D - self.M * k) / (self.Kt * den),
                (1.0 - self.tau * k) / den)


class DisturbanceObserver:
    """State and per-sample update of the observer, compensation and identifier.

    Parameters
    ----------
    params : ObserverParams
        Nominal model, filters and identifier settings.
    """

    __slots__ = ("params", "_c0", "_ca1", "_h0", "_h1", "_sG", "_sGi", "_sH", "_sW",
                 "_gsc_comp", "_gsc_id", "_hist", "_hpos", "_first", "_x0", "_e_prev", "_sum", "_rls",
                 "_half_Ts", "_hold")

    def __init__(self, params: ObserverParams) -> None:
        self.params = params
        self._c0, self._ca1 = params.lowpass()
        self._h0, self._h1, _ = params.inverse_model()
        self._gsc_comp = params.use_gsc and params.gsc_placement == 0
        self._gsc_id = params.use_gsc and params.gsc_placement == 1
        self._sG = 0.0   # G_sc state, command branch
        self._sGi = 0.0  # G_sc state, identifier branch (placement 1)
        self._sH = 0.0   # inverse-model state
        self._sW = 0.0   # w(s) state
        self._hist = [0.0] * (params.gsc_delay if params.use_gsc else 0)  # last gsc_delay commands, oldest at _hpos
        self._hpos = 0
        self._first = True
        self._x0 = self._e_prev = self._sum = 0.0
        self._rls = _Rls(params)
        self._half_Ts = 0.5 * params.Ts                      # trapezoidal weight Ts/2, s
        self._hold = params.Kt * 0.5 * params.Ts              # hold correction Kt Ts/2, N s/A (Kt, Ts fixed)

    def retune(self, params: ObserverParams) -> None:
        """Switch to new tunable parameters (``w``, ``excitation``, ``i_max``), keeping the state.

        Every other parameter must keep the value the filters and the identifier
        were built with: the FMU declares them fixed, and its slave layer refuses
        a change of a fixed parameter before it reaches the model.
        """
        self.params = params

    def step(self, iq_c: float, v: float, x: float, *, commit: bool = True
             ) -> tuple[float, float, float, float, float, float]:
        """Outputs of the sample whose inputs are given; advance the state when ``commit``.

        Parameters
        ----------
        iq_c : float
            Controller current command in A.
        v : float
            Measured velocity in m/s.
        x : float
            Measured position in m.
        commit : bool
            False computes the outputs without changing the state (a preview).

        Returns
        -------
        iq_ref, iq_comp, eps_d, eps_id : float
            Total command after the limit, compensation ``w(s) eps_d``, disturbance
            estimate used by the compensation, and the one used by the identifier, all in A.
        dM_hat, dD_hat : float
            Identified mass change in kg and damping change in kg/s.
        """
        p = self.params
        c0 = self._c0
        hv = self._h0 * v + self._sH              # (M s + D)/(Kt (1+tau s)) v
        hist = self._hist
        delayed = hist[self._hpos] if hist else 0.0   # iq_ref of gsc_delay samples ago
        if self._gsc_comp:
            g0, sG = (0.0, c0 * delayed + self._sG) if hist else (c0, self._sG)
        else:
            g0, sG = 1.0, 0.0
        wf0 = p.w * c0
        sW = self._sW
        eps = (g0 * (iq_c + sW) + sG - hv) / (1.0 - g0 * wf0)
        comp = wf0 * eps + sW
        iq_ref = iq_c + comp
        i_max = p.i_max
        if iq_ref > i_max or iq_ref < -i_max:
            iq_ref = i_max if iq_ref > 0.0 else -i_max
            eps = g0 * iq_ref + sG - hv
            comp = wf0 * eps + sW
        applied = delayed if hist else iq_ref      # the command G_sc sees
        if self._gsc_id:
            eps_id = c0 * applied + self._sGi - hv
        else:
            eps_id = eps
        dM, dD = self._rls.dM, self._rls.dD
        if p.identify != IDENTIFY_OFF:
            dM, dD = self._identify(eps_id, applied, v, x, commit)
        if commit:
            ca1 = self._ca1
            if self._gsc_comp:
                self._sG = c0 * applied - ca1 * (g0 * iq_ref + sG)
            if self._gsc_id:
                self._sGi = c0 * applied - ca1 * eps_id - ca1 * hv
            if hist:
                hist[self._hpos] = iq_ref
                self._hpos = (self._hpos + 1) % len(hist)
            self._sH = self._h1 * v - ca1 * hv
            self._sW = wf0 * eps - ca1 * comp
        return iq_ref, comp, eps, eps_id, dM, dD

    def _identify(self, eps: float, iq_ref: float, v: float, x: float, commit: bool) -> tuple[float, float]:
        """One RLS sample of eq. (39)-(41) on the integrated observer equation."""
        p = self.params
        x0 = x if self._first else self._x0
        total = self._sum + self._half_Ts * (eps + self._e_prev)   # trapezoidal integral of eps_id, A s
        rls = self._rls
        if abs(v) > p.excitation:
            y = p.Kt * (total + p.tau * eps)                    # eq. (39), N s
            if p.hold_correction:
                y -= self._hold * iq_ref                        # Kt (Ts/2) iq_ref
            dM, dD = rls.update(y, v, x - x0, commit)
        else:
            dM, dD = rls.dM, rls.dD
        if commit:
            self._sum, self._e_prev = total, eps
            self._x0, self._first = x0, False
        return dM, dD


class _Rls:
    """Recursive least squares of ``y = dM v + dD (x - x0)`` (eq. 40; ``dD`` held at 0 for eq. 41).

    Forgetting factor ``lam`` per update, initial covariance ``diag(p0_M, p0_D)``.
    """

    __slots__ = ("mass_only", "lam", "dM", "dD", "p11", "p12", "p22")

    def __init__(self, params: ObserverParams) -> None:
        self.mass_only = params.identify == IDENTIFY_MASS
        self.lam = params.lam
        self.dM = self.dD = 0.0
        self.p11, self.p12, self.p22 = params.p0_M, 0.0, params.p0_D

    def update(self, y: float, f1: float, f2: float, commit: bool) -> tuple[float, float]:
        """Estimates after the sample ``y = [dM, dD] . [f1, f2]``; the covariance advances when ``commit``."""
        lam = self.lam
        dM, dD = self.dM, self.dD
        if self.mass_only:
            p11 = self.p11
            pf1 = p11 * f1
            k1 = pf1 / (lam + f1 * pf1)
            dM = dM + k1 * (y - dM * f1)                        # eq. (41)
            if commit:
                self.p11 = (p11 - k1 * pf1) / lam
        else:
            p11, p12, p22 = self.p11, self.p12, self.p22
            pf1 = p11 * f1 + p12 * f2
            pf2 = p12 * f1 + p22 * f2
            den = lam + f1 * pf1 + f2 * pf2
            k1, k2 = pf1 / den, pf2 / den
            err = y - dM * f1 - dD * f2                         # eq. (40)
            dM, dD = dM + k1 * err, dD + k2 * err
            if commit:
                self.p11 = (p11 - k1 * pf1) / lam
                self.p12 = (p12 - k1 * pf2) / lam
                self.p22 = (p22 - k2 * pf2) / lam
        if commit:
            self.dM, self.dD = dM, dD
        return dM, dD


class ParameterIdentifier:
    """The identifier of eq. (39)-(41) run ahead of the controller, at the start of each sample.

    At sample ``k`` the integrated equation needs the measurements ``v_k, x_k`` and only the
    commands before ``k``: the drive held ``iq_ref,k-1`` over ``[t_k-1, t_k]``, and with ``G_sc`` and
    the hold correction the new command ``iq_ref,k`` drops out of ``y_k`` exactly (its weight is
    ``Kt (Ts/2 + tau) b0 - Kt Ts/2 = 0`` with ``b0 = Ts/(Ts + 2 tau)``, the direct term of
    ``G_sc``).  So the estimate from ``v_k`` can reach the feedforward of the same sample ``k``; the
    observer's own identifier (:class:`DisturbanceObserver`, ``identify``) computes the same estimate
    only after the controller has used the previous one.

    ``step(iq_prev, v, x)`` first completes sample ``k-1`` with its command ``iq_prev`` (now known),
    then estimates from sample ``k``.  The command of sample ``k`` is taken as held at ``iq_prev``:
    exact where it drops out (``G_sc`` with ``hold_correction``, and with ``gsc_delay > 0``, where
    ``G_sc`` sees the command of ``gsc_delay`` samples ago), and otherwise (``G_sc = 1``, or no hold
    correction) the command the drive carries at ``t_k`` before the new one is applied.  Before the
    first sample the drive is at rest (every command zero).  Given the same commands and
    measurements, the estimates equal the observer's (``gsc_placement`` 0 and 1 alike, since both
    give the identifier ``G_sc(iq_ref) - (M s + D)/(Kt (1+tau s)) v``) up to rounding, one sample earlier.

    Parameters
    ----------
    params : ObserverParams
        The observer's parameters; this class uses the nominal model, ``tau``, ``Ts``, ``use_gsc``,
        ``gsc_delay``, ``hold_correction`` and the identifier's (``identify`` 0 gives estimates 0).
    """

    __slots__ = ("params", "_c0", "_ca1", "_h0", "_h1", "_gsc", "_sG", "_sH", "_hv", "_held", "_hist", "_hpos",
                 "_first", "_x0", "_e_prev", "_sum", "_rls", "_half_Ts", "_hold")

    def __init__(self, params: ObserverParams) -> None:
        self.params = params
        self._c0, self._ca1 = params.lowpass()
        self._h0, self._h1, _ = params.inverse_model()
        self._gsc = params.use_gsc
        self._sG = 0.0    # G_sc state before the pending sample
        self._sH = 0.0    # inverse-model state after the pending sample
        self._hv = 0.0    # inverse-model output of the pending sample
        self._held = 0.0  # the command taken for the pending sample
        self._hist = [0.0] * (params.gsc_delay if params.use_gsc else 0)  # last gsc_delay commands, oldest at _hpos
        self._hpos = 0
        self._first = True
        self._x0 = self._e_prev = self._sum = 0.0
        self._rls = _Rls(params)
        self._half_Ts = 0.5 * params.Ts
        self._hold = params.Kt * 0.5 * params.Ts

    def retune(self, params: ObserverParams) -> None:
        """Switch to new tunable parameters (``excitation``), keeping the state."""
        self.params = params

    def step(self, iq_prev: float, v: float, x: float, *, commit: bool = True) -> tuple[float, float]:
        """Estimates from the sample whose measurements are given; advance the state when ``commit``.

        Parameters
        ----------
        iq_prev : float
            Total current command of the previous sample in A (ignored at the first sample).
        v, x : float
            Measured velocity in m/s and position in m of this sample.

        Returns
        -------
        dM_hat, dD_hat : float
            Identified mass change in kg and damping change in kg/s.
        """
        p = self.params
        c0, ca1 = self._c0, self._ca1
        hist = self._hist
        first = self._first
        newest = 0.0 if first else iq_prev   # the command of sample k-1 (the drive is at rest before sample 0)
        total, e_prev, sG = self._sum, self._e_prev, self._sG
        if not first:  # complete the previous sample with its command
            applied = self._held if hist else newest
            g = c0 * applied + sG if self._gsc else applied
            eps = g - self._hv
            total = total + self._half_Ts * (eps + e_prev)
            e_prev = eps
            if self._gsc:
                sG = c0 * applied - ca1 * g
        x0 = x if first else self._x0
        if hist:  # G_sc sees iq_ref,k-n (n = gsc_delay); hist holds iq_ref,k-1-n .. iq_ref,k-2, oldest at _hpos,
            # until newest = iq_ref,k-1 is pushed below: iq_ref,k-n is the one after the oldest, or newest if n = 1
            n = len(hist)
            held = newest if n == 1 else hist[(self._hpos + 1) % n]
        else:
            held = newest
        hv = self._h0 * v + self._sH
        rls = self._rls
        dM, dD = rls.dM, rls.dD
        if p.identify != IDENTIFY_OFF and abs(v) > p.excitation:
            eps = (c0 * held + sG if self._gsc else held) - hv
            y = p.Kt * (total + self._half_Ts * (eps + e_prev) + p.tau * eps)   # eq. (39), N s
            if p.hold_correction:
                y -= self._hold * held
            dM, dD = rls.update(y, v, x - x0, commit)
        if commit:
            if hist:
                hist[self._hpos] = newest
                self._hpos = (self._hpos + 1) % len(hist)
            self._sum, self._e_prev, self._sG = total, e_prev, sG
            self._sH = self._h1 * v - ca1 * hv
            self._hv, self._held = hv, held
            self._x0, self._first = x0, False
        return dM, dD
