"""A test plugin dialect (registered through ``repost_acme-0.1.dist-info``, found when
``tests/plugins`` is on ``sys.path``: ``tests/conformance.py`` puts it there).

``acme`` is a controller unlike the built-ins in both directions: dwell ``P`` in
milliseconds read and written, arcs by ``R``, semicolon comments, N numbers,
no helix turns word; and it overrides :meth:`emit` (the plugin API
``post_file`` calls) to put its name on the program-number line.  That text is a
setting of its own, declared once with ``attribute``: ``--dialect-config``,
``[dialect]`` of a repost.toml and ``repost dialects --show`` know it from that.
"""

import re

from postproc.dialects.rs274 import RS274
from postproc.settings import attribute


def _comment(text: str) -> str:
    if not re.fullmatch(r"\([ -'*-~]{0,40}\)", text):
        raise ValueError("must be one (comment) of printable ASCII, at most 42 characters")
    return text


class Acme(RS274):
    name = "acme"
    description = "test plugin: ms dwell, R arcs, ; comments, N numbers, emit override"
    header = ("%",)
    footer = ("%",)
    program_number_line = "O{program_number:04d}"
    block_numbers = True
    code_digits = 2
    dwell_p_unit = "ms"
    arc_format = "r"
    comment_style = "semicolon"
    banner: str = attribute("(ACME)", "comment that ends the program-number line",
                            validator=_comment)

    def emit(self, info, items, settings=None):
        from postproc.emit.settings import EmitSettings

        em = super().emit(info, items, settings or EmitSettings())
        return em.map(lambda line: f"{line} {self.banner}" if line.startswith("O")
                      and "(" not in line else line)
