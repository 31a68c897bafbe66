"""Reader for geomdl JSON curve files (``repost CURVE.json``).

The format is what ``geomdl.exchange.export_json`` writes::

    {"shape": {"type": "curve", "count": 1, "data": [
        {"type": "spline", "degree": 3, "knotvector": [...],
         "control_points": {"points": [[x, y, z], ...], "weights": [...]}}]}}

Each curve becomes one :attr:`Kind.CURVE` block (``block.curve`` is the geomdl
``NURBS.Curve``, ``block.target`` its end point; the tool is taken to be at the
curve's start).  The feed is the curve's ``"feed_mm_min"`` key when present (a
repost extension), else ``ReadSettings.default_feed_mm_min`` (when the reader
settings have it), else none (the regeneration stage then reports RP206).  The
text is parsed with ``json.loads`` only (never evaluated); sizes are bounded.
Errors: RP302 (not a valid NURBS curve file) at the line of the offending key.
"""

from __future__ import annotations

import json
import math
from typing import IO, Iterator

from ..errors import Code, ReposError
from ..model import Block, Kind, Modal, Program, ProgramInfo
from .settings import ReadSettings

MAX_BYTES = 64 * 1024 * 1024
MAX_CTRLPTS = 1_000_000
MAX_DEGREE = 9


def _bounded_int(digits: str) -> int | float:
    """JSON integers: beyond 18 digits a float (absurd values are then refused as
    out of range) instead of ``int()``'s ValueError at 4,300 digits."""
    return int(digits) if len(digits) <= 18 else float(digits)


def _line_of(text: str, key: str, nth: int = 0) -> int:
    pos = -1
    for _ in range(nth + 1):
        pos = text.find(f'"{key}"', pos + 1)
        if pos < 0:
            return 1
    return text.count("\n", 0, pos) + 1


def _err(text: str, file: str, message: str, key: str = "", nth: int = 0, hint: str | None = None):
    line = _line_of(text, key, nth) if key else 1
    lines = text.splitlines()
    src = lines[line - 1] if 0 < line <= len(lines) else None
    return ReposError(Code.INVALID_CURVE_FILE, message, file=file, line=line, col=1,
                      source_line=src, hint=hint)


def _numbers(value, n_expected: int | None, what: str, text: str, file: str, key: str, nth: int,
             max_abs: float) -> list[float]:
    if not isinstance(value, list) or (n_expected is not None and len(value) != n_expected):
        raise _err(text, file,
                   f"{what} must be a list" + (f" of {n_expected} numbers" if n_expected else ""),
                   key, nth)
    out = []
    for v in value:
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) \
                or abs(v) > max_abs:
            raise _err(text, file, f"{what} holds {v!r}, not a finite number within {max_abs:g}",
                       key, nth)
        out.append(float(v))
    return out


