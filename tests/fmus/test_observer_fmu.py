"""DisturbanceObserver through fmpy: same-sample solution, pass-through, current limit, identification, errors.

The identification tests close the loop of the paper's Fig. 7 case in the test: the controller FMU
and the observer FMU stepped by fmpy (Gauss-Seidel: controller, observer, plant), and a true plant
with M = 3 x 4.55 kg integrated exactly over each held sample (ideal current loop).
"""
from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import signal

from fmpy_slave import Slave, run_samples

TS = 1e-3
M_NOM, D_NOM, KT, TAU = 4.55, 56.875, 35.44, 1e-3
DISCARD = 2
OUTS = ("iq_ref", "iq_comp", "eps_d", "eps_id", "dM_hat", "dD_hat")


def _lowpass():
    return signal.bilinear([1.0], [TAU, 1.0], fs=1.0 / TS)


def _inverse_model():
    return signal.bilinear([M_NOM / KT, D_NOM / KT], [TAU, 1.0], fs=1.0 / TS)


def _run(fmu, inputs: dict[str, np.ndarray], start: dict | None = None) -> dict[str, np.ndarray]:
    return run_samples(fmu, inputs, OUTS, start, name="obs", Ts=TS)


def _drive(n: int, amplitude: float = 2.0, seed: int = 7) -> dict[str, np.ndarray]:
    rng = np.random.default_rng(seed)
    k = np.arange(n)
    iq_c = amplitude * (np.sin(k / 7.0) + 0.3 * rng.standard_normal(n))
    v = 0.03 * np.sin(k / 13.0) + 1e-3 * rng.standard_normal(n)
    return {"iq_c": iq_c, "v": v, "x": np.cumsum(v) * TS}


def test_passes_the_command_through_with_w0_and_identification_off(observer_fmu):
    u = _drive(200)
    rec = _run(observer_fmu, u, {"w": 0.0, "identify": 0})
    np.testing.assert_array_equal(rec["iq_ref"], u["iq_c"])
    np.testing.assert_array_equal(rec["iq_comp"], 0.0)
    assert np.max(np.abs(rec["eps_d"])) > 0.1  # the observer still runs
    np.testing.assert_array_equal(rec["dM_hat"], 0.0)


@pytest.mark.parametrize("use_gsc, placement", [(True, 0), (True, 1), (False, 0)],
                         ids=["gsc-command-branch", "gsc-identifier-only", "no-gsc"])
def test_same_sample_solution_satisfies_every_filter_equation(observer_fmu, use_gsc, placement):
    """eps_d, iq_comp and iq_ref of each sample satisfy the three Tustin filter equations of that sample."""
    u = _drive(300)
    w = 0.7
    rec = _run(observer_fmu, u, {"w": w, "use_gsc": use_gsc, "gsc_placement": placement, "identify": 0,
                                 "i_max": 100.0})
    b_lp, a_lp = _lowpass()
    b_h, a_h = _inverse_model()
    hv = signal.lfilter(b_h, a_h, u["v"])
    gsc_ref = signal.lfilter(b_lp, a_lp, rec["iq_ref"])
    comp_branch = gsc_ref if (use_gsc and placement == 0) else rec["iq_ref"]
    assert np.max(np.abs(rec["iq_ref"])) < 100.0  # the limit is not active here
    np.testing.assert_allclose(rec["eps_d"], comp_branch - hv, rtol=0, atol=1e-12)
    np.testing.assert_allclose(rec["iq_comp"], signal.lfilter(w * b_lp, a_lp, rec["eps_d"]), rtol=0, atol=1e-12)
    np.testing.assert_allclose(rec["iq_ref"], u["iq_c"] + rec["iq_comp"], rtol=0, atol=1e-12)
    eps_id = gsc_ref - hv if use_gsc else rec["eps_d"]
    np.testing.assert_allclose(rec["eps_id"], eps_id, rtol=0, atol=1e-12)
    assert np.max(np.abs(rec["iq_comp"])) > 0.1


