"""`swash control`: the crankcase pressure that holds each swash angle, and whether the stroke can
be controlled over the whole envelope (exit 0 controllable, 1 not, for CI)."""

from __future__ import annotations

import math
from typing import Annotated, Optional

import typer
from rich.table import Table

from ..model.units import BAR, RPM
from .common import (
    EXIT_FAIL, JsonOpt, NoPlotOpt, OutOpt, SpecArgs, cell, guarded, load_specs, notes, present, save, say, show_table,
    targets,
)

NAME = "control"
FILES = ["control.csv", "control.png"]


@guarded(NAME)
def command(
    ctx: typer.Context,
    specs: SpecArgs = None,
    omega: Annotated[Optional[str], typer.Option("--omega", help="speed range LO:HI of the verdict, e.g. "
                                                 "600rpm:6000rpm", show_default=False)] = None,
    theta: Annotated[Optional[str], typer.Option("--theta", help="angle window LO:HI, e.g. 3deg:26.5deg",
                                                 show_default=False)] = None,
    speeds: Annotated[Optional[str], typer.Option("--speeds", help="speeds of the curves, a comma list such as "
                                                  "600rpm,1500rpm,3000rpm (default: five over the envelope)",
                                                  show_default=False)] = None,
    out_dir: OutOpt = None,
    no_plot: NoPlotOpt = False,
    json_out: JsonOpt = False,
) -> None:
    """The crankcase pressure that holds each swash angle at each speed; exit 0 controllable over the envelope,
    1 not (for CI)."""
    from ..api.control import control

    loaded = load_specs(ctx, specs)
    files = targets(out_dir, json_out, loaded, FILES)
    results = control(loaded, omega, theta, speeds)
    notes(results)
    save(files, results, contents, not no_plot)
    present(files, results, show, json_out, not no_plot)
    if not all(r.controllable for r in results):
        raise typer.Exit(EXIT_FAIL)


def contents(result):
    from ..plots.control import figure

    return result.tables(), {"control.png": lambda: figure(result)}


def failure_text(r) -> str:
    """The first failure over the envelope, in words (people's units)."""
    f = r.failure
    if f is None:
        return "-"
    from ..analyses.control import failure_words

    return failure_words(f.reason, f.speed, f.theta, f.crankcase, r.design.suction, r.design.discharge)


def show(r) -> None:
    e = r.envelope
    title = (f"{r.source.title}: control curve over {e.omega_min / RPM:.6g}-{e.omega_max / RPM:.6g} rpm, "
             f"θ {math.degrees(e.theta_min):.4g}°-{math.degrees(e.theta_max):.4g}° ({e.source})")
    say(title)
    verdict = Table()
    for col in ("verdict", "first failure", "margin [rpm]"):
        verdict.add_column(col.replace("[", "\\["), justify="right" if col.startswith("margin") else "left")
    margin = "-" if r.margin is None else f"{r.margin / RPM:+.6g}"
    verdict.add_row("[green]CONTROLLABLE[/]" if r.controllable else "[red]NOT CONTROLLABLE[/]", cell(failure_text(r)),
                    margin)
    show_table(verdict)
    table = Table()
    for col in ("speed [rpm]", "Pc at θ_min [bar]", "Pc at θ_max [bar]", "Pc span [bar]", "min |dθ/dPc| [deg/bar]",
                "folds (θ [deg], Pc [bar])"):
        table.add_column(col.replace("[", "\\["), justify="left" if col.startswith("folds") else "right")
    for curve, span in zip(r.curves, r.spans):
        folds = [f for f in r.folds if f.omega == curve.omega]
        gain = "-" if not math.isfinite(span.min_abs_gain) else f"{math.degrees(span.min_abs_gain) * BAR:.4g}"
        table.add_row(f"{curve.omega / RPM:.6g}" + ("" if curve.in_envelope else " (outside)"),
                      f"{span.at_theta_min / BAR:.6g}", f"{span.at_theta_max / BAR:.6g}",
                      f"{span.lowest / BAR:.6g}-{span.highest / BAR:.6g}", gain,
                      ", ".join(f"{math.degrees(f.theta):.4g}°, {f.crankcase / BAR:.6g}"
                                + (" (corner)" if f.kind == "corner" else "") for f in folds) or "-")
    show_table(table)
    if r.design.has_friction:
        widths = ", ".join(f"{k.omega / RPM:.6g} rpm: {2 * k.band_half_width[0] / BAR:.4g}-"
                           f"{2 * k.band_half_width[-1] / BAR:.4g} bar" for k in r.curves)
        say(f"friction band (2 ΔPc = 2 M_s cos²θ / (n a r), from θ_min to θ_max): {widths}; the stroke holds "
            "while Pc stays inside it")
    if r.critical is not None and r.controllable:
        c = r.critical
        say(f"the curve first fails at {c.speed / RPM:.6g} rpm ({c.reason}, θ = {math.degrees(c.theta):.4g}°, "
            f"Pc = {c.crankcase / BAR:.6g} bar), above the envelope")
