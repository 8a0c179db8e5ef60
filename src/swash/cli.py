"""The `swash` command line: a thin layer over the API (exit codes 0 ok, 1 fails, 2 bad input)."""

from __future__ import annotations

import math
import sys
from pathlib import Path
from typing import Annotated, Optional

import typer
from rich.table import Table

from .cli_support import (
    EXIT_FAIL,
    JsonOpt,
    OutOpt,
    SpecArgs,
    UsageError,
    envelope_options,
    err,
    guarded,
    label,
    load_all,
    option_value,
    out,
    output_paths,
    print_documents,
    spec_paths,
    with_progress,
)
from .output import fmt, to_json, write_text_atomic
from .spec import STDIN, SpecError
from .units import RPM

MAX_SAMPLES = 1_000_000
MAX_STORED_SAMPLES = 50_000_000
"""Output samples of one simulate batch (each run keeps θ and θ' at every sample)."""

app = typer.Typer(
    add_completion=False,
    no_args_is_help=True,
    pretty_exceptions_enable=False,
    help="Dynamics of the variable-stroke swash plate mechanism: DAL, equivalent designs, "
    "simulations and bifurcation diagrams.",
)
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
    if target_dal is not None and not (target_dal > 0 and math.isfinite(target_dal)):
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
        print_documents(results)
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


def read_speed_profile(path: Path):
    """A CSV with columns t [s] and rpm, t increasing: ω(t) interpolated linearly."""
    import csv

    from .simulation import SpeedProfile

    where = f"--omega-profile {path}"
    try:
        with path.open(newline="", encoding="utf-8") as fh:
            rows = list(csv.DictReader(fh))
    except FileNotFoundError:
        raise UsageError(f"{where}: no such file") from None
    except (OSError, UnicodeDecodeError, csv.Error) as exc:
        raise UsageError(f"{where}: cannot read ({exc})") from None
    if not rows or not {"t", "rpm"} <= set(rows[0]):
        raise UsageError(f"{where}: needs a header with columns `t` and `rpm` and at least one row")
    t, rpm = [], []
    for line, row in enumerate(rows, start=2):
        try:
            tv, wv = float(row["t"]), float(row["rpm"])
        except (TypeError, ValueError):
            raise UsageError(f"{where}: line {line}: `t` and `rpm` must be numbers; got {row['t']!r}, {row['rpm']!r}") from None
        if not (math.isfinite(tv) and math.isfinite(wv)) or wv < 0:
            raise UsageError(f"{where}: line {line}: t must be finite and rpm finite and >= 0")
        if t and not tv > t[-1]:
            raise UsageError(f"{where}: line {line}: t must increase; got {tv} after {t[-1]}")
        t.append(tv)
        rpm.append(wv)
    if t[0] > 0:
        t.insert(0, 0.0)
        rpm.insert(0, rpm[0])
    return SpeedProfile.table(t, [w * RPM for w in rpm], str(path))


def speed_profile(omega: str | None, ramp_time: float | None, profile: Path | None, t_end: float | None):
    """ω(t) from the options; a ramp with neither --ramp-time nor --t-end comes back as its two speeds."""
    from .simulation import SpeedProfile
    from .units import parse_span, to_si

    if (omega is None) == (profile is None):
        raise UsageError("give one of --omega (3000rpm, or a ramp 0rpm:6000rpm) and --omega-profile FILE.csv")
    if profile is not None:
        return read_speed_profile(profile)
    if ":" in omega:
        w0, w1 = option_value("--omega", parse_span, omega, "angular_speed", step=False)
        if w0 < 0 or w1 < 0:
            raise UsageError(f"--omega: speeds must be >= 0; got {omega!r}")
        duration = ramp_time if ramp_time is not None else t_end
        if duration is None:
            return (w0, w1)  # a ramp over the whole run, whose length the designs set
        return SpeedProfile.ramp(w0, w1, duration)
    w = option_value("--omega", to_si, omega, "angular_speed")
    if w < 0:
        raise UsageError(f"--omega must be >= 0; got {omega!r}")
    return SpeedProfile.constant(w)


