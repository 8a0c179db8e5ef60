"""What every figure shares: a figure without pyplot, how people read values, and safe titles.

matplotlib is imported only inside these functions, by the commands that draw.
"""

from __future__ import annotations

import math

import numpy as np

from ..analyses.envelope import DEFAULT_ENVELOPE, Envelope
from ..model.gas_cycle import displacement
from ..model.parameters import PARAMETERS
from ..model.units import CM3

WINDOW_STYLE = {"color": "tab:green", "alpha": 0.09, "linewidth": 0}
"""The operating window's band on an axis of θ (or of displacement)."""
MARGIN = 0.08
"""The fraction of the data's span left free beyond it on an axis scaled to the data."""


def figure(*args, **kwargs):
    """A matplotlib Figure (no pyplot, no display needed)."""
    from matplotlib.figure import Figure

    return Figure(*args, **kwargs)


def plain(text: str) -> str:
    """A user string shown verbatim in a figure: no mathtext ($ ... $) is interpreted."""
    return text.replace("$", r"\$")


def operating(source) -> Envelope:
    """The envelope a figure marks: the spec's [operating] table (bounds falling back to the defaults,
    0 to 1,500 rpm and 0° to 30°), the defaults for a design without a spec."""
    return source.operating if source.operating is not None else Envelope(*DEFAULT_ENVELOPE)


def window_label(env: Envelope) -> str:
    """How a figure names the θ window: the spec's operating window, or the default one."""
    lo, hi = math.degrees(env.theta_min), math.degrees(env.theta_max)
    where = "operating window" if "theta: spec" in env.source or "theta: options" in env.source else "default window"
    return f"{where} θ {lo:.4g}°-{hi:.4g}°"


def data_limits(values, margin: float = MARGIN, least: float = 0.0) -> tuple[float, float]:
    """Axis limits that follow the finite values with ``margin`` of their span either side, and at least
    ``least`` (in the values' unit; a relative 1e-9 when 0) so that a flat run gets a readable axis."""
    v = np.asarray(values, dtype=float)
    v = v[np.isfinite(v)]
    if not v.size:
        return 0.0, 1.0
    lo, hi = float(v.min()), float(v.max())
    pad = max(margin * (hi - lo), least, 1e-9 * max(1.0, abs(lo), abs(hi)))
    return lo - pad, hi + pad


def side(value: float, lo: float, hi: float, vertical: bool = False) -> str | None:
    """None inside [lo, hi], else where the value lies off the axes ("above", "below"; "right", "left")."""
    if lo <= value <= hi:
        return None
    return ("right of" if value > hi else "left of") + " the axes" if vertical else (
        "above" if value > hi else "below") + " the axes"


def reference_line(ax, value: float, label: str, vertical: bool = False, **style) -> None:
    """A reference line at ``value`` when it falls inside the axis (already scaled to the data), else a
    legend entry that names it and says where it lies, so that it does not stretch the axis."""
    lo, hi = ax.get_xlim() if vertical else ax.get_ylim()
    where = side(value, min(lo, hi), max(lo, hi), vertical)
    if where is None:
        (ax.axvline if vertical else ax.axhline)(value, label=label, **style)
    else:
        ax.plot([], [], " ", label=f"{label} ({where})")


def window_band(ax, lo: float, hi: float, label: str, vertical: bool = False) -> None:
    """The operating window as a band (on an axis already scaled to the data: clipped to it), or a legend
    entry saying where it lies when it is wholly outside."""
    a, b = ax.get_xlim() if vertical else ax.get_ylim()
    a, b = min(a, b), max(a, b)
    if hi < a or lo > b:
        ax.plot([], [], " ", label=f"{label} ({side(lo if lo > b else hi, a, b, vertical)})")
        return
    if lo <= a and b <= hi:  # a band over the whole axis would say nothing
        ax.plot([], [], " ", label=f"{label} (spans the whole axis)")
        return
    (ax.axvspan if vertical else ax.axhspan)(lo, hi, **WINDOW_STYLE, zorder=0, label=label)
    for edge in (lo, hi):
        if a <= edge <= b:
            (ax.axvline if vertical else ax.axhline)(edge, color=WINDOW_STYLE["color"], linewidth=0.8, alpha=0.6,
                                                     zorder=0.6)
    (ax.set_xlim if vertical else ax.set_ylim)(a, b)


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
