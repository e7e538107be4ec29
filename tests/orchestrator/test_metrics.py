"""Metrics against closed-form responses."""
from __future__ import annotations

import math

import numpy as np
import pytest

from lpmsm.orchestrator import metrics as M
from lpmsm.orchestrator.scenario import MetricSpec, VarRef

T = np.linspace(0.0, 1.0, 200001)
TAU = 0.02


def first_order(t, start=0.0, a=1e-3):
    return np.where(t >= start, a * (1 - np.exp(-(t - start) / TAU)), 0.0)


def test_rise_time_of_a_first_order_lag_is_tau_ln10():
    assert M.rise_time_90(T, first_order(T), target=1e-3) == pytest.approx(TAU * math.log(10), rel=1e-6)
    # from a later start, measured from that start
    assert M.rise_time_90(T, first_order(T, 0.2), target=1e-3, start=0.2) == pytest.approx(TAU * math.log(10), rel=1e-6)
    assert math.isnan(M.rise_time_90(T, 0.5 * first_order(T), target=1e-3))  # never reaches 90 %


def test_overshoot_of_an_underdamped_second_order_step():
    zeta, wn = 0.3, 50.0
    wd = wn * math.sqrt(1 - zeta**2)
    y = 1 - np.exp(-zeta * wn * T) * (np.cos(wd * T) + zeta / math.sqrt(1 - zeta**2) * np.sin(wd * T))
    assert M.overshoot(T, y, target=1.0) == pytest.approx(math.exp(-math.pi * zeta / math.sqrt(1 - zeta**2)), rel=1e-6)
    assert M.peak(T, y) == pytest.approx(1 + math.exp(-math.pi * zeta / math.sqrt(1 - zeta**2)), rel=1e-6)
    assert M.overshoot(T, first_order(T), target=1e-3) == 0.0


def test_two_norm_of_an_exponential_error():
    e = 1e-3 * np.exp(-T / TAU)  # int e^2 dt = 1e-6 * tau / 2 (to e^-100)
    assert M.tracking_error_2norm(T, e) == pytest.approx(1e-3 * math.sqrt(TAU / 2), rel=1e-6)
    assert M.tracking_error_2norm(T, e, start=TAU) == pytest.approx(1e-3 * math.sqrt(TAU / 2) * math.exp(-1), rel=1e-6)


def test_dip_and_restore_of_a_load_response():
    # y = -A (t - t0) e^{-(t - t0)/tau} after a disturbance at t0: dip A tau / e at t0 + tau
    t0, a = 0.1, 1.0
    s = np.clip(T - t0, 0.0, None)
    y = -a * s * np.exp(-s / TAU)
    assert M.max_dip(T, y, start=t0) == pytest.approx(a * TAU / math.e, rel=1e-6)
    assert M.dip_time(T, y, start=t0) == pytest.approx(TAU, abs=1e-5)
    # restore: s e^{-s/tau} = 0.1 tau / e after the peak; solve by bisection independently
    lo, hi = TAU, 20 * TAU
    for _ in range(100):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if mid * math.exp(-mid / TAU) > 0.1 * TAU / math.e else (lo, mid)
    assert M.restore_time(T, y, start=t0) == pytest.approx(lo, rel=1e-5)


def test_final_and_window():
    y = first_order(T)
    assert M.final(T, y) == pytest.approx(1e-3, rel=1e-9)
    assert M.final(T, y, stop=TAU) == pytest.approx(1e-3 * (1 - math.exp(-1)), rel=1e-4)


@pytest.mark.parametrize("kind, unit, expected", [("rise_time_90", "m", "s"), ("overshoot", "m", "1"),
                                                  ("tracking_error_2norm", "m", "m*s^0.5"), ("peak", "A", "A"),
                                                  ("max_dip", None, ""), ("restore_time", None, "s")])
def test_metric_units(kind, unit, expected):
    assert M.metric_unit(kind, unit) == expected


def test_compute_dispatches_with_the_spec_options():
    spec = MetricSpec(label="r", kind="rise_time_90", signal=VarRef(unit="p", var="x"), target=1e-3, start=0.0)
    assert M.compute(spec, T, first_order(T)) == pytest.approx(TAU * math.log(10), rel=1e-6)


# --------------------------------------------------------------------------- envelope ratio and peak rate

