"""Run a sweep: check every case, run them on Dask workers (or in this process), tabulate the results.

>>> from lpmsm.orchestrator.sweep_run import run_sweep
>>> df = run_sweep("fig6-stability-map", "results/fig6", workers=2)      # doctest: +SKIP
>>> df[df.status == "ok"].groupby("plant.M")["e_2norm"].max()           # doctest: +SKIP

By default an embedded local Dask cluster (:class:`distributed.LocalCluster`) of ``workers``
processes with one thread each runs the cases: a pythonfmu FMU runs in its host's interpreter, so
threads would serialize on it. ``scheduler="tcp://host:8786"`` runs the same sweep on an existing
cluster, ``client=`` on a user's own :class:`distributed.Client`, ``workers=0`` in this process
without Dask. Every way gives the same metric values bit for bit (each case runs on reset FMU
instances, :meth:`~lpmsm.orchestrator.runner.Session.evaluate`).
"""
from __future__ import annotations

import contextlib
import hashlib
import json
import math
import os
import sys
import time
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Callable, Iterable, Iterator

from lpmsm.orchestrator.errors import CosimError, Interrupted, ScenarioError
from lpmsm.orchestrator.interrupts import deferred_signals
from lpmsm.orchestrator.runner import Session, metric_units
from lpmsm.orchestrator.scenario import CsvSignal
from lpmsm.orchestrator.sweep_spec import Sweep, case_prefix, case_scenario, load_sweep
from lpmsm.orchestrator.sweep_table import DONE_STATUSES, RESULTS_CSV, ResultsTable, read_rows
from lpmsm.orchestrator.sweep_worker import (CaseTask, Job, SweepFiles, case_row, close_session, current_case,
                                             run_batch, run_case, sha256_file)

__all__ = ["SweepPlan", "check_sweep", "dask_client", "run_sweep"]

#: Problems listed one per line before the rest are counted.
MAX_PROBLEMS = 20
#: Most cases in one Dask task (fewer when there are few cases per worker).
MAX_BATCH = 8
#: Seconds between two looks at what the workers run, when the sweep has a timeout.
WATCH_EVERY = 1.0


@dataclass(frozen=True, slots=True, kw_only=True)
class SweepPlan:
    """A checked sweep: one task per case, the files they need (SHA-256 -> (name, path)) and the metrics' units."""

    sweep: Sweep
    tasks: tuple[CaseTask, ...]
    files: dict[str, tuple[str, Path]]
    units: dict[str, str]
    job: Job


