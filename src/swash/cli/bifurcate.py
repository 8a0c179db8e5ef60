"""`swash bifurcate`: the bifurcation diagram of the equilibria in one parameter (eqs. 10-11)."""

from __future__ import annotations

import math
from typing import Annotated, Optional

import typer
from rich.table import Table

from ..model.parameters import SWEEPABLE
from .common import (
    JsonOpt, NoPlotOpt, OutOpt, SpecArgs, cell, guarded, load_specs, note, plural, present, save, say, show_table,
    targets,
)

NAME = "bifurcate"
FILES = ["branches.csv", "special_points.csv", "bifurcation.png"]


@guarded(NAME)
def command(
    ctx: typer.Context,
    specs: SpecArgs = None,
    param: Annotated[
        Optional[str], typer.Option("--param", help=f"the parameter: {', '.join(SWEEPABLE)} (default: the spec's "
                                    "[sweep] param)", show_default=False)
    ] = None,
    span: Annotated[Optional[str], typer.Option("--range", help="parameter range START:STOP, a speed or an angle with its "
                                                "unit (0rpm:6000rpm, -10deg:40deg)", show_default=False)] = None,
    theta: Annotated[
        Optional[str], typer.Option("--theta", "--theta-range", help="θ window START:STOP, e.g. -10deg:60deg",
                                    show_default=False)
    ] = None,
    omega: Annotated[
        Optional[str], typer.Option("--omega", help="fixed shaft speed of a non-ω sweep, e.g. 3000rpm", show_default=False)
    ] = None,
    out_dir: OutOpt = None,
    no_plot: NoPlotOpt = False,
    json_out: JsonOpt = False,
) -> None:
    """Bifurcation diagram of the equilibria in one parameter, by continuation (eqs. 10-11)."""
    from .. import api

    loaded = load_specs(ctx, specs)
    files = targets(out_dir, json_out, loaded, FILES)
    diagrams = [api.bifurcate(spec, param, span, theta, omega) for spec in loaded]
    save(files, diagrams, contents, not no_plot)
    present(files, diagrams, show, json_out, not no_plot)


def contents(diagram):
    from ..plots.bifurcation import plot_bifurcation

    return diagram.tables(), {"bifurcation.png": lambda: plot_bifurcation(diagram, diagram.source.title)}


def show(diagram) -> None:
    from ..plots.common import axis_label, display_value

    table = Table(title=cell(f"{diagram.source.title}: special points in {axis_label(diagram.param)}"))
    table.add_column("type")
    table.add_column(diagram.param, justify="right")
    table.add_column("θ \\[deg]", justify="right")
    for s in diagram.special_points:
        table.add_row(s.type, display_value(diagram.param, s.param), f"{math.degrees(s.y[0]):.6g}")
    if not diagram.special_points:
        table.add_row("(none)", "-", "-")
    show_table(table)
    stable = sum(int(b.stable.any()) for b in diagram.branches)
    say(f"{plural(len(diagram.branches), 'branch', 'branches')} ({stable} with stable parts)")
    for text in diagram.notes:
        note(f"{diagram.source.title}: {text}")
    for p in diagram.degenerate:
        note(f"at {diagram.param} = {display_value(diagram.param, p)} every θ is an equilibrium "
             "(the design has no spring and no moment there); drawn as one line")
    for u in diagram.unlocated:
        note(f"a {u.type.replace('_', ' ')} near {diagram.param} = {display_value(diagram.param, u.param)}, "
             f"θ = {math.degrees(u.y[0]):.6g}° was not located: {u.reason}")
    if not diagram.branches:
        note("no equilibrium found in the window; a very wide window can hide branches from the seed "
             "scan (41 lines each way): narrow --range or --theta")
