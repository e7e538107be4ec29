"""Where the paper's 48.7 deg phase margin is (issue 13, section 3): lpmsm.paper.study_margins."""
from __future__ import annotations

import math

import pytest

from lpmsm.paper import study_margins as sm


@pytest.fixture(scope="module")
def rows():
    return sm.margin_rows()


def _row(rows, placement, point):
    return next(r for r in rows if r["placement"] == placement and r["point"] == point)


def test_only_the_controller_output_with_gsc_on_the_command_branch_gives_it(rows):
    assert {(p, pt) for p, pt, _, _ in sm.closest(rows)} == {(0, "controller_output")}
    r = _row(rows, 0, "controller_output")
    assert r["continuous"] == pytest.approx(49.37, abs=0.01)       # docs/design.md: +0.67 deg
    assert r["sampled 1 kHz"] == pytest.approx(45.56, abs=0.01)    # the digital drive's loop: 3.1 deg below
    # the reading that reproduces the 2-norms is 8 deg above at the same point
    assert _row(rows, 1, "controller_output")["continuous"] == pytest.approx(56.73, abs=0.01)


def test_the_sampled_loop_converges_to_the_continuous_one(rows):
    """The zero-order hold's half-sample lag vanishes with the rate: at 20 kHz every finite margin is within
    0.9 deg of the continuous one (the largest, 0.85 deg, at the plant input of the identifier-only reading)."""
    for r in rows:
        if math.isfinite(r["continuous"]):
            assert r["sampled 20 kHz"] == pytest.approx(r["continuous"], abs=0.9), (r["placement"], r["point"])
            assert abs(r["sampled 20 kHz"] - r["continuous"]) < abs(r["sampled 2 kHz"] - r["continuous"])


def test_the_section_tables_every_point_and_names_the_verdict(rows):
    lines, data = sm.margin_section(rows)
    assert sum(line.startswith("| 0 (") or line.startswith("| 1 (") for line in lines) == len(rows) == 12
    assert any(line.startswith("Only the controller_output point with reading 0 gives it") for line in lines)
    assert data["within"] and all(w["point"] == "controller_output" for w in data["within"])
