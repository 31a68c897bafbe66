"""Regeneration of one group of consecutive pieces of a run (:func:`regen_pieces`).

Groups are made by :func:`postproc.regen.portfolio.batches`; each is independent,
so a worker process can take any of them (``--jobs``, :mod:`.parallel`), and the
content-addressed cache (:mod:`.cache`) stores whole groups.
"""

from __future__ import annotations

from .chains import resolve_objective
from .piece import PieceContext, regen_piece
from .portfolio import choose
from .split import Piece
from .stats import RegenStats


def regen_pieces(pieces: list[Piece], settings, profile, stats=None) -> list:
    """The items of ``pieces`` (consecutive pieces of one run) in order: "fit" pieces
    refit and regenerated (``postproc.regen.piece.regen_piece``), the others as they are;
    with objective auto, the group choice of :mod:`postproc.regen.portfolio` over them.
    Groups are independent, so a worker process can take any of them (``--jobs``)."""
    stats = stats if stats is not None else RegenStats()
    group = settings.points == "corner-aware" and resolve_objective(settings).judged
    items: list[list] = []
    offers: list = []
    inputs: list = []
    for pc in pieces:
        stats.pieces += 1
        if pc.action != "fit":
            stats.keep(pc.reason)
            items.append([pc.run])
            offers.append(None)
            inputs.append(pc.run.polyline)
            continue
        ctx = PieceContext(settings, profile, pc.before, pc.after)
        if not group:
            items.append(list(regen_piece(pc.run, ctx, stats)))
            continue
        got: list = []                  # (offer, input polyline) per Run yielded
        runs = list(regen_piece(pc.run, ctx, stats, offers=got))
        assert len(got) == len(runs)
        for r, (o, src) in zip(runs, got):
            items.append([r])
            offers.append(o)
            inputs.append(src)
    if not group or not any(o is not None for o in offers):
        return [r for its in items for r in its]
    feed = float(pieces[0].run.feed_mm_min or 0.0)
    return choose(items, offers, inputs, feed, profile)
