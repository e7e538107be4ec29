"""Robust-analysis tests (fmus/controller/lpmsm_design_robust.py) against independent references."""
from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from fmus.controller import lpmsm_design as core
from fmus.controller import lpmsm_design_robust as robust


@pytest.fixture(scope="module")
def model():
    d = core.design()
    pl = d.spec.plant
    return robust.LoopModel(nominal=pl, M=pl.M, D=pl.D, tau_d=2e-3, Kvp=d.Kvp, Kpp=d.reduced.Kpp,
                            Kpi=d.reduced.Kpi, tau=1e-3)


def _pade(tau_d, order=8):
    """Numerator and denominator of the [order/order] Pade approximant of exp(-s tau_d)."""
    k = np.arange(order + 1)
    c = np.array([math.factorial(2 * order - j) * math.factorial(order)
                  / (math.factorial(2 * order) * math.factorial(j) * math.factorial(order - j)) for j in k])
    den = (c * tau_d ** k)[::-1]
    num = (c * (-tau_d) ** k)[::-1]
    return num, den


def _max_real_root(m: robust.LoopModel, w: float, loop: str) -> float:
    """Largest real part of the closed-loop roots with a Pade(8) dead time (polynomial, independent)."""
    n = m.nominal
    Nd, Dd = _pade(m.tau_d) if m.tau_d > 0 else (np.array([1.0]), np.array([1.0]))
    one_tau = np.array([m.tau, 1.0])
    f2 = np.polymul(one_tau, one_tau)
    plant = np.array([m.M, m.D])
    s2 = np.array([1.0, 0.0, 0.0])
    obs = w * np.polysub(np.polymul([n.M, n.D], Nd), np.polymul(plant, Dd))
    if loop == "dob":
        poly = np.polyadd(np.polymul(np.polymul(plant, Dd), f2), obs)
    else:
        base = np.polymul(np.polymul(np.polymul(s2, plant), Dd), f2)
        ctrl = m.Kvp * n.Kx * n.Kt * np.polymul(np.polymul([n.Kv, m.Kpp, m.Kpi], Nd), f2)
        poly = np.polyadd(np.polyadd(base, ctrl), np.polymul(s2, obs))
    return float(np.max(np.roots(poly).real))


def _bisect_limit(m, loop, hi=5.0):
    lo = 0.0
    if _max_real_root(m, hi, loop) < 0:
        return math.inf
    for _ in range(50):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if _max_real_root(m, mid, loop) < 0 else (lo, mid)
    return 0.5 * (lo + hi)


@pytest.mark.parametrize("loop", ["full", "dob"])
@pytest.mark.parametrize("ratio, tau_d", [(1.0, 2e-3), (2.0, 2e-3), (3.0, 4e-3), (1.5, 1e-3), (2.0, 0.0)])
def test_w_limit_matches_pade_root_locus(model, loop, ratio, tau_d):
    m = replace(model, M=ratio * model.nominal.M, tau_d=tau_d)
    assert robust.w_limit(m, loop) == pytest.approx(_bisect_limit(m, loop), rel=0.01)


def test_dob_limit_without_dead_time_is_routh_bound(model):
    """tau_d = 0: (1 + tau s)^2 (M s + D) - w dM s = 0, Routh: w < [M + 2 D tau - M tau^2 D/(2 M tau + D tau^2)]/dM."""
    M, D, tau = 2 * model.nominal.M, model.nominal.D, model.tau
    bound = (M + 2 * D * tau - M * tau ** 2 * D / (2 * M * tau + D * tau ** 2)) / (M - model.nominal.M)
    assert robust.w_limit(replace(model, M=M, tau_d=0.0), "dob") == pytest.approx(bound, rel=1e-6)


def test_nominal_without_dead_time_has_no_limit(model):
    assert robust.w_limit(replace(model, tau_d=0.0), "dob") == math.inf
    assert robust.w_limit(replace(model, tau_d=0.0), "full") == math.inf


@pytest.mark.parametrize("loop", ["full", "dob"])
def test_w_limit_decreases_with_dead_time_and_nominal_mass_binds(model, loop):
    table = robust.w_limit_table(model, loop=loop)
    ratios = list(table["0"])
    for r in ratios:
        column = [table[td][r] for td in table]
        assert all(a > b for a, b in zip(column, column[1:])), (r, column)
    for td in ("1", "2", "3", "4"):  # with dead time the limit grows with M above the nominal mass
        assert table[td]["1"] < table[td]["1.5"]
    for td in ("2", "3", "4"):  # from 2 ms on the nominal mass is the binding case (Fig. 6)
        row = table[td]
        assert row["1"] < min(row[r] for r in ratios[1:])
        assert row["1"] < row["1.5"] < row["2"]
    assert table["2"]["1"] > 0.5  # w = 0.5 is stable for M in [M, 3M] at tau_d = 2 ms


def test_unstable_2dof_loop_gives_zero_limit(model):
    m = replace(model, tau_d=10e-3)
    assert _max_real_root(m, 0.0, "full") > 0
    assert not robust.two_dof_stable(m)
    assert robust.w_limit(m, "full") == 0.0


def test_margins_at_controller_output_close_to_paper(model):
    m = robust.margins(model, 0.5, "controller_output")
    assert m.phase_margin_deg == pytest.approx(48.7, abs=1.5)
    # the observer loop alone never reaches |L| = 1 at nominal mass: no gain crossover
    assert robust.margins(model, 0.5, "dob").phase_margin_deg == math.inf


