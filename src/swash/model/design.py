"""The design of a swash plate mechanism in SI units: the model's only input type."""

from __future__ import annotations

from dataclasses import dataclass, fields, replace


@dataclass(frozen=True)
class Design:
    """One swash plate mechanism (paper section 2, Table 1), SI units throughout.

    ``n`` and ``mP`` describe the cam followers (pistons) of eq. 10; ``n = 0`` means
    none (eq. 11). Mass-less followers (``mP = 0``) are followers all the same: the
    model then holds for |θ| < 89.9° as with any pistons. ``moment`` is a constant external moment Fθ on θ (N·m). ``bore``
    is the piston bore (m) used only to report stroke and displacement.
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

    @property
    def lam(self) -> float:
        """Geometric ratio λ = l / r."""
        return self.l / self.r

    @property
    def has_followers(self) -> bool:
        return self.n > 0

    def with_values(self, **values: float) -> Design:
        """A copy with some fields changed; ``lambda`` sets l = λ r at the new r."""
        if "lambda" in values:
            lam = values.pop("lambda")
            values["l"] = lam * values.get("r", self.r)
        return replace(self, **values)


FIELD_NAMES = tuple(f.name for f in fields(Design))