SIGMA, OMEGA = 5.0, 300.0


def oscillation(t, sigma, start=0.0, a=1.0):
    """A mode ``a e^(-sigma (t - start)) sin(omega (t - start))`` from ``start``."""
    s = np.clip(t - start, 0.0, None)
    return a * np.exp(-sigma * s) * np.sin(OMEGA * s)


@pytest.mark.parametrize("sigma", [SIGMA, -SIGMA, 0.0])
def test_envelope_ratio_of_a_mode_is_its_growth_over_half_the_window(sigma):
    # the envelope peaks near the start of each half: r = e^(-sigma (stop - start)/2) within a period
    r = M.envelope_ratio(T, oscillation(T, sigma), start=0.2, stop=0.6)
    assert r == pytest.approx(math.exp(-sigma * 0.2), rel=0.05)


def test_envelope_ratio_default_window_ends_at_the_last_sample_and_target_shifts_the_reference():
    y = oscillation(T, SIGMA)
    assert M.envelope_ratio(T, y, start=0.2) == pytest.approx(math.exp(-SIGMA * 0.4), rel=0.05)
    assert M.envelope_ratio(T, 2.5 + y, target=2.5, start=0.2) == pytest.approx(
        M.envelope_ratio(T, y, start=0.2), rel=1e-9)
    assert M.envelope_ratio(T, 2.5 + y, start=0.2) > 0.85  # measured from 0, the offset hides the decay


def test_envelope_ratio_of_a_clamped_limit_cycle_is_one():
    y = np.clip(oscillation(T, -40.0, a=1e-3), -7.5, 7.5)  # grows until the current limit holds it (0.22 s)
    assert M.envelope_ratio(T, y, start=0.3, stop=0.7) == 1.0


def test_envelope_ratio_ignores_rounding_noise_and_flags_divergence():
    t = np.linspace(0.0, 1.0, 1001)
    y = np.exp(-50 * t)  # 1e-11 at 0.5 s, then held at rounding noise 1e-18 with random sign changes
    y[t > 0.5] = 1e-18 * np.where(np.arange(np.sum(t > 0.5)) % 3, 1.0, -2.0)
    assert M.envelope_ratio(t, y, start=0.6, stop=1.0) == 0.0  # both halves at noise: 0, not 2
    assert M.envelope_ratio(t, y, start=0.3, stop=1.0) == 0.0  # the late half only noise
    y2 = np.zeros_like(t)
    y2[t >= 0.8] = 1e-3
    assert M.envelope_ratio(t, y2, start=0.6, stop=1.0) == math.inf  # grows from rest
    assert M.envelope_ratio(t, np.zeros_like(t), start=0.6) == 0.0
    y3 = np.exp(t)
    y3[-1] = math.inf
    assert M.envelope_ratio(t, y3, start=0.5) == math.inf
    assert math.isnan(M.envelope_ratio(t, y3, start=2.0))  # empty window


def test_peak_rate_of_a_ramp_and_a_sine():
    t = np.linspace(0.0, 1.0, 1001)
    assert M.peak_rate(t, 3.0 * t) == pytest.approx(3.0, rel=1e-9)
    assert M.peak_rate(t, -np.sin(20 * t)) == pytest.approx(20.0, rel=1e-3)
    held = np.where(t >= 0.5, 2.0, 0.0)  # a step of 2 between samples 1 ms apart: 2000 per second
    assert M.peak_rate(t, held) == pytest.approx(2000.0, rel=1e-9)
    assert M.peak_rate(t, held, start=0.6) == 0.0
    assert math.isnan(M.peak_rate(t, held, start=2.0))


@pytest.mark.parametrize("kind, unit, expected", [("envelope_ratio", "A", "1"), ("peak_rate", "A", "A/s"),
                                                  ("peak_rate", None, "1/s")])
def test_units_of_the_stability_and_rate_metrics(kind, unit, expected):
    assert M.metric_unit(kind, unit) == expected


def test_compute_passes_the_target_to_envelope_ratio():
    spec = MetricSpec(label="env", kind="envelope_ratio", signal=VarRef(unit="p", var="x"), target=2.5, start=0.2)
    assert M.compute(spec, T, 2.5 + oscillation(T, SIGMA)) == pytest.approx(math.exp(-SIGMA * 0.4), rel=0.05)
