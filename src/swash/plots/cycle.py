"""The figure of one revolution of the gas cycle (cycle.png)."""

from __future__ import annotations

import math

import numpy as np

from ..analyses.cycle import CycleResult
from ..model.units import BAR, CM3, KW, RPM
from .common import figure as new_figure
from .common import plain

SOURCES = {"option": "--crankcase", "spec": "spec", "balance": "balance P*"}


def _title(result: CycleResult, title: str) -> str:
    pc = result.crankcase / BAR
    where = ("= P*, the gas alone holds θ" if result.crankcase_source == "balance"
             else f"({SOURCES[result.crankcase_source]}; P* = {result.balance_pressure / BAR:.4g} bar)")
    return (f"{plain(title)}: one revolution at θ = {math.degrees(result.theta):.4g}°, "
            f"Pc = {pc:.4g} bar {where}")


def _pv_loop(ax, result: CycleResult) -> None:
    d = result.design
    V, p = result.volume / CM3, result.pressure / BAR
    still = float(V.max() - V.min()) <= 1e-9 * float(V.max())  # zero stroke: one point
    ax.plot(V, p, color="tab:blue", linewidth=1.8, marker="o" if still else None, markevery=[0] if still else None,
            label="cylinder 1")
    for value, name, color, above in ((d.discharge, "Pd", "tab:red", True), (d.suction, "Ps", "tab:green", False)):
        ax.axhline(value / BAR, color=color, linestyle=":", linewidth=1.0)
        ax.annotate(f"{name} = {value / BAR:.4g} bar", (0.6, value / BAR), xycoords=("axes fraction", "data"),
                    xytext=(0, 3 if above else -3), textcoords="offset points", ha="center",
                    va="bottom" if above else "top", fontsize=8, color=color)
    ax.axhline(result.crankcase / BAR, color="0.3", linestyle=(0, (1, 2)), linewidth=1.1,
               label=f"Pc = {result.crankcase / BAR:.4g} bar (crankcase)")
    lo, hi = float(d.clearance) / CM3, result.volume_bdc / CM3
    if hi > lo * (1.0 + 1e-9):
        for at, word, side in ((lo, "TDC", "left"), (hi, "BDC", "right")):
            ax.axvline(at, color="0.6", linewidth=0.8)
            ax.annotate(word, (at, 0.985), xycoords=("data", "axes fraction"), xytext=(3 if side == "left" else -3, 0),
                        textcoords="offset points", fontsize=8, color="0.4", va="top", ha=side)
    if result.flows:
        from ..model import gas as gm
        from ..model.gas_load import cycle_of

        g = cycle_of(d)
        for phi, word, marker in ((result.suction_opens, "suction opens", "v"),
                                  (result.discharge_opens, "discharge opens", "^")):
            Vk = float(gm.cylinder_volume(phi, result.theta, g)) / CM3
            pk = float(gm.cylinder_pressure(phi, result.theta, g)) / BAR
            ax.plot([Vk], [pk], marker=marker, color="k", markersize=6, linestyle="none", label=word)
    else:
        why = "zero stroke" if result.theta == 0.0 else "at this stroke"
        ax.text(0.97, 0.2, f"no gas flows {why}:\nthe valves stay shut", transform=ax.transAxes,
                ha="right", va="center", fontsize=9, color="0.3")
    pad = 0.04 * (d.discharge - d.suction) / BAR
    ax.set_ylim(min(d.suction / BAR, float(p.min())) - 2.5 * pad, max(d.discharge / BAR, float(p.max())) + 3 * pad)
    ax.set_xlabel("cylinder volume V [cm³]")
    ax.set_ylabel("cylinder pressure p [bar] (absolute)")
    ax.set_title("p–V loop of one cylinder", fontsize=9)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8, loc="best", frameon=False)


def _over_revolution(ax, result: CycleResult, values: np.ndarray, mean: float, lo: float, hi: float, what: str,
                     color: str) -> None:
    deg = np.degrees(result.phi)
    ax.plot(deg, values, color=color, linewidth=1.5, label=what)
    ax.axhline(mean, color=color, linestyle="--", linewidth=1.0, label=f"mean {mean:.4g} N·m")
    ax.axhspan(lo, hi, color=color, alpha=0.08, linewidth=0, label=f"peak-to-peak {hi - lo:.3g} N·m")
    span = max(hi - lo, 1e-3 * max(1.0, abs(mean)))  # a flat curve (zero stroke) gets a readable axis
    top, bottom = max(hi, mean), min(lo, mean)
    ax.set_ylim(bottom - 0.15 * span, top + 0.45 * span)  # room for the legend above the curve
    ax.set_xlim(0.0, 360.0)
    ax.set_xticks(np.arange(0.0, 361.0, 45.0))
    ax.ticklabel_format(axis="y", useOffset=False)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8, loc="upper center", ncols=3, frameon=False)


def figure(result: CycleResult, title: str | None = None):
    """The p–V loop of cylinder 1; the moment Fθ(φ) and the torque T(φ) over a revolution with their means."""
    fig = new_figure(figsize=(12.0, 6.5), layout="constrained")
    grid = fig.add_gridspec(2, 2, width_ratios=(1.0, 1.35))
    pv = fig.add_subplot(grid[:, 0])
    moment = fig.add_subplot(grid[0, 1])
    torque = fig.add_subplot(grid[1, 1], sharex=moment)
    _pv_loop(pv, result)
    n = result.n
    _over_revolution(moment, result, result.moment, result.mean_moment, result.moment_min, result.moment_max,
                     f"moment on the plate Fθ ({n} cylinders)", "tab:purple")
    moment.set_ylabel("Fθ [N·m]")
    moment.set_title("gas moment on the swash angle (> 0 raises the stroke)", fontsize=9)
    moment.tick_params(labelbottom=False)
    _over_revolution(torque, result, result.torque, result.mean_torque, result.torque_min, result.torque_max,
                     "shaft torque T", "tab:orange")
    torque.set_ylabel("T [N·m]")
    torque.set_xlabel("shaft angle φ [deg] (cylinder 1 at TDC at 270°)")
    power = result.indicated_power / KW
    torque.set_title(f"torque the shaft supplies: indicated power {power:.4g} kW at {result.omega / RPM:.5g} rpm",
                     fontsize=9)
    fig.suptitle(_title(result, title or result.source.title), fontsize=10)
    return fig
