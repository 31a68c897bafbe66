"""The one TOML loader of repost: settings files, dialect configs, machine profiles.

:func:`read_toml` reads a file (at most :data:`MAX_BYTES`, UTF-8) and parses it
with ``tomllib``; a file that cannot be read or is not TOML is a located RP604.
``tomllib`` gives positions only for syntax errors, so :func:`key_positions`
finds the line and column of every table header and key in the text itself, in
one pass over the lines (linear in the file size, whatever the nesting);
:meth:`TomlDoc.error` then locates any later complaint about a key as
``file:line:col: RPnnn message`` with the offending line.
"""

from __future__ import annotations

import re
import tomllib
from dataclasses import dataclass
from typing import Any, Sequence

from .errors import Code, ReposError

#: a settings file larger than this is refused (RP604)
MAX_BYTES = 4 * 1024 * 1024

_BARE = r"[A-Za-z0-9_-]+"
_KEYPART = rf'(?:{_BARE}|"(?:[^"\\]|\\.)*"|\'[^\']*\')'
_KEY_RE = re.compile(rf"\s*({_KEYPART}(?:\s*\.\s*{_KEYPART})*)\s*=")
_TABLE_RE = re.compile(rf"\s*(\[\[?)\s*({_KEYPART}(?:\s*\.\s*{_KEYPART})*)\s*\]\]?")
_PART_RE = re.compile(_KEYPART)
_INLINE_KEY_RE = re.compile(rf"({_KEYPART})\s*=")
_TOML_POS = re.compile(r"\s*\(at line (\d+), column (\d+)\)")


def _split_key(k: str) -> tuple[str, ...]:
    return tuple(p[1:-1] if p[:1] in "\"'" else p for p in _PART_RE.findall(k))


def key_positions(text: str) -> dict[tuple[str, ...], tuple[int, int]]:
    """``{key path: (line, col)}`` (1-based) of every table header and key.

    A light scanner, not a parser (the text is valid TOML already): it skips
    the inside of multi-line strings and arrays and reads keys of inline
    tables on the line of their parent.
    """
    pos: dict[tuple[str, ...], tuple[int, int]] = {}
    table: tuple[str, ...] = ()
    in_string: str | None = None
    depth = 0
    for n, line in enumerate(text.splitlines(), 1):
        if in_string:
            if in_string in line:
                in_string = None
            continue
        if depth > 0:
            depth += line.count("[") - line.count("]")
            continue
        m = _TABLE_RE.match(line)
        if m and not _KEY_RE.match(line):
            table = _split_key(m.group(2))
            pos.setdefault(table, (n, m.start(2) + 1))
            continue
        m = _KEY_RE.match(line)
        if not m:
            continue
        keyp = table + _split_key(m.group(1))
        pos.setdefault(keyp, (n, m.start(1) + 1))
        rest = line[m.end():]
        for q in ('"""', "'''"):
            if rest.count(q) == 1:
                in_string = q
        stripped = rest.split("#", 1)[0] if '"' not in rest and "'" not in rest else rest
        if stripped.strip().startswith("["):
            depth = stripped.count("[") - stripped.count("]")
        brace = rest.find("{")
        if brace >= 0:            # inline table: its keys sit on this line
            for im in _INLINE_KEY_RE.finditer(rest[brace:]):
                pos.setdefault(keyp + _split_key(im.group(1)), (n, m.end() + brace + im.start(1) + 1))
    return pos


@dataclass
class TomlDoc:
    """A parsed TOML file: its data and where each key is.

    ``prefix``: the key path of the part in use (``("tool", "repost")`` inside
    ``pyproject.toml``); key paths given to :meth:`where` are below it.
    """

    path: str
    data: dict[str, Any]
    lines: list[str]
    positions: dict[tuple[str, ...], tuple[int, int]]
    prefix: tuple[str, ...] = ()

    def where(self, keypath: Sequence[str]) -> tuple[int, int]:
        """``(line, col)`` of ``keypath`` (else of its nearest enclosing table; (0, 0))."""
        full = self.prefix + tuple(keypath)
        while full:
            if full in self.positions:
                return self.positions[full]
            full = full[:-1]
        return (0, 0)

    def source(self, keypath: Sequence[str]) -> str:
        """``FILE:line`` of ``keypath`` (for ``repost config``)."""
        line, _ = self.where(keypath)
        return f"{self.path}:{line}" if line else self.path

    def error(self, code: int, keypath: Sequence[str], message: str,
              hint: str | None = None) -> ReposError:
        """A :class:`ReposError` located at ``keypath``, with its line."""
        line, col = self.where(keypath)
        src = self.lines[line - 1] if 0 < line <= len(self.lines) else None
        return ReposError(code, message, file=self.path, line=line, col=col,
                          source_line=src, hint=hint)


def parse_toml(text: str, path: str, *, what: str = "settings file") -> TomlDoc:
    """Parse ``text`` (named ``path`` in messages); RP604 located when it is not TOML."""
    lines = text.splitlines()
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        m = _TOML_POS.search(str(exc))
        line, col = (int(m.group(1)), int(m.group(2))) if m else (0, 0)
        msg = _TOML_POS.sub("", str(exc)) or "invalid TOML"
        raise ReposError(Code.SETTINGS_UNREADABLE, f"{what} is not valid TOML: {msg}", file=path,
                         line=line, col=col,
                         source_line=lines[line - 1] if 0 < line <= len(lines) else None
                         ) from None
    return TomlDoc(path, data, lines, key_positions(text))


def read_toml(path: str, *, what: str = "settings file") -> TomlDoc:
    """Read and parse the file ``path`` (RP604 when it cannot be read, is larger than
    :data:`MAX_BYTES`, is not UTF-8 or is not TOML)."""
    try:
        with open(path, "rb") as f:
            raw = f.read(MAX_BYTES + 1)
    except OSError as exc:
        raise ReposError(Code.SETTINGS_UNREADABLE, f"{what} cannot be read: {exc.strerror or exc}",
                         file=str(path)) from None
    if len(raw) > MAX_BYTES:
        raise ReposError(Code.SETTINGS_UNREADABLE, f"{what} is larger than {MAX_BYTES >> 20} MiB",
                         file=str(path))
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise ReposError(Code.SETTINGS_UNREADABLE, f"{what} is not UTF-8 text (byte {exc.start})",
                         file=str(path)) from None
    return parse_toml(text, str(path), what=what)


def toml_value(raw: str) -> Any:
    """A command-line word read as a TOML value (``1e3``, ``true``, ``"x"``, ``[1, 2]``);
    the word itself when it is not one (``none``, ``fast``: the setting's check says)."""
    try:
        return tomllib.loads(f"v = {raw}")["v"]
    except tomllib.TOMLDecodeError:
        return raw


def locate(path: str, keypath: Sequence[str]) -> dict[str, Any]:
    """``file=, line=, col=, source_line=`` of ``keypath`` in the TOML file ``path``, for a
    :class:`ReposError` about that key raised later (only ``file=`` when it cannot be read)."""
    try:
        doc = read_toml(path)
    except ReposError:
        return {"file": path}
    line, col = doc.where(keypath)
    return {"file": path, "line": line, "col": col,
            "source_line": doc.lines[line - 1] if 0 < line <= len(doc.lines) else None}
