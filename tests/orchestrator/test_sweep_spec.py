"""Sweep files: expansion of every factor kind, the settings of each case, and every problem as one line."""
from __future__ import annotations

import math
import textwrap
from pathlib import Path

import numpy as np
import pytest

from lpmsm.orchestrator.errors import ScenarioError
from lpmsm.orchestrator import sweep_spec
from lpmsm.orchestrator.sweep_spec import MAX_CASES, UnstableIf, case_data, case_scenario, load_sweep

BASE = """
name: base
stop_time: 0.1
fmus:
  plant: {fmu: plant, step: 1 ms, start: {M: 4.55}}
  ctrl: {fmu: controller, step: 1 ms}
connections:
  plant.iq_ref: ctrl.iq_c
  ctrl.x: {from: plant.x, delay: 1 ms}
inputs:
  plant.f_load: 0.0
  ctrl.x_cmd: {kind: step, at: 0, after: 1.0e-3}
  ctrl.wave: {kind: sine, amplitude: 1, frequency: 10 Hz}
  ctrl.table: {kind: csv, file: cmd.csv, column: x}
metrics:
  e2: {kind: tracking_error_2norm, signal: ctrl.e_x}
  peak: {kind: peak, signal: ctrl.iq_c}
"""


@pytest.fixture
def write(tmp_path):
    """``write(text)`` -> the loaded sweep of ``text`` (base ``../scen/base.yaml``), or its path with ``load=False``."""
    (tmp_path / "scen").mkdir()
    (tmp_path / "scen" / "base.yaml").write_text(BASE)
    (tmp_path / "scen" / "cmd.csv").write_text("time,x\n0,0\n1,1\n")
    (tmp_path / "sweeps").mkdir()

    def write(text: str, *, load: bool = True, name: str = "s.yaml"):
        path = tmp_path / "sweeps" / name
        path.write_text(textwrap.dedent(text))
        return load_sweep(path) if load else path
    return write


def problems(write, text: str) -> list[str]:
    path = write(text, load=False)
    with pytest.raises(ScenarioError) as info:
        load_sweep(path)
    return [line.removeprefix(f"{path}: ") for line in info.value.problems]


def column(sweep, key: str) -> list:
    return [case.values[key] for case in sweep.cases]


# --------------------------------------------------------------------------- grids and the product


def test_the_product_runs_the_first_factor_slowest_and_set_comes_first(write):
    sweep = write("""
        base: ../scen/base.yaml
        set: {stop_time: 0.2}
        vary:
          - plant.M: [4.55, 9.1]
          - plant.D: {values: [1, 2, 3]}
        """)
    assert sweep.columns == ("plant.M", "plant.D")
    assert [tuple(c.values.values()) for c in sweep.cases] == [
        (4.55, 1), (4.55, 2), (4.55, 3), (9.1, 1), (9.1, 2), (9.1, 3)]
    assert [c.index for c in sweep.cases] == list(range(6))
    assert sweep.cases[4].settings == ((("stop_time",), 0.2), (("fmus", "plant", "start", "M"), 9.1),
                                       (("fmus", "plant", "start", "D"), 2))
    assert sweep.name == "s" and sweep.base == sweep.source.parents[1] / "scen" / "base.yaml"
    assert (sweep.metrics, sweep.unstable, sweep.signals, sweep.timeout_s, sweep.retries) == (None, (), False, None, 2)


def test_linspace_and_logspace_include_both_endpoints_exactly(write):
    sweep = write("""
        base: ../scen/base.yaml
        vary:
          - observer_w: {linspace: [0.0, 0.9, 10]}
          - plant.D: {logspace: [-1, 1, 5]}
          - plant.Kt: {linspace: [2.5, 7, 1]}
        """.replace("observer_w", "plant.w"))
    w = list(dict.fromkeys(column(sweep, "plant.w")))
    d = list(dict.fromkeys(column(sweep, "plant.D")))
    assert w == np.linspace(0.0, 0.9, 10).tolist() and (w[0], w[-1]) == (0.0, 0.9)
    assert d == np.logspace(-1, 1, 5).tolist() and (d[0], d[2], d[-1]) == (0.1, 1.0, 10.0)
    assert set(column(sweep, "plant.Kt")) == {2.5}
    assert len(sweep.cases) == 50
    assert all(type(v) is float for c in sweep.cases for v in c.values.values())


