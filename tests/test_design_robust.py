"""Robust-analysis tests (paper/design_robust.py) against independent references."""
from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from lpmsm.paper import design as core
from lpmsm.paper import design_robust as robust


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
    """Largest real part of the closed-loop roots with a Pade(8) dead time (polynomial, independent).

    Observer term over the common denominator ``(1 + tau s)^2 (M s + D) Dd``: ``w [(Mn s + Dn) Nd -
    (M s + D) Dd]`` with ``G_sc = 1/(1 + tau s)`` in the loop (placement 0), ``w [(Mn s + Dn) Nd -
    (1 + tau s)(M s + D) Dd]`` with ``G_sc = 1`` (placement 1).
    """
    n = m.nominal
    Nd, Dd = _pade(m.tau_d) if m.tau_d > 0 else (np.array([1.0]), np.array([1.0]))
    one_tau = np.array([m.tau, 1.0])
    f2 = np.polymul(one_tau, one_tau)
    plant = np.array([m.M, m.D])
    s2 = np.array([1.0, 0.0, 0.0])
    applied = np.polymul(plant, Dd) if m.gsc_placement == 0 else np.polymul(np.polymul(one_tau, plant), Dd)
    obs = w * np.polysub(np.polymul([n.M, n.D], Nd), applied)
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


@pytest.mark.parametrize("placement", [0, 1])
@pytest.mark.parametrize("loop", ["full", "dob"])
@pytest.mark.parametrize("ratio, tau_d", [(1.0, 2e-3), (2.0, 2e-3), (3.0, 4e-3), (1.5, 1e-3), (2.0, 0.0)])
def test_w_limit_matches_pade_root_locus(model, placement, loop, ratio, tau_d):
    m = replace(model, M=ratio * model.nominal.M, tau_d=tau_d, gsc_placement=placement)
    assert robust.w_limit(m, loop) == pytest.approx(_bisect_limit(m, loop), rel=0.01)


def test_no_gsc_in_loop_nominal_without_dead_time_limit_is_two(model):
    """Placement 1, M = M_nominal, tau_d = 0: 1 + w F (F - 1) = 0, i.e. tau^2 s^2 + (2 - w) tau s + 1 = 0: w < 2."""
    m = replace(model, tau_d=0.0, gsc_placement=1)
    assert robust.w_limit(m, "dob") == pytest.approx(2.0, rel=1e-9)
    assert robust.w_limit(replace(m, use_gsc=False, gsc_placement=0), "dob") == pytest.approx(2.0, rel=1e-9)


@pytest.mark.parametrize("bad", [2, -1, True, 0.5])
def test_gsc_placement_is_checked(model, bad):
    with pytest.raises(core.DesignError, match="gsc_placement"):
        replace(model, gsc_placement=bad)


def test_dob_limit_without_dead_time_is_routh_bound(model):
    """tau_d = 0: (1 + tau s)^2 (M s + D) - w dM s = 0, Routh: w < [M + 2 D tau - M tau^2 D/(2 M tau + D tau^2)]/dM."""
    M, D, tau = 2 * model.nominal.M, model.nominal.D, model.tau
    bound = (M + 2 * D * tau - M * tau ** 2 * D / (2 * M * tau + D * tau ** 2)) / (M - model.nominal.M)
    assert robust.w_limit(replace(model, M=M, tau_d=0.0), "dob") == pytest.approx(bound, rel=1e-6)


def test_nominal_without_dead_time_has_no_limit(model):
    assert robust.w_limit(replace(model, tau_d=0.0), "dob") == math.inf
    assert robust.w_limit(replace(model, tau_d=0.0), "full") == math.inf


_FINE_RATIOS = (1.0, 1.25, 1.5, 1.75, 2.0, 2.25, 2.5, 2.75, 3.0)


def _decreasing(values):
    return all(a > b for a, b in zip(values, values[1:]))


