"""The two-mass plant's pure model against closed forms and against the rigid plant."""
from __future__ import annotations

import math

import numpy as np
import pytest

from lpmsm.fmus.plant import lpmsm_plant_model as rigid
from lpmsm.fmus.two_mass import lpmsm_two_mass_model as tm

M3 = 3 * 4.55   # Fig. 7's mass


def _params(**kw) -> tm.TwoMassParameters:
    drive = {k: kw.pop(k) for k in list(kw) if k in rigid.PlantParameters.__slots__}
    return tm.TwoMassParameters(drive=rigid.PlantParameters(**{"M": M3, **drive}), **kw)


def test_the_defaults_put_figure_7s_added_mass_on_the_spring():
    p = _params()
    assert (p.m_motor, p.m_load) == pytest.approx((4.55, 9.1), rel=1e-12)
    w, zeta = tm.resonance(p)
    assert w == pytest.approx(math.sqrt(2e5 * M3 / (4.55 * 9.1)), rel=1e-12)
    assert w / (2 * math.pi) == pytest.approx(40.87, abs=0.01)
    assert zeta == pytest.approx(0.1926, abs=1e-3)


@pytest.mark.parametrize("c", [0.0, 300.0])
def test_free_response_is_the_damped_oscillator_of_the_coupling(c):
    """D = 0, no force: the deflection d = x1 - x2 is a free damped oscillator at omega_r, the centre of mass rests.

    d(t) = d0 exp(-zeta w t) (cos(wd t) + zeta/sqrt(1 - zeta^2) sin(wd t)), wd = w sqrt(1 - zeta^2), exact at
    every tick (the ZOH of a linear system with zero input is its exact flow): checked to 1e-9 of d0.
    """
    p = _params(D=0.0, c=c, ideal_current_loop=True)
    d = tm.discretize(p)
    s = tm.TwoMassState()
    d0 = 1e-4
    s.x_load = -d0
    w, zeta = tm.resonance(p)
    wd = w * math.sqrt(1 - zeta ** 2)
    got, t = [], []
    for k in range(1, 3001):   # 0.1 s, four periods
        tm.step_ticks(s, d, 0.0, 0.0, 1)
        got.append(s.x - s.x_load)
        t.append(k / 30000)
        assert p.m_motor * s.x + p.m_load * s.x_load == pytest.approx(-p.m_load * d0, abs=1e-12)
    t = np.array(t)
    expected = d0 * np.exp(-zeta * w * t) * (np.cos(wd * t) + zeta / math.sqrt(1 - zeta ** 2) * np.sin(wd * t))
    assert np.max(np.abs(np.array(got) - expected)) < 1e-9 * d0
    # and the frequency as a zero-crossing count would measure it
    crossings = t[1:][np.sign(got[1:]) != np.sign(got[:-1])]
    period = 2 * (crossings[-1] - crossings[0]) / (len(crossings) - 1)
    assert 2 * math.pi / period == pytest.approx(wd, rel=2e-3)   # crossings located to one tick in 0.1 s


def test_a_very_stiff_spring_is_the_rigid_plant():
    """k = 1e9 N/m: the motor follows the rigid plant of the same total mass, within the spring's deflection.

    The coupling's own mode (2.9 kHz) is damped with zeta = 0.7, as a stiff joint is.  The coupling passes the force m2 a to the load, so the deflection is about m2 F / (M k) and the motor sits
    (m2/M) of it ahead of the centre of mass; an undamped step response at most doubles it.  With F = Kt iq,
    |iq| <= 2 A and a command reversal (a force change of 4 A Kt), |x1 - x_rigid| <= 2 (m2/M)^2 Kt 4 A / k.
    """
    k = 1e9
    mu = 4.55 * 9.1 / M3
    p = _params(k=k, c=2 * 0.7 * math.sqrt(k * mu))   # the stiff coupling's mode damped (zeta = 0.7)
    d, dr = tm.discretize(p), rigid.discretize(p.drive)
    s, sr = tm.TwoMassState(), rigid.PlantState()
    bound = 2 * (p.m_load / M3) ** 2 * p.drive.Kt * 4.0 / k
    worst = 0.0
    for iq, f_load, ticks in ((2.0, 0.0, 300), (-2.0, 0.0, 300), (0.5, 3.0, 600)):
        for _ in range(ticks // 30):
            tm.step_ticks(s, d, iq, f_load, 30)
            rigid.step_ticks(sr, dr, iq, f_load, 30)
            worst = max(worst, abs(s.x - sr.x))
            # the back-EMF sees the motor's velocity, which runs ahead of the centre of mass while the coupling
            # settles after each command change (measured: 3.6e-5 A at 1 ms, 8e-7 A at 3 ms)
            assert s.i == pytest.approx(sr.i, abs=1e-4)
            v_cm = (p.m_motor * s.v + p.m_load * s.v_load) / M3
            assert v_cm == pytest.approx(sr.v, abs=1e-6)   # measured below 2e-7 m/s
    assert worst < bound   # measured 3.1e-8 m, the quasi-static (m2/M) m2 F / (M k); bound 1.26e-7 m
    assert abs(s.x) > 5e3 * bound    # the plant moved far more than the tolerance (0.66 mm)


@pytest.mark.parametrize("kw, message", [
    (dict(load_fraction=1.0), r"load_fraction=1.0 \(expected 0 < load_fraction < 1\)"),
    (dict(load_fraction=0.0), r"load_fraction=0.0"),
    (dict(k=0.0), r"k=0.0 \(expected a finite number > 0 N/m\)"),
    (dict(c=-1.0), r"c=-1.0 \(expected a finite number >= 0 N s/m\)"),
    (dict(c=math.nan, M=-1.0), r"M=-1.0 \(expected > 0\); c=nan"),
])
def test_invalid_parameters_are_each_named(kw, message):
    with pytest.raises(tm.PlantParameterError, match=message):
        tm.discretize(_params(**kw))
