"""`swash loop`: the crankcase loop (Pc, and Ps with a suction line, as states): its steady state at the spec's
valve command, the control characteristic by continuation, a step response, the state-space model (exit 0
when the loop is stable, 1 when it is unstable or has no steady state, for CI)."""

from __future__ import annotations

import math
from typing import Annotated, Optional

import typer
from rich.table import Table

from ..model.units import BAR, CM3, G_PER_S, KW, MM2, RPM
from .common import (
    EXIT_FAIL, JsonOpt, NoPlotOpt, OutOpt, SpecArgs, cell, guarded, load_specs, notes, out, present, quantity_table,
    save, say, targets,
)

NAME = "loop"
FILES = ["loop.csv", "loop.png"]
LINEAR_FILES = ["loop.mat", "loop.npz", "bode.png"]
WINDOW_WORDS = {"spec": "[operating]", "default": "default"}
OMEGA_WORDS = {"option": "--omega", "spec": "the spec's [operating] omega_max", "default": "default"}


@guarded(NAME)
def command(
    ctx: typer.Context,
    specs: SpecArgs = None,
    omega: Annotated[Optional[str], typer.Option(
        "--omega", help="shaft speed with its unit, e.g. 3000rpm; default: the spec's omega_max, else 1500rpm",
        show_default=False)] = None,
    sweep: Annotated[Optional[str], typer.Option(
        "--sweep", help="the control characteristic: P:LO:HI with P the valve command (current or area), omega, "
        "suction or inflow, e.g. current:0A:1.2A", show_default=False)] = None,
    speeds: Annotated[Optional[str], typer.Option(
        "--speeds", help="the speeds of the characteristic, e.g. 1500rpm,3000rpm,6000rpm; default: --omega, else "
        "five over the spec's [operating] speeds", show_default=False)] = None,
    step: Annotated[Optional[str], typer.Option(
        "--step", help="a step response from the steady state at U0: P:U0:U1, e.g. current:0.3A:0.9A",
        show_default=False)] = None,
    t_end: Annotated[Optional[str], typer.Option(
        "--t-end", help="the step's duration, e.g. 60s; default: ten of the loop's slowest time constants",
        show_default=False)] = None,
    plate: Annotated[Optional[str], typer.Option(
        "--plate", help="the plate in a step: dynamic (eq. 10, the default) or quasi-static (at rest under Pc)",
        show_default=False)] = None,
    linearize: Annotated[bool, typer.Option(
        "--linearize", help="the state-space model A, B, C, D at the steady state (loop.mat, loop.npz, bode.png)")
    ] = False,
    out_dir: OutOpt = None,
    no_plot: NoPlotOpt = False,
    json_out: JsonOpt = False,
) -> None:
    """The crankcase loop: steady state, control characteristic (--sweep), step response (--step), linear model
    (--linearize); exit 0 when the loop is stable, 1 when it is unstable or has no steady state (for CI)."""
    from ..api.loop import loop

    loaded = load_specs(ctx, specs)
    results = loop(loaded, omega, sweep, speeds, step, t_end, plate, linearize)
    files = targets(out_dir, json_out, loaded, FILES + (LINEAR_FILES if linearize else []))
    for target, r in zip(files or [], results):
        if r.linear is None:  # no steady state to linearise about
            for name in LINEAR_FILES:
                target.pop(name, None)
    notes(results)
    save(files, results, contents, not no_plot)
    present(files, results, show, json_out, not no_plot)
    if not all(r.stable for r in results):
        raise typer.Exit(EXIT_FAIL)


def contents(result):
    """loop.csv and loop.png, and with the linear model loop.mat, loop.npz and bode.png."""
    from ..plots.loop import bode_figure, figure

    figures = {"loop.png": lambda: figure(result)}
    files = {}
    if result.linear is not None:
        from ..io.writers import mat_writer, npz_writer

        figures["bode.png"] = lambda: bode_figure(result)
        files = {"loop.mat": mat_writer(result.linear.matrices()), "loop.npz": npz_writer(result.linear.matrices())}
    return result.tables(), figures, files


