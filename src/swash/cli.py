"""The `swash` command line: a thin layer over the API (exit codes 0 ok, 1 fails, 2 bad input)."""

from __future__ import annotations

import functools
import sys
from pathlib import Path
from typing import Annotated, Optional

import typer
from rich.console import Console
from rich.table import Table

from .output import fmt, to_json, write_text_atomic
from .spec import STDIN, SpecError
from .units import QuantityError

app = typer.Typer(
    add_completion=False,
    no_args_is_help=True,
    pretty_exceptions_enable=False,
    help="Dynamics of the variable-stroke swash plate mechanism: DAL, equivalent designs, "
    "simulations and bifurcation diagrams.",
)
WIDE = 160
"""Table width when the output is not a terminal (logs, CI), so columns are not folded."""
out = Console(highlight=False, width=None if sys.stdout.isatty() else WIDE)
err = Console(stderr=True, highlight=False, width=None if sys.stderr.isatty() else WIDE)

EXIT_OK, EXIT_FAIL, EXIT_USAGE = 0, 1, 2


class UsageError(ValueError):
    """A bad option value: the message names the option."""


def guarded(command):
    """Report expected errors on stderr, one line per problem, and exit 2."""

    @functools.wraps(command)
    def run(*args, **kwargs):
        try:
            return command(*args, **kwargs)
        except SpecError as exc:
            for line in exc.problems:
                err.print(f"error: {line}", markup=False)
        except (UsageError, QuantityError) as exc:
            err.print(f"error: {exc}", markup=False)
        raise typer.Exit(EXIT_USAGE)

    return run


def option_value(option: str, parse, *args, **kwargs):
    """Parse an option's text, naming the option in the message when it is bad."""
    try:
        return parse(*args, **kwargs)
    except QuantityError as exc:
        raise UsageError(f"{option}: {exc}") from None


def spec_paths(ctx: typer.Context, paths: list[str] | None) -> list[str]:
    """The specs to read: the paths given, else standard input when it is not a terminal."""
    if paths:
        if paths.count(STDIN) > 1:
            raise UsageError("standard input (-) can be read only once")
        return paths
    if sys.stdin is not None and not sys.stdin.isatty():
        return [STDIN]
    err.print(ctx.get_usage(), markup=False)
    err.print("error: give a spec file (or - to read one from standard input)", markup=False)
    raise typer.Exit(EXIT_USAGE)


def load_all(paths: list[str]):
    """Load every spec, collecting the problems of all of them before failing."""
    from .spec import load_spec

    specs, problems = [], []
    for path in paths:
        try:
            specs.append(load_spec(path))
        except SpecError as exc:
            problems.extend(exc.problems)
    if problems:
        raise SpecError(problems)
    return specs


def label(path: str) -> str:
    return "<stdin>" if path == STDIN else path


SpecArgs = Annotated[Optional[list[str]], typer.Argument(help="spec files (TOML or YAML); - for standard input", show_default=False)]
JsonOpt = Annotated[bool, typer.Option("--json", help="print only JSON on stdout")]


@app.command()
@guarded
def dal(
    ctx: typer.Context,
    specs: SpecArgs = None,
    lambdas: Annotated[
        Optional[str], typer.Option("--lambda", help="sweep λ = l/r as START:STOP:STEP", show_default=False)
    ] = None,
    json_out: JsonOpt = False,
) -> None:
    """Dimensionless arm length Λδ, Cδ, Kδ, ν (eqs. 12-13) and the stability of θ = 0."""
    from . import api
    from .units import grid, parse_span

    paths = spec_paths(ctx, specs)
    sweep = None
    if lambdas is not None:
        start, stop, step = option_value("--lambda", parse_span, lambdas, "dimensionless", step=True)
        sweep = option_value("--lambda", grid, start, stop, step)
        if start <= 0:
            raise UsageError(f"--lambda: λ must be positive; got {start}")
    loaded = load_all(paths)
    rows = []
    for path, spec in zip(paths, loaded):
        for row in api.dal(spec, sweep):
            rows.append({"file": label(path), "name": spec.name} | row.as_dict())
    if json_out:
        print(to_json(rows))
        return
    table = Table(title="Dimensionless arm length (eqs. 12-13)")
    for col in ("spec", "λ", "l \\[mm]", "δ", "Λ0", "Λ1", "Λδ", "Cδ", "Kδ", "ν", "θ = 0 (c = k = 0)"):
        table.add_column(col, justify="left" if col in ("spec", "θ = 0 (c = k = 0)") else "right")
    for r in rows:
        table.add_row(
            r["name"] or r["file"],
            fmt(r["lambda"], 4),
            fmt(r["l"] * 1e3, 5),
            str(r["delta"]),
            fmt(r["dal0"], 5),
            fmt(r["dal1"], 5),
            fmt(r["dal"], 5),
            fmt(r["C"], 4),
            fmt(r["K"], 4),
            fmt(r["nu"], 4),
            r["verdict"],
        )
    out.print(table)


