"""TwoDofController through fmpy: the design library's discrete transfer functions, timing, online FFC weights, errors."""
from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import signal

from fmpy_slave import Slave, run_samples
from lpmsm.fmus.controller import lpmsm_controller_filters as design

TS = 1e-3
KVP = design.velocity_gain(design.PlantEstimate(), 200.0)
MU_DR = design.reference_pole(0.05)
KPP, KPI = 11.7927, 300.7061
DISCARD = 2


def _drive(n: int, seed: int = 3) -> dict[str, np.ndarray]:
    """Input sequences: a command with steps and a ramp, and x, v that are not the closed loop's."""
    rng = np.random.default_rng(seed)
    k = np.arange(n)
    x_cmd = 1e-3 * (k >= 5) + 2e-6 * np.clip(k - 60, 0, None) - 5e-4 * (k >= 120)
    x = 1e-3 * (1.0 - np.exp(-k / 30.0)) * (k >= 5) + 1e-6 * rng.standard_normal(n)
    v = 1e-2 * np.sin(k / 11.0) + 1e-4 * rng.standard_normal(n)
    return {"x_cmd": x_cmd, "x": x, "v": v}


def _run(fmu, inputs: dict[str, np.ndarray], start: dict | None = None, outs=("iq_c", "x_ref", "e_x"),
         name: str = "ctl") -> dict[str, np.ndarray]:
    return run_samples(fmu, inputs, outs, start, name=name, Ts=TS)


def _reference(x_cmd, x, v, M=4.55, D=56.875, Kx=100.0, Kv=0.1):
    """iq_c and x_ref from scipy.signal.lfilter of the design library's Tustin coefficients."""
    plant = design.PlantEstimate()
    b_dr, a_dr = design.tustin(*design.reference_model_continuous(MU_DR), TS)
    b_fc, a_fc = design.tustin(*design.ffc_continuous(plant, KVP, MU_DR, M=M, D=D), TS)
    b_pc, a_pc = signal.bilinear([KPP, KPI], [1.0, 0.0], fs=1.0 / TS)
    x_ref = signal.lfilter(b_dr, a_dr, x_cmd)
    v_star = signal.lfilter(b_pc, a_pc, Kx * (x_ref - x)) + signal.lfilter(b_fc, a_fc, Kx * x_cmd)
    return KVP * (v_star - Kx * Kv * v), x_ref


def test_defaults_are_the_papers_design(controller_fmu):
    s = Slave(controller_fmu)
    try:
        Kvp, mu_dr, Kpp, Kpi, Ts, w = s.get("Kvp", "mu_dr", "Kpp", "Kpi", "Ts", "w")
    finally:
        s.close()
    assert Kvp == pytest.approx(2.407, abs=5e-4)
    assert mu_dr == pytest.approx(77.7944, abs=5e-5)
    assert (Kpp, Kpi, Ts, w) == (11.7927, 300.7061, 1e-3, 0.5)


def test_matches_the_discrete_transfer_functions(controller_fmu):
    u = _drive(200)
    rec = _run(controller_fmu, u)
    iq_ref, x_ref_ref = _reference(u["x_cmd"], u["x"], u["v"])
    assert np.max(np.abs(iq_ref)) > 1.0  # a meaningful signal
    np.testing.assert_allclose(rec["x_ref"], x_ref_ref, rtol=0, atol=1e-12 * np.max(np.abs(x_ref_ref)))
    np.testing.assert_allclose(rec["iq_c"], iq_ref, rtol=0, atol=1e-12 * np.max(np.abs(iq_ref)))
    np.testing.assert_array_equal(rec["e_x"], rec["x_ref"] - u["x"])


def test_adapted_feedforward_uses_the_equivalent_mass_and_damping(controller_fmu):
    """adapt_ffc: M_eq = M + (1-w) dM_hat, D_eq = D + (1-w) dD_hat in eq. (11)."""
    u = _drive(150)
    n = len(u["x_cmd"])
    u.update(dM_hat=np.full(n, 9.1), dD_hat=np.full(n, 12.0))
    rec = _run(controller_fmu, u, {"adapt_ffc": True, "w": 0.25})
    iq_ref, _ = _reference(u["x_cmd"], u["x"], u["v"], M=4.55 + 0.75 * 9.1, D=56.875 + 0.75 * 12.0)
    np.testing.assert_allclose(rec["iq_c"], iq_ref, rtol=0, atol=1e-12 * np.max(np.abs(iq_ref)))
    plain = _run(controller_fmu, u, {"adapt_ffc": False})  # without adaptation the inputs are ignored
    np.testing.assert_allclose(plain["iq_c"], _reference(u["x_cmd"], u["x"], u["v"])[0], rtol=0,
                               atol=1e-12 * np.max(np.abs(iq_ref)))