def check_sweep(sweep: Sweep | Path | str, *, fmu_dir: Path | str | None = None) -> SweepPlan:
    """Load ``sweep`` (a file or a plug-in's sweep name) and check every case it expands to, like a scenario.

    Built-in FMUs are built into ``fmu_dir`` here, once, before anything runs.

    Raises
    ------
    ScenarioError
        With the problems of every case, one line each (the first :data:`MAX_PROBLEMS`, then a count).
    """
    if not isinstance(sweep, Sweep):
        sweep = load_sweep(sweep)
    problems: dict[str, list[int]] = {}  # a problem (after its case prefix) -> the cases that have it
    tasks = []
    files: dict[str, tuple[str, Path]] = {}
    units: dict[str, str] = {}
    labels = None
    csv_sha: dict[Path, str] = {}  # a CSV input file's SHA-256, read once however many cases use it
    with Session(fmu_dir=fmu_dir) as session:
        for case in sweep.cases:
            prefix = case_prefix(sweep, case)
            try:
                setup = session.prepare(case_scenario(sweep, case))
            except CosimError as exc:  # the case's scenario, or against the FMUs (variables, types, timing)
                for line in str(exc).splitlines():
                    problems.setdefault(line.removeprefix(prefix), []).append(case.index)
                continue
            scn = setup.scenario
            have = [m.label for m in scn.metrics]
            wanted = list(sweep.metrics) if sweep.metrics is not None else have
            wanted += [c.metric for c in sweep.unstable if c.metric not in wanted]
            missing = [m for m in wanted if m not in have]
            if missing:
                problems.setdefault(f"no metric {', '.join(map(repr, missing))} in the case's scenario (it has "
                                    f"{', '.join(have) or 'none'})", []).append(case.index)
                continue
            if labels is None:
                labels = wanted
                units = {label: unit for label, unit in metric_units(setup).items() if label in wanted}
            shipped = []
            for spec in scn.fmus:
                info = setup.infos[spec.name]
                files.setdefault(info.sha256, (info.path.name, info.path))
                shipped.append((("fmus", spec.name, "fmu"), info.sha256))
            for inp in scn.inputs:
                if isinstance(inp.signal, CsvSignal):
                    path = inp.signal.path
                    sha = csv_sha[path] = csv_sha.get(path) or sha256_file(path)
                    files.setdefault(sha, (inp.signal.path.name, inp.signal.path))
                    shipped.append((("inputs", str(inp.target), "file"), sha))
            tasks.append(CaseTask(case=case, hash=case_hash(scn.resolved, shipped, labels), files=tuple(shipped)))
    if problems:
        lines = [_problem_line(sweep, text, cases) for text, cases in problems.items()]
        shown = lines[:MAX_PROBLEMS]
        if len(lines) > MAX_PROBLEMS:
            shown.append(f"{sweep.source}: ... and {len(lines) - MAX_PROBLEMS} more problems")
        raise ScenarioError("\n".join(shown), problems=shown)
    labels = tuple(labels or ())
    key = hashlib.sha256(json.dumps([str(sweep.source), sorted(files), labels], sort_keys=True).encode()).hexdigest()
    job = Job(key=key[:16], sweep=replace(sweep, cases=()), metrics=labels, keep_signals=sweep.signals,
              timeout_s=sweep.timeout_s)
    return SweepPlan(sweep=sweep, tasks=tuple(tasks), files=files, units=units, job=job)


def _problem_line(sweep: Sweep, text: str, cases: list[int]) -> str:
    """One line for a problem that ``cases`` share: a single case is named with its values, several are
    counted (a problem of ``set`` or of the base is said once, not once per case)."""
    if len(cases) == 1:
        return case_prefix(sweep, sweep.cases[cases[0]]) + text
    which = "every case" if len(cases) == len(sweep.cases) else \
        f"{len(cases)} cases ({', '.join(map(str, cases[:5]))}{', ...' if len(cases) > 5 else ''})"
    return f"{sweep.source}: {which}: {text}"


def case_hash(resolved: dict, files, metrics) -> str:
    """SHA-256 of what decides a case's results: its resolved scenario mapping (``Scenario.resolved``, the
    base with the case's settings), the SHA-256 of each file it uses (FMUs, CSV inputs) and the metrics
    tabulated."""
    text = json.dumps({"scenario": resolved, "files": sorted(map(list, files)),
                       "metrics": list(metrics)}, sort_keys=True, default=str)
    return hashlib.sha256(text.encode()).hexdigest()


