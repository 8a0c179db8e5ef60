"""The figure of the periodic orbit (periodic.png): one period of the ripple and the torque with
the Floquet multipliers, or along a sweep the ripple and max |μ| with the special points."""

from __future__ import annotations

import math

import numpy as np

from ..analyses.periodic import PeriodicResult
from ..model.units import BAR, RPM
from .common import figure as new_figure
from .common import operating, plain, window_band, window_label

SPECIAL_WORDS = {"fold": "fold", "period_doubling": "period doubling", "neimark_sacker": "Neimark-Sacker"}
SPECIAL_COLORS = {"fold": "tab:red", "period_doubling": "tab:purple", "neimark_sacker": "tab:orange"}


def _at(result: PeriodicResult) -> str:
    return f"{result.omega / RPM:.6g} rpm, Pc = {result.crankcase / BAR:.4g} bar"


def figure(result: PeriodicResult):
    """The sweep figure with a sweep, else the figure of the one orbit."""
    if result.sweep is not None:
        return sweep_figure(result)
    return orbit_figure(result)


def orbit_figure(result: PeriodicResult):
    """Left: θ over one period against the shaft angle (mean, averaged equilibrium, extremes) and
    the shaft torque (mean); right: the multipliers in the complex plane with the unit circle."""
    fig = new_figure(figsize=(11.5, 6.4))
    grid = fig.add_gridspec(2, 2, width_ratios=(1.9, 1.0), left=0.075, right=0.975, bottom=0.1, top=0.87,
                            wspace=0.28, hspace=0.12)
    ax_t = fig.add_subplot(grid[0, 0])
    ax_q = fig.add_subplot(grid[1, 0], sharex=ax_t)
    ax_m = fig.add_subplot(grid[:, 1])
    o, c = result.orbit, result.curve
    title = f"{plain(result.source.title)}: periodic orbit at {_at(result)}"
    if o is None or c is None:
        for ax in (ax_t, ax_q, ax_m):
            ax.set_axis_off()
        fig.suptitle(title, fontsize=11)
        fig.text(0.5, 0.5, plain(result.message), ha="center", va="center", wrap=True, fontsize=10)
        return fig
    phi = np.degrees(c.phi)
    ax_t.plot(phi, np.degrees(c.theta), color="tab:blue", linewidth=1.8, label="θ on the orbit")
    ax_t.axhline(math.degrees(o.theta_mean), color="tab:blue", linestyle=":", linewidth=1.0,
                 label=f"mean {math.degrees(o.theta_mean):.6g}°")
    if o.averaged_equilibrium is not None:
        ax_t.axhline(math.degrees(o.averaged_equilibrium), color="0.35", linestyle="--", linewidth=1.0,
                     label=f"averaged equilibrium {math.degrees(o.averaged_equilibrium):.6g}°")
    for at, value, marker in ((o.theta_min_phi, o.theta_min, "v"), (o.theta_max_phi, o.theta_max, "^")):
        ax_t.plot([math.degrees(at)], [math.degrees(value)], marker=marker, color="k", linestyle="none", markersize=6)
    env = operating(result.source)
    window_band(ax_t, math.degrees(env.theta_min), math.degrees(env.theta_max), window_label(env))
    ax_t.set_ylabel("swash angle θ [deg]")
    ax_t.ticklabel_format(axis="y", useOffset=False)  # the angle itself on the ticks, however small the ripple
    ax_t.set_title(f"ripple {math.degrees(o.ripple):.4g}° peak to peak", fontsize=9.5)
    ax_t.legend(fontsize=8, loc="best")
    ax_t.grid(True, alpha=0.3)
    ax_t.tick_params(labelbottom=False)
    ax_q.plot(phi, c.torque, color="tab:green", linewidth=1.6, label="shaft torque")
    ax_q.axhline(o.mean_torque, color="tab:green", linestyle=":", linewidth=1.0, label=f"mean {o.mean_torque:.4g} N·m")
    ax_q.set_ylabel("shaft torque [N·m]")
    ax_q.set_xlabel(f"shaft angle φ [deg] over one period 360°/n = {360.0 / result.design.n:.4g}°")
    ax_q.set_xlim(phi[0], phi[-1])
    ax_q.set_title(f"peak to peak {o.torque_peak_to_peak:.4g} N·m", fontsize=9.5)
    ax_q.legend(fontsize=8, loc="best")
    ax_q.grid(True, alpha=0.3)
    _multipliers(ax_m, o.multipliers, o.stable)
    fig.suptitle(title, fontsize=11)
    return fig


