"""The E / P split of the executed-path tolerance ``T`` (issue 17).

``--tolerance T`` bounds the executed path's distance from the input.  Two
parts spend it: the CL deviation ``E`` of the regenerated points (the
regeneration's chord tolerance) and the controller's blending ``P`` (with the
naive-CAM merge ``Q = P`` on LinuxCNC).

* Dialect that writes its blend tolerance (``Dialect.blend``, LinuxCNC
  ``G64 P``): on the program's first :data:`PILOT_POINTS` CL points, the first
  CL tolerance ``E`` of :data:`E_FRACTIONS` whose sample, regenerated once at a
  guessed ``P`` (``T/2`` at ``E = T``), has a predicted executed-path bound
  (:func:`postproc.budget.lcnc.executed_bound_mm`: the model's executed path plus the
  calibrated margin) within ``T``; where the guess does not fit, the
  largest ``P`` of :func:`blend_grid` that does (bisection), regenerated and
  checked again.  "The points as programmed" compete only when the motion
  model (:func:`postproc.sim.simulate`) times their sample at the largest
  ``P`` below the regenerated one; then their largest fitting ``P`` is found
  by bisection.  The faster is written, so repost is never predicted slower
  than the input with only its ``G64 P`` tuned to ``T``.  The post reuses the
  chosen regeneration through the regeneration cache.
* Dialect that cannot: ``P`` is the profile's ``corner_tolerance_mm`` and
  ``E = T - P - fit`` (:func:`fixed_split`): no search, no pilot regeneration.
  Where that leaves no room for regenerated points (``P`` takes all of ``T``:
  fanuc-aicc and gnc62 at T = 0.01) they are kept, with a warning saying so and
  what to do.

``--blend-tolerance P`` fixes ``P`` (the candidates keep it); ``--cl-tolerance
E`` skips the split (the old meaning: the CL points alone).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

@dataclass(frozen=True)
class Budget:
    """The split chosen for one program: CL tolerance ``cl_mm``, blend ``blend_mm``.

    ``keep_points``: no split leaves room for regenerated points (the controller's
    own tolerance takes all of T); the CL points are kept as programmed and
    ``warning`` says why."""

    tolerance_mm: float
    cl_mm: float
    blend_mm: float
    predicted_s: float | None = None
    predicted_dev_mm: float | None = None
    candidates: tuple = ()
    keep_points: bool = False
    warning: str | None = None
    reason: str | None = None        # why the points were kept (explain_saving's line)


#: the split is judged on the program's first runs up to this many CL points
#: (the whole program when smaller); the check then bounds the whole output
PILOT_POINTS = 600


def additive(tolerance_mm: float, blend_mm: float, fit_mm: float) -> float:
    """``E = T - P - fit``: the CL tolerance of the split without a model."""
    return tolerance_mm - blend_mm - fit_mm


def model_bounds(profile) -> bool:
    """Whether the executed path is bounded by the model's blend rule (LinuxCNC's
    blend arcs, or a profile transition with a reach) rather than ``E + P``."""
    return profile.planner == "linuxcnc" or profile.transition != "direct"


def pilot(items: list, max_points: int = PILOT_POINTS) -> list:
    """The leading items holding up to ``max_points`` CL points (a long run is cut there)."""
    from ..model import Run

    out, n = [], 0
    for it in items:
        if isinstance(it, Run) and n + len(it) > max_points:
            m = max(2, max_points - n)
            out.append(replace(it, points=it.points[:m], lines=it.lines[:m],
                               blocks=None if it.blocks is None else it.blocks[:m]))
            break
        out.append(it)
        if isinstance(it, Run):
            n += len(it)
    return out


#: CL tolerances tried in turn, as fractions of T, until one fits (with the points
#: as programmed the two candidates of the split)
E_FRACTIONS = (1.0, 0.6, 0.3)
#: blend tolerances tried for each, as fractions of T, largest first
P_FRACTIONS = (1.0, 0.85, 0.7, 0.55, 0.4, 0.25, 0.1)


def _regen(items: list, regen, profile, cl_mm: float | None, blend_mm: float) -> list:
    from ..regen import process

    if cl_mm is None:
        return items
    prof = replace(profile, corner_tolerance_mm=float(blend_mm))
    return list(process(iter(items), replace(regen, tolerance_mm=float(cl_mm)), prof))


def _row(out: list, profile, e: float | None, p: float, dev: float) -> tuple:
    """A candidate: (E, P, the model's predicted time of ``out`` at P, bound)."""
    from ..sim import simulate

    pt = simulate(out, replace(profile, corner_tolerance_mm=float(p))).total_time_s
    return e, p, float(pt), float(dev)


def bound_mm(out: list, profile, blend_mm: float, reference) -> float:
    """Predicted executed-path bound of regenerated ``out`` at blend tolerance P."""
    from ..sim.path import from_items
    from .distance import feed_segments, max_distance_mm
    from .lcnc import G64, executed_bound_mm

    prof = replace(profile, corner_tolerance_mm=float(blend_mm))
    path = from_items(out)
    if model_bounds(prof):
        return executed_bound_mm(path, prof, G64(blend_mm), reference)
    a, b = feed_segments(path)
    return max_distance_mm(np.vstack([a, b]) if a.size else a, *reference) + blend_mm


def _largest_blend(out: list, profile, t: float, reference, ps) -> tuple:
    """The largest P of ``ps`` (largest first) whose predicted bound is within ``t``:
    (P, bound) or None.  Bisection: the blend only grows with P, so the bound is
    taken as monotone in P (``log2(len(ps))`` bound evaluations, not ``len(ps)``)."""
    lo, hi, found = 0, len(ps) - 1, None           # ps[hi] smallest
    while lo <= hi:
        mid = (lo + hi) // 2
        dev = bound_mm(out, profile, ps[mid], reference)
        if dev <= t:
            found, hi = (ps[mid], dev), mid - 1      # feasible: try larger (smaller index)
        else:
            lo = mid + 1
    return found


def blend_grid(tolerance_mm: float, step_mm: float | None) -> list[float]:
    """Blend tolerances to try, largest first: every multiple of the written ``P``
    word's step up to T (when at most 12), else :data:`P_FRACTIONS` of T rounded to it."""
    t = float(tolerance_mm)
    if not step_mm or step_mm <= 0:
        return [f * t for f in P_FRACTIONS]
    n = int(math.floor(t / step_mm + 1e-9))
    if 1 <= n <= 12:
        return [round(k * step_mm, 12) for k in range(n, 0, -1)]
    ps = {round(max(1, round(f * t / step_mm)) * step_mm, 12) for f in P_FRACTIONS}
    return sorted((p for p in ps if p <= t + 1e-12), reverse=True)


def fixed_split(tolerance_mm: float, blend_mm: float, fit_mm: float, profile_name: str) -> Budget:
    """The split where the dialect cannot write the controller's tolerance: ``P`` is the
    profile's ``corner_tolerance_mm`` and ``E = T - P - fit`` (:func:`additive`); when
    that leaves no more than ``2 fit`` the CL points are kept, with a warning saying why."""
    t, p = float(tolerance_mm), float(blend_mm)
    e = additive(t, p, fit_mm)
    if e > 2.0 * fit_mm:
        return Budget(t, e, p)
    share = (f"takes all of --tolerance {t:g} mm" if p >= t else
             f"leaves {max(t - p, 0.0):g} mm of --tolerance {t:g} mm, too little for "
             f"regenerated points (refit {fit_mm:g} mm)")
    why = (f"the controller's own corner tolerance {p:g} mm (profile {profile_name}) {share}")
    return Budget(t, t, p, keep_points=True,
                  warning=f"corner-aware kept the points: {why}; raise --tolerance, or bound "
                          f"the CL points alone with --cl-tolerance {t:g}",
                  reason=f"corner-aware kept every CL point: {why}; raise --tolerance or set "
                         f"--cl-tolerance {t:g}")


def choose(items: list, regen, profile, *, tolerance_mm: float, writes_blend: bool,
           fixed_blend_mm: float | None, p_step_mm: float | None = None) -> Budget:
    """The split for ``items`` (grouped runs of the input program), see module docstring.

    For each CL tolerance of :data:`E_FRACTIONS` the pilot is regenerated, the
    largest blend tolerance of :data:`P_FRACTIONS` (or the fixed one) whose
    predicted executed-path bound is within T is found (regenerated again at that
    P when it differs, and checked again), and the model's time predicted; the
    fastest wins."""
    from ..sim.path import from_items
    from .distance import feed_segments

    t = float(tolerance_mm)
    fit = float(regen.fit_tolerance_mm)
    if not writes_blend:                  # P is the controller's own: E = T - P - fit, no search
        return fixed_split(t, float(profile.corner_tolerance_mm), fit, profile.name)
    p_fixed = fixed_blend_mm
    ps = [p_fixed] if p_fixed is not None else blend_grid(t, p_step_mm)
    sample = pilot(items)
    reference = feed_segments(from_items(sample))
    rows = []
    for e in (f * t for f in E_FRACTIONS):                       # the first E that fits
        if e <= 2.0 * fit:
            continue
        guess = ps[0] if len(ps) == 1 else min(ps, key=lambda p: abs(p - max(t - e, 0.5 * t)))
        out = _regen(sample, regen, profile, e, guess)
        dev = bound_mm(out, profile, guess, reference)
        # the largest P that fits: below the guess when it does not fit; above it where
        # the bound's headroom allows (a larger P moves the blends out by about the
        # difference: P with dev + P - guess > T are not evaluated)
        found = _largest_blend(out, profile, t, reference,
                               [q for q in ps if q > guess and dev + q - guess <= t]
                               if dev <= t else [q for q in ps if q < guess])
        if dev <= t and found is None:
            found = guess, dev
        if found is None:
            continue
        if found[0] != guess:             # the regeneration depends on P: redone at it
            out = _regen(sample, regen, profile, e, found[0])
            found = _largest_blend(out, profile, t, reference, [q for q in ps if q <= found[0]])
            if found is None:
                continue
            guess, dev = found
        rows.append(_row(out, profile, e, guess, dev))
        break
    # the points as programmed: checked only when their time at the largest P (the
    # fastest they can run) beats the regenerated points'
    kept = _row(sample, profile, None, ps[0], math.nan)
    if not rows or kept[2] < rows[0][2]:
        found = _largest_blend(sample, profile, t, reference, ps)
        if found is not None:
            rows.append(kept if found[0] == ps[0] else _row(sample, profile, None, *found))
            rows[-1] = rows[-1][:3] + (float(found[1]),)
    if not rows:
        p = ps[-1]
        return Budget(t, t, p, keep_points=True,
                      warning=f"--tolerance {t:g} mm cannot bound the executed path with the "
                              f"controller's blend tolerance {p:g} mm: CL points kept as "
                              f"programmed (raise --tolerance, or --cl-tolerance E for the points alone)",
                      reason=f"corner-aware kept every CL point: no split of --tolerance {t:g} mm "
                             f"bounds the executed path with regenerated points")
    best = min(rows, key=lambda r: r[2])
    if best[0] is None:
        return Budget(t, t, best[1], best[2], best[3], tuple(rows), keep_points=True,
                      reason=f"the model predicts the points as programmed fastest at "
                             f"--tolerance {t:g} mm with G64 P{best[1]:g}: corner-aware kept them")
    return Budget(t, best[0], best[1], best[2], best[3], tuple(rows))