def run_sweep(sweep: Sweep | Path | str, out_dir: Path | str | None = None, *, workers: int | None = None,
              scheduler: str | None = None, client=None, resume: bool = False, fmu_dir: Path | str | None = None,
              progress: Callable[[dict], None] | bool | None = None):
    """Run every case of ``sweep`` and return the results table as a pandas DataFrame.

    Parameters
    ----------
    sweep : Sweep or path
        The sweep, its YAML file, or a plug-in's sweep name.
    out_dir : path, optional
        Results folder (default ``results/<sweep name>``): ``results.csv`` (written row by row),
        ``results.parquet``, ``units.json`` and, when the sweep keeps signals, ``cases/<case>/``.
    workers : int, optional
        Worker processes of the embedded local cluster (default: the CPUs this process may use);
        0 runs the cases in this process, without Dask.
    scheduler : str, optional
        Address of an existing Dask scheduler (``tcp://host:8786``) instead of a local cluster.
    client : distributed.Client, optional
        A user's own client (not closed here).
    resume : bool
        Keep the rows of ``out_dir/results.csv`` whose case (by its hash) is unchanged and finished;
        run only the missing, failed and timed-out cases.
    fmu_dir : path, optional
        Cache folder of the built-in FMUs (built here, then shipped to the workers).
    progress : callable or bool, optional
        ``progress(counts)`` after every case (``done``, ``failed``, ``remaining``, ``rate``, ``eta_s``);
        True prints a progress line to stderr.

    Raises
    ------
    ScenarioError
        Before anything runs, when the sweep or any of its cases is invalid.
    Interrupted
        On SIGINT or SIGTERM (the rows finished so far stay in the table, ``results.parquet`` is written).
    """
    plan = check_sweep(sweep, fmu_dir=fmu_dir)
    sweep = plan.sweep
    out = Path(out_dir) if out_dir is not None else Path("results") / sweep.name
    kept = _kept_rows(out, plan) if resume else []
    table = ResultsTable(out, sweep.columns, plan.units, kept)
    done = {row["case"] for row in kept}
    todo = [t for t in plan.tasks if t.case.index not in done]
    meter = _Meter(len(plan.tasks), len(done), progress)

    def finished(raw: dict, attempts: int = 1) -> None:
        row = _table_row(plan, raw, attempts)
        if raw.get("signals") is not None:
            _write_case_signals(out, plan, row, raw["signals"])
        table.add(row)
        meter.add(row["status"])

    try:
        with deferred_signals() as pending:
            if todo:
                if workers == 0 and scheduler is None and client is None:
                    _run_here(plan, todo, finished, pending)
                else:
                    _run_on_dask(plan, todo, finished, pending, workers=workers, scheduler=scheduler, client=client)
            if pending:
                raise Interrupted(pending[0], 0.0, during="the sweep")
    finally:
        table.close()
    df = table.frame()
    df.attrs.update(summary=meter.info(), name=sweep.name, out=str(out))
    return df


# --------------------------------------------------------------------------- rows


def _table_row(plan: SweepPlan, raw: dict, attempts: int) -> dict:
    task = plan.tasks[raw["case"]]  # one task per case, in case order
    row = {"case": raw["case"], "case_hash": raw["case_hash"], **task.case.values}
    row.update({m: raw["metrics"].get(m) for m in plan.job.metrics})
    row.update(status=_status(plan.sweep, raw["status"], row), error=raw["error"], wall_time_s=raw["wall_time_s"], worker=raw["worker"],
               attempts=attempts)
    return row


def _status(sweep: Sweep, status: str, row: dict) -> str:
    """A finished case's status in the table: ``ok`` and ``unstable`` by the sweep's conditions on the row's
    metrics (so a kept row is judged again by today's conditions), any other status as it is."""
    if status not in ("ok", "unstable"):
        return status
    unstable = any(c.holds(float(row[c.metric])) for c in sweep.unstable if row.get(c.metric) is not None)
    return "unstable" if unstable else "ok"


def _kept_rows(out: Path, plan: SweepPlan) -> list[dict]:
    """The rows of an earlier ``results.csv`` whose case is unchanged and finished, renumbered to today's cases."""
    path = out / RESULTS_CSV
    if not path.is_file():
        return []
    _, rows = read_rows(path)
    by_hash = {t.hash: t for t in plan.tasks}
    kept = {}
    for row in rows:
        task = by_hash.get(row.get("case_hash"))
        if task is None or row.get("status") not in DONE_STATUSES or task.case.index in kept:
            continue
        if any(m not in row for m in plan.job.metrics):
            continue
        new = {**row, "case": task.case.index, **task.case.values}
        new["status"] = _status(plan.sweep, new["status"], new)
        kept[task.case.index] = new
    return [kept[k] for k in sorted(kept)]


def _write_case_signals(out: Path, plan: SweepPlan, row: dict, npy: bytes) -> None:
    """``cases/<case>/``: ``signals.npy``, ``metrics.json`` and a ``run.json``, readable by ``lpmsm plot``."""
    folder = out / "cases" / str(row["case"])
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "signals.npy").write_bytes(npy)
    meta = {"scenario": f"{plan.sweep.name} case {row['case']}", "status": row["status"], "error": row["error"],
            "case_hash": row["case_hash"], "values": {k: row[k] for k in plan.sweep.columns}}
    (folder / "run.json").write_text(json.dumps(meta, indent=2, default=str) + "\n", encoding="utf-8")
    metrics = {m: {"value": row[m], "unit": plan.units.get(m, "")} for m in plan.job.metrics}
    (folder / "metrics.json").write_text(json.dumps(metrics, indent=2) + "\n", encoding="utf-8")


