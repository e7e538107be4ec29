"""The controller's pure model module, tested directly (no FMI)."""
from __future__ import annotations

import shutil
import subprocess
import sys
from dataclasses import replace

import numpy as np
import pytest
from scipy import signal

from lpmsm.fmus import build as fmu_build
from lpmsm.fmus.controller.lpmsm_controller_model import ControllerFilters, ControllerParams, TwoDofController


def test_defaults_come_from_the_design_functions():
    p = ControllerParams()
    assert p.Kvp == pytest.approx(2.407, abs=5e-4)
    assert p.mu_dr == pytest.approx(77.7944, abs=5e-5)
    assert (p.Kpp, p.Kpi, p.Ts, p.adapt_ffc, p.w) == (11.7927, 300.7061, 1e-3, False, 0.5)


def test_imports_as_a_top_level_module_like_inside_the_fmu(tmp_path):
    """The FMU's resources laid out by hand (project files, shared modules under the FMU's names): the model
    imports its neighbours as top-level modules and computes the same sample as in the package."""
    src = fmu_build.BUILTIN["controller"]
    for path in src.project_files:
        shutil.copyfile(path, tmp_path / path.name)
    for name, path in src.shared.items():
        shutil.copyfile(path, tmp_path / f"{name}.py")
    code = ("import sys; sys.path.insert(0, '.'); import lpmsm_controller_model as m, lpmsm_controller_filters, lpmsm_controller_paper_values; "
            "assert m.design is lpmsm_controller_filters and m.paper is lpmsm_controller_paper_values; "
            "print(repr(m.TwoDofController(m.ControllerParams()).step(1e-3, 0, 0)))")
    proc = subprocess.run([sys.executable, "-I", "-c", code], cwd=tmp_path, capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip() == repr(TwoDofController(ControllerParams()).step(1e-3, 0, 0))


@pytest.mark.parametrize("mu_dr, Ts", [(77.7944, 1e-3), (200.0, 5e-4)])
def test_filters_are_the_tustin_transforms_of_the_reference_family(mu_dr, Ts):
    f = ControllerFilters.design(mu_dr, Ts)
    den = [1.0, 2 * mu_dr, mu_dr ** 2]
    for b, num in ((f.b_dr, [mu_dr ** 2]), (f.b_s1, [mu_dr ** 2, 0.0]), (f.b_s2, [mu_dr ** 2, 0.0, 0.0])):
        bz, az = signal.bilinear(num, den, fs=1.0 / Ts)
        np.testing.assert_allclose(bz, b, rtol=0, atol=1e-12 * max(map(abs, b)))
        np.testing.assert_allclose(az, f.a, rtol=1e-12)
    assert sum(f.b_dr) / sum(f.a) == pytest.approx(1.0, rel=1e-12)  # unit DC gain
    assert sum(f.b_s1) == 0.0 and sum(f.b_s2) == 0.0                # the derivative filters block DC


def test_a_preview_does_not_change_the_state():
    c, ref = TwoDofController(ControllerParams()), TwoDofController(ControllerParams())
    for k in range(5):
        c.step(1e-3, 1e-4 * k, 0.01, commit=False)
        assert c.step(1e-3, 1e-4 * k, 0.01) == ref.step(1e-3, 1e-4 * k, 0.01)


def test_a_kpi_change_is_bumpless():
    """The PI integrates Kpi e_V: a new Kpi scales only the new increment, not the accumulated integral."""
    c = TwoDofController(ControllerParams())
    for _ in range(20):
        e_prev = c.step(1e-3, 2e-4, 0.0)[2]
    before, _, e_now = c.step(1e-3, 2e-4, 0.0, commit=False)
    kpi = c.params.Kpi
    c.retune(replace(c.params, Kpi=2.0 * kpi))
    after = c.step(1e-3, 2e-4, 0.0, commit=False)[0]
    increment = c.params.Kvp * 0.5e-3 * kpi * 100.0 * (e_now + e_prev)
    assert after - before == pytest.approx(increment, rel=1e-9)


@pytest.mark.parametrize("values, expected", [
    ({"Kvp": 0.0}, "Kvp=0.0 must be a positive finite number"),
    ({"Ts": float("nan")}, "Ts=nan must be a positive finite number"),
    ({"Kpi": -1.0}, "Kpi=-1.0 must be a finite number >= 0"),
    ({"w": 1.01}, "w=1.01 must lie in [0, 1]"),
    ({"Kx": -100.0, "D": -1.0}, "Kx=-100.0 must be a positive finite number; D=-1.0 must be a finite number >= 0"),
])
def test_invalid_parameters_are_named(values, expected):
    with pytest.raises(ValueError) as info:
        replace(ControllerParams(), **values)
    assert expected in str(info.value)