@pytest.mark.parametrize("how", ["identified-mass-input", "tuned-mass-parameter"])
def test_changing_the_feedforward_weights_online_keeps_the_filter_state_consistent(controller_fmu, how):
    """After M_eq changes at sample K, iq_c equals the Tustin filter of the new G_fc run from the start.

    M_eq changes either through the input dM_hat (adapt_ffc on) or by setting the tunable parameter M
    during the run. The jump at K is only the change of the transfer function; a single transposed-form
    biquad whose coefficients are recomputed at K while keeping its state would not match (checked
    here too, so the test can tell the two realizations apart).
    """
    n, K = 160, 40
    u = _drive(n)
    s = Slave(controller_fmu, {"adapt_ffc": how == "identified-mass-input"}, name="ctl")
    iq_c = np.empty(n)
    try:
        for k in range(n):
            s.set(**{key: float(val[k]) for key, val in u.items()})
            if k == K:
                s.set(**({"dM_hat": 9.1} if how == "identified-mass-input" else {"M": 4.55 + 0.5 * 9.1}))
            s.step(k * TS, TS)
            iq_c[k] = s.get("iq_c")[0]
    finally:
        s.close()
    old, _ = _reference(u["x_cmd"], u["x"], u["v"])
    new, _ = _reference(u["x_cmd"], u["x"], u["v"], M=4.55 + 0.5 * 9.1)
    scale = np.max(np.abs(new))
    np.testing.assert_allclose(iq_c[:K], old[:K], rtol=0, atol=1e-12 * scale)
    np.testing.assert_allclose(iq_c[K:], new[K:], rtol=0, atol=1e-12 * scale)

    # the naive realization: one DF2T biquad of G_fc, coefficients swapped at K, state kept
    plant = design.PlantEstimate()
    b0, a0 = design.tustin(*design.ffc_continuous(plant, KVP, MU_DR), TS)
    b1, a1 = design.tustin(*design.ffc_continuous(plant, KVP, MU_DR, M=4.55 + 0.5 * 9.1), TS)
    u_v = 100.0 * u["x_cmd"]
    y_a, z = signal.lfilter(b0, a0, u_v[:K], zi=np.zeros(2))
    y_b, _ = signal.lfilter(b1, a1, u_v[K:], zi=z)
    naive_ff = np.concatenate([y_a, y_b])
    exact_ff = np.concatenate([signal.lfilter(b0, a0, u_v)[:K], signal.lfilter(b1, a1, u_v)[K:]])
    assert np.max(np.abs(KVP * (naive_ff - exact_ff))) > 1e-3 * scale


def test_output_is_the_sample_of_the_inputs_set_before_the_step(controller_fmu):
    """Timing contract: no extra delay; after initialization the outputs preview sample 0."""
    s = Slave(controller_fmu, {"x_cmd": 1e-3, "v": 0.02})
    try:
        preview = s.get("iq_c", "x_ref", "e_x")
        s.step(0.0, TS)
        first = s.get("iq_c", "x_ref", "e_x")
        assert preview == first
        iq0, _ = _reference(np.array([1e-3]), np.array([0.0]), np.array([0.02]))
        assert first[0] == pytest.approx(iq0[0], rel=1e-12)
        held = s.get("iq_c")
        s.step(TS, TS)  # same inputs: sample 1 of the same step command
        s.set(x=4e-4)
        s.step(2 * TS, TS)
        iq, _ = _reference(np.full(3, 1e-3), np.array([0.0, 0.0, 4e-4]), np.full(3, 0.02))
        assert s.get("iq_c")[0] == pytest.approx(iq[2], rel=1e-12)  # x set before step 2 acts at step 2
        assert held[0] != iq[2]
    finally:
        s.close()


@pytest.mark.parametrize("start, at, event, h, expected", [
    ({}, 2, {"x": math.nan}, TS, "input x is not finite (nan) at t=0.002 s"),
    ({}, 2, {"dM_hat": math.inf}, TS, "input dM_hat is not finite (inf)"),
    ({}, 2, {}, 2.5e-3, "communication step 0.0025 s at t=0.002 s is not a whole multiple of the sample "
     "period Ts=0.001 s"),
    ({}, 2, {"Kvp": -1.0}, TS, "Kvp=-1.0 must be a positive finite number"),
    ({"adapt_ffc": True}, 2, {"dM_hat": -20.0}, TS,
     "adapted equivalent mass M_eq = M + (1-w) dM_hat = -5.45 kg is not positive"),
    ({"w": 1.5, "Kt": 0.0}, 0, {}, TS, "initialization failed: invalid controller parameters: Kt=0.0 must be a "
     "positive finite number; w=1.5 must lie in [0, 1]"),
], ids=["nan-x", "inf-dM_hat", "step-size", "bad-tuned-gain", "negative-M_eq", "bad-parameters-at-init"])
def test_errors_are_logged_discards(controller_fmu, start, at, event, h, expected):
    s = Slave(controller_fmu, start)
    try:
        for k in range(at):
            s.set(x_cmd=1e-3)
            s.step(k * TS, TS)
        before = s.get("iq_c", "x_ref", "e_x")
        s.set(**event)
        status, text = s.refused_step(at * TS, h)
        assert status == DISCARD
        assert expected in text
        assert s.get("iq_c", "x_ref", "e_x") == before
        assert any(m[1] == "logStatusError" for m in s.messages)
    finally:
        s.close()


def test_a_refused_step_leaves_the_state_untouched(controller_fmu):
    u = _drive(30)
    clean = _run(controller_fmu, u, name="clean")
    s = Slave(controller_fmu, name="faulty")
    try:
        for k in range(30):
            s.set(**{key: float(val[k]) for key, val in u.items()})
            if k == 10:
                s.set(v=math.nan)
                assert s.refused_step(k * TS, TS)[0] == DISCARD
                s.set(v=float(u["v"][k]))
            s.step(k * TS, TS)
        assert s.get("iq_c")[0] == clean["iq_c"][-1]
    finally:
        s.close()
