"""Gauss-Seidel order derivation and algebraic-loop detection."""
from __future__ import annotations

import pytest

from lpmsm.orchestrator.graph import AlgebraicLoopError, derive_order, find_algebraic_loop

# feedthrough tables: unit -> output -> inputs it depends on directly
FT_ALL = {"ctrl": {"u": ("y",)}, "plant": {"y": ("u",)}}
FT_STATE = {"ctrl": {"u": ("y",)}, "plant": {"y": ()}}
LOOP = [("ctrl", "u", "plant", "u"), ("plant", "y", "ctrl", "y")]


def ft(table):
    return lambda unit, out: table[unit][out]


def test_loop_of_feedthrough_units_is_named():
    assert find_algebraic_loop(LOOP, ft(FT_ALL)) == ["ctrl.u", "plant.u", "plant.y", "ctrl.y", "ctrl.u"]
    with pytest.raises(AlgebraicLoopError, match=r"algebraic loop among direct-feedthrough FMUs: "
                                                 r"ctrl\.u -> plant\.u -> plant\.y -> ctrl\.y -> ctrl\.u; "
                                                 r"break it with an explicit master\.order"):
        derive_order(["plant", "ctrl"], LOOP, ft(FT_ALL))


def test_state_output_breaks_the_loop_and_its_consumer_goes_first():
    assert find_algebraic_loop(LOOP, ft(FT_STATE)) is None
    # hard edge ctrl -> plant (ctrl.u has feedthrough); soft edge ctrl before plant (plant.y is a state)
    assert derive_order(["plant", "ctrl"], LOOP, ft(FT_STATE)) == ("ctrl", "plant")


def test_chain_follows_feedthrough():
    table = {"c": {"i": ("x",)}, "o": {"iq": ("i",)}, "p": {"x": ()}}
    edges = [("c", "i", "o", "i"), ("o", "iq", "p", "iq"), ("p", "x", "c", "x"), ("p", "x", "o", "x")]
    assert derive_order(["p", "o", "c"], edges, ft(table)) == ("c", "o", "p")


def test_conflicting_soft_edges_are_dropped():
    # two plants coupled through states: no constraint holds, the scenario order decides
    table = {"a": {"y": ()}, "b": {"y": ()}}
    edges = [("a", "y", "b", "u"), ("b", "y", "a", "u")]
    assert derive_order(["b", "a"], edges, ft(table)) == ("b", "a")


def test_only_the_ports_matter_not_the_units():
    # a.y1 depends on a.u1, a.y2 on nothing; b echoes: a.y1 -> b.u -> b.y -> a.u2 has no port cycle
    table = {"a": {"y1": ("u1",), "y2": ()}, "b": {"y": ("u",)}}
    edges = [("a", "y1", "b", "u"), ("b", "y", "a", "u2")]
    assert find_algebraic_loop(edges, ft(table)) is None
    edges_loop = [("a", "y1", "b", "u"), ("b", "y", "a", "u1")]
    assert find_algebraic_loop(edges_loop, ft(table)) == ["a.y1", "b.u", "b.y", "a.u1", "a.y1"]
