"""Verifier blind spots left from the hostile pass (issue 15/18 follow-up); each crafted
output here was accepted by the post's own verification before.

(a) Smoothing / blending blocks the input did not have and the post did not declare:
    with ``--smoothing`` every smoothing event was left out on both sides, so an extra
    ``G05.1 Q0`` in a cut, a second ``G5.1 Q1`` or a ``G8 P1`` passed; the post's blend
    block (``G64 P``) was accepted anywhere, even after the last move.
(b) The path distance compares sets: deleting a repeated pass (several identical
    blocks at once) or adding one left the set, and the verdict, unchanged.

The post's own output (declared smoothing, capture, blend) must still verify; the whole
corpus and the goldens do (tests/test_corpus_post.py, tests/test_golden.py).
"""

from __future__ import annotations

import pytest

from mutation import Checker, Source
from postproc.errors import ReposError
from postproc.parse import read_program
from postproc.pipeline import read_posted
from postproc.verify import verify_programs

#: the start of both programs: a tool, the spindle, down into the first cut
START = """\
G21 G90 G17
T1 M6
S10000 M3
G0 X0 Y0 Z5
G1 Z-1 F300
G1 X10 F1200
"""

#: two tools, each cutting (smoothing on and off around each)
PROG = START + """\
G1 X10 Y10
G1 X0 Y10
G1 X0 Y0
G0 Z5
T2 M6
S8000 M3
G0 X20 Y0
G1 Z-1 F300
G1 X30 F1200
G0 Z5
M5
M30
"""

#: a zigzag with repeated passes over the same line, then a contour run twice (a spring
#: pass): the same feed path as a set whichever passes are dropped
ZIG = START + """\
G1 X0
G1 X10
G1 X0
G1 X10
G1 X0
G1 Y5
G1 X5
G1 Y0
G1 X0
G1 Y5
G1 X5
G1 Y0
G1 X0
G0 Z5
M5
M30
"""


@pytest.fixture(scope="module")
def posted(tmp_path_factory):
    made = {}

    def get(name, dialect, text, points="original", **emit):
        key = (name, dialect, points, tuple(sorted(emit.items())))
        if key not in made:
            made[key] = Checker(Source(name, dialect, text, emit=emit, points=points),
                                tmp_path_factory.mktemp(name))
        return made[key]
    return get


def _verdict(chk: Checker, text: str):
    """``None`` when the post's own verification accepts ``text`` as its output, else
    ``(what failed, line in the input, line in the output)``."""
    path = chk.tmp / "crafted.nc"
    path.write_text(text, encoding="ascii", newline="")
    try:
        rep = verify_programs(read_program(chk.inp, chk.settings.read),
                              read_posted(path, chk.dialect, chk.capture), chk.vs)
    except ReposError as err:
        assert err.code == 701 and err.file == str(path)
        return err.message, 0, err.line
    if rep.ok:
        return None
    fail = rep.failures()[0]
    return f"{fail.name}: {fail.detail}", *fail.lines


def _insert(text: str, at: str, block: str, nth: int = 0) -> tuple[str, int]:
    """``text`` with ``block`` inserted before the ``nth`` line containing ``at``, and the
    inserted line's number."""
    lines = text.splitlines()
    i = [k for k, line in enumerate(lines) if at in line][nth]
    return "\n".join(lines[:i] + [block] + lines[i:]) + "\n", i + 1


SMOOTHING = [("fanuc", {"smoothing": True}), ("gnc62", {"smoothing": True, "capture": "A3 D576 C2"})]


@pytest.mark.parametrize("dialect,emit", SMOOTHING, ids=["fanuc", "gnc62"])
def test_the_posts_own_smoothing_blocks_verify(posted, dialect, emit):
    chk = posted("prog", dialect, PROG, **emit)
    assert chk.output.count("G05.1 Q1") == 2 and chk.output.count("G05.1 Q0") == 2
    assert _verdict(chk, chk.output) is None


