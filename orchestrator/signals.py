"""External input signals: a scenario's signal spec turned into a function of time.

Each function maps the simulation time :math:`t` in seconds to the input's value;
the master samples it at the consuming FMU's step instants (zero-order hold
over the step).
"""
from __future__ import annotations

import bisect
import csv
import io
import math
from typing import Callable

from lpmsm.orchestrator.errors import ScenarioError
from lpmsm.orchestrator.scenario import Constant, CsvSignal, Ramp, SignalSpec, Sine, Step, Table

__all__ = ["make_signal", "read_csv_signal"]


def make_signal(spec: SignalSpec) -> Callable[[float], float]:
    """Return :math:`u(t)` for ``spec`` (see the record types for each formula)."""
    if isinstance(spec, Constant):
        value = spec.value
        return lambda t: value
    if isinstance(spec, Step):
        at, before, after = spec.at, spec.before, spec.after
        return lambda t: after if t >= at else before
    if isinstance(spec, Ramp):
        start, slope, initial = spec.start, spec.slope, spec.initial
        stop = math.inf if spec.stop is None else spec.stop
        return lambda t: initial if t < start else initial + slope * (min(t, stop) - start)
    if isinstance(spec, Sine):
        a, w, phase, offset, start = spec.amplitude, 2 * math.pi * spec.frequency, spec.phase, spec.offset, spec.start
        return lambda t: offset if t < start else offset + a * math.sin(w * (t - start) + phase)
    if isinstance(spec, Table):
        return _interpolator(spec.times, spec.values, spec.interpolation)
    if isinstance(spec, CsvSignal):
        times, values = read_csv_signal(spec)
        return _interpolator(times, values, spec.interpolation)
    raise TypeError(f"unknown signal spec {spec!r}")


def _interpolator(times: tuple[float, ...], values: tuple[float, ...], mode: str) -> Callable[[float], float]:
    """Piecewise-linear (or sample-and-hold) through the points, constant outside them."""
    times = tuple(times)
    values = tuple(values)
    last = len(times) - 1

    def linear(t: float) -> float:
        i = bisect.bisect_right(times, t)
        if i == 0:
            return values[0]
        if i > last:
            return values[last]
        t0, t1 = times[i - 1], times[i]
        return values[i - 1] + (values[i] - values[i - 1]) * (t - t0) / (t1 - t0)

    def hold(t: float) -> float:
        i = bisect.bisect_right(times, t)
        return values[max(i - 1, 0)]

    return linear if mode == "linear" else hold


def read_csv_signal(spec: CsvSignal) -> tuple[tuple[float, ...], tuple[float, ...]]:
    """Read the time and value columns of a CSV file (UTF-8) with a header row.

    Raises
    ------
    ScenarioError
        File not readable or not UTF-8 (naming the byte offset), missing column (with the
        closest names), a cell that is not a finite number, or times not increasing.
    """
    from lpmsm.orchestrator.errors import short, suggest
    from lpmsm.orchestrator.scenario_files import decode_utf8

    try:
        raw = spec.path.read_bytes()
    except OSError as exc:
        raise ScenarioError(f"{spec.path}: cannot read CSV file ({exc.strerror})") from None
    reader = csv.reader(io.StringIO(decode_utf8(raw, spec.path), newline=""))
    times, values = [], []
    try:
        try:
            header = [h.strip() for h in next(reader)]
        except StopIteration:
            raise ScenarioError(f"{spec.path}: empty CSV file") from None
        for col in (spec.time_column, spec.column):
            if col not in header:
                columns = ", ".join(header)
                columns = columns if len(columns) <= 60 else columns[:60] + "..."
                raise ScenarioError(f"{spec.path}: no column {short(col)}{suggest(col, header)} (columns: {columns})")
        it, iv = header.index(spec.time_column), header.index(spec.column)
        for row in reader:
            if not row:
                continue
            line_no = reader.line_num
            try:
                t, v = float(row[it]), float(row[iv])
            except (ValueError, IndexError):
                raise ScenarioError(f"{spec.path}: line {line_no}: expected numbers in columns "
                                    f"{spec.time_column!r} and {spec.column!r}") from None
            if not (math.isfinite(t) and math.isfinite(v)):
                raise ScenarioError(f"{spec.path}: line {line_no}: expected finite numbers in columns "
                                    f"{spec.time_column!r} and {spec.column!r}, got {short(row[it])} and {short(row[iv])}")
            times.append(t)
            values.append(v)
    except csv.Error as exc:
        raise ScenarioError(f"{spec.path}: line {reader.line_num}: not a CSV row ({exc})") from None
    if not times:
        raise ScenarioError(f"{spec.path}: no data rows")
    if any(b <= a for a, b in zip(times, times[1:])):
        raise ScenarioError(f"{spec.path}: column {spec.time_column!r} must increase strictly")
    return tuple(times), tuple(values)
