"""The Python API: the CLI's operations as functions returning plain result objects."""

from __future__ import annotations

from dataclasses import dataclass

from .model import Conversion, Design, DimensionlessForm, dimensionless_form
from .model import convert as convert_design
from .spec import Spec, load_spec

__all__ = ["DalRow", "as_design", "convert", "dal", "load_spec"]


def as_design(design: Spec | Design) -> Design:
    """A model Design from a loaded Spec (or a Design as it is)."""
    return design.to_design() if isinstance(design, Spec) else design


@dataclass(frozen=True)
class DalRow:
    """The DAL of one design (eqs. 12-13): λ, l, δ and the dimensionless form."""

    design: Design
    form: DimensionlessForm

    def as_dict(self) -> dict:
        f = self.form
        return {
            "lambda": self.design.lam,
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


def dal(design: Spec | Design, lambdas: list[float] | None = None) -> list[DalRow]:
    """Λ0, Λ1, Λδ, Cδ, Kδ, ν (eqs. 12-13) at the design's λ, or at each of ``lambdas``."""
    d = as_design(design)
    designs = [d] if lambdas is None else [d.with_values(**{"lambda": lam}) for lam in lambdas]
    return [DalRow(x, dimensionless_form(x)) for x in designs]


def convert(design: Spec | Design, to_delta: int, target_dal: float | None = None) -> Conversion:
    """Equivalent designs under constraint ``to_delta`` (eq. 18), with c and k scaled by A_new/A_old."""
    return convert_design(as_design(design), to_delta, target_dal)
