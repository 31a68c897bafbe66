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
        return _line_run(straight) if mode == "iso-chord" else None

    offer = Offer({m: (straight if m == "iso-chord" else zig) for m in GROUP_ALTERNATIVES}, accept)
    out = choose([[own]], [offer], [zig], 12000.0, prof)
    assert accepted == ["iso-chord"] and len(out) == 1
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
