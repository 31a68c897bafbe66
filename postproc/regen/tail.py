"""The closing segment of a chain: at least one block time long (:func:`fix_tail`), or
split once for planners that run the block into a stop at half acceleration
(:func:`tail_variants`)."""

from __future__ import annotations

import numpy as np


def fix_tail(cands, idx: list[int], min_len_mm: float) -> list[int]:
    """Make the closing segment at least ``min_len_mm`` long when a feasible way exists."""
    if min_len_mm <= 0 or len(idx) < 3:
        return idx
    m, D = cands.m, cands.D
    if np.linalg.norm(cands.sm.p[idx[-1]] - cands.sm.p[idx[-2]]) >= min_len_mm:
        return idx
    a = idx[-3]
    d = m - 1 - a
    if d <= D and cands.err[a, d - 1] <= cands.tol_mm:
        return idx[:-2] + [m - 1]
    for j in range(idx[-2] - 1, a, -1):
        d1, d2 = j - a, m - 1 - j
        if d1 <= D and d2 <= D and cands.err[a, d1 - 1] <= cands.tol_mm and \
                cands.err[j, d2 - 1] <= cands.tol_mm and \
                np.linalg.norm(cands.sm.p[m - 1] - cands.sm.p[j]) >= min_len_mm and \
                np.linalg.norm(cands.sm.p[j] - cands.sm.p[a]) >= min_len_mm:
            return idx[:-2] + [j, m - 1]
    return idx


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
