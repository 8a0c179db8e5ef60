"""`swash map`: the two-parameter stability map (the command; see swash.stability_map)."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Annotated, Optional

import typer
from rich.markup import escape
from rich.table import Table

from .cli_support import (
    JsonOpt,
    OutOpt,
    SpecArgs,
    UsageError,
    err,
    guarded,
    label,
    load_all,
    option_value,
    out,
    output_paths,
    print_documents,
    spec_paths,
)

FILES = ["grid.csv", "folds.csv", "cusps.csv", "dal_one.csv", "map.png"]


@guarded
def map_command(
    ctx: typer.Context,
    specs: SpecArgs = None,
    x: Annotated[
        str, typer.Option("--x", help="x axis P:LO:HI, e.g. lambda:0.5:1.5 (units allowed)", show_default=False)
    ] = ...,
    y: Annotated[
        str, typer.Option("--y", help="y axis Q:LO:HI, e.g. omega:0rpm:1500rpm", show_default=False)
    ] = ...,
    grid: Annotated[int, typer.Option("--grid", help="grid points per axis of the verdict grid")] = 200,
    omega: Annotated[
        Optional[str],
        typer.Option("--fold-speed", help="shaft speed of the fold curves of a map without an ω axis "
                     "(default: the envelope's omega_max)", show_default=False),
    ] = None,
    omega_range: Annotated[
        Optional[str], typer.Option("--omega", help="envelope speeds LO:HI (default: the spec's operating table, "
                                    "else 0rpm:1500rpm)", show_default=False)
    ] = None,
    theta_span: Annotated[
        Optional[str], typer.Option("--theta", help="envelope angles LO:HI (default: the spec's operating table, "
                                    "else 0deg:30deg)", show_default=False)
    ] = None,
    out_dir: OutOpt = Path("swash-out"),
    json_out: JsonOpt = False,
) -> None:
    """Stability map over two parameters: envelope verdicts, fold curves, cusps and Λδ = 1."""
    from .check import CheckError, resolve_envelope
    from .stability_map import MAX_GRID, MapError, parse_axis, stability_map
    from .units import parse_span, to_si

    try:
        x_axis, y_axis = parse_axis(x, "--x"), parse_axis(y, "--y")
    except MapError as exc:
        raise UsageError(str(exc)) from None
    if not 2 <= grid <= MAX_GRID:
        raise UsageError(f"--grid must be from 2 to {MAX_GRID}; got {grid}")
    w = option_value("--fold-speed", to_si, omega, "angular_speed") if omega is not None else None
    if w is not None and not (w > 0 and math.isfinite(w)):
        raise UsageError(f"--fold-speed must be positive; got {omega!r}")
    w_range = None
    if omega_range is not None:
        w_range = option_value("--omega", parse_span, omega_range, "angular_speed", step=False)
        if not (0 <= w_range[0] < w_range[1] and math.isfinite(w_range[1])):
            raise UsageError(f"--omega must satisfy 0 <= LO < HI; got {omega_range!r}")
    t_range = None
    if theta_span is not None:
        t_range = option_value("--theta", parse_span, theta_span, "angle", step=False)
        if not (-math.pi / 2 < t_range[0] < t_range[1] < math.pi / 2):
            raise UsageError(f"--theta must lie inside ±90 deg with LO < HI; got {theta_span!r}")
    paths = spec_paths(ctx, specs)
    loaded = load_all(paths)
    files = output_paths(out_dir, paths, FILES)
    results = []
    for path, spec in zip(paths, loaded):
        try:
            env = resolve_envelope(spec.operating, w_range, t_range)
            smap = stability_map(spec.to_design(), x_axis, y_axis, env, n=grid, omega=w)
        except (CheckError, MapError) as exc:
            raise UsageError(f"{label(path)}: {exc}") from None
        results.append((path, spec, smap))

    for (path, spec, smap), target in zip(results, files):
        write_map(smap, target, spec.name or label(path))
    if json_out:
        print_documents(results)
        return
    for (path, spec, smap), target in zip(results, files):
        show_map(smap, spec.name or label(path))
        out.print("wrote " + ", ".join(str(target[n]) for n in FILES), markup=False)
    if any(not m.folds.curves for _, _, m in results):
        err.print("note: no fold curve crosses the window of some maps", markup=False)


def write_map(smap, target: dict[str, Path], title: str) -> None:
    """grid.csv, folds.csv, cusps.csv, dal_one.csv and map.png, each whole or not at all (SI)."""
    from .output import write_csv_atomic
    from .plot_map import plot_map

    px, py = smap.x.param, smap.y.param
    g = smap.grid
    rows = (
        (repr(float(xv)), repr(float(yv)), int(g.passed[j, i]), g.reason[j, i] or "")
        for j, yv in enumerate(g.y)
        for i, xv in enumerate(g.x)
    )
    write_csv_atomic(target["grid.csv"], [px, py, "passed", "reason"], rows)
    write_csv_atomic(
        target["folds.csv"],
        ["curve", px, py, "theta"],
        ((i, repr(float(a)), repr(float(b)), repr(float(t)))
         for i, c in enumerate(smap.folds.curves) for a, b, t in zip(c.x, c.y, c.theta)),
    )
    write_csv_atomic(
        target["cusps.csv"],
        ["type", px, py, "theta"],
        ((c.type, repr(c.x), repr(c.y), repr(c.theta)) for c in smap.folds.cusps),
    )
    write_csv_atomic(
        target["dal_one.csv"],
        ["curve", px, py],
        ((i, repr(float(a)), repr(float(b))) for i, c in enumerate(smap.dal_one) for a, b in zip(c.x, c.y)),
    )
    plot_map(smap, target["map.png"], title)


def show_map(smap, title: str) -> None:
    from .plot_map import envelope_text
    from .plots import DISPLAY, axis_label, display_value

    px, py = smap.x.param, smap.y.param
    n = len(smap.grid.x)
    summary = Table(title=f"{title}: stability map in ({DISPLAY[px][0]}, {DISPLAY[py][0]})", show_header=False)
    summary.add_column("")
    summary.add_column("")
    for name, axis in (("x", smap.x), ("y", smap.y)):
        p = axis.param
        summary.add_row(name, escape(f"{p}: {display_value(p, axis.lo)} to {display_value(p, axis.hi)}"))
    summary.add_row("envelope", escape(f"{envelope_text(smap)} ({smap.envelope.source})"))
    summary.add_row("grid", f"{n} × {n}, {100 * smap.grid.passed_fraction:.3g} % pass")
    speed = "" if smap.folds.omega is None else f" at ω = {display_value('omega', smap.folds.omega)}"
    summary.add_row("fold curves", f"{len(smap.folds.curves)}{speed}")
    summary.add_row("Λδ = 1", f"{len(smap.dal_one)} curves" if smap.dal_one else "-")
    out.print(summary)
    if smap.folds.cusps:
        table = Table(title="cusps (f = f_θ = f_θθ = 0)")
        table.add_column(escape(axis_label(px)), justify="right")
        table.add_column(escape(axis_label(py)), justify="right")
        table.add_column("θ \\[deg]", justify="right")
        for c in smap.folds.cusps:
            table.add_row(f"{c.x * DISPLAY[px][1]:.6g}", f"{c.y * DISPLAY[py][1]:.6g}", f"{math.degrees(c.theta):.6g}")
        out.print(table)