def _deg(x) -> str:
    return "-" if x is None else f"{math.degrees(x):.6g}"


def _verdict(r) -> str:
    words = {"stable": "[green]STABLE[/]", "unstable": "[red]UNSTABLE[/]", "outside_window": "[red]OUTSIDE WINDOW[/]",
             "none": "[red]NO STEADY STATE[/]"}
    return words[r.status]


def _command(r, value: float) -> str:
    return f"{value:.6g} A" if r.command_name == "current" else f"{value / MM2:.6g} mm²"


def show(r) -> None:
    w = r.inputs["omega"]
    boundary = (f"Ps = {r.inputs['suction'] / BAR:.6g} bar given" if "suction" in r.inputs
                else f"inflow {r.inputs['inflow'] / G_PER_S:.6g} g/s")
    table, row = quantity_table(f"{r.source.title}: crankcase loop at {w / RPM:.6g} rpm "
                                f"({OMEGA_WORDS.get(r.sources.get('omega'), 'given')}), "
                                f"{r.command_name} {_command(r, r.inputs[r.command_name])}, {boundary}")

    row("verdict", _verdict(r), "", r.message)
    lo, hi = r.window
    s = r.state
    if s is not None:
        row("swash angle θ", _deg(s.theta), "deg", f"window {math.degrees(lo):.4g}° to {math.degrees(hi):.4g}°")
        row("crankcase Pc", f"{s.crankcase / BAR:.6g}", "bar")
        row("suction Ps", f"{s.suction / BAR:.6g}", "bar", "a state of the loop" if len(s.y) > 3 else "given")
        row("displacement", f"{s.displacement / CM3:.6g}", "cm³/rev")
        row("mean shaft torque", f"{s.mean_torque:.6g}", "N·m", f"indicated power {s.power / KW:.4g} kW")
        f = s.flows
        row("blow-by / valve / bleed", " / ".join(f"{f[k] / G_PER_S:.5g}" for k in ("blow_by", "valve", "bleed")), "g/s",
            f"into the crankcase, into it, out of it; balance {f['residual'] / G_PER_S:.2g} g/s")
        if f["draw"] is not None:
            row("draw / inflow", f"{f['draw'] / G_PER_S:.5g} / {f['inflow'] / G_PER_S:.5g}", "g/s",
                f"the cylinders' intake, the evaporator's; balance {f['suction_residual'] / G_PER_S:.2g} g/s")
        if r.band is not None:
            lo_, hi_ = r.band[-1], r.band[1]
            row("friction band θ", " to ".join("-" if x is None else _deg(x.theta) for x in (lo_, hi_)), "deg",
                "where the plate may rest at this command: reached upstroking, destroking")
            row("friction band", " to ".join("-" if x is None else f"{x.displacement / CM3:.6g}" for x in (lo_, hi_)),
                "cm³/rev")
        for m in s.modes:
            lam = m.eigenvalue
            tau = "-" if m.time_constant is None else f"{m.time_constant:.4g} s"
            row("eigenvalue", f"{lam.real:.5g}{lam.imag:+.5g}i" if lam.imag else f"{lam.real:.5g}", "1/s",
                f"ζ = {m.damping_ratio:.3g}, ω_n = {m.natural_frequency:.4g} rad/s, τ = {tau}")
    for other in r.states:
        if other is not s:
            row("other steady state", _deg(other.theta), "deg",
                f"{'stable' if other.stable else 'unstable'}, Pc = {other.crankcase / BAR:.5g} bar"
                + ("" if other.in_window else ", outside the window"))
    out.print(table)
    if r.sweep is not None:
        _show_sweep(r)
    if r.step is not None:
        _show_step(r)
    if r.linear is not None:
        gain = r.linear.dc_gain / CM3
        say(f"linear model: {len(r.linear.state_space.states)} states ({', '.join(r.linear.state_space.states)}), "
            f"inputs {', '.join(r.linear.state_space.inputs)}; DC gain of the displacement "
            f"{gain:.5g} cm³/rev per {'A' if r.command_name == 'current' else 'm²'}")


