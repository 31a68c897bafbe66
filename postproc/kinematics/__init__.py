"""Machine kinematics families: plugins in the entry-point group ``repost.kinematics.v1``.

``family_for(settings)`` returns the :class:`~postproc.kinematics.base.Family`
instance of a profile's ``[kinematics]`` table (``None`` for ``type = "xyz"``);
``available()`` lists ``(name, description)``.  Built-in families register
through the same group as third-party ones, with the dialects' registry
manager (``postproc.registry``: a name registered twice is refused).
See docs/kinematics.md.
"""

from __future__ import annotations

from functools import lru_cache

from ..registry import Registry, build_registry
from ..errors import Code, ReposError
from ..sim.profile import KinematicsProfile
from .base import Family

GROUP = "repost.kinematics.v1"

__all__ = ["Family", "GROUP", "KinematicsPluginWarning", "available", "family_for", "registry"]


class KinematicsPluginWarning(UserWarning):
    """A kinematics plugin could not be loaded (the message names its package)."""


def _family_base() -> type:
    return Family


def make_registry(eps=None) -> Registry:
    """A registry of ``eps`` (default: the installed entry points of :data:`GROUP`)."""
    return build_registry(eps, group=GROUP, twice_code=613, kind="kinematics family",
                          base=_family_base, warning=KinematicsPluginWarning, unknown_code=612)


@lru_cache(maxsize=1)
def registry() -> Registry:
    """The process-wide registry (entry points are listed once)."""
    return make_registry()


def family_for(settings: KinematicsProfile, *, source: str = "<machine profile>"
               ) -> Family | None:
    """The family instance for ``settings`` (``None`` when the machine has no rotary axes);
    ``source`` names the profile in an error (RP612 unknown family, RP613 broken plugin)."""
    if not settings.has_rotary:
        return None
    cls = registry().get(settings.type, broken_code=Code.KINEMATICS_PLUGIN_ERROR, file=source,
                         unknown=lambda exc: ReposError(exc.code, f"kinematics.type: {exc.message}",
                                                        file=source, hint=exc.hint))
    return cls(settings)


def available() -> list[tuple[str, str]]:
    """``(name, description)`` of every family that loads, sorted by name."""
    return [(n, c.description) for n, c in sorted(registry().load_all().items())]
