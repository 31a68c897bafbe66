"""The tool-path model: one representation for every reader and every writer.

A program is an ordered stream of *items*.  An item is either

* a :class:`Block` -- one source block (G-code line or APT/CL statement) with its
  motion (if any), the non-motion :class:`Event` s it carries, in order, and the
  :class:`Modal` state after it; or
* a :class:`Run` -- a maximal sequence of consecutive pure linear feed moves
  (no events, same feed / plane / tool / tool vector, cutter compensation off)
  packed into numpy arrays.  Runs are what the refit and regeneration stages
  work on; everything else passes through untouched.

Conventions (every reader must produce them, every writer may rely on them):

* Coordinates are absolute, in **mm**, in the program frame (work offset active,
  APT ``MSYS`` applied).  Inch input is converted on reading; ``Modal.units``
  records what the source used so a writer can restore it.
* A coordinate the program has not set yet is ``nan`` (the machine position at
  program start is unknown; repost never guesses it).  :func:`fill_unknown`
  resolves it for consumers that need numbers (the motion model).
* Feeds are mm/min (``feed_mm_min``); inverse-time / per-rev feeds are kept on the
  modal state (``feed_mode``) and such moves never form runs.
* Every block keeps its 1-based source ``line`` and its original ``text``, so
  nothing is lost and errors can point at the source.  The file name lives once
  on :class:`ProgramInfo`.

The stream is a plain iterator so a 10-million-line program is processed in
memory bounded by its longest run.
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from itertools import repeat
from enum import Enum
from typing import Any, Iterable, Iterator, Union

import numpy as np

NAN = float("nan")
MM_PER_INCH = 25.4


class Kind(str, Enum):
    """What a block does to the tool (the ``kind`` key of ``repost parse``)."""

    RAPID = "rapid"    # G0 / APT RAPID + GOTO
    FEED = "feed"      # G1 / APT GOTO
    ARC = "arc"        # G2/G3 / APT CIRCLE (+ helix when the out-of-plane axis moves)
    DWELL = "dwell"    # G4 / APT DELAY
    CYCLE = "cycle"    # canned cycle block (G73, G81-G89 / APT CYCLE); never refit
    CURVE = "curve"    # a NURBS curve move (APT NURBS/KNOT/CNTRL, curve files)
    OTHER = "other"    # no motion: only events (comments, tool, spindle, ...)

    def __str__(self) -> str:  # pragma: no cover - trivial
        return self.value


class Plane(str, Enum):
    XY = "XY"   # G17, arcs about Z
    ZX = "ZX"   # G18, arcs about Y
    YZ = "YZ"   # G19, arcs about X

    def __str__(self) -> str:  # pragma: no cover - trivial
        return self.value


#: Axis index triple (first, second, normal) of each plane, for arc maths.
PLANE_AXES: dict[Plane, tuple[int, int, int]] = {
    Plane.XY: (0, 1, 2),
    Plane.ZX: (2, 0, 1),
    Plane.YZ: (1, 2, 0),
}


@dataclass(frozen=True, slots=True)
class Modal:
    """Modal state that matters downstream, *after* the block it is attached to.

    Readers intern it: consecutive blocks share one object until something
    changes, so it costs nothing per block.
    """

    units: str = "mm"                 # source units: "mm" (G21) | "inch" (G20)
    absolute: bool = True             # G90 (True) / G91 (False) as written in the source
    plane: Plane = Plane.XY
    motion: str = ""                  # active modal motion code: "G0" "G1" "G2" "G3" "G81".. or ""
    feed_mm_min: float | None = None  # active feed rate (F), mm/min when feed_mode == "per_min"
    feed_mode: str = "per_min"        # "per_min" (G94) | "per_rev" (G95) | "inverse_time" (G93)
    tool: int | None = None           # tool in the spindle (after M6 / LOADTL)
    next_tool: int | None = None      # preselected tool (T without M6 / SELECT)
    spindle: str = "off"              # "cw" (M3) | "ccw" (M4) | "off" (M5)
    spindle_rpm: float | None = None
    coolant: str = "off"              # "off" | "flood" | "mist" | "through" | "air" | ...
    cutter_comp: str = "off"          # "off" (G40) | "left" (G41) | "right" (G42)
    cutter_comp_d: int | None = None  # D register
    length_offset: int | None = None  # H register while G43 active; None after G49
    work_offset: str = "G54"          # G54..G59.3 / G54.1 Pn
    tool_vector: tuple[float, float, float] | None = None  # 5-axis CL: modal (i, j, k)
    smoothing: bool = False           # controller smoothing mode on (G05.1 Q1, G5.1 ..)
    cycle_return: str = "G98"         # canned-cycle return plane mode (G98 / G99)


@dataclass(frozen=True, slots=True)
class Event:
    """One non-motion action of a block, in source order.

    ``kind`` is one of: ``comment`` (text), ``program_number`` (value, text=name),
    ``tool_change`` (value = tool), ``tool_select`` (value = tool),
    ``spindle`` (code cw|ccw|off, value = rpm or None), ``coolant`` (code),
    ``units`` (code mm|inch), ``distance`` (code absolute|incremental),
    ``plane`` (code XY|ZX|YZ), ``feed_mode`` (code), ``cutter_comp``
    (code off|left|right, value = D), ``length_offset`` (code on|off, value = H when on),
    ``work_offset`` (code), ``smoothing`` (code on|off, text = source words),
    ``stop`` (code M0|M1), ``program_end`` (code M2|M30), ``cycle_off`` (G80),
    ``block_delete`` (the ``/`` prefix; applies to the whole block),
    ``param`` (text = assignment as written), ``gcode`` / ``mcode`` (code, text:
    any other G or M word kept verbatim), ``opaque`` (text: a post word or
    statement with no G-code meaning, kept verbatim).
    """

    kind: str
    code: str = ""
    value: float | int | None = None
    text: str = ""


@dataclass(frozen=True, slots=True)
class Arc:
    """Circular or helical interpolation data (absolute centre, mm).

    The start point is the previous block's target.  A helix is an arc whose
    target differs from its start along the plane normal.  ``turns`` > 1 adds
    full revolutions (RS274NGC ``P`` word).
    """

    center: tuple[float, float, float]
    clockwise: bool
    plane: Plane = Plane.XY
    turns: int = 1
    radius_mm: float = NAN


@dataclass(frozen=True, slots=True)
class Cycle:
    """A canned cycle (G73/G81-G89, APT CYCLE/...).  Kept as written, never refit."""

    code: str                         # "G81" ...; an APT cycle type outside the reader's table
                                      # keeps its APT name ("NAME,FLAG") for apt_cycles
    params: tuple[tuple[str, float], ...] = ()   # (address, value) in mm where lengths,
    #                                              G-code P (dwell) in seconds
    retract_mode: str = "G98"


@dataclass(frozen=True, slots=True)
class Block:
    """One source block.

    ``target`` is where the tool is *after* the block (absolute, mm) for motion
    kinds and ``None`` for :attr:`Kind.OTHER`; axes not known are ``nan``.
    ``machine_move`` marks moves in machine coordinates or via a reference point
    ("G28", "G30", "G53"); for those ``via`` is the programmed intermediate
    point and ``target`` the end position where it is known (``nan`` where not).
    For a canned cycle ``target`` is the position after the cycle (hole XY, Z at
    the return plane) and ``cycle`` holds its parameters.
    """

    kind: Kind
    line: int
    text: str
    modal: Modal
    target: tuple[float, float, float] | None = None
    events: tuple[Event, ...] = ()
    arc: Arc | None = None
    cycle: Cycle | None = None
    dwell_s: float | None = None
    tool_vector: tuple[float, float, float] | None = None
    rotary: tuple[tuple[str, float], ...] = ()    # ("A", deg), ("B", deg), ("C", deg)
    machine_move: str | None = None
    via: tuple[float, float, float] | None = None
    curve: Any = None                 # geomdl curve for Kind.CURVE (built in postproc.fit)
    block_delete: bool = False

    @property
    def is_motion(self) -> bool:
        return self.kind is not Kind.OTHER

    @property
    def feed_mm_min(self) -> float | None:
        return self.modal.feed_mm_min

    def as_dict(self) -> dict[str, Any]:
        """The ``repost parse --format jsonl`` record of this block (docs/input.md)."""
        d: dict[str, Any] = {"kind": self.kind.value, "line": self.line}
        if self.target is not None:
            d["x"], d["y"], d["z"] = (_json_num(v) for v in self.target)
        d["feed_mm_min"] = self.modal.feed_mm_min
        if self.arc is not None:
            d["arc"] = {
                "center": [_json_num(v) for v in self.arc.center],
                "clockwise": self.arc.clockwise,
                "plane": self.arc.plane.value,
                "turns": self.arc.turns,
                "radius_mm": _json_num(self.arc.radius_mm),
            }
        if self.cycle is not None:
            d["cycle"] = {"code": self.cycle.code, "params": dict(self.cycle.params)}
        if self.dwell_s is not None:
            d["dwell_s"] = self.dwell_s
        if self.tool_vector is not None:
            d["tool_vector"] = list(self.tool_vector)
        if self.rotary:
            d["rotary"] = dict(self.rotary)
        if self.machine_move:
            d["machine_move"] = self.machine_move
            if self.via is not None:
                d["via"] = [_json_num(v) for v in self.via]
        if self.events:
            d["events"] = [_event_dict(e) for e in self.events]
        m = self.modal
        d["modal"] = {
            "units": m.units, "absolute": m.absolute, "plane": m.plane.value,
            "tool": m.tool, "spindle": m.spindle, "spindle_rpm": m.spindle_rpm,
            "coolant": m.coolant, "cutter_comp": m.cutter_comp,
            "length_offset": m.length_offset, "work_offset": m.work_offset,
            "feed_mode": m.feed_mode,
        }
        d["text"] = self.text
        return d


_BLOCK_FIELDS = ("kind", "line", "text", "modal", "target", "events", "arc", "cycle", "dwell_s",
                 "tool_vector", "rotary", "machine_move", "via", "curve", "block_delete")


class PlainBlock(Block):
    """A :class:`Block` whose optional fields (``events`` ... ``block_delete``) are
    their defaults, held once on the class: only the five slots ``kind``, ``line``,
    ``text``, ``modal`` and ``target`` are set per instance, which makes the
    readers' hot path about twice as fast to build (``postproc.parse.gcode``).

    It *is* a Block (``isinstance``), compares and hashes equal to the Block with
    the same fields, and ``dataclasses.replace``, ``copy`` and pickling give a plain
    :class:`Block`.  Built by ``object.__new__`` plus the slot setters only; calling
    ``PlainBlock(...)`` returns a ``Block``.
    """

    __slots__ = ()
    events = ()
    arc = None
    cycle = None
    dwell_s = None
    tool_vector = None
    rotary = ()
    machine_move = None
    via = None
    curve = None
    block_delete = False

    def __new__(cls, *args, **kwargs):   # replace() and copy() come here: give a Block
        return Block(*args, **kwargs)

    def _fields(self) -> tuple:
        return tuple(getattr(self, f) for f in _BLOCK_FIELDS)

    def __reduce__(self):
        return (Block, self._fields())

    def __eq__(self, other):
        if isinstance(other, Block):
            return self._fields() == tuple(getattr(other, f) for f in _BLOCK_FIELDS)
        return NotImplemented

    __hash__ = Block.__hash__

    def __repr__(self) -> str:
        return "Block" + Block.__repr__(self)[len(type(self).__qualname__):]


assert Block.__slots__ == _BLOCK_FIELDS, "Block changed: update _BLOCK_FIELDS"

#: the slot setters of Block, in field order (``build_plain``, the G-code reader)
BLOCK_SETTERS = tuple(Block.__dict__[f].__set__ for f in _BLOCK_FIELDS)
_new = object.__new__


def build_plain(kind: Kind, modal: Modal, lines: list, texts: list, targets: list) -> list[Block]:
    """:class:`PlainBlock` s ``(kind, line, text, modal, target)``, one per entry of the
    three lists.

    The frozen dataclass ``__init__`` sets each of the 15 fields through
    ``object.__setattr__``; here only the five slots of a PlainBlock are set, each
    setter mapped over the whole list at C speed (about seven times faster).  Equal
    to the constructor's blocks (tests/test_gcode_reader.py)."""
    k = len(lines)
    if not k:
        return []
    blocks = list(map(_new, repeat(PlainBlock, k)))
    s_kind, s_line, s_text, s_modal, s_target = BLOCK_SETTERS[:5]
    deque(map(s_kind, blocks, repeat(kind, k)), 0)       # deque(it, 0): run at C speed
    deque(map(s_line, blocks, lines), 0)
    deque(map(s_text, blocks, texts), 0)
    deque(map(s_modal, blocks, repeat(modal, k)), 0)
    deque(map(s_target, blocks, targets), 0)
    return blocks


