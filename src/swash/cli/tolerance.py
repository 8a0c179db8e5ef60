"""`swash tolerance`: Monte Carlo over manufacturing tolerances (the failure fraction and what drives it)."""

from __future__ import annotations

import math
from contextlib import contextmanager
from typing import Annotated, Optional

import typer
from rich.table import Table

from ..api import defaults
from ..model.parameters import PARAMETERS, VARIABLE
from ..model.units import RPM
from .common import (
    JsonOpt, NoPlotOpt, OutOpt, SpecArgs, err, fmt, guarded, load_specs, out, present, save, show_table, targets,
)

NAME = "tolerance"
FILES = ["tolerance.csv", "tolerance.png"]


@contextmanager
def progress_bar():
    """A progress callback (done, total) drawn on stderr when it is a terminal, else None; the API tells
    the total (it resolves the number of samples)."""
    if not err.is_terminal:
        yield None
        return
    from rich.progress import Progress

    with Progress(console=err, transient=True) as bar:
        task = bar.add_task("samples", total=None)
        yield lambda done, total: bar.update(task, completed=done, total=total, description=f"{total:,} samples")


@guarded(NAME)
def command(
    ctx: typer.Context,
    specs: SpecArgs = None,
    vary: Annotated[
        list[str],
        typer.Option("--vary", help="FIELD=SPREAD[:normal|uniform], e.g. mG=2%, l=0.1mm; repeat for each field "
                     f"({', '.join(VARIABLE)})", show_default=False),
    ] = ...,
    samples: Annotated[Optional[int], typer.Option(
        "--samples", help=f"number of Monte Carlo samples (default {defaults.MONTE_CARLO_SAMPLES:,})",
        show_default=False)] = None,
    seed: Annotated[Optional[int], typer.Option(
        "--seed", help=f"random seed: same seed, same numbers (default {defaults.SEED})", show_default=False)] = None,
    omega: Annotated[Optional[str], typer.Option("--omega", help="speed range LO:HI, e.g. 0rpm:1500rpm",
                                                 show_default=False)] = None,
    theta: Annotated[Optional[str], typer.Option("--theta", help="angle window LO:HI, e.g. 0deg:30deg",
                                                 show_default=False)] = None,
    distribution: Annotated[Optional[str], typer.Option(
        "--distribution", help=f"normal (spread = 1 sd) or uniform (spread = half-width); default "
        f"{defaults.DISTRIBUTION}", show_default=False)] = None,
    workers: Annotated[Optional[int], typer.Option(
        "--workers", help=f"local worker processes (default {defaults.WORKERS})", show_default=False)] = None,
    scheduler: Annotated[
        Optional[str], typer.Option("--scheduler", show_default=False,
                                    help='run on the Dask cluster at this address (needs pip install "swash[dask]")')
    ] = None,
    out_dir: OutOpt = None,
    no_plot: NoPlotOpt = False,
    json_out: JsonOpt = False,
) -> None:
    """Monte Carlo over manufacturing tolerances: Λδ spread, failure fraction and what drives it."""
    from .. import api

    loaded = load_specs(ctx, specs)
    files = targets(out_dir, json_out, loaded, FILES)
    with progress_bar() as progress:
        results = api.tolerance(loaded, vary, samples, seed, omega, theta, distribution, workers, scheduler, progress)
    save(files, results, contents, not no_plot)
    present(files, results, lambda r: show_tolerance(r.as_dict(), r.source.title), json_out, not no_plot)


def contents(result):
    from ..plots.tolerance import plot_histogram

    return result.tables(), {"tolerance.png": lambda: plot_histogram(result, result.source.title)}


def show_tolerance(doc: dict, title: str) -> None:
    """The human report: Λδ statistics, failures with their reasons, the sensitivity ranking."""

    e, d = doc["envelope"], doc["dal"]
    def rpm(w):
        return f"{w / RPM:.6g}"

    nominal = doc["nominal"]
    out.print(
        f"{title}: {doc['samples']:,} samples, seed {doc['seed']}; envelope {rpm(e['omega_min'])}-{rpm(e['omega_max'])} rpm, "
        f"θ {math.degrees(e['theta_min']):.4g}°-{math.degrees(e['theta_max']):.4g}° ({e['source']}); nominal Λδ = "
        f"{nominal['dal']:.6g}, {'passes' if nominal['passed'] else 'fails: ' + nominal['reason']}",
        markup=False,
    )
    table = Table(title="Λδ over the samples")
    for col in ("mean", "std", "1 %", "50 %", "99 %", "min", "max"):
        table.add_column(col, justify="right")
    table.add_row(*(fmt(d[k], 6) for k in ("mean", "std", "p01", "p50", "p99", "min", "max")))
    show_table(table)
    lo, hi = doc["fail_ci"]
    reasons = ", ".join(f"{k} {v:,}" for k, v in doc["reasons"].items() if v) or "none"
    out.print(
        f"fail: {doc['failures']:,} of {doc['samples']:,} = {100 * doc['fail_fraction']:.4g} % "
        f"(95 % CI {100 * lo:.4g}-{100 * hi:.4g} %); reasons: {reasons}",
        markup=False,
    )
    table = Table(title="What drives the failures (ranked by |corr(deviation, failure)|)")
    for col in ("field", "nominal", "spread", "unit", "relative [%]", "distribution", "sensitivity", "fail [%] low third",
                "fail [%] high third"):
        table.add_column(col.replace("[", "\\["), justify="left" if col in ("field", "unit", "distribution") else "right")
    pct = lambda v: "-" if v is None else f"{100 * v:.4g}"  # noqa: E731
    for s in doc["sensitivity"]:
        p = PARAMETERS[s["field"]]
        table.add_row(s["field"], fmt(s["nominal"] * p.scale), fmt(s["spread"] * p.scale), p.unit or "-",
                      pct(s["relative"]), s["distribution"], f"{s['sensitivity']:+.3f}", pct(s["fail_fraction_low"]),
                      pct(s["fail_fraction_high"]))
    show_table(table)
