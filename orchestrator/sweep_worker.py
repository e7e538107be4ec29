"""What runs where a sweep's cases run: on a Dask worker process, or in the sweep's own process.

A sweep's files (FMUs, CSV inputs) reach the workers with the sweep, never through a shared file
system: :class:`SweepFiles` is a Dask worker plug-in holding the sweep (without its case list)
and each file's bytes keyed by its SHA-256; every worker, also one that joins or restarts later,
writes them once into its local directory. :func:`run_batch` runs cases there on one
:class:`~lpmsm.orchestrator.runner.Session` per worker process, so each case resets the FMU
instances of the case before instead of loading them again.
"""
from __future__ import annotations

import dataclasses
import hashlib
import io
import os
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from lpmsm.orchestrator.errors import CosimError, RunTimeout
from lpmsm.orchestrator.runner import Session
from lpmsm.orchestrator.sweep_spec import Case, Sweep, case_scenario

__all__ = ["CaseTask", "Job", "SweepFiles", "case_row", "current_case", "one_line", "run_batch", "run_case"]

#: Statuses a worker gives a case (the sweep adds ``unstable`` from its conditions on the metrics).
WORKER_STATUSES = ("ok", "terminated", "failed", "timeout")


@dataclass(frozen=True, slots=True, kw_only=True)
class Job:
    """What every worker needs for one sweep.

    Parameters
    ----------
    key : str
        Identifies the sweep's job (a hash of its base and files).
    sweep : Sweep
        The sweep without its cases (each task carries its own).
    metrics : tuple of str
        The metric labels to return.
    keep_signals : bool
        Return each case's recorded signals (``signals.npy`` bytes) too.
    timeout_s : float or None
        Wall-time limit of one case in seconds.
    """

    key: str
    sweep: Sweep
    metrics: tuple[str, ...]
    keep_signals: bool = False
    timeout_s: float | None = None


@dataclass(frozen=True, slots=True, kw_only=True)
class CaseTask:
    """One case to run: the case, its hash, and the files it refers to (key path -> SHA-256 of the file)."""

    case: Case
    hash: str
    files: tuple[tuple[tuple[str, ...], str], ...] = ()


def sha256_file(path: Path) -> str:
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def install_files(folder: Path, blobs: dict[str, tuple[str, bytes]]) -> dict[str, Path]:
    """Write each blob (SHA-256 -> (file name, bytes)) once under ``folder/<sha256>/<name>``; return the paths."""
    paths = {}
    for sha, (name, data) in blobs.items():
        target = folder / sha / name
        if not target.is_file() or sha256_file(target) != sha:
            target.parent.mkdir(parents=True, exist_ok=True)
            tmp = target.with_name(f".{name}.{os.getpid()}.tmp")
            tmp.write_bytes(data)
            os.replace(tmp, target)
        paths[sha] = target
    return paths


try:
    from distributed.diagnostics.plugin import WorkerPlugin as _WorkerPlugin
except ImportError:  # pragma: no cover - dask.distributed is a dependency; in-process sweeps need none of it
    _WorkerPlugin = object


class SweepFiles(_WorkerPlugin):
    """Dask worker plug-in: the sweep's job and files, installed on every worker when it starts.

    ``blobs`` maps SHA-256 -> (file name, bytes). ``name`` is unique per job, so several sweeps can
    share one cluster.
    """

    idempotent = True

    def __init__(self, job: Job, blobs: dict[str, tuple[str, bytes]]) -> None:
        self.job = job
        self.blobs = blobs
        self.name = f"lpmsm-sweep-{job.key}"

    def setup(self, worker) -> None:
        folder = Path(worker.local_directory) / "lpmsm-files"
        _JOBS[self.job.key] = (self.job, install_files(folder, self.blobs))

    def teardown(self, worker) -> None:
        _JOBS.pop(self.job.key, None)