def test_zip_varies_its_lists_together(write):
    sweep = write("""
        base: ../scen/base.yaml
        vary:
          - zip:
              plant.M: [4.55, 9.1, 13.65]
              fmus/plant/step: [1 ms, 2 ms, 500 us]
          - ctrl.K: [1, 2]
        """)
    assert sweep.columns == ("plant.M", "fmus/plant/step", "ctrl.K")
    assert [tuple(c.values.values()) for c in sweep.cases] == [
        (4.55, 0.001, 1), (4.55, 0.001, 2), (9.1, 0.002, 1), (9.1, 0.002, 2), (13.65, 0.0005, 1), (13.65, 0.0005, 2)]
    assert sweep.cases[5].settings[1] == (("fmus", "plant", "step"), "500 us")  # written as given: exact


def test_seeds_are_the_integers_1_to_n(write):
    sweep = write("""
        base: ../scen/base.yaml
        vary: [{seeds: {plant.noise_seed: 5}}]
        """)
    assert column(sweep, "plant.noise_seed") == [1, 2, 3, 4, 5]
    assert all(type(v) is int for v in column(sweep, "plant.noise_seed"))


def test_without_vary_a_sweep_is_one_case_of_its_settings(write):
    sweep = write("""
        base: ../scen/base.yaml
        set: {plant.M: 13.65}
        """)
    assert sweep.columns == () and len(sweep.cases) == 1
    assert sweep.cases[0].values == {} and sweep.cases[0].settings == ((("fmus", "plant", "start", "M"), 13.65),)


def test_durations_are_seconds_in_the_table_and_as_written_in_the_data(write):
    sweep = write("""
        base: ../scen/base.yaml
        vary:
          - connections/plant.iq_ref/delay: [0, 1 ms, 1/30000, 500 us]
          - inputs/ctrl.wave/frequency: [20 Hz, 5]
          - stop_time: {linspace: [0 ms, 2 ms, 3]}
        """)
    assert list(dict.fromkeys(column(sweep, "connections/plant.iq_ref/delay"))) == [0.0, 0.001, 1 / 30000, 0.0005]
    assert list(dict.fromkeys(column(sweep, "inputs/ctrl.wave/frequency"))) == [20.0, 5.0]
    assert list(dict.fromkeys(column(sweep, "stop_time"))) == [0.0, 0.001, 0.002]
    assert [dict(c.settings)[("connections", "plant.iq_ref", "delay")] for c in sweep.cases[::6]] == [
        0, "1 ms", "1/30000", "500 us"]


def test_the_guard_refuses_more_than_a_million_cases_before_drawing_them(write, monkeypatch):
    assert problems(write, """
        base: ../scen/base.yaml
        vary:
          - plant.M: {linspace: [1, 2, 1001]}
          - plant.D: {linspace: [1, 2, 1000]}
          - plant.Kt: {logspace: [0, 1, 1000000000000]}
        """) == ["vary: expands to 1.00100e+18 cases (1001 x 1000 x 1000000000000), more than "
                 "the 1,000,000 a sweep may have; split it or use fewer values"]
    assert MAX_CASES == 1_000_000
    monkeypatch.setattr(sweep_spec, "MAX_CASES", 6)  # the bound itself, without building a million cases
    text = "base: ../scen/base.yaml\nvary: [{plant.M: [1, 2]}, {plant.D: [1, 2, N]}]\n"
    assert len(write(text.replace("N", "3")).cases) == 6
    assert problems(write, text.replace("N", "3, 4")) == [
        "vary: expands to 8 cases (2 x 4), more than the 6 a sweep may have; split it or use fewer values"]


# --------------------------------------------------------------------------- random samples


def sample(write, method: str, seed: int, n: int = 2000):
    return write(f"""
        base: ../scen/base.yaml
        vary:
          - sample:
              n: {n}
              seed: {seed}
              method: {method}
              plant.M: {{uniform: [4.55, 13.65]}}
              plant.D: {{normal: [1.0, 0.5]}}
              plant.Kt: {{lognormal: [0.0, 0.1]}}
        """)