class PlainBlocks(Sequence):
    """Consecutive blocks held as columns: the ``kind`` and ``modal`` they share and
    lists of their ``lines``, ``texts`` and ``targets``; every block is the
    :class:`PlainBlock` of those five fields, except those in ``given``
    (``{index: Block}``, kept as they were).

    The G-code reader yields its hot-path blocks in such batches (the parts of an
    :class:`ItemStream`) and :func:`postproc.runs.group_runs` keeps a run's source
    blocks in one (``Run.blocks``): a block object is built only when it is asked
    for (index, slice, iteration), so a pass-through post builds almost none.  A
    slice is a ``PlainBlocks``; equality is element-wise with a tuple or list."""

    __slots__ = ("kind", "modal", "lines", "texts", "targets", "given")

    def __init__(self, kind: Kind, modal: Modal, lines: list, texts: list, targets: list,
                 given: dict | None = None) -> None:
        self.kind, self.modal = kind, modal
        self.lines, self.texts, self.targets = lines, texts, targets
        self.given = given or {}

    def __len__(self) -> int:
        return len(self.lines)

    def __iter__(self) -> Iterator[Block]:
        blocks = build_plain(self.kind, self.modal, self.lines, self.texts, self.targets)
        for i, b in self.given.items():
            blocks[i] = b
        return iter(blocks)

    def __getitem__(self, i):
        if isinstance(i, slice):
            lo, hi, step = i.indices(len(self.lines))
            if step != 1:
                return tuple(self)[i]
            hi = max(lo, hi)
            given = {j - lo: b for j, b in self.given.items() if lo <= j < hi}
            return PlainBlocks(self.kind, self.modal, self.lines[lo:hi], self.texts[lo:hi],
                               self.targets[lo:hi], given)
        n = len(self.lines)
        if i < 0:
            i += n
        if not 0 <= i < n:
            raise IndexError("PlainBlocks index out of range")
        b = self.given.get(i)
        if b is None:
            b = build_plain(self.kind, self.modal, self.lines[i:i + 1], self.texts[i:i + 1],
                            self.targets[i:i + 1])[0]
        return b

    def __eq__(self, other) -> bool:
        if isinstance(other, (PlainBlocks, tuple, list)):
            return len(self) == len(other) and tuple(self) == tuple(other)
        return NotImplemented

    __hash__ = None  # type: ignore[assignment]

    def __repr__(self) -> str:
        return f"PlainBlocks({len(self)} x {self.kind.value}, lines {self.lines[:1]}..)"


