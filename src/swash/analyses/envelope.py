"""The operating envelope that `check`, `map` and `tolerance` judge a design over."""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..model.parameters import DEFAULT_OMEGA_MAX

DEFAULT_ENVELOPE = (0.0, DEFAULT_OMEGA_MAX, 0.0, math.radians(30.0))
"""ω from 0 to 1,500 rpm and θ from 0° to 30°, the paper's practical range."""


@dataclass(frozen=True)
class Envelope:
    """The operating envelope: ω from omega_min to omega_max, θ from theta_min to theta_max (SI).

    ``source`` says where each pair of bounds came from (options, spec or default).
    """

    omega_min: float
    omega_max: float
    theta_min: float
    theta_max: float
    source: str = "default"

    def as_dict(self) -> dict:
        return {"omega_min": self.omega_min, "omega_max": self.omega_max, "theta_min": self.theta_min,
                "theta_max": self.theta_max, "source": self.source}
