"""`swash convert`: the equivalent design under the other constraint type (eq. 18)."""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Annotated, Optional

import typer
from rich.table import Table

from ..errors import InputError
from ..model.units import MM
from .common import EXIT_FAIL, JsonOpt, err, fmt, guarded, load_specs, note, out, show_table, warn

NAME = "convert"
SUFFIXES = (".toml", ".yaml", ".yml")


@guarded(NAME)
def command(
    ctx: typer.Context,
    spec: Annotated[Optional[str], typer.Argument(help="spec file; - or none for standard input", show_default=False)] = None,
    to_delta: Annotated[int, typer.Option("--to-delta", help="constraint type of the new design: 0 or 1")] = ...,
    target_dal: Annotated[
        Optional[float], typer.Option("--target-dal", help="aim at this Λ instead of the source's", show_default=False)
    ] = None,
    output: Annotated[
        Optional[Path], typer.Option("-o", "--output", help="write the new spec here (.toml or .yaml)", show_default=False)
    ] = None,
    json_out: JsonOpt = False,
) -> None:
    """Equivalent design under the other constraint type (eq. 18), with the same θ(t)."""
    from .. import api
    from ..io.spec_files import design_to_dict, dump_spec
    from ..io.writers import to_json, write_text_atomic

    if output is not None and output.suffix.lower() not in SUFFIXES:
        raise InputError(f"-o: the file must end in .toml, .yaml or .yml; got {str(output)!r}")
    (source,) = load_specs(ctx, [spec] if spec else None)
    report = api.convert(source, to_delta, target_dal)
    if not report.success:
        if json_out:
            print(to_json(report.as_dict()))
        rng = report.conversion.attainable
        where = f" at l = {rng.l_at_minimum / MM:.5g} mm" if rng.l_at_minimum is not None else " (not attained)"
        bound = ">=" if rng.l_at_minimum is not None else ">"
        warn(f"no physical arm length gives Λ{to_delta} = {report.conversion.target_dal:.6g} under δ = {to_delta}: "
             f"the attainable range is Λ{to_delta} {bound} {rng.minimum:.6g}{where}")
        raise typer.Exit(EXIT_FAIL)
    name = f"{report.source.title} as delta = {to_delta}"
    spec_text = dump_spec(design_to_dict(report.design, name, source), output.suffix if output else ".toml")
    if output is not None:
        write_text_atomic(output, spec_text)
    if json_out:
        print(to_json(report.as_dict()))
        return
    console = out if output is not None else err
    show(report, console)
    if output is not None:
        console.print(f"wrote {output}", markup=False)
    else:
        sys.stdout.write(spec_text)


def show(report, console) -> None:
    """Old and new designs side by side, then what was scaled and why."""
    from ..model import dimensionless_form

    result = report.conversion
    candidates = report.candidates()
    table = Table(title=f"Equivalent design under δ = {report.to_delta} (eq. 18)")
    table.add_column("")
    table.add_column("source", justify="right")
    columns = [(result.chosen, "new (chosen)")] + [(i, "other root") for i in range(len(candidates)) if i != result.chosen]
    for _, heading in columns:
        table.add_column(heading, justify="right")
    src, src_form = result.source, dimensionless_form(result.source)
    rows = [
        ("l \\[mm]", lambda d, f: fmt(d.l / MM, 6)),
        ("λ", lambda d, f: fmt(d.lam, 6)),
        ("δ", lambda d, f: str(d.delta)),
        ("Λδ", lambda d, f: fmt(f.dal, 8)),
        ("c \\[N·m·s/rad]", lambda d, f: fmt(d.c, 6)),
        ("k \\[N·m/rad]", lambda d, f: fmt(d.k, 6)),
        ("M \\[N·m]", lambda d, f: fmt(d.moment, 6)),
        ("Cδ", lambda d, f: fmt(f.C, 6)),
        ("Kδ", lambda d, f: fmt(f.K, 6)),
    ]
    forms = [dimensionless_form(d) for d in result.designs]
    for heading, value in rows:
        table.add_row(heading, value(src, src_form), *(value(result.designs[i], forms[i]) for i, _ in columns))
    show_table(table, console)
    scale = candidates[result.chosen]["scale"]
    console.print(f"c, k and the external moment are scaled by A_new/A_old = {scale:.6g}, which keeps c/A, k/A and "
                  "M/A and so θ(t)", markup=False)
    if src.has_followers:
        note(f"the followers keep mP = {src.mP:g} kg, so the twin is not exact: "
             f"MP/A changes by {100 * result.follower_mismatch():+.3g} %")
    if src.has_gas:
        note(f"the gas moment M_gas(θ; Pc) is not scaled (pressures, bore and r are kept), so the twin holds other "
             f"angles: M_gas/A changes by {100 * result.gas_mismatch():+.3g} %; every table is carried unchanged, "
             "check the twin with `swash check`")
