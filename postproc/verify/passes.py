"""The length check: a pass dropped or repeated changes the feed path's length.

The path distance compares the feed paths as *sets*: a pass run twice over the same
line, or a repeat of identical moves dropped, leaves the set unchanged.  Their length
does not.  For two pieces ``A`` and ``B`` of the feed paths compared with each other
(:meth:`postproc.verify.compare._Stream._compare`: from a common point to a common
point, each vertex of one within ``d`` of the other), run in the same order, each move
of ``B`` of length ``l`` spans at least ``l - 2 d`` of ``A`` (its ends are within ``d``
of points of ``A`` that follow each other), and no more than ``l`` is gained, so

    L(B) <= L(A) + sum over B's moves of min(2 d, l) + 4 d

(the ``4 d``: the piece ends, which a forced cut places within ``d``), and the same
with ``A`` and ``B`` swapped.  A post keeps this by construction (it writes the moves
in order, each within the limit); a deleted or repeated pass longer than that slack
breaks it.  Arcs count their true length (helix included), not their chord.
"""

from __future__ import annotations

import math

import numpy as np

from ..model import PLANE_AXES

TWO_PI = 2 * math.pi


def sweep(start, end, arc) -> tuple[float, float]:
    """Signed swept angle (rad, counter-clockwise positive, full turns included) and
    radius of one arc move (:func:`_arc_count`'s rule: equal ends = a full turn)."""
    i0, i1, _ = PLANE_AXES[arc.plane]
    c = arc.center
    a0 = math.atan2(start[i1] - c[i1], start[i0] - c[i0])
    a1 = math.atan2(end[i1] - c[i1], end[i0] - c[i0])
    sw = ((a0 - a1) if arc.clockwise else (a1 - a0)) % TWO_PI
    if sw < 1e-9:
        sw = TWO_PI
    sw += TWO_PI * max(arc.turns - 1, 0)
    r = math.hypot(start[i0] - c[i0], start[i1] - c[i1])
    return (-sw if arc.clockwise else sw), r


def move_lengths_mm(ch) -> np.ndarray:
    """Length of each move of the :class:`~postproc.verify.records.FeedChunk` ``ch``
    (arcs by :func:`sweep`); 0 where the start is unknown."""
    out = np.nan_to_num(np.asarray(ch.length, dtype=float), nan=0.0)
    for i, arc in ch.arcs.items():
        if np.isnan(ch.start[i]).any():
            continue
        sw, r = sweep(ch.start[i], ch.end[i], arc)
        axial = PLANE_AXES[arc.plane][2]
        out[i] = math.hypot(abs(sw) * r, float(ch.end[i][axial] - ch.start[i][axial]))
    return out


def length_mismatch(la: np.ndarray, lb: np.ndarray, d_mm: float) -> tuple[float, float, float] | None:
    """``(L(A), L(B), slack)`` when the two pieces' lengths differ by more than the slack
    of the longer one's side (module docstring), else None."""
    ta, tb = float(la.sum()), float(lb.sum())
    longer = lb if tb > ta else la
    slack = float(np.minimum(longer, 2.0 * d_mm).sum()) + 4.0 * d_mm
    return (ta, tb, slack) if abs(tb - ta) > slack else None


def length_failure(ca, cb, d_mm: float, names: tuple[str, str]) -> tuple | None:
    """``(message, (line in A, line in B))`` when the compared pieces ``ca`` / ``cb`` differ
    in length (:func:`length_mismatch`), else None."""
    bad = length_mismatch(move_lengths_mm(ca), move_lengths_mm(cb), d_mm)
    if bad is None:
        return None
    la = int(ca.line[0]) if len(ca) else 0
    lb = int(cb.line[0]) if len(cb) else 0
    return (f"the feed paths differ in length: {bad[0]:.4f} mm from {names[0]}:{la} vs "
            f"{bad[1]:.4f} mm from {names[1]}:{lb}, more than the {bad[2]:.4f} mm the "
            "distance limit allows (a pass dropped or repeated?)", (la, lb))
