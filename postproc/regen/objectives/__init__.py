"""Point-choice objectives: plugins in the entry-point group ``repost.objectives.v1``.

An objective is an :class:`~.base.Objective` subclass (a frozen dataclass whose
fields are its parameters) with ``chain(cands, settings, feed_mm_min, profile)``
returning the sample indices of the regenerated points.  ``--objective NAME``
chooses a registered one (:func:`objective_for`: ``auto``, ``paper``,
``angle-cap``, ``corner-speed``, ``optimal`` or a plugin's); the portfolios of
objective auto (:data:`.auto.AUTO_PORTFOLIO`) and of the group choice
(:data:`postproc.regen.portfolio.GROUP_ALTERNATIVES`) are parameterised
instances (``AngleCap(cap_deg=2.0)``).  Built-ins register in ``pyproject.toml``
like third-party objectives, with the shared manager (:mod:`postproc.registry`:
a name registered twice is refused, RP403; an unknown name is RP402).  Adding
an objective is one module plus one entry point (example:
``tests/plugin_objectives.py``).
"""

from __future__ import annotations

from functools import lru_cache

from ...errors import Code, ReposError
from ...registry import Registry, build_registry
from .base import Objective

GROUP = "repost.objectives.v1"

__all__ = ["GROUP", "Objective", "ObjectivePluginWarning", "get_objective", "make_registry",
           "objective_for", "objective_names", "registry"]


class ObjectivePluginWarning(UserWarning):
    """An objective plugin could not be loaded (the message names its package)."""


def _objective_base() -> type:
    return Objective


def make_registry(eps=None) -> Registry:
    """A registry of ``eps`` (default: the installed entry points of :data:`GROUP`)."""
    return build_registry(eps, group=GROUP, twice_code=Code.OBJECTIVE_PLUGIN_ERROR,
                          kind="objective", base=_objective_base, warning=ObjectivePluginWarning,
                          unknown_code=Code.INVALID_REGEN_SETTINGS)


@lru_cache(maxsize=1)
def registry() -> Registry:
    """The process-wide registry (entry points are listed once)."""
    return make_registry()


def objective_names() -> tuple[str, ...]:
    """The registered objective names (what ``--objective`` accepts)."""
    return tuple(registry().names())


def get_objective(name: str) -> type[Objective]:
    """The objective class registered as ``name`` (RP402 unknown, RP403 broken plugin)."""
    reg = registry()
    if name not in reg.entry_points:
        raise ReposError(Code.INVALID_REGEN_SETTINGS, f"unknown --objective {name!r}",
                         hint="use " + "|".join(reg.names()))
    cls = reg.load(name)
    if cls is None:
        raise ReposError(Code.OBJECTIVE_PLUGIN_ERROR, reg.problems[name])
    return cls


@lru_cache(maxsize=64)
def objective_for(settings) -> Objective:
    """The objective ``settings.objective`` names, as ``--objective`` means it
    (``Objective.from_settings``)."""
    return get_objective(settings.objective).from_settings(settings)
