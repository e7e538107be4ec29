"""Exact time: durations as rationals, the master's base tick, seconds only at the edges.

The master keeps time as an integer count ``k`` of one base step ``base``
(a :class:`fractions.Fraction` of a second).  The simulation time of tick
``k`` is :math:`t_k = k \\cdot base`, computed from the counter, never
accumulated.  Every communication step, delay, event time, recording
interval and the stop time must be a whole number of ticks.
"""
from __future__ import annotations

import math
import re
from fractions import Fraction

from lpmsm.orchestrator.errors import ScenarioError, TimingError, short

__all__ = ["REL_TOL", "MAX_HYPERPERIOD", "parse_duration", "simplest_within", "snap",
           "gcd_all", "to_ticks", "fmt_seconds", "tick_time"]

REL_TOL = Fraction(1, 10**9)
"""Relative tolerance within which a duration is taken as a whole number of ticks."""

MAX_HYPERPERIOD = 1_000_000
"""Largest repeat period of the schedule, in ticks, the master accepts."""

MIN_DURATION, MAX_DURATION = Fraction(1, 10**15), Fraction(10**15)
"""Range of a non-zero duration in seconds (a femtosecond to 30 million years): the values
a float holds with room to spare, so that a quoted ``'1e400'`` is refused like the unquoted
one (inf), and ``'1e-400'`` like ``1e-400`` (0.0)."""

_UNITS = {"s": Fraction(1), "ms": Fraction(1, 1000), "us": Fraction(1, 10**6),
          "µs": Fraction(1, 10**6), "ns": Fraction(1, 10**9), "min": Fraction(60)}
_RATES = {"hz": Fraction(1), "khz": Fraction(1000), "mhz": Fraction(10**6)}
_NUMBER = r"[+-]?(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][+-]?\d+)?"
_PATTERN = re.compile(rf"^\s*({_NUMBER})(?:\s*/\s*({_NUMBER}))?\s*([a-zA-Zµ]*)\s*$")


def parse_duration(value: object, *, what: str, allow_zero: bool = False) -> Fraction:
    """Parse a duration in seconds into an exact rational.

    Accepted forms: a number (``0.001``, ``2e-3``), a ratio (``"1/30000"``),
    a number or ratio with a time unit (``"1 ms"``, ``"33.3 us"``, ``"1/30 ms"``)
    or a rate whose period is the duration (``"30 kHz"`` -> 1/30000 s).

    Parameters
    ----------
    value : str, int or float
        The text or number from the scenario.
    what : str
        Name of the quantity for the error message (e.g. ``"fmus.plant.step"``).
    allow_zero : bool
        Accept 0 (for delays and times); steps must be positive.

    Returns
    -------
    Fraction
        The duration in seconds, exact for decimal and ratio literals.

    Raises
    ------
    ScenarioError
        If the text is not a duration or is negative (or zero when not allowed).
    """
    if isinstance(value, bool) or value is None:
        raise ScenarioError(f"{what}: expected a duration such as 1e-3, '1/30000', '1 ms' or '30 kHz', got {short(value)}")
    if isinstance(value, int):
        result = Fraction(value)
    elif isinstance(value, float):
        if not math.isfinite(value):
            raise ScenarioError(f"{what}: expected a finite duration, got {short(value)}")
        result = _decimal(repr(value))
    elif isinstance(value, str):
        match = _PATTERN.match(value) if len(value) <= 100 else None
        if match is not None and any(abs(int(e)) > 100 for e in re.findall(r"[eE]([+-]?\d+)", value)):
            raise ScenarioError(f"{what}: expected a duration from {float(MIN_DURATION):g} s to "
                                f"{float(MAX_DURATION):g} s, got {short(value)}")
        if match is None:
            raise ScenarioError(f"{what}: cannot read {short(value)} as a duration; expected e.g. 1e-3, '1/30000', '1 ms' or '30 kHz'")
        num, den, unit = match.groups()
        if den and _decimal(den) == 0:
            raise ScenarioError(f"{what}: {short(value)} divides by zero")
        number = _decimal(num) / (_decimal(den) if den else 1)
        unit_l = unit.lower()
        if unit == "" or unit in _UNITS:
            result = number * _UNITS.get(unit, Fraction(1))
        elif unit_l in _RATES:
            if number <= 0:
                raise ScenarioError(f"{what}: a rate must be positive, got {short(value)}")
            result = 1 / (number * _RATES[unit_l])
        else:
            raise ScenarioError(f"{what}: unknown unit {short(unit)} in {short(value)}; expected one of "
                                f"{', '.join([*_UNITS, 'Hz', 'kHz', 'MHz'])}")
    else:
        raise ScenarioError(f"{what}: expected a duration such as 1e-3, '1/30000', '1 ms' or '30 kHz', got {short(value)}")
    if result < 0 or (result == 0 and not allow_zero):
        raise ScenarioError(f"{what}: expected a {'non-negative' if allow_zero else 'positive'} duration, got {short(value)}")
    if not MIN_DURATION <= result <= MAX_DURATION and result != 0:  # as a float: inf, or rounded to 0
        raise ScenarioError(f"{what}: expected a duration from {float(MIN_DURATION):g} s to {float(MAX_DURATION):g} s, "
                            f"got {short(value)}")
    return result


