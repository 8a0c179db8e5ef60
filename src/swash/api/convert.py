"""`convert` in the Python API: the equivalent design under the other constraint type (eq. 18)."""

from __future__ import annotations

import math

from ..errors import InputError
from ..io.spec import Spec
from ..model import Design
from .inputs import design_of, one_spec, source_of

MAX_TARGET_DAL = 1e6


@one_spec
def convert(spec: Spec | Design, to_delta: int, target_dal: float | None = None):
    """Equivalent designs under constraint ``to_delta`` (eq. 18), c, k and M scaled by A_new/A_old."""
    from ..analyses.convert import equivalent_designs

    if isinstance(to_delta, bool) or to_delta not in (0, 1):
        raise InputError(f"--to-delta must be 0 or 1; got {to_delta}")
    if target_dal is not None and not (isinstance(target_dal, (int, float)) and not isinstance(target_dal, bool)
                                       and math.isfinite(target_dal) and 0.0 < target_dal <= MAX_TARGET_DAL):
        raise InputError(f"--target-dal must be positive and at most {MAX_TARGET_DAL:g}; got {target_dal}")
    return equivalent_designs(design_of(spec), to_delta, target_dal, source_of(spec))
