"""The one problem collector: each line names the file (or option) that set the key; timing-only -> TimingError."""
from __future__ import annotations

from pathlib import Path

import pytest

from lpmsm.orchestrator.errors import ScenarioError, TimingError
from lpmsm.orchestrator.problems import Origins, Problems

ORIGINS = Origins(files={(): Path("run.yaml"), ("fmus",): Path("base.yaml"), ("fmus", "b"): Path("run.yaml")},
                  options={("fmus", "a", "start", "M"): "--set a.M"})


@pytest.mark.parametrize("path, line", [
    ((), "run.yaml: (top level): x"),
    (("stop_time",), "run.yaml: stop_time: x"),                                # not recorded: the scenario file
    (("fmus", "a", "step"), "base.yaml: fmus.a.step: x"),                      # the longest recorded prefix
    (("fmus", "b", "start", "M"), "run.yaml: fmus.b.start.M: x"),
    (("fmus", "a", "start", "M"), "run.yaml: --set a.M: x"),                   # set on the command line
    (("--set", "a.M"), "run.yaml: --set.a.M: x"),
])
def test_each_line_names_the_file_that_set_the_key(path, line):
    problems = Problems()
    problems.add(path, "x")
    with pytest.raises(ScenarioError) as info:
        problems.raise_if_any(ORIGINS)
    assert info.value.problems == (line,)


@pytest.mark.parametrize("timings, error", [((True, True), TimingError), ((True, False), ScenarioError)])
def test_timing_error_only_when_every_problem_is_about_timing(timings, error):
    problems = Problems()
    for n, timing in enumerate(timings):
        problems.add(("k", str(n)), "x", timing=timing)
    with pytest.raises(error) as info:
        problems.raise_if_any(ORIGINS)
    assert type(info.value) is error and str(info.value) == "run.yaml: k.0: x\nrun.yaml: k.1: x"


def test_no_problem_raises_nothing():
    problems = Problems()
    assert not problems
    problems.raise_if_any(ORIGINS)
