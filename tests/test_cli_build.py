"""``lpmsm build [--fmi 3]``: builds the FMUs into --out and prints their paths; failures are one line."""
from __future__ import annotations

from pathlib import Path

from lpmsm.fmus import build as fmu_build
from lpmsm.orchestrator.cli import main


def test_build_prints_the_fmu_paths(tmp_path, capsys):
    assert main(["build", "--out", str(tmp_path)]) == 0
    lines = capsys.readouterr().out.strip().splitlines()
    printed = {line.split()[0]: Path(line.split()[1]) for line in lines}
    assert printed == {name: fmu_build.fmu_path(name, tmp_path) for name in fmu_build.names(2)}
    assert all(p.is_file() and p.stat().st_size > 0 for p in printed.values())
    # --stale-only leaves fresh FMUs alone
    stamps = {p: p.stat().st_mtime_ns for p in printed.values()}
    assert main(["build", "--out", str(tmp_path), "--stale-only"]) == 0
    assert {p: p.stat().st_mtime_ns for p in printed.values()} == stamps


def test_build_fmi3_prints_the_fmi3_fmu_paths(tmp_path, capsys):
    assert main(["build", "--out", str(tmp_path), "--fmi", "3"]) == 0
    lines = capsys.readouterr().out.strip().splitlines()
    printed = {line.split()[0]: Path(line.split()[1]) for line in lines}
    assert printed == {name: fmu_build.fmu_path(name, tmp_path) for name in fmu_build.names(3)}
    assert set(printed) == {"plant3", "controller3", "observer3", "identifier3", "dq_plant3"}
    assert all(p.is_file() and p.stat().st_size > 0 for p in printed.values())


def test_build_failure_is_one_line(tmp_path, capsys):
    blocker = tmp_path / "file"
    blocker.write_text("not a folder")
    assert main(["build", "--out", str(blocker / "fmus")]) == 1
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0
    assert err.startswith(f"lpmsm: error: cannot write FMUs to {blocker / 'fmus'}")