@pytest.mark.parametrize("dialect,emit", SMOOTHING, ids=["fanuc", "gnc62"])
@pytest.mark.parametrize("block,at,nth", [
    ("G05.1 Q0", "Y10.", 0),          # smoothing switched off in the middle of a cut
    ("G5.1 Q1", "Y10.", 0),           # a second "on" where it is on
    ("G05.1 Q1", "M30", 0),           # on again after the post's last "off"
    ("G05.1 Q1", "T2", 0),            # on before a tool change
    ("G05.1 Q0", "G00 Z5.", 0),       # a second "off" (the post's comes later)
])
def test_an_injected_declared_smoothing_block_is_refused_where_it_stands(posted, dialect,
                                                                         emit, block, at, nth):
    chk = posted("prog", dialect, PROG, **emit)
    text, line = _insert(chk.output, at, block, nth)
    got = _verdict(chk, text)
    assert got is not None, f"{block} before {at!r} accepted"
    assert "smoothing" in got[0]
    assert line <= got[2] <= line + 2, got       # at the injected block or just after it


@pytest.mark.parametrize("dialect,emit", SMOOTHING + [("fanuc", {})],
                         ids=["fanuc-smoothing", "gnc62-smoothing", "fanuc"])
@pytest.mark.parametrize("block", ["G8 P1", "G5 P10000", "G64 P0.5", "G61"])
def test_an_injected_other_smoothing_or_blending_block_is_a_difference(posted, dialect, emit,
                                                                       block):
    chk = posted("prog", dialect, PROG, **emit)
    text, line = _insert(chk.output, "Y10.", block)
    got = _verdict(chk, text)
    assert got is not None and got[0].startswith("events"), got
    assert got[2] == line


@pytest.mark.parametrize("dialect,emit", SMOOTHING, ids=["fanuc", "gnc62"])
@pytest.mark.parametrize("which", ["G05.1 Q1", "G05.1 Q0"])
def test_a_dropped_declared_smoothing_block_is_refused(posted, dialect, emit, which):
    chk = posted("prog", dialect, PROG, **emit)
    lines = chk.output.splitlines()
    i = lines.index(which)
    got = _verdict(chk, "\n".join(lines[:i] + lines[i + 1:]) + "\n")
    assert got is not None and "smoothing" in got[0] and got[2] > 0, got


def test_the_blend_block_must_stand_before_the_first_move(posted):
    chk = posted("prog", "linuxcnc", PROG, points="corner-aware")
    lines = chk.output.splitlines()
    assert lines[0].startswith("G64 P")
    assert _verdict(chk, chk.output) is None
    moved = lines[1:-1] + [lines[0], lines[-1]]        # the blend only before the end code
    got = _verdict(chk, "\n".join(moved) + "\n")
    assert got is not None and got[0].startswith("events") and "before the first move" in got[0]
    assert got[2] == len(moved) - 1


@pytest.mark.parametrize("dialect,points", [("linuxcnc", "original"), ("fanuc", "original"),
                                            ("linuxcnc", "corner-aware")])
@pytest.mark.parametrize("drop", [
    ("X0.", 0, 2),                   # one back-and-forth pass of the zigzag (2 blocks)
    ("X0.", 0, 4),                   # two of them at once
    ("Y5.", 1, 4),                   # the spring pass of the contour (4 blocks)
])
def test_a_deleted_repeated_pass_is_refused(posted, dialect, points, drop):
    chk = posted("zig", dialect, ZIG, points=points)
    assert _verdict(chk, chk.output) is None
    lines = chk.output.splitlines()
    at, nth, n = drop               # n blocks from after the nth block starting with `at`
    i = [k for k, line in enumerate(lines) if line.startswith(at)][nth] + (nth == 0)
    got = _verdict(chk, "\n".join(lines[:i] + lines[i + n:]) + "\n")
    assert got is not None, f"dropping {lines[i:i + n]} accepted"
    assert got[0].startswith("path: the feed paths differ in length"), got
    assert got[1] > 0 and got[2] > 0


def test_an_added_repeated_pass_is_refused(posted):
    chk = posted("zig", "linuxcnc", ZIG)
    lines = chk.output.splitlines()
    i = lines.index("Y5.")
    got = _verdict(chk, "\n".join(lines[:i] + lines[i - 2:i] + lines[i:]) + "\n")
    assert got is not None and "differ in length" in got[0], got


def test_a_repeated_zero_length_move_is_still_harmless(posted):
    """The length check adds no false alarm for what changes nothing: a move to where
    the tool already is."""
    chk = posted("zig", "linuxcnc", ZIG)
    lines = chk.output.splitlines()
    i = lines.index("Y5.")
    assert _verdict(chk, "\n".join(lines[:i + 1] + [lines[i]] + lines[i + 1:]) + "\n") is None