@pytest.mark.parametrize("placement", [0, 1])
@pytest.mark.parametrize("loop", ["full", "dob"])
@pytest.mark.parametrize("Ts", [None, 1e-3])
def test_w_limit_decreases_with_dead_time(model, placement, loop, Ts):
    """Both readings, continuous and sampled, full loop and observer loop alone."""
    table = robust.w_limit_table(replace(model, gsc_placement=placement, Ts=Ts), loop=loop)
    for r in table["0"]:
        assert _decreasing([table[td][r] for td in table]), r


@pytest.mark.parametrize("loop", ["full", "dob"])
@pytest.mark.parametrize("Ts", [None, 1e-3])
def test_w_limit_grows_with_mass_when_gsc_only_on_identifier(model, loop, Ts):
    """Placement 1 (the headline): from tau_d = 2 ms on the limit grows with M over the whole of [M, 3M].

    At 1 ms it grows up to 2.75 M at least (continuous, it then flattens: its peak, at about 2.95 M, or 2.85 M
    for the observer loop alone, is under 0.4 % above the 3M value).  Without dead time it does not grow
    (continuous: it falls from the w < 2 of the exact nominal model).
    """
    m = replace(model, gsc_placement=1, Ts=Ts)
    table = robust.w_limit_table(m, tau_d_ms=(0, 1, 2, 3, 4), mass_ratios=_FINE_RATIOS, loop=loop)
    for td in ("2", "3", "4"):
        assert _decreasing(list(table[td].values())[::-1]), (td, table[td])
    assert _decreasing(list(table["1"].values())[-2::-1]), table["1"]  # M .. 2.75 M
    if Ts is None:
        assert _decreasing(list(table["0"].values()))
    if loop == "full" and Ts is None:  # Fig. 6 text: w = 0.5 fits M <= M_true <= 3M at tau_d = 2 ms, M binding
        assert 0.5 < table["2"]["1"] < 0.6


@pytest.mark.parametrize("loop", ["full", "dob"])
def test_w_limit_with_gsc_on_command_branch_grows_above_nominal_then_peaks(model, loop):
    """Placement 0: the limit grows from M to 1.5 M with dead time, the nominal mass binds from 2 ms on,
    but it is not monotonic in M: it peaks inside the range and falls towards 3M."""
    table = robust.w_limit_table(model, loop=loop)
    ratios = list(table["0"])
    for td in ("1", "2", "3", "4"):
        assert table[td]["1"] < table[td]["1.5"]
    for td in ("2", "3", "4"):
        row = table[td]
        assert row["1"] < min(row[r] for r in ratios[1:])
        assert row["1"] < row["1.5"] < row["2"]
    peaked = "1" if loop == "full" else "2"
    assert max(table[peaked].values()) > table[peaked]["3"]  # not monotonic in M
    assert table["2"]["1"] > 0.5  # w = 0.5 is stable for M in [M, 3M] at tau_d = 2 ms


def test_unstable_2dof_loop_gives_zero_limit(model):
    m = replace(model, tau_d=10e-3)
    assert _max_real_root(m, 0.0, "full") > 0
    assert not robust.two_dof_stable(m)
    assert robust.w_limit(m, "full") == 0.0


def test_margins_at_controller_output_close_to_paper(model):
    """The paper's 48.7 deg is reproduced with G_sc in the compensation loop (placement 0) only."""
    m = robust.margins(model, 0.5, "controller_output")
    assert m.phase_margin_deg == pytest.approx(48.7, abs=1.5)
    assert robust.margins(replace(model, gsc_placement=1), 0.5, "controller_output").phase_margin_deg > 48.7 + 5
    # the observer loop alone never reaches |L| = 1 at nominal mass: no gain crossover
    for placement in (0, 1):
        assert robust.margins(replace(model, gsc_placement=placement), 0.5, "dob").phase_margin_deg == math.inf


