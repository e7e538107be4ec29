"""How the studies count a case of a sweep table: stable, unstable or undecided.

A sweep table (:func:`lpmsm.orchestrator.sweep_run.run_sweep`) has a ``status`` per case:
``ok``, ``unstable`` (the sweep's ``unstable`` condition held: here ``envelope_ratio`` above
its threshold), ``failed`` (with the ``error`` message) or ``timeout``.  The studies count a
case as **unstable** when its status is ``unstable`` or when it failed because a value was not
finite (a run that diverged until an FMU refused a NaN or infinite input); every other failure
and every time-out is **undecided** (neither stable nor unstable), and only ``ok`` is stable.
"""
from __future__ import annotations

import pandas as pd

__all__ = ["NOT_FINITE", "unstable_cases", "undecided_cases", "stable_cases"]

#: Text of an FMU's refusal of a non-finite value (``lpmsm_slave_common``: "input v is not finite (nan)").
NOT_FINITE = "not finite"


def unstable_cases(df: pd.DataFrame) -> pd.Series:
    """Boolean per row: the criterion marked it unstable, or it failed on a non-finite value."""
    diverged = (df["status"] == "failed") & df["error"].fillna("").astype(str).str.contains(NOT_FINITE)
    return (df["status"] == "unstable") | diverged


def undecided_cases(df: pd.DataFrame) -> pd.Series:
    """Boolean per row: neither ``ok`` nor unstable (another failure, or a time-out)."""
    return (df["status"] != "ok") & ~unstable_cases(df)


def stable_cases(df: pd.DataFrame) -> pd.Series:
    """Boolean per row: status ``ok``."""
    return df["status"] == "ok"
