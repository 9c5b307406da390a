"""Block-lower-triangular sorting: Tarjan's strongly connected components.

Node ``i`` depends on the nodes of ``needs[i]``; :func:`components` returns the strongly
connected components in an order where each comes after everything it depends on (Tarjan's
algorithm emits a component once every component it reaches is emitted).  Iterative, so a
long chain of equations needs no deep recursion.  Each component lists its nodes in
increasing order, so the result depends on the graph only, not on the order it was built in.
"""

from __future__ import annotations

from collections.abc import Sequence

__all__ = ["components"]


def components(nodes: Sequence[int], needs: dict[int, Sequence[int]]) -> list[list[int]]:
    """The strongly connected components of the graph, dependencies first."""
    index: dict[int, int] = {}
    low: dict[int, int] = {}
    on_stack: set[int] = set()
    stack: list[int] = []
    out: list[list[int]] = []
    counter = 0
    for root in nodes:
        if root in index:
            continue
        work = [(root, iter(needs.get(root, ())))]
        index[root] = low[root] = counter
        counter += 1
        stack.append(root)
        on_stack.add(root)
        while work:
            node, successors = work[-1]
            advanced = False
            for s in successors:
                if s not in index:
                    index[s] = low[s] = counter
                    counter += 1
                    stack.append(s)
                    on_stack.add(s)
                    work.append((s, iter(needs.get(s, ()))))
                    advanced = True
                    break
                if s in on_stack:
                    low[node] = min(low[node], index[s])
            if advanced:
                continue
            work.pop()
            if work:
                parent = work[-1][0]
                low[parent] = min(low[parent], low[node])
            if low[node] == index[node]:
                component = []
                while True:
                    w = stack.pop()
                    on_stack.discard(w)
                    component.append(w)
                    if w == node:
                        break
                out.append(sorted(component))
    return out