@pytest.mark.parametrize("placement", [0, 1])
@pytest.mark.parametrize("point", list(robust.BREAK_POINTS))
def test_margins_consistent_with_loop_gain(model, placement, point):
    model = replace(model, gsc_placement=placement)
    m = robust.margins(model, 0.5, point)
    if math.isfinite(m.phase_margin_deg):
        L = robust.loop_gain(model, 0.5, point, np.array([m.gain_crossover_rad_s]))[0]
        assert abs(L) == pytest.approx(1.0, rel=1e-6)
        assert 180 + math.degrees(np.angle(L)) == pytest.approx(m.phase_margin_deg % 360, abs=1e-6)
    if math.isfinite(m.gain_margin_db):
        L = robust.loop_gain(model, 0.5, point, np.array([m.phase_crossover_rad_s]))[0]
        assert -20 * math.log10(abs(L)) == pytest.approx(m.gain_margin_db, rel=1e-6)
        assert abs(np.angle(L)) == pytest.approx(math.pi, abs=1e-6)


@pytest.mark.parametrize("placement", [0, 1])
def test_gain_margin_at_compensation_is_the_w_limit(model, placement):
    """Broken at the compensation current the loop is w B / A, linear in w: GM(w) = 20 log10(w_limit / w)."""
    model = replace(model, gsc_placement=placement)
    for point, loop in (("dob", "dob"), ("compensation", "full")):
        gm = robust.margins(model, 0.5, point).gain_margin_db
        assert gm == pytest.approx(20 * math.log10(robust.w_limit(model, loop) / 0.5), rel=1e-6)


def _simulate_discrete(m: robust.LoopModel, w: float, steps: int = 3000) -> np.ndarray:
    """Sampled-data loop stepped sample by sample (independent of the transfer-function algebra).

    Plant: exact ZOH of M dv/dt + D v = Kt iq, x' = v, with iq delayed by tau_d/Ts samples.
    Controller: iq_c = Kvp Kx (-(Kpp x + integral) - Kv v), Tustin integral of Kpi x.
    Observer: iq* = iq_c + w F(eps), eps = G_sc(iq*) - Q(v), solved for iq* within the sample;
    G_sc = F for placement 0, 1 for placement 1.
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
        gb0, sg = (fb[0], fb[1] * g_in - fa[1] * g_out) if m.gsc_placement == 0 else (1.0, 0.0)
        sw = fb[1] * w_in - fa[1] * w_out
        iq = (iq_c + w * (fb[0] * (sg - qv) + sw)) / (1.0 - w * fb[0] * gb0)
        g = gb0 * iq + sg
        eps = g - qv
        comp = fb[0] * eps + sw
        g_in, g_out, q_in, q_out, w_in, w_out = iq, g, v, qv, eps, comp
        delay.append(iq)
        applied = delay.pop(0)
        state = Phi @ state + Gam * applied
        out.append(abs(x))
    return np.array(out)


@pytest.mark.parametrize("placement", [0, 1])
@pytest.mark.parametrize("ratio, tau_d", [(1.0, 2e-3), (3.0, 2e-3), (1.0, 4e-3), (2.0, 1e-3)])
def test_discrete_w_limit_matches_time_simulation(model, placement, ratio, tau_d):
    m = replace(model, M=ratio * model.nominal.M, tau_d=tau_d, Ts=1e-3, gsc_placement=placement)
    lim = robust.w_limit(m, "full")
    below = _simulate_discrete(m, 0.97 * lim)
    above = _simulate_discrete(m, 1.03 * lim)
    assert below[-500:].max() < below[:500].max()   # decays
    assert above[-500:].max() > above[:500].max()   # grows


def test_sampled_loop_without_gsc_in_loop_is_unstable_at_w_half(model):
    """Placement 1, nominal mass, 2 ms: w = 0.5 is inside the continuous limit but outside the sampled one."""
    m = replace(model, gsc_placement=1)
    assert robust.w_limit(replace(m, Ts=1e-3)) < 0.5 < robust.w_limit(m)
    x = _simulate_discrete(replace(m, Ts=1e-3), 0.5)
    assert x[-500:].max() > x[:500].max()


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
    # where G_sc is not in the loop (placement 1) its dead time does not change the loop
    assert robust.w_limit(replace(m, gsc_placement=1)) == robust.w_limit(replace(model, gsc_placement=1))
