"""`report` in the Python API: the analyses of each spec, with the defaults they run at, rendered as
one self-contained HTML page per spec (and an index of them when there are several).

Every analysis is one of the API's own functions, called with option strings that are also
written on the page as the command line that reproduces it, so that the page and the command
agree by construction. The choices, all written on the page under "What was assumed":

- The envelope is `check`'s: the options, else the spec's [operating] table, else 0-1,500 rpm
  and 0°-30°. The bifurcation diagram is in ω over the envelope's speeds, θ over the whole
  range of the model, with the window shaded.
- With [gas] (the spec's `gas.crankcase` is needed, as for `check`): the control curves at
  `control`'s five speeds; the **operating point** is the top speed ω_max at the check's
  operating equilibrium θ(ω_max), rounded to 0.01° (the hardest point of the envelope: the
  highest power, and where the check's verdict is read), at the spec's Pc. When the check finds
  no equilibrium at ω_max, θ is the middle of the window. The cycle is `cycle` there; the ripple
  is `periodic` at ω_max and the spec's Pc with its own defaults: the steady periodic orbit under
  the cylinders' pulses, shot from the averaged equilibrium, with its Floquet multipliers (about
  30 ms; no time simulation). Its stability is the section's verdict, shown there and in the
  index; it is not part of the page's verdict (the envelope check and controllability).
- The **run-up** is a linear ramp from ω_min to ω_max lasting as long as `simulate`'s
  whole-run ramp (20 settling times at ω_max), then held at ω_max for `simulate`'s default five
  settling times, from the check's θ(ω_min) (θ̄ when there is none), with the averaged gas
  moment (`--forcing averaged`, about ten times faster than the pulses) and 501 samples.
- With ``vary``: `tolerance` with its own defaults (10,000 samples, seed 0, normal spreads).
"""

from __future__ import annotations

import math
import os
import shlex
from collections.abc import Callable
from datetime import datetime, timezone
from pathlib import Path
from typing import TYPE_CHECKING

from ..errors import InputError
from ..model.units import BAR, RPM

if TYPE_CHECKING:
    from ..report import Report

__all__ = ["report"]
# The package's helpers and the analyses are imported inside the functions: `swash.api` binds
# this module's function at its top, before its helpers exist.

THETA_DECIMALS = 2
"""The operating angle and the run-up's start are rounded to 0.01° (written as options on the page)."""
RUN_UP_SAMPLES = 501
RUN_UP_MAX_RAMP = 60.0
"""[s]: the longest run-up ramp (a slow-settling design is ramped at most this long)."""


def _degrees_text(theta: float) -> str:
    return f"{round(math.degrees(theta), THETA_DECIMALS):g}deg"


def _rpm_text(omega: float) -> str:
    return f"{omega / RPM:.10g}rpm"


def _seconds_text(t: float) -> str:
    return f"{float(f'{t:.3g}'):g}s"


def _range_text(value) -> str | None:
    """An option's range as the command line writes it ("600rpm:6000rpm"; pairs of numbers in SI)."""
    if value is None or isinstance(value, str):
        return value
    return ":".join(v if isinstance(v, str) else repr(float(v)) for v in value)


def _date() -> str:
    """Now (or SOURCE_DATE_EPOCH, for reproducible pages), to the second, with the UTC offset."""
    epoch = os.environ.get("SOURCE_DATE_EPOCH")
    if epoch and epoch.strip().isdigit():
        return datetime.fromtimestamp(int(epoch), timezone.utc).isoformat(sep=" ")
    return datetime.now().astimezone().replace(microsecond=0).isoformat(sep=" ")


class _Line:
    """A `swash` command line for one spec, and the options the API is called with."""

    def __init__(self, command: str, path: str):
        self.words = ["swash", command, path]

    def add(self, option: str, value) -> _Line:
        if value is not None:
            self.words += [option, str(value)]
        return self

    def text(self) -> str:
        return " ".join(shlex.quote(w) for w in self.words)