@pytest.mark.parametrize("point", list(robust.BREAK_POINTS))
def test_margins_consistent_with_loop_gain(model, point):
    m = robust.margins(model, 0.5, point)
    if math.isfinite(m.phase_margin_deg):
        L = robust.loop_gain(model, 0.5, point, np.array([m.gain_crossover_rad_s]))[0]
        assert abs(L) == pytest.approx(1.0, rel=1e-6)
        assert 180 + math.degrees(np.angle(L)) == pytest.approx(m.phase_margin_deg % 360, abs=1e-6)
    if math.isfinite(m.gain_margin_db):
        L = robust.loop_gain(model, 0.5, point, np.array([m.phase_crossover_rad_s]))[0]
        assert -20 * math.log10(abs(L)) == pytest.approx(m.gain_margin_db, rel=1e-6)
        assert abs(np.angle(L)) == pytest.approx(math.pi, abs=1e-6)


def test_gain_margin_of_dob_loop_is_its_w_limit(model):
    """The observer loop is linear in w: GM(w) = 20 log10(w_limit / w)."""
    gm = robust.margins(model, 0.5, "dob").gain_margin_db
    assert gm == pytest.approx(20 * math.log10(robust.w_limit(model, "dob") / 0.5), rel=1e-6)


def _simulate_discrete(m: robust.LoopModel, w: float, steps: int = 3000) -> np.ndarray:
    """Sampled-data loop stepped sample by sample (independent of the transfer-function algebra).

    Plant: exact ZOH of M dv/dt + D v = Kt iq, x' = v, with iq delayed by tau_d/Ts samples.
    Controller: iq_c = Kvp Kx (-(Kpp x + integral) - Kv v), Tustin integral of Kpi x.
    Observer: iq* = iq_c + w F(eps), eps = F(iq*) - Q(v), solved for iq* within the sample.
    Returns |x| over time after an initial position error of 1 um.
    """
    from scipy.linalg import expm
    n, T = m.nominal, m.Ts
    Ac = np.array([[0.0, 1.0], [0.0, -m.D / m.M]])
    Bc = np.array([[0.0], [n.Kt / m.M]])
    E = expm(np.block([[Ac, Bc], [np.zeros((1, 3))]]) * T)
    Phi, Gam = E[:2, :2], E[:2, 2]
    fb, fa = core.tustin([1.0], [m.tau, 1.0], T)
    qb, qa = core.tustin([n.M / n.Kt, n.D / n.Kt], [m.tau, 1.0], T)
    delay = [0.0] * int(round(m.tau_d / T))
    state = np.array([1e-6, 0.0])
    integ, xprev = 0.0, 1e-6
    g_in = g_out = 0.0       # F on iq*: previous input/output
    q_in = q_out = 0.0       # Q on v
    w_in = w_out = 0.0       # F on eps
    out = []
    for _ in range(steps):
        x, v = state
        integ += m.Kpi * T / 2 * (x + xprev)
        xprev = x
        iq_c = m.Kvp * n.Kx * (-(m.Kpp * x + integ) - n.Kv * v)
        qv = qb[0] * v + qb[1] * q_in - qa[1] * q_out
        # y = b0 u + b1 u_prev - a1 y_prev for each first-order filter; solve the implicit iq*
        sg = fb[1] * g_in - fa[1] * g_out
        sw = fb[1] * w_in - fa[1] * w_out
        iq = (iq_c + w * (fb[0] * (sg - qv) + sw)) / (1.0 - w * fb[0] * fb[0])
        g = fb[0] * iq + sg
        eps = g - qv
        comp = fb[0] * eps + sw
        g_in, g_out, q_in, q_out, w_in, w_out = iq, g, v, qv, eps, comp
        delay.append(iq)
        applied = delay.pop(0)
        state = Phi @ state + Gam * applied
        out.append(abs(x))
    return np.array(out)


@pytest.mark.parametrize("ratio, tau_d", [(1.0, 2e-3), (3.0, 2e-3), (1.0, 4e-3), (2.0, 1e-3)])
def test_discrete_w_limit_matches_time_simulation(model, ratio, tau_d):
    m = replace(model, M=ratio * model.nominal.M, tau_d=tau_d, Ts=1e-3)
    lim = robust.w_limit(m, "full")
    below = _simulate_discrete(m, 0.97 * lim)
    above = _simulate_discrete(m, 1.03 * lim)
    assert below[-500:].max() < below[:500].max()   # decays
    assert above[-500:].max() > above[:500].max()   # grows


def test_discrete_needs_whole_samples_of_dead_time(model):
    with pytest.raises(core.DesignError, match="whole number of samples"):
        robust.w_limit(replace(model, tau_d=1.5e-3, Ts=1e-3))


def test_first_order_pade_overstates_the_limit(model):
    """Eq. (35)'s Pade lags 2 atan(omega tau_d / 2) < omega tau_d: every limit with dead time comes out higher."""
    for td in (1e-3, 2e-3, 4e-3):
        exact = replace(model, tau_d=td)
        assert robust.w_limit(replace(exact, delay="pade1")) > robust.w_limit(exact)
    same = replace(model, tau_d=0.0, M=2 * model.nominal.M)
    assert robust.w_limit(replace(same, delay="pade1")) == pytest.approx(robust.w_limit(same), rel=1e-9)


def test_dead_time_inside_gsc_removes_the_nominal_limit(model):
    """With G_sc = exp(-s tau_d)/(1 + tau s) the observer loop vanishes at the nominal mass."""
    m = replace(model, gsc_delay=model.tau_d)
    assert robust.w_limit(m, "dob") == math.inf
    assert robust.w_limit(m, "full") == math.inf
    no_dob = robust.margins(model, 0.0, "controller_output").phase_margin_deg
    assert robust.margins(m, 0.5, "controller_output").phase_margin_deg == pytest.approx(no_dob, abs=1e-6)
    assert robust.w_limit(replace(m, Ts=1e-3), "full") > robust.w_limit(replace(model, Ts=1e-3), "full")
