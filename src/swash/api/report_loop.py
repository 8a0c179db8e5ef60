"""The crankcase loop's section of a `swash report` page (a spec with [crankcase]): `swash loop`'s steady
state at the operating speed, its control characteristic at five speeds and two steps of the command,
each run with the option strings written on the page as its command line
(docs/model.md#the-crankcase-loop).

The choices, written on the page under "What was assumed":

- The operating speed is the envelope's ω_max (that of the cycle and the ripple); the steady state is
  `swash loop SPEC --omega ω_max` at the spec's valve command.
- The characteristic runs along the valve command (the ECV's current, an orifice's area) at five speeds
  evenly from max(ω_min, ω_max/10) to ω_max (`swash loop`'s own five over the spec's speeds), from 0 to
  1.2 (P0 − Ps)/G for an ECV (20 % past the current that shuts it at the spec's Ps; twice the spec's
  current when that is not positive) and to three times the spec's area for an orifice.
- The two step levels are the commands of the characteristic's points at ω_max whose displacement lies
  nearest 25 % and 75 % of the stable displacements inside the θ window (on the branch that spans the
  most of them), to three significant digits: a steady state exists at both, stable and in the window,
  as the steps confirm. The destroke steps from the larger displacement's command to the smaller's, the
  upstroke back, each with `--step`'s defaults (the dynamic plate, ten slowest time constants).
"""

from __future__ import annotations

from ..model.gas_cycle import displacement
from ..model.units import MM2
from .loop import loop
from .report_sections import Sections, rpm_text

SPEEDS = 5
SWEEP_PAST_SHUT = 1.2
"""An ECV's current is swept to this factor of the current that just shuts it, (P0 − Ps)/G."""
SWEEP_AREAS = 3.0
"""An orifice's area is swept to this factor of the spec's area."""
LEVELS = (0.25, 0.75)
"""The step levels: these fractions of the stable displacements in the window at the operating speed."""
LEVEL_DIGITS = 3
LEAST_SPREAD = 0.01
"""No steps when the stable steady states in the window span less than this fraction of the window's displacements."""
NO_STEPS = ("not run: at ω_max the characteristic's stable steady states inside the window span less than 1 % of the "
            "window's displacements (none, or the valve saturated), so no command steps the stroke")


def command_text(name: str, value: float, digits: int = LEVEL_DIGITS) -> str:
    """A valve command as an option of `swash loop`: "0.645A" or "0.2mm^2"."""
    return f"{value:.{digits}g}A" if name == "current" else f"{value / MM2:.{digits}g}mm^2"


def people(text: str) -> str:
    """An option's command as the page writes it: "0.645 A", "0.2 mm²"."""
    return text.removesuffix("mm^2") + " mm²" if text.endswith("mm^2") else text.removesuffix("A") + " A"


def sweep_range(d) -> str:
    """The characteristic's range of the valve command (module doc), as --sweep writes it."""
    if d.valve == "ecv":
        shut = (d.set_point - d.suction) / d.set_point_per_ampere if d.set_point_per_ampere > 0 else 0.0
        top = SWEEP_PAST_SHUT * shut if shut > 0 else (2.0 * d.current or 1.0)
        return f"current:0A:{command_text('current', top)}"
    return f"area:0mm^2:{command_text('area', SWEEP_AREAS * d.valve_area)}"


def sweep_speeds(env) -> list[str]:
    lo, hi = max(env.omega_min, env.omega_max / 10.0), env.omega_max
    return [rpm_text(lo + (hi - lo) * i / (SPEEDS - 1)) for i in range(SPEEDS)]


def step_levels(doc: dict, least: float) -> tuple[int, int] | None:
    """The points of the characteristic (indices in `points` of its --json) whose commands are the step
    levels (module doc): (the smaller displacement's, the larger's), or None when the stable steady states
    in the window at the operating speed (the last of the speeds) span less than ``least`` [m³/rev] of
    displacement (none, or a stretch where the valve is saturated and the command moves nothing)."""
    w = doc["sweep"]["speeds"][-1]
    lo, hi = doc["window"]["theta_min"], doc["window"]["theta_max"]
    branches: dict[int, list[int]] = {}
    for i, p in enumerate(doc["points"]):
        if p["omega"] == w and p["stable"] and lo <= p["theta"] <= hi:
            branches.setdefault(p["branch"], []).append(i)
    if not branches:
        return None
    points = doc["points"]

    def spread(indices):
        values = [points[i]["displacement"] for i in indices]
        return max(values) - min(values)

    indices = max(branches.values(), key=spread)
    if not spread(indices) >= least:
        return None
    d_min = min(points[i]["displacement"] for i in indices)
    picked = [min(indices, key=lambda i: abs(points[i]["displacement"] - d_min - f * spread(indices)))
              for f in LEVELS]
    return picked[0], picked[1]


