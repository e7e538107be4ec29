"""The ``lpmsm design`` command: JSON keys, table, overrides, errors."""
from __future__ import annotations

import json

import pytest

from lpmsm.orchestrator import cli

KEYS = ["Kvp", "mu_v", "mu_dr", "Iq_max_1cm", "c1", "d2", "Kpp_reduced", "Kpi_reduced", "Kpp_exact",
        "Kpi_exact", "dip_reduced_m", "restore_reduced_s", "dip_exact_m", "restore_exact_s",
        "dip_paper_gains_m", "restore_paper_gains_s", "phase_margin_deg", "gain_margin_db", "w_limit"]


@pytest.fixture(scope="module")
def summary():
    import io
    from contextlib import redirect_stdout
    buf = io.StringIO()
    with redirect_stdout(buf):
        assert cli.main(["design", "--json"]) == 0
    return json.loads(buf.getvalue())


def test_json_has_required_keys_in_si(summary):
    assert not set(KEYS) - set(summary)
    assert summary["Kvp"] == pytest.approx(2.407, abs=1e-3)
    assert summary["Iq_max_1cm"] == pytest.approx(7.77, abs=5e-3)
    assert summary["dip_exact_m"] == pytest.approx(10e-6, rel=5e-3)
    assert summary["restore_exact_s"] == pytest.approx(0.1, rel=5e-3)
    assert summary["dip_paper_gains_m"] == pytest.approx(9e-6, rel=0.1)
    assert set(summary["w_limit"]) == {"0", "1", "2", "3", "4"}
    assert set(summary["w_limit"]["2"]) == {"1", "1.5", "2", "2.5", "3"}
    assert summary["w_limit_gsc_branch"]["0"]["1"] is None  # no finite limit, not NaN


def test_both_readings_of_gsc_reported(summary):
    """Headline: gsc_placement 1 (no G_sc in the compensation loop); placement 0 beside it under its own keys."""
    assert summary["gsc_placement"] == 1
    assert summary["w_limit"] == summary["w_limit_gsc_identifier"] != summary["w_limit_gsc_branch"]
    assert summary["margins"] == summary["margins_gsc_identifier"]
    assert summary["phase_margin_deg"] == summary["margins_gsc_identifier"]["controller_output"]["phase_margin_deg"]
    assert summary["gain_margin_db"] == summary["gain_margin_db_gsc_identifier"]
    # 48.7 deg is reproduced with G_sc on the command branch only
    assert summary["phase_margin_deg_gsc_branch"] == pytest.approx(48.7, abs=1.5)
    assert summary["phase_margin_deg"] > 48.7 + 5
    # the Fig. 6 sentence: w = 0.5 just inside the limit at M, tau_d = 2 ms, with placement 1
    assert 0.5 < summary["w_limit"]["2"]["1"] < 0.6 < summary["w_limit_gsc_branch"]["2"]["1"]
    assert summary["closed_loop_stable_gsc_identifier"] and summary["closed_loop_stable_gsc_branch"]


def test_gsc_placement_option_switches_the_headline(capsys, summary):
    assert cli.main(["design", "--json", "--gsc-placement", "0"]) == 0
    s = json.loads(capsys.readouterr().out)
    assert s["gsc_placement"] == 0
    assert s["phase_margin_deg"] == pytest.approx(48.7, abs=1.5)
    assert s["w_limit"] == s["w_limit_gsc_branch"] == summary["w_limit_gsc_branch"]
    assert s["w_limit_gsc_identifier"] == summary["w_limit_gsc_identifier"]
    assert s["w_limit_dob_only"] != summary["w_limit_dob_only"]
    assert s["w_limit_discrete"] != summary["w_limit_discrete"]


def test_gsc_placement_option_is_checked(capsys):
    with pytest.raises(SystemExit):
        cli.main(["design", "--gsc-placement", "2"])
    assert "--gsc-placement" in capsys.readouterr().err


def test_table_lists_paper_and_computed(capsys):
    assert cli.main(["design"]) == 0
    out = capsys.readouterr().out
    assert out.splitlines()[0].split() == ["quantity", "paper", "computed", "difference"]
    assert "Kpp reduced" in out and "11.7927" in out
    assert "phase margin at iq_c, gsc_placement 1" in out and "phase margin at iq_c, gsc_placement 0" in out


def test_override_changes_design(capsys):
    assert cli.main(["design", "--json", "--trc", "0.04", "--M", "5.0"]) == 0
    s = json.loads(capsys.readouterr().out)
    assert s["mu_v"] == pytest.approx(250.0)
    assert s["Iq_max_1cm"] > 7.77


@pytest.mark.parametrize("argv, message", [
    (["--dip", "1e-7"], "too fast for Ts"),
    (["--restore", "0.01"], "no position PI gains meet the dip and restore specs"),
    (["--Ts", "0.05"], "too fast for the sample period"),
    (["--M", "-1"], "plant estimate M"),
])
def test_unmeetable_spec_is_one_line_error(capsys, argv, message):
    assert cli.main(["design", *argv]) == 1
    captured = capsys.readouterr()
    assert captured.out == ""
    lines = captured.err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("lpmsm: error: ") and message in lines[0]


def test_plot_writes_png(tmp_path, capsys):
    path = tmp_path / "fig6.png"
    assert cli.main(["design", "--plot", str(path)]) == 0
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_robust_analysis_with_published_gains(capsys):
    assert cli.main(["design", "--json", "--gains", "paper"]) == 0
    s = json.loads(capsys.readouterr().out)
    assert s["robust_gains"] == "paper"
    assert s["phase_margin_deg_gsc_branch"] == pytest.approx(48.7, abs=1.0)
    assert s["w_limit"]["2"]["1"] > 0.5 and s["w_limit_gsc_branch"]["2"]["1"] > 0.5


@pytest.mark.parametrize("argv, stable, stable_discrete", [
    (["--tau-d", "0"], True, True), (["--w", "0"], True, True), (["--w", "0.99"], False, False),
    (["--tau-d", "0.02"], False, False),
    ([], True, False),  # placement 1 at M, 2 ms: sampled limit 0.488 < w = 0.5 < continuous 0.573
    (["--gsc-placement", "0"], True, True)])
def test_margin_point_stability_is_reported(capsys, argv, stable, stable_discrete):
    assert cli.main(["design", "--json", *argv]) == 0
    s = json.loads(capsys.readouterr().out)
    assert s["closed_loop_stable"] is stable
    assert s["closed_loop_stable_discrete"] is stable_discrete


def test_building_the_parser_imports_no_design_code():
    """``lpmsm`` imports every command module to build its parser: the design command's must stay light."""
    import subprocess
    import sys
    code = ("import sys; from lpmsm.orchestrator.cli import build_parser; build_parser(); "
            "print(' '.join(sorted(m for m in sys.modules if m.split('.')[0] in ('scipy', 'matplotlib') "
            "or m in ('lpmsm.paper.design', 'lpmsm.paper.design_report', 'lpmsm.paper.design_robust', "
            "'lpmsm.paper.design_readings'))))")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.split() == []
