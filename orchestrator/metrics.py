"""Metrics of a recorded result: pure functions of sampled signals, SI units.

Every function takes the sample times ``t`` [s] and values ``y`` of one signal
(numpy arrays of equal length, ``t`` increasing) and returns a float, or NaN when
the event it measures does not occur (e.g. a response that never reaches 90 %).
Crossing times are interpolated linearly between samples.  ``start`` is the time
of the command or disturbance the metric refers to; ``stop`` ends the window.
"""
from __future__ import annotations

import math

import numpy as np

from lpmsm.orchestrator.scenario import MetricSpec

__all__ = ["tracking_error_2norm", "rise_time_90", "overshoot", "peak", "final", "max_dip", "dip_time",
           "restore_time", "envelope_ratio", "peak_rate", "ENVELOPE_FLOOR", "compute", "metric_unit"]

#: Relative floor of :func:`envelope_ratio`: samples with ``|y - target|`` at most this fraction of
#: the largest ``|y - target|`` of the whole signal count as zero (rounding noise, not a mode).
ENVELOPE_FLOOR = 1e-12


def _window(t: np.ndarray, y: np.ndarray, start: float, stop: float | None) -> tuple[np.ndarray, np.ndarray]:
    t = np.asarray(t, dtype=float)
    y = np.asarray(y, dtype=float)
    hi = np.inf if stop is None else stop
    mask = (t >= start - 1e-12) & (t <= hi + 1e-12)
    return t[mask], y[mask]


def _crossing(t: np.ndarray, y: np.ndarray, level: float, rising: bool) -> float:
    """First time ``y`` reaches ``level`` (from below if ``rising``), linearly interpolated."""
    hit = y >= level if rising else y <= level
    idx = np.flatnonzero(hit)
    if idx.size == 0:
        return math.nan
    i = int(idx[0])
    if i == 0:
        return float(t[0])
    y0, y1 = y[i - 1], y[i]
    return float(t[i - 1] + (t[i] - t[i - 1]) * (level - y0) / (y1 - y0))


def _step_response(t, y, target, start, stop):
    """Window, initial value y0 = y(start) and final value (``target`` or last sample); y0 NaN if undefined."""
    t, y = _window(t, y, start, stop)
    if t.size < 2:
        return t, y, math.nan, math.nan
    y0 = float(y[0])
    yf = float(y[-1]) if target is None else target
    return (t, y, y0, yf) if yf != y0 else (t, y, math.nan, math.nan)


def tracking_error_2norm(t, e, *, start: float = 0.0, stop: float | None = None) -> float:
    """:math:`\\|e\\|_2 = (\\int e(t)^2\\,dt)^{1/2}` over the window, trapezoidal rule; unit [e]*s^0.5."""
    t, e = _window(t, e, start, stop)
    if t.size < 2:
        return math.nan
    e2 = e * e
    return float(math.sqrt(np.sum(0.5 * (e2[1:] + e2[:-1]) * np.diff(t))))


def rise_time_90(t, y, *, target: float | None = None, start: float = 0.0, stop: float | None = None) -> float:
    """Time from ``start`` until :math:`y` first reaches :math:`y_0 + 0.9 (y_\\infty - y_0)` [s].

    :math:`y_0 = y(start)`, :math:`y_\\infty` = ``target`` or the last sample.
    """
    t, y, y0, yf = _step_response(t, y, target, start, stop)
    if math.isnan(y0):
        return math.nan
    return _crossing(t, y, y0 + 0.9 * (yf - y0), yf > y0) - float(t[0])


def overshoot(t, y, *, target: float | None = None, start: float = 0.0, stop: float | None = None) -> float:
    """Largest excursion beyond the target, relative to the step size: :math:`\\max(0, (y_{peak} - y_\\infty)/(y_\\infty - y_0))` [1]."""
    t, y, y0, yf = _step_response(t, y, target, start, stop)
    if math.isnan(y0):
        return math.nan
    beyond = (y - yf) / (yf - y0)
    return float(max(0.0, beyond.max()))


def peak(t, y, *, start: float = 0.0, stop: float | None = None) -> float:
    """The sample of largest magnitude, with its sign [y]."""
    t, y = _window(t, y, start, stop)
    if y.size == 0:
        return math.nan
    return float(y[int(np.argmax(np.abs(y)))])


def final(t, y, *, start: float = 0.0, stop: float | None = None) -> float:
    """The last sample of the window [y]."""
    t, y = _window(t, y, start, stop)
    return float(y[-1]) if y.size else math.nan


def _dip(t, y, start, stop):
    t, y = _window(t, y, start, stop)
    if t.size < 2:
        return t, y, math.nan, -1
    dev = np.abs(y - y[0])
    i = int(np.argmax(dev))
    return t, dev, float(dev[i]), i


def max_dip(t, y, *, start: float = 0.0, stop: float | None = None) -> float:
    """:math:`\\max_{t \\ge start} |y(t) - y(start)|`: the dip after a disturbance at ``start`` [y]."""
    return _dip(t, y, start, stop)[2]


