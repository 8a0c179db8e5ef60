"""`swash simulate`: time simulations of the swash angle under a speed profile (eq. 10/11)."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Annotated, Optional

import typer
from rich.table import Table

from ..api import defaults
from ..model.units import BAR
from .common import (
    EXIT_FAIL, JsonOpt, NoPlotOpt, OutOpt, SpecArgs, cell, err, guarded, load_specs, note, plural, print_json, save, say,
    show_table, targets, warn, wrote,
)

NAME = "simulate"
FILES = ["trajectory.csv", "trajectory.png"]
PROGRESS_MIN = 50
"""Batches of at least this many runs show a progress bar on a terminal."""
SHOWN = 40
"""Runs listed in the table (the first and last halves beyond this many)."""
LOOP_NOTE = ("the crankcase loop: Pc (and Ps) integrated with the plate, which feels the averaged gas moment "
             "M_gas(θ; Pc, Ps), the loop's own model (the cylinders' pulses are not part of it: --forcing averaged)")


def with_progress(count: int, work):
    """Run work(progress) with a progress bar on a terminal for long batches."""
    if count < PROGRESS_MIN or not err.is_terminal:
        return work(None)
    from rich.progress import Progress

    with Progress(console=err, transient=True) as bar:
        task = bar.add_task(f"{count} trajectories", total=1.0)
        return work(lambda fraction: bar.update(task, completed=fraction))


@guarded(NAME)
def command(
    ctx: typer.Context,
    specs: SpecArgs = None,
    omega: Annotated[
        Optional[str], typer.Option("--omega", help="shaft speed 3000rpm, or a linear ramp 0rpm:6000rpm", show_default=False)
    ] = None,
    ramp_time: Annotated[Optional[str], typer.Option("--ramp-time", help="ramp duration, e.g. 2 or 2s (default: the "
                                                     "whole run)", show_default=False)] = None,
    omega_profile: Annotated[
        Optional[Path], typer.Option("--omega-profile", help="CSV with columns t (s) and rpm", show_default=False)
    ] = None,
    t_end: Annotated[Optional[str], typer.Option("--t-end", help="end time, e.g. 5 or 500ms (default: long enough to "
                                                 "settle)", show_default=False)] = None,
    theta0: Annotated[
        Optional[str], typer.Option("--theta0", help="initial angle, e.g. 15deg, or a grid -10deg:40deg:1deg "
                                    "(default: with [operating] the operating branch's equilibrium at ω(0), else θ̄)", show_default=False)
    ] = None,
    theta_dot0: Annotated[Optional[str], typer.Option(
        "--theta-dot0", help=f"initial angular velocity of the plate, e.g. 10deg/s or 0.2rad/s (default "
        f"{defaults.THETA_DOT0:g})", show_default=False)] = None,
    rtol: Annotated[Optional[float], typer.Option("--rtol", help=f"relative tolerance (default {defaults.RTOL:g})",
                                                  show_default=False)] = None,
    atol: Annotated[Optional[float], typer.Option("--atol", help=f"absolute tolerance (default {defaults.ATOL:g})",
                                                  show_default=False)] = None,
    samples: Annotated[Optional[int], typer.Option(
        "--samples", help=f"points of the uniform output grid (default {defaults.TRAJECTORY_SAMPLES:,})",
        show_default=False)] = None,
    forcing: Annotated[Optional[str], typer.Option("--forcing", help="with [gas]: cycle (the cylinders' pulses, the "
                                                   "default) or averaged (their cycle average)",
                                                   show_default=False)] = None,
    phi0: Annotated[Optional[str], typer.Option("--phi0", help="with [gas]: the shaft angle at t = 0 (default 0: "
                                                "piston 1 at mid-stroke, ψ = 0)", show_default=False)] = None,
    out_dir: OutOpt = None,
    no_plot: NoPlotOpt = False,
    json_out: JsonOpt = False,
) -> None:
    """Time simulation of the swash angle under a speed profile (eq. 10, eq. 11 without followers)."""
    from .. import api
    from ..io import options

    loaded = load_specs(ctx, specs)
    files = targets(out_dir, json_out, loaded, FILES)
    angles = options.initial_angles("--theta0", theta0)
    count = len(loaded) * (len(angles) if angles else 1)
    runs = with_progress(count, lambda progress: api.simulate(
        loaded, omega, profile=omega_profile, ramp_time=ramp_time, t_end=t_end, theta0=angles, theta_dot0=theta_dot0,
        rtol=rtol, atol=atol, samples=samples, progress=progress, forcing=forcing, phi0=phi0))
    per_spec = len(runs) // len(loaded)
    groups = [runs[i * per_spec:(i + 1) * per_spec] for i in range(len(loaded))]
    save(files, groups, contents, not no_plot)
    rows = [run.as_dict() for run in runs]
    if json_out:
        print_json(rows)
    else:
        show(rows, runs[0].run)
        for i in range(len(groups)):
            wrote(files, i, not no_plot)
    if runs[0].start is not None and not json_out:
        note(LOOP_NOTE)
        for text in dict.fromkeys(r["start"] for r in rows[:SHOWN]):
            note(text)
    elif runs[0].run.forcing == "averaged" and not json_out:
        note("the gas acts as its cycle average M_gas(θ; Pc) (--forcing averaged: no per-revolution ripple)")
    bad = [r for r in rows if r["status"] != "finished"]
    for r in bad[:3]:
        warn(f"error: {r['file']} (θ0 = {math.degrees(r['theta0']):.4g} deg): {r['message']}")
    if len(bad) > 3:
        warn(f"error: {plural(len(bad) - 3, 'more run')} did not finish (see --json)")
    if bad:
        raise typer.Exit(EXIT_FAIL)


def contents(runs):
    from ..analyses.simulation import trajectory_table
    from ..plots.simulation import plot_trajectories

    return {"trajectory.csv": trajectory_table(runs)}, {"trajectory.png": lambda: plot_trajectories(runs, runs[0].source.title)}


def _branch(r: dict) -> str:
    from ..model.units import RPM

    if r["branch_lost_speed"] is not None:
        return f"left at {r['branch_lost_speed'] / RPM:.6g} rpm (t = {r['branch_lost_time']:.4g} s)"
    return "followed" if r["on_tracked_branch"] else ("not settled" if not r["settled"] else "other")


def _zero(value: float, digits: int = 3) -> str:
    """A figure that is exactly 0 (no overshoot) printed as 0, not as a number of digits."""
    return "0" if value == 0.0 else f"{value:.{digits}g}"


def _overshoot(r: dict) -> str:
    """The overshoot in % of the change with its angle beside it ("43.8 (0.125°)"); 0 as 0."""
    fraction, angle = r["overshoot"], r["overshoot_angle"]
    if angle is None:
        return "-"
    if angle == 0.0:
        return "0"
    return f"{'-' if fraction is None else _zero(100.0 * fraction)} ({_zero(math.degrees(angle))}°)"


def _ripple(r: dict) -> str:
    if r["ripple"] is not None:
        return f"{math.degrees(r['ripple']):.3g}"
    return "not settled" if r["ripple_settled"] is False else "-"


def show(rows: list[dict], run) -> None:
    def deg(v):
        return "-" if v is None else f"{math.degrees(v):.5g}"

    table = Table(title=cell(f"Simulation: {run.profile.description}, t_end = {run.t_end:.4g} s ({run.t_end_source})"))
    ripple = any(r["ripple_settled"] is not None for r in rows)
    pressures = (("final_crankcase", "final Pc \\[bar]"), ("final_suction", "final Ps \\[bar]"))
    gases = [(key, label) for key, label in pressures if any(r[key] is not None for r in rows)]
    for col in ("spec", "θ0 \\[deg]", "final θ \\[deg]") + tuple(label for _, label in gases) + (
            "min θ \\[deg]", "max θ \\[deg]", "overshoot \\[%]", "2 % settling \\[s]", "equilibrium \\[deg]") + (
            ("ripple \\[deg]",) if ripple else ()) + ("branch", "status"):
        table.add_column(col, justify="left" if col in ("spec", "branch", "status") else "right")
    shown = rows if len(rows) <= SHOWN else rows[:SHOWN // 2] + rows[-SHOWN // 2:]
    for r in shown:
        table.add_row(
            cell(r["name"] or r["file"]), deg(r["theta0"]), deg(r["final_theta"]),
            *("-" if r[key] is None else f"{r[key] / BAR:.6g}" for key, _ in gases), deg(r["min_theta"]),
            deg(r["max_theta"]),
            _overshoot(r),
            "-" if r["settling_time"] is None else f"{r['settling_time']:.4g}",
            deg(r["equilibrium"]) + (" (settled)" if r["settled"] else ""),
            *((_ripple(r),) if ripple else ()),
            _branch(r), r["status"] + (f", {plural(len(r['impacts']), 'impact')}" if r["impacts"] else ""),
        )
    show_table(table)
    for r in rows:
        if not r["theta0_source"].startswith("given"):
            say(f"θ(0) of {r['name'] or r['file']}: {math.degrees(r['theta0']):.6g}°, {r['theta0_source']}")
    if len(rows) > SHOWN:
        say(f"({plural(len(rows) - SHOWN, 'more run')} in --json)")