def initial_angles(text: str | None) -> list[float] | None:
    from .units import grid, parse_span, to_si

    if text is None:
        return None
    if text.count(":") == 2:
        return option_value("--theta0", grid, *option_value("--theta0", parse_span, text, "angle", step=True))
    if ":" in text:
        raise UsageError(f"--theta0: give an angle or a grid START:STOP:STEP; got {text!r}")
    return [option_value("--theta0", to_si, text, "angle")]


def summary_row(path: str, spec, run, t_end: float, t_end_note: str, profile) -> dict:
    s = run.summary
    return {
        "file": label(path),
        "name": spec.name,
        "theta0": run.theta0,
        "theta_dot0": run.theta_dot0,
        "t_end": t_end,
        "t_end_source": t_end_note,
        "omega_profile": profile.description,
        "omega_final": float(run.omega[-1]),
        "status": s.status,
        "message": s.message,
        "final_theta": s.final_theta,
        "min_theta": s.min_theta,
        "max_theta": s.max_theta,
        "overshoot": s.overshoot,
        "settling_time": s.settling_time,
        "equilibrium": s.equilibrium,
        "settled": s.settled,
        "tracked_equilibrium": s.tracked,
        "on_tracked_branch": s.on_tracked_branch,
        "branch_lost_speed": s.branch_lost_speed,
        "branch_lost_time": s.branch_lost_time,
        "impacts": [
            {"t": i.t, "theta": i.q, "theta_dot_before": i.q_dot_before, "theta_dot_after": i.q_dot_after, "stop": i.stop}
            for i in run.impacts
        ],
        "sticking": [[a, b] for a, b in run.sticking],
    }


