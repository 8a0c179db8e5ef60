"""The figures of `swash loop`: loop.png (the steady-state search, the characteristic with its folds and
Hopf points, or a step response in four panels) and bode.png (the linear model's displacement per command)."""

from __future__ import annotations

import math

import numpy as np

from ..analyses.loop.result import LoopResult
from ..analyses.loop.steady import shown
from ..model.gas_cycle import displacement
from ..model.units import BAR, CM3, G_PER_S, MM2, RPM
from .common import figure as new_figure
from .common import plain

WINDOW = {"color": "tab:green", "alpha": 0.07}


def _command_axis(r: LoopResult, name: str) -> tuple[float, str]:
    """(factor, label) of a swept input's axis in the unit people read."""
    return {"current": (1.0, "ECV current I [A]"), "area": (1.0 / MM2, "valve area A_v [mm²]"),
            "omega": (1.0 / RPM, "shaft speed ω [rpm]"), "suction": (1.0 / BAR, "suction pressure Ps [bar]"),
            "inflow": (1.0 / G_PER_S, "evaporator inflow ṁ_e [g/s]")}[name]


def _cc(theta, r: LoopResult):
    d = r.design
    return displacement(theta, d.n, d.bore, d.r) / CM3


def _title(r: LoopResult) -> str:
    w = r.inputs["omega"] / RPM
    u = r.inputs[r.command_name]
    command = f"{u:.4g} A" if r.command_name == "current" else f"{u / MM2:.4g} mm²"
    return f"{plain(r.source.title)}: crankcase loop at {w:.6g} rpm, {r.command_name} {command}"


def figure(r: LoopResult):
    """The characteristic with a sweep, the step response with a step, else the steady-state search."""
    if r.sweep is not None:
        return sweep_figure(r)
    if r.step is not None:
        return step_figure(r)
    return search_figure(r)


def _segments(x, y, stable):
    """Runs of equal stability, each extended by one point so that the line is unbroken."""
    cuts = np.flatnonzero(stable[1:] != stable[:-1]) + 1
    for lo, hi in zip(np.r_[0, cuts], np.r_[cuts, len(stable)]):
        seg = slice(lo, min(hi + 1, len(stable)))
        yield x[seg], y[seg], bool(stable[lo])


def _band(ax, sp, factor: float, color) -> None:
    """The friction band's edges at one speed, dotted, shaded between where each is one monotone branch."""
    for e in sp.edges:
        for b in e.branches:
            ax.plot(b.param * factor, b.outputs[:, 3] / CM3, color=color, linestyle=":", linewidth=1.1)
    if len(sp.edges) != 2 or not all(e.branches for e in sp.edges):
        return
    pairs = []
    for e in sp.edges:  # each edge's longest stable run, where the plate rests
        b = max(e.branches, key=lambda b: int(np.sum(b.stable)))
        param, volume = b.param[b.stable], b.outputs[b.stable, 3] / CM3
        order = np.argsort(param)
        if len(order) < 2 or np.any(np.diff(param[order]) <= 0.0):
            return
        pairs.append((param[order], volume[order]))
    (pu, xu), (pd, xd) = pairs
    grid = np.linspace(max(pu[0], pd[0]), min(pu[-1], pd[-1]), 400)
    if grid[-1] > grid[0]:
        ax.fill_between(grid * factor, np.interp(grid, pu, xu), np.interp(grid, pd, xd), color=color, alpha=0.15,
                        linewidth=0)


