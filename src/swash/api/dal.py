"""`dal` in the Python API: Λ0, Λ1, Λδ, Cδ, Kδ, ν (eqs. 12-13) at the design's λ or a list of them."""

from __future__ import annotations

from ..errors import InputError
from ..io.spec import Spec
from ..model import Design
from ..model.parameters import PARAMETERS
from .inputs import design_of, one_spec, source_of


@one_spec
def dal(spec: Spec | Design, lambdas: list[float] | None = None) -> list:
    """Λ0, Λ1, Λδ, Cδ, Kδ, ν (eqs. 12-13) at the design's λ, or at each of ``lambdas`` (DalRow results)."""
    from ..analyses.dal import dal_rows

    if lambdas is not None:
        for lam in lambdas:
            problem = PARAMETERS["lambda"].problem(lam)
            if problem is not None:
                raise InputError(f"--lambda: λ {problem}")
    return dal_rows(design_of(spec), lambdas, source_of(spec), spec.lam if isinstance(spec, Spec) else None)