@app.command()
@guarded
def simulate(
    ctx: typer.Context,
    specs: SpecArgs = None,
    omega: Annotated[
        Optional[str], typer.Option("--omega", help="shaft speed 3000rpm, or a linear ramp 0rpm:6000rpm", show_default=False)
    ] = None,
    ramp_time: Annotated[Optional[float], typer.Option("--ramp-time", help="ramp duration [s] (default: the whole run)", show_default=False)] = None,
    omega_profile: Annotated[
        Optional[Path], typer.Option("--omega-profile", help="CSV with columns t [s] and rpm", show_default=False)
    ] = None,
    t_end: Annotated[Optional[float], typer.Option("--t-end", help="end time [s] (default: long enough to settle)", show_default=False)] = None,
    theta0: Annotated[
        Optional[str], typer.Option("--theta0", help="initial angle, or a grid -10deg:40deg:1deg (default θ̄)", show_default=False)
    ] = None,
    theta_dot0: Annotated[float, typer.Option("--theta-dot0", help="initial angular velocity [rad/s]")] = 0.0,
    rtol: Annotated[float, typer.Option("--rtol", help="relative tolerance")] = 1e-8,
    atol: Annotated[float, typer.Option("--atol", help="absolute tolerance")] = 1e-10,
    samples: Annotated[int, typer.Option("--samples", help="points of the uniform output grid")] = 2001,
    out_dir: OutOpt = Path("swash-out"),
    json_out: JsonOpt = False,
) -> None:
    """Time simulation of the swash angle under a speed profile (eq. 10, eq. 11 without followers)."""
    from .simulation import simulate as run_batch

    if t_end is not None and not (t_end > 0 and math.isfinite(t_end)):
        raise UsageError(f"--t-end must be positive; got {t_end}")
    if ramp_time is not None and not (ramp_time > 0 and math.isfinite(ramp_time)):
        raise UsageError(f"--ramp-time must be positive; got {ramp_time}")
    if not (0 < rtol < 1) or not (atol > 0):
        raise UsageError(f"--rtol must lie in (0, 1) and --atol be positive; got {rtol}, {atol}")
    if not 2 <= samples <= MAX_SAMPLES:
        raise UsageError(f"--samples must be from 2 to {MAX_SAMPLES}; got {samples}")
    if not math.isfinite(theta_dot0):
        raise UsageError(f"--theta-dot0 must be finite; got {theta_dot0}")
    profile = speed_profile(omega, ramp_time, omega_profile, t_end)
    angles = initial_angles(theta0)
    paths = spec_paths(ctx, specs)
    loaded = load_all(paths)
    designs = [s.to_design() for s in loaded]
    for path, d in zip(paths, designs):
        for a in angles or [d.theta_bar]:
            if d.has_followers and abs(a) >= math.radians(89.0):
                raise UsageError(f"{label(path)}: --theta0 must lie within ±89 deg with followers; got {math.degrees(a):g} deg")
    stops = [sp.stop_limits() for sp in loaded]
    for path, st, d in zip(paths, stops, designs):
        if st is not None:
            for a in angles or [d.theta_bar]:
                if not st[0] <= a <= st[1]:
                    raise UsageError(f"{label(path)}: the initial angle {math.degrees(a):g} deg lies outside the stops")
    files = output_paths(out_dir, paths, ["trajectory.csv", "trajectory.png"])

    from .simulation import default_t_end, whole_run_ramp

    note = "given (--t-end)" if t_end is not None else "default: the profile's end plus five 2 % settling times"
    if isinstance(profile, tuple):
        profile = whole_run_ramp(designs, *profile, angles or [None])
        t_end = profile.end
        note = "default: a ramp over the whole run, four settling allowances at the final speed"
    if t_end is None:
        t_end = max(default_t_end(d, profile, a) for d in designs for a in (angles or [d.theta_bar]))
    count = len(designs) * (len(angles) if angles else 1)
    if count * samples > MAX_STORED_SAMPLES:
        raise UsageError(f"{count} runs of {samples} samples are more than the {MAX_STORED_SAMPLES:.0e} samples a batch "
                         "may hold; use fewer --theta0 values or --samples")
    runs = with_progress(count, lambda progress: run_batch(
        designs, profile, theta0=angles, theta_dot0=theta_dot0, t_end=t_end, rtol=rtol, atol=atol,
        samples=samples, stops=stops, progress=progress))
    per_spec = len(angles) if angles else 1
    groups = [runs[i * per_spec:(i + 1) * per_spec] for i in range(len(designs))]
    for (path, spec, group), target in zip(zip(paths, loaded, groups), files):
        write_trajectories(group, target, spec.name or label(path), grid=angles is not None and len(angles) > 1)
    rows = [summary_row(p, s, r, t_end, note, profile) for p, s, g in zip(paths, loaded, groups) for r in g]
    failed = any(r["status"] != "finished" for r in rows)
    if json_out:
        print(to_json(rows))
    else:
        show_simulation(rows, t_end, note, profile)
        for target in files:
            out.print(f"wrote {target['trajectory.csv']}, {target['trajectory.png']}", markup=False)
    bad = [r for r in rows if r["status"] != "finished"]
    for r in bad[:3]:
        err.print(f"error: {r['file']} (θ0 = {math.degrees(r['theta0']):.4g} deg): {r['message']}", markup=False)
    if len(bad) > 3:
        err.print(f"error: {len(bad) - 3} more runs did not finish (see --json)", markup=False)
    if failed:
        raise typer.Exit(EXIT_FAIL)


def write_trajectories(group, target: dict[str, Path], title: str, grid: bool) -> None:
    from .output import write_csv_atomic
    from .plots import plot_trajectories

    bore = group[0].displacement is not None
    header = (["theta0"] if grid else []) + ["t", "theta", "theta_dot", "omega"] + (["displacement"] if bore else [])

    def rows():
        for run in group:
            disp = run.displacement
            for j in range(len(run.t)):
                row = ([repr(run.theta0)] if grid else []) + [
                    repr(float(run.t[j])), repr(float(run.theta[j])), repr(float(run.theta_dot[j])), repr(float(run.omega[j]))
                ]
                if bore:
                    row.append(repr(float(disp[j])))
                yield row

    write_csv_atomic(target["trajectory.csv"], header, rows())
    plot_trajectories(group, target["trajectory.png"], title)


