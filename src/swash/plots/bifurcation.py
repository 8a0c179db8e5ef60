"""The figure of a bifurcation diagram (bifurcation.png)."""

from __future__ import annotations

import math

import numpy as np

from ..analyses.bifurcation import BifurcationDiagram
from .common import PRACTICAL_RANGE_DEG, add_displacement_axis, axis_label, display_value, figure, plain, scale, symbol


BAND_COLOR, BAND_ALPHA = "tab:orange", 0.22
BAND_GRID = 400
"""Grid cells per axis of the shading of the friction band (its edges are drawn from the traced curves)."""


def _friction_band(ax, diagram: BifurcationDiagram, factor: float) -> None:
    """Shade {(p, θ): |f(θ, p)| ≤ M_s} on a grid and draw the traced edges f = ±M_s."""
    from ..model import EquilibriumProblem

    d, name = diagram.design, diagram.param
    problem = EquilibriumProblem.for_design(d, 0.0 if diagram.omega is None else diagram.omega, name)
    p = np.linspace(*diagram.param_range, BAND_GRID)
    th = np.linspace(*diagram.theta_range, BAND_GRID)
    P, TH = np.meshgrid(p, th)
    with np.errstate(all="ignore"):
        f = np.asarray(problem.f(TH, P), dtype=float)
    static = P if name == "friction_static" else d.friction_static
    inside = np.where(np.isfinite(f) & (np.abs(f) <= static), 1.0, 0.0)
    ax.contourf(P * factor, np.degrees(TH), inside, levels=[0.5, 1.5], colors=[BAND_COLOR], alpha=BAND_ALPHA,
                zorder=0.5)
    for e in diagram.band_edges:
        ax.plot(e.param * factor, np.degrees(e.theta), color=BAND_COLOR, linewidth=0.9, zorder=1)


def plot_bifurcation(diagram: BifurcationDiagram, title: str, window: tuple[float, float] | None = None):
    """θ (deg) against the parameter: stable solid, unstable dashed, special points labelled.

    The band shaded is the practical range 0-30°, or ``window`` (θ_min, θ_max in rad: an
    operating window) when given.
    """
    name = diagram.param
    factor = scale(name)
    fig = figure(figsize=(8.0, 5.5), layout="constrained")
    ax = fig.add_subplot()
    band = PRACTICAL_RANGE_DEG if window is None else tuple(math.degrees(t) for t in window)
    band_label = ("practical range 0-30°" if window is None
                  else f"operating window {band[0]:.4g}-{band[1]:.4g}°")
    ax.axhspan(*band, color="0.9", zorder=0, label=band_label)
    for branch in diagram.branches:
        p, th, st = branch.param * factor, np.degrees(branch.theta), branch.stable
        cuts = np.flatnonzero(st[1:] != st[:-1]) + 1
        for lo, hi in zip(np.r_[0, cuts], np.r_[cuts, len(st)]):
            seg = slice(lo, min(hi + 1, len(st)))
            stable = bool(st[lo])
            ax.plot(p[seg], th[seg], color="tab:blue" if stable else "tab:red",
                    linestyle="-" if stable else "--", linewidth=1.8 if stable else 1.3)
    for p in diagram.degenerate:
        ax.axvline(p * factor, color="tab:purple", linewidth=2.5, alpha=0.5, zorder=1)
    if diagram.band_edges:
        _friction_band(ax, diagram, factor)
    styles = {"fold": ("o", "k", "fold"), "branch_point": ("s", "tab:green", "branch point")}
    for i, sp in enumerate(diagram.special_points):
        marker, color, word = styles[sp.type]
        x, y = sp.param * factor, math.degrees(sp.theta)
        ax.plot([x], [y], marker=marker, color=color, markersize=7, linestyle="none", zorder=5)
        above = i % 2 == 0  # alternate so that labels of nearby points do not overlap
        ax.annotate(f"{word}\n{display_value(name, sp.param)}, {y:.3g}°", (x, y), textcoords="offset points",
                    xytext=(8, 14 if above else -32), fontsize=8, color=color,
                    bbox={"boxstyle": "round,pad=0.2", "facecolor": "white", "edgecolor": "none", "alpha": 0.8})
    from matplotlib.lines import Line2D

    kinds = {s.type for s in diagram.special_points}
    handles = [
        Line2D([], [], color="tab:blue", linestyle="-", label="stable"),
        Line2D([], [], color="tab:red", linestyle="--", label="unstable"),
    ]
    if "fold" in kinds:
        handles.append(Line2D([], [], color="k", marker="o", linestyle="none", label="fold (saddle-node)"))
    if "branch_point" in kinds:
        handles.append(Line2D([], [], color="tab:green", marker="s", linestyle="none", label="branch point"))
    from matplotlib.patches import Patch

    if diagram.degenerate:
        handles.append(Line2D([], [], color="tab:purple", linewidth=2.5, alpha=0.5, label="every θ an equilibrium"))
    if diagram.band_edges:
        handles.append(Patch(color=BAND_COLOR, alpha=BAND_ALPHA, label="friction band: the plate rests anywhere here"))
        handles.append(Line2D([], [], color=BAND_COLOR, linewidth=0.9, label="band edge |f| = M_s"))
    handles.append(Patch(color="0.9", label=band_label))
    # below the axes, so that it hides no branch (those on the window's edge included)
    fig.legend(handles=handles, fontsize=8, loc="outside lower center", ncols=min(len(handles), 4), frameon=False)
    x_lo, x_hi = diagram.param_range[0] * factor, diagram.param_range[1] * factor
    pad = 0.015 * (x_hi - x_lo) if diagram.degenerate else 0.0  # a degenerate line on an edge stays visible
    ax.set_xlim(x_lo - pad, x_hi + pad)
    lo, hi = (math.degrees(t) for t in diagram.theta_range)
    margin = 0.03 * (hi - lo)  # so that branches on the window's edge (θ = ±180°) show
    edge = 89.95 if diagram.design.has_followers else math.inf  # tan θ of the displacement axis stays finite
    ax.set_ylim(max(lo - margin, -edge), min(hi + margin, edge))
    ax.set_xlabel(axis_label(name))
    ax.set_ylabel("swash angle θ [deg]")
    ax.grid(True, alpha=0.3)
    subtitle = "" if diagram.omega is None else f" at ω = {display_value('omega', diagram.omega)}"
    ax.set_title(f"{plain(title)}: equilibria against {symbol(name)}{subtitle}", fontsize=10)
    add_displacement_axis(ax, diagram.design, math.degrees(diagram.theta_range[1]))
    return fig
