"""``lpmsm bench --sweep``: Fig. 7d cases per second through the sweep engine, on 1 and 2 Dask workers and in
this process without Dask, and the Dask overhead per case.

The sweep: ``fig7d-proposed-late-estimate`` (the three-FMU Fig. 7d that ``lpmsm bench`` times) cut to 0.3 s simulated (three FMUs at 1 ms) with the plant's mass on a grid
of ``cases`` values from M to 3M, one metric, no signals kept. Both local clusters (one and two
worker processes, one thread each) are started once, before the timing, and each runs the sweep
once untimed (the FMUs installed and instantiated on its workers). Then in each of ``repeat``
interleaved rounds the same sweep runs in this process (``workers=0``), on the 1-worker and on the
2-worker cluster. Two times are taken per run: the whole :func:`run_sweep` call (the check of every
case included) and its execution (from the first case submitted to the last row written, the
check excluded). Every run's metric column is checked bit for bit against the first in-process run
before a time is reported.

``dask_overhead_per_case_s`` is, in the fastest 1-worker round, (execution - the sum of the cases'
own wall times on the worker) / cases: what Dask adds to a case (scheduling, transfers, the gap between
two tasks), against ``loop_s``, the master loop of one case (:meth:`Session.evaluate`'s
``stats.wall_time``). ``dask_1_minus_in_process_per_case_s`` compares with the in-process run, where
the table and the progress share the core with the cases (so it can come out negative).
"""
from __future__ import annotations

import contextlib
import logging
import statistics
import tempfile
import time
from pathlib import Path

__all__ = ["run_sweep_bench", "format_sweep_table"]

METRIC = "tracking_error_2norm"


def _write_sweep(folder: Path, cases: int) -> Path:
    path = folder / "bench-fig7d.yaml"
    path.write_text(f"name: bench-fig7d\nbase: fig7d-proposed-late-estimate\nset: {{stop_time: 0.3}}\nvary:\n  - plant.M: {{linspace: [4.55, 13.65, {cases}]}}\n"
                    f"metrics: [{METRIC}]\n", encoding="utf-8")
    return path


def _loop_s(sweep: Path, n: int = 20, fmu_dir=None) -> tuple[float, float]:
    """(min, median) of the master loop of one case, over ``n`` cases of the sweep in one session."""
    from lpmsm.orchestrator.runner import Session
    from lpmsm.orchestrator.sweep_spec import case_scenario, load_sweep

    spec = load_sweep(sweep)
    loops = []
    with Session(fmu_dir=fmu_dir) as session:
        for case in spec.cases[:n]:
            loops.append(session.evaluate(case_scenario(spec, case)).stats.wall_time)
    return min(loops), statistics.median(loops)


