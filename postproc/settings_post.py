"""``PostSettings``: everything one post needs, each field declared once.

Kept out of ``postproc.pipeline`` so that building the post command's options
(``postproc.commands.post``, derived from these declarations) imports the
settings dataclasses only, not the pipeline and its verifier.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from .emit.settings import EmitSettings
from .parse.settings import ReadSettings
from .regen.settings import RegenSettings
from .settings import setting


@dataclass(frozen=True)
class PostSettings:
    """Everything one post needs (built by ``repost`` from its options)."""

    dialect: str = setting("rs274", "output dialect (see `repost dialects`)", flag="--dialect",
                           metavar="NAME")
    dialect_config: str | None = setting(None, "TOML file overriding dialect settings "
                                         "(docs/dialects.md)", flag="--dialect-config",
                                         metavar="FILE")
    read: ReadSettings = field(default_factory=ReadSettings)
    emit: EmitSettings = field(default_factory=EmitSettings)
    regen: RegenSettings = field(default_factory=RegenSettings)
    verify: bool = setting(True, "skip the self-verification of the output", flag="--no-verify",
                           negate=True)
    force: bool = setting(False, "overwrite an existing output (or the input)", flag="--force")
    machine: str | None = setting(None, "machine profile (built-in name or TOML file)",
                                  flag="--machine", metavar="NAME|FILE")
    #: ``KEY=VALUE`` strings of ``--machine-set`` and ``(key, value)`` pairs of a settings
    #: file's ``[machine]`` table (already checked), applied in order
    machine_set: tuple = setting((), "override one machine profile value (repeatable)",
                                 flag="--machine-set", metavar="KEY=VALUE")
    jobs: int = 1                            # --jobs: worker processes for regeneration
    parallel_verify: bool = True             # read the output back in a child process
    tolerance_mm: float | None = None        # --tolerance: executed-path budget (postproc.budget)
    predict: str = ""                        # "times" / "explain": time input and output while
    #                                          verifying (PostResult.predicted; pipeline_verify)
