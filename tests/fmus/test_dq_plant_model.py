"""The dq plant's pure model: against the rigid plant, closed forms, an independent integration and itself."""
from __future__ import annotations

import math
import re

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from lpmsm.fmus.plant import lpmsm_dq_plant_model as dq
from lpmsm.fmus.plant import lpmsm_dq_plant_pwm as pwm
from lpmsm.fmus.plant import lpmsm_plant_model as rigid

#: Cogging, friction and PWM off: the parts of the dq plant that the rigid plant does not have.
PLAIN = dict(f_coulomb=0.0, f_static=0.0, cog_amplitude=0.0)
#: A current reversal and a load step, 1 ms samples: 0.3 s of 1 A, -0.5 A, +0.3 A commands.
COMMANDS = [(1.0 if k < 100 else -0.5 if k < 200 else 0.3, 0.3 if k >= 50 else 0.0) for k in range(300)]


def _params(*, drive=None, **kw) -> dq.DqParameters:
    return dq.DqParameters(drive=dq.dq_drive(**(drive or {})), **kw)


def _run(p: dq.DqParameters, commands, ticks: float = 30.0) -> np.ndarray:
    """x, v, iq after each 1 ms sample (1 ms = ``30 / ticks`` steps of ``ticks``, the last one shortened)."""
    d, s = dq.discretize(p), dq.DqState()
    out = []
    for k, (iq, fl) in enumerate(commands):
        done = 0.0
        while done < 30.0 - 1e-9:
            h = min(ticks, 30.0 - done)
            dq.advance(s, d, iq, fl, h)
            done += h
        out.append((s.x, s.v, s.i))
    return np.array(out)


def _rigid(commands, **drive) -> np.ndarray:
    d, s = rigid.discretize(rigid.PlantParameters(**drive)), rigid.PlantState()
    out = []
    for iq, fl in commands:
        rigid.step_ticks(s, d, iq, fl, 30)
        out.append((s.x, s.v, s.i))
    return np.array(out)


