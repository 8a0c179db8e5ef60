"""The design of a swash plate mechanism in SI units: the model's only input type."""

from __future__ import annotations

from dataclasses import dataclass, fields, replace

from .parameters import theta_limit


@dataclass(frozen=True)
class Design:
    """One swash plate mechanism (paper section 2, Table 1), SI units throughout.

    ``n`` and ``mP`` describe the cam followers (pistons) of eq. 10; ``n = 0`` means
    none (eq. 11). Mass-less followers (``mP = 0``) are followers all the same: the
    model then holds for |θ| < 89.9° as with any pistons. ``moment`` is a constant external moment Fθ on θ (N·m). ``bore``
    is the piston bore (m), for stroke and displacement and the gas forces.

    The gas cycle in the cylinders (docs/model.md#gas-forces), all absolute pressures in Pa:
    ``suction`` Ps, ``discharge`` Pd, ``crankcase`` Pc (None where a command solves for it),
    the polytropic exponent ``kappa`` and the ``clearance`` volume V0 of one cylinder (m³).
    A design without gas has them all None.
    """

    mG: float
    rho: float
    r: float
    l: float
    delta: int
    c: float = 0.0
    k: float = 0.0
    theta_bar: float = 0.0
    n: int = 0
    mP: float = 0.0
    moment: float = 0.0
    bore: float | None = None
    suction: float | None = None
    discharge: float | None = None
    crankcase: float | None = None
    kappa: float | None = None
    clearance: float | None = None

    @property
    def lam(self) -> float:
        """Geometric ratio λ = l / r."""
        return self.l / self.r

    @property
    def has_followers(self) -> bool:
        return self.n > 0

    @property
    def has_gas(self) -> bool:
        """True when the gas cycle acts on the pistons (the spec's [gas] table)."""
        return self.suction is not None

    @property
    def theta_range(self) -> tuple[float, float]:
        """The swash angles the model holds for: ±180° without followers, ±89.9° with them, and
        0 to 89.9° with a gas cycle (the pistons never pass top dead centre)."""
        limit = theta_limit(self.has_followers)
        return (0.0 if self.has_gas else -limit, limit)

    def provides(self, need: str | None) -> bool:
        """Whether the design has what a parameter needs ("followers", "gas" or nothing)."""
        return need is None or (need == "followers" and self.has_followers) or (need == "gas" and self.has_gas)

    def with_values(self, **values: float) -> Design:
        """A copy with some fields changed; ``lambda`` sets l = λ r at the new r."""
        if "lambda" in values:
            lam = values.pop("lambda")
            values["l"] = lam * values.get("r", self.r)
        return replace(self, **values)


FIELD_NAMES = tuple(f.name for f in fields(Design))
