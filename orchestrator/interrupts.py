"""SIGINT and SIGTERM deferred for the duration of a run, so that they end it between steps.

A pythonfmu FMU runs its Python code inside the host's interpreter, in a callback from
``fmi2DoStep``/``fmi2SetReal``: a :class:`KeyboardInterrupt` raised there (Python's
default SIGINT handler) becomes ``fmi2Fatal``, and the run would be reported as an FMU
failure.  Inside :func:`deferred_signals` both signals only append their number to a
list; the runner and the master look at that list between steps (the master once per
tick) and raise :class:`~lpmsm.orchestrator.errors.Interrupted`, after which every
``finally`` runs: rows flushed, ``run.json`` written, FMUs freed, temporary folders
removed.

Handlers can only be installed from the main thread; elsewhere the context does nothing
(the signals keep their previous handling).  On leaving, the previous handlers are put
back; a signal that came after the last look (the run finished in the meantime) is
delivered again to them with :func:`signal.raise_signal`, so it is never lost.
"""
from __future__ import annotations

import signal
import threading
from contextlib import contextmanager
from typing import Iterator

from lpmsm.orchestrator.errors import Interrupted

__all__ = ["DEFERRED", "deferred_signals"]

#: The signals that end a run cleanly.
DEFERRED = (signal.SIGINT, signal.SIGTERM)


@contextmanager
def deferred_signals(signals: tuple[int, ...] = DEFERRED) -> Iterator[list[int]]:
    """Within the block, ``signals`` only append their number to the list yielded.

    Yields
    ------
    list of int
        The numbers of the signals received, oldest first; empty while none came.
    """
    pending: list[int] = []
    if threading.current_thread() is not threading.main_thread():
        yield pending
        return

    def defer(signum: int, frame) -> None:
        pending.append(signum)

    previous = {s: signal.signal(s, defer) for s in signals}
    consumed = False
    try:
        yield pending
    except Interrupted:
        consumed = True
        raise
    finally:
        for s, handler in previous.items():
            signal.signal(s, signal.SIG_DFL if handler is None else handler)  # None: set outside Python
        if pending and not consumed:
            signal.raise_signal(pending[0])
