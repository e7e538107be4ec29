"""Unit tests of the Section III design (paper/design.py) and its runtime functions (lpmsm_controller_filters)."""
from __future__ import annotations

import numpy as np
import pytest
from scipy import signal

from lpmsm.paper import design as core


@pytest.fixture(scope="module")
def paper():
    return core.design()


def _simulated_features(plant, Kvp, Kpp, Kpi, fraction=0.1):
    """Dip, dip time, restore time of the full loop (eq. 16) from scipy's step simulation (independent)."""
    c1, d2, d1, d0 = core.regulation_coefficients(plant, Kvp, Kpp, Kpi)
    t = np.linspace(0.0, 0.6, 600001)
    _, y = signal.step(signal.lti([-c1 / plant.Kx, 0.0], [1.0, d2, d1, d0]), T=t)
    i = int(np.argmin(y))
    j = i + int(np.argmax(y[i:] >= fraction * y[i]))
    return -y[i], t[i], t[j]


def test_velocity_gain_and_reference_pole(paper):
    assert paper.mu_v == pytest.approx(200.0)
    assert paper.Kvp == pytest.approx(2.407, abs=1e-3)
    assert paper.mu_dr == pytest.approx(77.7944, abs=1e-4)
    # eq. 10 holds at t_rc
    u = paper.mu_dr * 0.05
    assert 1 - (1 + u) * np.exp(-u) == pytest.approx(0.9, abs=1e-12)


def test_regulation_coefficients_eq17_18(paper):
    assert paper.c1 == pytest.approx(21.978, abs=1e-3)
    assert paper.d2 == pytest.approx(200.0, rel=1e-12)  # not the printed 171.4647 (see docs/design.md)


@pytest.mark.parametrize("step, mass_factor, expected", [(0.01, 1.0, 7.77), (0.001, 3.0, 2.331)])
def test_peak_current_eq13_34(paper, step, mass_factor, expected):
    plant = paper.spec.plant
    assert core.peak_current(plant, paper.mu_dr, step, M=mass_factor * plant.M) == pytest.approx(expected, abs=5e-3)


def test_reduced_gains_within_5_percent_of_published(paper):
    assert paper.reduced.Kpp == pytest.approx(core.PAPER_KPP, rel=0.05)
    assert paper.reduced.Kpi == pytest.approx(core.PAPER_KPI, rel=0.05)
    # and they meet the specs exactly on the reduced model they were solved on
    assert paper.reduced.model.dip == pytest.approx(10e-6, rel=1e-8)
    assert paper.reduced.model.restore_time == pytest.approx(0.1, rel=1e-8)


def test_reduced_step_response_is_closed_form(paper):
    """The reduced model's response equals -b1 (exp(-a2 t) - exp(-a1 t))/(a1 - a2) per newton."""
    plant, Kvp = paper.spec.plant, paper.Kvp
    b1, s1, s0 = core.reduced_model(*core.regulation_coefficients(plant, Kvp, 11.0, 250.0), paper.mu_dr)
    a1, a2 = -np.roots([1.0, s1, s0]).astype(complex)  # (s + a1)(s + a2)
    t_m = np.log(a1 / a2) / (a1 - a2)
    x_m = (-b1 / plant.Kx * (np.exp(-a2 * t_m) - np.exp(-a1 * t_m)) / (a1 - a2)).real
    r = core.reduced_regulation_response(plant, Kvp, 11.0, 250.0, paper.mu_dr)
    assert r.dip_time == pytest.approx(t_m.real, rel=1e-9)
    assert -r.dip == pytest.approx(x_m, rel=1e-9)


def test_exact_gains_meet_specs_on_full_model_by_simulation(paper):
    dip, _, restore = _simulated_features(paper.spec.plant, paper.Kvp, paper.exact.Kpp, paper.exact.Kpi)
    assert dip == pytest.approx(10e-6, rel=5e-3)
    assert restore == pytest.approx(0.1, rel=5e-3)


@pytest.mark.parametrize("which", ["reduced", "exact", "paper"])
def test_reported_full_loop_response_matches_simulation(paper, which):
    gains = {"reduced": (paper.reduced.Kpp, paper.reduced.Kpi), "exact": (paper.exact.Kpp, paper.exact.Kpi),
             "paper": (core.PAPER_KPP, core.PAPER_KPI)}[which]
    reported = {"reduced": paper.reduced.full, "exact": paper.exact.full, "paper": paper.paper_gains}[which]
    dip, t_m, restore = _simulated_features(paper.spec.plant, paper.Kvp, *gains)
    assert reported.dip == pytest.approx(dip, rel=1e-4)
    assert reported.dip_time == pytest.approx(t_m, abs=2e-6)
    assert reported.restore_time == pytest.approx(restore, abs=2e-6)


def test_published_gains_dip_about_9um(paper):
    assert paper.paper_gains.dip == pytest.approx(9e-6, rel=0.10)


