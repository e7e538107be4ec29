"""The instability criterion of the studies on real runs: one clearly stable and one clearly unstable case.

The case is the Fig. 6 sweep's (``sweeps/fig6-stability-map.yaml``: its base and ``set`` keys) at the
nominal mass and the drive's 2 ms dead time on the current command, identifier-only reading, where
the sampled analysis puts the limit of w at 0.4884 (docs/design.md): w = 0.35 decays, w = 0.65 ends in
a limit cycle held by the 7.5 A current limit.
"""
from __future__ import annotations

import copy

import pytest
import yaml

from lpmsm.orchestrator import plugins
from lpmsm.orchestrator.metrics import envelope_ratio
from lpmsm.orchestrator.runner import Session
from lpmsm.orchestrator.scenario_files import load_merged
from lpmsm.orchestrator.scenario_parse import parse_scenario
from lpmsm.paper.plugin import SWEEP_DIR

SWEEP = yaml.safe_load((SWEEP_DIR / "fig6-stability-map.yaml").read_text(encoding="utf-8"))


def case(**start):
    """The sweep's base with its ``set`` keys, a 2 ms dead time and the given FMU start values."""
    path = plugins.find_scenario(SWEEP["base"]).resolve()
    data = copy.deepcopy(load_merged(path)[0])
    data["connections"]["plant.iq_ref"] = {"from": "observer.iq_ref", "delay": "2 ms"}
    for key, value in SWEEP["set"].items():
        *parents, leaf = key.split("/")
        node = data
        for name in parents:
            node = node[name]
        node[leaf] = value
    for key, value in start.items():
        unit, var = key.split(".")
        data["fmus"][unit].setdefault("start", {})[var] = value
    return parse_scenario(data, source=path)


@pytest.fixture(scope="module")
def runs(fmu_dir, tmp_path_factory):
    out = tmp_path_factory.mktemp("criterion")
    with Session(fmu_dir=fmu_dir) as session:
        return {w: session.run(case(**{"plant.M": 4.55, "observer.w": w, "observer.gsc_placement": 1}), out / f"w{w}")
                for w in (0.35, 0.65)}


def threshold():
    (condition,) = SWEEP["unstable"]
    assert condition["metric"] == "envelope_ratio"
    return condition["above"]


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