def _shown(r, name: str, value: float) -> str:
    from ..analyses.loop.steady import shown

    return shown(name, value)


def _show_sweep(r) -> None:
    sw = r.sweep
    table = Table(title=cell(f"characteristic along {sw.param}, {_shown(r, sw.param, sw.span[0])} to "
                             f"{_shown(r, sw.param, sw.span[1])}"))
    for col in ("speed [rpm]", "branches", "points", "stable displacement [cm³/rev]", "folds", "Hopf",
                "stable in the window"):
        table.add_column(col.replace("[", "\\["))
    lo, hi = r.window
    for sp in sw.speeds:
        vols = [v for b in sp.branches for v in b.outputs[b.stable, 3]]
        span = "-" if not vols else f"{min(vols) / CM3:.4g} to {max(vols) / CM3:.4g}"
        inside = [b.stable[(b.y[:, 0] >= lo) & (b.y[:, 0] <= hi)] for b in sp.branches]
        stable = any(v.size for v in inside) and all(bool(v.all()) for v in inside)
        speed = f"{sp.omega / RPM:.6g}" if sw.param != "omega" else "swept"
        table.add_row(speed, str(len(sp.branches)), str(sum(len(b.param) for b in sp.branches)),
                      span, str(sum(s.type == "fold" for s in sp.specials)),
                      str(sum(s.type == "hopf" for s in sp.specials)), "yes" if stable else "no")
    out.print(table)
    specials = sw.folds + sw.hopf
    if specials:
        table = Table(title="folds (two strokes for one command) and Hopf points (the loop starts to hunt)")
        for col in ("type", "speed [rpm]", sw.param, "θ [deg]", "Pc [bar]", "displacement [cm³/rev]", "frequency"):
            table.add_column(col.replace("[", "\\["))
        for x in sorted(specials, key=lambda s: (s.values["omega"], s.param)):
            v = x.values
            freq = "-" if v["frequency"] is None else f"{v['frequency'] / (2 * math.pi):.4g} Hz"
            table.add_row(x.type, f"{v['omega'] / RPM:.6g}", _shown(r, sw.param, x.param), _deg(x.y[0]),
                          f"{x.y[2] / BAR:.6g}", f"{v['displacement'] / CM3:.6g}", freq)
        out.print(table)


def _show_step(r) -> None:
    st = r.step
    table, row = quantity_table(f"step of {st.param} from {_shown(r, st.param, st.start)} to "
                                f"{_shown(r, st.param, st.stop)} at t = 0 ({st.plate} plate, {st.t_end:.4g} s, "
                                f"{st.steps} steps)")

    def t(x):
        return "-" if x is None else f"{x:.4g}"

    row("rise time 10-90 %", t(st.rise_time), "s", "of the displacement's change")
    row("settling time 2 %", t(st.settling_time), "s", "" if st.settling_time is not None else "not settled by the end")
    over = "-" if st.overshoot is None else ("0" if st.overshoot == 0.0 else f"{st.overshoot * 100:.3g}")
    row("overshoot", over, "%", "" if not st.overshoot_volume else f"{st.overshoot_volume / CM3:.3g} cm³/rev")
    a, b = st.initial, st.target
    row("initial θ / Pc", f"{_deg(a.theta)} / {a.crankcase / BAR:.6g}", "deg / bar", "the steady state at U0")
    row("final θ / Pc", f"{_deg(st.final[0])} / {st.final[2] / BAR:.6g}", "deg / bar", "the run's last state")
    if b is not None:
        name = "band edge at U1 θ / Pc" if r.design.friction_static else "steady at U1 θ / Pc"
        row(name, f"{_deg(b.theta)} / {b.crankcase / BAR:.6g}", "deg / bar",
            f"final − steady: {math.degrees(st.final[0] - b.theta):+.2g}°, {(st.final[2] - b.crankcase) / BAR:+.2g} bar")
    out.print(table)