# --------------------------------------------------------------------------- executors


def _run_here(plan: SweepPlan, todo: list[CaseTask], finished, pending: list[int]) -> None:
    """Every case in this process, one after another, on one session (no Dask)."""
    paths = {sha: path for sha, (_, path) in plan.files.items()}
    try:
        for task in todo:
            if pending:
                return
            row = run_case(plan.job, paths, task, "local", interrupt=pending)
            finished(row)
    finally:
        close_session()


def _batches(todo: list[CaseTask], workers: int) -> list[list[CaseTask]]:
    size = max(1, min(MAX_BATCH, len(todo) // max(1, 16 * workers)))
    return [todo[i:i + size] for i in range(0, len(todo), size)]


@contextlib.contextmanager
def dask_client(workers: int | None = None, scheduler: str | None = None, client=None) -> Iterator:
    """A :class:`distributed.Client` as :func:`run_sweep` makes one: ``client`` itself (not closed), one of the
    scheduler at ``scheduler``, else of an embedded local cluster of ``workers`` processes (default: the usable
    CPUs) with one thread each, one task per worker at a time. Several sweeps can share it (``client=``)."""
    if client is not None:
        yield client
        return
    import dask
    from distributed import Client, LocalCluster

    if scheduler is not None:
        try:
            with Client(scheduler, timeout="30s") as own:
                yield own
        except OSError as exc:
            raise CosimError(f"cannot reach the Dask scheduler at {scheduler}: {exc}") from None
        return
    n = workers if workers is not None else len(os.sched_getaffinity(0))
    # one task per worker at a time (a killed worker takes only the case it ran); a worker death ends
    # the task at once, and the sweep itself retries its cases (retries per case, counted in the table)
    with dask.config.set({"distributed.scheduler.worker-saturation": 1.0,
                          "distributed.scheduler.allowed-failures": 0,
                          "distributed.worker.daemon": False}):
        with LocalCluster(n_workers=n, threads_per_worker=1, processes=True, dashboard_address="127.0.0.1:0",
                          silence_logs=40) as cluster, Client(cluster) as own:
            yield own


def _run_on_dask(plan: SweepPlan, todo: list[CaseTask], finished, pending: list[int], *, workers, scheduler,
                 client) -> None:
    from distributed import wait
    from distributed.scheduler import KilledWorker

    with dask_client(workers, scheduler, client) as dc:
        dc.wait_for_workers(1, timeout=120)
        n_workers = len(dc.scheduler_info()["workers"])
        plugin = SweepFiles(plan.job, {sha: (name, path.read_bytes()) for sha, (name, path) in plan.files.items()})
        try:
            dc.register_plugin(plugin, name=plugin.name)
        except (ImportError, ModuleNotFoundError) as exc:
            raise CosimError(f"the Dask workers cannot import the sweep engine ({exc}); install lpmsm-cosim on "
                             "every worker machine") from None
        attempts: dict[int, int] = {}
        live = {}

        def submit(batch: list[CaseTask]) -> None:
            for t in batch:
                attempts[t.case.index] = attempts.get(t.case.index, 0) + 1
            fut = dc.submit(run_batch, plan.job.key, batch, pure=False,
                            key=f"lpmsm-{plan.job.key}-{batch[0].case.index}-{attempts[batch[0].case.index]}")
            live[fut] = batch

        for batch in _batches(todo, n_workers):
            submit(batch)
        stuck: set[int] = set()  # cases whose worker was restarted because they ran past the time limit
        watch = Watchdog(plan, dc) if plan.sweep.timeout_s is not None else None
        try:
            while live and not pending:
                if watch is not None:
                    for index, where, running in watch.overdue():
                        stuck.add(index)
                        task = plan.tasks[index]
                        finished(case_row(task, where, status="timeout", wall_time_s=running,
                                          error=f"timed out: still running after {running:.1f} s of wall time "
                                                f"(limit {plan.sweep.timeout_s:g} s), inside one FMU call; its "
                                                "worker was restarted"), attempts[index])
                try:
                    done, _ = wait(list(live), timeout=0.5, return_when="FIRST_COMPLETED")
                except TimeoutError:  # nothing finished within the timeout: look at the signals again
                    continue
                for fut in done:
                    batch = live.pop(fut)
                    try:
                        rows = fut.result()
                    except KilledWorker:
                        for t in batch:  # again one by one, each within its own retry budget
                            if t.case.index in stuck:
                                continue
                            if attempts[t.case.index] <= plan.sweep.retries:
                                submit([t])
                            else:
                                died = f"worker process died {attempts[t.case.index]} time(s) running this case"
                                finished(case_row(t, None, status="failed", error=died), attempts[t.case.index])
                        continue
                    except Exception as exc:  # the task itself failed (e.g. unpickling on the worker)
                        first = str(exc).strip().splitlines()[0] if str(exc).strip() else ""
                        for t in batch:
                            finished(case_row(t, None, status="failed", error=f"{type(exc).__name__}: {first}"),
                                     attempts[t.case.index])
                        continue
                    for row in rows:
                        if row["case"] not in stuck:
                            finished(row, attempts[row["case"]])
        finally:
            for fut in live:
                fut.cancel()
            with contextlib.suppress(Exception):
                dc.unregister_worker_plugin(plugin.name)


class Watchdog:
    """Finds the cases running past the sweep's time limit inside one FMU call (where the limit, looked at
    between steps, cannot stop them) and restarts their workers: the limit plus a grace of the limit
    (at least 2 s), looked at every :data:`WATCH_EVERY` seconds."""

    def __init__(self, plan: SweepPlan, client) -> None:
        self.client = client
        self.limit = plan.sweep.timeout_s + max(2.0, plan.sweep.timeout_s)
        self.last = time.perf_counter()

    def overdue(self) -> list[tuple[int, str, float]]:
        """(case, worker, seconds running) of each case past the limit, its worker restarted."""
        now = time.perf_counter()
        if now - self.last < WATCH_EVERY:
            return []
        self.last = now
        running = self.client.run(current_case, on_error="ignore")
        late = [(info["case"], where, info["running_s"]) for where, info in running.items()
                if info and info["running_s"] > self.limit]
        if late:
            self.client.restart_workers([where for _, where, _ in late], raise_for_error=False)
        return late


# --------------------------------------------------------------------------- progress


class _Meter:
    """Counts finished cases; shows a progress line (stderr) or calls ``progress(counts)``."""

    def __init__(self, total: int, done: int, progress) -> None:
        self.total, self.start_done = total, done
        self.counts = {"ok": 0, "unstable": 0, "terminated": 0, "failed": 0, "timeout": 0}
        self.t0 = time.perf_counter()
        self.progress = progress
        self.stream = sys.stderr
        self.tty = bool(progress is True and self.stream.isatty())
        self._shown = 0.0

    def add(self, status: str) -> None:
        self.counts[status] = self.counts.get(status, 0) + 1
        info = self.info()
        if callable(self.progress):
            self.progress(info)
        elif self.progress is True:
            now = time.perf_counter()
            if info["remaining"] == 0 or now - self._shown >= (0.2 if self.tty else 5.0):
                self._shown = now
                end = "\r" if self.tty and info["remaining"] else "\n"
                print(self.line(info), end=end, file=self.stream, flush=True)

    def info(self) -> dict:
        ran = sum(self.counts.values())
        wall = time.perf_counter() - self.t0
        rate = ran / wall if wall > 0 else 0.0
        remaining = self.total - self.start_done - ran
        return {"done": self.start_done + ran, "ran": ran, "failed": self.counts["failed"] + self.counts["timeout"],
                "remaining": remaining, "total": self.total, "rate": rate, "wall_s": wall,
                "eta_s": remaining / rate if rate > 0 else math.inf, "counts": dict(self.counts)}

    @staticmethod
    def line(info: dict) -> str:
        eta = f"{info['eta_s']:.0f} s" if math.isfinite(info["eta_s"]) else "?"
        return (f"cases {info['done']}/{info['total']}: {info['failed']} failed, {info['remaining']} to go, "
                f"{info['rate']:.1f} cases/s, about {eta} left   ")

