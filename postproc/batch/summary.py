"""The end-of-run table of a batch (and its totals).

Columns: file, lines in / out, runs refit, points in / out, max deviation
(mm), predicted time before / after (s), saving (1 - after / before, %),
status.  Figures a post step did not report print as ``-``.  Totals sum the
counts and times over the files that succeeded (or were skipped as up to
date); max deviation is the maximum.
"""

from __future__ import annotations

from typing import Iterable, TextIO

from .outcome import FAILED, INTERRUPTED, OK, SKIPPED, FileOutcome

COLUMNS = ("file", "lines in", "lines out", "runs refit", "points in", "points out",
           "max dev mm", "time before s", "time after s", "saving", "status")

_SUMMED = ("lines_in", "lines_out", "runs_refit", "points_in", "points_out",
           "time_before_s", "time_after_s")


def totals(outcomes: Iterable[FileOutcome]) -> dict[str, object]:
    """Counts by status and summed figures (the report's ``totals``)."""
    outs = list(outcomes)
    t: dict[str, object] = {"files": len(outs)}
    for st in (OK, FAILED, SKIPPED, INTERRUPTED):
        t[st] = sum(1 for o in outs if o.status == st)
    good = [o for o in outs if o.status in (OK, SKIPPED)]
    for k in _SUMMED:
        vals = [o.stats.get(k) for o in good if o.stats.get(k) is not None]
        t[k] = (round(sum(vals), 6) if isinstance(sum(vals), float) else sum(vals)) if vals else None
    devs = [o.stats.get("max_deviation_mm") for o in good
            if o.stats.get("max_deviation_mm") is not None]
    t["max_deviation_mm"] = max(devs) if devs else None
    a, b = t["time_before_s"], t["time_after_s"]
    both = [o for o in good if o.stats.get("time_before_s") is not None
            and o.stats.get("time_after_s") is not None]
    if both:
        a = sum(o.stats["time_before_s"] for o in both)
        b = sum(o.stats["time_after_s"] for o in both)
    t["saving_fraction"] = round((a - b) / a, 6) if both and a and a > 0 else None
    return t


def _num(v, fmt: str) -> str:
    return "-" if v is None else format(v, fmt)


def _row(name: str, s: dict, saving, status: str) -> list[str]:
    return [name, _num(s.get("lines_in"), ","), _num(s.get("lines_out"), ","),
            _num(s.get("runs_refit"), ","), _num(s.get("points_in"), ","),
            _num(s.get("points_out"), ","), _num(s.get("max_deviation_mm"), ".4f"),
            _num(s.get("time_before_s"), ".2f"), _num(s.get("time_after_s"), ".2f"),
            "-" if saving is None else _percent(saving), status]


def _percent(fraction: float) -> str:
    """``12.3%``; a saving that rounds to zero is ``0.0%``, never ``-0.0%``."""
    v = round(fraction * 100, 1)
    return f"{v + 0.0 if v else 0.0:.1f}%"


def format_table(outcomes: Iterable[FileOutcome], *, elapsed_s: float | None = None,
                 max_name: int = 48) -> str:
    """The summary table as text (fixed-width columns, numbers right-aligned)."""
    outs = list(outcomes)
    rows = []
    for o in outs:
        name = o.rel if len(o.rel) <= max_name else "..." + o.rel[-(max_name - 3):]
        status = o.status if not o.error else f"{o.status} {o.error['code']}"
        rows.append(_row(name, o.stats, o.saving, status))
    t = totals(outs)
    parts = [f"{t[OK]} ok"]
    for st in (SKIPPED, FAILED, INTERRUPTED):
        if t[st]:
            parts.append(f"{t[st]} {st}")
    rows.append(_row(f"total ({len(outs)} files)", t, t["saving_fraction"], ", ".join(parts)))
    widths = [max(len(COLUMNS[c]), *(len(r[c]) for r in rows)) for c in range(len(COLUMNS))]

    def fmt(r: list[str]) -> str:
        cells = [r[0].ljust(widths[0])]
        cells += [r[c].rjust(widths[c]) for c in range(1, len(COLUMNS) - 1)]
        cells.append(r[-1])
        return "  ".join(cells).rstrip()

    lines = [fmt(list(COLUMNS)), "  ".join("-" * w for w in widths)]
    lines += [fmt(r) for r in rows[:-1]]
    lines.append("  ".join("-" * w for w in widths))
    lines.append(fmt(rows[-1]))
    if elapsed_s is not None:
        lines.append(f"elapsed {elapsed_s:.1f} s")
    return "\n".join(lines)


def print_table(outcomes: Iterable[FileOutcome], stream: TextIO, *,
                elapsed_s: float | None = None) -> None:
    """The summary table: :func:`format_table` text when ``stream`` is not a terminal
    (logs, pipes); on a terminal a rich table that fits its width (long file names
    fold, numbers stay right-aligned)."""
    outs = list(outcomes)
    if not getattr(stream, "isatty", lambda: False)():
        print(format_table(outs, elapsed_s=elapsed_s), file=stream)
        return
    import shutil

    from rich.console import Console
    from rich.table import Table

    width = shutil.get_terminal_size((100, 20)).columns
    t = totals(outs)
    parts = [f"{t[OK]} ok"] + [f"{t[st]} {st}" for st in (SKIPPED, FAILED, INTERRUPTED) if t[st]]
    foot = _row(f"total ({len(outs)} files)", t, t["saving_fraction"], ", ".join(parts))
    rows = [(_row(o.rel, o.stats, o.saving, o.status if not o.error else
                  f"{o.status} {o.error['code']}"), o.status) for o in outs]
    need = _widths([r for r, _ in rows] + [foot])
    shown = _fit_columns(need, width)
    table = Table(show_footer=True, header_style="bold", footer_style="bold", pad_edge=False,
                  box=None)
    rest = sum(need[c] + 2 for c in shown[1:])
    file_w = max(12, min(need[0], width - rest - 2))
    for c in shown:
        right = 0 < c < len(COLUMNS) - 1
        table.add_column(COLUMNS[c], footer=foot[c], justify="right" if right else "left",
                         overflow="fold", width=file_w if c == 0 else need[c])
    for r, st in rows:
        table.add_row(*(r[c] for c in shown), style="red" if st == FAILED else None)
    console = Console(file=stream, force_terminal=True, highlight=False,
                      width=shutil.get_terminal_size((100, 20)).columns)
    console.print(table)
    if len(shown) < len(COLUMNS):
        console.print("(" + ", ".join(COLUMNS[c] for c in range(len(COLUMNS)) if c not in shown)
                      + " left out to fit the terminal; --report FILE has every column)")
    if elapsed_s is not None:
        console.print(f"elapsed {elapsed_s:.1f} s")


#: columns left out first when the terminal is too narrow
_DROP_ORDER = ("lines in", "lines out", "points in", "points out", "runs refit", "time before s")


def _widths(rows: list[list[str]]) -> list[int]:
    """Widest cell per column (headers may wrap at spaces; cells never do)."""
    return [max(max(len(r[c]) for r in rows), max(len(w) for w in COLUMNS[c].split()))
            for c in range(len(COLUMNS))]


def _fit_columns(need: list[int], width: int) -> list[int]:
    """Indexes of the columns to show so that the table fits ``width`` characters
    (a file column of at least 12, every other column its widest cell, 2 spaces of
    padding each)."""
    shown = list(range(len(COLUMNS)))
    drop = [COLUMNS.index(n) for n in _DROP_ORDER]
    while drop and min(need[0], 12) + 2 + sum(need[c] + 2 for c in shown[1:]) > width:
        shown.remove(drop.pop(0))
    return shown
