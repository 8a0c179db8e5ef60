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


def ecv_current(d: Design, theta: float, pc: float) -> float:
    """The ECV current that holds the crankcase at Pc with the stroke at θ and Ps given: the crankcase's balance
    (bleed out = blow-by + valve in) gives the valve area, the ECV's law the current (an oracle of the loop
    tests, written from the flow formulas)."""
    from swash.model.crankcase import blow_by, loop_of, orifice_flow
    from swash.model.gas_load import cycle_of

    lp, gas = loop_of(d), cycle_of(d)
    bleed = float(orifice_flow(pc, d.suction, lp.bleed_area, lp.discharge_coefficient, d.kappa, lp.gas_constant,
                               lp.temperature))
    unit = float(orifice_flow(d.discharge, pc, 1.0, lp.discharge_coefficient, d.kappa, lp.gas_constant,
                              lp.temperature))
    area = (bleed - float(blow_by(theta, pc, gas, lp)["value"])) / unit
    return (d.set_point - d.suction - d.band * area / d.max_area) / d.set_point_per_ampere
