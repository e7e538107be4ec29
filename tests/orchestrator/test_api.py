"""The engine's public API: every name exported by ``lpmsm.orchestrator`` resolves, lazily, and no
exported name shadows a submodule (``from lpmsm.orchestrator import plugins`` stays the module)."""
from __future__ import annotations

import pkgutil
import subprocess
import sys
import types

import lpmsm.orchestrator as api


def test_every_exported_name_resolves_in_a_fresh_interpreter():
    code = ("import sys, lpmsm.orchestrator as o; loaded = sorted(m for m in sys.modules if m.startswith('lpmsm.'));"
            "[getattr(o, n) for n in o.__all__]; print(loaded)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "['lpmsm.orchestrator']"  # nothing loaded before first use


def test_no_exported_name_is_a_submodule_name():
    submodules = {m.name for m in pkgutil.iter_modules(api.__path__)}
    assert submodules >= {"runner", "plugins", "results"}
    assert not submodules & set(api.__all__)
    from lpmsm.orchestrator import plugins, runner

    assert isinstance(plugins, types.ModuleType) and isinstance(runner, types.ModuleType)
    assert api.run_scenario is runner.run_scenario and api.find_scenario is plugins.find_scenario
