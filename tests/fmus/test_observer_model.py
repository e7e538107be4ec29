"""The observer's pure model module, tested directly (no FMI)."""
from __future__ import annotations

import numpy as np
import pytest
from scipy import signal

from fmus.observer.lpmsm_observer_model import DisturbanceObserver, ObserverParams


def test_filter_coefficients_are_the_tustin_transforms():
    p = ObserverParams(tau=2e-3, Ts=5e-4, M=6.0, D=40.0, Kt=30.0)
    b, a = signal.bilinear([1.0], [p.tau, 1.0], fs=1.0 / p.Ts)
    b0, a1 = p.lowpass()
    np.testing.assert_allclose([b0, b0, a1], [b[0], b[1], a[1]], rtol=1e-13)
    b, a = signal.bilinear([p.M / p.Kt, p.D / p.Kt], [p.tau, 1.0], fs=1.0 / p.Ts)
    np.testing.assert_allclose(p.inverse_model(), [b[0], b[1], a[1]], rtol=1e-13)


def test_a_preview_does_not_change_the_state():
    o, ref = DisturbanceObserver(ObserverParams(identify=2)), DisturbanceObserver(ObserverParams(identify=2))
    for k in range(30):
        args = (np.sin(k / 5.0), 0.02 * np.cos(k / 9.0), 1e-4 * k)
        o.step(*args, commit=False)
        assert o.step(*args) == ref.step(*args)


@pytest.mark.parametrize("values, expected", [
    ({"M": 0.0}, "M=0.0 must be > 0"),
    ({"tau": float("inf")}, "tau=inf must be a finite number"),
    ({"w": -0.1}, "w=-0.1 must lie in [0, 1]"),
    ({"lam": 1.5}, "lam=1.5 must lie in (0, 1]"),
    ({"excitation": -1.0, "D": -2.0}, "D=-2.0 must be >= 0; excitation=-1.0 must be >= 0"),
    ({"identify": 5}, "identify=5 must be 0 (off), 1 (mass) or 2 (mass and damping)"),
    ({"gsc_placement": 3}, "gsc_placement=3 must be 0 (command branch) or 1 (identifier only)"),
    ({"mass": 1.0}, "unknown observer parameters ['mass']"),
])
def test_invalid_parameters_are_named(values, expected):
    with pytest.raises(ValueError) as info:
        ObserverParams().changes(**values)
    assert expected in str(info.value)


def test_only_tunable_parameters_can_be_retuned():
    o = DisturbanceObserver(ObserverParams())
    o.retune(o.params.changes(w=0.2, i_max=5.0, excitation=0.0))
    assert o.params.w == 0.2
    with pytest.raises(ValueError, match="parameter identify is fixed after initialization"):
        o.retune(o.params.changes(identify=2))
