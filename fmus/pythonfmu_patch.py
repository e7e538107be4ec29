"""Two fixes to the C++ wrapper that pythonfmu 0.7.0 ships as the FMUs' linux64 binary.

pythonfmu copies one prebuilt library, ``libpythonfmu-export.so``, into every FMU as
``binaries/linux64/<model>.so``.  Version 0.7.0 of that library has two defects that
our FMUs cannot work around from Python, so :func:`patch_fmu` corrects them in the
built FMU, one byte each, at offsets checked against the exact binary (by sha256 and
by the original bytes: any other binary, e.g. after a pythonfmu upgrade, is refused
with :class:`PatchError`, so the patches are reviewed again rather than misapplied).

1. **fmi2Discard reported as terminated.**  ``fmi2DoStep`` sets the component's
   ``terminated`` flag whenever the slave's ``do_step`` returns False (fmi2Discard)
   and never clears it, so ``fmi2GetBooleanStatus(fmi2Terminated)`` is true after
   any refused step, and a master that follows FMI 2.0 (section 4.2.3: after
   fmi2Discard it asks fmi2Terminated, and stops only if true) stops.  Our slaves
   never end the simulation themselves, so the patch stores ``false`` instead
   (``movb $0x1,0x8(%rbx)`` -> ``movb $0x0,0x8(%rbx)`` at 0x18ccd, in the Discard
   branch of ``fmi2DoStep``; ``fmi2GetBooleanStatus`` returns that byte).

2. **Use after free at process exit.**  The library keeps its interpreter state in a
   namespace-scope ``std::shared_ptr<PyState> pyState``, whose destructor is
   registered with ``__cxa_atexit`` when the library is loaded, and it also has a
   ``__attribute__((destructor))`` function, ``onLibraryUnload``, that calls
   ``finalizePythonInterpreter`` (``pyState = nullptr``).  At ``dlclose`` the order
   is harmless (the destructor function runs first, then ``__cxa_finalize``).  But a
   library still loaded when the process exits (any C host; in a Python host, at
   least the first copy of each library, which fmpy's ``dlclose`` does not unmap)
   sees the exit handlers destroy ``pyState`` first (freeing its 128-byte control
   block) and then ``_dl_fini`` run ``onLibraryUnload``, which decrements the
   reference count inside the freed block (valgrind: "Invalid read of size 4 in
   finalizePythonInterpreter ... 8 bytes inside a block of size 128 free'd" by the
   exit handlers, allocated in ``pythonfmu::createInstance``).  Offset 8 of a freed
   chunk is glibc's ``bk`` link when the chunk sits in a bin, so the decrement
   corrupts the heap and a later ``free`` aborts ("free(): corrupted unsorted
   chunks" in libgfortran's ``close_units``, loaded by numpy, for the plant in a C
   host; "corrupted double-linked list" after repeated instantiations in Python),
   depending on the heap's layout (hence "some extraction paths", "occasionally").
   The patch makes ``onLibraryUnload`` return at once (``jmp
   finalizePythonInterpreter@plt`` -> ``ret`` at 0x16f34): at exit the static
   destructor has already released the state, and at ``dlclose`` ``__cxa_finalize``
   releases it, as before.

The Windows binary (``binaries/win64``) is shipped unchanged (not tried here).
"""
from __future__ import annotations

import hashlib
import os
import tempfile
import zipfile
from dataclasses import dataclass
from pathlib import Path

__all__ = ["PatchError", "BytePatch", "PATCHES", "patch_binary", "patch_fmu"]


class PatchError(RuntimeError):
    """The FMU's binary is not the one the patches were made for."""


@dataclass(frozen=True, slots=True, kw_only=True)
class BytePatch:
    """Replace ``old`` by ``new`` (same length) at file ``offset`` of the binary."""

    offset: int
    old: bytes
    new: bytes
    why: str


#: sha256 of pythonfmu 0.7.0's ``resources/binaries/linux64/libpythonfmu-export.so`` -> its patches.
PATCHES: dict[str, tuple[BytePatch, ...]] = {
    "4be156a552c16f30eb4395805c59855d8d4086056d0f165442565f6c5fbac0c9": (
        BytePatch(offset=0x18cc8, old=bytes.fromhex("f20f101424" "c6430801" "b802000000"),
                  new=bytes.fromhex("f20f101424" "c6430800" "b802000000"),
                  why="fmi2DoStep: fmi2Discard does not set fmi2Terminated"),
        BytePatch(offset=0x16f30, old=bytes.fromhex("f30f1efa" "e9"), new=bytes.fromhex("f30f1efa" "c3"),
                  why="onLibraryUnload: no second release of pyState after the exit handlers freed it"),
    ),
    # pythonfmu3 0.3.4's resources/binaries/x86_64-linux/libpythonfmu-export.so (the FMI 3.0 builds): the same
    # wrapper code with the same defect 2 (valgrind: "Invalid read ... at finalizePythonInterpreter" at exit);
    # defect 1 is not in it (fmi3DoStep reports termination only through terminateSimulation, which a
    # do_step returning False leaves alone).
    "53fd71ba834c18dea2df15d7e67b3a42441e7a607757cb5ac825ff98b505b580": (
        BytePatch(offset=0x16b80, old=bytes.fromhex("e9ebbfffff"), new=bytes.fromhex("c3ebbfffff"),
                  why="onLibraryUnload (pythonfmu3 0.3.4): no second release of pyState after the exit handlers "
                      "freed it"),
    ),
}


def patch_binary(data: bytes) -> bytes:
    """The patched library, for an unpatched pythonfmu 0.7.0 linux64 binary ``data``.

    Raises
    ------
    PatchError
        ``data`` is another binary, or the bytes at a patch offset are not the expected ones.
    """
    digest = hashlib.sha256(data).hexdigest()
    patches = PATCHES.get(digest)
    if patches is None:
        raise PatchError(f"unknown pythonfmu linux64 binary (sha256 {digest}); the patches in "
                         f"{Path(__file__).name} are for pythonfmu 0.7.0 and pythonfmu3 0.3.4 only: "
                         "review them for this version")
    out = bytearray(data)
    for p in patches:
        found = bytes(out[p.offset:p.offset + len(p.old)])
        if found != p.old or len(p.new) != len(p.old):
            raise PatchError(f"{p.why}: expected {p.old.hex()} at {p.offset:#x}, found {found.hex()}")
        out[p.offset:p.offset + len(p.new)] = p.new
    return bytes(out)


def patch_fmu(path: Path | str, model_identifier: str, platform: str = "linux64") -> None:
    """Patch ``binaries/<platform>/<model_identifier>.so`` inside the FMU file ``path`` in place.

    ``platform``: ``linux64`` (FMI 2.0) or ``x86_64-linux`` (FMI 3.0).

    The archive is rewritten entry by entry (same names, order, dates, compression and
    permissions) into a temporary file beside it, which then replaces it.
    """
    path = Path(path)
    member = f"binaries/{platform}/{model_identifier}.so"
    fd, tmp = tempfile.mkstemp(prefix=f".{path.stem}-", suffix=".fmu", dir=path.parent)
    os.close(fd)
    try:
        with zipfile.ZipFile(path) as src, zipfile.ZipFile(tmp, "w") as dst:
            names = src.namelist()
            if member not in names:
                raise PatchError(f"{path.name} has no {member}")
            for info in src.infolist():
                data = src.read(info)
                dst.writestr(info, patch_binary(data) if info.filename == member else data)
        os.replace(tmp, path)
    finally:
        Path(tmp).unlink(missing_ok=True)