def parse_curves(text: str, *, file: str = "<input>", settings: ReadSettings = ReadSettings()):
    """``[(geomdl curve, feed_mm_min or None, line)]`` of a geomdl JSON text."""
    from ..fit.nurbs import make_curve

    if len(text) > MAX_BYTES:
        raise ReposError(Code.INVALID_CURVE_FILE, f"curve file larger than {MAX_BYTES} bytes",
                         file=file)
    try:
        doc = json.loads(text, parse_int=_bounded_int)
    except json.JSONDecodeError as exc:
        lines = text.splitlines()
        src = lines[exc.lineno - 1] if 0 < exc.lineno <= len(lines) else None
        raise ReposError(Code.INVALID_CURVE_FILE, f"not valid JSON: {exc.msg}", file=file,
                         line=exc.lineno,
                         col=exc.colno, source_line=src) from None
    except RecursionError:
        raise ReposError(Code.INVALID_CURVE_FILE,
                         "curve file is nested too deeply (not a geomdl curve file)",
                         file=file, line=1, col=1) from None
    shape = doc.get("shape") if isinstance(doc, dict) else None
    if not isinstance(shape, dict) or shape.get("type") != "curve":
        raise _err(text, file, 'not a geomdl curve file (no "shape" of type "curve")', "shape",
                   hint="write it with geomdl.exchange.export_json")
    data = shape.get("data")
    if not isinstance(data, list) or not data:
        raise _err(text, file, 'curve file has no curves ("data" is empty)', "data")
    out = []
    for i, c in enumerate(data):
        if not isinstance(c, dict):
            raise _err(text, file, f"curve {i + 1} is not an object", "data")
        deg = c.get("degree")
        if isinstance(deg, bool) or not isinstance(deg, int) or not 1 <= deg <= MAX_DEGREE:
            raise _err(text, file, f"curve {i + 1}: degree must be an integer 1..{MAX_DEGREE}",
                       "degree", i)
        cp = c.get("control_points")
        pts_raw = cp.get("points") if isinstance(cp, dict) else None
        if not isinstance(pts_raw, list) or not pts_raw or len(pts_raw) > MAX_CTRLPTS:
            raise _err(text, file,
                       f"curve {i + 1}: control_points.points must be a list of "
                       f"1..{MAX_CTRLPTS} points",
                       "control_points", i)
        dim = len(pts_raw[0]) if isinstance(pts_raw[0], list) else 0
        if dim not in (2, 3):
            raise _err(text, file, f"curve {i + 1}: control points must have 2 or 3 coordinates",
                       "points", i)
        pts = [_numbers(p, dim, "a control point", text, file, "points", i, settings.max_abs_mm)
               for p in pts_raw]
        knots = _numbers(c.get("knotvector"), None, "knotvector", text, file, "knotvector", i, 1e12)
        w = cp.get("weights")
        weights = None
        if w is not None:
            weights = _numbers(w, len(pts), "weights", text, file, "weights", i, 1e12)
            if all(x == 1.0 for x in weights):
                weights = None
        if len(knots) != len(pts) + deg + 1:
            raise _err(text, file, f"curve {i + 1}: the knot vector needs {len(pts) + deg + 1} "
                       f"knots (control points + degree + 1), not {len(knots)}", "knotvector", i)
        if any(b < a for a, b in zip(knots, knots[1:])):
            raise _err(text, file, f"curve {i + 1}: knotvector must not decrease", "knotvector", i)
        if knots[deg] >= knots[-deg - 1]:
            raise _err(text, file, f"curve {i + 1}: empty parameter domain (the knots "
                       f"{knots[deg]:g}..{knots[-deg - 1]:g} are equal)", "knotvector", i)
        try:
            crv = make_curve(deg, knots, pts, weights)
        except ReposError as exc:
            raise _err(text, file, f"curve {i + 1}: {exc.message}", "knotvector", i) from None
        except (ZeroDivisionError, ValueError, ArithmeticError) as exc:
            raise _err(text, file, f"curve {i + 1}: not a valid NURBS curve ({exc})",
                       "knotvector", i) from None
        feed = c.get("feed_mm_min")
        if feed is not None:
            feed = _numbers([feed], 1, "feed_mm_min", text, file, "feed_mm_min", 0,
                            settings.max_feed_mm_min)[0]
            if feed <= 0:
                raise _err(text, file, "feed_mm_min must be > 0", "feed_mm_min")
        else:
            feed = settings.default_feed_mm_min
        out.append((crv, feed, _line_of(text, "degree", i)))
    return out


def read_curve(stream: IO[str], *, file: str = "<input>",
               settings: ReadSettings = ReadSettings()) -> Program:
    """Read a geomdl JSON curve file: one :attr:`Kind.CURVE` block per curve."""
    text = stream.read(MAX_BYTES + 1)
    curves = parse_curves(text, file=file, settings=settings)

    def items() -> Iterator[Block]:
        for crv, feed, line in curves:
            end = crv.evaluate_single(crv.knotvector[-crv.degree - 1])
            end3 = tuple(float(v) for v in (list(end) + [0.0] * 3)[:3])
            yield Block(kind=Kind.CURVE, line=line, text=f"(NURBS curve, degree {crv.degree}, "
                        f"{len(crv.ctrlpts)} control points)",
                        modal=Modal(motion="G1", feed_mm_min=feed), target=end3, curve=crv)

    return Program(ProgramInfo(file=file, format="curve", dialect="curve"), items())
