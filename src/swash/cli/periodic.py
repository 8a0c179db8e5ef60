"""`swash periodic`: the periodic orbit of the plate under the cylinders' pulses at constant speed,
its ripple, shaft torque and Floquet stability, or its continuation along ω or Pc (exit 0 when
every orbit is found and stable, 1 otherwise, for CI)."""

from __future__ import annotations

import math
from typing import Annotated, Optional

import typer
from rich.table import Table

from ..model.units import BAR, KW, MS, RPM
from .common import (
    EXIT_FAIL, JsonOpt, NoPlotOpt, OutOpt, SpecArgs, cell, guarded, load_specs, note, notes, plural, present,
    quantity_table, save, say, show_table, targets,
)

NAME = "periodic"
FILES = ["periodic.csv", "orbit.csv", "periodic.png"]
SWEEP_FILES = ["periodic.csv", "periodic.png"]
SHOWN_MULTIPLES = 3
"""The table shows the harmonics of orders n, 2n, 3n (--json lists them up to 4n)."""
OMEGA_WORDS = {"option": "--omega", "spec": "the spec's [operating] omega_max", "default": "default",
               "sweep": "the start of the sweep"}
CRANKCASE_WORDS = {"option": "--crankcase", "spec": "the spec's [gas] crankcase", "sweep": "the start of the sweep"}
SPECIAL_WORDS = {"fold": "fold of orbits (μ = +1)", "period_doubling": "period doubling (μ = −1)",
                 "neimark_sacker": "Neimark-Sacker (|μ| = 1, complex pair)"}


@guarded(NAME)
def command(
    ctx: typer.Context,
    specs: SpecArgs = None,
    omega: Annotated[Optional[str], typer.Option(
        "--omega", help="shaft speed, e.g. 3000rpm; default: the spec's omega_max, else 1500rpm",
        show_default=False)] = None,
    crankcase: Annotated[Optional[str], typer.Option(
        "--crankcase", help="crankcase pressure Pc (absolute), e.g. 6.5bar; default: the spec's [gas] crankcase",
        show_default=False)] = None,
    sweep: Annotated[Optional[str], typer.Option(
        "--sweep", help="follow the orbit along omega or crankcase: PARAM:LO:HI, e.g. omega:600rpm:6000rpm, or "
        "PARAM alone (omega: the spec's [operating] speeds; crankcase: the Pc that holds the "
        "[operating] angles at the speed)", show_default=False)] = None,
    out_dir: OutOpt = None,
    no_plot: NoPlotOpt = False,
    json_out: JsonOpt = False,
) -> None:
    """The periodic orbit under the cylinders' pulses: ripple, shaft torque, Floquet multipliers; exit 0 when every
    orbit is found and stable, 1 otherwise (for CI)."""
    from ..api.periodic import periodic

    loaded = load_specs(ctx, specs)
    results = periodic(loaded, omega, crankcase, sweep)
    files = targets(out_dir, json_out, loaded, SWEEP_FILES if sweep is not None else FILES)
    notes(results)
    save(files, results, contents, not no_plot)
    present(files, results, show, json_out, not no_plot)
    if not all(r.stable for r in results):
        raise typer.Exit(EXIT_FAIL)


def contents(result):
    from ..plots.periodic import figure

    return result.tables(), {"periodic.png": lambda: figure(result)}


def _verdict(r) -> str:
    if r.status == "stable":
        return "[green]STABLE[/]"
    if r.status == "unstable":
        return "[red]UNSTABLE[/]"
    if r.status == "neutral":
        return "[yellow]NEUTRAL[/]"
    if r.status == "on_stop":
        return "[red]ON A STOP[/]"
    return "[red]NOT FOUND[/]" if r.status == "not_found" else "[red]NO EQUILIBRIUM[/]"


def _deg(x: float | None, digits: int = 6) -> str:
    return "-" if x is None else f"{math.degrees(x):.{digits}g}"


