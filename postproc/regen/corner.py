"""Corner-aware CL points: the paper's greedy scheme and its local objectives.

The paper's scheme: the first point is the curve start; the second is the
farthest point whose chord error is <= E (the paper bisects the parameter
from the curve end; we take the farthest feasible candidate, which is what
the bisection looks for and is robust when the chord error is not monotone);
every later point is the candidate of the *feasible region* (candidates after
the current point with chord error <= E) maximising an objective J.

Objectives (``RegenSettings.objective``):

* ``paper`` -- the paper's eq. 16 is lost from our copy; reconstructed as
  J = w l / l_max + (1 - w) alpha_min / alpha over the feasible region
  (l: segment length, alpha: turning angle with the previous segment,
  l_max / alpha_min: their extremes over the region), w = ``--weight``.
* ``angle-cap`` -- the plain baseline: the farthest candidate whose turning
  angle is <= ``angle_cap_deg`` (2 deg); the smallest angle when none is.
* ``corner-speed`` -- the machine profile directly: maximise the distance
  covered per unit time, J = l / (l / min(F, v_c(l_prev, l, alpha)) + p),
  v_c the profile's corner speed, p the per-point time penalty.

:func:`tail_variants` splits a chain's last segment (a short block into a stop, for
planners that run that block at half acceleration).
"""

from __future__ import annotations

import math

import numpy as np

from .candidates import Candidates, angles_from

ALPHA_FLOOR = 1e-6   # rad: a straight continuation counts as this angle in 1/alpha


def _greedy(c: Candidates, choose) -> list[int]:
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


def paper_chain(c: Candidates, weight: float = 0.5) -> list[int]:
    """The reconstructed paper objective J = w l/l_max + (1-w) alpha_min/alpha."""
    def choose(prev, cur, offs):
        ln = c.length[cur, offs - 1]
        al = np.maximum(angles_from(c, prev, cur, offs), ALPHA_FLOOR)
        j = weight * ln / ln.max() + (1 - weight) * al.min() / al
        return offs[int(np.argmax(j))]
    return _greedy(c, choose)


def angle_cap_chain(c: Candidates, cap_deg: float = 2.0) -> list[int]:
    """Farthest candidate with chord error <= E and turning angle <= cap."""
    cap = math.radians(cap_deg)

    def choose(prev, cur, offs):
        al = angles_from(c, prev, cur, offs)
        ok = np.flatnonzero(al <= cap)
        return offs[ok[-1]] if ok.size else offs[int(np.argmin(al))]
    return _greedy(c, choose)


def corner_speed_chain(c: Candidates, feed_mm_min: float, profile, corner,
                       penalty_s: float) -> list[int]:
    """Greedy on the profile's corner speed: maximise l / (l / min(F, v_c) + p)."""
    F = min(feed_mm_min, profile.max_feed_mm_min) / 60.0

    def choose(prev, cur, offs):
        ln = c.length[cur, offs - 1]
        lp = float(np.linalg.norm(c.sm.p[cur] - c.sm.p[prev]))
        al = angles_from(c, prev, cur, offs)
        v = np.minimum(F, corner(np.full_like(ln, lp), ln, al, profile))
        j = ln / (ln / np.maximum(v, 1e-9) + penalty_s)
        return offs[int(np.argmax(j))]
    return _greedy(c, choose)


#: tail_variants: where the last segment is split (share of its length left for the new last block)
TAIL_SPLITS = (0.5, 0.25, 0.75)


def tail_variants(cands, idx: list[int], min_len_mm: float) -> list[list[int]]:
    """``idx`` with its last segment split once at a candidate sample, the new last block
    about each :data:`TAIL_SPLITS` share of the old one long (both parts feasible edges,
    none shorter than ``min_len_mm``).  A block into a parabolic stop decelerates at half
    rate on LinuxCNC; a short one leaves the deceleration to full-rate blocks before it
    (a tail within G64 P of the chord is merged back by canon's naive CAM, the model
    knows it and judges)."""
    p, m, D = cands.sm.p, cands.m, cands.D
    if len(idx) < 2 or idx[-1] != m - 1:
        return []
    a, end = idx[-2], m - 1
    length = float(np.linalg.norm(p[end] - p[a]))
    if end - a < 2 or length < 2 * min_len_mm:
        return []
    d_end = np.linalg.norm(p[a + 1:end] - p[end], axis=1)
    out: list[list[int]] = []
    for share in TAIL_SPLITS:
        j = a + 1 + int(np.argmin(np.abs(d_end - share * length)))
        d1, d2 = j - a, end - j
        if d1 > D or d2 > D or not (cands.feas[a, d1 - 1] and cands.feas[j, d2 - 1]):
            continue
        if min(d_end[j - a - 1], float(np.linalg.norm(p[j] - p[a]))) < min_len_mm:
            continue
        v = idx[:-1] + [j, end]
        if v not in out:
            out.append(v)
    return out
