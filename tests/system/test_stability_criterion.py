"""The instability criterion of the studies on real runs: one clearly stable and one clearly unstable case.

The cases are the Fig. 6 sweep's (``sweeps/fig6-stability-map.yaml``, as the sweep engine expands them) at the
nominal mass and the drive's 2 ms dead time on the current command, identifier-only reading, where
the sampled analysis puts the limit of w at 0.4884 (docs/design.md): w = 0.35 decays, w = 0.65 ends in
a limit cycle held by the 7.5 A current limit.
"""
from __future__ import annotations

import math

import pytest

from lpmsm.orchestrator.metrics import envelope_ratio
from lpmsm.orchestrator.runner import Session
from lpmsm.orchestrator.sweep_spec import case_scenario, load_sweep
from lpmsm.paper.plugin import SWEEP_DIR

SWEEP = load_sweep(SWEEP_DIR / "fig6-stability-map.yaml")


def case(w: float):
    """The sweep's case at the nominal mass, 2 ms and the identifier-only reading with weight ``w``."""
    (hit,) = [c for c in SWEEP.cases if c.values["observer.gsc_placement"] == 1 and c.values["plant.M"] == 4.55
              and c.values["connections/plant.iq_ref/delay"] == 0.002 and math.isclose(c.values["observer.w"], w)]
    return case_scenario(SWEEP, hit)


@pytest.fixture(scope="module")
def runs(fmu_dir, tmp_path_factory):
    out = tmp_path_factory.mktemp("criterion")
    with Session(fmu_dir=fmu_dir) as session:
        return {w: session.run(case(w), out / f"w{w}") for w in (0.35, 0.65)}


def threshold():
    (condition,) = SWEEP.unstable
    assert condition.metric == "envelope_ratio" and condition.below is None
    return condition.above


def test_a_clearly_stable_case_decays_far_below_the_threshold(runs):
    ratio = runs[0.35].metrics["envelope_ratio"]["value"]
    assert ratio < 0.1 < threshold()


def test_a_clearly_unstable_case_holds_a_limit_cycle_above_the_threshold(runs):
    m = runs[0.65].metrics
    assert m["envelope_ratio"]["value"] > 0.95 > threshold()
    assert abs(m["peak_current_command"]["value"]) == pytest.approx(7.5)  # held by the current limit


def test_the_metric_is_the_velocitys_envelope_over_the_two_halves_of_0p1_to_0p5_s(runs):
    from lpmsm.orchestrator.results import load_result

    res = load_result(runs[0.65].out_dir)
    assert res.time[-1] == pytest.approx(0.5)
    v = abs(res["plant.v"])
    t = res.time
    expected = v[(t >= 0.3 - 1e-9)].max() / v[(t >= 0.1 - 1e-9) & (t < 0.3 - 1e-9)].max()
    assert runs[0.65].metrics["envelope_ratio"]["value"] == pytest.approx(expected, rel=1e-12)
    assert envelope_ratio(t, res["plant.v"], start=0.1) == runs[0.65].metrics["envelope_ratio"]["value"]