def search_figure(r: LoopResult):
    """Left: the crankcase's net inflow N(θ) = blow-by + valve − bleed on the control curve (the plate at rest):
    each zero is a steady state; right: the crankcase pressure that holds each θ, with the steady states."""
    fig = new_figure(figsize=(11.5, 5.6))
    grid = fig.add_gridspec(1, 2, left=0.07, right=0.98, bottom=0.12, top=0.86, wspace=0.25)
    ax_n, ax_p = fig.add_subplot(grid[0, 0]), fig.add_subplot(grid[0, 1])
    sc = r.scan
    deg = np.degrees(sc.theta)
    lo, hi = (math.degrees(v) for v in r.window)
    ax_n.plot(deg, sc.residual / G_PER_S, color="tab:blue", linewidth=1.6, label="N(θ) = blow-by + valve − bleed")
    ax_n.axhline(0.0, color="0.3", linewidth=0.9)
    ax_p.plot(deg, sc.crankcase / BAR, color="tab:purple", linewidth=1.6, label="Pc that holds θ (plate at rest)")
    if np.any(np.isfinite(sc.suction)) and len(r.states) and len(r.states[0].y) > 3:
        ax_p.plot(deg, sc.suction / BAR, color="tab:orange", linewidth=1.3, label="Ps of the suction balance")
    for ax in (ax_n, ax_p):
        ax.axvspan(lo, hi, **WINDOW, label=f"window {lo:.4g}°-{hi:.4g}°")
        ax.grid(True, alpha=0.3)
        ax.set_xlabel("swash angle θ [deg]")
        ax.set_xlim(deg[0], deg[-1])
    for s in r.states:
        style = {"marker": "o", "markersize": 7, "linestyle": "none", "zorder": 5,
                 "color": "k" if s.stable else "tab:red", "markerfacecolor": "k" if s.stable else "white"}
        word = "stable" if s.stable else "unstable"
        ax_n.plot([math.degrees(s.theta)], [0.0], **style)
        ax_p.plot([math.degrees(s.theta)], [s.crankcase / BAR], **style)
        ax_p.annotate(f"{math.degrees(s.theta):.4g}°, {s.crankcase / BAR:.4g} bar ({word})",
                      (math.degrees(s.theta), s.crankcase / BAR), textcoords="offset points", xytext=(8, 8),
                      fontsize=8)
    finite = sc.residual[np.isfinite(sc.residual)] / G_PER_S
    if finite.size:
        span = np.percentile(np.abs(finite), 95) or 1.0
        ax_n.set_ylim(-1.2 * span, 1.2 * span)  # the far ends of the range may dwarf the zeros
    pcs = sc.crankcase[np.isfinite(sc.crankcase)] / BAR
    if pcs.size:
        ax_p.set_ylim(max(0.0, np.percentile(pcs, 2) - 1.0), min(np.percentile(pcs, 98) + 1.0, 2 * r.design.discharge / BAR))
    ax_n.set_ylabel("net flow into the crankcase [g/s]")
    ax_p.set_ylabel("pressure [bar]")
    ax_n.legend(fontsize=8, loc="best")
    ax_p.legend(fontsize=8, loc="best")
    fig.suptitle(_title(r) + f"\n{plain(r.message)}", fontsize=10.5)
    return fig


