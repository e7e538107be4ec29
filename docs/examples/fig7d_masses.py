"""The Python API in one script: the proposed scheme of Fig. 7d at three masses, and the design behind it.

Run from any directory: ``python fig7d_masses.py [OUT_DIR]`` (default ``fig7d-masses``).
"""
from __future__ import annotations

import sys
from pathlib import Path

from lpmsm.orchestrator import load_result, load_scenario, plot_results, run_scenario
from lpmsm.paper.design import design

out = Path(sys.argv[1] if len(sys.argv) > 1 else "fig7d-masses")

# The controller's design (Section III of the paper), from the default specifications.
d = design()
print(f"design: Kvp = {d.Kvp:.5f} A/V, mu_dr = {d.mu_dr:.4f} rad/s, "
      f"PI (reduced model) Kpp = {d.reduced.Kpp:.4f}, Kpi = {d.reduced.Kpi:.3f} 1/s")

# A shipped scenario, by name: read it without running it.
scenario = load_scenario("fig7d-proposed")
print(f"scenario {scenario.name}: {float(scenario.stop_time):g} s, FMUs {', '.join(f.name for f in scenario.fmus)}")

# The same scenario at three true masses (the controller and observer keep the nominal 4.55 kg).
results = []
for mass in (4.55, 9.1, 13.65):
    run = run_scenario("fig7d-proposed", out / f"M{mass:g}", overrides=[f"plant.M={mass}"])
    norm = run.metrics["tracking_error_2norm"]["value"]
    peak = run.metrics["peak_current_command"]["value"]
    print(f"M = {mass:5.2f} kg: tracking-error 2-norm {norm * 1e3:.5f} mm*s^0.5, peak current {peak:.3f} A")
    results.append(load_result(run.out_dir))

png = plot_results(results, out / "masses.png", signals=["plant.x", "controller.e_x", "identifier.dM_hat"],
                   labels=[f"M = {m:g} kg" for m in (4.55, 9.1, 13.65)])
print(f"wrote {png}")
