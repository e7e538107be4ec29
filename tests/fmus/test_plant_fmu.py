"""The LpmsmPlant FMU through fmpy, against closed-form and independently computed responses."""
from __future__ import annotations

import math

import numpy as np
import pytest
from fmpy import read_model_description
from scipy.signal import cont2discrete

from fmpy_slave import Slave

M, D, KT = 4.55, 56.875, 35.44
KP, KI, L, R = 10.0, 21276.6, 2e-3, 4.25532
KE = 2.0 / 3.0 * KT
FS = 30000          # current-controller rate [Hz]
T = 1.0 / FS


def run(fmu, h_ticks, n_ms, profile, start=None, events=None, outputs=("x", "v", "iq", "f_e")):
    """Run the plant with steps of ``h_ticks``/30000 s for ``n_ms`` ms; sample the outputs at every 1 ms.

    ``profile(ms)`` gives ``(iq_ref, f_load)`` held over millisecond ``ms``;
    ``events[ms]`` is a dict of parameters set at the start of millisecond ``ms``.
    ``h_ticks`` may be a fraction p/q of ticks, given as a tuple (p, q).
    """
    p, q = h_ticks if isinstance(h_ticks, tuple) else (h_ticks, 1)
    per_ms = 30 * q // p              # steps per millisecond (30 ticks)
    assert per_ms * p == 30 * q, "the step must divide 1 ms"
    h = p / (q * FS)
    s = Slave(fmu, start)
    rows = []
    try:
        for ms in range(n_ms):
            if events and ms in events:
                s.set(**events[ms])
            iq_ref, f_load = profile(ms)
            for j in range(per_ms):
                s.set(iq_ref=iq_ref, f_load=f_load)
                s.step((ms * per_ms + j) * h, h)
            rows.append(s.get(*outputs))
    finally:
        s.close()
    return np.array(rows)


def ideal_response(x0, v0, force, m, t):
    """Eq. (1) for a constant net force ``Kt iq - f_load`` [N] over ``t`` [s] from (x0 [m], v0 [m/s])."""
    a = D / m
    g = -np.expm1(-a * t)                       # 1 - exp(-a t)
    v = v0 * (1 - g) + force / D * g
    x = x0 + v0 * g / a + force / D * (t - g / a)
    return x, v


def test_outputs_declare_no_direct_feedthrough(plant_fmu):
    md = read_model_description(str(plant_fmu))
    assert sorted(u.variable.name for u in md.outputs) == ["f_e", "iq", "v", "x"]
    assert all(u.dependencies == [] for u in md.outputs)


@pytest.mark.parametrize("ideal", [False, True])
def test_outputs_valid_right_after_initialization(plant_fmu, ideal):
    """At rest at x = 0 (the declared start values, initial = exact), whatever the first command."""
    s = Slave(plant_fmu, {"iq_ref": 2.0, "ideal_current_loop": ideal})
    try:
        assert s.get("x", "v", "iq", "f_e") == [0.0, 0.0, 0.0, 0.0]
    finally:
        s.close()


def test_ideal_current_loop_matches_eq1_including_a_mass_change(plant_fmu):
    """Exact ZOH integration: only rounding separates the FMU from the closed form."""
    iq, fl, m2 = 1.2, 3.0, 3 * M
    out = run(plant_fmu, 30, 200, lambda ms: (iq, fl), start={"ideal_current_loop": True},
              events={100: {"M": m2}})
    t = np.arange(1, 201) * 1e-3
    force = KT * iq - fl
    x1, v1 = ideal_response(0.0, 0.0, force, M, t[:100])
    x2, v2 = ideal_response(x1[-1], v1[-1], force, m2, t[100:] - t[99])
    x_ref, v_ref = np.concatenate([x1, x2]), np.concatenate([v1, v2])
    ex = np.max(np.abs(out[:, 0] - x_ref)) / np.max(np.abs(x_ref))
    ev = np.max(np.abs(out[:, 1] - v_ref)) / np.max(np.abs(v_ref))
    print(f"ideal loop vs eq. (1): max rel error x {ex:.2e}, v {ev:.2e}")
    assert ex < 1e-12 and ev < 1e-12
    assert np.all(out[:, 2] == iq) and np.allclose(out[:, 3], KT * iq, rtol=1e-15)


