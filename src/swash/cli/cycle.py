"""`swash cycle`: one revolution of the gas cycle at a fixed swash angle (moment, torque, ripple, harmonics)."""

from __future__ import annotations

import math
from typing import Annotated, Optional

import typer
from rich.table import Table

from ..model.units import BAR, CM3, KW, PERCENT, RPM
from .common import JsonOpt, NoPlotOpt, OutOpt, SpecArgs, cell, guarded, load_specs, notes, present, save, show_table, targets

NAME = "cycle"
FILES = ["cycle.csv", "cycle.png"]
SHOWN_MULTIPLES = 3
"""The table shows the harmonics n, 2n, 3n (--json lists every order up to 4n)."""
CRANKCASE_WORDS = {"option": "--crankcase", "spec": "the spec's [gas] crankcase",
                   "balance": "balance pressure P*: the gas alone holds θ"}
OMEGA_WORDS = {"option": "--omega", "spec": "the spec's [operating] omega_max", "default": "default"}


@guarded(NAME)
def command(
    ctx: typer.Context,
    specs: SpecArgs = None,
    theta: Annotated[Optional[str], typer.Option("--theta", help="swash angle, from 0deg to below 89.9deg, e.g. 20deg "
                                                 "(required)", show_default=False)] = None,
    crankcase: Annotated[Optional[str], typer.Option(
        "--crankcase", help="crankcase pressure Pc (absolute), e.g. 6.5bar; default: the spec's, else the balance "
        "pressure P*(θ)", show_default=False)] = None,
    omega: Annotated[Optional[str], typer.Option(
        "--omega", help="shaft speed of the indicated power, e.g. 3000rpm; default: the spec's omega_max, else "
        "1500rpm", show_default=False)] = None,
    out_dir: OutOpt = None,
    no_plot: NoPlotOpt = False,
    json_out: JsonOpt = False,
) -> None:
    """One revolution at a fixed swash angle: p-V loop, moment and torque, their ripple and harmonics."""
    from ..api.cycle import cycle

    loaded = load_specs(ctx, specs)
    results = cycle(loaded, theta, crankcase, omega)
    files = targets(out_dir, json_out, loaded, FILES)
    notes(results)
    save(files, results, contents, not no_plot)
    present(files, results, show, json_out, not no_plot)


def contents(result):
    from ..plots.cycle import figure

    return result.tables(), {"cycle.png": lambda: figure(result)}


def show(r) -> None:
    d = r.design
    pc_word = CRANKCASE_WORDS[r.crankcase_source]
    table = Table(title=cell(f"{r.source.title}: one revolution at θ = {math.degrees(r.theta):.6g}°"))
    table.add_column("quantity")
    table.add_column("value", justify="right")
    table.add_column("unit")
    table.add_column("note")

    def row(name, value, unit="", note=""):
        table.add_row(name, value, unit, cell(note))

    row("suction / discharge Ps / Pd", f"{d.suction / BAR:.6g} / {d.discharge / BAR:.6g}", "bar", "absolute")
    row("crankcase Pc", f"{r.crankcase / BAR:.6g}", "bar", pc_word)
    row("balance pressure P*(θ)", f"{r.balance_pressure / BAR:.6g}", "bar", "the Pc at which the gas alone holds θ")
    row("mean moment on θ", f"{r.mean_moment:.6g}", "N·m",
        f"n a r sec²θ (P* − Pc); {-r.moment_per_crankcase * BAR:.4g} N·m less per bar of Pc")
    row("moment peak-to-peak", f"{r.moment_peak_to_peak:.6g}", "N·m", f"{r.moment_min:.6g} to {r.moment_max:.6g}")
    row("mean shaft torque", f"{r.mean_torque:.6g}", "N·m", "n W / 2π")
    row("torque peak-to-peak", f"{r.torque_peak_to_peak:.6g}", "N·m", f"{r.torque_min:.6g} to {r.torque_max:.6g}")
    row("indicated power", f"{r.indicated_power / KW:.6g}", "kW",
        f"at {r.omega / RPM:.6g} rpm ({OMEGA_WORDS[r.omega_source]})")
    row("volumetric efficiency", f"{r.volumetric_efficiency / PERCENT:.5g}", "%", "ideal, (V1 − V4)/(V1 − V0)")
    if r.flows:
        row("valve events, cylinder 1", f"{math.degrees(r.suction_opens):.4g} / {math.degrees(r.discharge_opens):.4g}",
            "deg", "φ where suction / discharge opens (TDC at 270°, BDC at 90°)")
    else:
        row("valve events, cylinder 1", "-", "deg",
            f"no valve opens below the no-flow angle {math.degrees(r.no_flow_angle):.4g}°")
    row("displacement", f"{r.displacement / CM3:.6g}", "cm³/rev", "n a 2 r tanθ")
    for m in range(1, SHOWN_MULTIPLES + 1):
        moment, torque = r.harmonic(m * r.n)
        label = "n" if m == 1 else f"{m}n"
        row(f"harmonic order {m * r.n} ({label})", f"{moment.amplitude:.4g} / {torque.amplitude:.4g}", "N·m",
            "amplitude in moment / torque")
    show_table(table)
