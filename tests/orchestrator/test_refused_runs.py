"""A refused scenario never touches an earlier run's results folder, and never writes outside ``results/``."""
from __future__ import annotations

import json

import pytest

from lpmsm.orchestrator.cli import main

from conftest import SCENARIOS, write_scenario

EARLIER = {"signals.csv": "time,plant.x\n0.0,0.0\n", "metrics.json": "{}\n", "scenario.yaml": "name: old\n",
           "run.json": json.dumps({"status": "complete"}) + "\n"}


def refused(tmp_path, name="../escaped"):
    return write_scenario(tmp_path / "bad.yaml", f"""
        include: {SCENARIOS / 'base-closed-loop.yaml'}
        name: {name}
        stop_time: .nan
        """)


def run(capsys, *argv):
    code = main([str(a) for a in argv])
    return code, capsys.readouterr().err


def test_an_earlier_runs_folder_is_left_as_it_was(tmp_path, capsys, fmu_dir):
    out = tmp_path / "out"
    out.mkdir()
    for name, text in EARLIER.items():
        (out / name).write_text(text)
    code, err = run(capsys, "run", refused(tmp_path), "--out", out, "--fmu-dir", fmu_dir)
    assert code == 1 and err.count("\n") == 2 and "stop_time: expected a finite duration, got nan" in err
    assert {p.name: p.read_text() for p in out.iterdir()} == EARLIER


@pytest.mark.parametrize("before", ["absent", "empty", "refused"])
def test_a_new_or_refused_folder_says_invalid(tmp_path, capsys, fmu_dir, before):
    out = tmp_path / "out"
    if before != "absent":
        out.mkdir()
    if before == "refused":
        (out / "run.json").write_text(json.dumps({"status": "invalid", "error": ["old"]}))
    code, _ = run(capsys, "run", refused(tmp_path, name="fine"), "--out", out, "--fmu-dir", fmu_dir)
    meta = json.loads((out / "run.json").read_text())
    assert code == 1 and [p.name for p in out.iterdir()] == ["run.json"]
    assert meta["status"] == "invalid" and meta["error"] == [f"{tmp_path / 'bad.yaml'}: stop_time: expected a finite duration, got nan"]


def test_a_file_in_place_of_the_folder_is_left_alone(tmp_path, capsys, fmu_dir):
    out = tmp_path / "out"
    out.write_text("mine")
    code, err = run(capsys, "run", refused(tmp_path), "--out", out, "--fmu-dir", fmu_dir)
    assert code == 1 and "Traceback" not in err and out.read_text() == "mine"


@pytest.mark.parametrize("name", ["../escaped", "/tmp/elsewhere", "a/b", "''", "'..'"])
def test_an_unsafe_name_is_refused_before_any_folder_is_made(tmp_path, capsys, fmu_dir, monkeypatch, name):
    path = write_scenario(tmp_path / "s.yaml", f"""
        include: {SCENARIOS / 'base-closed-loop.yaml'}
        name: {name}
        """)
    work = tmp_path / "work"
    work.mkdir()
    monkeypatch.chdir(work)
    code, err = run(capsys, "run", path, "--fmu-dir", fmu_dir)
    assert code == 1 and f"{path}: name: expected a run name that is one folder name" in err
    assert list(work.iterdir()) == [] and sorted(p.name for p in tmp_path.iterdir()) == ["s.yaml", "work"]
