"""docs/examples/fig7d_masses.py, run as a user would (a child interpreter in an empty directory)."""
from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

from lpmsm.orchestrator import run_scenario

EXAMPLE = Path(__file__).resolve().parents[2] / "docs" / "examples" / "fig7d_masses.py"


def test_api_example(tmp_path, fmu_dir):
    proc = subprocess.run([sys.executable, str(EXAMPLE), "out"], cwd=tmp_path, capture_output=True, text=True,
                          env={**os.environ, "LPMSM_FMU_DIR": str(fmu_dir)}, timeout=300)
    assert proc.returncode == 0, proc.stderr
    lines = proc.stdout.splitlines()
    assert lines[0].startswith("design: Kvp = 2.40724 A/V, mu_dr = 77.7944 rad/s, PI (reduced model) Kpp = 11.7447")
    assert lines[1] == "scenario fig7d-proposed: 0.5 s, FMUs plant, controller, observer, identifier"
    norms = [float(m.group(1)) for m in map(re.compile(r"M = +[\d.]+ kg: tracking-error 2-norm ([\d.]+)").match,
                                            lines[2:5])]
    assert len(norms) == 3
    # the 3 x 4.55 kg run is the shipped Fig. 7d case itself
    shipped = run_scenario("fig7d-proposed", tmp_path / "shipped", fmu_dir=fmu_dir)
    assert (tmp_path / "out" / "M13.65" / "signals.csv").read_bytes() == (tmp_path / "shipped" / "signals.csv").read_bytes()
    assert norms[2] == float(f"{shipped.metrics['tracking_error_2norm']['value'] * 1e3:.5f}")
    assert lines[5] == "wrote out/masses.png" and (tmp_path / "out" / "masses.png").stat().st_size > 10_000