def dip_time(t, y, *, start: float = 0.0, stop: float | None = None) -> float:
    """Time from ``start`` to the largest deviation [s]."""
    tw, dev, dip, i = _dip(t, y, start, stop)
    return math.nan if i < 0 else float(tw[i] - tw[0])


def restore_time(t, y, *, start: float = 0.0, stop: float | None = None) -> float:
    """Time from ``start`` until, after the dip, :math:`|y - y(start)|` is back to 0.1 of the dip [s]."""
    tw, dev, dip, i = _dip(t, y, start, stop)
    if i < 0 or dip == 0:
        return math.nan
    cross = _crossing(tw[i:], dev[i:], 0.1 * dip, rising=False)
    return cross - float(tw[0])


def envelope_ratio(t, y, *, target: float | None = None, start: float = 0.0, stop: float | None = None) -> float:
    """Growth of the envelope of :math:`|y - y_\\infty|` over the window [1].

    The window ``[start, stop]`` (``stop`` None: the last sample) is split at its midpoint
    :math:`t_m = (start + stop)/2`; the value is

    .. math:: r = \\max_{t_m \\le t \\le stop} |y - y_\\infty| \\,/\\, \\max_{start \\le t < t_m} |y - y_\\infty|

    with :math:`y_\\infty` = ``target`` (default 0, the value a stable response settles to).
    A decaying response gives :math:`r < 1` (about :math:`e^{-\\sigma (stop - start)/2}` for a
    mode decaying at :math:`\\sigma` [1/s]), a growing one :math:`r > 1`, a limit cycle
    :math:`r \\approx 1`.  Deviations at most :data:`ENVELOPE_FLOOR` times the largest deviation of
    the whole signal (all samples, not only the window) count as zero, so a response decayed to
    rounding noise gives 0, not a ratio of noise.  Both halves zero: 0; only the first half zero: inf;
    a non-finite sample in the window: inf (the response diverged); fewer than one sample in
    either half: NaN.
    """
    t_all = np.asarray(t, dtype=float)
    ref = 0.0 if target is None else target
    dev_all = np.abs(np.asarray(y, dtype=float) - ref)
    tw, dev = _window(t_all, dev_all, start, stop)
    if tw.size == 0:
        return math.nan
    if not np.all(np.isfinite(dev)):
        return math.inf
    finite = dev_all[np.isfinite(dev_all)]
    dev = np.where(dev <= ENVELOPE_FLOOR * float(finite.max()), 0.0, dev)
    mid = 0.5 * (float(start) + float(tw[-1] if stop is None else stop))
    early, late = dev[tw < mid - 1e-12], dev[tw >= mid - 1e-12]  # the tolerance of _window
    if early.size == 0 or late.size == 0:
        return math.nan
    a, b = float(early.max()), float(late.max())
    if a == 0.0:
        return 0.0 if b == 0.0 else math.inf
    return b / a


def peak_rate(t, y, *, start: float = 0.0, stop: float | None = None) -> float:
    """Largest rate of change between consecutive samples, :math:`\\max |\\Delta y / \\Delta t|` [y/s].

    A finite difference of the recorded samples, so it depends on the recording interval: a
    signal held over a sample and stepped at the next one changes by its step over one
    interval (the current command of a 1 kHz controller recorded at 1 ms: its largest
    change in one sample, per millisecond).
    """
    t, y = _window(t, y, start, stop)
    if t.size < 2:
        return math.nan
    return float(np.max(np.abs(np.diff(y) / np.diff(t))))


_FUNCS = {"tracking_error_2norm": tracking_error_2norm, "rise_time_90": rise_time_90, "overshoot": overshoot,
          "peak": peak, "final": final, "max_dip": max_dip, "dip_time": dip_time, "restore_time": restore_time,
          "envelope_ratio": envelope_ratio, "peak_rate": peak_rate}
_TARGETED = ("rise_time_90", "overshoot", "envelope_ratio")


def metric_unit(kind: str, signal_unit: str | None) -> str:
    """SI unit of a metric given the unit of its signal ('' if the signal's unit is unknown)."""
    if kind in ("rise_time_90", "dip_time", "restore_time"):
        return "s"
    if kind in ("overshoot", "envelope_ratio"):
        return "1"
    if kind == "peak_rate":
        return f"{signal_unit}/s" if signal_unit else "1/s"
    if kind == "tracking_error_2norm":
        return f"{signal_unit}*s^0.5" if signal_unit else "s^0.5"
    return signal_unit or ""


def compute(spec: MetricSpec, t, y) -> float:
    """Evaluate one scenario metric on the recorded signal."""
    fn = _FUNCS[spec.kind]
    kwargs = {"start": spec.start, "stop": spec.stop}
    if spec.kind in _TARGETED:
        kwargs["target"] = spec.target
    return fn(t, y, **kwargs)