def _decimal(text: str) -> Fraction:
    """Exact value of a decimal literal; a literal of 15 or more significant digits is float
    output (``3.3333333333333335e-05``) and is snapped to the simplest rational within ``REL_TOL``."""
    value = Fraction(text)
    mantissa = re.split(r"[eE]", text)[0].replace(".", "").replace("-", "").replace("+", "").lstrip("0")
    return snap(value) if len(mantissa) >= 15 else value


def simplest_within(lo: Fraction, hi: Fraction) -> Fraction:
    """Return the rational with the smallest denominator in ``[lo, hi]`` (``0 < lo <= hi``).

    Continued-fraction (Stern-Brocot) search, exact.
    """
    fl = lo.numerator // lo.denominator
    if Fraction(fl) == lo:
        return Fraction(fl)
    if fl + 1 <= hi:
        return Fraction(fl + 1)
    # lo and hi share the integer part fl: recurse on the reciprocals of the fractional parts
    return fl + 1 / simplest_within(1 / (hi - fl), 1 / (lo - fl))


def snap(value: Fraction) -> Fraction:
    """The simplest rational within ``REL_TOL`` of ``value``: ``3.3333333333333335e-05`` -> ``1/30000``."""
    if value <= 0:
        return value
    return simplest_within(value * (1 - REL_TOL), value * (1 + REL_TOL))


def gcd_all(values: list[Fraction]) -> Fraction:
    """Greatest common divisor of positive rationals: gcd(a/b, c/d) = gcd(a d, c b) / (b d)."""
    result = Fraction(0)
    for v in values:
        if v <= 0:
            continue
        if result == 0:
            result = v
            continue
        den = result.denominator * v.denominator // math.gcd(result.denominator, v.denominator)
        result = Fraction(math.gcd(int(result * den), int(v * den)), den)
    return result


def to_ticks(value: Fraction, base: Fraction, *, what: str, allow_zero: bool = True) -> int:
    """Express ``value`` as a whole number of ticks of ``base``.

    Raises
    ------
    TimingError
        If ``value / base`` is not an integer within the relative tolerance ``REL_TOL``.
    """
    n = round(value / base)
    if abs(value - n * base) > REL_TOL * max(value, base) or (n == 0 and not allow_zero and value != 0):
        raise TimingError(f"{what} = {fmt_seconds(value)} is not a whole number of ticks of the base step "
                          f"{fmt_seconds(base)} ({_float(value / base):.9g} ticks)")
    if n == 0 and not allow_zero:
        raise TimingError(f"{what} = {fmt_seconds(value)} must be at least one base step {fmt_seconds(base)}")
    return int(n)


def fmt_seconds(value: Fraction) -> str:
    """Human form of an exact duration: ``'1/30000 s'``, ``'0.002 s'``; a ratio of more than
    12 digits above or below the line in short decimal form, ``'~3.33333e-301 s'``."""
    if value.denominator == 1 or (10**12 % value.denominator == 0):
        return f"{_float(value):.12g} s"
    if max(abs(value.numerator), value.denominator) >= 10**12:
        return f"~{_float(value):.6g} s"
    return f"{value.numerator}/{value.denominator} s"


def _float(value: Fraction) -> float:
    try:
        return float(value)
    except OverflowError:
        return math.inf if value > 0 else -math.inf


def tick_time(k: int, base: Fraction) -> float:
    """Simulation time of tick ``k`` in seconds, correctly rounded: ``k * base``."""
    return (k * base.numerator) / base.denominator
