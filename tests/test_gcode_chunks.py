"""The chunked reader (``postproc.parse.gcode``: text read in ``CHUNK_CHARS``
pieces, split into lines and ``FAST`` groups by one ``LINE.findall``) gives the
same blocks and the same located errors as the grammar reading every line
(``strict_lark=True``), whatever the line ends and wherever the chunk
boundaries fall; and ``PlainBlock`` (the hot path's block) behaves as a Block."""

from __future__ import annotations

import copy
import dataclasses
import io
import pickle

import pytest
from hypothesis import given, settings, strategies as st

from postproc.errors import ReposError
from postproc.model import Block, Kind, Modal, PlainBlock
from postproc.parse import ReadSettings, gcode
from postproc.parse.gcode import read_gcode, read_gcode_text

LINES = ["G21 G90 G17", "G0 X0 Y0 Z5", "G1 Z-1 F300", "X1.5 Y2", "G1 X2 Y3 Z-1.25",
         "Y4", "Z.5", "X-3.", "(comment)", "G1X1Y2Z3F200", "", "   ", "N10 G1 X7", "G2 X0 Y10 R5",
         "G0 Z10", "M3 S1000", "; tail", "/G1 X9", "x1 y2 z3", "G91", "G90", "G20", "G21",
         "G1 X1 Y1 Z1 F0", "#1=2", "G1 X[#1*2]", "G4 P0.5", "M30"]


def _model(text: str, *, strict: bool, chunk: int | None = None, monkeypatch=None, **kw):
    if chunk is not None:
        monkeypatch.setattr(gcode, "CHUNK_CHARS", chunk)
        monkeypatch.setattr(gcode, "HEAD_CHARS", chunk)   # else a short text is all head
    s = ReadSettings(strict_lark=strict, input_dialect="rs274", **kw)
    try:
        return [repr(b) for b in read_gcode(io.StringIO(text, newline=""), file="f.nc",
                                            settings=s).items]
    except ReposError as e:
        return ("error", e.code, e.line, e.col)


@settings(max_examples=60, deadline=None)
@given(st.lists(st.sampled_from(LINES), min_size=1, max_size=40),
       st.lists(st.sampled_from(["\n", "\r\n", "\r"]), min_size=1, max_size=40),
       st.integers(min_value=1, max_value=64), st.booleans())
def test_chunked_equals_grammar(lines, ends, chunk, final_newline):
    text = "".join(ln + ends[k % len(ends)] for k, ln in enumerate(lines))
    if not final_newline:
        text = text.rstrip("\r\n")
    with pytest.MonkeyPatch.context() as mp:
        got = _model(text, strict=False, chunk=chunk, monkeypatch=mp)
    assert got == _model(text, strict=True)


@pytest.mark.parametrize("end", ["\n", "\r\n", "\r"])
@pytest.mark.parametrize("chunk", [5, 64, 1 << 15])
def test_line_ends_and_chunk_sizes(end, chunk, monkeypatch):
    body = ["G21 G90", "G0 X0 Y0 Z5", "G1 Z-1 F300"] + [f"G1 X{k * 0.1:.3f} Y{k * 0.05:.3f}"
                                                    for k in range(300)] + ["(end)", "M30"]
    text = end.join(body) + end
    got = _model(text, strict=False, chunk=chunk, monkeypatch=monkeypatch)
    assert isinstance(got, list) and len(got) == len(body)
    blocks = list(read_gcode_text(text, settings=ReadSettings(input_dialect="rs274")).items)
    assert [b.line for b in blocks] == list(range(1, len(body) + 1))
    assert blocks[102].target == pytest.approx((9.9, 4.95, -1.0), abs=1e-12)
    assert got == _model(text, strict=True)


def test_long_line_inside_a_hot_run_is_located(monkeypatch):
    monkeypatch.setattr(gcode, "CHUNK_CHARS", 64)
    lines = ["G1 X0 Y0 Z0 F100"] + [f"X{k}" for k in range(1, 50)]
    lines[30] = "X1" + " " * 60
    text = "\n".join(lines) + "\n"
    s = ReadSettings(max_line_length=40, input_dialect="rs274")
    prog = read_gcode_text(text, settings=s)
    seen = []
    with pytest.raises(ReposError) as e:
        for b in prog.items:
            seen.append(b.line)
    assert (e.value.code, e.value.line, e.value.col) == (106, 31, 41)
    assert seen == list(range(1, 31))   # every block before the bad line came out


