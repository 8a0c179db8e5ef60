"""PNG figures. matplotlib is imported here only, by the commands that draw."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from .bifurcation import BifurcationDiagram
from .output import write_atomic
from .units import RPM

PRACTICAL_RANGE_DEG = (0.0, 30.0)
"""The swash angles used in practice, 0 to about π/6 (paper sec. 4.3)."""

DISPLAY = {
    # name: (label, factor from SI, unit)
    "omega": ("ω", 1.0 / RPM, "rpm"),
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

    handles.append(Patch(color="0.9", label="practical range 0-30°"))
    # below the axes, so that it hides no branch (those on the window's edge included)
    fig.legend(handles=handles, fontsize=8, loc="outside lower center", ncols=len(handles), frameon=False)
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
        # tan θ crowds ticks near ±90°: place them over the useful strokes, 0 to 60°
        from matplotlib.ticker import MaxNLocator

        top = float(forward(min(60.0, math.degrees(diagram.theta_range[1]))))
        ticks = [v for v in MaxNLocator(6).tick_values(0.0, top) if 0.0 <= v <= top]
        secondary.set_yticks(ticks)
        secondary.set_ylabel("displacement [cc/rev]")
    save_figure(fig, path)


def plot_trajectories(runs, path: str | Path, title: str) -> None:
    """θ (deg) against t with θ̄ and the predicted final equilibrium, ω(t) in rpm, and the phase portrait."""
    fig = _figure(figsize=(11.0, 7.0), layout="constrained")
    grid = fig.add_gridspec(2, 2, height_ratios=(2.2, 1.0))
    ax_t = fig.add_subplot(grid[0, 0])
    ax_p = fig.add_subplot(grid[:, 1])
    ax_w = fig.add_subplot(grid[1, 0], sharex=ax_t)
    many = len(runs) > 1
    cmap = None
    if many:
        from matplotlib import colormaps

        cmap = colormaps["viridis"]
    for i, run in enumerate(runs):
        color = cmap(i / max(1, len(runs) - 1)) if many else "tab:blue"
        width = 0.8 if many else 1.6
        ax_t.plot(run.t, np.degrees(run.theta), color=color, linewidth=width)
        ax_p.plot(np.degrees(run.theta), np.degrees(run.theta_dot), color=color, linewidth=width)
        ax_p.plot([math.degrees(run.theta[0])], [math.degrees(run.theta_dot[0])], "o", color=color, markersize=3)
    if many:
        from matplotlib.cm import ScalarMappable
        from matplotlib.colors import Normalize

        starts = [math.degrees(r.theta0) for r in runs]
        bar = fig.colorbar(ScalarMappable(Normalize(min(starts), max(starts)), cmap), ax=ax_p, shrink=0.6)
        bar.set_label("θ(0) [deg]")
    first = runs[0]
    ax_t.axhline(math.degrees(first.design.theta_bar), color="0.4", linestyle=":", label="θ̄ (spring neutral angle)")
    if first.stops is not None:
        for j, s in enumerate(v for v in first.stops if math.isfinite(v)):
            ax_t.axhline(math.degrees(s), color="k", linestyle="-", linewidth=2.0, alpha=0.6,
                         label="stroke stop" if j == 0 else None)
            ax_p.axvline(math.degrees(s), color="k", linewidth=2.0, alpha=0.6)
    finals = sorted({round(r.summary.equilibrium, 12) for r in runs if r.summary.equilibrium is not None})
    for j, eq in enumerate(finals):
        ax_t.axhline(math.degrees(eq), color="tab:green", linestyle="--", linewidth=1.0,
                     label="predicted equilibrium at the final ω" if j == 0 else None)
        ax_p.plot([math.degrees(eq)], [0.0], marker="*", color="tab:green", markersize=12, linestyle="none")
    for run in runs:
        s = run.summary
        if s.branch_lost_time is not None and s.tracked is None:
            ax_t.axvline(s.branch_lost_time, color="tab:red", linestyle="-.", linewidth=1.0,
                         label=f"equilibrium branch lost at {s.branch_lost_speed / RPM:.6g} rpm")
            break
    ax_t.set_ylabel("θ [deg]")
    ax_t.grid(True, alpha=0.3)
    ax_t.legend(fontsize=8, loc="best")
    ax_t.set_title(f"{title}: swash angle", fontsize=10)
    ax_w.plot(first.t, first.omega / RPM, color="tab:orange")
    ax_w.set_xlabel("t [s]")
    ax_w.set_ylabel("ω [rpm]")
    ax_w.grid(True, alpha=0.3)
    ax_p.set_xlabel("θ [deg]")
    ax_p.set_ylabel("θ' [deg/s]")
    ax_p.set_title("phase portrait (★ predicted equilibrium)", fontsize=10)
    ax_p.grid(True, alpha=0.3)
    save_figure(fig, path)