@pytest.mark.parametrize("method", ["random", "latin-hypercube"])
def test_samples_repeat_with_their_seed_and_differ_across_seeds(write, method):
    a, b, c = sample(write, method, 1, 20), sample(write, method, 1, 20), sample(write, method, 2, 20)
    assert a.cases == b.cases and a.cases != c.cases
    assert all(type(v) is float for case in a.cases for v in case.values.values())


def test_random_draws_each_key_in_turn_from_one_pcg64_generator(write):
    rng = np.random.Generator(np.random.PCG64(7))
    expected = [rng.uniform(4.55, 13.65, 30), rng.normal(1.0, 0.5, 30), rng.lognormal(0.0, 0.1, 30)]
    sweep = sample(write, "random", 7, 30)
    for key, values in zip(("plant.M", "plant.D", "plant.Kt"), expected):
        assert column(sweep, key) == values.tolist()


def test_latin_hypercube_hits_each_stratum_once_per_dimension(write):
    from scipy.stats import norm

    n = 50
    sweep = sample(write, "latin-hypercube", 3, n)
    u = {"plant.M": (np.array(column(sweep, "plant.M")) - 4.55) / 9.1,
         "plant.D": norm.cdf((np.array(column(sweep, "plant.D")) - 1.0) / 0.5),
         "plant.Kt": norm.cdf(np.log(column(sweep, "plant.Kt")) / 0.1)}
    for key, values in u.items():
        assert sorted(np.floor(values * n).astype(int).tolist()) == list(range(n)), key


@pytest.mark.parametrize("method", ["random", "latin-hypercube"])
def test_the_distributions_have_their_moments(write, method):
    n = 2000
    sweep = sample(write, method, 11, n)
    m, d, kt = (np.array(column(sweep, k)) for k in ("plant.M", "plant.D", "plant.Kt"))
    # a mean within 4 standard errors (a false failure about once in 16,000 runs per check;
    # the draws are seeded, so a run is repeatable); a spread within 10 %
    assert m.min() >= 4.55 and m.max() <= 13.65
    assert abs(m.mean() - 9.1) < 4 * 9.1 / math.sqrt(12 * n)
    assert abs(m.std() - 9.1 / math.sqrt(12)) < 0.1 * 9.1 / math.sqrt(12)
    assert abs(d.mean() - 1.0) < 4 * 0.5 / math.sqrt(n) and abs(d.std() - 0.5) < 0.05
    assert abs(np.log(kt).mean()) < 4 * 0.1 / math.sqrt(n) and abs(np.log(kt).std() - 0.1) < 0.01


# --------------------------------------------------------------------------- the case's scenario


def test_settings_below_shorthands_expand_them(write):
    sweep = write("""
        base: ../scen/base.yaml
        vary:
          - connections/plant.iq_ref/delay: [2 ms]
          - inputs/plant.f_load/value: [1.5]
          - connections/ctrl.x/gain: [2.0]
        """)
    data = case_data(sweep, sweep.cases[0])
    assert data["connections"]["plant.iq_ref"] == {"from": "ctrl.iq_c", "delay": "2 ms"}
    assert data["connections"]["ctrl.x"] == {"from": "plant.x", "delay": "1 ms", "gain": 2.0}
    assert data["inputs"]["plant.f_load"] == {"kind": "constant", "value": 1.5}
    assert sweep.base_data["connections"]["plant.iq_ref"] == "ctrl.iq_c"  # the base is left as it was
    scenario = case_scenario(sweep, sweep.cases[0])
    link = next(c for c in scenario.connections if str(c.dst) == "plant.iq_ref")
    assert (str(link.src), link.delay * 1000) == ("ctrl.iq_c", 2)
    assert next(i for i in scenario.inputs if str(i.dst) == "plant.f_load").signal.value == 1.5