@pytest.mark.parametrize("i_max", [7.5, 3.0])
def test_current_limit(observer_fmu, i_max):
    """While limited, iq_ref is the limit, eps_d comes from it, and iq_c + iq_comp lies beyond it."""
    u = _drive(300, amplitude=0.7 * i_max)
    u["iq_c"][50:80] = 1.5 * i_max
    u["iq_c"][150:170] = -1.5 * i_max
    rec = _run(observer_fmu, u, {"i_max": i_max, "identify": 0})
    limited = np.abs(u["iq_c"] + rec["iq_comp"]) >= i_max
    assert limited[50:80].all() and limited[150:170].all()
    assert np.max(np.abs(rec["iq_ref"])) == i_max
    np.testing.assert_array_equal(rec["iq_ref"][limited], np.sign(u["iq_c"][limited]) * i_max)
    np.testing.assert_allclose(rec["iq_ref"][~limited], (u["iq_c"] + rec["iq_comp"])[~limited], rtol=0, atol=1e-12)
    b_lp, a_lp = _lowpass()
    b_h, a_h = _inverse_model()
    eps = signal.lfilter(b_lp, a_lp, rec["iq_ref"]) - signal.lfilter(b_h, a_h, u["v"])
    np.testing.assert_allclose(rec["eps_d"], eps, rtol=0, atol=1e-12)
    np.testing.assert_allclose(rec["iq_comp"], signal.lfilter(0.5 * b_lp, a_lp, rec["eps_d"]), rtol=0, atol=1e-12)


def test_outputs_after_initialization_preview_the_first_sample(observer_fmu):
    s = Slave(observer_fmu, {"iq_c": 1.2, "v": 0.01})
    try:
        preview = s.get(*OUTS)
        s.step(0.0, TS)
        assert s.get(*OUTS) == preview
        assert preview[0] != 1.2  # the compensation acts within the first sample
    finally:
        s.close()


# -- identification in the closed loop of Fig. 7 (M = 3 x 4.55 kg, 0.1 cm step) ----------------

M_TRUE = 3 * M_NOM
D_M = M_TRUE - M_NOM  # 9.1 kg


def closed_loop(controller_fmu, observer_fmu, observer_start: dict, *, D_true: float = D_NOM,
                n: int = 200, x_cmd=lambda k: 1e-3) -> dict[str, np.ndarray]:
    """Gauss-Seidel loop controller -> observer -> plant, plant integrated exactly over each held sample."""
    ctl = Slave(controller_fmu, {"adapt_ffc": True}, name="ctl")
    obs = Slave(observer_fmu, observer_start, name="obs")
    rec = {name: np.empty(n) for name in ("x", "v", "iq_ref", "dM_hat", "dD_hat", "eps_id")}
    x = v = dM = dD = 0.0
    a = D_true / M_TRUE
    decay = math.exp(-a * TS)
    try:
        for k in range(n):
            t = k * TS
            ctl.set(x_cmd=x_cmd(k), x=x, v=v, dM_hat=dM, dD_hat=dD)
            ctl.step(t, TS)
            (iq_c,) = ctl.get("iq_c")
            obs.set(iq_c=iq_c, v=v, x=x)
            obs.step(t, TS)
            iq_ref, dM, dD, eps_id = obs.get("iq_ref", "dM_hat", "dD_hat", "eps_id")
            for name, value in (("x", x), ("v", v), ("iq_ref", iq_ref), ("dM_hat", dM), ("dD_hat", dD),
                                ("eps_id", eps_id)):
                rec[name][k] = value
            v_ss = KT * iq_ref / D_true  # exact response of M dv/dt + D v = Kt iq over the held sample
            x, v = x + v_ss * TS + (v - v_ss) * (1.0 - decay) / a, v_ss + (v - v_ss) * decay
    finally:
        ctl.close()
        obs.close()
    return rec


CASES = {
    "gsc": {"use_gsc": True, "gsc_placement": 0},
    "gsc-identifier-only": {"use_gsc": True, "gsc_placement": 1},
    "no-gsc": {"use_gsc": False},
    "gsc-no-hold-correction": {"use_gsc": True, "hold_correction": False},
}


@pytest.fixture(scope="module")
def mass_runs(controller_fmu, observer_fmu) -> dict[str, dict[str, np.ndarray]]:
    """dM identification (identify = 1) in each G_sc configuration."""
    return {name: closed_loop(controller_fmu, observer_fmu, {"identify": 1, **case}) for name, case in CASES.items()}


def _error(run: dict[str, np.ndarray], k: int = 100) -> float:
    """Relative error of dM_hat at sample k (0.1 s after the step)."""
    return abs(run["dM_hat"][k] - D_M) / D_M


@pytest.mark.parametrize("case", ["gsc", "gsc-identifier-only"])
def test_identifies_the_added_mass_within_one_percent_with_gsc(mass_runs, case):
    assert _error(mass_runs[case]) < 0.01
    assert _error(mass_runs[case], k=10) < 0.01  # already after 10 ms