def report(specs, omega=None, theta=None, vary=None, samples: int = 10_000, seed: int = 0,
           distribution: str = "normal", out: str | Path | None = None,
           progress: Callable[[str], None] | None = None, command: str | None = None) -> list[Report]:
    """The report page of each spec (a spec or Design, or a list of them): a list of results.

    ``omega`` and ``theta`` set the envelope as for :func:`swash.api.check`; ``vary`` (a
    "FIELD=SPREAD" string or a list of them) adds the tolerance study with ``samples``, ``seed``
    and ``distribution``. With ``out`` each page is written to ``out/<spec stem>.html`` (and,
    for several specs, ``out/index.html`` linking them), all whole or none at all; ``path`` and
    ``as_dict()["html"]`` say where. ``progress(text)`` is told each section as it starts;
    ``command`` is the command line shown on the index. Every input of every spec is checked
    before any analysis runs.
    """
    from ..io import options
    from ..report import page_names
    from . import _about, _design, _needs_spring, _source, envelope

    items = specs if isinstance(specs, (list, tuple)) else [specs]
    if not items:
        raise InputError("give at least one spec")
    texts = [] if vary is None else [vary] if isinstance(vary, str) else [str(v) for v in vary]
    for value, option, low in ((samples, "--samples", 1), (seed, "--seed", 0)):
        if isinstance(value, bool) or not isinstance(value, int) or value < low:
            raise InputError(f"{option} must be an integer >= {low}; got {value!r}")
    omega_text, theta_text = _range_text(omega), _range_text(theta)
    sources = [_source(s) for s in items]
    names = page_names([s.file for s in sources])
    jobs = []
    for spec, source in zip(items, sources):
        with _about(spec):
            d = _design(spec)
            env = envelope(spec, omega_text, theta_text)
            _needs_spring(d, "report")
            if texts:
                options.variations(texts, d, distribution)
        jobs.append((spec, source, d, env))
    date = _date()
    tell = progress or (lambda text: None)
    results = [_one(spec, source, d, env, name, omega_text, theta_text, texts, samples, seed, distribution, date, tell)
               for (spec, source, d, env), name in zip(jobs, names)]
    if out is not None:
        _write(Path(out), results, date, command)
    return results


