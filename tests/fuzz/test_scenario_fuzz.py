"""The short fuzz run in CI: mutated shipped scenarios never give a traceback, a hang or a wrong value.

The long run: ``python tests/fuzz/fuzz_scenarios.py --examples 10000``.
"""
from __future__ import annotations

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import scenario_fuzz as fz


@pytest.fixture(scope="module")
def fuzz_env(fmu_dir, tmp_path_factory):
    from lpmsm.fmus import build as fmu_build

    for name in ("plant", "controller", "observer"):
        fmu_build.ensure_built(name, fmu_dir)
    with fz.described_once():
        yield fz.workspace(tmp_path_factory.mktemp("fuzz")), fmu_dir


@settings(max_examples=150, deadline=5000, database=None, derandomize=True,
          suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])
@given(data=st.data())
def test_mutated_scenarios_are_refused_clearly_or_hold_their_values(fuzz_env, data):
    folder, fmu_dir = fuzz_env
    path, what = data.draw(fz.mutated_file(folder), label="mutation")
    fz.check_example(path, fmu_dir)


@pytest.mark.parametrize("name", fz.SHIPPED)
def test_every_shipped_scenario_holds_its_values(fuzz_env, name):
    folder, fmu_dir = fuzz_env
    setup = fz.check_example(folder / name, fmu_dir)
    assert not isinstance(setup, fz.CosimError), setup