def _pi_tustin():
    """Difference equation of G_ci(s) = Kp + Ki/s by scipy's bilinear transform: u_k = b0 e_k + b1 e_k-1 + u_k-1."""
    num, den, _ = cont2discrete(([KP, KI], [1.0, 0.0]), T, method="bilinear")
    num, den = np.ravel(num) / den[0], np.ravel(den) / den[0]
    assert np.allclose(den, [1.0, -1.0])
    return num[0], num[1]


def discrete_loop(i_cmd, f_load, n_ticks, ke=KE):
    """Independent sampled-data reference: scipy ZOH of [x, v, i] and scipy's Tustin PI, per tick."""
    A = np.array([[0, 1, 0], [0, -D / M, KT / M], [0, -ke / L, -R / L]])
    B = np.array([[0, 0], [0, -1 / M], [1 / L, 0]])
    Ad, Bd, *_ = cont2discrete((A, B, np.eye(3), np.zeros((3, 2))), T, method="zoh")
    b0, b1 = _pi_tustin()
    z, e_prev, u_prev, rows = np.zeros(3), 0.0, 0.0, []
    for _ in range(n_ticks):
        e = i_cmd - z[2]
        u = b0 * e + b1 * e_prev + u_prev
        z = Ad @ z + Bd @ np.array([u, f_load])
        e_prev, u_prev = e, u
        rows.append(z.copy())
    return np.array(rows)


def test_current_loop_step_matches_sampled_data_recursion(plant_fmu):
    """Per tick, the FMU's current loop is the Tustin PI on the exactly discretized R-L-EMF plant."""
    n = 300                                   # 10 ms at 30 kHz
    out = run(plant_fmu, 1, 10, lambda ms: (2.0, 0.5), outputs=("x", "v", "iq"))
    # run() samples each 1 ms; compare those instants (every 30th tick) with the reference
    ref = discrete_loop(2.0, 0.5, n)[29::30]
    err = np.max(np.abs(out - ref), axis=0) / np.max(np.abs(ref), axis=0)
    print(f"current loop vs independent recursion: max rel error x,v,iq = {err}")
    assert np.all(err < 1e-12)


def test_current_loop_step_against_continuous_closed_loop(plant_fmu):
    """With Ke = 0 and R/L = Ki/Kp the continuous loop is first order, i = I (1 - exp(-Kp t / L)).

    The sampled loop (30 kHz, no computation delay) deviates from it by O(T): its
    63 % time must lie within one sample period of L/Kp = 200 us.
    """
    h = 1
    s = Slave(plant_fmu, {"Ke": 0.0})
    i = []
    try:
        for k in range(60):
            s.set(iq_ref=1.0)
            s.step(k * T, h * T)
            i.append(s.get("iq")[0])
    finally:
        s.close()
    i = np.array(i)
    t = np.arange(1, 61) * T
    k63 = np.argmax(i >= 1 - math.exp(-1))
    # linear interpolation of the 63 % crossing between ticks
    t63 = t[k63 - 1] + (1 - math.exp(-1) - i[k63 - 1]) / (i[k63] - i[k63 - 1]) * T
    dev = np.max(np.abs(i - (1 - np.exp(-KP / L * t))))
    print(f"current loop: t63 = {t63 * 1e6:.1f} us (continuous {L / KP * 1e6:.0f} us), "
          f"max |i - continuous| = {dev:.3f} A per A, i(2 ms) = {i[-1]:.6f}")
    assert abs(t63 - L / KP) < T
    assert abs(i[-1] - 1.0) < 1e-4


@pytest.mark.parametrize("h_ticks", [1, 10, 30, (5, 2), (30, 7)],
                         ids=["1/30000", "1/3000", "1/1000", "1/12000", "1/7000"])
