"""The project's exception hierarchy: one place for every error a user sees.

Every message is one line that names what is wrong (file, key, FMU, variable,
simulation time, status) and what was expected.
"""
from __future__ import annotations

__all__ = ["CosimError", "ScenarioError", "FmuError", "TimingError", "CosimWarning", "Interrupted",
           "TerminationRequest", "suggest"]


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