def show(r) -> None:
    if r.sweep is not None:
        show_sweep(r)
        return
    o = r.orbit
    table, row = quantity_table(f"{r.source.title}: periodic orbit at {r.omega / RPM:.6g} rpm "
                                f"({OMEGA_WORDS[r.omega_source]}), Pc = {r.crankcase / BAR:.6g} bar "
                                f"({CRANKCASE_WORDS[r.crankcase_source]})")

    row("verdict", _verdict(r), "", r.message)
    if o is not None:
        row("period T = 2π/(n ω)", f"{o.period / MS:.6g}", "ms", f"n = {r.design.n} pulses per revolution")
        row("θ mean over a period", _deg(o.theta_mean), "deg")
        row("averaged equilibrium", _deg(o.averaged_equilibrium), "deg",
            "-" if o.averaging_error is None else f"the error of averaging: {math.degrees(o.averaging_error):+.3g}°")
        row("θ min / max", f"{_deg(o.theta_min)} / {_deg(o.theta_max)}", "deg",
            f"at φ = {math.degrees(o.theta_min_phi):.4g}° / {math.degrees(o.theta_max_phi):.4g}° of the period")
        row("ripple θmax − θmin", _deg(o.ripple, 4), "deg")
        mags = ", ".join(f"{abs(m):.6g}" for m in o.multipliers)
        row("Floquet |μ|", mags, "", "stable when every |μ| < 1")
        row("mean shaft torque", f"{o.mean_torque:.6g}", "N·m", f"indicated power {o.indicated_power / KW:.4g} kW")
        row("torque peak-to-peak", f"{o.torque_peak_to_peak:.6g}", "N·m",
            f"{o.torque_min:.6g} to {o.torque_max:.6g}")
        for h_t, h_q in list(zip(o.theta_harmonics, o.torque_harmonics))[:SHOWN_MULTIPLES]:
            row(f"harmonic order {h_t.order}", f"{math.degrees(h_t.amplitude):.4g} / {h_q.amplitude:.4g}", "deg / N·m",
                "amplitude in θ / in torque")
    show_table(table)


def show_sweep(r) -> None:
    sw = r.sweep
    shown = (lambda p: f"{p / RPM:.6g} rpm") if sw.param == "omega" else (lambda p: f"{p / BAR:.6g} bar")
    fixed = f"Pc = {r.crankcase / BAR:.6g} bar" if sw.param == "omega" else f"{r.omega / RPM:.6g} rpm"
    say(f"{r.source.title}: periodic orbit along {sw.param} from {shown(sw.start)} to {shown(sw.stop)} "
        f"({r.sweep_source}), {fixed}: {plural(len(sw.points), 'orbit')}")
    verdict = Table()
    for col in ("verdict", "note", "least stable orbit", "max |μ|", "largest ripple [deg]"):
        verdict.add_column(col.replace("[", "\\["))
    o = r.orbit
    biggest = max(sw.points, key=lambda p: p.ripple) if sw.points else None
    verdict.add_row(_verdict(r), cell(r.message), "-" if o is None else shown(getattr(o, sw.param)),
                    "-" if o is None else f"{o.max_abs_multiplier:.6g}",
                    "-" if biggest is None else f"{math.degrees(biggest.ripple):.4g} at {shown(getattr(biggest, sw.param))}")
    show_table(verdict)
    if sw.special_points:
        table = Table(title="where a multiplier leaves the unit circle")
        for col in ("type", sw.param, "n ω / natural frequency", "multipliers"):
            table.add_column(col)
        for s in sw.special_points:
            ratio = "-" if s.values["frequency_ratio"] is None else f"{s.values['frequency_ratio']:.4g}"
            table.add_row(SPECIAL_WORDS.get(s.type, s.type), shown(s.param), ratio,
                          ", ".join(f"{m.real:+.4f}{m.imag:+.4f}i" for m in s.spectrum))
        show_table(table)
    for text in sw.unlocated:
        note(f"{r.source.title}: {text}")
