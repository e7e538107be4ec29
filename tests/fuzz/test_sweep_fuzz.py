"""Mutated sweep files: `load_sweep` and the check of every case refuse them in clear one-line problems,
or give cases that hold the values the file wrote."""
from __future__ import annotations

import math
import shutil

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import scenario_fuzz as fz
from lpmsm.orchestrator.errors import CosimError
from lpmsm.orchestrator.sweep_run import check_sweep
from lpmsm.orchestrator.sweep_spec import MAX_CASES, load_sweep

SWEEP = """\
name: fuzzed
description: a sweep with every factor kind
base: base-closed-loop.yaml
set:
  stop_time: 0.02
  inputs/controller.x_cmd: {kind: step, at: 0.0, after: 1.0e-3}
  metrics: {e2: {kind: tracking_error_2norm, signal: controller.e_x, unit: m}}
vary:
  - plant.M: [4.55, 9.1]
  - observer.w: {linspace: [0.0, 0.5, 2]}
  - zip: {plant.D: [1.0, 2.0], connections/plant.iq_ref/delay: [0, 1 ms]}
  - sample: {n: 2, seed: 1, method: latin-hypercube, plant.Kt: {uniform: [20.0, 25.0]}}
  - seeds: {plant.noise_seed: 2}
metrics: [e2]
unstable: [{metric: e2, above: 1.0}]
timeout: 10 s
retries: 1
"""


@pytest.fixture(scope="module")
def sweep_env(fmu_dir, tmp_path_factory):
    from lpmsm.fmus import build as fmu_build

    for name in ("plant", "controller", "observer"):
        fmu_build.ensure_built(name, fmu_dir)
    folder = fz.workspace(tmp_path_factory.mktemp("sweepfuzz"))
    (folder / "sweep.yaml").write_text(SWEEP, encoding="utf-8")
    with fz.described_once():
        yield folder, fmu_dir


def test_the_unmutated_sweep_checks(sweep_env):
    folder, fmu_dir = sweep_env
    plan = check_sweep(folder / "sweep.yaml", fmu_dir=fmu_dir)
    assert len(plan.tasks) == 2 * 2 * 2 * 2 * 2


@st.composite
def mutated_sweep(draw, folder):
    raw = (folder / "sweep.yaml").read_bytes()
    what = []
    for _ in range(draw(st.sampled_from([1, 1, 2]))):
        data = None
        if draw(st.booleans()):
            try:
                data = yaml.safe_load(raw.decode("utf-8"))
            except (UnicodeDecodeError, yaml.YAMLError):
                pass
        if isinstance(data, dict):
            data, op = draw(fz.tree_mutation(data))
            raw = yaml.safe_dump(data, sort_keys=False, allow_unicode=True).encode("utf-8")
        else:
            raw, op = draw(fz.text_mutation(raw))
        what.append(op)
    path = folder / "fuzz-sweep.yaml"
    path.write_bytes(raw)
    return path, "; ".join(what)


@settings(max_examples=120, deadline=10000, database=None, derandomize=True,
          suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])
@given(data=st.data())
def test_mutated_sweeps_are_refused_clearly_or_hold_their_values(sweep_env, data):
    folder, fmu_dir = sweep_env
    path, what = data.draw(mutated_sweep(folder), label="mutation")
    try:
        sweep = load_sweep(path)
    except CosimError as exc:
        fz.assert_refusal_is_clear(exc)
        return
    assert 1 <= len(sweep.cases) <= MAX_CASES
    for case in sweep.cases:  # every value a case carries is one the file wrote or drew: finite, plain
        for value in case.values.values():
            assert type(value) in (int, float, str, bool), (what, value)
            assert not isinstance(value, float) or math.isfinite(value), (what, value)
    if len(sweep.cases) <= 64:
        try:
            check_sweep(sweep, fmu_dir=fmu_dir)
        except CosimError as exc:
            fz.assert_refusal_is_clear(exc)