def _one(spec, source, d, env, name, omega_text, theta_text, texts, samples, seed, distribution, date, tell) -> Report:
    """Run the analyses of one spec and build its page."""
    from .. import __version__
    from ..analyses.equilibria import whole_run_ramp
    from ..io.spec import Spec
    from ..report import Report
    from ..report.build import Inputs, OperatingPoint, build_page, document
    from ..report.page import Command, Figure, figure_png, render_page
    from . import bifurcate, check, dal, simulate, tolerance
    from .control import control
    from .cycle import cycle
    from .periodic import periodic

    path = "-" if source.file in ("<stdin>", "-") else (source.file or "SPEC")
    label = source.file or source.title
    commands: dict[str, Command] = {}

    def line(key: str, what: str, command: str) -> _Line:
        ln = _Line(command, path)
        commands[key] = Command(key, "", what)
        return ln

    def done(key: str, ln: _Line) -> None:
        commands[key].line = ln.text()

    def envelope_options(ln: _Line) -> _Line:
        return ln.add("--omega", omega_text).add("--theta", theta_text)

    speeds = f"{_rpm_text(env.omega_min)}:{_rpm_text(env.omega_max)}"
    title = source.title
    figures: dict[str, Figure] = {}
    choices: list[tuple[str, str]] = [
        ("envelope", f"{env.omega_min / RPM:.6g}–{env.omega_max / RPM:.6g} rpm, θ {math.degrees(env.theta_min):.4g}°–"
                     f"{math.degrees(env.theta_max):.4g}° ({env.source}; as `swash check`: the options, else the "
                     "spec's [operating] table, else 0–1,500 rpm and 0°–30°)"),
    ]

    tell(f"{label}: the design (dal)")
    done("dal", line("dal", "the derived quantities: Λ0, Λ1, Λδ, Cδ, Kδ, ν", "dal"))
    (dal_row,) = dal(spec)

    tell(f"{label}: stability (check, bifurcation diagram in ω)")
    ln = envelope_options(line("check", "the envelope check", "check"))
    done("check", ln)
    (checked,) = check([spec], omega_text, theta_text)
    c = checked.as_dict()
    ln = line("bifurcate", "the bifurcation diagram in ω over the envelope's speeds (bifurcation.png)", "bifurcate")
    done("bifurcate", ln.add("--param", "omega").add("--range", speeds).add("--out", f"swash-out/{Path(name).stem}"))
    diagram = bifurcate(spec, "omega", speeds)
    from ..plots.bifurcation import plot_bifurcation

    figures["bifurcate"] = Figure(
        figure_png(plot_bifurcation(diagram, title, (env.theta_min, env.theta_max))),
        "bifurcation diagram: swash angle against shaft speed",
        "Equilibria against ω over the envelope's speeds: stable solid, unstable dashed, folds and branch points "
        "marked; the envelope's window shaded (swash bifurcate draws the same diagram with the practical range "
        "0–30° shaded).", "bifurcate")
    low, high = d.theta_range
    choices.append(("bifurcation diagram", f"ω over the envelope's speeds ({speeds}); θ over the model's range, "
                                           f"{math.degrees(low):.3g}° to {math.degrees(high):.3g}°"))

    control_result = operating = cycle_result = orbit = None
    if d.has_gas:
        tell(f"{label}: control curves")
        ln = envelope_options(line("control", "the control curves at five speeds (control.png)", "control"))
        done("control", ln.add("--out", f"swash-out/{Path(name).stem}"))
        (control_result,) = control([spec], omega_text, theta_text)
        from ..plots.control import figure as control_figure

        figures["control"] = Figure(
            figure_png(control_figure(control_result)), "control curves: displacement against crankcase pressure",
            "Left: the displacement (and θ) that each crankcase pressure holds, one line per speed, stable solid, "
            "unstable dashed; right: the mean torque and the indicated power against displacement.", "control")
        choices.append(("control speeds", "five, evenly over the envelope's speeds, both ends included "
                                          "(`swash control`'s default); the spec's crankcase is not used there"))

        tell(f"{label}: the cycle at the operating point")
        if c["theta_at_max"] is not None:
            theta_op = _degrees_text(c["theta_at_max"])
            why = "ω_max and the check's θ there, to 0.01°"
        else:
            theta_op = _degrees_text(0.5 * (env.theta_min + env.theta_max))
            why = "ω_max; the check finds no operating equilibrium there, so θ is the middle of the window"
        omega_op = _rpm_text(env.omega_max)
        ln = line("cycle", "one revolution at the operating point (cycle.png)", "cycle")
        done("cycle", ln.add("--theta", theta_op).add("--omega", omega_op).add("--out", f"swash-out/{Path(name).stem}"))
        (cycle_result,) = cycle([spec], theta_op, omega=omega_op)
        operating = OperatingPoint(cycle_result.omega, cycle_result.theta, cycle_result.crankcase, omega_op, theta_op,
                                   why + ", at the spec's Pc")
        from ..plots.cycle import figure as cycle_figure

        figures["cycle"] = Figure(
            figure_png(cycle_figure(cycle_result)), "the gas cycle: p–V loop, moment and torque over a revolution",
            "The p–V loop of one cylinder with the valve events; the gas moment on the plate and the shaft torque "
            "over one revolution with their means and peak-to-peak bands.", "cycle")
        choices.append(("operating point", f"θ = {theta_op.removesuffix('deg')}°, ω = {omega_op.removesuffix('rpm')} "
                                           f"rpm, Pc = {cycle_result.crankcase / BAR:.6g} bar: {why}, at the spec's "
                                           "crankcase pressure (the top speed: the highest power, and where the check's "
                                           "verdict is read)"))

        tell(f"{label}: ripple (periodic orbit)")
        ln = line("ripple", "the periodic orbit at the operating speed: its ripple, torque and Floquet multipliers "
                            "(periodic.png)", "periodic")
        done("ripple", ln.add("--omega", omega_op).add("--out", f"swash-out/{Path(name).stem}"))
        (orbit,) = periodic([spec], omega=omega_op)
        if orbit.found:
            from ..plots.periodic import figure as periodic_figure

            figures["ripple"] = Figure(
                figure_png(periodic_figure(orbit)), "periodic orbit: swash angle and shaft torque over one period, "
                "and the Floquet multipliers",
                "θ over one period of the pulses (360°/n of shaft angle) with its mean, the averaged equilibrium and "
                "the extremes; the shaft torque with its mean; right, the Floquet multipliers in the complex plane "
                "with the unit circle.", "ripple")
        choices.append(("ripple", f"`swash periodic` at {omega_op.removesuffix('rpm')} rpm and the spec's Pc, with "
                                  "its own defaults: the periodic orbit under the cylinders' pulses, shot from the "
                                  "averaged equilibrium (θ' = 0) to 1e-12, stable when every Floquet |μ| < 1; its "
                                  "verdict is the section's and the index's, not part of the page's"))

    tell(f"{label}: run-up (simulate)")
    start = _degrees_text(c["theta_at_min"]) if c["theta_at_min"] is not None else None
    start_angle = None if start is None else math.radians(float(start.removesuffix("deg")))
    ramp = whole_run_ramp([d], env.omega_min, env.omega_max, [start_angle]).end
    capped = ramp > RUN_UP_MAX_RAMP
    ramp_text = _seconds_text(min(ramp, RUN_UP_MAX_RAMP))
    forcing = "averaged" if d.has_gas else None
    ln = line("run-up", "the run-up over the envelope's speeds (trajectory.png)", "simulate")
    done("run-up", ln.add("--omega", speeds).add("--ramp-time", ramp_text).add("--theta0", start)
         .add("--forcing", forcing).add("--samples", RUN_UP_SAMPLES)
         .add("--out", f"swash-out/{Path(name).stem}/run-up"))
    (run_up,) = simulate([spec], speeds, ramp_time=ramp_text, theta0=start, forcing=forcing, samples=RUN_UP_SAMPLES)
    from ..plots.simulation import plot_trajectories

    figures["run-up"] = Figure(
        figure_png(plot_trajectories([run_up], title)), "run-up: swash angle, shaft speed and phase portrait",
        "The swash angle through the run-up with θ̄ and the stable equilibrium at the top speed, the shaft speed, "
        "and the phase portrait.", "run-up")
    choices.append(("run-up", f"a linear ramp {speeds.replace(':', ' to ')} over {ramp_text.removesuffix('s')} s "
                              + ("(capped)" if capped else "(as long as simulate's whole-run ramp: 20 settling times "
                                                           "at ω_max)")
                              + ", then ω_max held for five settling times (simulate's default end); from "
                              + (f"the check's θ at ω_min, {start.removesuffix('deg')}°" if start else "θ̄ at rest")
                              + f"; {RUN_UP_SAMPLES} samples"
                              + ("; the cycle-averaged gas moment (--forcing averaged, about ten times faster than "
                                 "the pulses; the ripple is the section above)" if d.has_gas else "")))

    tolerance_result = None
    if texts:
        tell(f"{label}: tolerance study ({samples:,} samples)")
        ln = envelope_options(line("tolerance", "the tolerance study (tolerance.png)", "tolerance"))
        for v in texts:
            ln.add("--vary", v)
        ln.add("--samples", samples if samples != 10_000 else None).add("--seed", seed or None)
        ln.add("--distribution", distribution if distribution != "normal" else None)
        done("tolerance", ln.add("--out", f"swash-out/{Path(name).stem}"))
        tolerance_result = tolerance([spec], texts, samples, seed, omega_text, theta_text, distribution)[0]
        from ..plots.tolerance import plot_histogram

        figures["tolerance"] = Figure(
            figure_png(plot_histogram(tolerance_result, title)), "tolerance study: histogram of the DAL",
            "Λδ over the samples, passing and failing stacked, the nominal design marked.", "tolerance")
        choices.append(("tolerance study", f"{samples:,} samples, seed {seed}, {distribution} spreads "
                                           f"({', '.join(texts)}); each sample judged by the envelope check"))
    else:
        choices.append(("tolerance study", "not run: give --vary FIELD=SPREAD (e.g. --vary k=5% --vary l=0.1mm)"))
    choices.append(("figures", "the commands' own figures, embedded as PNG at 100 dpi"))
    choices.append(("units", "the page shows rpm, degrees, bar, cm³ and kW; every command's --json is in SI"))

    tell(f"{label}: the page")
    inputs = Inputs(source=source, design=d, written=spec.written if isinstance(spec, Spec) else None, spec=spec,
                    envelope=env, dal=dal_row, check=checked, diagram=diagram, run_up=run_up, commands=commands,
                    choices=choices, control=control_result, operating=operating, cycle=cycle_result,
                    ripple=orbit, tolerance=tolerance_result, figures=figures)
    page = build_page(inputs, __version__, date)
    return Report(source, name, render_page(page), inputs.passed, document(inputs))


