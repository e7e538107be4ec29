"""Exact durations, the base tick and the whole-number-of-ticks rule."""
from __future__ import annotations

from fractions import Fraction

import pytest

from lpmsm.orchestrator.errors import ScenarioError, TimingError
from lpmsm.orchestrator.timebase import fmt_seconds, gcd_all, parse_duration, snap, tick_time, to_ticks


@pytest.mark.parametrize("text, expected", [
    ("1/30000", Fraction(1, 30000)),
    ("30 kHz", Fraction(1, 30000)),
    ("30kHz", Fraction(1, 30000)),
    ("1 kHz", Fraction(1, 1000)),
    ("1 ms", Fraction(1, 1000)),
    ("2e-3", Fraction(1, 500)),
    (2e-3, Fraction(1, 500)),
    (0.1, Fraction(1, 10)),
    (1, Fraction(1)),
    ("1/30 ms", Fraction(1, 30000)),
    ("500 us", Fraction(1, 2000)),
    ("10 Hz", Fraction(1, 10)),
])
def test_parse_duration_forms(text, expected):
    assert parse_duration(text, what="x") == expected


@pytest.mark.parametrize("text, message", [
    ("fast", r"x: cannot read 'fast' as a duration"),
    ("3 parsecs", r"x: unknown unit 'parsecs'"),
    (-1e-3, r"x: expected a positive duration"),
    (0, r"x: expected a positive duration"),
    (True, r"x: expected a duration"),
    (float("nan"), r"x: expected a finite duration"),
    ("0 Hz", r"x: a rate must be positive"),
])
def test_parse_duration_errors(text, message):
    with pytest.raises(ScenarioError, match=message):
        parse_duration(text, what="x")


def test_float_noise_is_snapped_but_short_decimals_are_exact():
    assert snap(Fraction(1 / 30000)) == Fraction(1, 30000)
    assert parse_duration(1 / 30000, what="x") == Fraction(1, 30000)
    assert parse_duration("33.333333333333336 us", what="x") == Fraction(1, 30000)
    assert parse_duration("33.333 us", what="x") == Fraction(33333, 10**9)  # 33.333 us is not 1/30000 s
    assert parse_duration(1e-3 / 3, what="x") == Fraction(1, 3000)


def test_gcd_of_steps_and_delays():
    assert gcd_all([Fraction(1, 30000), Fraction(1, 1000), Fraction(1, 500)]) == Fraction(1, 30000)
    assert gcd_all([Fraction(3, 1000), Fraction(2, 1000)]) == Fraction(1, 1000)
    assert gcd_all([Fraction(1, 1000), Fraction(1, 1024)]) == Fraction(1, 128000)


def test_to_ticks_and_its_error_names_value_and_base():
    assert to_ticks(Fraction(1, 500), Fraction(1, 30000), what="delay") == 60
    with pytest.raises(TimingError, match=r"^step of plant = 2.5e-05 s is not a whole number of ticks of the base "
                                          r"step 1/30000 s \(0.75 ticks\)$"):
        to_ticks(Fraction(1, 40000), Fraction(1, 30000), what="step of plant")


def test_tick_time_is_correctly_rounded():
    base = Fraction(1, 30000)
    for k in (1, 7, 29999, 30000 * 1000 + 1, 2**40 + 3):
        assert tick_time(k, base) == float(Fraction(k, 30000))


def test_fmt_seconds():
    assert fmt_seconds(Fraction(1, 30000)) == "1/30000 s"
    assert fmt_seconds(Fraction(1, 500)) == "0.002 s"
