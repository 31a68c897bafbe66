"""``verify_programs(a, b, settings)``: prove that program ``b`` does what ``a`` does.

The package, by layer:

* :mod:`.records` -- one program as a stream of records (events, rapids, cycles,
  rotary words, feed chunks), read once;
* :mod:`.hausdorff` -- the path distance kernels (arc sampling, the one-for-one
  bound, the certified symmetric-Hausdorff bound), on :mod:`postproc.geometry`;
* :mod:`.compare` -- the lockstep comparison of two record streams and its report;
* :mod:`.settings` -- the tolerances, the report types and the rules tying the path
  limit to the output resolution;
* :mod:`.declared` -- what the post writes of its own (its smoothing blocks, where the
  writer places them) and drops from its input, told apart from what it must keep;
* :mod:`.passes` -- the length check (a repeated pass dropped or added).

The lockstep with the child process that reads the posted output back lives in
:mod:`postproc.pipeline`.  docs/verification.md lists what is compared.
"""

from __future__ import annotations

from ..geometry import chain_bound, segment_distance
from .compare import verify_extracts, verify_programs, verify_records
from .records import Extract, FeedChunk, event_key, extract
from .settings import (Check, VerifyReport, VerifySettings, check_resolution, path_limit_mm,
                       rounding_bound_mm)

__all__ = ["Check", "Extract", "FeedChunk", "VerifyReport", "VerifySettings", "chain_bound",
           "check_resolution", "event_key", "extract", "path_limit_mm",
           "rounding_bound_mm", "segment_distance", "verify_extracts", "verify_programs",
           "verify_records"]