class ItemStream:
    """A one-shot item iterator over *parts*: items, or :class:`PlainBlocks` batches of
    blocks.  Iterating gives the items (batches unpacked, in order); a consumer that
    takes batches whole (:func:`postproc.runs.group_runs`) asks for :meth:`parts`
    before iterating."""

    __slots__ = ("_parts", "_flat")

    def __init__(self, parts: Iterable) -> None:
        self._parts = iter(parts)
        self._flat: Iterator[Item] | None = None

    def parts(self) -> Iterator:
        """The parts not yet taken (only items once iteration has started)."""
        return self._parts if self._flat is None else self._flat

    def __iter__(self) -> Iterator[Item]:
        if self._flat is None:
            self._flat = _unpack(self._parts)
        return self._flat

    def __next__(self) -> Item:
        return next(iter(self))


def _unpack(parts: Iterable) -> Iterator[Item]:
    for p in parts:
        if type(p) is PlainBlocks:
            yield from p
        else:
            yield p


def _json_num(v: float) -> float | None:
    return None if v is None or (isinstance(v, float) and math.isnan(v)) else round(float(v), 6)


def _event_dict(e: Event) -> dict[str, Any]:
    d: dict[str, Any] = {"kind": e.kind}
    if e.code:
        d["code"] = e.code
    if e.value is not None:
        d["value"] = e.value
    if e.text:
        d["text"] = e.text
    return d