@app.command()
@guarded
def convert(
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
    from . import api
    from .model import dimensionless_form
    from .spec import design_to_dict, dump_spec

    if to_delta not in (0, 1):
        raise UsageError(f"--to-delta must be 0 or 1; got {to_delta}")
    if target_dal is not None and not target_dal > 0:
        raise UsageError(f"--target-dal must be positive; got {target_dal}")
    if output is not None and output.suffix.lower() not in (".toml", ".yaml", ".yml"):
        raise UsageError(f"-o: the file must end in .toml, .yaml or .yml; got {str(output)!r}")
    (path,) = spec_paths(ctx, [spec] if spec else None)
    (source,) = load_all([path])
    result = api.convert(source, to_delta, target_dal)
    rng = result.attainable
    attainable = {
        "delta": to_delta,
        "dal_min": rng.minimum,
        "l_at_min": rng.l_at_minimum,
        "min_attained": rng.l_at_minimum is not None,
    }
    if not result.success:
        if json_out:
            print(to_json({"designs": [], "target_dal": result.target_dal, "attainable": attainable}))
        where = f" at l = {rng.l_at_minimum * 1e3:.5g} mm" if rng.l_at_minimum is not None else " (not attained)"
        bound = ">=" if rng.l_at_minimum is not None else ">"
        err.print(
            f"no physical arm length gives Λ{to_delta} = {result.target_dal:.6g} under δ = {to_delta}: "
            f"the attainable range is Λ{to_delta} {bound} {rng.minimum:.6g}{where}",
            markup=False,
        )
        raise typer.Exit(EXIT_FAIL)

    forms = [dimensionless_form(d) for d in result.designs]
    has_followers = result.source.has_followers
    designs = []
    for i, (d, f) in enumerate(zip(result.designs, forms)):
        entry = {"l": d.l, "lambda": d.lam, "delta": d.delta, "c": d.c, "k": d.k, "dal": f.dal, "C": f.C, "K": f.K}
        entry["chosen"] = i == result.chosen
        entry["exact_twin"] = not has_followers and target_dal is None
        if has_followers:
            entry["follower_inertia_change"] = result.follower_mismatch(i)
        designs.append(entry)

    name = f"{source.name or label(path)} as delta = {to_delta}"
    spec_text = dump_spec(design_to_dict(result.design, name, source), output.suffix if output else ".toml")
    if output is not None:
        write_text_atomic(output, spec_text)
    if json_out:
        print(to_json({"designs": designs, "target_dal": result.target_dal, "attainable": attainable}))
        return

    table_console = out if (output is not None) else err
    src_form = dimensionless_form(result.source)
    table = Table(title=f"Equivalent design under δ = {to_delta} (eq. 18)")
    table.add_column("")
    table.add_column("source", justify="right")
    columns = [(result.chosen, "new (chosen)")] + [(i, "other root") for i in range(len(designs)) if i != result.chosen]
    for _, title in columns:
        table.add_column(title, justify="right")
    rows = [
        ("l \\[mm]", lambda d, f: fmt(d.l * 1e3, 6)),
        ("λ", lambda d, f: fmt(d.lam, 6)),
        ("δ", lambda d, f: str(d.delta)),
        ("Λδ", lambda d, f: fmt(f.dal, 8)),
        ("c \\[N·m·s/rad]", lambda d, f: fmt(d.c, 6)),
        ("k \\[N·m/rad]", lambda d, f: fmt(d.k, 6)),
        ("Cδ", lambda d, f: fmt(f.C, 6)),
        ("Kδ", lambda d, f: fmt(f.K, 6)),
    ]
    for title, cell in rows:
        table.add_row(title, cell(result.source, src_form), *(cell(result.designs[i], forms[i]) for i, _ in columns))
    table_console.print(table)
    if has_followers:
        table_console.print(
            f"note: the followers keep mP = {result.source.mP:g} kg, so the twin is close but not exact: "
            f"MP/A changes by {100 * result.follower_mismatch():+.3g} %",
            markup=False,
        )
    if output is not None:
        table_console.print(f"wrote {output}", markup=False)
    else:
        sys.stdout.write(spec_text)


def output_paths(out_dir: Path, paths: list[str], names: list[str]) -> list[dict[str, Path]]:
    """One file set per spec: plain names with one spec, named after each spec with several."""
    if len(paths) == 1:
        return [{n: out_dir / n for n in names}]
    stems = [Path(p).stem if p != STDIN else "stdin" for p in paths]
    if len(set(stems)) != len(stems):
        raise UsageError("several specs share a file name; give them distinct names or run them one by one")
    return [{n: out_dir / f"{stem}_{n}" for n in names} for stem in stems]


OutOpt = Annotated[Path, typer.Option("--out", help="folder for the CSV and PNG outputs (created if missing)")]


@app.command()
@guarded
def bifurcate(
    ctx: typer.Context,
    specs: SpecArgs = None,
    param: Annotated[
        Optional[str], typer.Option("--param", help="omega, lambda, l, k, theta_bar, rho, mG, r, moment or mP", show_default=False)
    ] = None,
    span: Annotated[Optional[str], typer.Option("--range", help="parameter range START:STOP (units allowed)", show_default=False)] = None,
    theta_span: Annotated[
        Optional[str], typer.Option("--theta-range", help="θ window START:STOP, e.g. -10deg:60deg", show_default=False)
    ] = None,
    omega: Annotated[
        Optional[str], typer.Option("--omega", help="fixed shaft speed of a non-ω sweep, e.g. 3000rpm", show_default=False)
    ] = None,
    out_dir: OutOpt = Path("swash-out"),
    json_out: JsonOpt = False,
) -> None:
    """Bifurcation diagram of the equilibria in one parameter, by continuation (eqs. 10-11)."""
    from .bifurcation import SweepError
    from .bifurcation import bifurcate as trace
    from .model import PARAMETER_DIMENSIONS, PARAMETERS
    from .units import parse_span, to_si

    if param is not None and param not in PARAMETERS:
        raise UsageError(f"--param must be one of {', '.join(PARAMETERS)}; got {param!r}")
    paths = spec_paths(ctx, specs)
    loaded = load_all(paths)
    files = output_paths(out_dir, paths, ["branches.csv", "special_points.csv", "bifurcation.png"])
    results = []
    for path, spec in zip(paths, loaded):
        sweep = spec.sweep
        name = param or (sweep.param if sweep else None)
        if name is None:
            raise UsageError(f"{label(path)}: give --param (the spec has no [sweep] table)")
        same = sweep is not None and sweep.param == name
        p_range = (
            option_value("--range", parse_span, span, PARAMETER_DIMENSIONS[name], step=False)
            if span is not None
            else (sweep.range if same else None)
        )
        t_range = (
            option_value("--theta-range", parse_span, theta_span, "angle", step=False)
            if theta_span is not None
            else (sweep.theta_range if sweep else None)
        )
        w = option_value("--omega", to_si, omega, "angular_speed") if omega is not None else (sweep.omega if sweep else None)
        design = spec.to_design()
        omega_max = spec.operating.omega_max if spec.operating else None
        try:
            diagram = trace(design, name, p_range, t_range, w, omega_max)
        except SweepError as exc:
            raise UsageError(f"{label(path)}: {exc}") from None
        results.append((path, spec, diagram))

    for (path, spec, diagram), target in zip(results, files):
        write_bifurcation(diagram, target, spec.name or label(path))
    if json_out:
        docs = [{"file": label(p), "name": s.name} | d.as_dict() for p, s, d in results]
        print(to_json(docs[0] if len(docs) == 1 else docs))
        return
    for (path, spec, diagram), target in zip(results, files):
        show_special_points(diagram, spec.name or label(path))
        out.print(f"wrote {target['branches.csv']}, {target['special_points.csv']}, {target['bifurcation.png']}", markup=False)


def write_bifurcation(diagram, target: dict[str, Path], title: str) -> None:
    from .output import write_csv_atomic
    from .plots import plot_bifurcation

    name = diagram.param
    rows = (
        (i, repr(float(p)), repr(float(t)), int(s))
        for i, b in enumerate(diagram.branches)
        for p, t, s in zip(b.param, b.theta, b.stable)
    )
    write_csv_atomic(target["branches.csv"], ["branch", name, "theta", "stable"], rows)
    write_csv_atomic(
        target["special_points.csv"],
        ["type", name, "theta"],
        ((s.type, repr(s.param), repr(s.theta)) for s in diagram.special_points),
    )
    plot_bifurcation(diagram, target["bifurcation.png"], title)


def show_special_points(diagram, title: str) -> None:
    import math

    from .plots import axis_label, display_value

    table = Table(title=f"{title}: special points in {axis_label(diagram.param)}")
    table.add_column("type")
    table.add_column(diagram.param, justify="right")
    table.add_column("θ \\[deg]", justify="right")
    for s in diagram.special_points:
        table.add_row(s.type, display_value(diagram.param, s.param), f"{math.degrees(s.theta):.6g}")
    if not diagram.special_points:
        table.add_row("(none)", "-", "-")
    out.print(table)
    stable = sum(int(b.stable.any()) for b in diagram.branches)
    out.print(f"{len(diagram.branches)} branches ({stable} with stable parts)", markup=False)


@app.command()
def schema() -> None:
    """Print the JSON Schema of spec files (for editors)."""
    from .spec import json_schema

    print(to_json(json_schema()))


def main() -> None:
    app()
