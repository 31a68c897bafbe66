"""Corner-transition models: plugins in the entry-point group ``repost.corner_models.v1``.

A model is a :class:`~.base.CornerModel` subclass with ``speed()`` and
``blend_distance()`` (:mod:`.base`).  The machine profile's ``transition`` key
names the model (``direct``, ``line``, ``arc``, ``spline``, ``linuxcnc`` or a
plugin's); a profile with ``planner = "linuxcnc"`` always uses ``linuxcnc``
(:func:`model_for`).  Built-ins register in ``pyproject.toml`` like third-party
models, with the shared manager (:mod:`postproc.registry`: a name registered
twice is refused, RP616; an unknown name in a profile is RP602).  Adding a
model is one module plus one entry point (example: ``tests/plugin_corner_models.py``).
"""

from __future__ import annotations

from functools import lru_cache
from typing import TYPE_CHECKING

from ...errors import Code, ReposError
from ...registry import Registry, build_registry
from .base import CornerModel

if TYPE_CHECKING:
    from ..profile import MachineProfile

GROUP = "repost.corner_models.v1"

__all__ = ["CornerModel", "CornerModelPluginWarning", "GROUP", "get_model", "make_registry",
           "model_for", "model_names", "registry"]


class CornerModelPluginWarning(UserWarning):
    """A corner-model plugin could not be loaded (the message names its package)."""


def _model_base() -> type:
    return CornerModel


def make_registry(eps=None) -> Registry:
    """A registry of ``eps`` (default: the installed entry points of :data:`GROUP`)."""
    return build_registry(eps, group=GROUP, twice_code=Code.CORNER_MODEL_PLUGIN_ERROR,
                          kind="corner model", base=_model_base,
                          warning=CornerModelPluginWarning,
                          unknown_code=Code.INVALID_SETTINGS_VALUE)


@lru_cache(maxsize=1)
def registry() -> Registry:
    """The process-wide registry (entry points are listed once)."""
    return make_registry()


def model_names() -> tuple[str, ...]:
    """The registered model names (what the profile's ``transition`` accepts)."""
    return tuple(registry().names())


@lru_cache(maxsize=None)
def get_model(name: str) -> CornerModel:
    """The model registered as ``name`` (RP602 unknown, RP616 a plugin that fails to load)."""
    reg = registry()
    return reg.get(name, broken_code=Code.CORNER_MODEL_PLUGIN_ERROR, unknown=lambda exc: ReposError(
        exc.code, f"transition: expected one of {', '.join(reg.names())}",
        hint=f"unknown corner model {name!r}"))()


def model_for(profile: "MachineProfile") -> CornerModel:
    """The corner model of ``profile``: ``linuxcnc`` for the LinuxCNC planner, else the
    model its ``transition`` names."""
    return get_model("linuxcnc" if profile.planner == "linuxcnc" else profile.transition)
