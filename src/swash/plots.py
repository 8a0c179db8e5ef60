"""PNG figures. matplotlib is imported here only, by the commands that draw."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from .bifurcation import BifurcationDiagram
from .output import write_atomic

PRACTICAL_RANGE_DEG = (0.0, 30.0)
"""The swash angles used in practice, 0 to about π/6 (paper sec. 4.3)."""

DISPLAY = {
    # name: (label, factor from SI, unit)
    "omega": ("ω", 30.0 / math.pi, "rpm"),
    "lambda": ("λ", 1.0, ""),
    "l": ("l", 1e3, "mm"),
    "r": ("r", 1e3, "mm"),
    "k": ("k", 1.0, "N·m/rad"),
    "theta_bar": ("θ̄", 180.0 / math.pi, "deg"),
    "rho": ("ρ", 1.0, "kg·m²"),
    "mG": ("m_G", 1.0, "kg"),
    "mP": ("m_P", 1.0, "kg"),
    "moment": ("M", 1.0, "N·m"),
}
"""How people read each parameter: ω in rpm, θ̄ in degrees, lengths in mm."""


def display_value(name: str, value: float) -> str:
    label, factor, unit = DISPLAY[name]
    return f"{value * factor:.6g}" + (f" {unit}" if unit else "")


def axis_label(name: str) -> str:
    label, _, unit = DISPLAY[name]
    return f"{label} [{unit}]" if unit else label


def _figure(*args, **kwargs):
    from matplotlib.figure import Figure

    return Figure(*args, **kwargs)


def save_figure(fig, path: str | Path) -> None:
    """Render to PNG whole or not at all."""
    write_atomic(path, lambda tmp: fig.savefig(tmp, format="png", dpi=130))


def displacement_cc(theta, n: int, bore: float, r: float):
    """Displacement per revolution n π d²/4 · 2 r tan θ, in cc (MODEL.md)."""
    return n * math.pi * bore**2 / 4.0 * 2.0 * r * np.tan(theta) * 1e6


def plot_bifurcation(diagram: BifurcationDiagram, path: str | Path, title: str) -> None:
    """θ (deg) against the parameter: stable solid, unstable dashed, special points labelled."""
    name = diagram.param
    factor = DISPLAY[name][1]
    fig = _figure(figsize=(8.0, 5.5), layout="constrained")
    ax = fig.add_subplot()
    ax.axhspan(*PRACTICAL_RANGE_DEG, color="0.9", zorder=0, label="practical range 0-30°")
    for branch in diagram.branches:
        p, th, st = branch.param * factor, np.degrees(branch.theta), branch.stable
        cuts = np.flatnonzero(st[1:] != st[:-1]) + 1
        for lo, hi in zip(np.r_[0, cuts], np.r_[cuts, len(st)]):
            seg = slice(lo, min(hi + 1, len(st)))
            stable = bool(st[lo])
            ax.plot(p[seg], th[seg], color="tab:blue" if stable else "tab:red",
                    linestyle="-" if stable else "--", linewidth=1.8 if stable else 1.3)
    styles = {"fold": ("o", "k", "fold"), "branch_point": ("s", "tab:green", "branch point")}
    for i, sp in enumerate(diagram.special_points):
        marker, color, word = styles[sp.type]
        x, y = sp.param * factor, math.degrees(sp.theta)
        ax.plot([x], [y], marker=marker, color=color, markersize=7, linestyle="none", zorder=5)
        above = i % 2 == 0  # alternate so that labels of nearby points do not overlap
        ax.annotate(f"{word}\n{display_value(name, sp.param)}, {y:.3g}°", (x, y), textcoords="offset points",
                    xytext=(6, 8 if above else -26), fontsize=8, color=color)
    from matplotlib.lines import Line2D

    handles = [
        Line2D([], [], color="tab:blue", linestyle="-", label="stable"),
        Line2D([], [], color="tab:red", linestyle="--", label="unstable"),
        Line2D([], [], color="k", marker="o", linestyle="none", label="fold (saddle-node)"),
        Line2D([], [], color="tab:green", marker="s", linestyle="none", label="branch point"),
    ]
    from matplotlib.patches import Patch

    handles.append(Patch(color="0.9", label="practical range 0-30°"))
    ax.legend(handles=handles, fontsize=8, loc="best")
    ax.set_xlim(diagram.param_range[0] * factor, diagram.param_range[1] * factor)
    lo, hi = (math.degrees(t) for t in diagram.theta_range)
    margin = 0.03 * (hi - lo)  # so that branches on the window's edge (θ = ±180°) show
    ax.set_ylim(lo - margin, hi + margin)
    ax.set_xlabel(axis_label(name))
    ax.set_ylabel("swash angle θ [deg]")
    ax.grid(True, alpha=0.3)
    subtitle = "" if diagram.omega is None else f" at ω = {display_value('omega', diagram.omega)}"
    ax.set_title(f"{title}: equilibria against {DISPLAY[name][0]}{subtitle}", fontsize=10)
    d = diagram.design
    if d.bore is not None and d.has_followers:
        def forward(deg):
            return displacement_cc(np.radians(deg), d.n, d.bore, d.r)

        def inverse(cc):
            return np.degrees(np.arctan(np.asarray(cc) / displacement_cc(math.pi / 4, d.n, d.bore, d.r)))

        secondary = ax.secondary_yaxis("right", functions=(forward, inverse))
        secondary.set_ylabel("displacement [cc/rev]")
    save_figure(fig, path)