def test_without_gsc_the_nonideal_differentiator_biases_the_mass(mass_runs):
    """Fig. 7b: with G_sc = 1 the estimate keeps a slight error (the term Kt tau iq_ref of the model error)."""
    with_gsc, without = _error(mass_runs["gsc"]), _error(mass_runs["no-gsc"])
    assert without > 10 * with_gsc
    assert without > 5e-4


def test_the_hold_correction_removes_the_zero_order_hold_bias(mass_runs):
    assert _error(mass_runs["gsc-no-hold-correction"]) > 5 * _error(mass_runs["gsc"])


def test_estimates_are_held_without_excitation(controller_fmu, observer_fmu):
    """At rest (|v| <= excitation) the estimate does not move: zero before the step, constant once settled."""
    run = closed_loop(controller_fmu, observer_fmu, {"identify": 2}, n=400,
                      x_cmd=lambda k: 1e-3 if k >= 20 else 0.0)
    np.testing.assert_array_equal(run["dM_hat"][:20], 0.0)
    settled = np.abs(run["v"]) <= 1e-3
    assert settled[-150:].all()
    np.testing.assert_array_equal(np.diff(run["dM_hat"][-150:]), 0.0)
    assert abs(run["dM_hat"][-1] - D_M) < 0.01 * D_M


@pytest.mark.parametrize("D_true", [D_NOM, D_NOM + 20.0], ids=["same-damping", "damping-plus-20"])
def test_identifies_mass_and_damping_with_gsc(controller_fmu, observer_fmu, D_true):
    run = closed_loop(controller_fmu, observer_fmu, {"identify": 2}, D_true=D_true)
    assert _error(run) < 0.01
    assert abs(run["dD_hat"][100] - (D_true - D_NOM)) < 0.01 * D_NOM


def test_without_gsc_the_damping_estimate_is_wrong(controller_fmu, observer_fmu):
    run = closed_loop(controller_fmu, observer_fmu, {"identify": 2, "use_gsc": False})
    assert abs(run["dD_hat"][100]) > 0.1 * D_NOM   # true dD = 0
    assert _error(run) > 0.01


def test_identifier_equation_is_exact_with_gsc(controller_fmu, observer_fmu):
    """With G_sc the integrated eq. (38) y = dM v + dD (x - x0) holds along the run (it is what RLS fits)."""
    run = closed_loop(controller_fmu, observer_fmu, {"identify": 1})
    eps = run["eps_id"]
    integral = np.cumsum(0.5 * TS * (eps + np.concatenate([[0.0], eps[:-1]])))
    y = KT * (integral + TAU * eps) - KT * 0.5 * TS * run["iq_ref"]
    residual = y - D_M * run["v"]
    assert np.max(np.abs(D_M * run["v"])) > 0.2
    assert np.max(np.abs(residual)) < 1e-3 * np.max(np.abs(D_M * run["v"]))


# -- errors ------------------------------------------------------------------------------------

@pytest.mark.parametrize("start, at, event, h, expected", [
    ({}, 2, {"v": math.nan}, TS, "input v is not finite (nan) at t=0.002 s"),
    ({}, 2, {"iq_c": -math.inf}, TS, "input iq_c is not finite (-inf)"),
    ({}, 2, {}, 5e-4, "communication step 0.0005 s at t=0.002 s is not a whole multiple of the sample "
     "period Ts=0.001 s"),
    ({}, 2, {"w": 2.0}, TS, "w=2.0 must lie in [0, 1]"),
    ({"identify": 3, "gsc_placement": 2, "lam": 0.0}, 0, {}, TS,
     "initialization failed: invalid observer parameters: lam=0.0 must lie in (0, 1]; gsc_placement=2 must be 0 "
     "(command branch) or 1 (identifier only); identify=3 must be 0 (off), 1 (mass) or 2 (mass and damping)"),
], ids=["nan-v", "inf-iq_c", "step-size", "bad-tuned-w", "bad-parameters-at-init"])
def test_errors_are_logged_discards(observer_fmu, start, at, event, h, expected):
    s = Slave(observer_fmu, start)
    try:
        for k in range(at):
            s.set(iq_c=1.0, v=0.01)
            s.step(k * TS, TS)
        before = s.get(*OUTS)
        s.set(**event)
        status, text = s.refused_step(at * TS, h)
        assert status == DISCARD
        assert expected in text
        assert s.get(*OUTS) == before
        assert any(m[1] == "logStatusError" for m in s.messages)
    finally:
        s.close()
