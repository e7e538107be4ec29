"""The results directory of one run: writing it incrementally, and reading it back.

Layout of ``DIR``:

``signals.csv`` (``record.format: csv``, the default)
    header ``time,<fmu.var>,...``; one row per recording instant, appended and
    flushed as the run goes, so a failed or interrupted run keeps what it recorded.
    Floats are written with ``repr`` (exact round trip); booleans as 0/1.
``signals.npy`` (``record.format: npy``), instead of ``signals.csv``
    a one-dimensional NumPy structured array, one record per recording instant, one field per
    column (``time`` and ``<fmu.var>``, little-endian: real ``<f8``, integer ``<i8`` (FMI 3
    UInt64 ``<u8``), boolean ``|b1``; strings cannot be recorded in it), stored exactly.
    ``numpy.load`` reads it. Rows are written in chunks of :data:`NPY_CHUNK_ROWS` and at the end
    (also of a failed or interrupted run), the header's row count rewritten after each chunk, so
    the file is a valid ``.npy`` of every row written; a process killed outright (SIGKILL, a crash
    inside an FMU) loses at most the rows of the last unwritten chunk.
    :func:`export_csv` writes from it the ``signals.csv`` :class:`CsvRecorder` would have written.
``run.json``
    metadata: status (``running`` while it runs, then ``complete``, ``terminated`` (an
    FMU ended the simulation) or ``interrupted`` (SIGINT, SIGTERM) with ``stop_reason``,
    or ``incomplete`` with the error), orchestrator version, FMU GUIDs and SHA-256 checksums, base
    step, steps per FMU, wall time.
``scenario.yaml``
    the resolved scenario (after includes and ``--set`` overrides).
``metrics.json``
    ``{label: {kind, signal, value, unit}}`` (complete and terminated runs).

Writing ``signals.csv`` costs about 19 us per row of 13 columns (float-to-text formatting);
``signals.npy`` about 1 us (``docs/performance.md``).
"""
from __future__ import annotations

import csv
import io
import json
import math
import os
import struct
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Iterable, Sequence

import numpy as np
import yaml

from lpmsm.orchestrator.errors import CosimError

__all__ = ["CsvRecorder", "MemoryRecorder", "NpyRecorder", "RECORD_FORMATS", "Result", "export_csv", "load_result", "make_recorder",
           "npy_field", "write_json", "write_refusal", "write_scenario"]

SIGNALS = "signals.csv"
SIGNALS_NPY = "signals.npy"
#: The values of ``record.format`` and the file each writes.
RECORD_FORMATS = {"csv": SIGNALS, "npy": SIGNALS_NPY}
#: Rows :class:`NpyRecorder` keeps in memory before writing them.
NPY_CHUNK_ROWS = 256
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


class MemoryRecorder:
    """An observer keeping the rows in memory (a sweep's case that keeps no signals); :meth:`arrays`
    gives the columns as :func:`load_result` would read them back from ``signals.csv``, bit for bit."""

    def __init__(self) -> None:
        self.columns: tuple[str, ...] = ()
        self.rows: list[tuple] = []

    def start(self, columns: Sequence[str]) -> None:
        self.columns = ("time", *columns)

    def observe(self, t: float, row: Sequence[Any]) -> None:
        self.rows.append((t, *row))

    def close(self) -> None:
        pass

    def arrays(self, names: Iterable[str] | None = None) -> dict[str, np.ndarray]:
        """Column name -> float64 array (text columns: object arrays); only ``names`` (and ``time``) if given."""
        out = {}
        wanted = None if names is None else {"time", *names}
        for i, name in enumerate(self.columns):
            if wanted is not None and name not in wanted:
                continue
            col = [r[i] for r in self.rows]
            try:
                out[name] = np.array([float(v) for v in col])
            except (TypeError, ValueError):
                out[name] = np.array(col, dtype=object)
        return out


