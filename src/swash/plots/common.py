"""What every figure shares: a figure without pyplot, how people read values, and safe titles.

matplotlib is imported only inside these functions, by the commands that draw.
"""

from __future__ import annotations

import math

import numpy as np

from ..model.gas_cycle import displacement
from ..model.parameters import PARAMETERS
from ..model.units import CM3

PRACTICAL_RANGE_DEG = (0.0, 30.0)
"""The swash angles used in practice, 0 to about π/6 (paper sec. 4.3)."""


def figure(*args, **kwargs):
    """A matplotlib Figure (no pyplot, no display needed)."""
    from matplotlib.figure import Figure

    return Figure(*args, **kwargs)


def plain(text: str) -> str:
    """A user string shown verbatim in a figure: no mathtext ($ ... $) is interpreted."""
    return text.replace("$", r"\$")


def scale(name: str) -> float:
    """The factor from SI to the unit people read (ω in rpm, angles in degrees, lengths in mm)."""
    return PARAMETERS[name].scale


def display_value(name: str, value: float) -> str:
    return PARAMETERS[name].display(value)


def axis_label(name: str) -> str:
    return PARAMETERS[name].axis_label()


def symbol(name: str) -> str:
    return PARAMETERS[name].symbol


def displacement_cc(theta, n: int, bore: float, r: float):
    """Displacement per revolution n π d²/4 · 2 r tan θ, in cm³ (docs/model.md#displacement)."""
    return displacement(theta, n, bore, r) / CM3


def add_displacement_axis(ax, design, theta_top_deg: float) -> None:
    """A second y axis in cm³/rev beside an axis of θ in degrees, when the design gives a bore."""
    d = design
    if d.bore is None or not d.has_followers:
        return
    from matplotlib.ticker import MaxNLocator

    def forward(deg):
        return displacement_cc(np.radians(deg), d.n, d.bore, d.r)

    def inverse(cc):
        return np.degrees(np.arctan(np.asarray(cc) / displacement_cc(math.pi / 4, d.n, d.bore, d.r)))

    secondary = ax.secondary_yaxis("right", functions=(forward, inverse))
    # tan θ crowds ticks near ±90°: place them over the useful strokes, 0 to 60°
    top = float(forward(min(60.0, theta_top_deg)))
    ticks = [v for v in MaxNLocator(6).tick_values(0.0, top) if 0.0 <= v <= top]
    secondary.set_yticks(ticks)
    secondary.set_ylabel("displacement [cm³/rev]")
