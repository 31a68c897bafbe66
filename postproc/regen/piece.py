"""One piece of a run: the fast path, the refit (split in two where it fails), the
regeneration of its points and the guarantee checks (:func:`regen_piece`); a NURBS
block regenerated on its own curve (:func:`regen_curve_block`)."""

from __future__ import annotations

from typing import Iterator

import numpy as np

from ..errors import Code, ReposError
from ..model import Block, Run
from .chains import predicted_time_s, regenerate_curve, resolve_objective, straight_bound_s
from .settings import RegenSettings
from .stats import RegenStats

#: auto keeps a piece as programmed, without refitting it, when its predicted time is within
#: this share of the straight-line bound (:func:`straight_bound_s`): nothing can gain more
FAST_PATH_MARGIN = 0.005
#: the same for a piece judged between its neighbouring moves (bound L/F: tighter)
FAST_PATH_MARGIN_CONTEXT = 0.005


def fit_settings(settings: RegenSettings):
    from ..fit import FitSettings
    # the curve may sit fit_tolerance off the CL points, so it may leave the input
    # chords by E + fit_tolerance (the Hausdorff guarantee has the same bound)
    return FitSettings(fit_tolerance_mm=settings.fit_tolerance_mm,
                       chord_tolerance_mm=settings.tolerance_mm + settings.fit_tolerance_mm)


def regen_piece(run: Run, settings: RegenSettings, profile, stats: RegenStats,
                 depth: int = 0, before: np.ndarray | None = None,
                 after: np.ndarray | None = None, offers: list | None = None) -> Iterator[Run]:
    """Refit and regenerate one piece (or keep it, with the reason in ``stats``).
    ``before`` / ``after``: its neighbouring moves in the run (``RegenSettings.judge``
    "context"), or None: the piece is then judged rest to rest.  ``offers`` (objective
    auto): for every Run yielded, ``(offer, input polyline)`` is appended to it, ``offer``
    its :class:`~postproc.regen.portfolio.Offer` or None (kept as programmed).

    A piece that cannot be fitted is split at its sharpest vertex and both halves tried
    (depth <= 6); with context judging each half is judged between its neighbours,
    the other half's input moves included."""
    from ..fit import dump_curve, fit_run
    from .guarantees import check_run
    from .split import CONTEXT_VERTICES, sub_run
    from .timing import turning_angles

    feed = float(run.feed_mm_min or 0.0)
    poly = run.polyline
    t_in = None
    if settings.points == "corner-aware" and resolve_objective(settings).judged:
        t_in = predicted_time_s(poly, feed, profile, before, after)
        at_speed = before is not None and after is not None
        margin = FAST_PATH_MARGIN_CONTEXT if at_speed else FAST_PATH_MARGIN
        if settings.fast_path and \
                t_in <= straight_bound_s(poly, feed, profile, at_speed=at_speed) * (1 + margin):
            stats.keep("near-bound")
            if stats.log is not None:           # analysis (bench/quality.py): its curve too
                try:
                    stats.log.append((poly, fit_run(run, fit_settings(settings)).spline, poly, feed,
                                      run.lines))
                except ReposError:
                    pass
            if offers is not None:
                offers.append((None, poly))
            yield run
            return
    try:
        fit = fit_run(run, fit_settings(settings))
    except ReposError as err:
        # split at the sharpest vertex and try both halves (bounded depth), else keep
        n = len(run)
        if depth < 6 and n >= 2 * settings.min_run_moves:
            al = turning_angles(run.polyline)
            lo, hi = settings.min_run_moves, n - settings.min_run_moves
            k = lo + int(np.argmax(al[lo - 1:hi])) if hi > lo else n // 2
            ctx, kv = settings.judge == "context", CONTEXT_VERTICES
            halves = ((0, k, before, poly[k:k + kv + 1] if ctx else None),
                      (k, n, poly[max(0, k - kv):k + 1] if ctx else None, after))
            for a, b, bef, aft in halves:
                yield from regen_piece(sub_run(run, a, b), settings, profile, stats, depth + 1,
                                        before=bef, after=aft, offers=offers)
            return
        stats.keep("fit-failed")
        stats.failures.append(err.format().splitlines()[0])
        if offers is not None:
            offers.append((None, poly))
        yield run
        return
    from .portfolio import GROUP_ALTERNATIVES, Offer

    alternatives = GROUP_ALTERNATIVES if offers is not None and t_in is not None else ()
    reg = regenerate_curve(fit.spline, settings, feed, profile, end_point=poly[-1], original=poly,
                           t_original_s=None if before is not None or after is not None else t_in,
                           before=before, after=after, alternatives=alternatives)
    min_len = feed / 60.0 * profile.min_block_time_s
    from ..fit import LazyCurve

    curve = LazyCurve(fit.spline) if settings.keep_curves else None
    if reg is not None and reg.alts:
        alts = {m: p for m, (p, _u) in reg.alts.items()}

        def accept(mode: str, _alts=reg.alts):
            if mode == "input":
                return run
            out_m, u_m = _alts[mode]
            c = check_run(fit.spline, u_m, out_m, fit.params, poly, tol_mm=settings.tolerance_mm,
                          fit_tol_mm=settings.fit_tolerance_mm, min_len_mm=min_len,
                          max_len_mm=settings.max_segment_mm)
            return run.with_points(out_m[1:], curve=curve, origin=settings.points) if c.ok else None

        offers.append((Offer(alts, accept), poly))
    elif offers is not None:
        offers.append((None, poly))
    if reg is not None and reg.points is None:
        reg = None
    if reg is None:
        stats.keep("input-fastest")
        if stats.log is not None:
            stats.log.append((poly, fit.spline, poly, feed, run.lines))
        yield run
        return
    out = np.vstack([poly[:1], reg.points])
    chk = check_run(fit.spline, reg.u, out, fit.params, poly, tol_mm=settings.tolerance_mm,
                    fit_tol_mm=settings.fit_tolerance_mm, min_len_mm=min_len,
                    max_len_mm=settings.max_segment_mm)
    if not chk.ok:
        stats.keep("check-failed")
        stats.failures.append(f"line {int(run.lines[0])}: {chk.reason}")
        yield run
        return
    stats.runs_refit += 1
    stats.points_in += len(run)
    stats.points_out += len(reg.points)
    stats.max_chord_error_mm = max(stats.max_chord_error_mm, chk.max_chord_error_mm)
    stats.max_deviation_mm = max(stats.max_deviation_mm, chk.max_deviation_mm)
    if settings.dump_curves_dir:
        dump_curve(fit.spline, settings.dump_curves_dir, f"run_{int(run.lines[0]):07d}_{stats.runs_refit:05d}")
    if stats.log is not None:
        stats.log.append((poly, fit.spline, out, feed, run.lines))
    yield run.with_points(reg.points, curve=curve, origin=settings.points)


