"""Equivalent designs under the other constraint type (paper sec. 4.2, eq. 18), as a report."""

from __future__ import annotations

from dataclasses import dataclass, field

from ..model import Conversion, Design, dimensionless_form, inertia_A
from ..model import convert as convert_design
from .results import Source


@dataclass(frozen=True)
class ConversionReport:
    """The candidates of eq. 18 for one source design, the chosen one and the attainable range.

    Each candidate scales c, k and the external moment by A_new/A_old (``scale``), which
    keeps c/A, k/A and M/A, and with them θ(t) of eq. 11. The pistons keep their mass and the gas its
    moment M_gas(θ; Pc) (pressures, bore and r are the design's), so with followers or gas the twin
    is close but not exact: MP/A and M_gas/A change by A_old/A_new − 1.
    """

    conversion: Conversion
    to_delta: int
    aimed: bool
    source: Source = field(default_factory=Source)

    @property
    def success(self) -> bool:
        return self.conversion.success

    @property
    def design(self) -> Design:
        return self.conversion.design

    def candidates(self) -> list[dict]:
        result = self.conversion
        src = result.source
        a_old = inertia_A(src)
        out = []
        for i, d in enumerate(result.designs):
            f = dimensionless_form(d)
            entry = {"l": d.l, "lambda": d.lam, "delta": d.delta, "c": d.c, "k": d.k, "moment": d.moment,
                     "scale": inertia_A(d) / a_old, "dal": f.dal, "C": f.C, "K": f.K,
                     "chosen": i == result.chosen,
                     "exact_twin": not src.has_followers and not src.has_gas and not self.aimed}
            if src.has_followers:
                entry["follower_inertia_change"] = result.follower_mismatch(i)
            if src.has_gas:
                entry["gas_moment_change"] = result.gas_mismatch(i)
            out.append(entry)
        return out

    def as_dict(self) -> dict:
        rng = self.conversion.attainable
        attainable = {"delta": self.to_delta, "dal_min": rng.minimum, "l_at_min": rng.l_at_minimum,
                      "min_attained": rng.l_at_minimum is not None}
        return self.source.as_dict() | {"designs": self.candidates(), "target_dal": self.conversion.target_dal,
                                        "attainable": attainable}


def equivalent_designs(design: Design, to_delta: int, target_dal: float | None = None,
                       source: Source | None = None) -> ConversionReport:
    """The equivalent designs of eq. 18 (see :func:`swash.model.convert`)."""
    return ConversionReport(convert_design(design, to_delta, target_dal), to_delta, target_dal is not None,
                            source or Source())
