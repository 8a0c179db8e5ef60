"""Shared test values: the paper's Table 1 design and paths to the bundled configs."""

from __future__ import annotations

import math
from pathlib import Path

from swash.model import Design

ROOT = Path(__file__).resolve().parents[1]
CONFIGS = ROOT / "configs"

# Paper Table 1 (a 150 cc/rev automotive A/C compressor) with c = 0.2, k = 2, θ̄ = π/9.
TABLE1 = dict(mG=0.5, rho=1.5e-4, r=3.5e-2)


def table1(lam: float = 1.0, delta: int = 0, **extra) -> Design:
    values = dict(TABLE1, l=lam * TABLE1["r"], delta=delta, c=0.2, k=2.0, theta_bar=math.pi / 9)
    values.update(extra)
    return Design(**values)
