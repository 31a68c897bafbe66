"""One piece of a run: the fast path, the refit (split in two where it fails), the
regeneration of its points and the guarantee checks (:func:`regen_piece`); a NURBS
block regenerated on its own curve (:func:`regen_curve_block`)."""

from __future__ import annotations

from dataclasses import dataclass, replace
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


@dataclass(frozen=True)
class PieceContext:
    """What one piece is regenerated with: the settings, the machine profile, its
    neighbouring moves in the run (``before``: the last vertices before it, ending at
    its start; ``after``: the first after it, starting at its end; None at a run end,
    or when judged rest to rest) and how often it has been split (``depth``)."""

    settings: RegenSettings
    profile: object
    before: np.ndarray | None = None
    after: np.ndarray | None = None
    depth: int = 0

    @property
    def at_speed(self) -> bool:
        """Joined at speed at both ends (judged between its neighbours: bound L/F)."""
        return self.before is not None and self.after is not None

    @property
    def in_context(self) -> bool:
        return self.before is not None or self.after is not None

    def half(self, before: np.ndarray | None, after: np.ndarray | None) -> "PieceContext":
        """The context of one half of a split piece."""
        return replace(self, before=before, after=after, depth=self.depth + 1)


#: a piece that cannot be fitted is split at most this many times
MAX_SPLIT_DEPTH = 6


def regen_piece(run: Run, ctx: PieceContext, stats: RegenStats,
                offers: list | None = None) -> Iterator[Run]:
    """Refit and regenerate one piece (or keep it, with the reason in ``stats``), with
    the settings, profile and neighbouring moves of ``ctx`` (``RegenSettings.judge``
    "context"; without neighbours the piece is judged rest to rest).  ``offers``
    (objective auto): for every Run yielded, ``(offer, input polyline)`` is appended to
    it, ``offer`` its :class:`~postproc.regen.portfolio.Offer` or None (kept as programmed).

    A piece that cannot be fitted is split at its sharpest vertex and both halves tried
    (depth <= MAX_SPLIT_DEPTH); with context judging each half is judged between its
    neighbours, the other half's input moves included."""
    from ..fit import fit_run

    settings = ctx.settings
    poly = run.polyline
    t_in = None
    if settings.points == "corner-aware" and resolve_objective(settings).judged:
        t_in = predicted_time_s(poly, float(run.feed_mm_min or 0.0), ctx.profile, ctx.before, ctx.after)
        if _near_bound(run, ctx, t_in, stats, offers):
            yield run
            return
    try:
        fit = fit_run(run, fit_settings(settings))
    except ReposError as err:
        yield from _split_or_keep(run, ctx, stats, offers, err)
        return
    yield from _regenerate(run, ctx, fit, t_in, stats, offers)


def _near_bound(run: Run, ctx: PieceContext, t_in: float, stats: RegenStats,
                offers: list | None) -> bool:
    """The fast path: True (the piece kept, recorded) when its predicted time ``t_in`` is
    within the fast-path margin of the straight-line bound, so no refit can gain."""
    from ..fit import fit_run

    poly, feed = run.polyline, float(run.feed_mm_min or 0.0)
    margin = FAST_PATH_MARGIN_CONTEXT if ctx.at_speed else FAST_PATH_MARGIN
    if not (ctx.settings.fast_path and
            t_in <= straight_bound_s(poly, feed, ctx.profile, at_speed=ctx.at_speed) * (1 + margin)):
        return False
    stats.keep("near-bound")
    if stats.log is not None:           # analysis (bench/quality.py): its curve too
        try:
            stats.log.append((poly, fit_run(run, fit_settings(ctx.settings)).spline, poly, feed,
                              run.lines))
        except ReposError:
            pass
    if offers is not None:
        offers.append((None, poly))
    return True


def _split_or_keep(run: Run, ctx: PieceContext, stats: RegenStats, offers: list | None,
                   err: ReposError) -> Iterator[Run]:
    """A piece whose refit failed: split at the sharpest vertex and both halves tried
    (bounded depth), else kept as programmed."""
    from .split import CONTEXT_VERTICES, sub_run
    from .timing import turning_angles

    settings, poly, n = ctx.settings, run.polyline, len(run)
    if ctx.depth < MAX_SPLIT_DEPTH and n >= 2 * settings.min_run_moves:
        al = turning_angles(poly)
        lo, hi = settings.min_run_moves, n - settings.min_run_moves
        k = lo + int(np.argmax(al[lo - 1:hi])) if hi > lo else n // 2
        c, kv = settings.judge == "context", CONTEXT_VERTICES
        halves = ((0, k, ctx.before, poly[k:k + kv + 1] if c else None),
                  (k, n, poly[max(0, k - kv):k + 1] if c else None, ctx.after))
        for a, b, bef, aft in halves:
            yield from regen_piece(sub_run(run, a, b), ctx.half(bef, aft), stats, offers)
        return
    stats.keep("fit-failed")
    stats.failures.append(err.format().splitlines()[0])
    if offers is not None:
        offers.append((None, poly))
    yield run


def _regenerate(run: Run, ctx: PieceContext, fit, t_in: float | None, stats: RegenStats,
                offers: list | None) -> Iterator[Run]:
    """The chain of a fitted piece, its group offer and the guarantee checks."""
    from ..fit import LazyCurve, dump_curve
    from .guarantees import check_run
    from .portfolio import GROUP_ALTERNATIVES, Offer

    settings, profile = ctx.settings, ctx.profile
    feed, poly = float(run.feed_mm_min or 0.0), run.polyline
    alternatives = GROUP_ALTERNATIVES if offers is not None and t_in is not None else ()
    reg = regenerate_curve(fit.spline, settings, feed, profile, end_point=poly[-1], original=poly,
                           t_original_s=None if ctx.in_context else t_in,
                           before=ctx.before, after=ctx.after, alternatives=alternatives)
    min_len = feed / 60.0 * profile.min_block_time_s
    curve = LazyCurve(fit.spline) if settings.keep_curves else None

    def check(out, u):
        return check_run(fit.spline, u, out, fit.params, poly, tol_mm=settings.tolerance_mm,
                         fit_tol_mm=settings.fit_tolerance_mm, min_len_mm=min_len,
                         max_len_mm=settings.max_segment_mm)

    if reg is not None and reg.alts:
        alts = {m: p for m, (p, _u) in reg.alts.items()}

        def accept(mode: str, _alts=reg.alts):
            if mode == "input":
                return run
            out_m, u_m = _alts[mode]
            return run.with_points(out_m[1:], curve=curve, origin=settings.points) \
                if check(out_m, u_m).ok else None

        offers.append((Offer(alts, accept), poly))
    elif offers is not None:
        offers.append((None, poly))
    if reg is None or reg.points is None:
        stats.keep("input-fastest")
        if stats.log is not None:
            stats.log.append((poly, fit.spline, poly, feed, run.lines))
        yield run
        return
    out = np.vstack([poly[:1], reg.points])
    chk = check(out, reg.u)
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
