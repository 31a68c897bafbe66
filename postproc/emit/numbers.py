"""Word-address number formatting: exact, never ``-0.0000``, ``1e-05`` or binary noise.

A value is first *quantized* to an integer count of output resolution steps,
``q = rint(v * 10**d)`` (round half to even of the binary value), and the text
is built from that integer with integer arithmetic only
(``q // 10**d`` "." ``q % 10**d``), so no float is ever printed by ``repr`` or
``%g``.  ``q == 0`` prints without a sign, which is how ``-0.0000`` is avoided.
The array path formats whole ``numpy`` columns at once (integer maths is
vectorised; the final text comes from a per-fraction lookup table).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

#: Largest |value| in output units repost will print (beyond it a number is absurd).
MAX_ABS = 1.0e9


@dataclass(frozen=True)
class NumberFormat:
    """How one address prints.

    ``decimals``: digits after the point; ``point``: always write the decimal
    point (``X80.``); ``trailing_zeros``: keep zeros after the point
    (``X80.0000``); ``leading_zero``: ``0.5`` rather than ``.5``.
    """

    decimals: int = 4
    point: bool = True
    trailing_zeros: bool = False
    leading_zero: bool = True


def quantize(values, decimals: int) -> np.ndarray:
    """Integer steps of ``10**-decimals``: ``rint(v * 10**d)`` as int64."""
    arr = np.asarray(values, dtype=float)
    return np.rint(arr * (10.0 ** decimals)).astype(np.int64)


def quantize_one(value: float, decimals: int) -> int:
    """Scalar :func:`quantize`: Python's ``round`` is also half-to-even on the same
    binary product, so both paths give the same integer."""
    return round(float(value) * _SCALE[decimals])


_SCALE = tuple(10.0 ** d for d in range(10))


@lru_cache(maxsize=32)
def _frac_table(decimals: int, trailing_zeros: bool) -> tuple[str, ...]:
    """Text after the point for each fraction count ``0 .. 10**d - 1``."""
    if decimals == 0:
        return ("",)
    if trailing_zeros:
        return tuple(f"{i:0{decimals}d}" for i in range(10 ** decimals))
    return tuple(f"{i:0{decimals}d}".rstrip("0") for i in range(10 ** decimals))


def _frac(fp: int, decimals: int, trailing_zeros: bool) -> str:
    if decimals <= 5:
        return _frac_table(decimals, trailing_zeros)[fp]
    s = f"{fp:0{decimals}d}"
    return s if trailing_zeros else s.rstrip("0")


def format_scaled(q: int, fmt: NumberFormat) -> str:
    """Text of the quantized value ``q`` (steps of ``10**-fmt.decimals``)."""
    d = fmt.decimals
    sign = "-" if q < 0 else ""
    ip, fp = divmod(abs(q), 10 ** d)
    frac = _frac(fp, d, fmt.trailing_zeros)
    ip_s = "" if (ip == 0 and not fmt.leading_zero and frac) else str(ip)
    if frac:
        return f"{sign}{ip_s}.{frac}"
    return f"{sign}{ip_s}." if fmt.point else f"{sign}{ip_s}"


def format_number(value: float, fmt: NumberFormat) -> str:
    """Text of ``value`` rounded to ``fmt.decimals`` (see module docstring)."""
    v = float(value)
    if not np.isfinite(v) or abs(v) > MAX_ABS:
        raise ValueError(f"value {v!r} cannot be written")
    return format_scaled(quantize_one(v, fmt.decimals), fmt)


def format_scaled_array(q: np.ndarray, fmt: NumberFormat, prefix: str = "") -> list[str]:
    """Vectorised :func:`format_scaled` over an int64 array, each text after ``prefix``."""
    d = fmt.decimals
    scale = 10 ** d
    a = np.abs(q)
    ip = (a // scale).tolist()
    fp = (a % scale).tolist()
    if d <= 5:
        tab = _frac_table(d, fmt.trailing_zeros)
        fr = [tab[f] for f in fp]
    else:
        fr = [_frac(f, d, fmt.trailing_zeros) for f in fp]
    tail = "." if fmt.point else ""
    lz = fmt.leading_zero
    pos, neg = prefix, prefix + "-"
    if not (q < 0).any():                 # common case: no sign to decide per value
        if lz:
            return [f"{pos}{i}.{f}" if f else f"{pos}{i}{tail}" for i, f in zip(ip, fr)]
        return [(f"{pos}{i}.{f}" if i else f"{pos}.{f}") if f else f"{pos}{i}{tail}"
                for i, f in zip(ip, fr)]
    sg = [neg if n else pos for n in (q < 0).tolist()]
    if lz:
        return [f"{s}{i}.{f}" if f else f"{s}{i}{tail}" for s, i, f in zip(sg, ip, fr)]
    return [(f"{s}{i}.{f}" if i else f"{s}.{f}") if f else f"{s}{i}{tail}"
            for s, i, f in zip(sg, ip, fr)]


class TextCache:
    """The texts :func:`format_scaled_array` gives, remembered per quantized value, for
    one ``(fmt, prefix)``: a tool path revisits the same coordinates (raster passes,
    levels), so most values of a run are looked up (a C-level ``map``) instead of
    formatted.  At most ``limit`` values are kept (then it starts afresh: memory stays
    bounded); a column whose values are mostly new is formatted directly, and so are
    the next ``skip`` ones (a path that never repeats, a spiral, costs what it did
    without the cache)."""

    __slots__ = ("fmt", "prefix", "blank", "limit", "texts", "skip")

    def __init__(self, fmt: NumberFormat, prefix: str, blank: int, limit: int = 1 << 15) -> None:
        self.fmt, self.prefix, self.blank, self.limit = fmt, prefix, blank, limit
        self.texts: dict[int, str] = {blank: ""}
        self.skip = 0

    def format(self, q: np.ndarray, written: np.ndarray | None = None) -> list[str]:
        """The text of each value of the int64 array ``q`` (``format_scaled_array(q,
        fmt, prefix)``), ``""`` where the bool array ``written`` is False."""
        if self.skip:
            self.skip -= 1
            return self._direct(q, written)
        values = (q if written is None else np.where(written, q, self.blank)).tolist()
        texts = self.texts
        new = set(values).difference(texts)
        if new:
            if 2 * len(new) > len(values) or len(new) > self.limit:
                self.skip = 8
                return self._direct(q, written)
            if len(texts) + len(new) > self.limit:
                texts.clear()
                texts[self.blank] = ""
            keys = list(new)
            texts.update(zip(keys, format_scaled_array(np.array(keys, dtype=np.int64), self.fmt,
                                                       prefix=self.prefix)))
        return list(map(texts.__getitem__, values))

    def _direct(self, q: np.ndarray, written: np.ndarray | None) -> list[str]:
        if written is None:
            return format_scaled_array(q, self.fmt, prefix=self.prefix)
        out = [""] * len(q)
        idx = np.flatnonzero(written)
        for i, t in zip(idx.tolist(), format_scaled_array(q[idx], self.fmt, prefix=self.prefix)):
            out[i] = t
        return out


def format_int(value: float) -> str:
    """Integer address text (``T1``, ``H01`` style padding is the dialect's)."""
    return str(int(round(float(value))))
