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