def loop_runs(page: Sections):
    """The loop's section (module doc): the steady state, the characteristic and the two steps."""
    from ..plots.loop import figure
    from ..report.common import LoopRuns

    d, spec, env = page.d, page.spec, page.env
    omega_op = rpm_text(env.omega_max)
    page.tell(f"{page.label}: the crankcase loop (steady state, characteristic)")
    page.done("loop", page.line("loop", "the loop's steady state at the operating speed", "loop")
              .add("--omega", omega_op))
    (steady,) = loop([spec], omega=omega_op)
    sweep, speeds = sweep_range(d), ",".join(sweep_speeds(env))
    ln = page.line("loop-sweep", "the control characteristic at five speeds (loop.png)", "loop")
    page.done("loop-sweep", ln.add("--sweep", sweep).add("--speeds", speeds).add("--out", f"{page.out}/loop-sweep"))
    (swept,) = loop([spec], sweep=sweep, speeds=speeds)
    name = swept.command_name
    page.figure("loop-sweep", figure(swept), "the loop's control characteristic: displacement against the valve "
                "command", "Left: the steady displacement against the valve command, one line per speed, stable "
                "solid, unstable dashed, folds and Hopf points marked, the window's displacements shaded; right: "
                "Pc along the same branches.")
    page.choices.append(("loop", f"the steady state at ω_max, {omega_op.removesuffix('rpm')} rpm, at the spec's "
                                 f"{name}; the characteristic along the {name} from {people(sweep.split(':')[1])} to "
                                 f"{people(sweep.split(':')[2])} at "
                                 f"{speeds.replace('rpm', '').replace(',', ', ')} rpm (`swash loop`'s five speeds over max(ω_min, ω_max/10) "
                                 "to ω_max; " + ("to 1.2 times the current that shuts the ECV at the spec's Ps"
                                                 if name == "current" else "to three times the spec's area") + ")"))
    window = (displacement(env.theta_min, d.n, d.bore, d.r), displacement(env.theta_max, d.n, d.bore, d.r))
    levels = step_levels(swept.as_dict(), LEAST_SPREAD * (window[1] - window[0]))
    runs = LoopRuns(steady, swept, levels)
    if levels is None:
        page.choices.append(("loop steps", NO_STEPS))
        return runs
    points = swept.as_dict()["points"]
    small, large = (command_text(name, points[i]["param"]) for i in levels)
    page.tell(f"{page.label}: the crankcase loop (destroke and upstroke)")
    steps = {}
    for key, (a, b), what in (("loop-destroke", (large, small), "the destroke"),
                              ("loop-upstroke", (small, large), "the upstroke")):
        step = f"{name}:{a}:{b}"
        ln = page.line(key, f"{what}: a step of the {name} at the operating speed (loop.png)", "loop")
        page.done(key, ln.add("--omega", omega_op).add("--step", step).add("--out", f"{page.out}/{key}"))
        (steps[key],) = loop([spec], omega=omega_op, step=step)
        if steps[key].step is not None:
            page.figure(key, figure(steps[key]), f"{what}: θ, Pc, Ps and displacement against time",
                        f"{what.capitalize()} from {people(a)} to {people(b)} at t = 0: θ, Pc, Ps and the "
                        "displacement against time, with the steady states at both commands and the rise and settling "
                        "times marked.")
    page.choices.append(("loop steps", f"{name} {people(small)} and {people(large)}: the commands of the "
                                       "characteristic at ω_max nearest 25 % and 75 % of its stable displacements in "
                                       "the window, to three digits (a stable steady state in the window at both); "
                                       "`--step`'s defaults (dynamic plate, ten slowest time constants)"))
    return LoopRuns(steady, swept, levels, steps["loop-destroke"], steps["loop-upstroke"])