@dataclass(frozen=True, slots=True)
class Run:
    """Consecutive pure linear feed moves packed into arrays.

    ``start`` is the position before the first move; ``points[i]`` is the
    target of move ``i`` (shape ``(n, 3)``, mm, absolute).  ``lines[i]`` is its
    source line.  ``modal`` is shared by every move of the run (same feed,
    plane, tool, tool vector; cutter compensation off).  ``blocks`` keeps the
    source blocks for pass-through and error reporting (``None`` when a stage
    replaced the points, e.g. after regeneration).
    """

    start: np.ndarray
    points: np.ndarray
    lines: np.ndarray
    modal: Modal
    blocks: "Sequence[Block] | None" = None   # a PlainBlocks (group_runs) or a tuple
    curve: Any = None                 # the fitted geomdl curve, once refit
    origin: str = "original"          # "original" | "iso-chord" | "corner-aware" | ...

    def __len__(self) -> int:
        return int(self.points.shape[0])

    @property
    def feed_mm_min(self) -> float | None:
        return self.modal.feed_mm_min

    @property
    def polyline(self) -> np.ndarray:
        """``(n + 1, 3)`` array: start followed by every target."""
        return np.vstack([self.start[None, :], self.points])

    def with_points(self, points: np.ndarray, *, curve: Any = None, origin: str) -> "Run":
        """A run with regenerated points (source blocks dropped, first line kept)."""
        first = int(self.lines[0]) if len(self.lines) else 0
        return replace(self, points=np.ascontiguousarray(points, dtype=float),
                       lines=np.full(points.shape[0], first, dtype=np.int64),
                       blocks=None, curve=curve, origin=origin)


