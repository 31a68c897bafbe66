"""``emit.numbers.TextCache`` (the writer's run path, issue 16) gives exactly the texts of
``format_scaled_array``, ``""`` where a word is not written, in every mode: filling,
starting afresh at its limit, and formatting directly a column of mostly new values."""

from __future__ import annotations

import numpy as np
import pytest

from postproc.emit.numbers import NumberFormat, TextCache, format_scaled_array

BLANK = np.iinfo(np.int64).min


def _expected(q, fmt, written):
    texts = format_scaled_array(q, fmt, prefix=" X")
    return [t if w else "" for t, w in zip(texts, written)]


@pytest.mark.parametrize("fmt", [NumberFormat(3), NumberFormat(4, trailing_zeros=True),
                                 NumberFormat(3, leading_zero=False), NumberFormat(0, point=False)])
def test_texts_equal_the_direct_formatting_in_every_mode(fmt):
    rng = np.random.default_rng(7)
    cache = TextCache(fmt, " X", BLANK, limit=300)
    windows = [(-50, 50)] * 3 + [(100 * k, 100 * k + 100) for k in range(6)]   # fills, resets
    windows += [(-10**9, 10**9)] + [(-50, 50)] * 10      # never repeating: direct, then skips
    modes = []
    for k, (lo, hi) in enumerate(windows):
        q = rng.integers(lo, hi, size=350, dtype=np.int64)
        written = rng.random(q.size) < 0.7 if k % 2 else np.ones(q.size, dtype=bool)
        before, skip = set(cache.texts), cache.skip
        got = cache.format(q, None if k % 2 == 0 else written)
        assert got == _expected(q, fmt, written)
        assert len(cache.texts) <= 300
        modes.append("direct" if skip or cache.skip else
                     "reset" if not before <= set(cache.texts) else "cached")
    assert modes[:3] == ["cached"] * 3 and "reset" in modes[3:9]
    assert modes[9:18] == ["direct"] * 9 and modes[18:] == ["cached"] * 2