def run_sweep_bench(cases: int = 200, repeat: int = 3, *, fmu_dir=None, progress=None) -> dict:
    """Time the sweep ``repeat`` times each way (interleaved); a dict of the numbers (see the module docstring)."""
    from lpmsm.orchestrator.sweep_run import check_sweep, dask_client, run_sweep
    from lpmsm.paper.bench import machine_info

    say = progress or (lambda line: None)
    logging.getLogger("distributed").setLevel(logging.WARNING)  # no INFO lines as the clusters close
    with tempfile.TemporaryDirectory(prefix="lpmsm-bench-sweep-") as tmp:
        tmp = Path(tmp)
        sweep = _write_sweep(tmp, cases)
        t0 = time.perf_counter()
        check_sweep(sweep, fmu_dir=fmu_dir)
        check_s = time.perf_counter() - t0
        loop_min, loop_median = _loop_s(sweep, fmu_dir=fmu_dir)
        clients, startup = {}, {}
        with contextlib.ExitStack() as stack:  # both clusters as run_sweep makes them (dask_client)
            for n in (1, 2):
                t0 = time.perf_counter()
                clients[n] = stack.enter_context(dask_client(n))
                startup[n] = time.perf_counter() - t0
                say(f"bench --sweep: {n}-worker cluster up in {startup[n]:.2f} s; warming it up")
                run_sweep(sweep, tmp / f"warm{n}", client=clients[n], fmu_dir=fmu_dir)
            ways = {"in-process": {"workers": 0}, "dask-1": {"client": clients[1]}, "dask-2": {"client": clients[2]}}
            times = {w: {"whole": [], "execution": [], "in_case": []} for w in ways}
            reference = None
            for r in range(repeat):
                for way, kwargs in ways.items():
                    t0 = time.perf_counter()
                    df = run_sweep(sweep, tmp / f"{way}-{r}", fmu_dir=fmu_dir, **kwargs)
                    whole = time.perf_counter() - t0
                    values = df[METRIC].tolist()
                    if reference is None:
                        reference = values
                    if values != reference or list(df["status"]) != ["ok"] * cases:
                        raise RuntimeError(f"bench --sweep: {way} round {r + 1}: the metric differs from the "
                                           "in-process run (or a case failed); no time is reported")
                    times[way]["whole"].append(whole)
                    times[way]["execution"].append(df.attrs["summary"]["wall_s"])
                    times[way]["in_case"].append(float(df["wall_time_s"].sum()))
                    say(f"bench --sweep: round {r + 1}/{repeat} {way}: {cases / whole:.1f} cases/s whole, "
                        f"{cases / df.attrs['summary']['wall_s']:.1f} executing")
    out = {"machine": machine_info(), "cases": cases, "repeat": repeat, "interleaved": True,
           "scenario": "fig7d-proposed-late-estimate (0.3 s simulated, 3 FMUs at 1 ms)", "check_s": check_s,
           "cluster_startup_s": {str(n): s for n, s in startup.items()},
           "loop_s": {"min": loop_min, "median": loop_median}, "ways": {}}
    for way, t in times.items():
        best_exec, best_whole = min(t["execution"]), min(t["whole"])
        out["ways"][way] = {"execution_s": {"min": best_exec, "median": statistics.median(t["execution"])},
                            "whole_s": {"min": best_whole, "median": statistics.median(t["whole"])},
                            "cases_per_s": cases / best_exec, "cases_per_s_whole": cases / best_whole}
    w = out["ways"]
    out["cases_per_s_1_worker"] = w["dask-1"]["cases_per_s"]
    out["cases_per_s_2_workers"] = w["dask-2"]["cases_per_s"]
    out["scaling_2_over_1"] = w["dask-2"]["cases_per_s"] / w["dask-1"]["cases_per_s"]
    out["in_process_case_s"] = w["in-process"]["execution_s"]["min"] / cases
    # what a case costs on one worker beyond its own run there (scheduling, transfers, idle gaps), from the
    # fastest 1-worker round: its execution time minus the sum of the cases' wall times on the worker
    best = min(range(repeat), key=lambda i: times["dask-1"]["execution"][i])
    out["dask_overhead_per_case_s"] = (times["dask-1"]["execution"][best] - times["dask-1"]["in_case"][best]) / cases
    out["dask_overhead_ratio_to_loop"] = out["dask_overhead_per_case_s"] / loop_min
    out["dask_1_minus_in_process_per_case_s"] = \
        (w["dask-1"]["execution_s"]["min"] - w["in-process"]["execution_s"]["min"]) / cases
    return out


def format_sweep_table(r: dict) -> str:
    """The human-readable table of :func:`run_sweep_bench`'s result."""
    m = r["machine"]
    lines = [f"lpmsm bench --sweep: {r['cases']} cases of {r['scenario']}, {r['repeat']} interleaved round(s)",
             f"machine: {m.get('cpu_model')}, {m.get('cpu_count')} CPUs, load {m.get('load_average')}; "
             f"Python {m.get('python')}",
             f"check of every case: {r['check_s']:.3f} s ({1e3 * r['check_s'] / r['cases']:.2f} ms per case); "
             f"clusters up in {', '.join(f'{s:.2f} s ({n} worker(s))' for n, s in r['cluster_startup_s'].items())}",
             f"master loop of one case: min {1e3 * r['loop_s']['min']:.2f} ms, median {1e3 * r['loop_s']['median']:.2f} ms",
             "",
             f"{'way':<12} {'exec min':>10} {'exec med':>10} {'whole min':>10} {'cases/s':>9} {'whole c/s':>10}"]
    for way, t in r["ways"].items():
        lines.append(f"{way:<12} {t['execution_s']['min']:>9.3f}s {t['execution_s']['median']:>9.3f}s "
                     f"{t['whole_s']['min']:>9.3f}s {t['cases_per_s']:>9.1f} {t['cases_per_s_whole']:>10.1f}")
    lines += ["",
              f"2 workers / 1 worker: {r['scaling_2_over_1']:.2f}x; {r['cases_per_s_2_workers']:.1f} cases/s on 2 workers",
              f"in-process case (check, reset, loop, row): {1e3 * r['in_process_case_s']:.2f} ms",
              f"Dask overhead per case on 1 worker (execution minus the cases' own time on the worker): "
              f"{1e3 * r['dask_overhead_per_case_s']:.2f} ms = {100 * r['dask_overhead_ratio_to_loop']:.1f} % of the "
              f"loop; 1 worker minus in-process: {1e3 * r['dask_1_minus_in_process_per_case_s']:+.2f} ms per case"]
    return "\n".join(lines)
