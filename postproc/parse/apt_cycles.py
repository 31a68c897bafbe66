"""APT ``CYCLE/`` statements as the model's canned cycles (G73, G81-G89).

The reader turns each ``GOTO/`` inside ``CYCLE/...`` .. ``CYCLE/OFF`` into the same
cycle block the G-code reader produces for a G81-G89 block: ``Cycle(code, params,
retract_mode)`` with ``R`` and ``Z`` absolute mm, ``Q`` mm, ``P`` seconds, and the
block target at the hole XY and the Z where the tool ends (``R`` for G99, the
initial level ``max(z0, R)`` for G98).  Meaning of the words (ISO 4343 keyword
form, as NX and SolidWorks CAM write it; docs/input-apt.md has the evidence):

* the ``GOTO/`` point is the top of the hole; ``FEDTO,d``: depth below it
  (``Z = top - d``); ``RAPTO,c``: rapid-to clearance (``R = top + c``);
  ``RTRCTO,c`` / ``RTRCTO,AUTO``: return to ``top + c`` / to the initial level
  (G98), absent: return to R (G99); ``STEP,q`` (NX) or ``1STPECK,q1,SUBPECK,q2``
  (SolidWorks ``DEEP2``): peck depth; ``DWELL,s``: dwell at the bottom in seconds;
  ``MMPM|IPM|MMPR|IPR,f``: the cycle feed (else the modal ``FEDRAT/``);
* CATIA's positional form ``CYCLE/DRILL,depth,clearance`` (the ISO 4343:1978
  fixed-position order: depth, then the clearance of R above the point);
* cycle type -> G code: :data:`APT_GCODES`; a dwell turns DRILL into G82 and BORE
  into G89; a peck cycle without a step pecks the whole stroke once
  (``Q = R - Z``, a warning).

Cycle types not in the table are returned as ``None`` (the reader keeps them in
APT form for a dialect's ``apt_cycles`` mapping).
"""

from __future__ import annotations

from dataclasses import dataclass

from ..model import MM_PER_INCH, Cycle

#: APT cycle type (with its first modifier) -> G code, without and with a dwell
APT_GCODES: dict[str, tuple[str, str]] = {
    "DRILL": ("G81", "G82"), "FACE": ("G82", "G82"), "DRILL,DEEP": ("G83", "G83"),
    "DEEP": ("G83", "G83"), "DEEP2": ("G83", "G83"), "DRILL,BRKCHP": ("G73", "G73"),
    "BRKCHP": ("G73", "G73"), "TAP": ("G84", "G84"), "BORE": ("G85", "G89"),
    "REAM": ("G85", "G89")}
PECK_CYCLES = ("G73", "G83")
_LENGTHS = ("FEDTO", "RAPTO", "RTRCTO", "STEP", "1STPECK", "SUBPECK")
_FEEDS = {"MMPM": (1.0, "per_min"), "IPM": (MM_PER_INCH, "per_min"),
          "MMPR": (1.0, "per_rev"), "IPR": (MM_PER_INCH, "per_rev")}


class CycleError(Exception):
    """A CYCLE/ statement the translation cannot use; ``index`` = argument."""

    def __init__(self, index: int, message: str, hint: str | None = None, code: int = 207):
        super().__init__(message)
        self.index, self.message, self.hint, self.code = index, message, hint, code


@dataclass(frozen=True)
class CycleSpec:
    """One ``CYCLE/`` statement, lengths in mm (converted with the units active
    when it was read), distances along the tool axis from the hole top."""

    gcode: str
    depth_mm: float
    clearance_mm: float
    retract_mm: float | None          # RTRCTO distance; None: G99 (to R)
    retract_auto: bool                # RTRCTO,AUTO: G98 to the initial level
    pecks_mm: tuple[float, ...]
    dwell_s: float | None
    feed: tuple[float, str] | None    # (mm/min or mm/rev, feed mode) given in the statement
    name: str

    @property
    def retract_mode(self) -> str:
        return "G98" if self.retract_auto or self.retract_mm is not None else "G99"