#: Jobs installed in this process: key -> (job, SHA-256 -> local file).
_JOBS: dict[str, tuple[Job, dict[str, Path]]] = {}
#: This process's session (its FMU instances are reused by every case that runs here).
_SESSION: list[Session] = []
#: The case running in this process now: ``case`` (its index) and ``started`` (``time.perf_counter()``), or empty.
_CURRENT: dict[str, object] = {}


def current_case() -> dict:
    """What this process is running now: ``{"case": index, "running_s": seconds since it started}``, or ``{}``."""
    now = dict(_CURRENT)
    return {"case": now["case"], "running_s": time.perf_counter() - now["started"]} if now else {}


def session() -> Session:
    if not _SESSION:
        _SESSION.append(Session())
    return _SESSION[0]


def close_session() -> None:
    """Free this process's FMU instances."""
    while _SESSION:
        _SESSION.pop().close()


def run_batch(job_key: str, tasks: list[CaseTask]) -> list[dict]:
    """Run ``tasks`` of job ``job_key`` one after another on this Dask worker; one row (dict) per case."""
    from distributed import get_worker

    job, paths = _JOBS[job_key]
    where = get_worker().address
    return [run_case(job, paths, task, where) for task in tasks]


def case_row(task: CaseTask, where: str | None, *, status: str = "ok", error: str | None = None,
             wall_time_s: float | None = None) -> dict:
    """A case's row as the workers return it (:func:`run_case`), no metrics or signals yet."""
    return {"case": task.case.index, "case_hash": task.hash, "status": status, "metrics": {}, "error": error,
            "wall_time_s": wall_time_s, "worker": where, "signals": None}


def run_case(job: Job, paths: dict[str, Path], task: CaseTask, where: str, interrupt=()) -> dict:
    """Run one case on this process's session and return its row.

    The row: ``case``, ``case_hash``, ``status`` (one of :data:`WORKER_STATUSES`), ``metrics``
    (label -> value, SI), ``error`` (one line, or None), ``wall_time_s``, ``worker``, ``signals``
    (``signals.npy`` bytes when the job keeps them, else None). Only an interrupt is raised.
    """
    t0 = time.perf_counter()
    _CURRENT.update(case=task.case.index, started=t0)
    row = case_row(task, where)
    try:
        local = tuple((key, str(paths[sha])) for key, sha in task.files)
        case = dataclasses.replace(task.case, settings=task.case.settings + local)
        setup = session().prepare(case_scenario(job.sweep, case))
        ev = session().evaluate(setup, timeout=job.timeout_s, keep_signals=job.keep_signals, interrupt=interrupt)
        row["metrics"] = {m: ev.metrics[m]["value"] for m in job.metrics}
        if ev.stats.terminated is not None:
            row.update(status="terminated", error=ev.stats.terminated)
        if job.keep_signals and ev.signals is not None:
            row["signals"] = _npy_bytes(ev.signals)
    except RunTimeout as exc:
        row.update(status="timeout", error=str(exc))
    except CosimError as exc:
        row.update(status="failed", error=one_line(exc))
    except Exception as exc:  # a defect outside the FMI calls: the sweep goes on and says what it was
        row.update(status="failed", error=one_line(exc, typed=True))
    finally:
        _CURRENT.clear()
    row["wall_time_s"] = time.perf_counter() - t0
    return row


def one_line(exc: BaseException, *, typed: bool = False) -> str:
    """``exc``'s message on one line (its lines joined by '; '), led by its type when ``typed``."""
    lines = str(exc).strip().splitlines()
    text = "; ".join(line.strip() for line in lines) if lines else type(exc).__name__
    return f"{type(exc).__name__}: {text}" if typed else text


def _npy_bytes(result) -> bytes:
    """The recorded columns as ``signals.npy`` (float64 fields ``time`` and ``fmu.var``)."""
    names = ["time", *result.signals]
    cols = [result.time, *result.signals.values()]
    arr = np.zeros(len(result.time), dtype=[(n, "<f8") for n in names])
    for n, c in zip(names, cols):
        arr[n] = np.asarray(c, dtype=np.float64)
    buf = io.BytesIO()
    np.save(buf, arr, allow_pickle=False)
    return buf.getvalue()
