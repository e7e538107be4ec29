"""Fig. 6 from a sweep's table: limit brackets on synthetic tables, and the comparison with the analysis."""
from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest

from lpmsm.paper import study_fig6 as s
from lpmsm.paper.study_status import undecided_cases, unstable_cases

WS = np.round(np.linspace(0.0, 1.0, 11), 10)


def table(limits: dict, *, overrides: dict | None = None) -> pd.DataFrame:
    """A sweep table with one row per (reading, mass, delay, w): unstable from each curve's limit on.

    ``limits`` maps (reading, M/M_n, delay in ms) to the true limit; ``overrides`` maps
    (reading, M/M_n, delay in ms, w) to (status, error) for single cases.
    """
    rows = []
    for (reading, ratio, td), limit in limits.items():
        for w in WS:
            status, error = ("unstable" if w >= limit else "ok"), ""
            status, error = (overrides or {}).get((reading, ratio, td, w), (status, error))
            rows.append({s.READING: reading, s.MASS: ratio * 4.55, s.DELAY: td * 1e-3, s.W: w,
                         "status": status, "error": error, "envelope_ratio": 1.0 if status == "unstable" else 0.01})
    return pd.DataFrame(rows)


def one(limits: pd.DataFrame, reading, ratio, td) -> pd.Series:
    hit = limits[(limits[s.READING] == reading) & np.isclose(limits["mass_ratio"], ratio)
                 & np.isclose(limits["delay_ms"], td)]
    assert len(hit) == 1
    return hit.iloc[0]


def test_the_bracket_is_the_last_stable_and_first_unstable_w():
    lim = s.stability_limits(table({(1, 1.0, 2): 0.45, (1, 3.0, 2): 0.95, (0, 1.0, 0): 0.65}))
    assert len(lim) == 3
    r = one(lim, 1, 1.0, 2)
    assert (r.w_stable, r.w_unstable, r.grid_step) == pytest.approx((0.4, 0.5, 0.1))
    assert not r.censored and r.determined and r.n_stable_above == 0 and r.n_unstable == 6
    assert one(lim, 1, 3.0, 2).w_stable == pytest.approx(0.9)
    assert one(lim, 0, 1.0, 0).w_unstable == pytest.approx(0.7)


def test_a_curve_stable_everywhere_is_censored_and_one_unstable_at_zero_has_no_stable_w():
    lim = s.stability_limits(table({(1, 1.0, 0): 1.7, (1, 1.0, 4): 0.0}))
    above = one(lim, 1, 1.0, 0)
    assert above.censored and above.w_stable == 1.0 and math.isnan(above.w_unstable) and above.w_max == 1.0
    zero = one(lim, 1, 1.0, 4)
    assert math.isnan(zero.w_stable) and zero.w_unstable == 0.0 and not zero.censored


def test_a_run_that_diverged_counts_as_unstable_other_failures_as_undecided():
    err = "FmuError: FMU 'observer': fmi2DoStep returned Discard at t = 0.2 s; FMU says: input v is not finite (nan)"
    df = table({(1, 1.0, 2): 0.75, (1, 2.0, 2): 0.75},
               overrides={(1, 1.0, 2, 0.5): ("failed", err), (1, 2.0, 2, 0.3): ("timeout", "")})
    assert unstable_cases(df).sum() == 2 * 3 + 1
    assert undecided_cases(df).sum() == 1
    lim = s.stability_limits(df)
    diverged = one(lim, 1, 1.0, 2)
    assert (diverged.w_stable, diverged.w_unstable) == pytest.approx((0.4, 0.5))
    assert diverged.n_stable_above == 2  # 0.6, 0.7: the criterion would not be monotone in w
    timed_out = one(lim, 1, 2.0, 2)
    assert (timed_out.w_stable, timed_out.w_unstable) == pytest.approx((0.7, 0.8))
    assert not timed_out.determined and timed_out.n_undecided == 1


def test_analytic_limits_are_the_design_librarys():
    a = s.analytic_limits([1.0], [2], readings=(1,), gains="reduced")
    assert len(a) == 1
    # docs/design.md's tables (reduced gains): continuous 0.5727, sampled 0.4884 at (M, 2 ms), identifier only
    assert a.iloc[0].continuous == pytest.approx(0.5727, abs=1e-4)
    assert a.iloc[0].sampled == pytest.approx(0.4884, abs=1e-4)


def test_compare_measures_how_far_an_analytic_limit_is_outside_the_bracket():
    lim = s.stability_limits(table({(1, 1.0, 2): 0.45, (1, 1.0, 0): 1.7}))
    analytic = pd.DataFrame([
        {"reading": 1, "mass_ratio": 1.0, "delay_ms": 2.0, "continuous": 0.6727, "sampled": 0.4884},
        {"reading": 1, "mass_ratio": 1.0, "delay_ms": 0.0, "continuous": 2.02, "sampled": 0.85},
    ])
    cmp = s.compare(lim, analytic)
    at2 = cmp[cmp["delay_ms"] == 2.0].iloc[0]
    assert at2.off_sampled == 0.0 and not at2.beyond_step_sampled
    assert at2.off_continuous == pytest.approx(0.1727) and at2.beyond_step_continuous
    at0 = cmp[cmp["delay_ms"] == 0.0].iloc[0]
    assert at0.off_continuous == 0.0  # the simulation is stable up to 1: consistent with any limit above
    assert at0.off_sampled == pytest.approx(0.15) and at0.beyond_step_sampled
    lines = s.limits_table(cmp)
    assert len(lines) == 4 and "| identifier only | 1 | 0 | > 1 | 2.02 | 0.85 | 0.150 **> step** |" in lines
    assert "| identifier only | 1 | 2 | (0.4, 0.5] | 0.6727 | 0.4884 | – |" in lines


def test_plot_fig6_writes_a_png(tmp_path):
    lim = s.stability_limits(table({(1, 1.0, 2): 0.45, (1, 3.0, 2): 0.95, (0, 1.0, 2): 1.5}))
    curves = pd.DataFrame([{"reading": r, "mass_ratio": m, "delay_ms": 2.0, "continuous": 0.6, "sampled": 0.5}
                           for r in (1, 0) for m in (1.0, 2.0, 3.0)])
    cmp = s.compare(lim, curves)
    s.plot_fig6(cmp, curves, tmp_path / "fig6.png")
    assert (tmp_path / "fig6.png").stat().st_size > 10_000
