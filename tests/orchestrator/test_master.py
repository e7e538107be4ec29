"""The scheduler against mock units: order, hold, sampling, Jacobi lag, delay, events, recording, tick by tick."""
from __future__ import annotations

from fractions import Fraction

import pytest

from lpmsm.orchestrator.errors import Interrupted, TerminationRequest, TimingError
from lpmsm.orchestrator.master import Action, Drive, Link, Master, Plan

BASE = Fraction(1, 1000)


class Mock:
    """A unit whose output after ``step(t, h)`` is ``f(t, h, inputs)``; logs every call."""

    def __init__(self, name, f=None, initial=-1.0, log=None):
        self.name = name
        self.f = f or (lambda t, h, u: t)
        self.value = initial
        self.log = [] if log is None else log
        self.seen = []

    def bind(self, inputs, outputs):
        self.inputs, self.outs = tuple(inputs), tuple(outputs)

    def outputs(self):
        return [self.value for _ in self.outs]

    def step(self, t, h, inputs):
        inputs = tuple(inputs)
        self.seen.append((t, h, inputs))
        self.log.append(("step", self.name, t))
        self.value = self.f(t, h, inputs)
        return [self.value for _ in self.outs]

    def set_value(self, var, value, t):
        self.log.append(("set", self.name, var, value, t))


def ticks(unit):
    """Inputs seen by ``unit`` keyed by tick."""
    return {round(t / float(BASE)): u for t, h, u in unit.seen}


def run(plan, units, observers=()):
    master = Master({u.name: u for u in units}, plan)
    return master, master.run(observers)


def plan(steps, links=(), algorithm="gauss-seidel", stop=12, **kw):
    return Plan(base=BASE, stop=stop, steps=tuple(steps), algorithm=algorithm, links=tuple(links), **kw)


LINK = Link(src_unit="a", src_var="y", dst_unit="b", dst_var="u")


# ----------------------------------------------------------------------------- order and lag
@pytest.mark.parametrize("algorithm, order, expected", [
    # a outputs its step's start time t_j (initial -1); b samples a at tick k
    ("gauss-seidel", ("a", "b"), lambda k: k * 0.001),                      # newest: same tick
    ("gauss-seidel", ("b", "a"), lambda k: (k - 1) * 0.001 if k else -1.0),  # a steps after b: previous tick
    ("jacobi", ("a", "b"), lambda k: (k - 1) * 0.001 if k else -1.0),        # before the tick
    ("jacobi", ("b", "a"), lambda k: (k - 1) * 0.001 if k else -1.0),
])
def test_same_rate_order_and_jacobi_lag(algorithm, order, expected):
    a, b = Mock("a"), Mock("b")
    run(plan([(n, 1) for n in order], [LINK], algorithm), [a, b])
    seen = ticks(b)
    assert sorted(seen) == list(range(12))
    for k, (u,) in seen.items():
        assert u == pytest.approx(expected(k), abs=1e-15), k


