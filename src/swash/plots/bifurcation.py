"""The figure of a bifurcation diagram (bifurcation.png)."""

from __future__ import annotations

import math

import numpy as np

from ..analyses.bifurcation import BifurcationDiagram
from ..model.parameters import design_value
from .common import (
    WINDOW_STYLE, add_displacement_axis, axis_label, display_value, figure, operating, plain, scale, symbol,
    window_label,
)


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
    for b in (b for e in diagram.band_edges for b in e.branches):
        ax.plot(b.param * factor, np.degrees(b.y[:, 0]), color=BAND_COLOR, linewidth=0.9, zorder=1)


SPECIAL_STYLES = {"fold": ("o", "k", "fold (saddle-node)"), "branch_point": ("s", "tab:green", "branch point")}
LISTED = 6
"""At most this many special points of a kind are listed in the legend (all are in special_points.csv)."""


def _special_points(ax, diagram: BifurcationDiagram, factor: float) -> list:
    """Markers on the curves, and one legend entry per kind listing where they are (no label on the data)."""
    from matplotlib.lines import Line2D

    handles = []
    for kind, (marker, color, word) in SPECIAL_STYLES.items():
        points = sorted((s for s in diagram.special_points if s.type == kind), key=lambda s: s.param)
        if not points:
            continue
        ax.plot([s.param * factor for s in points], [math.degrees(s.y[0]) for s in points], marker=marker,
                color=color, markersize=7, linestyle="none", zorder=5)
        where = [f"{display_value(diagram.param, s.param)} ({math.degrees(s.y[0]):.3g}°)" for s in points[:LISTED]]
        more = f" and {len(points) - LISTED} more" if len(points) > LISTED else ""
        handles.append(Line2D([], [], color=color, marker=marker, linestyle="none",
                              label=f"{word} at {', '.join(where)}{more}"))
    return handles


def _design_marks(ax, diagram: BifurcationDiagram, factor: float, env) -> list:
    """The operating point on the parameter's axis: the envelope's speeds in ω, else the design's own value."""
    from matplotlib.lines import Line2D

    style = {"color": "tab:green", "linestyle": (0, (5, 2)), "linewidth": 1.1, "zorder": 1.5}
    name = diagram.param
    if name == "omega":
        values = [w for w in (env.omega_min, env.omega_max) if w > 0.0]
        label = f"operating speeds {' to '.join(display_value('omega', w) for w in values)}"
    else:
        value = design_value(diagram.design, name)
        values = [] if value is None else [value]
        label = f"the design's {symbol(name)} = {display_value(name, value)}" if values else ""
    lo, hi = diagram.param_range
    values = [v for v in values if lo <= v <= hi]
    for v in values:
        ax.axvline(v * factor, **style)
    return [Line2D([], [], **style, label=label)] if values else []


def plot_bifurcation(diagram: BifurcationDiagram, title: str, window: tuple[float, float] | None = None):
    """θ (deg) against the parameter: stable solid, unstable dashed, special points marked and listed.

    The band shaded is the spec's operating window ([operating] theta_min..theta_max, else the default
    0-30°), or ``window`` (θ_min, θ_max in rad) when given; the operating point is marked on the
    parameter's axis.
    """
    from dataclasses import replace as with_window

    name = diagram.param
    factor = scale(name)
    fig = figure(figsize=(8.0, 5.5), layout="constrained")
    ax = fig.add_subplot()
    env = operating(diagram.source)
    if window is not None:
        env = with_window(env, theta_min=window[0], theta_max=window[1], source="theta: options")
    band = (math.degrees(env.theta_min), math.degrees(env.theta_max))
    band_label = window_label(env)
    ax.axhspan(*band, color=WINDOW_STYLE["color"], alpha=WINDOW_STYLE["alpha"], linewidth=0, zorder=0)
    for branch in diagram.branches:
        p, th, st = branch.param * factor, np.degrees(branch.y[:, 0]), branch.stable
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
    marks = _special_points(ax, diagram, factor) + _design_marks(ax, diagram, factor, env)
    from matplotlib.lines import Line2D

    handles = [
        Line2D([], [], color="tab:blue", linestyle="-", label="stable"),
        Line2D([], [], color="tab:red", linestyle="--", label="unstable"),
    ]
    from matplotlib.patches import Patch

    if diagram.degenerate:
        handles.append(Line2D([], [], color="tab:purple", linewidth=2.5, alpha=0.5, label="every θ an equilibrium"))
    if diagram.band_edges:
        handles.append(Patch(color=BAND_COLOR, alpha=BAND_ALPHA, label="friction band: the plate rests anywhere here"))
        handles.append(Line2D([], [], color=BAND_COLOR, linewidth=0.9, label="band edge |f| = M_s"))
    handles.append(Patch(color=WINDOW_STYLE["color"], alpha=2 * WINDOW_STYLE["alpha"], label=band_label))
    # below the axes, so that it hides no branch (those on the window's edge included); the special
    # points are listed there rather than labelled on the curves
    fig.legend(handles=handles + marks, fontsize=8, loc="outside lower center", ncols=2 if marks else min(len(handles), 4),
               frameon=False)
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
