"""A scenario as plain data: frozen records, no parsing, no FMI.

:mod:`lpmsm.orchestrator.scenario_parse` builds these from YAML; :mod:`lpmsm.orchestrator.wiring`
checks them against the FMUs' model descriptions and turns them into the
scheduler's plan.  Durations are exact :class:`fractions.Fraction` seconds.
"""
from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction
from pathlib import Path

from lpmsm.orchestrator.problems import Origins

__all__ = ["VarRef", "FmuSpec", "Connection", "Constant", "Step", "Ramp", "Sine", "Table", "CsvSignal",
           "SignalSpec", "InputSpec", "EventSpec", "RecordSpec", "MetricSpec", "MasterSpec", "Scenario",
           "ALGORITHMS", "METRIC_KINDS"]

ALGORITHMS = ("gauss-seidel", "jacobi")
METRIC_KINDS = ("tracking_error_2norm", "max_dip", "dip_time", "restore_time", "rise_time_90",
                "overshoot", "peak", "final", "envelope_ratio", "peak_rate")


@dataclass(frozen=True, slots=True, kw_only=True)
class VarRef:
    """A variable of one FMU instance, written ``unit.var`` in a scenario."""

    unit: str
    var: str

    def __str__(self) -> str:
        return f"{self.unit}.{self.var}"


@dataclass(frozen=True, slots=True, kw_only=True)
class FmuSpec:
    """One FMU instance.

    Parameters
    ----------
    name : str
        Instance name used in connections (``plant``).
    source : str
        As written: a built-in FMU name (``plant``) or a path to an ``.fmu``.
    builtin : bool
        True when ``source`` names one of the project's built-in FMUs.
    path : Path or None
        Absolute path of the FMU file for a non-built-in FMU.
    step : Fraction
        Communication step in seconds.
    start : tuple of (str, object)
        Start values of parameters and inputs, applied before initialization.
    """

    name: str
    source: str
    builtin: bool
    path: Path | None
    step: Fraction
    start: tuple[tuple[str, object], ...] = ()


@dataclass(frozen=True, slots=True, kw_only=True)
class Connection:
    """``dst = gain * src(t - delay) + offset``; delay in seconds."""

    src: VarRef
    dst: VarRef
    delay: Fraction = Fraction(0)
    gain: float = 1.0
    offset: float = 0.0


@dataclass(frozen=True, slots=True, kw_only=True)
class Constant:
    """:math:`u(t) = value`."""

    value: float


@dataclass(frozen=True, slots=True, kw_only=True)
class Step:
    """:math:`u(t) = before` for :math:`t < at`, else ``after``; ``at`` in seconds."""

    at: float
    before: float
    after: float


@dataclass(frozen=True, slots=True, kw_only=True)
class Ramp:
    """:math:`u = initial + slope\\,(\\min(t, stop) - start)` for :math:`t \\ge start`, else ``initial``.

    ``slope`` in signal units per second; ``start``/``stop`` in seconds (``stop`` None: no end).
    """

    start: float
    slope: float
    initial: float
    stop: float | None


@dataclass(frozen=True, slots=True, kw_only=True)
class Sine:
    """:math:`u = offset + amplitude \\sin(2\\pi f (t - start) + phase)` for :math:`t \\ge start`, else ``offset``.

    ``frequency`` in Hz, ``phase`` in rad, ``start`` in seconds.
    """

    amplitude: float
    frequency: float
    phase: float
    offset: float
    start: float


@dataclass(frozen=True, slots=True, kw_only=True)
class Table:
    """Piecewise-linear through ``(times[i], values[i])``, held constant outside; times in seconds."""

    times: tuple[float, ...]
    values: tuple[float, ...]
    interpolation: str = "linear"


@dataclass(frozen=True, slots=True, kw_only=True)
class CsvSignal:
    """A column of a CSV file, interpolated like :class:`Table`."""

    path: Path
    column: str
    time_column: str
    interpolation: str = "linear"


SignalSpec = Constant | Step | Ramp | Sine | Table | CsvSignal


@dataclass(frozen=True, slots=True, kw_only=True)
class InputSpec:
    """An external signal driving an FMU input, sampled at the FMU's step instants."""

    dst: VarRef
    signal: SignalSpec


@dataclass(frozen=True, slots=True, kw_only=True)
class EventSpec:
    """At time ``at`` (seconds) set ``target`` (a tunable parameter or an undriven input) to ``value``."""

    label: str
    at: Fraction
    target: VarRef
    value: object


@dataclass(frozen=True, slots=True, kw_only=True)
class RecordSpec:
    """Record ``variables`` every ``interval`` seconds (None: every FMU output / the finest step) into
    ``signals.csv`` (``format`` ``csv``) or ``signals.npy`` (``npy``)."""

    interval: Fraction | None = None
    variables: tuple[VarRef, ...] | None = None
    format: str = "csv"


@dataclass(frozen=True, slots=True, kw_only=True)
class MetricSpec:
    """One metric of the recorded result; see :mod:`lpmsm.orchestrator.metrics` for the definitions.

    Parameters
    ----------
    label : str
        Key in ``metrics.json``.
    kind : str
        One of :data:`METRIC_KINDS`.
    signal : VarRef
        The recorded signal.
    target : float or None
        Final value the response heads for (rise time, overshoot: None means the last recorded value;
        envelope ratio: None means 0).
    start : float
        Time in seconds of the command or disturbance the metric refers to.
    stop : float or None
        End of the evaluation window in seconds (None: end of the run).
    unit : str or None
        SI unit of the signal (None: the FMU's declared unit, if any).
    """

    label: str
    kind: str
    signal: VarRef
    target: float | None = None
    start: float = 0.0
    stop: float | None = None
    unit: str | None = None


@dataclass(frozen=True, slots=True, kw_only=True)
class MasterSpec:
    """Master algorithm: ``gauss-seidel`` (explicit ``order`` or derived) or ``jacobi``."""

    algorithm: str = "gauss-seidel"
    order: tuple[str, ...] | None = None
    base_step: Fraction | None = None


@dataclass(frozen=True, slots=True, kw_only=True)
class Scenario:
    """A whole run, as read from a scenario file (after includes and overrides).

    ``resolved`` is the merged mapping the scenario was built from, for the results directory;
    ``origins`` records which file (or ``--set`` option) set each of its keys, so that every
    later check names it (None: every key is taken as set by ``source``).
    """

    name: str
    description: str
    source: Path | None
    stop_time: Fraction
    master: MasterSpec
    fmus: tuple[FmuSpec, ...]
    connections: tuple[Connection, ...] = ()
    inputs: tuple[InputSpec, ...] = ()
    events: tuple[EventSpec, ...] = ()
    record: RecordSpec = RecordSpec()
    metrics: tuple[MetricSpec, ...] = ()
    resolved: dict | None = None
    origins: Origins | None = None

    def fmu(self, name: str) -> FmuSpec:
        """The FMU instance called ``name``."""
        for spec in self.fmus:
            if spec.name == name:
                return spec
        raise KeyError(name)
