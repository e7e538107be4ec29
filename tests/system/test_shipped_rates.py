"""The shipped scenarios step the plant at the controller's 1 ms: each gives byte-identical signals and
metrics with the plant stepped at its current-loop rate, 1/30000 s, which the FMU otherwise runs
inside each 1 ms step (30 sub-steps of its 30 kHz PI loop)."""
from __future__ import annotations

from fractions import Fraction

import pytest

from lpmsm.orchestrator.plugins import scenario_names
from lpmsm.orchestrator.runner import run_scenario
from lpmsm.orchestrator.scenario_files import load_merged
from lpmsm.orchestrator.scenario_parse import load_scenario, parse_scenario

SHIPPED = scenario_names()
AT_1MS = sorted(n for n, p in SHIPPED.items() if load_scenario(p).fmu("plant").step == Fraction(1, 1000))


def test_every_shipped_scenario_but_one_steps_the_plant_at_1ms():
    assert len(SHIPPED) == 30  # with fig7d-two-mass (whose plant also steps at 1 ms) and fig7d-proposed-late-estimate
    assert sorted(set(SHIPPED) - set(AT_1MS)) == ["fig3a-current-30kHz"]
    assert load_scenario(SHIPPED["fig3a-current-30kHz"]).fmu("plant").step == Fraction(1, 30000)


@pytest.mark.parametrize("name", AT_1MS)
def test_the_plant_at_1ms_gives_the_results_of_30kHz_steps(name, tmp_path, fmu_dir):
    path = SHIPPED[name]
    data, _ = load_merged(path.resolve())
    data["fmus"]["plant"]["step"] = "1/30000"
    fast = run_scenario(parse_scenario(data, source=path), tmp_path / "30kHz", fmu_dir=fmu_dir)
    shipped = run_scenario(path, tmp_path / "1ms", fmu_dir=fmu_dir)
    assert fast.stats.steps["plant"] == 30 * shipped.stats.steps["plant"]
    for result in ("signals.csv", "metrics.json"):
        assert (tmp_path / "1ms" / result).read_bytes() == (tmp_path / "30kHz" / result).read_bytes(), result
