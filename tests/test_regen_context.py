"""Judging a piece between its neighbouring moves (``RegenSettings.judge``, ``--judge``).

``pieces_of`` gives each piece of a run the run's input vertices around it; the
piece is then judged as the program runs it (``auto_chain(before=, after=)``)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from postproc.errors import ReposError
from postproc.model import Modal, Run
from postproc.regen import RegenSettings
from postproc.regen.split import CONTEXT_VERTICES, pieces_of
from postproc.sim import load_profile


def _run(n_rows: int = 3) -> Run:
    """Smooth rows joined by sharp 90 degree kinks: several pieces."""
    pts = []
    for row in range(n_rows):
        xs = np.linspace(0.0, 40.0, 161)
        xs = xs if row % 2 == 0 else xs[::-1]
        pts += [(x, row * 3.0 + 0.5 * math.sin(x / 5.0), 0.0) for x in xs]
    pts = np.array(pts[1:])
    return Run(start=np.array([0.0, 0.0, 0.0]), points=pts, lines=np.arange(1, len(pts) + 1),
               modal=Modal(feed_mm_min=6000.0), blocks=None)


def test_judge_setting_is_validated():
    with pytest.raises(ReposError) as e:
        RegenSettings(points="corner-aware", judge="sometimes").validate()
    assert e.value.code == 402
    assert RegenSettings().judge == "context"


def test_pieces_carry_their_neighbouring_moves():
    run = _run()
    poly = run.polyline
    prof = load_profile("fanuc-aicc")
    ctx = pieces_of(run, RegenSettings(points="corner-aware", judge="context"), prof)
    alone = pieces_of(run, RegenSettings(points="corner-aware", judge="alone"), prof)
    assert len(ctx) == len(alone) >= 3
    assert all(p.before is None and p.after is None for p in alone)
    assert ctx[0].before is None and ctx[-1].after is None
    a = 0
    for pc, pa in zip(ctx, alone):
        np.testing.assert_array_equal(pc.run.points, pa.run.points)
        b = a + len(pc.run)
        if pc.before is not None:
            np.testing.assert_array_equal(pc.before[-1], pc.run.polyline[0])   # ends at its start
            np.testing.assert_array_equal(pc.before, poly[max(0, a - CONTEXT_VERTICES):a + 1])
        if pc.after is not None:
            np.testing.assert_array_equal(pc.after[0], pc.run.polyline[-1])    # starts at its end
            np.testing.assert_array_equal(pc.after, poly[b:b + CONTEXT_VERTICES + 1])
        a = b
    assert a == len(run)


def _line_run(pts) -> Run:
    pts = np.asarray(pts, float)
    return Run(start=pts[0], points=pts[1:], lines=np.arange(1, len(pts)),
               modal=Modal(feed_mm_min=12000.0), blocks=None)


def test_group_choice_takes_a_faster_alternative_and_checks_it():
    from postproc.regen.objectives.iso_chord import IsoChord
    from postproc.regen.portfolio import GROUP_ALTERNATIVES, Offer, choose

    prof = load_profile("fanuc-aicc")
    # a zig-zag (slow: sharp corners) and the straight line between its ends (fast)
    zig = np.array([[x, 0.3 * (k % 2), 0.0] for k, x in enumerate(np.linspace(0, 30, 31))])
    zig[-1, 1] = 0.0
    straight = np.array([zig[0], zig[-1]])
    own = _line_run(zig)
    accepted = []

    def accept(mode):
        accepted.append(mode)
        return _line_run(straight) if mode == IsoChord() else None

    offer = Offer({m: (straight if m == IsoChord() else zig) for m in GROUP_ALTERNATIVES}, accept)
    out = choose([[own]], [offer], [zig], 12000.0, prof)
    assert accepted == [IsoChord()] and len(out) == 1
    np.testing.assert_array_equal(out[0].polyline, straight)
    # the same offer, but its check fails: the per-piece choice stays
    offer2 = Offer(offer.alts, lambda mode: None)
    out2 = choose([[own]], [offer2], [zig], 12000.0, prof)
    assert out2 == [own]
    # the per-piece choice already the fastest: kept, nothing checked
    fast = _line_run(straight)
    accepted.clear()
    offer3 = Offer({m: zig for m in GROUP_ALTERNATIVES}, accept)
    assert choose([[fast]], [offer3], [zig], 12000.0, prof) == [fast] and not accepted


def test_no_fast_path_refits_every_piece():
    from postproc.regen import RegenStats, process

    prof = load_profile("fanuc-aicc")
    run = _run()
    kept = {}
    for fast in (True, False):
        st = RegenStats()
        list(process([run], RegenSettings(points="corner-aware", fast_path=fast), prof, st))
        kept[fast] = dict(st.kept)
    assert kept[True].get("near-bound", 0) > 0 and "near-bound" not in kept[False], kept


def _kinked_piece() -> Run:
    """Two smooth arcs meeting at a 40 degree kink: no curve within the tolerances
    rounds it, so the refit fails and the piece is split there."""
    t = np.linspace(0.0, 1.0, 41)[1:]
    a = np.c_[20.0 * t, 0.4 * np.sin(math.pi * t), 0.0 * t]
    d = np.array([math.cos(math.radians(40.0)), math.sin(math.radians(40.0)), 0.0])
    b = a[-1] + np.c_[20.0 * t * d[0], 20.0 * t * d[1], 0.3 * np.sin(math.pi * t)]
    pts = np.vstack([a, b])
    return Run(start=np.zeros(3), points=pts, lines=np.arange(1, len(pts) + 1),
               modal=Modal(feed_mm_min=6000.0), blocks=None)


@pytest.mark.parametrize("judge", ["context", "alone"])
def test_halves_of_an_unfittable_piece_are_judged_as_the_program_runs_them(monkeypatch, judge):
    import postproc.regen as regen
    from postproc.regen import RegenStats, piece
    from postproc.regen.objectives import auto
    from postproc.regen.piece import PieceContext, regen_piece

    prof = load_profile("fanuc-aicc")
    run = _kinked_piece()
    poly = run.polyline
    k = 40                                               # the kink: vertex 40
    before = np.array([[-5.0, 0.0, 0.0], [0.0, 0.0, 0.0]]) if judge == "context" else None
    after = np.vstack([poly[-1], poly[-1] + [0.0, 5.0, 0.0]]) if judge == "context" else None
    seen = []
    real = regen.predicted_time_s

    def spy(p, feed, profile, bef=None, aft=None):
        if len(p) > 2:                  # not straight_bound_s's one-block reference
            seen.append((len(p) - 1, bef, aft))
        return real(p, feed, profile, bef, aft)

    monkeypatch.setattr(piece, "predicted_time_s", spy)      # where regen_piece judges
    monkeypatch.setattr(auto, "predicted_time_s", spy)       # and the chain choice
    offers: list = []
    st = RegenStats()
    ctx = PieceContext(RegenSettings(points="corner-aware", judge=judge, fast_path=False), prof,
                       before, after)
    out = list(regen_piece(run, ctx, st, offers=offers))
    assert len(out) == 2 and "fit-failed" not in st.kept and st.runs_refit == 2
    # one (offer, input polyline) per Run yielded, the inputs covering the piece in order
    assert len(offers) == len(out) and all(o is not None for o, _src in offers)
    np.testing.assert_array_equal(np.vstack([offers[0][1], offers[1][1][1:]]), poly)
    for r, (_o, src) in zip(out, offers):
        np.testing.assert_array_equal(r.polyline[[0, -1]], src[[0, -1]])
    # judged: the whole piece, then each half between its neighbours (the other half's
    # input moves included) -- or every one rest to rest
    assert [s[0] for s in seen] == [len(run), k, len(run) - k]
    _, b1, a1 = seen[1]
    _, b2, a2 = seen[2]
    if judge == "context":
        np.testing.assert_array_equal(b1, before)
        np.testing.assert_array_equal(a1, poly[k:k + CONTEXT_VERTICES + 1])
        np.testing.assert_array_equal(b2, poly[k - CONTEXT_VERTICES:k + 1])
        np.testing.assert_array_equal(a2, after)
    else:
        assert all(s[1] is None and s[2] is None for s in seen)
