"""Edge-labelled graphs: strongly connected parts and fair cycles.

The liveness checks of the verifiers reduce to one question on a graph whose
edges carry bit sets of formulas: is there a strongly connected part, with
some edges left out, in which every "fair" bit appears on an inner edge?
:class:`EdgeGraph` answers it (Tarjan's algorithm, iterative) and produces a
witness cycle.
"""

from __future__ import annotations

from collections import deque


class EdgeGraph:
    """An edge-labelled graph and strongly connected parts of its subgraphs.

    ``succ[u]`` lists u's successors, ``label[u][k]`` is the bit set of the
    edge to ``succ[u][k]``; the bits in ``fair`` are the assumptions. The
    work arrays of Tarjan's algorithm are allocated once and reset after each
    search, so searching many small parts costs only their size.
    """

    def __init__(self, succ: list[list[int]], label: list[list[int]], fair: int):
        n = len(succ)
        self.succ = succ
        self.label = label
        self.fair = fair
        self.index = [-1] * n
        self.low = [0] * n
        self.on_stack = [False] * n
        self.comp = [-1] * n  # a component number, unique over all searches
        self.mark = [0] * n  # which subgraph a node is in
        self.marks = 0
        self.comps = 0

    def components(self, nodes, drop: int) -> list[list[int]]:
        """Tarjan's algorithm, iterative, on ``nodes`` minus the edges meeting ``drop``."""
        succ, label = self.succ, self.label
        index, low, on_stack = self.index, self.low, self.on_stack
        comp, mark = self.comp, self.mark
        self.marks += 1
        tag = self.marks
        for u in nodes:
            mark[u] = tag
        stack: list[int] = []
        found: list[list[int]] = []
        counter = 0
        for root in nodes:
            if index[root] != -1:
                continue
            index[root] = low[root] = counter
            counter += 1
            stack.append(root)
            on_stack[root] = True
            work = [(root, zip(succ[root], label[root]))]
            while work:
                v, edges = work[-1]
                for w, bits in edges:
                    if bits & drop or mark[w] != tag:
                        continue
                    if index[w] == -1:
                        index[w] = low[w] = counter
                        counter += 1
                        stack.append(w)
                        on_stack[w] = True
                        work.append((w, zip(succ[w], label[w])))
                        break
                    if on_stack[w] and index[w] < low[v]:
                        low[v] = index[w]
                else:
                    work.pop()
                    if work:
                        u = work[-1][0]
                        if low[v] < low[u]:
                            low[u] = low[v]
                    if low[v] == index[v]:
                        part = []
                        while True:
                            w = stack.pop()
                            on_stack[w] = False
                            comp[w] = self.comps
                            part.append(w)
                            if w == v:
                                break
                        self.comps += 1
                        found.append(part)
        for u in nodes:
            index[u] = -1
        return found

    def fair_parts(self, nodes, drop: int) -> list[tuple[list[int], int]]:
        """The fair strongly connected parts of ``nodes`` minus the edges meeting ``drop``.

        A part is fair when it has an inner edge and every assumption holds
        on some inner edge. Returns (its nodes, sorted; the union of its
        inner edges' labels), ordered by least node.
        """
        succ, label, comp = self.succ, self.label, self.comp
        out = []
        for part in self.components(nodes, drop):
            c = comp[part[0]]
            inner = False
            seen = 0
            for u in part:
                for w, bits in zip(succ[u], label[u]):
                    if comp[w] == c and not bits & drop:
                        inner = True
                        seen |= bits
            if inner and seen & self.fair == self.fair:
                out.append((sorted(part), seen))
        out.sort(key=lambda item: item[0][0])
        return out

    def fair_cycle(self, part: list[int], drop: int) -> list[int]:
        """A cycle in a fair part (edges meeting ``drop`` left out) that takes an
        edge for each assumption; it starts and ends at the part's least node."""
        inside = set(part)
        succ, label = self.succ, self.label

        def edges(u):
            for w, bits in zip(succ[u], label[u]):
                if w in inside and not bits & drop:
                    yield w, bits

        def path(a, b):
            """A shortest path a .. b of such edges (just [a] when a == b)."""
            parent = {a: None}
            queue = deque([a])
            while queue and b not in parent:
                u = queue.popleft()
                for w, _ in edges(u):
                    if w not in parent:
                        parent[w] = u
                        queue.append(w)
            out = [b]
            while out[-1] != a:
                out.append(parent[out[-1]])
            return out[::-1]

        wanted = [1 << i for i in range(self.fair.bit_length())] or [0]
        cycle = [part[0]]
        for bit in wanted:
            a, b = next((u, w) for u in part for w, bits in edges(u) if not bit or bits & bit)
            cycle += path(cycle[-1], a)[1:]
            cycle.append(b)
        cycle += path(cycle[-1], part[0])[1:]
        return cycle
