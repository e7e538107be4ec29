"""The controller FMU ships only its runtime math: it runs where scipy cannot be imported."""
from __future__ import annotations

import json
import math
import subprocess
import sys
import zipfile

from fmpy import read_model_description

from fmpy_slave import Slave

TS = 1e-3
#: Inputs per sample: a 1 mm command, the stage moving towards it, an identified mass change.
DRIVE = [{"x_cmd": 1e-3, "x": 1e-6 * k, "v": 2e-4 * k, "dM_hat": 0.5 * k, "dD_hat": 0.0} for k in range(8)]
START = {"adapt_ffc": True}
OUTPUTS = ("iq_c", "x_ref", "e_x")

# A finder first on sys.meta_path that refuses scipy and every scipy.* module, then the FMU through fmpy.
_NO_SCIPY = r"""
import importlib.abc, json, sys, tempfile

class NoScipy(importlib.abc.MetaPathFinder):
    def find_spec(self, name, path=None, target=None):
        if name == "scipy" or name.startswith("scipy."):
            raise ImportError(f"scipy is blocked in this interpreter ({name})")
        return None

sys.meta_path.insert(0, NoScipy())
try:
    import scipy  # noqa: F401
    sys.exit("the finder did not block scipy")
except ImportError:
    pass
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

fmu, drive, start, outs, ts = sys.argv[1], json.loads(sys.argv[2]), json.loads(sys.argv[3]), json.loads(sys.argv[4]), float(sys.argv[5])
md = read_model_description(fmu)
vr = {v.name: v.valueReference for v in md.modelVariables}
s = FMU2Slave(guid=md.guid, unzipDirectory=extract(fmu, unzipdir=tempfile.mkdtemp()),
              modelIdentifier=md.coSimulation.modelIdentifier, instanceName="no_scipy")
s.instantiate()
s.setupExperiment(startTime=0.0)
s.enterInitializationMode()
s.setBoolean([vr[k] for k in start], list(start.values()))
s.exitInitializationMode()
rows = []
for k, u in enumerate(drive):
    s.setReal([vr[n] for n in u], list(u.values()))
    s.doStep(k * ts, ts)
    rows.append(s.getReal([vr[o] for o in outs]))
s.terminate()
s.freeInstance()
print(json.dumps({"rows": rows, "scipy_loaded": sorted(m for m in sys.modules if m.split(".")[0] == "scipy"),
                  "fmu_modules": sorted(m for m in sys.modules if m.startswith("lpmsm_controller"))}))
sys.stdout.flush()
import os
os._exit(0)  # skip finalization: its known exit-time crash after fmi2FreeInstance is not this test's subject
"""


def _normal_run(fmu) -> list[list[float]]:
    s = Slave(fmu, START, name="normal")
    rows = []
    try:
        for k, u in enumerate(DRIVE):
            s.set(**u)
            s.step(k * TS, TS)
            rows.append(s.get(*OUTPUTS))
    finally:
        s.close()
    return rows


def test_the_controller_runs_where_scipy_cannot_be_imported(controller_fmu):
    proc = subprocess.run([sys.executable, "-c", _NO_SCIPY, str(controller_fmu), json.dumps(DRIVE),
                           json.dumps(START), json.dumps(OUTPUTS), repr(TS)],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr[-2000:]
    report = json.loads(proc.stdout.strip().splitlines()[-1])
    assert report["scipy_loaded"] == []
    assert {"lpmsm_controller_model", "lpmsm_controller_filters", "lpmsm_controller_paper_values",
            "lpmsm_controller_slave"} <= set(report["fmu_modules"])
    rows = report["rows"]
    assert all(math.isfinite(x) for row in rows for x in row)
    assert rows == _normal_run(controller_fmu)
    assert rows[-1][0] != rows[0][0]  # the drive moved the outputs: the comparison is not of constants


def test_the_controller_fmu_does_not_ship_the_offline_design(controller_fmu):
    with zipfile.ZipFile(controller_fmu) as z:
        sources = {n: z.read(n).decode() for n in z.namelist() if n.startswith("resources/") and n.endswith(".py")}
    names = {n.rsplit("/", 1)[-1] for n in sources}
    assert "design.py" not in names and "lpmsm_design.py" not in names
    assert not [n for n, text in sources.items() if "import scipy" in text or "from scipy" in text
                or "import numpy" in text], "a shipped module imports scipy or numpy"
    assert read_model_description(str(controller_fmu)).coSimulation.modelIdentifier == "TwoDofController"