def _write(out: Path, results: list, date: str, command: str | None) -> None:
    """Every page (and the index of several) whole, or none."""
    from .. import __version__
    from ..io.writers import text_writer, write_outputs
    from ..report import INDEX
    from ..report.page import render_index

    outputs = {out / r.name: text_writer(r.html) for r in results}
    if len(results) > 1:
        outputs[out / INDEX] = text_writer(render_index(f"{len(results)} designs", __version__, date,
                                                        [_index_row(r) for r in results], command or ""))
    write_outputs(outputs)
    for r in results:
        r.path = out / r.name


def _index_row(r) -> dict:
    from ..report.build import check_failure, control_failure
    from ..report.page import badge

    doc = r.document
    c = doc["check"] | {"passed": doc["envelope_passed"], "envelope": doc["envelope"]}
    k = doc["control"]
    orbit = doc["ripple"]
    tol = doc["tolerance"]
    return {
        "href": r.name, "title": r.source.title, "file": r.source.file or "–", "passed": r.passed,
        "verdict": badge(r.passed, "PASS", "FAIL"),
        "check": check_failure(c),
        "control": "– (no [gas])" if k is None else
        ("controllable" if doc["controllable"] else control_failure(k | {"controllable": False})),
        "theta_at_max": "–" if c["theta_at_max"] is None else f"{math.degrees(c['theta_at_max']):.4g}",
        "margin": "–" if c["margin"] is None else f"{c['margin'] / RPM:+.6g}",
        "ripple": "–" if orbit is None else ("no orbit" if orbit["ripple"] is None else
                                             f"{math.degrees(orbit['ripple']):.4g}" + ("" if orbit["stable"] else
                                                                                       " (unstable)")),
        "fail_fraction": "–" if tol is None else f"{100 * tol['fail_fraction']:.4g}",
    }
