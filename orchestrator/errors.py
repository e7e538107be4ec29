"""The project's exception hierarchy: one place for every error a user sees.

Every message is one line that names what is wrong (file, key, FMU, variable,
simulation time, status) and what was expected.
"""
from __future__ import annotations

__all__ = ["CosimError", "ScenarioError", "FmuError", "TimingError", "CosimWarning", "Interrupted",
           "TerminationRequest", "suggest", "short"]


class CosimError(Exception):
    """Base class of every error the ``lpmsm`` tool reports to the user."""


class ScenarioError(CosimError, ValueError):
    """A scenario file or command-line override is invalid.

    ``problems`` holds every problem found (one line each, naming file and key
    path); the message is those lines joined.
    """

    def __init__(self, message: str, *, problems: tuple[str, ...] | list[str] = ()) -> None:
        super().__init__(message)
        self.problems = tuple(problems) or (message,)


class TimingError(ScenarioError):
    """A step or delay does not fit the exact tick grid of the master."""


class FmuError(CosimError, RuntimeError):
    """An FMU failed: carries the unit name, FMI function, status and time."""

    def __init__(self, message: str, *, unit: str = "", function: str = "",
                 status: str = "", time: float | None = None) -> None:
        super().__init__(message)
        self.unit = unit
        self.function = function
        self.status = status
        self.time = time


class RunTimeout(CosimError):
    """A run went past its wall-time limit (a sweep's ``timeout``) and was stopped between two steps.

    Carries ``limit`` (the limit in seconds of wall time) and ``time`` (the simulation time reached, s).
    """

    def __init__(self, limit: float, time: float) -> None:
        super().__init__(f"timed out after {limit:g} s of wall time, at t = {time!r} s")
        self.limit = limit
        self.time = time


class CosimWarning(UserWarning):
    """Something a run will leave out or do differently from what the scenario may suggest (one line)."""


class Interrupted(KeyboardInterrupt):
    """The run was stopped by a signal (SIGINT, SIGTERM), between two steps: not an error.

    A subclass of :class:`KeyboardInterrupt`, so that ``except Exception`` does not swallow
    it.  Carries ``signum`` (the signal's number), ``time`` (the simulation time reached,
    in seconds; 0.0 when it came during start-up) and ``exit_code`` (128 + ``signum``,
    the shell's convention: 130 for SIGINT, 143 for SIGTERM).
    """

    def __init__(self, signum: int, time: float, *, during: str = "") -> None:
        import signal

        try:
            name = signal.Signals(signum).name
        except ValueError:
            name = f"signal {signum}"
        where = f", during {during}" if during else ""
        super().__init__(f"interrupted at t = {time!r} s ({name}{where})")
        self.signum = signum
        self.time = time
        self.exit_code = 128 + signum


class TerminationRequest(Exception):
    """A unit asks to end the simulation (FMI ``fmi2Terminated`` / ``terminateSimulation``).

    Raised by a unit's ``step`` and caught by the master, which ends the run normally at
    ``time`` (seconds, the start of the step in which the unit asked).  The message reads
    ``terminated by FMU 'name' at t = ... s`` plus the FMU's last log message.
    """

    def __init__(self, message: str, *, unit: str, time: float) -> None:
        super().__init__(message)
        self.unit = unit
        self.time = time


def suggest(word: str, candidates, *, n: int = 3) -> str:
    """``"; did you mean 'a', 'b'?"`` for the closest names to ``word``, or ``""``."""
    import difflib

    close = difflib.get_close_matches(word, list(candidates), n=n, cutoff=0.6)
    return f"; did you mean {', '.join(repr(c) for c in close)}?" if close else ""


SHORT_TEXT = 60
"""Longest repr of a value a message quotes whole (:func:`short`)."""


def short(value, _depth: int = 0) -> str:
    """The repr of ``value`` for a message, kept short: an integer of more than 15 digits in
    scientific form (``1.00000e+300``, never converted to text digit by digit), any other
    repr longer than :data:`SHORT_TEXT` characters cut there (``'aaaa...``)."""
    import math

    if isinstance(value, int) and not isinstance(value, bool) and abs(value) >= 10**15:
        exponent = math.floor(math.log10(abs(value)))
        exponent -= abs(value) < 10**exponent  # log10 rounds up just below a power of ten
        digits = str(abs(value) // 10 ** (exponent - 5))  # the six leading digits
        return f"{'-' if value < 0 else ''}{digits[0]}.{digits[1:]}e+{exponent}"
    if isinstance(value, (list, tuple, dict)) and _depth > 3:  # deep, or a YAML alias holding itself
        return "[...]" if isinstance(value, list) else "{...}" if isinstance(value, dict) else "(...)"
    if isinstance(value, (list, tuple)):  # items shortened too, the first few only
        text = ", ".join(short(v, _depth + 1) for v in value[:8]) + (", ..." if len(value) > 8 else "")
        text = f"[{text}]" if isinstance(value, list) else f"({text})"
    elif isinstance(value, dict):
        text = ", ".join(f"{short(k, _depth + 1)}: {short(v, _depth + 1)}" for k, v in list(value.items())[:8])
        text = "{" + text + (", ..." if len(value) > 8 else "") + "}"
    else:
        text = repr(value)
    return text if len(text) <= SHORT_TEXT else text[:SHORT_TEXT] + "..."
