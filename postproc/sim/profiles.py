"""Load and validate machine profiles (``--machine`` / ``--machine-set``).

``load_profile(spec, overrides)``: ``spec`` is a built-in name (a file in
``postproc/sim/profiles/``) or the path of a TOML file; ``overrides`` are
``key=value`` strings applied on top.  Errors are located ReposErrors:

* RP601 unknown key (with the right unit when only the unit suffix is wrong),
* RP602 a value that is not allowed (type, range, choice; numbers carry no units),
* RP603 unknown built-in profile name,
* RP604 the file cannot be read or is not TOML.
"""

from __future__ import annotations

import difflib
from dataclasses import replace
from importlib import resources
from pathlib import Path
from typing import Sequence

from ..errors import Code, ReposError
from ..settings_toml import TomlDoc, parse_toml, read_toml, toml_value
from .profile import (FIELD_NAMES, KINEMATICS_KEYS, MachineProfile, check_kinematics,
                      check_value)

_UNIT_SUFFIXES = ("_mm_min", "_mm_s", "_mm_s2", "_mm_s3", "_mm", "_s", "_ms", "_m_s",
                  "_m_s2", "_in_min", "_1_s", "_deg", "_rad", "_hz", "_m")


_WHAT = "machine profile"


def builtin_names() -> list[str]:
    """Names of the shipped profiles."""
    d = resources.files("postproc.sim") / "profiles"
    return sorted(p.name[:-5] for p in d.iterdir() if p.name.endswith(".toml"))


def _stem(key: str) -> str:
    for suf in sorted(_UNIT_SUFFIXES, key=len, reverse=True):
        if key.endswith(suf):
            return key[: -len(suf)]
    return key


def _unknown_key(key: str, **loc) -> ReposError:
    stem = _stem(key)
    same_stem = [k for k in FIELD_NAMES if _stem(k) == stem and k != key]
    if same_stem:
        return ReposError(Code.UNKNOWN_SETTINGS_KEY, f"unknown key {key!r}: wrong unit, this key is {same_stem[0]!r}",
                          hint="units are part of the key name (docs/motion-model.md)", **loc)
    close = difflib.get_close_matches(key, FIELD_NAMES, n=1)
    hint = f"did you mean {close[0]!r}?" if close else "see docs/motion-model.md for the keys"
    return ReposError(Code.UNKNOWN_SETTINGS_KEY, f"unknown machine profile key {key!r}", hint=hint, **loc)


def _where(doc: TomlDoc, keypath: tuple[str, ...]) -> dict:
    """The location of ``keypath`` in a profile file (keys may sit in a ``[machine]`` table)."""
    for path in (keypath, ("machine",) + keypath):
        if path in doc.positions:
            line, col = doc.positions[path]
            return dict(file=doc.path, line=line, col=col, source_line=doc.lines[line - 1])
    return dict(file=doc.path, line=0, col=0, source_line=None)


def _apply(values: dict, base: MachineProfile, doc: TomlDoc) -> MachineProfile:
    changes = {}
    for key, value in values.items():
        loc = _where(doc, (key,))
        if key not in FIELD_NAMES:
            raise _unknown_key(key, **loc)
        if key == "kinematics" and isinstance(value, dict):
            changes[key] = _kinematics_table(value, doc)
            continue
        if isinstance(value, dict):
            raise ReposError(Code.INVALID_SETTINGS_VALUE, f"{key}: expected a value, not a table", **loc)
        try:
            changes[key] = check_value(key, value)
        except ValueError as exc:
            raise ReposError(Code.INVALID_SETTINGS_VALUE, f"{key} = {value!r}: {exc}",
                             hint="numbers are plain: the unit is in the key name", **loc) from None
    return replace(base, **changes)


def _kinematics_table(table: dict, doc: TomlDoc):
    """The ``[kinematics]`` table, each key checked and located in the file."""
    kin = check_kinematics({})
    for key, value in table.items():
        try:
            kin = check_kinematics({key: value}, kin)
        except ValueError as exc:
            code = 601 if str(exc).startswith("unknown key") else 602
            raise ReposError(code, f"{exc}", hint="see docs/kinematics.md for the keys",
                             **_where(doc, ("kinematics", key))) from None
    return kin


def _parse_override(item: str, index: int) -> tuple[str, object]:
    file = "<--machine-set>"
    if "=" not in item:
        raise ReposError(Code.INVALID_SETTINGS_VALUE, f"--machine-set {item!r}: expected key=value", file=file,
                         line=index, col=1, source_line=item)
    key, raw = (s.strip() for s in item.split("=", 1))
    top, _, sub = key.partition(".")
    if sub and top == "kinematics":
        if sub not in KINEMATICS_KEYS:
            raise ReposError(Code.UNKNOWN_SETTINGS_KEY, f"unknown machine profile key {key!r}", file=file, line=index,
                             col=1, source_line=item,
                             hint="kinematics keys: " + ", ".join(KINEMATICS_KEYS))
    elif key not in FIELD_NAMES:
        raise _unknown_key(key, file=file, line=index, col=1, source_line=item)
    return key, toml_value(raw)


