"""`swash tolerance`: Monte Carlo over manufacturing tolerances (the command; see swash.tolerance)."""

from __future__ import annotations

import math
from contextlib import contextmanager
from pathlib import Path
from typing import Annotated, Optional

import typer
from rich.table import Table

from .cli_support import (
    JsonOpt,
    OutOpt,
    SpecArgs,
    UsageError,
    envelope_options,
    err,
    guarded,
    label,
    load_all,
    out,
    output_paths,
    spec_paths,
)
from .output import fmt, to_json
from .units import RPM

FILES = ["tolerance.csv", "tolerance.png"]


@contextmanager
def progress_bar(total: int, title: str):
    """A progress callback (done, total) drawn on stderr when it is a terminal, else None."""
    if not err.is_terminal:
        yield None
        return
    from rich.progress import Progress

    with Progress(console=err, transient=True) as bar:
        task = bar.add_task(title, total=total)
        yield lambda done, _total: bar.update(task, completed=done)


@guarded
def tolerance(
    ctx: typer.Context,
    specs: SpecArgs = None,
    vary: Annotated[
        list[str],
        typer.Option("--vary", help="FIELD=SPREAD[:normal|uniform], e.g. mG=2%, l=0.1mm; repeat for each field "
                     "(mG, rho, r, l or lambda, c, k, theta_bar, mP, moment)", show_default=False),
    ] = ...,
    samples: Annotated[int, typer.Option("--samples", help="number of Monte Carlo samples")] = 10_000,
    seed: Annotated[int, typer.Option("--seed", help="random seed (same seed, same numbers)")] = 0,
    omega: Annotated[Optional[str], typer.Option("--omega", help="speed range LO:HI, e.g. 0rpm:1500rpm", show_default=False)] = None,
    theta: Annotated[Optional[str], typer.Option("--theta", help="angle window LO:HI, e.g. 0deg:30deg", show_default=False)] = None,
    distribution: Annotated[str, typer.Option("--distribution", help="normal (spread = 1 sd) or uniform (spread = half-width)")] = "normal",
    workers: Annotated[int, typer.Option("--workers", help="local worker processes")] = 1,
    scheduler: Annotated[
        Optional[str], typer.Option("--scheduler", help="run on the Dask cluster at this address (needs swash[dask])", show_default=False)
    ] = None,
    out_dir: OutOpt = Path("swash-out"),
    json_out: JsonOpt = False,
) -> None:
    """Monte Carlo over manufacturing tolerances: Λδ spread, failure fraction and what drives it."""
    from .check import CheckError, resolve_envelope
    from .tolerance import DISTRIBUTIONS, ToleranceError, parse_variations, plot_histogram, write_csv
    from .tolerance import tolerance as run

    if samples < 1:
        raise UsageError(f"--samples must be at least 1; got {samples}")
    if seed < 0:
        raise UsageError(f"--seed must be >= 0; got {seed}")
    if workers < 1:
        raise UsageError(f"--workers must be at least 1; got {workers}")
    if scheduler is not None and workers != 1:
        raise UsageError("give --workers (local processes) or --scheduler (a Dask cluster), not both")
    if distribution not in DISTRIBUTIONS:
        raise UsageError(f"--distribution must be one of {', '.join(DISTRIBUTIONS)}; got {distribution!r}")
    w_span, t_span = envelope_options(omega, theta)
    paths = spec_paths(ctx, specs)
    loaded = load_all(paths)
    files = output_paths(out_dir, paths, FILES)
    jobs = []
    for path, spec in zip(paths, loaded):
        design = spec.to_design()
        try:
            env = resolve_envelope(spec.operating, w_span, t_span)
        except CheckError as exc:
            raise UsageError(f"{label(path)}: --omega/--theta: {exc}") from None
        try:
            variations = parse_variations(vary, design, distribution)
        except ToleranceError as exc:
            raise UsageError(f"{label(path)}: {exc}") from None
        if not design.k > 0:
            raise UsageError(f"{label(path)}: `k` must be positive for tolerance: the envelope check needs a bias spring")
        jobs.append((path, spec, design, env, variations))

    docs = []
    for (path, spec, design, env, variations), target in zip(jobs, files):
        title = spec.name or label(path)
        with progress_bar(samples, f"{title}: {samples:,} samples") as progress:
            try:
                result = run(design, variations, env, samples, seed, workers=workers, scheduler=scheduler, progress=progress)
            except ToleranceError as exc:
                raise UsageError(str(exc)) from None
        write_csv(result, target["tolerance.csv"])
        plot_histogram(result, target["tolerance.png"], title)
        docs.append({"file": label(path), "name": spec.name} | result.as_dict())
        if not json_out:
            show_tolerance(docs[-1], title)
            out.print(f"wrote {target['tolerance.csv']}, {target['tolerance.png']}", markup=False)
    if json_out:
        print(to_json(docs[0] if len(docs) == 1 else docs))


def show_tolerance(doc: dict, title: str) -> None:
    """The human report: Λδ statistics, failures with their reasons, the sensitivity ranking."""
    e, d = doc["envelope"], doc["dal"]
    rpm = lambda w: f"{w / RPM:.6g}"  # noqa: E731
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
    out.print(table)
    lo, hi = doc["fail_ci"]
    reasons = ", ".join(f"{k} {v:,}" for k, v in doc["reasons"].items() if v) or "none"
    out.print(
        f"fail: {doc['failures']:,} of {doc['samples']:,} = {100 * doc['fail_fraction']:.4g} % "
        f"(95 % CI {100 * lo:.4g}-{100 * hi:.4g} %); reasons: {reasons}",
        markup=False,
    )
    table = Table(title="What drives the failures (ranked by |corr(deviation, failure)|)")
    for col in ("field", "nominal", "spread", "relative", "distribution", "sensitivity", "fail % low third", "fail % high third"):
        table.add_column(col, justify="left" if col in ("field", "distribution") else "right")
    pct = lambda v: "-" if v is None else f"{100 * v:.4g}"  # noqa: E731
    for s in doc["sensitivity"]:
        table.add_row(s["field"], fmt(s["nominal"]), fmt(s["spread"]), pct(s["relative"]) + (" %" if s["relative"] else ""),
                      s["distribution"], f"{s['sensitivity']:+.3f}", pct(s["fail_fraction_low"]), pct(s["fail_fraction_high"]))
    out.print(table)