#: (numpy type, struct code) of an ``.npy`` field, by FMI type (others by kind).
_NPY_OF_TYPE = {"UInt64": ("<u8", "Q")}
_NPY_OF_KIND = {"real": ("<f8", "d"), "integer": ("<i8", "q"), "boolean": ("|b1", "?")}
_NPY_MAGIC = b"\x93NUMPY"


def npy_field(kind: str | None, fmi_type: str = "") -> str | None:
    """NumPy type of an ``.npy`` column of a variable of ``kind`` and ``fmi_type`` (None: not recordable)."""
    if fmi_type in _NPY_OF_TYPE:
        return _NPY_OF_TYPE[fmi_type][0]
    return _NPY_OF_KIND[kind][0] if kind in _NPY_OF_KIND else None


class NpyRecorder:
    """An observer writing rows to ``signals.npy`` in binary chunks (layout in the module docstring).

    Parameters
    ----------
    path : Path
        The ``.npy`` file, created (replaced) now.
    fields : sequence of str
        NumPy type of each column after ``time`` (:func:`npy_field`): ``<f8``, ``<i8``, ``<u8``, ``|b1``.
    chunk : int
        Rows kept in memory before they are written and the header's row count rewritten.
    """

    def __init__(self, path: Path, fields: Sequence[str], *, chunk: int = NPY_CHUNK_ROWS) -> None:
        codes = {numpy_type: code for numpy_type, code in (*_NPY_OF_KIND.values(), *_NPY_OF_TYPE.values())}
        self.path = path
        self._fields = tuple(fields)
        self._pack = struct.Struct("<d" + "".join(codes[f] for f in self._fields)).pack
        self._chunk = chunk
        self._parts: list[bytes] = []
        self._rows = 0
        self._header_len = 0
        self._descr: list = []
        self._fh = open(path, "wb", buffering=0)

    def start(self, columns: Sequence[str]) -> None:
        if len(columns) != len(self._fields):
            raise CosimError(f"{self.path}: {len(columns)} columns for {len(self._fields)} field types")
        self._descr = [("time", "<f8"), *zip(columns, self._fields)]
        self._header_len = len(self._header(10 ** 20))  # room for any row count
        self._fh.write(self._header(0))

    def observe(self, t: float, row: Sequence[Any]) -> None:
        parts = self._parts
        parts.append(self._pack(t, *row))
        if len(parts) >= self._chunk:
            self.flush()

    def flush(self) -> None:
        """Write the rows kept in memory, then the header counting them."""
        if self._parts and not self._fh.closed:
            self._fh.write(b"".join(self._parts))
            self._rows += len(self._parts)
            self._parts.clear()
            os.pwrite(self._fh.fileno(), self._header(self._rows), 0)

    def close(self) -> None:
        if not self._fh.closed:
            try:
                self.flush()
            finally:
                self._fh.close()

    def _header(self, rows: int) -> bytes:
        """The ``.npy`` header for ``rows`` rows: format 1.0 (2.0 when longer than 64 KiB), padded to
        the length reserved in :meth:`start` (a multiple of 64 bytes) so that it can be rewritten in place."""
        text = repr({"descr": self._descr, "fortran_order": False, "shape": (rows,)})
        try:
            body, wide = text.encode("latin-1"), b"\x02\x00"
        except UnicodeEncodeError:  # a column name beyond Latin-1: format 3.0 (UTF-8)
            body, wide = text.encode("utf-8"), b"\x03\x00"
        size = self._header_len
        if not size:
            size = -(-(10 + len(body) + 1) // 64) * 64
            if size - 10 > 65535 or wide == b"\x03\x00":
                size = -(-(12 + len(body) + 1) // 64) * 64
        if size - 10 <= 65535 and wide != b"\x03\x00":
            return _NPY_MAGIC + b"\x01\x00" + struct.pack("<H", size - 10) + body.ljust(size - 11) + b"\n"
        return _NPY_MAGIC + wide + struct.pack("<I", size - 12) + body.ljust(size - 13) + b"\n"


def make_recorder(out: Path, record_format: str, fields: Sequence[str]) -> CsvRecorder | NpyRecorder:
    """The recorder of ``record_format`` (``csv`` or ``npy``) writing into results directory ``out``."""
    if record_format == "npy":
        return NpyRecorder(out / SIGNALS_NPY, fields)
    return CsvRecorder(out / SIGNALS)


def _read_npy(path: Path) -> np.ndarray:
    """The rows of a ``signals.npy`` (a structured array), also of a run still writing or cut short."""
    try:
        data = np.load(path, allow_pickle=False, max_header_size=10 ** 7)
    except (OSError, ValueError) as exc:
        raise CosimError(f"{path}: cannot read: {exc}") from None
    if data.ndim != 1 or data.dtype.names is None:
        raise CosimError(f"{path}: not a signals file (expected a 1-D structured array)")
    return data


def export_csv(path: Path | str, dest: Path | str | None = None) -> Path:
    """Write the ``signals.csv`` of results directory ``path`` from its ``signals.npy``.

    The file has the bytes :class:`CsvRecorder` would have written during the run
    (``dest`` default: ``signals.csv`` in the same directory). Returns ``dest``.

    Raises
    ------
    CosimError
        If the directory has no ``signals.npy``.
    """
    path = Path(path)
    if path.is_file():
        path = path.parent
    if not (path / SIGNALS_NPY).is_file():
        raise CosimError(f"{path}: no {SIGNALS_NPY} to export")
    data = _read_npy(path / SIGNALS_NPY)
    dest = Path(dest) if dest is not None else path / SIGNALS
    names = data.dtype.names
    columns = [data[n].tolist() for n in names]
    for i, n in enumerate(names):
        if data.dtype[n].kind == "b":
            columns[i] = [int(v) for v in columns[i]]
    text = io.StringIO(newline="")
    writer = csv.writer(text)
    writer.writerow(names)
    writer.writerows(zip(*columns))
    _write_atomic(dest, text.getvalue().encode("utf-8"))
    return dest


def _write_atomic(path: Path, data: bytes) -> None:
    """Write ``data`` to ``path`` through a temporary file renamed into place."""
    tmp = path.with_suffix(path.suffix + ".tmp")
    tmp.write_bytes(data)
    tmp.replace(path)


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
    _write_atomic(path, (json.dumps(_jsonable(data), indent=2) + "\n").encode("utf-8"))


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


def scenario_text(resolved: dict | None) -> str:
    """The resolved scenario mapping as the YAML text of ``scenario.yaml``."""
    return yaml.safe_dump(resolved or {}, sort_keys=False)


def write_scenario(path: Path, resolved: dict | None, text: str | None = None) -> None:
    """Write the resolved scenario mapping as YAML (``text``: its :func:`scenario_text`, if known)."""
    path.write_text(scenario_text(resolved) if text is None else text, encoding="utf-8")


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
    """Read a results directory (or its ``signals.npy`` or ``signals.csv``).

    ``signals.npy`` is read when there is one, else ``signals.csv``; the arrays are float64 either way
    and the same bit for bit for the same run (integers beyond 2**53 rounded to the nearest float64;
    text columns of a CSV are object arrays).

    Raises
    ------
    CosimError
        If the directory has neither ``signals.npy`` nor ``signals.csv``.
    """
    path = Path(path)
    if path.is_file():
        path = path.parent
    csv_path = path / SIGNALS
    if (path / SIGNALS_NPY).is_file():
        data = _read_npy(path / SIGNALS_NPY)
        arrays = {n: data[n].astype(np.float64) for n in data.dtype.names}
        return _result(path, arrays)
    if not csv_path.is_file():
        raise CosimError(f"{path}: not a results directory (no {SIGNALS_NPY} or {SIGNALS})")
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
    return _result(path, arrays)


def _result(path: Path, arrays: dict[str, np.ndarray]) -> Result:
    meta = json.loads((path / RUN).read_text()) if (path / RUN).is_file() else {}
    metrics = json.loads((path / METRICS).read_text()) if (path / METRICS).is_file() else {}
    time = arrays.pop("time", np.array([]))
    return Result(path=path, time=time, signals=arrays, metadata=meta, metrics=metrics)
