"""The candidate graph of one curve: dense samples and the feasible segments between them.

Node i is the curve sample ``sm.p[i]``; edge (i, i+d), d = 1..D, is feasible
when its chord-error bound (``postproc.regen.chord.feasibility``) is <= E and
its length is within [l_min, l_max] (l_min = programmed feed x the profile's
shortest block time; l_max = ``--max-segment``).  Segments ending at the
curve's end are exempt from l_min when nothing else reaches it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..fit.bspline import Spline
from .chord import Samples, feasibility, make_samples


@dataclass
class Candidates:
    spline: Spline
    sm: Samples
    err: np.ndarray          # (M, D) chord-error bound of edge (i, i+d)
    feas: np.ndarray         # (M, D) bool
    length: np.ndarray       # (M, D) chord length of edge (i, i+d) (nan past the end)
    tol_mm: float

    @property
    def m(self) -> int:
        return len(self.sm)

    @property
    def D(self) -> int:
        return int(self.err.shape[1])

    def feasible_offsets(self, i: int) -> np.ndarray:
        return np.flatnonzero(self.feas[i]) + 1


def build_candidates(sp: Spline, tol_mm: float, *, per_segment: int = 16, span: int = 3,
                     min_len_mm: float = 0.0, max_len_mm: float | None = None) -> Candidates:
    """Sample the curve and evaluate every edge up to ``span * per_segment`` samples long."""
    max_step = 2.0 if max_len_mm is None else min(2.0, max_len_mm / 2)
    sm = make_samples(sp, tol_mm, per_segment=per_segment, max_step_mm=max_step)
    D = span * per_segment
    err = feasibility(sm, tol_mm, D)
    m, D = err.shape
    length = np.full((m, D), np.nan)
    for d in range(1, D + 1):
        if d < m:
            length[: m - d, d - 1] = np.linalg.norm(sm.p[d:] - sm.p[:-d], axis=1)
    feas = err <= tol_mm
    with np.errstate(invalid="ignore"):
        ok_len = np.ones_like(feas)
        if min_len_mm > 0:
            ok_len &= length >= min_len_mm
        if max_len_mm is not None:
            ok_len &= length <= max_len_mm
    strict = feas & ok_len
    # the last node must stay reachable: allow short closing edges into it
    for d in range(1, D + 1):
        i = m - 1 - d
        if i >= 0 and feas[i, d - 1] and not strict[i, d - 1]:
            if max_len_mm is None or length[i, d - 1] <= max_len_mm:
                strict[i, d - 1] = True
    # every node needs an exit: keep its shortest chord-feasible edge if length rules it out
    dead = ~strict[:-1].any(axis=1)
    if dead.any():
        for i in np.flatnonzero(dead):
            ds = np.flatnonzero(feas[i])
            if ds.size:
                strict[i, ds[0]] = True
    return Candidates(sp, sm, err, strict, length, tol_mm)


def angles_from(c: Candidates, prev: int, cur: int, offsets: np.ndarray) -> np.ndarray:
    """Turning angle (rad) at ``cur`` between segment prev->cur and cur->cur+d."""
    p = c.sm.p
    a = p[cur] - p[prev]
    b = p[cur + offsets] - p[cur]
    na = math.sqrt(float(a @ a))
    nb = c.length[cur, offsets - 1]                 # |b|, already in the graph
    cosv = (b @ a) / np.maximum(na * nb, 1e-300)
    return np.arccos(np.minimum(np.maximum(cosv, -1.0), 1.0))


def chain_points(c: Candidates, idx: list[int]) -> np.ndarray:
    return c.sm.p[np.asarray(idx, dtype=np.int64)]


def sub_candidates(c: Candidates, s0: int, s1: int) -> Candidates:
    """The candidate graph restricted to samples s0..s1 (edges leaving the range dropped)."""
    sl = slice(s0, s1 + 1)
    sm = Samples(c.sm.u[sl], c.sm.p[sl], c.sm.s[sl] - c.sm.s[s0], c.sm.delta[s0:s1])
    n = s1 - s0 + 1
    feas = c.feas[sl].copy()
    i = np.arange(n)[:, None]
    d = np.arange(1, c.D + 1)[None, :]
    feas &= (i + d) <= n - 1
    return Candidates(c.spline, sm, c.err[sl], feas, c.length[sl], c.tol_mm)
