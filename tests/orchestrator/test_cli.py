"""The run, check and plot commands end to end on probe FMUs, and the signal sources."""
from __future__ import annotations

import json

import numpy as np
import pytest

from lpmsm.orchestrator.cli import main
from lpmsm.orchestrator.results import load_result
from lpmsm.orchestrator.scenario import Constant, CsvSignal, Ramp, Sine, Step, Table
from lpmsm.orchestrator.signals import make_signal

from conftest import write_scenario


@pytest.fixture
def scenario(tmp_path, clock_fmu, echo_fmu):
    return write_scenario(tmp_path / "s.yaml", f"""
        name: cli-probe
        stop_time: 0.02
        master: {{order: [clock, echo]}}
        fmus:
          clock: {{fmu: {clock_fmu}, step: 1 ms}}
          echo: {{fmu: {echo_fmu}, step: 2 ms}}
        connections:
          echo.u: {{from: clock.t_end, delay: 4 ms, gain: 1000}}
        record: {{interval: 1 ms, variables: [clock.t_end, echo.y]}}
        metrics:
          final: {{signal: echo.y}}
          peak: {{signal: clock.t_end, unit: s}}
        """)


def test_run_prints_metrics_and_applies_overrides(scenario, tmp_path, capsys):
    code = main(["run", str(scenario), "--out", str(tmp_path / "out"), "--set", "echo.gain=2.0", "--quiet"])
    out = capsys.readouterr().out
    assert code == 0
    assert "cli-probe: 30 FMU steps" in out
    lines = out.splitlines()
    assert lines[1].split() == ["metric", "value", "unit", "signal"]
    assert lines[2].split() == ["final", "30", "echo.y"]
    assert lines[3].split() == ["peak", "0.02", "s", "clock.t_end"]
    r = load_result(tmp_path / "out")
    # echo's last step at 18 ms read clock.t_end of tick 14 = 15 ms, times 1000, times gain 2 (--set)
    assert r["echo.y"][-1] == pytest.approx(30.0)
    metrics = json.loads((tmp_path / "out" / "metrics.json").read_text())
    assert metrics["final"] == {"kind": "final", "signal": "echo.y", "value": pytest.approx(30.0), "unit": ""}
    resolved = (tmp_path / "out" / "scenario.yaml").read_text()
    assert "gain: 2.0" in resolved


def test_check_summarises_without_running(scenario, tmp_path, capsys):
    assert main(["check", str(scenario)]) == 0
    out = capsys.readouterr().out
    assert f"{scenario}: ok (cli-probe)" in out
    assert "base step 0.001 s, stop 0.02 s = 20 ticks, gauss-seidel (explicit order: clock -> echo)" in out
    assert "delay clock.t_end -> echo.u: 4 ticks = 0.004 s" in out
    assert not (tmp_path / "results").exists()


def test_plot_overlays_runs(scenario, tmp_path, capsys):
    for name in ("a", "b"):
        assert main(["run", str(scenario), "--out", str(tmp_path / name), "--quiet"]) == 0
    png = tmp_path / "p.png"
    assert main(["plot", str(tmp_path / "a"), str(tmp_path / "b"), "--signals", "echo.y", "clock.t_end",
                 "--labels", "first", "second", "--out", str(png)]) == 0
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert main(["plot", str(tmp_path / "a"), "--signals", "echo.yy"]) == 1
    assert "no recorded signal 'echo.yy'; did you mean 'echo.y'?" in capsys.readouterr().err


def test_paper_layout_plot(tmp_path, capsys):

    out = tmp_path / "r"
    out.mkdir()
    t = np.linspace(0, 0.3, 301)
    cols = ["controller.x_cmd", "controller.x_ref", "plant.x", "plant.v", "controller.iq_c", "observer.eps_d",
            "observer.iq_comp", "observer.dM_hat"]
    data = np.column_stack([t] + [np.sin(t * (i + 1)) for i in range(len(cols))])
    np.savetxt(out / "signals.csv", data, delimiter=",", header=",".join(["time", *cols]), comments="")
    png = tmp_path / "paper.png"
    assert main(["plot", str(out), "--out", str(png)]) == 0
    assert png.stat().st_size > 10_000
    width, height = int.from_bytes(png.read_bytes()[16:20], "big"), int.from_bytes(png.read_bytes()[20:24], "big")
    assert (width, height) == (1440, 864)  # the paper's two columns of three panels (6 x 2.4 in each, 120 dpi)
    from lpmsm.orchestrator.plotting import matching_layout
    from lpmsm.paper.layouts import PAPER_LAYOUT

    assert matching_layout(load_result(out), [PAPER_LAYOUT]) is PAPER_LAYOUT


@pytest.mark.parametrize("spec, samples", [
    (Constant(value=2.0), [(0.0, 2.0), (5.0, 2.0)]),
    (Step(at=0.1, before=1.0, after=3.0), [(0.0999, 1.0), (0.1, 3.0)]),
    (Ramp(start=0.1, slope=2.0, initial=1.0, stop=0.2), [(0.0, 1.0), (0.15, 1.1), (0.3, 1.2)]),
    (Sine(amplitude=2.0, frequency=10.0, phase=0.0, offset=1.0, start=0.1), [(0.05, 1.0), (0.125, 3.0)]),
    (Table(times=(0.0, 0.1, 0.2), values=(0.0, 1.0, 0.0)), [(-1.0, 0.0), (0.05, 0.5), (0.15, 0.5), (9.0, 0.0)]),
    (Table(times=(0.0, 0.1), values=(0.0, 1.0), interpolation="hold"), [(0.05, 0.0), (0.1, 1.0)]),
])
def test_signals(spec, samples):
    fn = make_signal(spec)
    for t, want in samples:
        assert fn(t) == pytest.approx(want, abs=1e-12)


def test_csv_signal(tmp_path):
    (tmp_path / "c.csv").write_text("time,x,y\n0,0,1\n0.1,1,2\n0.2,0,3\n")
    fn = make_signal(CsvSignal(path=tmp_path / "c.csv", column="x", time_column="time"))
    assert fn(0.05) == pytest.approx(0.5) and fn(0.3) == 0.0
    from lpmsm.orchestrator.errors import ScenarioError

    with pytest.raises(ScenarioError, match=r"c\.csv: no column 'z'"):
        make_signal(CsvSignal(path=tmp_path / "c.csv", column="z", time_column="time"))


def test_bad_override_names_the_option(scenario, capsys):
    assert main(["run", str(scenario), "--set", "echo.gian=2", "--quiet"]) == 1
    err = capsys.readouterr().err
    assert err == (f"lpmsm: error: {scenario}: --set echo.gian: FMU 'echo' (ProbeEcho) has no variable 'gian'; "
                   "did you mean 'gain'?\n")