def test_set_merges_mappings_and_a_mapping_replaces_a_shorthand(write):
    sweep = write("""
        base: ../scen/base.yaml
        set:
          metrics: {final_x: {kind: final, signal: plant.x}, peak: null}
          inputs/plant.f_load: {kind: step, at: 0.05, after: 0.0}
        vary: [{inputs/plant.f_load/after: [1.0, 5.0]}]
        metrics: [final_x, e2]
        unstable: [{metric: final_x, above: 1.0e-2}]
        """)
    data = case_data(sweep, sweep.cases[1])
    assert list(data["metrics"]) == ["e2", "final_x"]
    assert data["inputs"]["plant.f_load"] == {"kind": "step", "at": 0.05, "after": 5.0}
    assert sweep.metrics == ("final_x", "e2") and sweep.unstable == (UnstableIf(metric="final_x", above=0.01),)


def test_a_case_names_the_sweep_for_what_it_set_and_the_base_for_the_rest(write):
    sweep = write("""
        base: ../scen/base.yaml
        vary:
          - zip: {fmus/plant/step: [1 ms, 0], plant.M: [1, 2]}
        """)
    case_scenario(sweep, sweep.cases[0])
    with pytest.raises(ScenarioError) as info:
        case_scenario(sweep, sweep.cases[1])
    assert info.value.problems == (
        f"{sweep.source}: case 1 (fmus/plant/step=0.0, plant.M=2): {sweep.source}: fmus.plant.step: "
        "expected a positive duration, got 0",)
    sweep = write("""
        base: ../scen/base.yaml
        vary: [{plant.M: [1]}]
        set: {fmus/ctrl: {fmu: controller, step: 1 ms, start: {}}}
        """)
    assert case_scenario(sweep, sweep.cases[0]).fmu("ctrl").start == ()


def test_csv_files_resolve_against_the_base_and_files_the_sweep_writes_against_the_sweep(write, tmp_path):
    (tmp_path / "sweeps" / "other.csv").write_text("time,x\n0,0\n")
    sweep = write("""
        base: ../scen/base.yaml
        set: {inputs/ctrl.other: {kind: csv, file: other.csv, column: x}}
        """)
    scenario = case_scenario(sweep, sweep.cases[0])
    paths = {str(i.dst): i.signal.path for i in scenario.inputs if hasattr(i.signal, "path")}
    assert paths == {"ctrl.table": tmp_path / "scen" / "cmd.csv", "ctrl.other": tmp_path / "sweeps" / "other.csv"}


def test_the_shipped_fig7d_scenario_as_a_base(tmp_path):
    path = tmp_path / "fig7d-sweep.yaml"
    path.write_text("base: fig7d-proposed\nvary:\n  - plant.M: [4.55, 13.65]\n"
                    "  - connections/plant.iq_ref/delay: [0, 2 ms]\n")
    sweep = load_sweep(path)
    assert sweep.base.name == "fig7d-proposed.yaml" and len(sweep.cases) == 4
    scenario = case_scenario(sweep, sweep.cases[3])
    assert dict(scenario.fmu("plant").start)["M"] == 13.65
    assert next(c for c in scenario.connections if str(c.dst) == "plant.iq_ref").delay * 1000 == 2


def test_unstable_if_holds_strictly_and_never_for_nan():
    both = UnstableIf(metric="m", above=1.0, below=-1.0)
    assert [both.holds(v) for v in (1.5, 1.0, 0.0, -1.0, -2.0, math.nan)] == [True, False, False, False, True, False]
    assert UnstableIf(metric="m", below=0.0).holds(-0.1) and not UnstableIf(metric="m", above=0.0).holds(-0.1)


def test_the_run_options(write):
    sweep = write("""
        base: ../scen/base.yaml
        name: my-sweep
        description: text
        signals: true
        timeout: 90 s
        retries: 0
        """)
    assert (sweep.name, sweep.description, sweep.signals, sweep.timeout_s, sweep.retries) == (
        "my-sweep", "text", True, 90.0, 0)


# --------------------------------------------------------------------------- problems