def _multipliers(ax, mu: np.ndarray, stable: bool) -> None:
    s = np.linspace(0.0, 2.0 * math.pi, 361)
    ax.plot(np.cos(s), np.sin(s), color="0.5", linewidth=1.0, label="|μ| = 1")
    ax.axhline(0.0, color="0.8", linewidth=0.8)
    ax.axvline(0.0, color="0.8", linewidth=0.8)
    color = "tab:blue" if stable else "tab:red"
    ax.plot(mu.real, mu.imag, marker="x", color=color, markersize=10, markeredgewidth=2.0, linestyle="none",
            label="multipliers (" + ("stable" if stable else "unstable") + ")")
    reach = max(1.15, 1.1 * float(np.max(np.abs(mu))))
    ax.set_xlim(-reach, reach)
    ax.set_ylim(-reach, reach)
    ax.set_aspect("equal")
    ax.set_xlabel("Re μ")
    ax.set_ylabel("Im μ")
    ax.set_title(f"Floquet multipliers, max |μ| = {float(np.max(np.abs(mu))):.4g}", fontsize=9.5)
    ax.legend(fontsize=8, loc="lower left")
    ax.grid(True, alpha=0.3)


def sweep_figure(result: PeriodicResult):
    """Along the swept parameter: θ mean with its extremes and the averaged equilibrium; the ripple;
    max |μ| with the stability limit; special points marked on every panel."""
    sw = result.sweep
    fig = new_figure(figsize=(11.5, 7.6))
    grid = fig.add_gridspec(3, 1, left=0.08, right=0.975, bottom=0.08, top=0.9, hspace=0.12)
    axes = [fig.add_subplot(grid[i, 0]) for i in range(3)]
    for ax in axes[1:]:
        ax.sharex(axes[0])
    if sw.param == "omega":
        unit, scale, label = "rpm", RPM, f"shaft speed [rpm] (Pc = {result.crankcase / BAR:.4g} bar)"
    else:
        unit, scale, label = "bar", BAR, f"crankcase pressure Pc [bar] (at {result.omega / RPM:.6g} rpm)"
    pts = sw.points
    x = np.array([getattr(p, sw.param) for p in pts]) / scale
    mean = np.degrees([p.theta_mean for p in pts])
    lo, hi = np.degrees([p.theta_min for p in pts]), np.degrees([p.theta_max for p in pts])
    avg = np.array([np.nan if p.averaged_equilibrium is None else math.degrees(p.averaged_equilibrium) for p in pts])
    stable = np.array([p.stable for p in pts], dtype=bool)
    ax = axes[0]
    ax.fill_between(x, lo, hi, color="tab:blue", alpha=0.25, linewidth=0, label="θ min to max on the orbit")
    ax.plot(x, mean, color="tab:blue", linewidth=1.6, label="θ mean over a period")
    ax.plot(x, avg, color="0.3", linestyle="--", linewidth=1.0, label="averaged equilibrium")
    ax.set_ylabel("θ [deg]")
    env = operating(result.source)
    window_band(ax, math.degrees(env.theta_min), math.degrees(env.theta_max), window_label(env))
    ax.legend(fontsize=8, loc="best")
    ripple = hi - lo
    axes[1].plot(x, ripple, color="tab:blue", linewidth=1.6)
    axes[1].set_ylabel("ripple θmax − θmin [deg]")
    if len(ripple) and np.all(ripple > 0) and ripple.max() > 20.0 * ripple.min():
        axes[1].set_yscale("log")
    mu = np.array([p.max_abs_multiplier for p in pts])
    axes[2].plot(x, mu, color="tab:blue", linewidth=1.6, label="max |μ|")
    if np.any(~stable):
        axes[2].plot(x[~stable], mu[~stable], color="tab:red", linestyle="none", marker=".", markersize=4,
                     label="unstable orbit")
    axes[2].axhline(1.0, color="tab:red", linestyle=":", linewidth=1.0, label="|μ| = 1: stability limit")
    axes[2].set_ylabel("max |μ|")
    axes[2].set_xlabel(label)
    axes[2].legend(fontsize=8, loc="best")
    for j, s in enumerate(sw.special_points):  # named in the top panel's legend, not labelled over the data
        at = s.param / scale
        color = SPECIAL_COLORS.get(s.type, "k")
        for a in axes:
            a.axvline(at, color=color, linewidth=1.0, alpha=0.8,
                      label=f"{SPECIAL_WORDS.get(s.type, s.type)} at {at:.5g} {unit}" if a is axes[0] else None)
    if sw.special_points:
        axes[0].legend(fontsize=8, loc="best")
    for a in axes:
        a.grid(True, alpha=0.3)
    for a in axes[:-1]:
        a.tick_params(labelbottom=False)
    verdict = "stable orbits over the sweep" if result.stable else result.message
    fig.suptitle(f"{plain(result.source.title)}: periodic orbit along {sw.param} — {plain(verdict)}", fontsize=11)
    return fig
