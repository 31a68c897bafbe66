"""The paper's greedy point scheme, shared by the local objectives.

The first point is the curve start; the second is the farthest point whose chord
error is <= E (the paper bisects the parameter from the curve end; we take the
farthest feasible candidate, which is what the bisection looks for and is robust
when the chord error is not monotone); every later point is the candidate of the
*feasible region* (candidates after the current point with chord error <= E)
that the objective's ``choose(prev, cur, offsets)`` picks.
"""

from __future__ import annotations

from ..candidates import Candidates

ALPHA_FLOOR = 1e-6   # rad: a straight continuation counts as this angle in 1/alpha


def greedy_chain(c: Candidates, choose) -> list[int]:
    """Sample indices chosen point by point; ``choose(prev, cur, offs)`` returns one of
    ``offs`` (the feasible offsets after ``cur``, ``prev`` the point before it)."""
    m = c.m
    offs = c.feasible_offsets(0)
    first = int(offs[-1]) if offs.size else 1
    idx = [0, min(m - 1, first)]
    while idx[-1] < m - 1:
        prev, cur = idx[-2], idx[-1]
        offs = c.feasible_offsets(cur)
        if offs.size == 0:
            idx.append(min(m - 1, cur + 1))
            continue
        if offs.size == 1:
            idx.append(cur + int(offs[0]))
            continue
        idx.append(cur + int(choose(prev, cur, offs)))
    return idx
