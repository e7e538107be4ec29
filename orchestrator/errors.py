"""The project's exception hierarchy: one place for every error a user sees.

Every message is one line that names what is wrong (file, key, FMU, variable,
simulation time, status) and what was expected.
"""
from __future__ import annotations

__all__ = ["CosimError", "ScenarioError", "FmuError", "TimingError", "suggest", "short"]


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
