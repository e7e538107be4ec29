"""Unit tests of the plant's pure model module (no FMI)."""
from __future__ import annotations

import math
import time
from dataclasses import replace

import numpy as np
import pytest
from scipy.linalg import expm

from lpmsm.fmus.plant import lpmsm_plant_model as pm


def test_default_electrical_parameters_cancel_the_pi_zero():
    p = pm.PlantParameters()
    assert p.R / p.L == pytest.approx(p.Ki / p.Kp, rel=1e-12)      # 2127.66 rad/s
    assert p.Kp / p.L == pytest.approx(5000.0)                      # current-loop bandwidth [rad/s]
    assert p.Ke == pytest.approx(2.0 / 3.0 * p.Kt)
    assert p.Kp * p.i_max + p.Ki / p.f_ci / 2 * p.i_max < p.u_max   # a full step does not saturate


@pytest.mark.parametrize("change, message", [
    ({"M": 0.0}, "M=0.0 (expected > 0)"),
    ({"D": -1.0}, "D=-1.0 (expected >= 0)"),
    ({"Kt": math.inf}, "Kt=inf (expected a finite number)"),
    ({"L": math.nan, "u_max": -1.0}, "L=nan (expected a finite number); u_max=-1.0 (expected > 0)"),
    ({"f_ci": 0}, "f_ci=0 (expected a positive integer in Hz)"),
])
def test_invalid_parameters_are_all_named(change, message):
    with pytest.raises(pm.PlantParameterError, match="invalid plant parameters: ") as info:
        replace(pm.PlantParameters(), **change).check()
    assert message in str(info.value)


@pytest.mark.parametrize("ideal", [False, True])
def test_tick_matrices_are_the_matrix_exponential(ideal):
    p = pm.PlantParameters(ideal_current_loop=ideal)
    d = pm.discretize(p)
    A, B = pm._system(p)
    n = A.shape[0]
    phi = np.array(d.phi).reshape(3, 3)[:n, :n]
    assert np.allclose(phi, expm(A * d.T), rtol=1e-14, atol=1e-16)
    assert d.kp_tustin == pytest.approx(p.Kp + p.Ki / p.f_ci / 2)
    assert d.ki_T == pytest.approx(p.Ki / p.f_ci)


@pytest.mark.parametrize("change", [{}, {"ideal_current_loop": True}, {"L": 1e-5, "R": 0.05},
                                    {"M": 1000.0, "D": 0.0}, {"Ke": 0.0}])
@pytest.mark.parametrize("ticks", [1.0, 0.37, 1e-4])   # the plant exponentiates over at most one tick
def test_numpy_expm_matches_scipy(change, ticks):
    """The plant's own scaling-and-squaring exponential (it ships without scipy) against scipy's Pade,
    on the plant's augmented matrices; L = 10 uH makes ||A T|| about 82, forcing 9 squarings."""
    p = replace(pm.PlantParameters(), **change)
    A, B = pm._system(p)
    n, m = B.shape
    aug = np.zeros((n + m, n + m))
    aug[:n, :n], aug[:n, n:] = A, B
    dt = ticks / p.f_ci
    ref = expm(aug * dt)
    assert np.allclose(pm.expm(aug * dt), ref, rtol=1e-13, atol=1e-15 * np.max(np.abs(ref)))


@pytest.mark.parametrize("step, expected", [(1 / 3000, 10.0), (1e-3, 30.0), (1 / 30000, 1.0)])
def test_ticks_snap_to_integers(step, expected):
    assert pm.ticks_in(step, 30000) == expected


def test_ticks_keep_fractions():
    assert pm.ticks_in(1 / 7000, 30000) == pytest.approx(30 / 7, rel=1e-15)


@pytest.mark.parametrize("pieces", [[30], [1] * 30, [2.5] * 12, [0.3, 29.7], [30 / 7] * 7, [7.25, 0.75, 22]])
def test_splitting_a_millisecond_does_not_change_the_result(pieces):
    d = pm.discretize(pm.PlantParameters())
    ref, s = pm.PlantState(), pm.PlantState()
    for _ in range(10):
        pm.advance(ref, d, 2.0, 0.5, 30.0)
        for piece in pieces:
            pm.advance(s, d, 2.0, 0.5, piece)
    assert (s.tick, s.frac) == (ref.tick, 0.0) == (300, 0.0)
    for name in ("x", "v", "i", "w", "u"):
        assert getattr(s, name) == pytest.approx(getattr(ref, name), rel=1e-12, abs=1e-18)


@pytest.mark.parametrize("iq_ref, f_load, ticks, message", [
    (math.nan, 0.0, 1.0, "non-finite input: iq_ref=nan A"),
    (0.0, -math.inf, 1.0, "f_load=-inf N"),
    (0.0, 0.0, 0.0, "communication step of 0.0 ticks (expected > 0)"),
])
def test_advance_refuses_bad_arguments_before_changing_the_state(iq_ref, f_load, ticks, message):
    d = pm.discretize(pm.PlantParameters())
    s = pm.PlantState()
    with pytest.raises(pm.PlantParameterError, match=message.replace("(", r"\(").replace(")", r"\)")):
        pm.advance(s, d, iq_ref, f_load, ticks)
    assert (s.x, s.v, s.i, s.tick) == (0.0, 0.0, 0.0, 0)


def test_measured_outputs_quantize_and_key_noise_by_instant():
    s = pm.PlantState()
    s.x, s.v, s.tick = 3.4e-6, 0.01, 90
    assert pm.measured_outputs(s, quantize=True, resolution=1e-6, sigma_x=0, sigma_v=0, seed=0) == (3e-6, 0.01)
    s.x = -3.6e-6
    assert pm.measured_outputs(s, quantize=True, resolution=1e-6, sigma_x=0, sigma_v=0, seed=0)[0] == -4e-6
    noisy = dict(quantize=False, resolution=1e-6, sigma_x=1e-6, sigma_v=1e-3)
    a = pm.measured_outputs(s, seed=5, **noisy)
    assert pm.measured_outputs(s, seed=5, **noisy) == a
    assert pm.measured_outputs(s, seed=6, **noisy) != a
    s.tick += 1
    assert pm.measured_outputs(s, seed=5, **noisy) != a


def test_cost_of_one_millisecond():
    """Printed, not asserted: the cost of 30 ticks (one 1 ms communication step) in the pure model."""
    d = pm.discretize(pm.PlantParameters())
    s = pm.PlantState()
    n = 2000
    t0 = time.perf_counter()
    for _ in range(n):
        pm.advance(s, d, 1.0, 0.0, 30.0)
    per_ms = (time.perf_counter() - t0) / n
    print(f"plant model: {per_ms * 1e6:.1f} us per 1 ms step (30 ticks), {per_ms / 30 * 1e6:.2f} us per tick")
    assert s.tick == 30 * n
