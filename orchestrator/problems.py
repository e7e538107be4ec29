"""One collector of scenario problems, and the record of which file set each key.

Reading a scenario (:mod:`~lpmsm.orchestrator.scenario_files`) records, once, where every
key path of the merged mapping was set: the including file, one of its base files, or a
``--set`` option.  That record (:class:`Origins`) travels on the
:class:`~lpmsm.orchestrator.scenario.Scenario` to every later check, so the parser
(:mod:`~lpmsm.orchestrator.scenario_parse`) and the wiring against the model descriptions
(:mod:`~lpmsm.orchestrator.wiring`) report a problem the same way, as one line::

    FILE: key.path: what is wrong

where ``FILE`` is the file that set the key (``docs/scenarios.md``).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Mapping

from lpmsm.orchestrator.errors import ScenarioError, TimingError

__all__ = ["KeyPath", "Origins", "Problems", "key_text", "longest_prefix"]

KeyPath = tuple[str, ...]
"""A key path in the merged scenario mapping, e.g. ``("fmus", "plant", "start", "M")``."""


@dataclass(frozen=True, slots=True, kw_only=True)
class Origins:
    """Where each key of a merged scenario was set.

    Parameters
    ----------
    files : mapping of key path to Path
        The file that set each key path; a key not listed was set by the file of its
        longest listed prefix.  ``()`` maps to the scenario file itself (the including
        file), which also names problems that belong to no key (``--set`` syntax, timing
        derived from several keys).
    options : mapping of key path to str
        Keys set on the command line, with the option as the user wrote it
        (``("fmus", "plant", "start", "M")`` -> ``"--set plant.M"``); a problem with such a
        key names the scenario file and the option.
    """

    files: Mapping[KeyPath, Path | None]
    options: Mapping[KeyPath, str] = field(default_factory=dict)

    def locate(self, path: KeyPath) -> tuple[str, str]:
        """The file that set ``path`` and the key as it is written there, for a message."""
        file, option = longest_prefix(self.files, path), longest_prefix(self.options, path)
        if option is not None and (file is None or len(option) >= len(file)):
            return str(self.files.get(())), ".".join((self.options[option], *path[len(option):]))
        return str(self.files[file] if file is not None else None), ".".join(path) if path else "(top level)"


def longest_prefix(mapping: Mapping[KeyPath, object], path: KeyPath) -> KeyPath | None:
    """The longest prefix of ``path`` (``path`` itself included) that is a key of ``mapping``, or None."""
    for n in range(len(path), -1, -1):
        if path[:n] in mapping:
            return path[:n]
    return None


def key_text(key: KeyPath | str, limit: int = 80) -> str:
    """A key path as a message writes it: dotted, control characters escaped, cut after ``limit``
    characters (a pasted paragraph used as a key stays one short line)."""
    text = key if isinstance(key, str) else ".".join(key)
    text = "".join(c if c.isprintable() else repr(c)[1:-1] for c in text)  # a newline in a key stays on the line
    return text if len(text) <= limit else text[:limit] + "..."


class Problems:
    """Collects every problem of a scenario by key path, and raises them together.

    Each problem is kept as (key path, message, whether it is about timing); the file
    and key text of each line are looked up in the scenario's :class:`Origins` when the
    problems are raised.
    """

    def __init__(self) -> None:
        self._found: list[tuple[KeyPath, str, bool]] = []

    def add(self, path: KeyPath, message: str, *, timing: bool = False) -> None:
        """Record ``message`` about the key at ``path`` (``timing``: the step, delay or time does not fit the ticks)."""
        self._found.append((path, message, timing))

    def __bool__(self) -> bool:
        return bool(self._found)

    def raise_if_any(self, origins: Origins) -> None:
        """Raise every problem found, one line each, naming the file that set each key.

        Raises
        ------
        TimingError
            If every problem is about timing.
        ScenarioError
            Otherwise, if there is any problem.
        """
        if not self._found:
            return
        lines = []
        for path, message, _ in self._found:
            file, key = origins.locate(path)
            lines.append(f"{file}: {key_text(key)}: {message}")
        cls = TimingError if all(timing for _, _, timing in self._found) else ScenarioError
        raise cls("\n".join(lines), problems=lines)