def test_same_trajectory_for_any_step(plant_fmu, h_ticks):
    """Inputs held on a 1 ms grid and a mid-run mass change: the 1 ms samples do not depend on the step.

    Whole-tick steps give the same floating-point operations, hence identical
    numbers; steps ending between ticks (2.5 and 30/7 ticks) are integrated
    exactly over the pieces, which changes only the rounding.
    """
    def profile(ms):
        return (3.0 if ms < 20 else -1.5), (0.0 if ms < 30 else 2.0)
    events = {25: {"M": 2 * M}}
    ref = run(plant_fmu, 30, 50, profile, events=events)
    out = run(plant_fmu, h_ticks, 50, profile, events=events)
    err = np.max(np.abs(out - ref), axis=0) / np.max(np.abs(ref), axis=0)
    print(f"step {h_ticks} ticks vs 1 ms: max rel diff x,v,iq,f_e = {err}")
    assert np.all(err < 1e-12)


def test_quantization_to_encoder_resolution(plant_fmu):
    out = run(plant_fmu, 30, 40, lambda ms: (0.5, 0.0), start={"quantize": True},
              outputs=("x", "x_true"))
    counts = out[:, 0] / 1e-6
    assert np.all(np.abs(counts - np.round(counts)) < 1e-6)
    assert np.all(np.abs(out[:, 0] - out[:, 1]) <= 0.5e-6 * (1 + 1e-9))
    assert np.any(out[:, 0] != out[:, 1]) and len(np.unique(counts.round())) > 10


def test_noise_reproducible_with_seed_and_independent_of_step(plant_fmu):
    start = {"sigma_x": 2e-6, "sigma_v": 1e-4, "noise_seed": 11}
    outs = ("x", "v", "x_true", "v_true")
    a = run(plant_fmu, 30, 400, lambda ms: (0.3, 0.0), start=start, outputs=outs)
    b = run(plant_fmu, 10, 400, lambda ms: (0.3, 0.0), start=start, outputs=outs)
    c = run(plant_fmu, 30, 400, lambda ms: (0.3, 0.0), start={**start, "noise_seed": 12}, outputs=outs)
    assert np.array_equal(a, b)
    assert not np.array_equal(a[:, :2], c[:, :2])
    # 400 samples: the sample std has a relative standard error of 1/sqrt(800) = 3.5 %; allow 5 sigma
    assert np.std(a[:, 0] - a[:, 2]) == pytest.approx(2e-6, rel=0.18)
    assert np.std(a[:, 1] - a[:, 3]) == pytest.approx(1e-4, rel=0.18)


@pytest.mark.parametrize("ideal", [False, True])
def test_current_limit(plant_fmu, ideal):
    """A 20 A command is clamped to i_max = 7.5 A; lowering the tunable limit mid-run takes effect.

    A heavy mass (1000 kg) keeps the back-EMF ramp small: the PI follows a ramp
    disturbance of the voltage with a lag error of Ke*(dv/dt)/Ki, about 0.05 A at
    the nominal mass at full current, 3e-4 A here.
    """
    out = run(plant_fmu, 30, 40, lambda ms: (20.0, 0.0), start={"ideal_current_loop": ideal, "M": 1000.0},
              events={20: {"i_max": 5.0}}, outputs=("iq", "f_e"))
    assert np.max(out[:, 0]) <= 7.5 + 1e-9
    assert out[19, 0] == pytest.approx(7.5, abs=2e-3)
    assert out[-1, 0] == pytest.approx(5.0, abs=2e-3)
    assert out[-1, 1] == pytest.approx(KT * out[-1, 0], rel=1e-15)


def test_variable_steps_within_each_millisecond(plant_fmu):
    """Irregular steps (0.3, 7.25 and 22.45 ticks, summing to 1 ms) land on the 1 ms trajectory."""
    def profile(ms):
        return (2.0 if ms < 10 else -1.0), 0.5
    ref = run(plant_fmu, 30, 20, profile)
    s = Slave(plant_fmu)
    rows = []
    try:
        for ms in range(20):
            for start, ticks in ((0.0, 0.3), (0.3, 7.25), (7.55, 22.45)):
                s.set(**dict(zip(("iq_ref", "f_load"), profile(ms))))
                s.step(ms * 1e-3 + start * T, ticks * T)
            rows.append(s.get("x", "v", "iq", "f_e"))
    finally:
        s.close()
    err = np.max(np.abs(np.array(rows) - ref), axis=0) / np.max(np.abs(ref), axis=0)
    print(f"irregular steps vs 1 ms: max rel diff x,v,iq,f_e = {err}")
    assert np.all(err < 1e-12)