def show_simulation(rows: list[dict], t_end: float, note: str, profile) -> None:
    deg = lambda v: "-" if v is None else f"{math.degrees(v):.5g}"  # noqa: E731
    table = Table(title=f"Simulation: {profile.description}, t_end = {t_end:.4g} s ({note})")
    for col in ("spec", "θ0 \\[deg]", "final θ", "min θ", "max θ", "overshoot", "2 % settling \\[s]", "equilibrium \\[deg]", "branch", "status"):
        table.add_column(col, justify="left" if col in ("spec", "branch", "status") else "right")
    shown = rows if len(rows) <= 40 else rows[:20] + rows[-20:]
    for r in shown:
        if r["branch_lost_speed"] is not None:
            branch = f"left at {r['branch_lost_speed'] / RPM:.6g} rpm (t = {r['branch_lost_time']:.4g} s)"
        else:
            branch = "followed" if r["on_tracked_branch"] else ("not settled" if not r["settled"] else "other")
        table.add_row(
            r["name"] or r["file"], deg(r["theta0"]), deg(r["final_theta"]), deg(r["min_theta"]), deg(r["max_theta"]),
            "-" if r["overshoot"] is None else f"{100 * r['overshoot']:.3g} %",
            "-" if r["settling_time"] is None else f"{r['settling_time']:.4g}",
            deg(r["equilibrium"]) + (" (settled)" if r["settled"] else ""),
            branch, r["status"] + (f", {len(r['impacts'])} impacts" if r["impacts"] else ""),
        )
    out.print(table)
    if len(rows) > 40:
        out.print(f"({len(rows) - 40} more runs in --json)", markup=False)


def failure_text(r: dict) -> str:
    rpm = lambda w: f"{w / RPM:.6g} rpm"  # noqa: E731
    if r["passed"]:
        return "-"
    if r["reason"] == "fold":
        return f"fold at {rpm(r['fail_speed'])} (θ = {math.degrees(r['fail_theta']):.4g}°): the plate jumps"
    if r["reason"] == "loses_stability":
        return f"loses stability at {rpm(r['fail_speed'])} (branch point at θ = {math.degrees(r['fail_theta']):.4g}°)"
    if r["reason"] == "leaves_window":
        return f"leaves the window at {rpm(r['fail_speed'])} (θ = {math.degrees(r['fail_theta']):.4g}°)"
    return f"outside the window at {rpm(r['fail_speed'])} (θ = {math.degrees(r['fail_theta']):.4g}°)"


@app.command()
@guarded
def check(
    ctx: typer.Context,
    specs: SpecArgs = None,
    omega: Annotated[Optional[str], typer.Option("--omega", help="speed range LO:HI, e.g. 0rpm:1500rpm", show_default=False)] = None,
    theta: Annotated[Optional[str], typer.Option("--theta", help="angle window LO:HI, e.g. 0deg:30deg", show_default=False)] = None,
    suggest: Annotated[bool, typer.Option("--suggest", help="for failing designs: the smallest k, nearest λ and θ̄ that pass")] = False,
    out_dir: OutOpt = Path("swash-out"),
    json_out: JsonOpt = False,
) -> None:
    """Does the operating equilibrium hold across the envelope? Exit 0 all pass, 1 any fails (for CI)."""
    from .check import NO_SPRING, CheckError, resolve_envelope
    from .check import check as run_check
    from .check import suggest as find_suggestions
    from .spec import design_to_dict, dump_spec

    w_span, t_span = envelope_options(omega, theta)
    paths = spec_paths(ctx, specs)
    loaded = load_all(paths)
    envs, problems = [], []
    for path, spec in zip(paths, loaded):
        try:
            envs.append(resolve_envelope(spec.operating, w_span, t_span))
            if not spec.k > 0:
                raise CheckError(NO_SPRING)
        except CheckError as exc:
            problems.append(f"{label(path)}: {exc}")
    if problems:
        raise SpecError(problems)
    results = [None] * len(paths)
    for env in dict.fromkeys(envs):  # one vectorised check per distinct envelope
        idx = [i for i, e in enumerate(envs) if e == env]
        for i, res in zip(idx, run_check([loaded[i].to_design() for i in idx], env)):
            results[i] = res
    rows = []
    for path, spec, env, res in zip(paths, loaded, envs, results):
        env_dict = {"omega_min": env.omega_min, "omega_max": env.omega_max, "theta_min": env.theta_min,
                    "theta_max": env.theta_max, "source": env.source}
        rows.append((path, spec, env, {"file": label(path), "name": spec.name, "envelope": env_dict} | res.as_dict()))
    if suggest:
        for path, spec, env, row in rows:
            if row["passed"]:
                continue
            stem = "stdin" if path == STDIN else Path(path).stem
            found = find_suggestions(spec.to_design(), env)
            row["suggestions"] = {}
            for field_name, sug in found.items():
                if sug is None:
                    row["suggestions"][field_name] = None
                    continue
                target = out_dir / f"{stem}_{field_name}.toml"
                name = f"{spec.name or stem} ({field_name} = {sug.value:.6g})"
                data = design_to_dict(sug.design, name, spec)
                data["operating"] = {key: row["envelope"][key] for key in ("omega_min", "omega_max", "theta_min", "theta_max")}
                write_text_atomic(target, dump_spec(data, ".toml"))
                row["suggestions"][field_name] = {"value": sug.value, "passes": sug.result.passed, "spec": str(target)}
    results = [row for *_, row in rows]
    if json_out:
        print(to_json(results))
    else:
        show_check(results)
    if not all(r["passed"] for r in results):
        raise typer.Exit(EXIT_FAIL)


