"""`swash dal`: the dimensionless arm length and the stability of θ = 0 (eqs. 12-13)."""

from __future__ import annotations

from typing import Annotated, Optional

import typer
from rich.table import Table

from ..model.units import MM
from .common import JsonOpt, SpecArgs, cell, fmt, guarded, load_specs, print_json, show_table

NAME = "dal"
VERDICT = "θ = 0 (c = k = 0)"


@guarded(NAME)
def command(
    ctx: typer.Context,
    specs: SpecArgs = None,
    lambdas: Annotated[
        Optional[str], typer.Option("--lambda", help="sweep λ = l/r as START:STOP:STEP", show_default=False)
    ] = None,
    json_out: JsonOpt = False,
) -> None:
    """Dimensionless arm length Λδ, Cδ, Kδ, ν (eqs. 12-13) and the stability of θ = 0."""
    from .. import api

    sweep = None
    if lambdas is not None:
        from ..io import options

        sweep = options.values_grid("--lambda", lambdas, "dimensionless")
    rows = [row.as_dict() for spec in load_specs(ctx, specs) for row in api.dal(spec, sweep)]
    if json_out:
        print_json(rows)
        return
    table = Table(title="Dimensionless arm length (eqs. 12-13)")
    for col in ("spec", "λ", "l \\[mm]", "δ", "Λ0", "Λ1", "Λδ", "Cδ", "Kδ", "ν", VERDICT):
        table.add_column(col, justify="left" if col in ("spec", VERDICT) else "right")
    for r in rows:
        table.add_row(
            cell(r["name"] or r["file"]), fmt(r["lambda"], 4), fmt(r["l"] / MM, 5), str(r["delta"]),
            fmt(r["dal0"], 5), fmt(r["dal1"], 5), fmt(r["dal"], 5), fmt(r["C"], 4), fmt(r["K"], 4),
            fmt(r["nu"], 4), r["verdict"],
        )
    show_table(table)
