"""The pass-through hot path by batches (issue 16): the G-code reader yields its hot-path
blocks as :class:`~postproc.model.PlainBlocks` columns (a whole chunk at once when every
line of it is hot, ``gcode._hot_chunk``), ``group_runs`` takes them whole and keeps a run's
source blocks as columns.  Everything must equal the block-by-block reading: the
grammar's (``strict_lark``), and ``group_runs`` over the unpacked items."""

from __future__ import annotations

import io
import pickle

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from postproc.errors import ReposError
from postproc.model import ItemStream, Kind, PlainBlock, PlainBlocks, Run
from postproc.parse import ReadSettings, gcode
from postproc.parse.gcode import read_gcode
from postproc.runs import group_runs

#: lines a hot chunk may hold, and lines that must send the chunk to the line-by-line path
HOT = ["X1.5 Y2", "Y4", "Z.5", "X-3.", "G1 X2 Y3 Z-1.25", "G01 X0.25", "N10 X7 Y7", "Y+3 Z-0"]
COLD = ["G0 X1", "G1", "X1 F200", "X2000000", "N20", "", "(c)", "G2 X0 Y10 R5", "x1 y2",
        "G1 X 1", "M3 S1000", "G91", "G90"]


def _read(text: str, *, strict: bool = False, chunk: int | None = None, mp=None):
    if chunk is not None:
        mp.setattr(gcode, "CHUNK_CHARS", chunk)
        mp.setattr(gcode, "HEAD_CHARS", chunk)
    s = ReadSettings(strict_lark=strict, input_dialect="rs274")
    return read_gcode(io.StringIO(text, newline=""), file="f.nc", settings=s)


def _blocks(text, **kw):
    try:
        return [repr(b) for b in _read(text, **kw).items]
    except ReposError as e:
        return ("error", e.code, e.line, e.col)


def _runs(items) -> list:
    out = []
    for it in group_runs(items):
        if isinstance(it, Run):
            out.append(("run", it.start.tolist(), it.points.tolist(), it.lines.tolist(),
                        [repr(b) for b in it.blocks]))
        else:
            out.append(repr(it))
    return out


PROLOGUE = "G21 G90 G17\nG0 X0 Y0 Z5\nG1 Z-1 F300\n"


@settings(max_examples=80, deadline=None)
@given(st.lists(st.sampled_from(HOT + COLD), min_size=1, max_size=60),
       st.integers(min_value=8, max_value=400))
def test_batches_equal_the_grammar_and_the_unbatched_grouping(lines, chunk):
    text = PROLOGUE + "".join(ln + "\n" for ln in lines)
    with pytest.MonkeyPatch.context() as mp:
        got = _blocks(text, chunk=chunk, mp=mp)
        assert got == _blocks(text, strict=True)
        if isinstance(got, list):
            batched = _runs(_read(text, chunk=chunk, mp=mp).items)   # parts: batches whole
            unbatched = _runs(iter(list(_read(text, chunk=chunk, mp=mp).items)))
            assert batched == unbatched


def test_a_chunk_of_hot_lines_is_one_batch_and_no_block_is_built(monkeypatch):
    body = "".join(f"X{k * 0.01:.3f} Y{k * 0.02:.3f}\n" for k in range(2000))
    prog = _read(PROLOGUE + body)
    assert isinstance(prog.items, ItemStream)
    parts = list(prog.items.parts())
    batches = [p for p in parts if isinstance(p, PlainBlocks)]
    assert sum(len(b) for b in batches) == 2000
    assert len(batches) < 2000 // 100            # whole chunks, not line by line
    runs = [it for it in group_runs(iter(parts)) if isinstance(it, Run)]
    assert len(runs) == 1 and isinstance(runs[0].blocks, PlainBlocks)
    assert len(runs[0]) == 2001 and runs[0].blocks.given == {}   # "G1 Z-1 F300" + 2000


@pytest.mark.parametrize("chunk", [48, 1 << 14])
def test_out_of_range_value_in_a_hot_chunk_is_the_located_error(chunk, monkeypatch):
    body = "".join(f"X{k}.5\n" for k in range(50)) + "X2000000\n" + "X1\n" * 10
    err = _blocks(PROLOGUE + body, chunk=chunk, mp=monkeypatch)
    assert err == _blocks(PROLOGUE + body, strict=True)
    assert err[0] == "error" and err[2] == 3 + 51


def test_chunks_after_an_all_hot_chunk_are_read_whole(monkeypatch):
    """After a chunk of hot lines the next is tried whole (``_hot_chunk``): axis words
    missing on some lines carry the position, G0 and G1 modes, N numbers."""
    calls = []
    real = gcode._hot_chunk

    def spy(cur, chunk):
        got = real(cur, chunk)
        calls.append(got is not None)
        return got

    monkeypatch.setattr(gcode, "_hot_chunk", spy)
    rows = [f"X{k * 0.5:.3f} Z-{k % 7}" if k % 3 else f"N{k} Y{k}.25" for k in range(400)]
    text = PROLOGUE + "\n".join(rows) + "\nG0 Z5\n" + "\n".join(
        f"G0 X{k} Y-{k}" for k in range(300)) + "\nM30\n"
    got = _blocks(text, chunk=256, mp=monkeypatch)
    assert got == _blocks(text, strict=True)
    assert calls.count(True) >= 10 and False in calls


def test_plain_blocks_sequence():
    m = _read(PROLOGUE).materialize().items[-1].modal
    pb = PlainBlocks(Kind.FEED, m, [4, 5, 6], ["X1", "X2", "X3"],
                     [(1.0, 0.0, -1.0), (2.0, 0.0, -1.0), (3.0, 0.0, -1.0)])
    assert len(pb) == 3 and pb[0].line == 4 and pb[-1].text == "X3"
    assert type(pb[1]) is PlainBlock and pb[1].target == (2.0, 0.0, -1.0) and pb[1].modal is m
    assert pb[1:] == tuple(pb)[1:] and isinstance(pb[1:], PlainBlocks)
    with pytest.raises(IndexError):
        pb[3]
    other = PlainBlock.__new__(PlainBlock, kind=Kind.FEED, line=5, text="X2", modal=m,
                               target=(2.0, 0.0, -1.0))
    given = PlainBlocks(pb.kind, m, pb.lines, pb.texts, pb.targets, {1: other})
    assert given[1] is other and list(given) == list(pb) and given[1:][0] is other
    back = pickle.loads(pickle.dumps(pb))
    assert back == pb and list(back) == list(pb)


def test_run_blocks_slice_like_a_tuple():
    body = "".join(f"X{k * 0.5:.3f}\n" for k in range(20))
    (run,) = [it for it in group_runs(_read(PROLOGUE + body).items) if isinstance(it, Run)]
    tup = tuple(run.blocks)
    assert run.blocks[3:7] == tup[3:7] and run.blocks[::2] == tup[::2]
    assert [b.line for b in run.blocks] == run.lines.tolist()
    assert np.array_equal(np.array([b.target for b in run.blocks]), run.points)