def check_profile(p: MachineProfile, *, file: str = "<profile>") -> MachineProfile:
    """Cross-field checks (RP602): things no single key can tell."""
    if p.rapid_feed_mm_min <= 0 or p.max_feed_mm_min <= 0:
        raise ReposError(Code.INVALID_SETTINGS_VALUE, "feeds must be > 0", file=file)
    if p.velocity_profile == "scurve" and p.max_jerk_mm_s3 < p.max_accel_mm_s2:
        raise ReposError(Code.INVALID_SETTINGS_VALUE, f"max_jerk_mm_s3 = {p.max_jerk_mm_s3:g} is below max_accel_mm_s2 = "
                         f"{p.max_accel_mm_s2:g}: the S-curve would need > 1 s to reach full acceleration",
                         file=file, hint="jerk is mm/s^3; typical values are 10-100 x the acceleration")
    if p.min_block_time_s > 0.5:
        raise ReposError(Code.INVALID_SETTINGS_VALUE, "min_block_time_s above 0.5 s is not a controller", file=file)
    return p


#: what the profile name ``default`` means, and the profile of the commands that post
#: nothing and so have no dialect (analyze, compare)
DEFAULT = "linuxcnc-2.9"


def default_machine(dialect) -> str | None:
    """The one default rule: the machine profile is the dialect's ``machine`` attribute
    (``Dialect.machine``; ``None`` when it has none, ''); with no dialect at all (a
    command that posts nothing: ``analyze``, ``compare``) it is :data:`DEFAULT`."""
    if dialect is None:
        return DEFAULT
    return getattr(dialect, "machine", "") or None


def resolve_machine(spec: str | None, overrides: Sequence = (), *, dialect=None,
                    needed: bool = False) -> MachineProfile | None:
    """The machine profile of a post, predict, report or plot -- the only place it is chosen.

    ``spec`` (``--machine``) when given; else :func:`default_machine` of ``dialect``
    (a Dialect object; ``None`` for the commands that post nothing) when a profile is
    ``needed`` (regeneration, prediction, plots, analyze, compare) or ``overrides`` are
    given; a dialect without one gets the generic
    :class:`~postproc.sim.profile.MachineProfile` defaults.  ``None`` when
    nothing needs a profile.  RP603 for overrides with no profile to apply to.
    """
    if spec is None and not overrides and not needed:
        return None
    spec = spec or default_machine(dialect)
    if spec is None:
        if not overrides:
            return MachineProfile()
        name = getattr(dialect, "name", dialect)
        raise ReposError(Code.UNKNOWN_MACHINE_PROFILE, f"--machine-set needs --machine (dialect {name} has no "
                              "default machine profile)")
    return load_profile(spec, tuple(overrides))


def settings_machine(settings, dialect) -> MachineProfile:
    """The profile of a post's settings (``settings.machine`` / ``settings.machine_set``,
    duck-typed) with ``dialect`` the post's Dialect object: what batch prediction,
    the explanation line and the report plots all use."""
    return resolve_machine(getattr(settings, "machine", None),
                           tuple(getattr(settings, "machine_set", ()) or ()),
                           dialect=dialect, needed=True)


def load_profile(spec: str, overrides: Sequence = ()) -> MachineProfile:
    """The profile named ``spec`` (built-in name, ``default``, or TOML path) with
    ``overrides`` applied in order: ``key=value`` strings (``--machine-set``, checked
    here, located as ``<--machine-set>:N``) or ``(key, value)`` pairs a settings file's
    ``[machine]`` table gave, already checked (``postproc.config``)."""
    if spec == "default" and not Path(spec).exists():
        spec = DEFAULT
    path = Path(spec)
    names = builtin_names()
    if spec in names:
        res = resources.files("postproc.sim") / "profiles" / f"{spec}.toml"
        doc = parse_toml(res.read_text(encoding="utf-8"), f"<builtin {spec}>", what=_WHAT)
    elif path.suffix == ".toml" or path.exists():
        doc = read_toml(str(path), what=_WHAT)
    else:
        close = difflib.get_close_matches(spec, names, n=1)
        raise ReposError(Code.UNKNOWN_MACHINE_PROFILE, f"unknown machine profile {spec!r}",
                         hint=(f"did you mean {close[0]!r}? " if close else "")
                         + "built-ins: " + ", ".join(names) + "; or give a .toml file")
    data = dict(doc.data)
    if "machine" in data and isinstance(data["machine"], dict):
        data = {**{k: v for k, v in data.items() if k != "machine"}, **data["machine"]}
    if "name" not in data:
        data["name"] = spec if spec in names else path.stem
    prof = _apply(data, MachineProfile(), doc)
    for i, item in enumerate(overrides, 1):
        if isinstance(item, tuple):       # a settings file's [machine] entry, checked there
            prof = replace(prof, **{item[0]: item[1]})
            continue
        key, value = _parse_override(item, i)
        try:
            if key.startswith("kinematics."):     # dotted key into the [kinematics] table
                kin = check_kinematics({key.split(".", 1)[1]: value}, prof.kinematics)
                prof = replace(prof, kinematics=kin)
            else:
                prof = replace(prof, **{key: check_value(key, value)})
        except ValueError as exc:
            raise ReposError(Code.INVALID_SETTINGS_VALUE, f"--machine-set {key}={value!r}: {exc}", file="<--machine-set>",
                             line=i, col=len(key) + 2, source_line=item,
                             hint="numbers are plain: the unit is in the key name") from None
    return check_profile(prof, file=doc.path)
