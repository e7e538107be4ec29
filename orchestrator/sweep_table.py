"""A sweep's results table: ``results.csv`` written row by row, ``results.parquet`` and ``units.json`` at the end.

Columns, in order: ``case`` (index in the expansion), ``case_hash`` (SHA-256 of the case's resolved
scenario and files, the key of ``--resume``), one column per varied key (as the sweep file writes it,
durations in seconds), one per metric (SI; units in ``units.json`` and in the Parquet schema's field
metadata), ``status`` (``ok``, ``unstable``, ``terminated``, ``failed``, ``timeout``), ``error``,
``wall_time_s``, ``worker``, ``attempts``.

``results.csv`` is appended and flushed at every row, so a sweep killed outright loses at most the
cases that were running. Floats are written with ``repr`` (read back bit for bit), a missing value
as an empty field. A row cut short by a kill is dropped when the file is read back.
"""
from __future__ import annotations

import csv
import json
import math
import os
from pathlib import Path
from typing import Iterable

__all__ = ["DONE_STATUSES", "ResultsTable", "read_rows"]

RESULTS_CSV = "results.csv"
RESULTS_PARQUET = "results.parquet"
UNITS_JSON = "units.json"
#: Statuses of a finished case, kept by ``--resume``; the others (failed, timeout) are run again.
DONE_STATUSES = ("ok", "unstable", "terminated")
TAIL = ("status", "error", "wall_time_s", "worker", "attempts")


def _text(value) -> str:
    if value is None:
        return ""
    if isinstance(value, bool):
        return str(int(value))
    if isinstance(value, float):
        return repr(value)
    return str(value)


def _number(text: str):
    """A CSV field read back: int, float (exact), or the text itself; '' -> None."""
    if text == "":
        return None
    try:
        return int(text)
    except ValueError:
        pass
    try:
        return float(text)
    except ValueError:
        return text


def read_rows(path: Path) -> tuple[list[str], list[dict]]:
    """The header and complete rows of a ``results.csv`` (a row cut short by a kill is left out)."""
    with open(path, newline="", encoding="utf-8") as fh:
        text = fh.read()
    complete = text if text.endswith("\n") else text[:text.rfind("\n") + 1]
    rows = list(csv.reader(complete.splitlines(keepends=True)))
    if not rows:
        return [], []
    header = rows[0]
    out = []
    for r in rows[1:]:
        if len(r) != len(header):
            continue
        row = {}
        for name, field in zip(header, r):
            row[name] = field if name in ("case_hash", "status", "error", "worker") else _number(field)
        row["error"] = row["error"] or None
        out.append(row)
    return header, out


class ResultsTable:
    """The table of one sweep's results folder.

    Parameters
    ----------
    out : Path
        The results folder (created).
    columns : sequence of str
        The varied keys (value columns).
    metrics : mapping of str to str
        Metric label -> SI unit.
    kept : iterable of dict
        Rows carried over from an earlier run (``--resume``): written first.
    """

    def __init__(self, out: Path, columns: Iterable[str], metrics: dict[str, str], kept: Iterable[dict] = ()) -> None:
        self.out = Path(out)
        self.out.mkdir(parents=True, exist_ok=True)
        self.columns = tuple(columns)
        self.units = dict(metrics)
        self.header = ["case", "case_hash", *self.columns, *self.units, *TAIL]
        self.rows: dict[int, dict] = {}
        tmp = self.out / f".{RESULTS_CSV}.tmp"
        with open(tmp, "w", newline="", encoding="utf-8") as fh:
            writer = csv.writer(fh)
            writer.writerow(self.header)
            for row in kept:
                writer.writerow([_text(row.get(c)) for c in self.header])
                self.rows[row["case"]] = row
        os.replace(tmp, self.out / RESULTS_CSV)
        (self.out / RESULTS_PARQUET).unlink(missing_ok=True)
        self._fh = open(self.out / RESULTS_CSV, "a", newline="", encoding="utf-8")
        self._writer = csv.writer(self._fh)

    def add(self, row: dict) -> None:
        """Append one finished case (a dict with the header's keys) and flush it to disk."""
        self._writer.writerow([_text(row.get(c)) for c in self.header])
        self._fh.flush()
        self.rows[row["case"]] = row

    def close(self) -> None:
        """Close ``results.csv`` and write ``results.parquet`` and ``units.json`` from every row, by case."""
        if not self._fh.closed:
            self._fh.close()
        (self.out / UNITS_JSON).write_text(json.dumps(self.units, indent=2) + "\n", encoding="utf-8")
        write_parquet(self.out / RESULTS_PARQUET, self.frame())

    def frame(self):
        """The rows as a pandas DataFrame, by case; ``attrs["units"]``: metric -> unit."""
        import pandas as pd

        rows = [self.rows[k] for k in sorted(self.rows)]
        df = pd.DataFrame([{c: r.get(c) for c in self.header} for r in rows], columns=self.header)
        for m in self.units:
            df[m] = pd.to_numeric(df[m].map(lambda v: math.nan if v is None else v), errors="coerce")
        df.attrs["units"] = dict(self.units)
        return df


def write_parquet(path: Path, df) -> None:
    """Write ``df`` as Parquet (pyarrow), each metric field's unit in its metadata; atomic."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    table = pa.Table.from_pandas(df, preserve_index=False)
    units = df.attrs.get("units", {})
    fields = [f.with_metadata({"unit": units[f.name]}) if f.name in units else f for f in table.schema]
    table = table.cast(pa.schema(fields, metadata=table.schema.metadata))
    tmp = path.with_name(f".{path.name}.tmp")
    pq.write_table(table, tmp)
    os.replace(tmp, path)