def show_check(results: list[dict]) -> None:
    rpm = lambda w: "-" if w is None else f"{w / RPM:.6g}"  # noqa: E731
    deg = lambda t: "-" if t is None else f"{math.degrees(t):.4g}"  # noqa: E731
    envs = {(r["envelope"]["omega_min"], r["envelope"]["omega_max"], r["envelope"]["theta_min"],
             r["envelope"]["theta_max"], r["envelope"]["source"]) for r in results}
    if len(envs) == 1:
        (w0, w1, t0, t1, src), = envs
        title = f"Envelope check: {rpm(w0)}-{rpm(w1)} rpm, θ {deg(t0)}°-{deg(t1)}° ({src})"
    else:
        title = "Envelope check (envelopes differ per spec: see --json)"
    table = Table(title=title)
    for col in ("spec", "verdict", "first failure", "θ at ω_min [deg]", "θ at ω_max [deg]", "margin to fold [rpm]",
                "min f'(θ*) [N·m/rad]", "returns at [rpm]"):
        table.add_column(col.replace("[", "\\["), justify="left" if col in ("spec", "verdict", "first failure") else "right")
    for r in results:
        margin = "-" if r["margin"] is None else f"{r['margin'] / RPM:+.6g}"
        table.add_row(
            r["name"] or r["file"], "[green]PASS[/]" if r["passed"] else "[red]FAIL[/]", failure_text(r),
            deg(r["theta_at_min"]), deg(r["theta_at_max"]), margin,
            "-" if r["min_stiffness"] is None else f"{r['min_stiffness']:.4g}", rpm(r["return_speed"]),
        )
    out.print(table)
    for r in results:
        for field_name, sug in (r.get("suggestions") or {}).items():
            what = {"k": "smallest spring k", "lambda": "nearest λ", "theta_bar": "nearest θ̄"}[field_name]
            if sug is None:
                out.print(f"{r['name'] or r['file']}: no {what} in the searched range passes", markup=False)
            else:
                value = f"{math.degrees(sug['value']):.6g} deg" if field_name == "theta_bar" else f"{sug['value']:.6g}"
                out.print(f"{r['name'] or r['file']}: {what} that passes: {value} -> {sug['spec']}", markup=False)
    if any(r.get("suggestions") for r in results):
        out.print("note: each suggestion sits on the pass/fail boundary of this envelope (it passes with no margin); "
                  "the written specs carry the envelope; add a margin for tolerances (see `swash tolerance`)", markup=False)


@app.command()
def schema(json_out: JsonOpt = False) -> None:
    """Print the JSON Schema of spec files (for editors; it is JSON with or without --json)."""
    from .spec import json_schema

    print(to_json(json_schema()))


def main() -> None:
    app()


# Commands kept in modules of their own, registered here so that `swash --help` lists them all.
from .cli_tolerance import tolerance  # noqa: E402

app.command()(tolerance)
from .cli_map import map_command  # noqa: E402

app.command("map")(map_command)
