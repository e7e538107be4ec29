"""docs/fmus.md "Replacing the plant": its table is what the shipped scenarios and sweeps ask of the plant.

The required and optional plant variables, and the metrics that read each, are derived here from the shipped
files (scenarios merged with their includes, the sweeps' YAML); the table must list exactly those, with the
causality and type of our LpmsmPlant, and the two-mass example and the dq plant must provide every one of them.
"""
from __future__ import annotations

import re
from pathlib import Path

import pytest
from fmpy import read_model_description

from lpmsm.orchestrator.scenario_files import load_merged, merge
from lpmsm.orchestrator.scenario_parse import load_scenario
from lpmsm.paper.plugin import SCENARIO_DIR, SWEEP_DIR

DOC = Path(__file__).resolve().parents[1] / "docs" / "fmus.md"
SCENARIOS = sorted(SCENARIO_DIR.glob("*.yaml"))


def _table() -> dict[str, dict[str, str]]:
    """The rows of the contract table: variable -> causality, type, unit, need, used by."""
    text = DOC.read_text()
    section = text[text.index("## Replacing the plant"):text.index("### Timing the plant must accept")]
    rows = {}
    for line in section.splitlines():
        m = re.match(r"\| `(\w+)` \| (\w+) \| (\w+) \| ([^|]+) \| (required|optional) \| (.+) \|$", line)
        if m:
            rows[m[1]] = dict(causality=m[2], type=m[3], unit=m[4].strip(), need=m[5], used_by=m[6])
    return rows


def _plant(ref: str) -> str | None:
    return ref[len("plant."):] if isinstance(ref, str) and ref.startswith("plant.") else None


def _uses() -> tuple[dict[str, set[str]], dict[str, set[str]]]:
    """Variable -> the scenarios using it, and variable -> the metric names (or sweep metric kinds) reading it."""
    used: dict[str, set[str]] = {}
    metrics: dict[str, set[str]] = {}
    for path in SCENARIOS:
        data, _ = load_merged(path)
        names = set()
        for dst, src in data.get("connections", {}).items():
            names |= {_plant(dst), _plant(src["from"] if isinstance(src, dict) else src)}
        names |= {_plant(k) for k in data.get("inputs", {})}
        names |= {_plant(v) for v in data.get("record", {}).get("variables", [])}
        names |= set((data["fmus"]["plant"].get("start") or {}))
        for name, spec in (data.get("metrics") or {}).items():
            var = _plant(spec.get("signal"))
            if var:
                names.add(var)
                metrics.setdefault(var, set()).add(name)
        for var in names - {None}:
            used.setdefault(var, set()).add(path.stem)
    for path in sorted(SWEEP_DIR.glob("*.yaml")):
        text = path.read_text()
        for var in set(re.findall(r"\bplant\.(\w+)", text)):
            used.setdefault(var, set()).add(path.name)
        for kind, signal in re.findall(r"kind: (\w+), signal: plant\.(\w+)", text):
            metrics.setdefault(signal, set()).add(kind)
        for signal in re.findall(r"metrics/envelope_ratio: \{signal: plant\.(\w+)", text):
            metrics.setdefault(signal, set()).add("envelope_ratio")
    return used, metrics


def test_the_table_lists_exactly_what_the_shipped_files_use():
    rows, (used, _) = _table(), _uses()
    required = {v for v, where in used.items() if {p.stem for p in SCENARIOS} <= where}
    assert {v for v, r in rows.items() if r["need"] == "required"} == required == {"iq_ref", "f_load", "x", "v", "iq"}
    assert {v for v, r in rows.items() if r["need"] == "optional"} == set(used) - required == \
        {"M", "quantize", "D", "Kt", "ideal_current_loop"}


def test_every_metric_on_a_plant_signal_is_named_in_its_row():
    rows, (_, metrics) = _table(), _uses()
    for var, names in metrics.items():
        for name in names:
            assert f"`{name}`" in rows[var]["used_by"], (var, name)


@pytest.mark.parametrize("fmu_fixture", ["plant_fmu", "two_mass_plant_fmu", "dq_plant_fmu"])
def test_our_plants_provide_the_contract_with_its_causality_and_type(request, fmu_fixture):
    variables = {v.name: v for v in read_model_description(str(request.getfixturevalue(fmu_fixture))).modelVariables}
    for name, row in _table().items():
        assert name in variables, name
        assert (variables[name].causality, variables[name].type) == (row["causality"], row["type"]), name


def test_null_drops_an_inherited_start_value(tmp_path):
    assert merge({"fmus": {"plant": {"start": {"M": 13.65, "quantize": True}}}},
                 {"fmus": {"plant": {"start": {"M": None}}}}) == {"fmus": {"plant": {"start": {"quantize": True}}}}
    variant = tmp_path / "variant.yaml"
    variant.write_text(f"include: {SCENARIO_DIR / 'fig9d-exp-proposed.yaml'}\nname: no-mass\n"
                       "fmus: {plant: {start: {M: null}}}\n")
    data, _ = load_merged(variant)
    assert data["fmus"]["plant"]["start"] == {"quantize": True}
    plant = next(f for f in load_scenario(variant).fmus if f.name == "plant")
    assert dict(plant.start) == {"quantize": True}