def regen_curve_block(block: Block, settings: RegenSettings, profile, stats: RegenStats,
                       pos: np.ndarray | None = None) -> Run:
    """A NURBS block (CL file, curve file): regenerate its points on the curve itself.
    When the tool is not known to be at the curve start (``pos``; a curve file has
    nothing before it), the run's first move goes to the start."""
    from ..fit import Spline
    from .chord import chord_error

    feed = block.modal.feed_mm_min
    if feed is None or feed <= 0:
        raise ReposError(Code.FEED_WITHOUT_RATE, "NURBS curve without a feed rate", line=block.line, source_line=block.text,
                         hint="give the curve a feed (curve files: \"feed_mm_min\" or --feed)")
    sp = Spline.from_geomdl(block.curve)
    reg = regenerate_curve(sp, settings, float(feed), profile,
                           end_point=np.array(block.target, dtype=float) if block.target else None)
    ce = chord_error(sp, reg.u[:-1], reg.u[1:])
    if ce.size and ce.max() > settings.tolerance_mm + 1e-9:
        raise ReposError(Code.REGEN_CHORD_TOLERANCE, f"regenerated points exceed the chord tolerance ({ce.max():.6f} mm)",
                         line=block.line, source_line=block.text)
    start = sp(np.array([sp.domain[0]]))[0]
    if stats.log is not None:
        stats.log.append((block, sp, np.vstack([start[None, :], reg.points]), float(feed),
                          np.array([block.line])))
    stats.runs_refit += 1
    stats.points_out += len(reg.points)
    stats.max_chord_error_mm = max(stats.max_chord_error_mm, float(ce.max()) if ce.size else 0.0)
    pts = reg.points
    if pos is None or not np.all(np.isfinite(pos)) or np.linalg.norm(pos - start) > 1e-9:
        pts = np.vstack([start[None, :], pts])
        start = start if pos is None or not np.all(np.isfinite(pos)) else np.asarray(pos, float)
    run = Run(start=start, points=pts, lines=np.full(len(pts), block.line, dtype=np.int64),
              modal=block.modal, blocks=None, curve=block.curve, origin=settings.points)
    return run
