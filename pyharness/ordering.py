"""The Gauss-Seidel order of the components, and direct-feedthrough loops.

Direct feedthrough is read from each FMU's ``ModelStructure/Outputs``: an output
depends on an input when the input is among its ``dependencies`` (an output
without the attribute depends on every input, as FMI 2.0 says).

*Order.*  Component B must step after A when A feeds an input of B on which one
of B's connected outputs depends: then B's outputs at the end of the step use
A's fresh values.  A *sink* (a component none of whose outputs feeds another)
steps after every component that feeds it, so its recorded outputs see its
sources' values of the same step (it has no edge out: this adds no cycle).
Otherwise outputs that feed nothing (recorded only) set no order.  A
connection into an input no output depends on (the plant's forces, say) sets no
order: the receiver integrates over the step with the value available, as every
fixed-step master does.  The strongly connected components
of this graph are put in topological order.

*Loops.*  Components that feed each other through feedthrough connections form
a cycle that one pass per macro step cannot resolve.  The rule (documented in
``docs/harness.md``): inside a cycle, components step in the order they are
declared in the system description, and a connection from a later component
to an earlier one uses the value of the previous macro step.  Each such
*delayed* connection is reported.  A cycle that is also a loop between output
signals (an algebraic loop proper) is reported as such: the delay is then a
change of the model, not just of its timing.
"""

from __future__ import annotations

from dataclasses import dataclass

from sspsystem.system import Connection, System

__all__ = ["Ordering", "feedthrough", "order_components"]


@dataclass(frozen=True)
class Ordering:
    order: list[str]
    delayed: list[Connection]  # connections that read the previous step's value
    algebraic_loops: list[list[str]]  # cycles of output signals, as "component.output" names


def feedthrough(fmu) -> dict[str, set[str]]:
    """``{output: inputs it depends on}`` from the FMU's model structure (an FMI 3.0 array: per
    element, :meth:`~pyharness.fmi3.FMU3Instance.feedthrough`)."""
    return fmu.feedthrough()


def _strongly_connected(nodes: list[str], edges: dict[str, set[str]]) -> list[list[str]]:
    """Tarjan's algorithm; components come out in reverse topological order."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    result: list[list[str]] = []
    counter = [0]

    def visit(v: str) -> None:
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on_stack.add(v)
        for w in sorted(edges.get(v, ()), key=nodes.index):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            group = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                group.append(w)
                if w == v:
                    break
            result.append(sorted(group, key=nodes.index))

    for v in nodes:
        if v not in index:
            visit(v)
    return result


def order_components(system: System, fmus: dict[str, object]) -> Ordering:
    names = list(system.components)
    through = {name: feedthrough(fmus[name]) for name in names}
    # only outputs that feed other components order the steps: an output read
    # for the record alone (the plant's rotor speeds) may use its inputs freely
    connected = {name: {c.start_connector for c in system.connections if c.start_element == name}
                 for name in names}
    depends_on_input = {name: {i for o, deps in through[name].items() if o in connected[name] for i in deps}
                        for name in names}

    edges: dict[str, set[str]] = {n: set() for n in names}
    for c in system.connections:
        if c.end_connector in depends_on_input[c.end_element] and c.start_element != c.end_element:
            edges[c.start_element].add(c.end_element)
    # a sink (no output of it feeds another component) steps after every component that feeds it,
    # so what it records sees its sources' values of the same step; it has no edge out, so this
    # adds no cycle
    for c in system.connections:
        if not connected[c.end_element] and c.start_element != c.end_element:
            edges[c.start_element].add(c.end_element)

    groups = list(reversed(_strongly_connected(names, edges)))
    order = [n for group in groups for n in group]
    position = {n: k for k, n in enumerate(order)}
    delayed = [c for c in system.connections
               if c.end_connector in depends_on_input[c.end_element]
               and position[c.start_element] >= position[c.end_element]]

    # signal-level loops: output -> (connection) -> input -> (feedthrough) -> output
    signal_nodes: list[str] = []
    signal_edges: dict[str, set[str]] = {}
    for name in names:
        for output in through[name]:
            signal_nodes.append(f"{name}.{output}")
    for c in system.connections:
        source = f"{c.start_element}.{c.start_connector}"
        for output, inputs in through[c.end_element].items():
            if c.end_connector in inputs:
                signal_edges.setdefault(source, set()).add(f"{c.end_element}.{output}")
    signal_nodes += [s for s in signal_edges if s not in signal_nodes]
    loops = [g for g in _strongly_connected(signal_nodes, signal_edges)
             if len(g) > 1 or g[0] in signal_edges.get(g[0], ())]
    return Ordering(order, delayed, loops)
