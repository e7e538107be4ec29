"""The identifier ahead of the controller (issue 13, section 2): the model and the ParameterIdentifier FMU.

The model is checked against the observer's own identifier on the same commands and measurements: where
the new command drops out of the integrated equation (G_sc with the hold correction, or a known dead time
in G_sc) both give the same estimate for the same sample, to rounding (1e-12 kg against estimates of 1 to
10 kg: a few ulps of the RLS's ~20 operations per sample, accumulated over 400 samples); with G_sc = 1 the
identifier uses the command held at t_k and the two differ.  The FMU is then checked to be that model.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from lpmsm.fmus.observer.lpmsm_observer_model import DisturbanceObserver, ObserverParams, ParameterIdentifier
from lpmsm.fmus.plant import lpmsm_plant_model as pm

from fmpy_slave import Slave

TS = 1e-3
DISCARD = 2


def _closed_loop(n: int = 400, **params):
    """A PD position loop on the 3M plant (its 30 kHz current loop), the observer between: per sample the
    previous command, v, x, and the observer's estimates; the identifier model fed alongside."""
    d = pm.discretize(pm.PlantParameters(M=13.65))
    s = pm.PlantState()
    p = ObserverParams(w=0.5, **params)
    obs, ident = DisturbanceObserver(p), ParameterIdentifier(p)
    rows, iq_prev = [], 0.0
    for k in range(n):
        x, v = s.x, s.v
        ahead = ident.step(iq_prev, v, x)
        iq_c = 2.0 * (100.0 * (1e-3 - x)) - 40.0 * v
        iq_ref, *_, dM, dD = obs.step(iq_c, v, x)
        rows.append((iq_prev, v, x, dM, dD, *ahead))
        iq_prev = iq_ref
        pm.advance(s, d, iq_ref, 0.0, 30.0)
    return np.array(rows)


@pytest.mark.parametrize("params", [{"gsc_placement": 1}, {"gsc_placement": 0}, {"identify": 2},
                                    {"gsc_delay": 1}, {"gsc_delay": 2}, {"gsc_placement": 0, "gsc_delay": 2}],
                         ids=["gsc-identifier", "gsc-command-branch", "mass-and-damping", "delay-1", "delay-2",
                              "branch-delay-2"])
def test_it_gives_the_observers_estimate_of_the_same_sample(params):
    r = _closed_loop(**params)
    assert r[-1, 3] == pytest.approx(9.1, rel=0.02)                 # the estimate is the 3M plant's dM
    np.testing.assert_allclose(r[:, 5], r[:, 3], rtol=0, atol=1e-12)  # dM_hat
    np.testing.assert_allclose(r[:, 6], r[:, 4], rtol=0, atol=1e-9)   # dD_hat (kg/s, estimates up to ~1e2)


def test_with_gsc_1_it_takes_the_command_held_at_the_sample():
    """G_sc = 1: the new command would stay in y_k with weight Kt tau; the identifier takes the held one
    (the observer the new one), so the two differ, and both still identify the 3M plant's 9.1 kg."""
    r = _closed_loop(use_gsc=False)
    assert np.max(np.abs(r[:, 5] - r[:, 3])) > 0.1
    assert r[-1, 5] == pytest.approx(9.1, rel=0.05) and r[-1, 3] == pytest.approx(9.1, rel=0.05)


def test_the_first_sample_sees_a_drive_at_rest():
    ident = ParameterIdentifier(ObserverParams())
    assert ident.step(123.0, 0.0, 0.0) == (0.0, 0.0)      # iq_prev of the first sample is ignored
    ident2 = ParameterIdentifier(ObserverParams())
    ident2.step(-7.0, 0.0, 0.0)
    assert ident.step(0.5, 0.02, 1e-5) == ident2.step(0.5, 0.02, 1e-5)


def test_a_preview_does_not_advance_the_state():
    a, b = ParameterIdentifier(ObserverParams()), ParameterIdentifier(ObserverParams())
    for k in range(50):
        u = (0.1 * k, 0.002 * k, 1e-5 * k * k)
        assert a.step(*u, commit=False) == b.step(*u)
        a.step(*u)
    assert a.step(1.0, 0.1, 0.01) == b.step(1.0, 0.1, 0.01)


# ------------------------------------------------------------------------------------------ the FMU

def test_the_fmu_is_the_model(identifier_fmu):
    r = _closed_loop(n=200)
    s = Slave(identifier_fmu, {}, name="ident")
    try:
        for k, (iq_prev, v, x, *_ ) in enumerate(r):
            s.set(iq_ref=float(iq_prev), v=float(v), x=float(x))
            s.step(k * TS, TS)
            assert s.get("dM_hat", "dD_hat") == [r[k, 5], r[k, 6]], k   # bit for bit
    finally:
        s.close()


def test_a_step_of_more_than_one_sample_is_refused(identifier_fmu):
    s = Slave(identifier_fmu, {}, name="ident2")
    try:
        s.set(iq_ref=0.5, v=0.01, x=1e-5)
        s.step(0.0, TS)
        before = s.get("dM_hat")
        status, text = s.refused_step(TS, 2 * TS)
        assert status == DISCARD
        assert "communication step of 2 samples: the identifier takes the command of the previous sample" in text
        assert s.get("dM_hat") == before
        s.step(TS, TS)                                          # the run goes on at one sample per step
    finally:
        s.close()


def test_bad_parameters_are_refused_at_every_step(identifier_fmu):
    s = Slave(identifier_fmu, {"identify": 5}, name="ident3")
    try:
        status, text = s.refused_step(0.0, TS)
        assert status == DISCARD and "identify=5 must be 0 (off), 1 (mass) or 2 (mass and damping)" in text
    finally:
        s.close()