def parse_cycle(args: tuple, scale: float, limit_mm: float = 1.0e6) -> CycleSpec | None:
    """The :class:`CycleSpec` of ``CYCLE/`` arguments, ``None`` for a type the
    table does not know.  Lengths beyond ``limit_mm`` are refused (code 105).
    Raises :class:`CycleError`."""
    words: list[str] = []
    i = 0
    while i < len(args) and isinstance(args[i], str) and args[i] not in _LENGTHS \
            and args[i] not in _FEEDS and args[i] not in ("DWELL", "RTRCTO"):
        words.append(args[i])
        i += 1
    name = ",".join(words)
    key = ",".join(words[:2]) if ",".join(words[:2]) in APT_GCODES else words[0] if words else ""
    if key not in APT_GCODES:
        return None
    if len(words) > (2 if key.count(",") else 1):
        raise CycleError(len(words) - 1, f"unknown CYCLE/{key} modifier {words[-1]}")
    kv, positional = _pairs(args, i)
    if positional and kv:
        raise CycleError(positional[0][0], "CYCLE/ mixes positional values and keywords",
                         "write FEDTO,d,RAPTO,c or the positional depth,clearance form")
    if positional:
        if len(positional) != 2:
            raise CycleError(positional[-1][0], f"positional CYCLE/{name} takes 2 values "
                             f"(depth, clearance), got {len(positional)}",
                             "use the keyword form FEDTO,d,RAPTO,c[,MMPM,f]")
        kv = {"FEDTO": positional[0], "RAPTO": positional[1]}
    if "FEDTO" not in kv:
        raise CycleError(len(args) - 1, f"CYCLE/{name} has no depth (FEDTO)")

    def length(k: str, default: float | None = None) -> float | None:
        if k not in kv:
            return default
        idx, v = kv[k]
        if isinstance(v, str):
            raise CycleError(idx, f"{k} needs a number")
        if k in ("STEP", "1STPECK", "SUBPECK") and not v > 0:
            raise CycleError(idx, f"{k} must be positive, got {v:g}")
        if not abs(v * scale) <= limit_mm:
            raise CycleError(idx, f"{k} {v:g} is beyond the limit of {limit_mm:g} mm", code=105)
        return float(v) * scale

    retract_auto = False
    retract = None
    if "RTRCTO" in kv:
        idx, v = kv["RTRCTO"]
        if v == "AUTO":
            retract_auto = True
        else:
            retract = length("RTRCTO")
    pecks = tuple(p for p in (length("STEP"), length("1STPECK"),
                              length("SUBPECK")) if p is not None)
    dwell = None
    if "DWELL" in kv:
        idx, v = kv["DWELL"]
        if isinstance(v, str) or not 0 <= v <= 1e5:
            raise CycleError(idx, "DWELL needs a time in seconds (0..100000)",
                             "DWELL,REV (revolutions) is not supported")
        dwell = float(v) if v > 0 else None
    feed = None
    for k, (f, mode) in _FEEDS.items():
        if k in kv:
            idx, v = kv[k]
            if isinstance(v, str) or not v > 0:
                raise CycleError(idx, f"cycle feed {k} must be a positive number")
            feed = (float(v) * f, mode)
    unknown = [k for k in kv if k not in _LENGTHS and k not in _FEEDS and k != "DWELL"]
    if unknown:
        raise CycleError(kv[unknown[0]][0] - 1, f"CYCLE/ word {unknown[0]} has no known meaning",
                         "known: FEDTO, RAPTO, RTRCTO, STEP, 1STPECK, SUBPECK, DWELL, MMPM, IPM, "
                         "MMPR, IPR")
    gcode = APT_GCODES[key][1 if dwell is not None else 0]
    return CycleSpec(gcode=gcode, depth_mm=length("FEDTO"), clearance_mm=length("RAPTO", 0.0),
                     retract_mm=retract, retract_auto=retract_auto, pecks_mm=pecks,
                     dwell_s=dwell, feed=feed, name=name)


def _pairs(args: tuple, i: int):
    """``({WORD: (index, value)}, [(index, number)])`` from argument ``i`` on."""
    kv: dict[str, tuple[int, object]] = {}
    positional: list[tuple[int, float]] = []
    while i < len(args):
        a = args[i]
        if isinstance(a, str):
            if i + 1 >= len(args):
                raise CycleError(i, f"CYCLE/ word {a} needs a value")
            if a in kv:
                raise CycleError(i, f"CYCLE/ word {a} given twice")
            kv[a] = (i + 1, args[i + 1])
            i += 2
        else:
            positional.append((i, float(a)))
            i += 1
    return kv, positional


def hole_cycle(spec: CycleSpec, top_z: float, z0: float, warn) -> tuple[Cycle, float, float | None]:
    """``(cycle, z after the hole, retract plane or None)`` for a hole whose top is at
    ``top_z``, the tool at ``z0`` before it (nan when unknown).  ``warn(text)`` gets
    the notes of a peck written differently from the CL.  Raises :class:`CycleError`
    (index -1) when R is not above Z."""
    r = top_z + spec.clearance_mm
    z = top_z - spec.depth_mm
    if not r > z:
        raise CycleError(-1, f"cycle R plane {r:g} is not above its bottom Z {z:g}",
                         "RAPTO must be above -FEDTO")
    params: list[tuple[str, float]] = [("R", r), ("Z", z)]
    if spec.gcode in PECK_CYCLES:
        if spec.pecks_mm:
            q = min(spec.pecks_mm)
            if len(set(spec.pecks_mm)) > 1:
                warn(f"variable peck {'/'.join(f'{v:g}' for v in spec.pecks_mm)} mm written as "
                     f"constant Q{q:g}")
        else:
            q = r - z
            warn(f"CYCLE/{spec.name} without STEP: one peck of the whole stroke (Q{q:g} = R - Z)")
        params.append(("Q", q))
    if spec.dwell_s is not None:
        params.append(("P", spec.dwell_s))
    plane = None
    if spec.retract_mm is not None:
        plane = top_z + spec.retract_mm
        if plane < r:
            raise CycleError(-1, f"cycle retract plane {plane:g} (RTRCTO) is below its R plane "
                                 f"{r:g} (RAPTO)")
    if spec.retract_mode == "G99":
        after = r
    elif plane is not None:
        after = plane                 # the reader moved the tool there first (RTRCTO)
    else:
        after = max(z0, r) if z0 == z0 else z0      # RTRCTO,AUTO: the initial level
    return Cycle(spec.gcode, tuple(params), spec.retract_mode), after, plane