Item = Union[Block, Run]


@dataclass(frozen=True)
class ProgramInfo:
    """Facts about a whole program, known after its first lines are read."""

    file: str = "<input>"
    format: str = "gcode"             # "gcode" | "apt" | "curve"
    dialect: str = "rs274"            # the input dialect used for reading
    program_number: int | None = None
    program_name: str | None = None
    end_code: str | None = None       # "M2" | "M30" | None (filled by readers when known)


@dataclass
class Program:
    """A read program: its info and its item stream.

    ``items`` may be a one-shot iterator (streaming).  Call :meth:`materialize`
    to hold every item in memory (small programs, tests).
    """

    info: ProgramInfo
    items: Iterable[Item] = field(default_factory=list)
    #: notes a streaming reader adds while it reads (e.g. an APT peck written as
    #: constant); complete once ``items`` is exhausted
    warnings: list[str] = field(default_factory=list)

    def __iter__(self) -> Iterator[Item]:
        return iter(self.items)

    def materialize(self) -> "Program":
        if not isinstance(self.items, list):
            self.items = list(self.items)
        return self

    def blocks(self) -> Iterator[Block]:
        """Every source block in order, runs unpacked (requires run.blocks)."""
        for it in self.items:
            if isinstance(it, Run):
                if it.blocks is None:
                    raise ValueError("run has regenerated points and no source blocks")
                yield from it.blocks
            else:
                yield it


def mm(value: float, units: str) -> float:
    """Convert a source length to mm."""
    return value * MM_PER_INCH if units == "inch" else value


def fill_unknown(points: np.ndarray) -> np.ndarray:
    """Replace leading ``nan`` coordinates of an ``(n, 3)`` position array by the
    first known value of that axis (0 where an axis is never set).

    Used by consumers that need numbers (the motion model); the start of a
    program otherwise stays unknown, as it is on a real machine.
    """
    out = np.array(points, dtype=float, copy=True)
    for j in range(out.shape[1]):
        col = out[:, j]
        known = np.flatnonzero(~np.isnan(col))
        if known.size == 0:
            col[:] = 0.0
            continue
        col[: known[0]] = col[known[0]]
        # later gaps (after machine moves) hold the previous known value
        mask = np.isnan(col)
        if mask.any():
            idx = np.where(~mask, np.arange(col.size), 0)
            np.maximum.accumulate(idx, out=idx)
            col[:] = col[idx]
    return out