BAD = [
    ("plant.M: [1]", ["plant.M: unknown key (allowed: name, description, base, set, vary, metrics, unstable, "
                      "signals, timeout, retries)", "base: required key is missing"]),
    ("base: nowhere", ["base: no scenario file {dir}/nowhere and no shipped scenario named 'nowhere'"]),
    ("base: fig7d-propose", ["base: no scenario file {dir}/fig7d-propose and no shipped scenario named "
                             "'fig7d-propose'; did you mean 'fig7d-proposed', 'fig8d-proposed', 'fig11d-proposed'?"]),
    ("base: ../scen/base.yaml\nvray: []", ["vray: unknown key; did you mean 'vary'? (allowed: name, description, "
                                          "base, set, vary, metrics, unstable, signals, timeout, retries)"]),
    ("base: ../scen/base.yaml\nname: a/b", ["name: expected a name that is one folder name: up to 100 letters, "
                                           "digits, '.', '_', '+' or '-', starting with a letter or digit, got str 'a/b'"]),
    ("base: ../scen/base.yaml\nvary: []", ["vary: expected a non-empty list of factors (leave vary out for a single "
                                          "case), got list []"]),
    ("base: ../scen/base.yaml\nvary: [{plant.M: [1], plant.D: [2]}]",
     ["vary.0: expected one factor: a mapping of one key (KEY: values, zip: {...}, sample: {...} or seeds: {KEY: n}), "
      "got dict {'plant.M': [1], 'plant.D': [2]}"]),
    ("base: ../scen/base.yaml\nvary: [{plnt.M: [1]}]",
     ["vary.0.plnt.M: no FMU named 'plnt' in the base scenario; did you mean 'plant'? (a start value is "
      "FMU.VARIABLE; any other key a path such as fmus/plant/step)"]),
    ("base: ../scen/base.yaml\nvary: [{conections/plant.iq_ref/delay: [1]}]",
     ["vary.0.conections/plant.iq_ref/delay: not a scenario key; did you mean 'connections'? (a scenario's keys: "
      "name, description, stop_time, master, fmus, connections, inputs, events, record, metrics; a start value: "
      "FMU.VARIABLE)"]),
    ("base: ../scen/base.yaml\nvary: [{connections/plant.iq_rf/delay: [1]}]",
     ["vary.0.connections/plant.iq_rf/delay: the base scenario has no connections/plant.iq_rf; did you mean "
      "'plant.iq_ref'?"]),
    ("base: ../scen/base.yaml\nvary: [{inputs/plant.f_load/after: [1]}]",
     ["vary.0.inputs/plant.f_load/after: the base's input plant.f_load is the constant 0.0: only "
      "inputs/plant.f_load/value can be set below it (or set the whole input, inputs/plant.f_load: {kind: ..., ...})"]),
    ("base: ../scen/base.yaml\nvary: [{stop_time/x: [1]}]",
     ["vary.0.stop_time/x: stop_time is float 0.1 in the base scenario, not a mapping: nothing below it can be set"]),
    ("base: ../scen/base.yaml\nvary: [{fmus//step: [1]}]", ["vary.0.fmus//step: expected a key path a/b/c without empty parts"]),
    ("base: ../scen/base.yaml\nvary: [{plant.M: []}]", ["vary.0.plant.M: expected a non-empty list of values, got list []"]),
    ("base: ../scen/base.yaml\nvary: [{plant.M: [1, .nan, [2]]}]",
     ["vary.0.plant.M.1: expected a finite number, boolean or string, got float nan",
      "vary.0.plant.M.2: expected a number, boolean or string, got list [2]"]),
    ("base: ../scen/base.yaml\nvary: [{plant.M: {linspaec: [1, 2, 3]}}]",
     ["vary.0.plant.M: expected a list of values, {values: [...]}, {linspace: [start, stop, num]} or "
      "{logspace: [start, stop, num]}, got dict {'linspaec': [1, 2, 3]}; did you mean 'linspace', 'logspace'?"]),
    ("base: ../scen/base.yaml\nvary: [{plant.M: {linspace: [1, 2]}}]",
     ["vary.0.plant.M.linspace: expected [start, stop, num], got list [1, 2]"]),
    ("base: ../scen/base.yaml\nvary: [{plant.M: {linspace: [1, .inf, 0]}}]",
     ["vary.0.plant.M.linspace: expected a finite number, got float inf",
      "vary.0.plant.M.linspace: expected an integer >= 1 (num, the number of values), got int 0"]),
    ("base: ../scen/base.yaml\nvary: [{plant.M: {logspace: [0, 1, 2.5]}}]",
     ["vary.0.plant.M.logspace: expected an integer >= 1 (num, the number of values), got float 2.5"]),
    ("base: ../scen/base.yaml\nvary: [{connections/ctrl.x/delay: [1 ms, -1 ms, 1 parsec]}]",
     ["vary.0.connections/ctrl.x/delay.1: expected a non-negative duration, got '-1 ms'",
      "vary.0.connections/ctrl.x/delay.2: unknown unit 'parsec' in '1 parsec'; expected one of s, ms, us, µs, ns, "
      "min, Hz, kHz, MHz"]),
    ("base: ../scen/base.yaml\nvary: [{stop_time: {linspace: [-1, .inf, 3]}}]",
     ["vary.0.stop_time.linspace: expected a non-negative duration, got -1",
      "vary.0.stop_time.linspace: expected a finite duration, got inf"]),
    ("base: ../scen/base.yaml\nvary: [{inputs/ctrl.wave/frequency: [1 ms]}]",
     ["vary.0.inputs/ctrl.wave/frequency.0: expected a number or a rate such as '10 Hz', got str '1 ms'"]),
    ("base: ../scen/base.yaml\nvary: [{zip: {plant.M: [1, 2], plant.D: [1, 2, 3]}}]",
     ["vary.0.zip: the zipped lists must have the same length, got plant.M: 2, plant.D: 3"]),
    ("base: ../scen/base.yaml\nvary: [{zip: [1]}]",
     ["vary.0.zip: expected a mapping KEY: values of lists of the same length, got list [1]"]),
    ("base: ../scen/base.yaml\nvary: [{seeds: {plant.noise_seed: 0}}]",
     ["vary.0.seeds.plant.noise_seed: expected an integer >= 1 (the number of seeds), got int 0"]),
    ("base: ../scen/base.yaml\nvary: [{seeds: {plant.a: 2, plant.b: 2}}]",
     ["vary.0.seeds: expected one KEY: n (the seeds 1..n), got dict {'plant.a': 2, 'plant.b': 2}"]),
    ("base: ../scen/base.yaml\nvary: [{sample: {n: 0, sed: 1, plant.M: {uniform: [1, 2]}}}]",
     ["vary.0.sample.sed: unknown key; did you mean 'seed'? (n, seed, method or a scenario key)",
      "vary.0.sample.n: expected an integer >= 1, got int 0"]),
    ("base: ../scen/base.yaml\nvary: [{sample: {n: 5, plant.M: {uniform: [1, 2]}}}]",
     ["vary.0.sample.seed: required key is missing"]),
    ("base: ../scen/base.yaml\nvary: [{sample: {n: 5, seed: 1.5, method: lhs, plant.M: {uniform: [1, 2]}}}]",
     ["vary.0.sample.seed: expected an integer >= 0, got float 1.5",
      "vary.0.sample.method: expected one of random, latin-hypercube, got str 'lhs'"]),
    ("base: ../scen/base.yaml\nvary: [{sample: {n: 5, seed: 1}}]",
     ["vary.0.sample: expected at least one KEY: {distribution: [a, b]} to sample"]),
    ("base: ../scen/base.yaml\nvary: [{sample: {n: 5, seed: 1, plant.M: {uniform: [2, 1]}, plant.D: {normal: [0, -1]},"
     " plant.Kt: {gauss: [0, 1]}, plant.x: {lognormal: [0]}}}]",
     ["vary.0.sample.plant.M.uniform: expected low <= high, got 2 > 1",
      "vary.0.sample.plant.D.normal: expected std >= 0, got -1",
      "vary.0.sample.plant.Kt: expected one of {uniform: [low, high]}, {normal: [mean, std]}, {lognormal: [mu, sigma]} "
      "(with an optional step: Q), got dict {'gauss': [0, 1]}",
      "vary.0.sample.plant.x.lognormal: expected [mu, sigma], got list [0]"]),
    ("base: ../scen/base.yaml\nvary: [{plant.M: [1]}, {fmus/plant/start/M: [2]}]",
     ["vary.1.fmus/plant/start/M: fmus/plant/start/M is varied twice (at vary.0 and vary.1)"]),
    ("base: ../scen/base.yaml\nvary: [{connections/ctrl.x/delay: [0]}, {zip: {connections/ctrl.x: [plant.v]}}]",
     ["vary.1.zip: connections/ctrl.x overlaps connections/ctrl.x/delay (at vary.0 and vary.1)"]),
    ("base: ../scen/base.yaml\nset: {plant.M: 2}\nvary: [{plant.M: [1]}]",
     ["vary.0.plant.M: plant.M is also given in set (fmus/plant/start/M): vary it or set it, not both"]),
    ("base: ../scen/base.yaml\nset: [1]", ["set: expected a mapping of scenario keys to values, got list [1]"]),
    ("base: ../scen/base.yaml\nmetrics: [e2, peek, e2]",
     ["metrics.1: the scenario has no metric 'peek'; did you mean 'peak'? (its metrics: e2, peak)",
      "metrics.2: metric 'e2' is listed twice"]),
    ("base: ../scen/base.yaml\nunstable: [{metric: e3, abve: 1}, {metric: e2, above: .nan}]",
     ["unstable.0.abve: unknown key; did you mean 'above'? (allowed: metric, above, below)",
       "unstable.0.metric: the scenario has no metric 'e3' (its metrics: e2, peak)",
      "unstable.0: expected above or below (or both)",
      "unstable.1.above: expected a finite number, got float nan"]),
    ("base: ../scen/base.yaml\nsignals: yes please\ntimeout: 0\nretries: -1",
     ["signals: expected true or false, got str 'yes please'",
      "timeout: expected a positive duration, got 0",
      "retries: expected an integer >= 0, got int -1"]),
    ("base: ../scen/base.yaml\nbase: ../scen/base.yaml",
     ["base: duplicate key, set at line 1 and again at line 2; give each key once"]),
]