def test_nul_after_the_head_is_located(monkeypatch):
    monkeypatch.setattr(gcode, "HEAD_CHARS", 16)
    monkeypatch.setattr(gcode, "CHUNK_CHARS", 32)
    text = "".join(f"G1 X{k} Y0 F100\n" for k in range(40)) + "G1 X\x002\n"
    with pytest.raises(ReposError) as e:
        list(read_gcode_text(text, settings=ReadSettings(input_dialect="rs274")).items)
    assert (e.value.code, e.value.line, e.value.col) == (100, 41, 5)


def test_hot_path_builds_plain_blocks_equal_to_the_constructor():
    text = "G21 G90\nG1 X0 Y0 Z0 F100\n" + "".join(f"X{k}.5 Y{k}\n" for k in range(600))
    blocks = list(read_gcode_text(text, settings=ReadSettings(input_dialect="rs274")).items)
    plain = [b for b in blocks if type(b) is PlainBlock]
    assert len(plain) >= 599
    for b in plain[::97]:
        ref = Block(b.kind, b.line, b.text, b.modal, b.target)
        assert b == ref and ref == b and hash(b) == hash(ref) and repr(b) == repr(ref)


def _plain(kind, line, text, modal, target):
    b = object.__new__(PlainBlock)
    for name, value in zip(("kind", "line", "text", "modal", "target"),
                           (kind, line, text, modal, target)):
        Block.__dict__[name].__set__(b, value)
    return b


def test_plain_block_is_a_block():
    b = _plain(Kind.FEED, 7, "X1", Modal(), (1.0, 2.0, 3.0))
    ref = Block(Kind.FEED, 7, "X1", Modal(), (1.0, 2.0, 3.0))
    assert isinstance(b, Block)
    assert b == ref and not b != ref and hash(b) == hash(ref)
    assert b != Block(Kind.FEED, 8, "X1", Modal(), (1.0, 2.0, 3.0))
    assert (b.events, b.arc, b.cycle, b.rotary, b.block_delete) == ((), None, None, (), False)
    assert b.as_dict() == ref.as_dict() and dataclasses.asdict(b) == dataclasses.asdict(ref)
    r = dataclasses.replace(b, events=ref.events, line=9)
    assert type(r) is Block and r.line == 9 and r.text == "X1"
    for other in (copy.copy(b), copy.deepcopy(b), pickle.loads(pickle.dumps(b))):
        assert type(other) is Block and other == ref
    with pytest.raises(dataclasses.FrozenInstanceError):
        b.line = 3
    with pytest.raises((dataclasses.FrozenInstanceError, AttributeError)):
        b.events = ("x",)
    assert b.events == ()


@pytest.mark.parametrize("text", ["G1 X1 Y2 Z3 F100\r\nX2\r\n", "G1 X1 F100\rX2\rX3\r\nX4\r\n",
                                  "G1 X1 F100\r\r\nX2", "G1 X1 F100\n\rX2\r"])
def test_crlf_is_never_split_between_chunks(text, monkeypatch):
    got = _model(text, strict=False, chunk=1, monkeypatch=monkeypatch)
    assert got == _model(text, strict=True)
    assert len(got) == len(io.StringIO(text, newline="").readlines())


def test_text_without_line_end_is_refused_with_bounded_memory(monkeypatch):
    """A crafted 'line' of megabytes is cut at max_line_length + 2 and refused (RP106),
    never read whole."""
    monkeypatch.setattr(gcode, "CHUNK_CHARS", 1024)
    monkeypatch.setattr(gcode, "HEAD_CHARS", 1024)
    reads = []

    class Endless(io.StringIO):
        def read(self, n=-1):
            reads.append(n)
            assert len(reads) < 100, "read far beyond the line limit"
            return "X" * n

        def readline(self, *a):
            return "X" * 1024

    s = ReadSettings(max_line_length=5000, input_dialect="rs274")
    with pytest.raises(ReposError) as e:
        list(read_gcode(Endless(), file="f.nc", settings=s).items)
    assert (e.value.code, e.value.line, e.value.col) == (106, 1, 5001)
