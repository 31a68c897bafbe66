"""``--dialect-config FILE``: TOML overrides of any dialect setting, no Python needed.

Top-level keys are the dialect's settings (declared once on
:class:`postproc.dialects.base.Dialect`, listed in :data:`~postproc.dialects.base.SETTINGS`;
a plugin dialect's own declarations count too);
table settings (``decimals``, ``coolant_codes``, ...) are TOML tables and
merge with the dialect's own table (``decimals = 3`` alone sets every length
address X Y Z I J K R Q)::

    block_numbers = true
    block_number_step = 5
    header = ["%", "(POSTED BY REPOST)"]
    [decimals]
    X = 3

An unknown key is RP601, a value of the wrong type or out of range RP602,
each located at the key's line in the file.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from ..errors import Code
from ..settings import Setting, check
from ..settings_toml import TomlDoc, read_toml
from .base import Dialect


def _convert(s: Setting, value: Any) -> Any:
    """A TOML value for dialect setting ``s``: its declared type, choices and range; a
    table merges with the dialect's own (``decimals = 3``: every length address)."""
    if s.type is dict:
        if s.name.startswith("decimals") and isinstance(value, int) \
                and not isinstance(value, bool):
            return {a: value for a in "XYZIJKRQ"}     # one number: every length address
        if not isinstance(value, dict):
            raise ValueError("must be a table")
        if s.name.startswith("decimals"):
            return {str(k).upper(): v for k, v in value.items()}
        if not all(isinstance(v, str) for v in value.values()):
            raise ValueError("values must be strings")
        return dict(value)
    v = check(s, value)
    if isinstance(v, tuple):      # templates: only the documented fields may appear
        for line in v:
            line.format(program_number=1, program_name="")
    return v


def apply_overrides(cls: type[Dialect], data: dict[str, Any], *, file: str = "<config>",
                    doc: TomlDoc | None = None, at: tuple[str, ...] = ()) -> Dialect:
    """An instance of ``cls`` with ``data`` applied (RP601/RP602 on problems, located in
    ``doc`` when given, whose table ``at`` holds ``data``: ``("dialect",)`` in a
    ``repost.toml``)."""
    known = cls.__settings__
    doc = doc or TomlDoc(file, data, [], {})
    overrides: dict[str, Any] = {}
    for key, value in data.items():
        if key not in known:
            close = [k for k in known if k.split("_")[0] == key.split("_")[0]]
            raise doc.error(Code.UNKNOWN_SETTINGS_KEY, at + (key,), f"unknown dialect setting {key!r}",
                            hint=f"did you mean {', '.join(close[:3])}?" if close else
                            "see docs/dialects.md for the settings")
        try:
            overrides[key] = _convert(known[key], value)
        except (ValueError, KeyError, IndexError) as exc:
            raise doc.error(Code.INVALID_SETTINGS_VALUE, at + (key,),
                            f"invalid value for {key!r}: {exc}") from None
    try:
        return cls(overrides)
    except ValueError as exc:
        key, msg = (exc.args + ("",))[:2] if len(exc.args) >= 2 else ("", str(exc))
        raise doc.error(Code.INVALID_SETTINGS_VALUE, at + (key,),
                        f"invalid value for {key!r}: {msg}") from None


def load_config(path: str | Path, cls: type[Dialect]) -> Dialect:
    """Read ``path`` (TOML) and return ``cls`` with its overrides."""
    doc = read_toml(str(path), what="dialect config")
    return apply_overrides(cls, doc.data, file=doc.path, doc=doc)
