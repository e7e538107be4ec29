"""The observer's pure model module, tested directly (no FMI)."""
from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from scipy import signal

from lpmsm.fmus.observer.lpmsm_observer_model import DisturbanceObserver, ObserverParams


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
])
def test_invalid_parameters_are_named(values, expected):
    with pytest.raises(ValueError) as info:
        replace(ObserverParams(), **values)
    assert expected in str(info.value)


def test_a_retune_applies_the_tunable_parameters():
    o = DisturbanceObserver(ObserverParams())
    o.retune(replace(o.params, w=0.2, i_max=5.0, excitation=0.0))
    assert (o.params.w, o.params.i_max, o.params.excitation) == (0.2, 5.0, 0.0)


def _identify_through_dead_time(n_plant: int, gsc_delay: int, M_true: float = 4.55 + 11.08) -> float:
    """dM_hat after a 1 mm position move of a plant (exact ZOH) whose command arrives n_plant samples late."""
    from scipy.linalg import expm

    p = ObserverParams(w=0.5, identify=1, gsc_placement=1, gsc_delay=gsc_delay)
    Ts, Kt, D = p.Ts, p.Kt, p.D
    aug = np.zeros((3, 3))
    aug[0, 1], aug[1, 1], aug[1, 2] = 1.0, -D / M_true, Kt / M_true
    phi = expm(aug * Ts)
    o = DisturbanceObserver(p)
    x = v = 0.0
    pipe = [0.0] * n_plant
    for k in range(300):
        iq_c = 2.0 * (100.0 * (1e-3 - x)) - 40.0 * v      # a plain PD position loop, volts -> A
        iq_ref, *_, dM, _ = o.step(iq_c, v, x)
        pipe.append(iq_ref)
        iq = pipe.pop(0)
        x, v = phi[0, 0] * x + phi[0, 1] * v + phi[0, 2] * iq, phi[1, 1] * v + phi[1, 2] * iq
    return dM


def test_a_known_dead_time_in_gsc_keeps_the_identification_exact():
    # The experiment of the paper: dM = 11.08 kg with the drive's 2 ms (2-sample) dead time.  The
    # integrated observer equation is exact to O(Ts^2) (trapezoidal integral of v), hence 1e-3.
    assert _identify_through_dead_time(0, 0) == pytest.approx(11.08, rel=1e-3)
    modelled = _identify_through_dead_time(2, 2)
    assert modelled == pytest.approx(11.08, rel=1e-3)
    unmodelled = _identify_through_dead_time(2, 0)     # the dead time left out of G_sc biases the estimate
    assert abs(unmodelled - 11.08) > 10.0 * abs(modelled - 11.08)


def test_gsc_delay_must_be_a_whole_number_of_samples():
    with pytest.raises(ValueError, match=r"gsc_delay=-1 must be a whole number of samples >= 0"):
        ObserverParams(gsc_delay=-1)