@pytest.mark.parametrize("text, expected", BAD, ids=[f"bad{i}" for i in range(len(BAD))])
def test_each_problem_is_one_line_naming_the_key_and_what_was_expected(write, text, expected):
    folder = str(write("", load=False).parent)
    assert problems(write, text + "\n") == [line.replace("{dir}", folder) for line in expected]


def test_the_base_scenarios_own_problems_are_reported_under_base(write, tmp_path):
    (tmp_path / "scen" / "broken.yaml").write_text("include: missing.yaml\n")
    assert problems(write, "base: ../scen/broken.yaml\n") == [
        f"base: {tmp_path}/scen/broken.yaml: include: included scenario {tmp_path}/scen/missing.yaml not found"]


def test_an_empty_sweep_file_is_one_line(write):
    path = write("", load=False)
    with pytest.raises(ScenarioError, match=r"s\.yaml: empty sweep file: expected a mapping with at least base$"):
        load_sweep(path)


def test_a_step_rounds_each_draw_and_a_duration_goes_in_exactly(write):
    sweep = write("""\
        base: ../scen/base.yaml
        vary:
          - sample:
              n: 200
              seed: 5
              connections/plant.iq_ref/delay: {uniform: [0 ms, 3.49 ms], step: 1 ms}
              plant.M: {uniform: [4.0, 6.0], step: 0.25}
        """)
    delays = column(sweep, "connections/plant.iq_ref/delay")
    assert set(delays) == {0.0, 0.001, 0.002, 0.003}
    written = {v for case in sweep.cases for p, v in case.settings if p[-1] == "delay"}
    assert written == {"0", "1/1000", "1/500", "3/1000"}  # exact ratios: whole ticks of a 1 ms base
    assert set(column(sweep, "plant.M")) <= {4.0 + 0.25 * k for k in range(9)}
    rng = np.random.Generator(np.random.PCG64(5))
    raw = rng.uniform(0.0, 0.00349, 200)
    assert delays == [round(v / 0.001) * 0.001 for v in raw]


def test_a_step_must_be_positive(write):
    assert problems(write, """\
        base: ../scen/base.yaml
        vary: [{sample: {n: 2, seed: 1, plant.M: {uniform: [1, 2], step: 0}}}]
        """) == ["vary.0.sample.plant.M.step: expected a step > 0, got 0"]
