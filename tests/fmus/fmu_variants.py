"""FMU variants and markers for the tests of pythonfmu's binary (lpmsm.fmus.pythonfmu_patch)."""
from __future__ import annotations

import os
import shutil
import zipfile
from pathlib import Path

import pytest

__all__ = ["ORIGINAL", "needs_valgrind", "unpatched"]

#: pythonfmu's own linux64 binary, as it ships it (unpatched).
ORIGINAL = Path(__import__("pythonfmu").__file__).parent / "resources" / "binaries" / "linux64" / "libpythonfmu-export.so"
#: The valgrind tests take a minute or two: run them with LPMSM_VALGRIND=1 (and valgrind installed).
needs_valgrind = pytest.mark.skipif(shutil.which("valgrind") is None or os.environ.get("LPMSM_VALGRIND") != "1",
                                    reason="valgrind tests run with LPMSM_VALGRIND=1 and valgrind installed")


def unpatched(fmu: Path, out: Path) -> Path:
    """A copy of ``fmu`` carrying pythonfmu's original linux64 binary (as pythonfmu builds it)."""
    with zipfile.ZipFile(fmu) as src, zipfile.ZipFile(out, "w") as dst:
        for info in src.infolist():
            data = src.read(info)
            if info.filename.startswith("binaries/linux64/"):
                data = ORIGINAL.read_bytes()
            dst.writestr(info, data)
    return out