def sweep_figure(r: LoopResult):
    """Left: displacement against the swept input, one line per speed (stable solid, unstable dashed), folds
    and Hopf points marked, the window's displacements shaded; right: Pc (and Ps) along the same branches."""
    from matplotlib import colormaps

    sw = r.sweep
    fig = new_figure(figsize=(11.5, 6.2))
    grid = fig.add_gridspec(1, 2, width_ratios=(1.4, 1.0), left=0.065, right=0.98, bottom=0.11, top=0.87, wspace=0.24)
    ax, ax_p = fig.add_subplot(grid[0, 0]), fig.add_subplot(grid[0, 1])
    factor, label = _command_axis(r, sw.param)
    cmap = colormaps["viridis"]
    n = len(sw.speeds)
    for i, sp in enumerate(sw.speeds):
        color = cmap(0.85 * i / max(n - 1, 1))
        for k, b in enumerate(sp.branches):
            x = b.param * factor
            for xs, ys, stable in _segments(x, b.outputs[:, 3] / CM3, b.stable):
                name = "steady states" if sw.param == "omega" else f"{sp.omega / RPM:.5g} rpm"
                ax.plot(xs, ys, color=color, linestyle="-" if stable else "--", linewidth=1.9 if stable else 1.2,
                        label=name if k == 0 and stable else None)
            for xs, ys, stable in _segments(x, b.y[:, 2] / BAR, b.stable):
                ax_p.plot(xs, ys, color=color, linestyle="-" if stable else "--", linewidth=1.6 if stable else 1.0)
            if b.y.shape[1] > 3:
                for xs, ys, stable in _segments(x, b.y[:, 3] / BAR, b.stable):
                    ax_p.plot(xs, ys, color=color, linestyle="-" if stable else "--", linewidth=1.0, alpha=0.55)
        _band(ax, sp, factor, color)
    for s in sw.folds + sw.hopf:
        fold = s.type == "fold"
        style = {"marker": "o" if fold else "D", "color": "k" if fold else "tab:red", "markersize": 6 if fold else 7,
                 "linestyle": "none", "zorder": 6}
        ax.plot([s.param * factor], [s.values["displacement"] / CM3], **style)
        ax_p.plot([s.param * factor], [s.y[2] / BAR], **style)
    lo, hi = (_cc(v, r) for v in r.window)
    stable = [v for sp in sw.speeds for b in sp.branches for v in b.outputs[b.stable, 3] / CM3]
    top = 1.15 * max([hi] + stable)
    ax.set_ylim(-0.03 * top, top)  # unstable branches beyond (up to the model's top) run off the axes
    ax.axhspan(lo, hi, **WINDOW, label=f"window {math.degrees(r.window[0]):.4g}°-{math.degrees(r.window[1]):.4g}°")
    from matplotlib.lines import Line2D

    handles, labels = ax.get_legend_handles_labels()
    extra = [Line2D([], [], color="0.3", linestyle="--", label="unstable"),
             Line2D([], [], marker="o", color="k", linestyle="none", label="fold" + _listed(sw.folds, sw.param)),
             Line2D([], [], marker="D", color="tab:red", linestyle="none",
                    label="Hopf (hunting)" + _listed(sw.hopf, sw.param))]
    if any(sp.edges for sp in sw.speeds):
        extra.append(Line2D([], [], color="0.3", linestyle=":", label="friction band: upper edge destroking, "
                                                                       "lower upstroking"))
    ax.legend(handles=handles + extra, fontsize=8, loc="best")
    ax.set_xlabel(label)
    ax.set_ylabel("displacement [cm³/rev]")
    ax_p.set_xlabel(label)
    ax_p.set_ylabel("Pc [bar]" + (" (thin: Ps)" if sw.speeds and any(b.y.shape[1] > 3 for b in sw.speeds[0].branches)
                                 else ""))
    for a in (ax, ax_p):
        a.grid(True, alpha=0.3)
        a.set_xlim(min(sw.span) * factor, max(sw.span) * factor)
    found = f"{len(sw.folds)} fold{'s' * (len(sw.folds) != 1)}, {len(sw.hopf)} Hopf point{'s' * (len(sw.hopf) != 1)}"
    fig.suptitle(f"{plain(r.source.title)}: the loop's characteristic along {sw.param}\n{found}", fontsize=10.5)
    return fig


def _listed(points, name: str, most: int = 3) -> str:
    """Where the special points are, for the legend (not labels on the curves): " at 1.2 A (3.4 Hz), ..."."""
    if not points:
        return ""
    words = [_input(name, s.param) + ("" if s.type == "fold" else f" ({s.values['frequency'] / (2 * math.pi):.3g} Hz)")
             for s in sorted(points, key=lambda s: s.param)[:most]]
    return " at " + ", ".join(words) + (f" and {len(points) - most} more" if len(points) > most else "")


