"""The dimensionless arm length of designs, at their own λ or along a λ grid (eqs. 12-13)."""

from __future__ import annotations

from dataclasses import dataclass, field

from ..model import Design, DimensionlessForm, dimensionless_form
from .results import Source


@dataclass(frozen=True)
class DalRow:
    """The DAL of one design (eqs. 12-13): λ, l, δ and the dimensionless form."""

    design: Design
    form: DimensionlessForm
    source: Source = field(default_factory=Source)
    lam: float | None = None
    """λ as it was given (l/r may differ from it in the last digit)."""

    def as_dict(self) -> dict:
        f = self.form
        return self.source.as_dict() | {
            "lambda": self.design.lam if self.lam is None else self.lam,
            "l": self.design.l,
            "delta": self.design.delta,
            "dal": f.dal,
            "dal0": f.dal0,
            "dal1": f.dal1,
            "C": f.C,
            "K": f.K,
            "nu": f.nu,
            "trivial_stable": f.trivial_stable,
            "verdict": f.verdict,
        }


def dal_rows(design: Design, lambdas: list[float] | None = None, source: Source | None = None,
             lam: float | None = None) -> list[DalRow]:
    """Λ0, Λ1, Λδ, Cδ, Kδ, ν at the design's λ (``lam`` if given so), or at each of ``lambdas`` (at fixed r)."""
    if lambdas is None:
        return [DalRow(design, dimensionless_form(design), source or Source(), lam)]
    designs = [design.with_values(**{"lambda": x}) for x in lambdas]
    return [DalRow(d, dimensionless_form(d), source or Source(), x) for d, x in zip(designs, lambdas)]