def _relative(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Largest deviation of each column relative to that column's peak."""
    return np.max(np.abs(a - b), axis=0) / np.max(np.abs(b), axis=0)


def test_without_the_electrical_angle_it_is_the_rigid_plant():
    """A pole pitch of 1e6 m makes omega_e = pi v / tau_p ~ 1e-7 rad/s: the dq plant is then the rigid plant.

    With cogging, friction and PWM off and Ld = Lq, what the dq plant adds is the cross-coupling of the axes
    through omega_e; without it the q axis runs the rigid plant's operations (the same ZOH matrices, PI and
    floating-point order) and the coupling terms fall below the last bit: the trajectories are bit-identical.
    """
    got = _run(_params(tau_p=1e6, **PLAIN), COMMANDS)
    assert np.array_equal(got, _rigid(COMMANDS))


def test_with_cogging_friction_and_pwm_off_it_follows_the_rigid_plant():
    """The tolerance of the equivalence: the cross-coupling bound (omega_e^2 Ld Lq di / Kp^2), relative to the peak.

    What the dq plant adds to the rigid one here is only the coupling of the axes by the speed voltages. A change
    di of iq makes omega_e Lq di on the d axis, which its PI meets with |id| <= omega_e Lq di / Kp (the
    proportional path acts first); that id puts omega_e Ld id back on the q axis, so |iq - iq_rigid| <=
    omega_e^2 Ld Lq di / Kp^2: 4e-5 A for this test's 0.25 m/s (omega_e = 26 rad/s) and 1.5 A reversal, measured
    1.1e-5 A. x and v integrate that short error and deviate less (measured 4e-9 and 3e-7 of their peaks).
    At the paper's speeds (under 0.07 m/s) the bound is 13 times smaller.
    """
    got = _run(_params(**PLAIN), COMMANDS)
    ref = _rigid(COMMANDS)
    p = dq.DqParameters()
    omega = math.pi * np.max(np.abs(ref[:, 1])) / p.tau_p
    assert omega > 20.0                               # the test reaches speeds where the coupling shows
    bound = omega ** 2 * p.Ld * p.drive.L * 1.5 / p.drive.Kp ** 2 / np.max(np.abs(ref[:, 2]))
    rel = _relative(got, ref)
    assert np.all(rel < bound), (rel, bound)
    assert rel[2] > 1e-3 * bound                      # the coupling is there: not the rigid plant itself


@pytest.mark.parametrize("ideal", [False, True], ids=["current-loop", "ideal-current-loop"])
@pytest.mark.parametrize("ticks", [1.0, 1.5, 2.5, 30 / 7, 7.0])
def test_how_a_step_is_split_does_not_change_the_trajectory(ticks, ideal):
    """Average model (or ideal current loop) with cogging and friction on: steps of 1 to 7 ticks against 1 ms steps.

    The held terms are set at the tick instants whatever the step, so whole-tick splits run the same operations
    (bit-identical) and partial ticks differ by the rounding of the split intervals (1e-12 of the peak; measured
    below 1e-13). 1.5 ticks is the rate sweeps' 1/20000 s.
    """
    p = _params(drive={"ideal_current_loop": ideal})
    ref = _run(p, COMMANDS)
    got = _run(p, COMMANDS, ticks)
    if ticks == int(ticks):
        assert np.array_equal(got, ref)
    else:
        assert np.all(_relative(got, ref) < 1e-12)


def _ideal(**kw) -> tuple[dq.DqDiscretization, dq.DqState]:
    p = _params(drive={"ideal_current_loop": True, **kw.pop("drive", {})}, **kw)
    return dq.discretize(p), dq.DqState()


def test_below_the_static_friction_the_mover_stays_exactly_at_rest():
    """A 2.4 N push against 2.5 N of static friction: v stays exactly 0 and x exactly where it was (no chatter)."""
    d, s = _ideal(cog_amplitude=0.0)
    s.x = 1.234e-4
    for _ in range(3000):
        dq.advance(s, d, 0.0, -2.4, 1.0)
        assert (s.x, s.v, s.stuck) == (1.234e-4, 0.0, True)
    assert s.f_fr == pytest.approx(2.4, rel=1e-9)   # the friction (positive against +x) holds the push toward +x


def test_above_it_the_mover_breaks_away_and_slides_with_coulomb_friction():
    """A 3 N push (D = 0): from rest it accelerates at (3 - 2) / M, exactly (a constant force over every tick)."""
    d, s = _ideal(cog_amplitude=0.0, drive={"D": 0.0})
    dq.advance(s, d, 0.0, -3.0, 300.0)
    t = 0.01
    assert s.v == pytest.approx((3.0 - 2.0) / 4.55 * t, rel=1e-9)
    assert s.x == pytest.approx((3.0 - 2.0) / 4.55 * t * t / 2, rel=1e-9)


def test_a_sliding_mover_stops_where_coulomb_friction_stops_it_and_stays():
    """v0 = 5 mm/s, no force, D = 0: it stops after M v0 / f_c = 11.4 ms at x = M v0^2 / (2 f_c), then stays.

    The stop falls inside a tick, where the friction that ends the tick at rest is applied: the distance is
    exact to the part of one tick's motion that the held force misplaces, below v0 T = 1.7e-7 m.
    """
    d, s = _ideal(cog_amplitude=0.0, drive={"D": 0.0})
    v0 = 5e-3
    s.v = v0
    dq.advance(s, d, 0.0, 0.0, 600.0)
    assert s.v == 0.0 and s.stuck
    assert s.x == pytest.approx(4.55 * v0 ** 2 / (2 * 2.0), abs=v0 / 30000)
    x_stop = s.x
    dq.advance(s, d, 0.0, 0.0, 600.0)
    assert (s.x, s.v) == (x_stop, 0.0)


def test_cogging_against_an_independent_integration():
    """Cogging of 2 N, friction off: the mover oscillates in a cogging well; against scipy's solve_ivp (rtol 1e-10).

    The force is held over each tick (first order in T), so the error is of order one tick's change of the force:
    1e-4 of the 2 mm start over 0.2 s (measured 4.1e-5).
    """
    d, s = _ideal(f_coulomb=0.0, f_static=0.0, cog_phase=math.pi)   # F = -2 sin(2 pi x / tau_p): a well at x = 0
    s.x = 2e-3
    k = 2 * math.pi / 0.03

    def rhs(_, y):
        return [y[1], (-2.0 * math.sin(k * y[0]) - 56.875 * y[1]) / 4.55]

    t = np.arange(1, 201) * 1e-3
    ref = solve_ivp(rhs, (0, 0.2), [2e-3, 0.0], t_eval=t, rtol=1e-10, atol=1e-14).y[0]
    got = []
    for _ in t:
        dq.advance(s, d, 0.0, 0.0, 30.0)
        got.append(s.x)
    assert np.max(np.abs(np.array(got) - ref)) < 1e-4 * 2e-3


def test_the_pwm_tables_are_the_exact_pulse_responses():
    """Interpolated pulse responses against the exact ZOH of the pulse (matrix exponential), for odd pulse lengths.

    Tolerance 1e-5 of the response to a whole-tick pulse: linear interpolation between 64 lengths of a response
    whose curvature over a tick is that of exp(-R t / L), T R / L = 0.07.
    """
    drive = dq.dq_drive()
    T = 1 / 30000
    tab = pwm.tables(drive, 2e-3, T, V_dc=300.0)
    full = rigid.zoh(drive, T)[1][4]                 # iq per volt over a whole tick
    for r in (0.013, 0.37, 0.5, 0.8123, 0.999):
        phi_rest = rigid.zoh(drive, (1 - r) * T)[0]
        g = rigid.zoh(drive, r * T)[1]
        end_iq = g[4]
        start_iq = phi_rest[7] * g[2] + phi_rest[8] * g[4]
        pos = r * pwm.GRID
        j = int(pos)
        interp = lambda tb, sl: tb[j][2] + (pos - j) * sl[j][2]   # noqa: E731
        assert interp(tab.end, tab.end_slope) == pytest.approx(end_iq, abs=1e-5 * full)
        assert interp(tab.start, tab.start_slope) == pytest.approx(start_iq, abs=1e-5 * full)


def test_pwm_follows_the_average_model_at_the_carrier_extremes():
    """Without dead time, the PWM plant's currents at the ticks (carrier peak and valley) follow the average model.

    Symmetric PWM samples the ripple where it crosses its mean, so over a 1 A step and its reversal iq at each
    1 ms sample is the average model's within 1e-4 A (measured 1.8e-5 A); the position, which integrates the
    force of the ripple between the samples, within 2e-3 of its peak (measured 3.7e-4).
    """
    commands = [(1.0 if k < 20 else -1.0, 0.0) for k in range(40)]
    avg = _run(_params(**PLAIN), commands)
    sw = _run(_params(pwm=True, t_dead=0.0, **PLAIN), commands)
    assert np.max(np.abs(sw[:, 2] - avg[:, 2])) < 1e-4
    assert np.max(np.abs(sw[:, 0] - avg[:, 0])) < 2e-3 * np.max(np.abs(avg[:, 0]))


def test_the_dead_time_costs_the_classical_voltage():
    """Mover held, current vector on phase a's axis (theta = pi/2, i_a = -iq, i_b = i_c = iq/2), iq* = 1 A.

    Each leg loses V_dc t_d f_carrier = 9 V against its current's sign, which is -4/3 x 9 = -12 V on the q axis;
    in steady state the q PI's integrator holds R iq + 12 V (without dead time R iq = 4.255 V). Within 0.5 %
    (measured: 4.2562 V and 11.991 V), the ripple's share in what the samples see.
    """
    out = {}
    for t_dead in (0.0, 2e-6):
        p = _params(pwm=True, t_dead=t_dead, f_static=1e6, f_coulomb=0.0, cog_amplitude=0.0)
        d, s = dq.discretize(p), dq.DqState()
        s.x = 0.015                                  # theta = pi x / tau_p = pi / 2
        dq.advance(s, d, 1.0, 0.0, 600.0)            # 20 ms
        assert s.v == 0.0 and s.i == pytest.approx(1.0, abs=0.02)
        out[t_dead] = s.w
    R = dq.dq_drive().R
    assert out[0.0] == pytest.approx(R, rel=0.005)
    assert out[2e-6] - out[0.0] == pytest.approx(4 / 3 * 300 * 2e-6 * 15000, rel=0.005)


def test_pwm_takes_only_whole_ticks():
    d, s = dq.discretize(_params(pwm=True)), dq.DqState()
    dq.advance(s, d, 1.0, 0.0, 3.0)
    before = (s.x, s.v, s.i, s.tick)
    with pytest.raises(dq.PlantParameterError, match="with pwm on, a communication step must be a whole number"):
        dq.advance(s, d, 1.0, 0.0, 1.5)
    assert (s.x, s.v, s.i, s.tick) == before


def test_ideal_current_loop_is_the_command_with_id_zero():
    d, s = _ideal(f_coulomb=0.0, f_static=0.0, cog_amplitude=0.0)
    dq.advance(s, d, 9.0, 0.0, 30.0)
    assert (s.i, s.i_d) == (7.5, 0.0)               # clamped to i_max
    r = rigid.discretize(rigid.PlantParameters(ideal_current_loop=True))
    rs = rigid.PlantState()
    rigid.step_ticks(rs, r, 9.0, 0.0, 30)
    assert (s.x, s.v) == (rs.x, rs.v)


def test_reluctance_force_with_saliency():
    """Ld != Lq: thrust Kt iq + 3/2 (pi/tau_p)(Ld - Lq) id iq."""
    p = _params(Ld=3e-3)
    d, s = dq.discretize(p), dq.DqState()
    s.i, s.i_d = 2.0, -0.5
    assert dq.thrust(d, s) == pytest.approx(35.44 * 2.0 + 1.5 * math.pi / 0.03 * 1e-3 * -0.5 * 2.0, rel=1e-12)


@pytest.mark.parametrize("kw, message", [
    (dict(f_coulomb=3.0, f_static=2.0), "f_static=2.0 (expected >= f_coulomb=3.0)"),
    (dict(tau_p=0.0), "tau_p=0.0 (expected a finite number > 0)"),
    (dict(Ld=math.nan), "Ld=nan (expected a finite number > 0)"),
    (dict(cog_amplitude=-1.0), "cog_amplitude=-1.0 (expected a finite number >= 0)"),
    (dict(cog_harmonic=0), "cog_harmonic=0 (expected an integer >= 1)"),
    (dict(t_dead=1e-4), "t_dead=0.0001 (expected below one tick, 1/30000 s)"),
    (dict(drive=dq.PlantParameters(Ke=20.0)), "Ke=20.0 (expected 2/3 Kt"),
])
def test_bad_parameters_are_named(kw, message):
    with pytest.raises(dq.PlantParameterError, match=re.escape(message)):
        dq.discretize(dq.DqParameters(**kw))


def test_phase_currents_are_the_inverse_park_transform():
    """i_x = id cos(theta - k) - iq sin(theta - k), k = 0, 2 pi/3, -2 pi/3; they sum to 0 (isolated star)."""
    d, s = dq.discretize(_params()), dq.DqState()
    s.x, s.i, s.i_d = 0.0123, 1.3, -0.2
    theta = math.pi * s.x / 0.03
    expected = [s.i_d * math.cos(theta - k) - s.i * math.sin(theta - k) for k in (0.0, 2 * math.pi / 3, -2 * math.pi / 3)]
    got = dq.phase_currents(d, s)
    assert got == pytest.approx(expected, abs=1e-15)
    assert abs(sum(got)) < 1e-15
