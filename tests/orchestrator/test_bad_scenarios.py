"""The corpus of bad scenarios: each file gives exactly the message it says, one line per problem.

``bad_scenarios/NN-name.yaml`` holds its expected message in ``# expect: LINE`` header
comments (a file that cannot carry a UTF-8 comment, in a sibling ``.txt``); ``{dir}`` stands
for the corpus folder and ``{scenarios}`` for the shipped scenarios.  Built-in FMUs come from
the session's FMU cache.
"""
from __future__ import annotations

import re
from pathlib import Path

import pytest

from lpmsm.orchestrator.cli import main

BAD = Path(__file__).resolve().parent / "bad_scenarios"
SCENARIOS = Path(__file__).resolve().parents[2] / "scenarios"
CASES = sorted(BAD.glob("*.yaml"))
LINE = re.compile(r"^[^\s:][^:\n]*: [^\n]+$")  # FILE: key.path: message, or FILE: message


def expected(path: Path) -> list[str]:
    txt = path.with_suffix(".txt")
    if txt.is_file():
        lines = txt.read_text(encoding="utf-8").splitlines()
    else:
        lines = [line[len(b"# expect: "):].decode("utf-8") for line in path.read_bytes().split(b"\n")
                 if line.startswith(b"# expect: ")]
    return [line.replace("{dir}", str(BAD)).replace("{scenarios}", str(SCENARIOS)) for line in lines]


def test_the_corpus_holds_at_least_50_cases_each_with_its_message():
    assert len(CASES) >= 50
    assert all(expected(p) for p in CASES)


@pytest.mark.parametrize("path", CASES, ids=[p.stem for p in CASES])
def test_bad_scenario_gives_its_exact_message(path, capsys, fmu_dir):
    code = main(["check", str(path), "--fmu-dir", str(fmu_dir)])
    out, err = capsys.readouterr()
    assert (code, out) == (1, "")
    assert err.startswith("lpmsm: error: ") and err.endswith("\n")
    lines = err[len("lpmsm: error: "):-1].split("\n")
    assert lines == expected(path)
    for line in lines:  # the one-line rule: each problem one short line naming the file
        assert LINE.match(line) and "Traceback" not in line and len(line) <= 400, line
