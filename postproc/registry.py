"""The plugin-registry manager: one versioned entry-point group per open set (httpie style).

Dialects (``repost.dialects.v1``), input formats (``repost.formats.v1``),
kinematics families (``repost.kinematics.v1``), point-choice objectives
(``repost.objectives.v1``) and corner-transition models
(``repost.corner_models.v1``) register through their group in
``pyproject.toml`` -- built-ins the same way as third-party packages -- and
are read with :func:`importlib.metadata.entry_points`.  A script or test may
also register a class in-process with the decorator :meth:`Registry.register`.
Rules:

* a name registered twice (by two entry points with different targets, or
  by the decorator under a name already taken) is an error naming both;
* an entry point that fails to import, or does not name a subclass of the
  group's base class, is a warning naming its distribution; the other
  plugins stay usable.

Entry points are only *listed* when the registry is built; a plugin's module
is imported when that plugin is first asked for.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field
from importlib import metadata

from .errors import ReposError


def _dist_name(ep) -> str:
    dist = getattr(ep, "dist", None)
    return dist.name if dist is not None else "<unknown package>"


@dataclass
class Registry:
    """Entry points by plugin name; classes are imported on demand.

    ``kind`` names the plugins in messages, ``base`` returns the class they
    must subclass, ``unknown_code`` is the error code of an unknown name.
    """

    entry_points: dict[str, object] = field(default_factory=dict)
    classes: dict[str, type] = field(default_factory=dict)
    problems: dict[str, str] = field(default_factory=dict)
    kind: str = "plugin"
    base: object = lambda: object
    warning: type = UserWarning
    unknown_code: int = 505
    twice_code: int = 506

    def register(self, cls: type | None = None, *, name: str | None = None):
        """Register ``cls`` under ``name`` (default ``cls.name``) in this process; usable as
        ``@reg.register`` or ``@reg.register(name="x")``.  A name already taken is refused
        (``twice_code``), a class that is not a subclass of the base is a ``TypeError``."""
        def add(c: type) -> type:
            base = self.base()
            if not (isinstance(c, type) and issubclass(c, base)):
                raise TypeError(f"{c!r} is not a {base.__module__}.{base.__qualname__} subclass")
            key = name or c.name
            ep = _InProcess(key, f"{c.__module__}:{c.__qualname__}", c)
            _refuse_twice(self, self.entry_points.get(key), ep)
            self.entry_points[key] = ep
            self.problems.pop(key, None)
            self.classes.pop(key, None)
            return c
        return add if cls is None else add(cls)

    def names(self) -> list[str]:
        return sorted(self.entry_points)

    def load(self, name: str):
        """The class registered as ``name`` (``None`` if its plugin is broken)."""
        if name in self.classes:
            return self.classes[name]
        if name in self.problems:
            return None
        ep = self.entry_points.get(name)
        if ep is None:
            raise ReposError(self.unknown_code, f"unknown {self.kind} {name!r}",
                             hint=f"available: {', '.join(self.names())}")
        base = self.base()
        try:
            cls = ep.load()
            if not (isinstance(cls, type) and issubclass(cls, base)):
                raise TypeError(f"{ep.value} is not a {base.__module__}.{base.__qualname__} "
                                "subclass")
        except Exception as exc:  # a plugin's import error must not crash repost
            msg = (f"{self.kind} plugin {name!r} from package {_dist_name(ep)!r} failed to load: "
                   f"{type(exc).__name__}: {exc}")
            self.problems[name] = msg
            warnings.warn(msg, self.warning, stacklevel=2)
            return None
        if cls.name != name:
            cls = type(cls.__name__, (cls,), {"name": name, "__module__": cls.__module__})
        self.classes[name] = cls
        return cls

    def get(self, name: str, *, broken_code: int, unknown=None, file: str = "<input>") -> type:
        """The class registered as ``name``: an unknown name raises ``unknown(error)`` (the
        caller's wording; default the registry's own RP error), a broken plugin
        ``broken_code`` with the problem naming its package."""
        try:
            cls = self.load(name)
        except ReposError as exc:
            raise (exc if unknown is None else unknown(exc)) from None
        if cls is None:
            raise ReposError(broken_code, self.problems[name], file=file)
        return cls

    def load_all(self) -> dict[str, type]:
        """Every plugin that loads (warnings for the others)."""
        out = {}
        for name in self.names():
            cls = self.load(name)
            if cls is not None:
                out[name] = cls
        return out


@dataclass(frozen=True)
class _InProcess:
    """An entry point made by :meth:`Registry.register` (its package: the class's top module)."""

    name: str
    value: str
    target: type

    @property
    def dist(self):
        return _Dist(self.value.split(".")[0].split(":")[0])

    def load(self) -> type:
        return self.target


@dataclass(frozen=True)
class _Dist:
    name: str


def _refuse_twice(reg: Registry, old, ep) -> None:
    """Raise ``reg.twice_code`` when ``ep`` takes the name of ``old`` (an entry point)."""
    if old is None or old.value == ep.value:     # the same package seen twice on sys.path
        return
    raise ReposError(reg.twice_code, f"{reg.kind} {ep.name!r} is registered twice: by package "
                          f"{_dist_name(old)!r} ({old.value}) and by package "
                          f"{_dist_name(ep)!r} ({ep.value})",
                     hint="uninstall one of them or register under another name")


def build_registry(eps=None, *, group: str, twice_code: int = 506, **kind) -> Registry:
    """Read the entry-point ``group`` (``eps``: an iterable of entry points, for tests).

    ``kind``: the :class:`Registry` fields ``kind``, ``base``, ``warning`` and
    ``unknown_code`` of the group; ``twice_code``: the error code of a name
    registered twice.
    """
    if eps is None:
        eps = metadata.entry_points(group=group)
    reg = Registry(twice_code=twice_code, **kind)
    for ep in eps:
        _refuse_twice(reg, reg.entry_points.get(ep.name), ep)
        reg.entry_points.setdefault(ep.name, ep)
    return reg