@pytest.mark.parametrize("name", ["G_dr", "G_fc"])
def test_tustin_matches_continuous_below_30hz(paper, name):
    filt = getattr(paper, name)
    f = np.linspace(0.1, 30.0, 3000)
    hc, hd = filt.continuous_response(f), filt.discrete_response(f)
    assert np.max(np.abs(hd - hc) / np.abs(hc)) < 0.01
    # and the discrete filter really is the difference equation: check one sample against lfilter
    u = np.zeros(50)
    u[0] = 1.0
    y = signal.lfilter(filt.b, filt.a, u)
    assert y[0] == pytest.approx(filt.b[0])


def test_tustin_error_grows_to_100hz(paper):
    f = np.array([100.0])
    err = abs(paper.G_dr.discrete_response(f) - paper.G_dr.continuous_response(f)) / abs(
        paper.G_dr.continuous_response(f))
    assert 0.01 < err[0] < 0.2  # frequency warping of the bilinear map (docs/design.md)


def test_ffc_is_inverse_velocity_loop_times_reference_model(paper):
    """G_fc = Kv s G_dr / G_vr (position command in volts), G_vr of eq. 5: the corrected eq. 6."""
    p = paper.spec.plant
    s = 1j * np.array([1.0, 30.0, 300.0])
    g_vr = p.Kx * p.Kv * p.Kt * paper.Kvp / p.M / (s + paper.mu_v)
    g_dr = paper.mu_dr ** 2 / (s + paper.mu_dr) ** 2
    expected = p.Kv * s * g_dr / g_vr
    got = np.polyval(paper.G_fc.num, s) / np.polyval(paper.G_fc.den, s)
    np.testing.assert_allclose(got, expected, rtol=1e-12)


@pytest.mark.parametrize("changes, message", [
    (dict(dip=1e-7), "too fast for Ts"),
    (dict(restore_time=0.01), "no position PI gains meet the dip and restore specs"),
    (dict(dip=1e-3), "no position PI gains meet the dip and restore specs"),
    (dict(t_rc=0.001), "too fast for the sample period"),
    (dict(rise_fraction=1.5), "rise_fraction"),
    (dict(plant=core.PlantEstimate(M=-1.0)), "plant estimate M"),
    (dict(velocity_ratio=0.1), "must exceed the open-loop pole"),
])
def test_unmeetable_specs_raise_design_error(changes, message):
    with pytest.raises(core.DesignError, match=message):
        core.design(core.DesignSpec(**changes))


def test_overridden_tracking_spec_changes_everything():
    d = core.design(core.DesignSpec(t_rc=0.04))
    assert d.mu_v == pytest.approx(250.0)
    assert d.mu_dr == pytest.approx(core.reference_pole(0.05) * 0.05 / 0.04, rel=1e-9)
    dip, _, restore = _simulated_features(d.spec.plant, d.Kvp, d.exact.Kpp, d.exact.Kpi)
    assert dip == pytest.approx(10e-6, rel=5e-3) and restore == pytest.approx(0.1, rel=5e-3)


def test_only_the_correct_step_response_reproduces_published_gains():
    """Among the readings of the printed eq. (18)-(30), the correct step response is the one near eq. (31)."""
    from lpmsm.paper import design_readings as readings
    r = readings.paper_readings()

    def distance(g):
        return max(abs(g["Kpp"] / core.PAPER_KPP - 1), abs(g["Kpi"] / core.PAPER_KPI - 1))

    used = distance(r["step_response_Kvp_2407"])
    assert used < 0.05
    for other in ("literal_eq29_30", "printed_d2_171", "step_response_restore_0p9"):
        assert distance(r[other]) > 3 * used, other
    # the published gains fall short of the specs on the reduced model they were designed on
    assert r["paper_gains_on_reduced_model"]["dip_m"] == pytest.approx(9.89e-6, rel=2e-3)
    assert r["paper_gains_on_reduced_model"]["restore_s"] == pytest.approx(0.0962, rel=2e-3)


def test_runtime_module_ships_alone_in_the_fmu():
    """lpmsm_controller_filters.py is imported top-level inside the controller FMU: stdlib and the FMU's
    copy of the paper's values only (the relative import, root '', is the in-package branch)."""
    import ast
    from pathlib import Path

    from lpmsm.fmus.controller import lpmsm_controller_filters
    source = Path(lpmsm_controller_filters.__file__).read_text()
    roots = set()
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Import):
            roots |= {a.name.split(".")[0] for a in node.names}
        elif isinstance(node, ast.ImportFrom):
            roots.add((node.module or "").split(".")[0])
    assert roots <= {"__future__", "math", "dataclasses", "", "lpmsm_controller_paper_values"}, roots


@pytest.mark.parametrize("dip", [1e-6, 5e-6, 2e-5, 1e-3])
@pytest.mark.parametrize("restore", [0.02, 0.3, 5.0])
def test_any_spec_gives_gains_or_design_error(dip, restore):
    """No spec ends in a traceback or NaN: either gains meeting it on the full loop, or a DesignError."""
    try:
        d = core.design(core.DesignSpec(dip=dip, restore_time=restore))
    except core.DesignError as exc:
        assert str(exc) and "nan" not in str(exc).lower()
        return
    assert d.exact.full.dip == pytest.approx(dip, rel=1e-6)
    assert d.exact.full.restore_time == pytest.approx(restore, rel=1e-6)
    assert np.isfinite([d.reduced.Kpp, d.reduced.Kpi, d.exact.Kpp, d.exact.Kpi]).all()
