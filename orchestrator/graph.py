"""Stepping order for Gauss-Seidel and algebraic-loop detection, from connections and feedthrough.

Pure graph code: it sees unit names, undelayed connections and, per output, the
inputs it depends on directly (its *feedthrough*, from the model description's
``ModelStructure/Outputs``; an output that declares no dependencies depends on all
inputs, as FMI 2.0 defines).  Delayed connections impose nothing: a delay of at
least one tick breaks any loop.

Rules (see ``docs/orchestrator.md``):

1. **Algebraic loop**: a cycle in the port graph (connection ``src -> dst`` plus,
   inside a unit, ``input -> output`` for each direct dependency) is an error
   naming the cycle; an explicit ``master.order`` or a delay breaks it.
2. **Hard edges**: a connection from an output with feedthrough puts its source
   before its destination, so the value computed from this tick's inputs arrives
   in the same tick.
3. **Soft edges**: a connection from an output *without* feedthrough (a state)
   puts its destination first, so the destination samples the state at the start
   of the tick rather than one step ahead.  Soft edges are dropped if they
   conflict; ties follow the order of the FMUs in the scenario.
"""
from __future__ import annotations

from typing import Callable, Iterable, Sequence

from lpmsm.orchestrator.errors import ScenarioError

__all__ = ["AlgebraicLoopError", "find_algebraic_loop", "derive_order"]

Edge = tuple[str, str, str, str]  # src_unit, src_var, dst_unit, dst_var


class AlgebraicLoopError(ScenarioError):
    """Direct-feedthrough FMUs form a loop that no stepping order resolves."""


def find_algebraic_loop(edges: Iterable[Edge], feedthrough: Callable[[str, str], Sequence[str]]) -> list[str] | None:
    """Return one cycle of the port graph as ``['a.y', 'b.u', 'b.y', 'a.u', 'a.y']``, or None."""
    graph: dict[str, list[str]] = {}
    edges = list(edges)
    sources: dict[str, set[str]] = {}
    for su, sv, du, dv in edges:
        graph.setdefault(f"{su}.{sv}", []).append(f"{du}.{dv}")
        sources.setdefault(su, set()).add(sv)
    for unit, outs in sources.items():
        for out in sorted(outs):
            for inp in feedthrough(unit, out):
                graph.setdefault(f"{unit}.{inp}", []).append(f"{unit}.{out}")
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(node: str) -> list[str] | None:
        state[node] = 1
        stack.append(node)
        for nxt in graph.get(node, ()):
            if state.get(nxt) == 1:
                return stack[stack.index(nxt):] + [nxt]
            if nxt not in state:
                found = visit(nxt)
                if found:
                    return found
        stack.pop()
        state[node] = 2
        return None

    for node in list(graph):
        if node not in state:
            found = visit(node)
            if found:
                # start the cycle at an output (a connection source) for a readable message
                body = found[:-1]
                outs = {f"{su}.{sv}" for su, sv, _, _ in edges}
                i = next((j for j, n in enumerate(body) if n in outs), 0)
                body = body[i:] + body[:i]
                return body + [body[0]]
    return None


def _toposort(units: Sequence[str], edges: set[tuple[str, str]]) -> list[str] | None:
    indeg = {u: 0 for u in units}
    for a, b in edges:
        indeg[b] += 1
    order: list[str] = []
    ready = [u for u in units if indeg[u] == 0]
    while ready:
        u = min(ready, key=units.index)
        ready.remove(u)
        order.append(u)
        for a, b in sorted(edges):
            if a == u:
                indeg[b] -= 1
                if indeg[b] == 0:
                    ready.append(b)
    return order if len(order) == len(units) else None


def derive_order(units: Sequence[str], edges: Iterable[Edge],
                 feedthrough: Callable[[str, str], Sequence[str]]) -> tuple[str, ...]:
    """Gauss-Seidel order of ``units`` for the undelayed connections ``edges``.

    Raises
    ------
    AlgebraicLoopError
        If the port graph has a cycle; the message names it.
    ScenarioError
        If the units' hard edges conflict without a port cycle.
    """
    units = list(units)
    edges = list(edges)
    loop = find_algebraic_loop(edges, feedthrough)
    if loop:
        raise AlgebraicLoopError(
            "algebraic loop among direct-feedthrough FMUs: " + " -> ".join(loop)
            + "; break it with an explicit master.order (the value that runs against the order arrives one step "
              "late) or a delay on one of these connections")
    hard: set[tuple[str, str]] = set()
    soft: set[tuple[str, str]] = set()
    for su, sv, du, dv in edges:
        if su == du:
            continue
        if feedthrough(su, sv):
            hard.add((su, du))
        else:
            soft.add((du, su))
    order = _toposort(units, hard | soft) or _toposort(units, hard)
    if order is None:
        raise ScenarioError("cannot derive a Gauss-Seidel order: the direct-feedthrough connections between FMUs "
                            "form a cycle; give master.order")
    return tuple(order)