def step_figure(r: LoopResult):
    """Four panels over time: θ, Pc, Ps and the displacement, with the steady states at U0 and U1 dashed and
    the rise and settling times marked on the displacement."""
    st = r.step
    fig = new_figure(figsize=(11.5, 7.2))
    grid = fig.add_gridspec(2, 2, left=0.075, right=0.98, bottom=0.08, top=0.88, wspace=0.22, hspace=0.28)
    axes = [fig.add_subplot(grid[i, j]) for i in range(2) for j in range(2)]
    t = st.t
    series = [(np.degrees(st.y[:, 0]), "swash angle θ [deg]", lambda s: math.degrees(s.theta)),
              (st.y[:, 2] / BAR, "crankcase Pc [bar]", lambda s: s.crankcase / BAR),
              (st.outputs[:, 2] / BAR, "suction Ps [bar]" + ("" if st.y.shape[1] > 3 else " (given)"),
               lambda s: s.suction / BAR),
              (st.outputs[:, 3] / CM3, "displacement [cm³/rev]", lambda s: s.displacement / CM3)]
    for ax, (values, label, of) in zip(axes, series):
        ax.plot(t, values, color="tab:blue", linewidth=1.6)
        ax.axhline(of(st.initial), color="0.45", linestyle=":", linewidth=1.0, label="steady at U0")
        if st.target is not None:
            ax.axhline(of(st.target), color="tab:green", linestyle="--", linewidth=1.0, label="band edge at U1" if r.design.friction_static else "steady at U1")
        ax.set_ylabel(label)
        ax.set_xlabel("time t [s]")
        ax.set_xlim(t[0], t[-1])
        ax.grid(True, alpha=0.3)
        ax.ticklabel_format(axis="y", useOffset=False)
    axes[0].axhspan(*(math.degrees(v) for v in r.window), **WINDOW, label="window")
    axes[0].set_ylim(np.degrees(st.y[:, 0]).min() - 0.5, np.degrees(st.y[:, 0]).max() + 0.5)
    axes[0].legend(fontsize=8, loc="best")
    ax = axes[3]
    for when, what in ((st.settling_time, "settled (2 %)"),):
        if when is not None:
            ax.axvline(when, color="tab:red", linewidth=0.9, linestyle="-.", label=f"{what} {when:.3g} s")
    if st.rise_time is not None:
        x = st.outputs[:, 3] / CM3
        x0, x1 = st.initial.displacement / CM3, (x[-1] if st.target is None else st.target.displacement / CM3)
        levels = [x0 + f * (x1 - x0) for f in (0.1, 0.9)]
        times = [float(np.interp(v, x if x1 > x0 else x[::-1], t if x1 > x0 else t[::-1])) for v in levels]
        ax.plot(times, levels, marker="|", markersize=12, color="tab:orange", linestyle="none",
                label=f"10 % and 90 %: rise {st.rise_time:.3g} s")
    over = "-" if st.overshoot is None else ("0" if st.overshoot == 0.0 else f"{st.overshoot * 100:.3g} %")
    ax.plot([], [], " ", label=f"overshoot {over}")
    ax.legend(fontsize=8, loc="best")
    fig.suptitle(f"{plain(r.source.title)}: step of {st.param} {_input(st.param, st.start)} → "
                 f"{_input(st.param, st.stop)} at t = 0, {st.plate} plate", fontsize=10.5)
    return fig


def _input(name: str, value: float) -> str:
    return shown(name, value)


def bode_figure(r: LoopResult):
    """|G(iω)| and its phase of the displacement per command, the modes' frequencies marked."""
    lin = r.linear
    fig = new_figure(figsize=(9.5, 6.6))
    grid = fig.add_gridspec(2, 1, left=0.1, right=0.97, bottom=0.09, top=0.9, hspace=0.12)
    ax_m, ax_p = fig.add_subplot(grid[0]), fig.add_subplot(grid[1])
    hz = lin.frequency / (2.0 * math.pi)
    unit = "A" if r.command_name == "current" else "mm²"
    per = 1.0 / CM3 if r.command_name == "current" else MM2 / CM3
    ax_m.loglog(hz, np.abs(lin.response) * per, color="tab:blue", linewidth=1.6)
    ax_p.semilogx(hz, np.degrees(np.unwrap(np.angle(lin.response))), color="tab:blue", linewidth=1.6)
    for m in lin.state.modes:
        for ax in (ax_m, ax_p):
            ax.axvline(m.natural_frequency / (2.0 * math.pi), color="0.5", linestyle=":", linewidth=0.9)
    ax_m.set_ylabel(f"|displacement / command| [cm³/rev per {unit}]")
    ax_p.set_ylabel("phase [deg]")
    ax_p.set_xlabel("frequency [Hz] (dotted: the modes' natural frequencies)")
    for ax in (ax_m, ax_p):
        ax.grid(True, which="both", alpha=0.3)
        ax.set_xlim(hz[0], hz[-1])
    ax_m.tick_params(labelbottom=False)
    s = lin.state
    fig.suptitle(f"{_title(r)}\nlinear model at θ = {math.degrees(s.theta):.4g}°, Pc = {s.crankcase / BAR:.4g} bar: "
                 f"DC gain {lin.dc_gain * per:.4g} cm³/rev per {unit}", fontsize=10.5)
    return fig