@pytest.mark.parametrize("algorithm", ["gauss-seidel", "jacobi"])
def test_multirate_hold_and_sampling(algorithm):
    """Slow b (every 3 ticks) samples fast a at its own instants; fast a holds b's output between b's steps."""
    a = Mock("a", f=lambda t, h, u: t)              # a: its step start time
    b = Mock("b", f=lambda t, h, u: 100 + t)        # b: 100 + its step start time
    links = [LINK, Link(src_unit="b", src_var="y", dst_unit="a", dst_var="u")]
    run(plan([("a", 1), ("b", 3)], links, algorithm), [a, b])
    assert sorted(ticks(b)) == [0, 3, 6, 9]
    for k, (u,) in ticks(b).items():              # sampling of the fast unit
        want = k * 0.001 if algorithm == "gauss-seidel" else ((k - 1) * 0.001 if k else -1.0)
        assert u == pytest.approx(want, abs=1e-15)
    for k, (u,) in ticks(a).items():              # zero-order hold of the slow unit
        last_b = (k // 3) * 3                     # b's last step at or before k ...
        if algorithm == "jacobi" or k % 3 == 0:   # ... strictly before k when b steps after a in the tick
            last_b = last_b - 3 if k % 3 == 0 else last_b
        want = 100 + last_b * 0.001 if last_b >= 0 else -1.0
        assert u == pytest.approx(want, abs=1e-12), k


# ----------------------------------------------------------------------------- delay
@pytest.mark.parametrize("algorithm, order", [("gauss-seidel", ("a", "b")), ("gauss-seidel", ("b", "a")),
                                              ("jacobi", ("a", "b"))])
@pytest.mark.parametrize("rates, delay", [((1, 1), 3), ((2, 3), 5), ((3, 2), 4), ((1, 4), 6)])
def test_delay_shifts_the_delivered_signal_exactly(algorithm, order, rates, delay):
    """With delay D the consumer at tick k gets what the undelayed connection gave at tick k - D."""
    steps = dict(zip(("a", "b"), rates))
    stop = 48

    def probe(d):
        a = Mock("a", f=lambda t, h, u: round(t * 1000) + 0.5)  # distinct value per step
        b = Mock("b")
        b_plain = Mock("b_plain")
        links = [Link(src_unit="a", src_var="y", dst_unit="b", dst_var="u", delay=d),
                 Link(src_unit="a", src_var="y", dst_unit="b_plain", dst_var="u")]
        order_ = [(n, steps[n]) for n in order] + [("b_plain", 1)]
        if algorithm == "gauss-seidel" and order[0] == "b":
            order_ = [("b_plain", 1)] + [(n, steps[n]) for n in order]
        run(plan(order_, links, algorithm, stop=stop), [a, b, b_plain])
        return {k: u for k, (u,) in ticks(b).items()}, {k: u for k, (u,) in ticks(b_plain).items()}

    delayed, undelayed_every_tick = probe(delay)
    assert delayed
    for k, value in delayed.items():
        want = undelayed_every_tick[k - delay] if k - delay >= 0 else -1.0
        assert value == want, (k, value, want)


def test_delay_explicit_values_gauss_seidel():
    """a every tick outputs its start time; b every tick reads it through a 3-tick delay: t_{k-3}, -1 before."""
    a, b = Mock("a"), Mock("b")
    run(plan([("a", 1), ("b", 1)], [Link(src_unit="a", src_var="y", dst_unit="b", dst_var="u", delay=3)]), [a, b])
    got = [u for _, _, (u,) in b.seen]
    assert got == pytest.approx([-1, -1, -1, 0.0, 0.001, 0.002, 0.003, 0.004, 0.005, 0.006, 0.007, 0.008], abs=1e-15)


def test_gain_and_offset():
    a, b = Mock("a"), Mock("b")
    link = Link(src_unit="a", src_var="y", dst_unit="b", dst_var="u", gain=-2.0, offset=0.5)
    run(plan([("a", 1), ("b", 1)], [link], stop=4), [a, b])
    assert [u for _, _, (u,) in b.seen] == pytest.approx([-2 * t + 0.5 for t in (0, 0.001, 0.002, 0.003)])


def test_external_input_sampled_at_the_consumer_instants():
    b = Mock("b")
    drive = Drive(dst_unit="b", dst_var="u", fn=lambda t: 10 * t)
    run(plan([("b", 4)], drives=(drive,), stop=12), [b])
    assert [(t, u) for t, _, (u,) in b.seen] == [(0.0, 0.0), (0.004, 0.04), (0.008, 0.08)]


# ----------------------------------------------------------------------------- events and recording
def test_event_applies_before_the_steps_of_its_tick():
    log = []
    a = Mock("a", log=log)
    b = Mock("b", log=log)
    actions = (Action(tick=6, unit="b", var="M", value=2.0), Action(tick=4, unit="a", var="K", value=1))
    run(plan([("a", 3), ("b", 2)], stop=9, actions=actions), [a, b])
    # tick 4: only b is due; the event on a (tick 4) precedes b's step at tick 4
    i_set_a = log.index(("set", "a", "K", 1, 0.004))
    assert log[i_set_a + 1] == ("step", "b", 0.004)
    assert log[i_set_a - 1] == ("step", "a", 0.003)
    i_set_b = log.index(("set", "b", "M", 2.0, 0.006))
    assert log[i_set_b + 1:i_set_b + 3] == [("step", "a", 0.006), ("step", "b", 0.006)]


class Rows:
    def __init__(self):
        self.rows = []

    def start(self, columns):
        self.columns = tuple(columns)

    def observe(self, t, row):
        self.rows.append((t, tuple(row)))


def test_recorder_rows_after_the_steps_stamped_with_the_next_tick():
    a = Mock("a", f=lambda t, h, u: t + h)  # a's output after step(t, h) is its end time
    rec = Rows()
    run(plan([("a", 1)], stop=12, record=(("a", "y"),), record_every=4), [a], [rec])
    assert rec.columns == ("a.y",)
    assert [t for t, _ in rec.rows] == [0.0, 0.004, 0.008, 0.012]
    assert [r[0] for _, r in rec.rows] == pytest.approx([-1.0, 0.004, 0.008, 0.012], abs=1e-15)


def test_time_stamps_are_exact_over_a_million_ticks():
    base = Fraction(1, 30000)
    a = Mock("a", f=lambda t, h, u: t)
    rec = Rows()
    stop = 1_200_000
    master = Master({"a": a}, Plan(base=base, stop=stop, steps=(("a", 30000),), record=(("a", "y"),),
                                   record_every=30000))
    master.run([rec])
    assert [t for t, _ in rec.rows] == [float(n) for n in range(41)]
    assert [t for t, _, _ in a.seen] == [float(n) for n in range(40)]


def test_last_step_is_shortened_to_the_stop_time():
    a = Mock("a")
    _, stats = run(plan([("a", 4)], stop=10), [a])
    assert [(t, h) for t, h, _ in a.seen] == [(0.0, 0.004), (0.004, 0.004), (0.008, 0.002)]
    assert stats.steps == {"a": 3}
    assert stats.ticks_done == 10


def test_steps_counted_per_unit():
    a, b = Mock("a"), Mock("b")
    _, stats = run(plan([("a", 1), ("b", 3)], stop=30), [a, b])
    assert stats.steps == {"a": 30, "b": 10}


def test_incommensurate_rates_are_refused():
    with pytest.raises(TimingError, match=r"too fine to run: the schedule repeats only every \d+ ticks"):
        Master({"a": Mock("a"), "b": Mock("b")}, plan([("a", 1009), ("b", 1013)], stop=10**7))


def test_unit_error_stops_the_run_and_stats_tell_how_far():
    class Boom(RuntimeError):
        pass

    def f(t, h, u):
        if t >= 0.005:
            raise Boom("at 5 ms")
        return t

    a = Mock("a", f=f)
    master = Master({"a": a}, plan([("a", 1)], stop=12))
    with pytest.raises(Boom):
        master.run()
    assert master.stats.steps == {"a": 5}
    assert master.stats.ticks_done == 5
    assert master.time == 0.005


# ----------------------------------------------------------------------------- ending early
@pytest.mark.parametrize("algorithm", ["gauss-seidel", "jacobi"])
def test_a_pending_signal_ends_the_run_before_the_next_tick(algorithm):
    import signal

    pending = []
    log = []
    a = Mock("a", lambda t, h, u: pending.append(signal.SIGTERM) if t == 0.004 else 0.0, log=log)
    b = Mock("b", log=log)
    master = Master({"a": a, "b": b}, plan([("a", 1), ("b", 2)], algorithm=algorithm, record=(("a", "y"),)))
    rows = Rows()
    with pytest.raises(Interrupted, match=r"^interrupted at t = 0\.005 s \(SIGTERM\)$") as info:
        master.run([rows], interrupt=pending)
    assert (info.value.signum, info.value.time, info.value.exit_code) == (signal.SIGTERM, 0.005, 143)
    # tick 4 is finished (b steps there too, its row 0.005 read); tick 5 never starts
    assert log[-2:] == [("step", "a", 0.004), ("step", "b", 0.004)]
    assert master.stats.ticks_done == 5 and [t for t, _ in rows.rows] == [k / 1000 for k in range(6)]
    assert master.stats.steps == {"a": 5, "b": 3}


@pytest.mark.parametrize("algorithm", ["gauss-seidel", "jacobi"])
def test_a_termination_request_ends_the_run_normally_at_the_start_of_its_step(algorithm):
    def f(t, h, u):
        if t == 0.006:
            raise TerminationRequest("terminated by FMU 'a' at t = 0.006 s", unit="a", time=t)
        return t

    log = []
    a, b = Mock("a", f, log=log), Mock("b", log=log)
    master = Master({"b": b, "a": a}, plan([("b", 1), ("a", 3)], algorithm=algorithm, record=(("a", "y"),)))
    rows = Rows()
    stats = master.run([rows])
    assert stats.terminated == "terminated by FMU 'a' at t = 0.006 s"
    assert stats.ticks_done == 6 and [t for t, _ in rows.rows] == [k / 1000 for k in range(7)]  # no row at 0.007
    assert stats.steps == {"b": 7, "a": 2} and log[-1] == ("step", "a", 0.006)


def test_a_plain_run_is_not_terminated():
    _, stats = run(plan([("a", 1)]), [Mock("a")])
    assert stats.terminated is None and stats.ticks_done == 12
