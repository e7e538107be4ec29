"""The results directory of one run: writing it incrementally, and reading it back.

Layout of ``DIR``:

``signals.csv``
    header ``time,<fmu.var>,...``; one row per recording instant, appended and
    flushed as the run goes, so a failed or interrupted run keeps what it recorded.
    Floats are written with ``repr`` (exact round trip); booleans as 0/1.
``run.json``
    metadata: status (``running`` while it runs, then ``complete``, ``terminated`` (an
    FMU ended the simulation) or ``interrupted`` (SIGINT, SIGTERM) with ``stop_reason``,
    or ``incomplete`` with the error), orchestrator version, FMU GUIDs and SHA-256 checksums, base
    step, steps per FMU, wall time.
``scenario.yaml``
    the resolved scenario (after includes and ``--set`` overrides).
``metrics.json``
    ``{label: {kind, signal, value, unit}}`` (complete and terminated runs).

No binary format is written: numpy reads a 10^5-row CSV in well under a second,
which is the size of the runs here.
"""
from __future__ import annotations

import csv
import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Sequence

import numpy as np
import yaml

from lpmsm.orchestrator.errors import CosimError

__all__ = ["CsvRecorder", "Result", "load_result", "write_json", "write_refusal", "write_scenario"]

SIGNALS = "signals.csv"
RUN = "run.json"
METRICS = "metrics.json"
SCENARIO = "scenario.yaml"


class CsvRecorder:
    """An observer writing each row to ``signals.csv`` and flushing it."""

    def __init__(self, path: Path) -> None:
        self.path = path
        self._fh = open(path, "w", newline="", encoding="utf-8")
        self._writer = csv.writer(self._fh)

    def start(self, columns: Sequence[str]) -> None:
        self._writer.writerow(["time", *columns])
        self._fh.flush()

    def observe(self, t: float, row: Sequence[Any]) -> None:
        self._writer.writerow([repr(t), *[int(v) if isinstance(v, bool) else v for v in row]])
        self._fh.flush()

    def close(self) -> None:
        self._fh.close()


def _jsonable(value: Any) -> Any:
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, dict):
        return {str(k): _jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_jsonable(v) for v in value]
    if isinstance(value, Path):
        return str(value)
    return value


def write_json(path: Path, data: dict) -> None:
    """Write ``data`` as JSON atomically (non-finite floats become null)."""
    tmp = path.with_suffix(path.suffix + ".tmp")
    tmp.write_text(json.dumps(_jsonable(data), indent=2) + "\n", encoding="utf-8")
    tmp.replace(path)


def write_refusal(out: Path, meta: dict) -> bool:
    """Write ``run.json`` saying why a scenario was refused, where that touches no earlier results.

    Only into a folder that does not exist yet, is empty, or holds nothing but the ``run.json``
    of an earlier refusal: the folder of an earlier run is left as it was.  Returns whether
    ``run.json`` was written (a folder that cannot be created is not: the refusal is the error
    the user sees).
    """
    try:
        if out.exists():
            entries = [e.name for e in out.iterdir()] if out.is_dir() else None
            if entries is None or any(e != RUN for e in entries):
                return False
            if entries and json.loads((out / RUN).read_text(encoding="utf-8")).get("status") != "invalid":
                return False
        out.mkdir(parents=True, exist_ok=True)
        write_json(out / RUN, meta)
    except (OSError, ValueError, AttributeError):  # unreadable, not JSON, not a JSON object
        return False
    return True


def write_scenario(path: Path, resolved: dict | None) -> None:
    """Write the resolved scenario mapping as YAML."""
    path.write_text(yaml.safe_dump(resolved or {}, sort_keys=False), encoding="utf-8")


@dataclass(slots=True, kw_only=True)
class Result:
    """A results directory read back: time vector, signals by column name, metadata."""

    path: Path
    time: np.ndarray
    signals: dict[str, np.ndarray]
    metadata: dict = field(default_factory=dict)
    metrics: dict = field(default_factory=dict)

    @property
    def label(self) -> str:
        return str(self.metadata.get("scenario") or self.path.name)

    def __getitem__(self, name: str) -> np.ndarray:
        if name == "time":
            return self.time
        try:
            return self.signals[name]
        except KeyError:
            from lpmsm.orchestrator.errors import suggest

            raise CosimError(f"{self.path}: no recorded signal {name!r}{suggest(name, self.signals)}") from None


def load_result(path: Path | str) -> Result:
    """Read a results directory (or its ``signals.csv``).

    Raises
    ------
    CosimError
        If the directory has no ``signals.csv``.
    """
    path = Path(path)
    if path.is_file():
        path = path.parent
    csv_path = path / SIGNALS
    if not csv_path.is_file():
        raise CosimError(f"{path}: not a results directory (no {SIGNALS})")
    with open(csv_path, newline="", encoding="utf-8") as fh:
        rows = list(csv.reader(fh))
    if not rows:
        raise CosimError(f"{csv_path}: empty")
    header, body = rows[0], rows[1:]
    columns = list(zip(*body)) if body else [() for _ in header]
    arrays = {}
    for name, col in zip(header, columns):
        try:
            arrays[name] = np.array([float(v) for v in col])
        except ValueError:
            arrays[name] = np.array(col, dtype=object)
    meta = json.loads((path / RUN).read_text()) if (path / RUN).is_file() else {}
    metrics = json.loads((path / METRICS).read_text()) if (path / METRICS).is_file() else {}
    time = arrays.pop("time", np.array([]))
    return Result(path=path, time=time, signals=arrays, metadata=meta, metrics=metrics)
