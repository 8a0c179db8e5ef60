"""The assembly of a report page from the analyses' results (the API runs them; see
:func:`swash.api.report.report`).

Each section is built from the `--json` document of the command that makes it, so that the
page shows exactly what the command prints: every number is a :func:`~.page.num` that names
its command line (by key) and its path in that command's document. Figures are the
commands' own plot functions, embedded as PNG.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

from markupsafe import Markup

from ..analyses.check import failure_words
from ..analyses.results import Source
from ..io.spec_loop import REGISTRY_NAMES
from ..model import Design, follower_inertia_0, inertia_A, inertia_B, inertia_J3
from ..model.parameters import PARAMETERS, RPM, SI_UNITS
from .page import Command, Figure, Grid, Page, Rows, Section, badge, join, num, span

BAR = 1e5


@dataclass(frozen=True)
class OperatingPoint:
    """The point of the cycle and the ripple: shaft speed, swash angle and crankcase pressure (SI),
    the option strings they were given as, and why they were chosen."""

    omega: float
    theta: float
    crankcase: float
    omega_text: str
    theta_text: str
    why: str


@dataclass
class Inputs:
    """Everything one page shows: the analyses' results, the command lines and the choices made."""

    source: Source
    design: Design
    written: dict | None
    spec: Any
    envelope: Any
    dal: Any
    check: Any
    diagram: Any
    run_up: Any
    commands: dict[str, Command]
    choices: list[tuple[str, str]]
    control: Any = None
    operating: OperatingPoint | None = None
    cycle: Any = None
    ripple: Any = None
    """The periodic orbit at the operating speed, the result of `swash.api.periodic` (its
    ``as_dict()`` is `swash periodic --json`): the ripple section (None without [gas])."""
    tolerance: Any = None
    figures: dict[str, Figure] = field(default_factory=dict)

    @property
    def has_gas(self) -> bool:
        return self.design.has_gas

    @property
    def controllable(self) -> bool | None:
        return None if self.control is None else bool(self.control.controllable)

    @property
    def passed(self) -> bool:
        """The verdict of the page: the envelope check passes and, with [gas], the stroke is controllable
        (the periodic orbit's stability is its section's verdict, not the page's)."""
        return bool(self.check.passed) and self.controllable is not False


# -- words ------------------------------------------------------------------------------

REASONS = {
    "fold": "fold: the plate jumps",
    "loses_stability": "loses stability (branch point)",
    "leaves_window": "leaves the window",
    "outside_window": "outside the window",
    "no_rest": "no rest angle",
}


def _rpm(w, src=None, fmt=".6g"):
    return num(w, "rpm", fmt, src)


def _deg(t, src=None, fmt=".4g"):
    return num(t, "deg", fmt, src)


def _bar(p, src=None, fmt=".6g"):
    return num(p, "bar", fmt, src)


def _at(theta: Markup, pc: Markup | None = None) -> Markup:
    """"θ = 14.29°" (and ", Pc = 6.5 bar")."""
    text = Markup("θ = {}°").format(theta)
    return text if pc is None else text + Markup(", Pc = {} bar").format(pc)


def _run_text(r: dict) -> str:
    return "; ".join(x for x in (r["status"], f"integrator {r['integrator']}", r["message"]) if x)


def envelope_text(e: dict) -> str:
    return (f"{e['omega_min'] / RPM:.6g}–{e['omega_max'] / RPM:.6g} rpm, θ {math.degrees(e['theta_min']):.4g}°–"
            f"{math.degrees(e['theta_max']):.4g}°")


def check_failure(c: dict) -> str:
    """Why the envelope check fails, in words (as `swash check` says it)."""
    return "passes" if c["passed"] else failure_words(c)


def control_failure(k: dict) -> str:
    if k["controllable"]:
        return "controllable"
    why = "fold: dPc/dθ reaches 0, the stroke jumps" if k["reason"] == "fold" else "the Pc needed lies outside Ps-Pd"
    return (f"{why} at {k['fail_speed'] / RPM:.6g} rpm (θ = {math.degrees(k['fail_theta']):.4g}°, "
            f"Pc = {k['fail_crankcase'] / BAR:.6g} bar)")


def verdict_line(inputs: Inputs) -> list[Markup]:
    """The header's verdict: the envelope check and, with [gas], controllability."""
    c = inputs.check.as_dict()
    parts = [Markup("{} the envelope check ({})").format(badge(c["passed"], "PASSES", "FAILS"),
                                                          envelope_text(c["envelope"]))]
    if not c["passed"]:
        parts[0] += Markup(": {}").format(check_failure(c))
    if inputs.control is not None:
        k = inputs.control.as_dict()
        lo, hi = _pc_span(k)
        text = Markup("{} with [gas]").format(badge(k["controllable"], "CONTROLLABLE", "NOT CONTROLLABLE"))
        if k["controllable"]:
            text += Markup(": Pc from {} to {} bar holds the window").format(lo, hi)
        else:
            text += Markup(": {}").format(control_failure(k))
        parts.append(text)
    return parts


def _pc_span(k: dict) -> tuple[Markup, Markup]:
    """The lowest and highest Pc of the curves inside the envelope, each pointing at its entry of --json."""
    inside = [i for i, curve in enumerate(k["curves"]) if curve["in_envelope"]] or list(range(len(k["span"])))
    lo = min(inside, key=lambda i: k["span"][i]["crankcase_min"])
    hi = max(inside, key=lambda i: k["span"][i]["crankcase_max"])
    return (_bar(k["span"][lo]["crankcase_min"], f"control:span.{lo}.crankcase_min", ".4g"),
            _bar(k["span"][hi]["crankcase_max"], f"control:span.{hi}.crankcase_max", ".4g"))


# -- the design -------------------------------------------------------------------------

TABLES = {"followers": "followers", "operating": "operating", "load": "load", "stops": "stops", "sweep": "sweep",
          "gas": "gas"}
ALIASES = {("lambda",): "lam", ("sweep", "theta_range"): "theta"}
MEANING = {"name": "label used in outputs", "delta": "constraint: 0 plate fixed to the swing component, 1 frictionless",
           "n": "number of cam followers (pistons)", "refrigerant": "refrigerant (CoolProp fluid)",
           "param": "parameter of the default sweep", "range": "range of the default sweep",
           "theta_range": "angle window of the default sweep", "restitution": "coefficient of restitution at the stops"}
TABLE_MEANING = {("operating", "omega_min"): "lowest shaft speed of the envelope",
                 ("operating", "omega_max"): "highest shaft speed of the envelope",
                 ("operating", "theta_min"): "smallest swash angle of the window",
                 ("operating", "theta_max"): "largest swash angle of the window",
                 ("stops", "theta_min"): "lower stroke stop", ("stops", "theta_max"): "upper stroke stop",
                 ("sweep", "omega"): "fixed shaft speed of the default sweep"}


def _parameter(path: tuple[str, ...]) -> str | None:
    """The registry parameter a spec key is read as."""
    key = path[-1]
    if path[0] in ("operating", "stops") and key.startswith("omega"):
        return "omega"
    if path[0] in ("operating", "stops") and key.startswith("theta"):
        return "theta"
    if path[0] == "sweep":
        return {"omega": "omega", "theta_range": "theta", "theta": "theta"}.get(key)
    if path in REGISTRY_NAMES:
        return REGISTRY_NAMES[path]
    return key if key in PARAMETERS else None


def _si_value(spec, path: tuple[str, ...]):
    obj = spec
    for i, key in enumerate(path):
        obj = getattr(obj, ALIASES.get(path[: i + 1], key), None) if obj is not None else None
    return obj


def _flat(data: dict, prefix: tuple[str, ...] = ()):
    for key, value in data.items():
        if isinstance(value, dict):
            yield from _flat(value, prefix + (str(key),))
        else:
            yield prefix + (str(key),), value


def _written_text(value) -> str:
    if isinstance(value, str):
        return value
    if isinstance(value, (list, tuple)):
        return ":".join(_written_text(v) for v in value)
    return repr(value) if isinstance(value, float) else str(value)


def _si_text(name: str | None, value) -> tuple[str, str]:
    """(SI value, people's value) of a spec field."""
    if name is None or value is None or isinstance(value, str):
        return (str(value) if value is not None else "–"), ""
    p = PARAMETERS[name]
    unit = SI_UNITS[p.dimension]
    si = f"{value:.6g}" + ("" if unit == "1" else f" {unit}")
    return si, ("" if p.scale == 1.0 else p.display(value))


def design_section(inputs: Inputs) -> Section:
    d, dal = inputs.design, inputs.dal.as_dict()
    s = Section("design", "The design", Markup("The spec as written, in SI, and what the model derives from it "
                                               "(eqs. 9-13)."))
    values = Grid("Spec values", ["key", "meaning", "as written", "SI", "in the page's units"], left=5,
                  id="spec-values")
    written = inputs.written
    if written is None:  # a Design given to the API, not a file: its fields in SI
        written = {k: getattr(d, k) for k in ("mG", "rho", "r", "l", "delta", "c", "k", "theta_bar")}
    for path, raw in _flat(written):
        name = _parameter(path)
        if path == ("sweep", "range") and isinstance(_si_value(inputs.spec, ("sweep", "param")), str):
            name = _si_value(inputs.spec, ("sweep", "param"))
        si = _si_value(inputs.spec, path) if inputs.written is not None else raw
        if isinstance(si, tuple):
            pair = [_si_text(name, v) for v in si]
            si_text, people = ":".join(p[0] for p in pair), ":".join(p[1] for p in pair if p[1])
        elif path[-1] in ("delta", "n", "name", "refrigerant", "param"):
            si_text, people = ("–" if si is None else str(si)), ""
        else:
            si_text, people = _si_text(name, si)
        key = ".".join(path) if len(path) == 1 else f"[{path[0]}] {'.'.join(path[1:])}"
        meaning = (TABLE_MEANING.get(path) or MEANING.get(path[-1])
                   or (PARAMETERS[name].description if name else ""))
        values.rows.append([key, meaning, _written_text(raw), si_text, people])
    if d.has_gas and inputs.written is not None and "refrigerant" in (written.get("gas") or {}):
        for key in ("suction", "discharge"):
            si_text, people = _si_text(key, getattr(d, key))
            values.rows.append([f"[gas] {key}", PARAMETERS[key].description, "(from the refrigerant)", si_text, people])
    s.blocks.append(values)

    derived = Rows("Derived quantities", id="derived")
    A, B, J3 = inertia_A(d), inertia_B(d), inertia_J3(d)
    derived.add("A = ρ + m_G l²", num(A, fmt=".6g"), "kg·m²", "inertia of the swing component about θ (eq. 9)")
    derived.add("B = m_G r l", num(B, fmt=".6g"), "kg·m²", "its centrifugal coupling")
    derived.add("J3 = 2ρ", num(J3, fmt=".6g"), "kg·m²", "the plate's polar inertia (δ J3 enters with δ = 1)")
    if d.has_followers:
        derived.add("MP(0) = n m_P r²/2", num(follower_inertia_0(d), fmt=".6g"), "kg·m²",
                    "the pistons' inertia at θ = 0, growing as sec⁴θ (eq. 10)")
    derived.add("λ = l/r", num(dal["lambda"], fmt=".4g", src="dal:lambda"), "", "")
    derived.add("l", num(dal["l"], "mm", ".5g", "dal:l"), "mm", "arm length")
    derived.add("Λ0", num(dal["dal0"], fmt=".5g", src="dal:dal0"), "", "DAL under the fixed plate (eq. 12)")
    derived.add("Λ1", num(dal["dal1"], fmt=".5g", src="dal:dal1"), "", "DAL under the frictionless plate")
    derived.add(f"Λδ (δ = {d.delta})", num(dal["dal"], fmt=".5g", src="dal:dal"), "",
                join("this design's DAL; θ = 0 (c = k = 0) is", dal["verdict"]))
    derived.add("Cδ = c/(Aν)", num(dal["C"], fmt=".4g", src="dal:C"), "", "dimensionless damping (eq. 12)")
    derived.add("Kδ = k/(Aν²)", num(dal["K"], fmt=".4g", src="dal:K"), "", "dimensionless stiffness")
    derived.add("ν = 1/√Λδ", num(dal["nu"], fmt=".4g", src="dal:nu"), "", "time scale of eq. 13")
    theta_max = inputs.envelope.theta_max
    if d.has_followers and d.bore is not None:
        stroke = 2.0 * d.r * math.tan(theta_max)
        volume = d.n * math.pi * d.bore**2 / 4.0 * stroke
        derived.add(f"displacement at θ_max = {math.degrees(theta_max):.4g}°", num(volume, "cm3", ".4g"), "cm³/rev",
                    "n π d²/4 · 2 r tan θ_max: the full window")
        derived.add("stroke at θ_max", num(stroke, "mm", ".4g"), "mm", "2 r tan θ_max")
    if inputs.control is not None:
        k = inputs.control.as_dict()
        derived.add("no-flow angle", _deg(k["no_flow_angle"], "control:no_flow_angle"), "deg",
                    "below it the re-expanding gas never falls to Ps: no gas flows")
    s.blocks.append(derived)
    s.commands.append(inputs.commands["dal"])
    return s


# -- stability --------------------------------------------------------------------------

def stability_section(inputs: Inputs) -> Section:
    c = inputs.check.as_dict()
    e = c["envelope"]
    lead = Markup("{} over {} ({}).").format(badge(c["passed"], "PASS", "FAIL"), envelope_text(e), e["source"])
    if not c["passed"]:
        lead += Markup(" {}.").format(check_failure(c))
    s = Section("stability", "Stability over the envelope", lead)
    t = Rows("Envelope check", id="check")
    t.add("speed range", span(_rpm(e["omega_min"], "check:envelope.omega_min"),
                              _rpm(e["omega_max"], "check:envelope.omega_max")), "rpm", e["source"])
    t.add("angle window", span(_deg(e["theta_min"], "check:envelope.theta_min"),
                               _deg(e["theta_max"], "check:envelope.theta_max")), "deg", "")
    t.add("verdict", badge(c["passed"], "PASS", "FAIL"), "", "" if c["passed"] else check_failure(c))
    if not c["passed"] and c["fail_speed"] is not None:
        t.add("first failure", join(REASONS.get(c["reason"], c["reason"]), "at",
                                    _rpm(c["fail_speed"], "check:fail_speed")), "rpm",
              _at(_deg(c["fail_theta"], "check:fail_theta")))
    t.add("θ at ω_min", _deg(c["theta_at_min"], "check:theta_at_min"), "deg", "the operating equilibrium")
    t.add("θ at ω_max", _deg(c["theta_at_max"], "check:theta_at_max"), "deg",
          "" if c["theta_at_max"] is not None else "no operating equilibrium at the top speed")
    if c["critical_type"] is not None:
        t.add("end of the operating branch", join(c["critical_type"].replace("_", " "), "at",
                                                   _rpm(c["critical_speed"], "check:critical_speed")), "rpm",
              _at(_deg(c["critical_theta"], "check:critical_theta")))
        t.add("margin to it", num(c["margin"], "rpm", "+.6g", "check:margin"), "rpm",
              "critical speed − ω_max (negative: inside the range)")
    else:
        t.add("margin", Markup('<span class="none">unlimited</span>'), "",
              "the operating branch ends at no speed (no fold, no branch point)")
    t.add("smallest stiffness f'(θ*)", num(c["min_stiffness"], "", ".4g", "check:min_stiffness"), "N·m/rad",
          "along the operating branch (> 0: stable)")
    if c["return_speed"] is not None:
        t.add("hysteresis band", span(_rpm(c["return_speed"], "check:return_speed"),
                                      _rpm(c["critical_speed"], "check:critical_speed")), "rpm",
              "past the fold the plate jumps; running back down it returns to the operating branch at the lower end")
    else:
        t.add("hysteresis band", Markup('<span class="none">none</span>'), "", "the operating branch does not fold")
    s.blocks.append(t)
    s.blocks.append(inputs.figures["bifurcate"])
    diagram = inputs.diagram.as_dict()
    points = Grid("Special points of the diagram", ["type", "ω [rpm]", "θ [deg]"], id="special-points")
    for i, p in enumerate(diagram["special_points"]):
        points.rows.append([p["type"].replace("_", " "), _rpm(p["param"], f"bifurcate:special_points.{i}.param"),
                            _deg(p["theta"], f"bifurcate:special_points.{i}.theta", ".6g")])
    if not diagram["special_points"]:
        points.rows.append(["(none in this speed range)", "–", "–"])
    s.blocks.append(points)
    s.commands += [inputs.commands["check"], inputs.commands["bifurcate"]]
    return s


# -- the compressor ---------------------------------------------------------------------

def control_section(inputs: Inputs) -> Section:
    k = inputs.control.as_dict()
    e = k["envelope"]
    verdict = (f"at every speed of {e['omega_min'] / RPM:.6g}–{e['omega_max'] / RPM:.6g} rpm the crankcase pressure "
               "falls strictly over the window and stays between Ps and Pd" if k["controllable"] else control_failure(k))
    lead = Markup("{}: {}. The curves give the crankcase pressure Pc that holds each swash angle, at five speeds "
                  "over the envelope; a point is stable under constant Pc where dPc/dθ &lt; 0.").format(
        badge(k["controllable"], "CONTROLLABLE", "NOT CONTROLLABLE"), verdict)
    s = Section("control", "Control curves", lead)
    t = Rows("Controllability", id="controllability")
    t.add("verdict", badge(k["controllable"], "CONTROLLABLE", "NOT CONTROLLABLE"), "",
          "every speed from ω_min to ω_max: Pc falls strictly over the window and lies in [Ps, Pd]")
    lo, hi = _pc_span(k)
    t.add("Pc span over the envelope", span(lo, hi), "bar", "from full stroke to the smallest")
    t.add("suction / discharge Ps / Pd", join(_bar(k["suction"], "control:suction"), "/",
                                              _bar(k["discharge"], "control:discharge")), "bar", "absolute")
    if not k["controllable"]:
        t.add("first failure", join(k["reason"], "at", _rpm(k["fail_speed"], "control:fail_speed")), "rpm",
              _at(_deg(k["fail_theta"], "control:fail_theta"), _bar(k["fail_crankcase"], "control:fail_crankcase")))
    if k["critical_speed"] is not None:
        t.add("the curve first fails at", join(_rpm(k["critical_speed"], "control:critical_speed"),
                                               f"({k['critical_reason']})"), "rpm",
              _at(_deg(k["critical_theta"], "control:critical_theta"),
                  _bar(k["critical_crankcase"], "control:critical_crankcase")))
        t.add("speed margin", num(k["margin"], "rpm", "+.6g", "control:margin"), "rpm", "critical speed − ω_max")
    s.blocks.append(t)
    g = Grid("Pc per speed", ["speed [rpm]", "Pc at θ_min [bar]", "Pc at θ_max [bar]", "Pc span [bar]",
                              "min |dθ/dPc| [deg/bar]", "folds (θ [deg], Pc [bar])"], id="control-speeds", left=0)
    for i, (curve, sp) in enumerate(zip(k["curves"], k["span"])):
        folds = [(j, f) for j, f in enumerate(k["folds"]) if f["omega"] == curve["omega"]]
        fold_text = Markup(", ").join(
            Markup("{}°, {}{}").format(_deg(f["theta"], f"control:folds.{j}.theta"),
                                       _bar(f["crankcase"], f"control:folds.{j}.crankcase"),
                                       " (corner)" if f["kind"] == "corner" else "") for j, f in folds) or "–"
        gain = sp["min_abs_gain"]
        g.rows.append([
            join(_rpm(sp["omega"], f"control:span.{i}.omega"), "" if curve["in_envelope"] else "(outside)"),
            _bar(sp["crankcase_at_theta_min"], f"control:span.{i}.crankcase_at_theta_min"),
            _bar(sp["crankcase_at_theta_max"], f"control:span.{i}.crankcase_at_theta_max"),
            span(_bar(sp["crankcase_min"], f"control:span.{i}.crankcase_min"),
                 _bar(sp["crankcase_max"], f"control:span.{i}.crankcase_max")),
            num(gain, "deg/bar", ".4g", f"control:span.{i}.min_abs_gain") if gain is not None and math.isfinite(gain)
            else "–",
            fold_text,
        ])
    s.blocks.append(g)
    s.blocks.append(inputs.figures["control"])
    s.commands.append(inputs.commands["control"])
    return s


def cycle_section(inputs: Inputs) -> Section:
    r, op = inputs.cycle.as_dict(), inputs.operating
    lead = Markup("One revolution of the ideal gas cycle at the operating point: θ = {}°, ω = {} rpm, Pc = {} bar "
                  "({}).").format(_deg(r["theta"], "cycle:theta", ".4g"), _rpm(r["omega"], "cycle:omega"),
                                  _bar(r["crankcase"], "cycle:crankcase"), op.why)
    s = Section("cycle", "The cycle at the operating point", lead)
    t = Rows("One revolution", id="cycle-table")
    t.add("crankcase Pc", _bar(r["crankcase"], "cycle:crankcase"), "bar", "the spec's [gas] crankcase")
    t.add("balance pressure P*(θ)", _bar(r["balance_pressure"], "cycle:balance_pressure"), "bar",
          "the Pc at which the gas alone holds θ")
    t.add("mean gas moment on θ", num(r["mean_moment"], "", ".6g", "cycle:mean_moment"), "N·m",
          "n a r sec²θ (P* − Pc): the spring holds the rest")
    t.add("moment peak-to-peak", num(r["moment_peak_to_peak"], "", ".6g", "cycle:moment_peak_to_peak"), "N·m",
          join("from", num(r["moment_min"], "", ".6g", "cycle:moment_min"), "to",
               num(r["moment_max"], "", ".6g", "cycle:moment_max")))
    t.add("mean shaft torque", num(r["mean_torque"], "", ".6g", "cycle:mean_torque"), "N·m", "n W / 2π")
    t.add("torque peak-to-peak", num(r["torque_peak_to_peak"], "", ".6g", "cycle:torque_peak_to_peak"), "N·m",
          join("from", num(r["torque_min"], "", ".6g", "cycle:torque_min"), "to",
               num(r["torque_max"], "", ".6g", "cycle:torque_max")))
    t.add("indicated power", num(r["indicated_power"], "kW", ".6g", "cycle:indicated_power"), "kW",
          join("at", _rpm(r["omega"], "cycle:omega"), "rpm"))
    t.add("volumetric efficiency", num(r["volumetric_efficiency"], "%", ".5g", "cycle:volumetric_efficiency"), "%",
          "ideal, (V1 − V4)/(V1 − V0)")
    t.add("displacement", num(r["displacement"], "cm3", ".6g", "cycle:displacement"), "cm³/rev", "n a 2 r tan θ")
    n = inputs.design.n
    for m in (1, 2, 3):
        i = m * n - 1
        h = r["harmonics"][i]
        t.add(f"harmonic order {m * n}", join(num(h["moment"], "", ".4g", f"cycle:harmonics.{i}.moment"), "/",
                                              num(h["torque"], "", ".4g", f"cycle:harmonics.{i}.torque")), "N·m",
              "amplitude in moment / torque")
    s.blocks.append(t)
    s.blocks.append(inputs.figures["cycle"])
    s.commands.append(inputs.commands["cycle"])
    return s


STATUS_WORDS = {"stable": "STABLE", "unstable": "UNSTABLE", "neutral": "NEUTRAL", "on_stop": "ON A STOP", "not_found": "NO ORBIT FOUND",
                "no_equilibrium": "NO AVERAGED EQUILIBRIUM"}
RIPPLE_KEYS = ("status", "found", "stable", "message", "omega", "crankcase", "period", "ripple", "theta_mean",
               "theta_min", "theta_max", "averaged_equilibrium", "averaging_error", "multipliers",
               "max_abs_multiplier", "natural_frequency", "mean_torque", "torque_min", "torque_max",
               "torque_peak_to_peak", "indicated_power")
"""The keys of `swash periodic --json` in the report's --json (its ``ripple``)."""


def _src(key: str) -> str:
    return f"ripple:{key}"


def ripple_section(inputs: Inputs) -> Section:
    """The ripple at the operating speed: the periodic orbit of `swash periodic` (the same command line,
    the same numbers), or, when there is none, why."""
    r = inputs.ripple.as_dict()
    n = inputs.design.n
    verdict = badge(r["stable"], "STABLE", STATUS_WORDS.get(r["status"], r["status"]))
    where = Markup("ω = {} rpm, Pc = {} bar").format(_rpm(r["omega"], _src("omega")),
                                                      _bar(r["crankcase"], _src("crankcase")))
    title = "Ripple: the periodic orbit at the operating point"
    if not r["found"]:
        lead = Markup("{}: no periodic orbit of the plate under the cylinders' pulses at the operating speed, so no "
                      "ripple to show. <code>swash periodic</code> says: {}. This verdict is the section's own: the "
                      "page's, in its header, is the envelope check and controllability.").format(verdict, str(r["message"]).rstrip("."))
        s = Section("ripple", title, lead)
        s.commands.append(inputs.commands["ripple"])
        return s
    lead = Markup("{}: the steady periodic orbit of the plate under the cylinders' pulses at {} (the operating speed), "
                  "found by shooting from the averaged equilibrium: θ swings {}° peak to peak about {}°, and its "
                  "largest Floquet multiplier has |μ| = {}. This verdict is the section's own: the page's, in its "
                  "header, is the envelope check and controllability.").format(
        verdict, where, _deg(r["ripple"], _src("ripple")), _deg(r["theta_mean"], _src("theta_mean"), ".7g"),
        num(r["max_abs_multiplier"], "", ".4g", _src("max_abs_multiplier")))
    s = Section("ripple", title, lead)
    t = Rows("The periodic orbit", id="ripple-table")
    t.add("ripple of θ, peak to peak", _deg(r["ripple"], _src("ripple")), "deg",
          f"max − min of θ over the orbit; {n} pulses per revolution")
    t.add("mean θ", _deg(r["theta_mean"], _src("theta_mean"), ".7g"), "deg", "over one period")
    t.add("smallest / largest θ", join(_deg(r["theta_min"], _src("theta_min"), ".7g"), "/",
                                       _deg(r["theta_max"], _src("theta_max"), ".7g")), "deg",
          "located on the dense output")
    c = inputs.check.as_dict()
    t.add("averaged equilibrium", _deg(r["averaged_equilibrium"], _src("averaged_equilibrium"), ".7g"), "deg",
          Markup("the orbit's start (the check's θ at ω_max: {}°)").format(
              _deg(c["theta_at_max"], "check:theta_at_max", ".7g")) if c["theta_at_max"] is not None
          else "the orbit's start")
    t.add("averaging error", _deg(r["averaging_error"], _src("averaging_error"), ".3g"), "deg",
          "mean θ − averaged equilibrium (falls like 1/ω²)")
    t.add("largest |μ|", num(r["max_abs_multiplier"], "", ".6g", _src("max_abs_multiplier")), "",
          "of the Floquet multipliers: stable when every |μ| < 1")
    t.add("verdict", verdict, "", r["message"])
    t.add("period", num(r["period"], "", ".4g", _src("period")), "s", "2π/(nω)")
    if r["natural_frequency"] is not None:
        t.add("natural frequency of the plate", num(r["natural_frequency"], "", ".4g", _src("natural_frequency")),
              "rad/s", Markup("√(f_θ/M2) at the averaged equilibrium; the pulses come at nω = {} times it").format(
                  num(n * r["omega"] / r["natural_frequency"], "", ".3g")))
    t.add("mean shaft torque", num(r["mean_torque"], "", ".6g", _src("mean_torque")), "N·m", "over the orbit")
    t.add("torque peak-to-peak", num(r["torque_peak_to_peak"], "", ".6g", _src("torque_peak_to_peak")), "N·m",
          join("from", num(r["torque_min"], "", ".6g", _src("torque_min")), "to",
               num(r["torque_max"], "", ".6g", _src("torque_max"))))
    t.add("indicated power", num(r["indicated_power"], "kW", ".6g", _src("indicated_power")), "kW", "")
    s.blocks.append(t)
    mu = Grid("Floquet multipliers (the eigenvalues of the monodromy matrix)", ["multiplier", "Re μ", "Im μ", "|μ|"],
              id="ripple-multipliers")
    for i, (re, im) in enumerate(r["multipliers"]):
        mu.rows.append([f"μ{i + 1}", num(re, "", ".6g", _src(f"multipliers.{i}.0")),
                        num(im, "", ".6g", _src(f"multipliers.{i}.1")), num(math.hypot(re, im), "", ".6g")])
    s.blocks.append(mu)
    h = Grid("Harmonics of the orbit (orders n, 2n, 3n of the shaft speed)",
             ["order", "θ amplitude [deg]", "torque amplitude [N·m]"], id="ripple-harmonics", left=0)
    theta_h = {x["order"]: i for i, x in enumerate(r["theta_harmonics"])}
    torque_h = {x["order"]: i for i, x in enumerate(r["torque_harmonics"])}
    for order in (n, 2 * n, 3 * n):
        i, j = theta_h.get(order), torque_h.get(order)
        h.rows.append([
            num(order, "", "d"),
            "–" if i is None else _deg(r["theta_harmonics"][i]["amplitude"], _src(f"theta_harmonics.{i}.amplitude"),
                                       ".4g"),
            "–" if j is None else num(r["torque_harmonics"][j]["amplitude"], "", ".4g",
                                      _src(f"torque_harmonics.{j}.amplitude")),
        ])
    s.blocks.append(h)
    s.blocks.append(inputs.figures["ripple"])
    s.commands.append(inputs.commands["ripple"])
    return s


# -- the run-up -------------------------------------------------------------------------

def run_up_section(inputs: Inputs) -> Section:
    r = inputs.run_up.as_dict()
    lost = r["branch_lost_speed"]
    if lost is not None:
        branch, branch_note = "left", Markup("The plate leaves the operating branch at {} rpm (t = {} s)").format(
            _rpm(lost, "run-up:branch_lost_speed"), num(r["branch_lost_time"], "", ".4g", "run-up:branch_lost_time"))
    elif r["on_tracked_branch"]:
        branch, branch_note = "followed", Markup("The plate follows the operating branch to the top speed")
    else:
        branch, branch_note = ("not settled", Markup("The plate has not settled by the end of the run")) if not \
            r["settled"] else ("other", Markup("The plate ends on another equilibrium"))
    model = ("eq. 10 with the cycle-averaged gas moment" if inputs.has_gas else
             "eq. 10" if inputs.design.has_followers else "eq. 11")
    lead = Markup("Shaft speed: {}, then held ({}). {}, and ends at θ = {}° ({}).").format(
        r["omega_profile"], model, branch_note, _deg(r["final_theta"], "run-up:final_theta", ".5g"),
        "settled" if r["settled"] else "not settled")
    s = Section("run-up", "Run-up over the speed range", lead)
    t = Rows("Run-up summary", id="run-up-table")
    t.add("θ at the start", _deg(r["theta0"], "run-up:theta0", ".5g"), "deg", "")
    t.add("final θ", _deg(r["final_theta"], "run-up:final_theta", ".5g"), "deg",
          join("at", _rpm(r["omega_final"], "run-up:omega_final"), "rpm"))
    t.add("stable equilibrium there", _deg(r["equilibrium"], "run-up:equilibrium", ".5g"), "deg",
          "settled" if r["settled"] else "not settled")
    c = inputs.check.as_dict()
    if c["theta_at_max"] is not None:
        t.add("the check's θ at ω_max", _deg(c["theta_at_max"], "check:theta_at_max", ".5g"), "deg",
              "the quasi-static answer")
    t.add("smallest / largest θ", join(_deg(r["min_theta"], "run-up:min_theta", ".5g"), "/",
                                       _deg(r["max_theta"], "run-up:max_theta", ".5g")), "deg", "")
    t.add("overshoot", num(r["overshoot"], "%", ".3g", "run-up:overshoot"), "%", "of the change from θ(0)")
    t.add("2 % settling time", num(r["settling_time"], "", ".4g", "run-up:settling_time"), "s", "")
    t.add("branch", branch, "", branch_note)
    t.add("run length", num(r["t_end"], "", ".4g", "run-up:t_end"), "s", _run_text(r))
    if r["impacts"]:
        t.add("impacts on the stops", str(len(r["impacts"])), "", "")
    s.blocks.append(t)
    s.blocks.append(inputs.figures["run-up"])
    s.commands.append(inputs.commands["run-up"])
    return s


# -- tolerances -------------------------------------------------------------------------

def tolerance_section(inputs: Inputs) -> Section:
    doc = inputs.tolerance.as_dict()
    lo, hi = doc["fail_ci"]
    lead = Markup("{} of {} samples fail: {} % (95 % Wilson interval {}–{} %).").format(
        num(doc["failures"], "", ",d", "tolerance:failures"), num(doc["samples"], "", ",d", "tolerance:samples"),
        num(doc["fail_fraction"], "%", ".4g", "tolerance:fail_fraction"), num(lo, "%", ".4g", "tolerance:fail_ci.0"),
        num(hi, "%", ".4g", "tolerance:fail_ci.1"))
    s = Section("tolerance", "Tolerance study", lead)
    t = Rows("Monte Carlo", id="tolerance-table")
    t.add("samples, seed", Markup("{}, seed {}").format(num(doc["samples"], "", ",d", "tolerance:samples"),
                                                        num(doc["seed"], "", "d", "tolerance:seed")), "",
          f"{doc['sensitivity'][0]['distribution'] if doc['sensitivity'] else 'normal'} spreads")
    t.add("nominal Λδ", num(doc["nominal"]["dal"], "", ".6g", "tolerance:nominal.dal"), "",
          "passes" if doc["nominal"]["passed"] else f"fails: {doc['nominal']['reason']}")
    t.add("failure fraction", num(doc["fail_fraction"], "%", ".4g", "tolerance:fail_fraction"), "%",
          join("95 % CI", span(num(lo, "%", ".4g", "tolerance:fail_ci.0"), num(hi, "%", ".4g", "tolerance:fail_ci.1")),
               "%"))
    reasons = [(key, n) for key, n in doc["reasons"].items() if n]
    t.add("reasons", Markup(", ").join(join(key, num(n, "", ",d", f"tolerance:reasons.{key}")) for key, n in reasons)
          if reasons else "none", "", "")
    d = doc["dal"]
    t.add("Λδ mean ± sd", join(num(d["mean"], "", ".6g", "tolerance:dal.mean"), "±",
                               num(d["std"], "", ".6g", "tolerance:dal.std")), "",
          join("1 / 50 / 99 %:", num(d["p01"], "", ".6g", "tolerance:dal.p01"), "/",
               num(d["p50"], "", ".6g", "tolerance:dal.p50"), "/", num(d["p99"], "", ".6g", "tolerance:dal.p99")))
    s.blocks.append(t)
    g = Grid("What drives the failures (ranked by |corr(deviation, failure)|)",
             ["field", "distribution", "nominal (SI)", "spread (SI)", "relative [%]", "sensitivity", "fail % low third",
              "fail % high third"], id="ranking", left=2)
    for i, row in enumerate(doc["sensitivity"]):
        src = f"tolerance:sensitivity.{i}."
        g.rows.append([row["field"], row["distribution"], num(row["nominal"], "", ".6g", src + "nominal"),
                       num(row["spread"], "", ".6g", src + "spread"), num(row["relative"], "%", ".4g", src + "relative"),
                       num(row["sensitivity"], "", "+.3f", src + "sensitivity"),
                       num(row["fail_fraction_low"], "%", ".4g", src + "fail_fraction_low"),
                       num(row["fail_fraction_high"], "%", ".4g", src + "fail_fraction_high")])
    s.blocks.append(g)
    s.blocks.append(inputs.figures["tolerance"])
    s.commands.append(inputs.commands["tolerance"])
    return s


# -- what was assumed -------------------------------------------------------------------

MODEL_NOTES = [
    ("Reduced model (eq. 10)", "docs/model.md#reduced-model-eq-10",
     "One degree of freedom, the swash angle θ, driven by the shaft speed ω(t) (hypotheses H1-H4 of the paper); "
     "the plate spin is ψ' = −δ φ'."),
    ("Eq. 10 correction", "docs/model.md#eq-10-correction",
     "The follower terms of eq. 10 as re-derived from the Lagrangian (the printed equation is corrected)."),
    ("Dimensionless arm length", "docs/model.md#dimensionless-arm-length-eqs-12-14",
     "Λδ decides the stability of θ = 0 without spring and damping; Cδ, Kδ and ν scale eq. 11 to eq. 13."),
    ("Envelope check", "docs/model.md#envelope-check",
     "The operating equilibrium is the stable branch from rest at θ̄, followed up in speed through the closed form "
     "of ω²; it fails at a fold, a loss of stability or on leaving the window."),
    ("Bifurcation diagrams", "docs/model.md#bifurcation-diagrams",
     "Every equilibrium in the window by pseudo-arclength continuation, stability from f'(θ*)."),
    ("Time simulation", "docs/model.md#time-simulation",
     "DOP853 with dense output (RODAS for stiff runs); stops, the 89.9° follower limit, the quasi-static track."),
    ("Tolerance studies", "docs/model.md#tolerance-studies",
     "Monte Carlo over the fields' spreads, each sample judged by the envelope check; Wilson interval."),
    ("Model limits", "docs/model.md#model-limits",
     "Rigid bodies, linear damping and spring, no friction in the joints; with followers |θ| < 89.9°."),
    ("Gas forces", "docs/model.md#gas-forces",
     "The ideal cycle: polytropic compression and re-expansion (κ), valves that open at Ps and Pd without loss, "
     "no leakage, absolute pressures."),
    ("Equilibria with gas", "docs/model.md#equilibria-with-gas",
     "Equilibria, checks and run-ups use the cycle-averaged gas moment M_gas(θ; Pc)."),
    ("The control curve", "docs/model.md#the-control-curve",
     "Pc enters the averaged equilibrium linearly: the curve is explicit in θ; controllable when it falls strictly "
     "and stays in [Ps, Pd] at every speed."),
    ("The cycle forcing in time", "docs/model.md#the-cycle-forcing-in-time",
     "The instantaneous moment of every cylinder through the revolution, with kinks at the dead centres and the "
     "valve openings."),
    ("Periodic orbits and Floquet stability", "docs/model.md#periodic-orbits-and-floquet-stability",
     "The ripple is the T = 2π/(nω)-periodic orbit under the pulses, by shooting (Newton on the map over one "
     "period, the monodromy matrix beside it); stable when every Floquet multiplier has |μ| < 1."),
]
"""The sections of the model notes a report rests on: (title, where, what it says in one line)."""
GAS_NOTES = {"Gas forces", "Equilibria with gas", "The control curve", "The cycle forcing in time",
             "Periodic orbits and Floquet stability"}


def assumptions_section(inputs: Inputs) -> Section:
    s = Section("assumptions", "What was assumed",
                Markup("The model, its limits, the defaults this report chose, and the command lines that reproduce "
                       "every number and figure (each prints the numbers of this page with <code>--json</code>)."))
    notes = Grid("The model notes behind this page (docs/model.md in the swash source tree)",
                 ["section", "where", "in short"], left=3, id="model-notes")
    for title, where, text in MODEL_NOTES:
        if title in GAS_NOTES and not inputs.has_gas:
            continue
        notes.rows.append([title, Markup("<code>{}</code>").format(where), text])
    s.blocks.append(notes)
    choices = Grid("Defaults and choices", ["what", "used"], left=2, id="choices")
    for what, how in inputs.choices:
        choices.rows.append([what, how])
    s.blocks.append(choices)
    s.commands = list(inputs.commands.values())
    return s


# -- the page and its JSON --------------------------------------------------------------

def build_page(inputs: Inputs, version: str, date: str) -> Page:
    """The page of one spec (sections in reading order; those that do not apply are left out)."""
    sections = {"design": design_section(inputs), "stability": stability_section(inputs)}
    if inputs.control is not None:
        sections["control"] = control_section(inputs)
    if inputs.cycle is not None:
        sections["cycle"] = cycle_section(inputs)
    if inputs.ripple is not None:
        sections["ripple"] = ripple_section(inputs)
    sections["run-up"] = run_up_section(inputs)
    if inputs.tolerance is not None:
        sections["tolerance"] = tolerance_section(inputs)
    sections["assumptions"] = assumptions_section(inputs)
    return Page(title=inputs.source.title, spec_file=inputs.source.file or "–", version=version, date=date,
                passed=inputs.passed, verdict=verdict_line(inputs), sections=sections)


def document(inputs: Inputs) -> dict:
    """The key numbers of the page, in SI (the report's --json, without the path of the page)."""
    c = inputs.check.as_dict()
    dal = inputs.dal.as_dict()
    out = {
        "passed": inputs.passed,
        "envelope_passed": c["passed"],
        "controllable": inputs.controllable,
        "envelope": c["envelope"],
        "check": {key: c[key] for key in ("reason", "fail_speed", "fail_theta", "theta_at_min", "theta_at_max",
                                          "critical_type", "critical_speed", "critical_theta", "margin",
                                          "min_stiffness", "return_speed")},
        "dal": {key: dal[key] for key in ("lambda", "l", "delta", "dal", "dal0", "dal1", "C", "K", "nu", "verdict")},
        "special_points": inputs.diagram.as_dict()["special_points"],
        "control": None,
        "operating_point": None,
        "cycle": None,
        "ripple": None,
        "run_up": None,
        "tolerance": None,
    }
    if inputs.control is not None:
        k = inputs.control.as_dict()
        inside = [sp for curve, sp in zip(k["curves"], k["span"]) if curve["in_envelope"]] or k["span"]
        out["control"] = {key: k[key] for key in ("reason", "fail_speed", "fail_theta", "fail_crankcase",
                                                  "critical_reason", "critical_speed", "margin", "no_flow_angle")}
        out["control"]["crankcase_span"] = [min(sp["crankcase_min"] for sp in inside),
                                            max(sp["crankcase_max"] for sp in inside)]
    if inputs.operating is not None:
        op = inputs.operating
        out["operating_point"] = {"omega": op.omega, "theta": op.theta, "crankcase": op.crankcase, "why": op.why}
    if inputs.cycle is not None:
        r = inputs.cycle.as_dict()
        out["cycle"] = {key: r[key] for key in ("theta", "omega", "crankcase", "balance_pressure", "mean_moment",
                                                "moment_peak_to_peak", "mean_torque", "torque_peak_to_peak",
                                                "indicated_power", "volumetric_efficiency", "displacement")}
    if inputs.ripple is not None:
        r = inputs.ripple.as_dict()
        out["ripple"] = {key: r[key] for key in RIPPLE_KEYS}
    r = inputs.run_up.as_dict()
    out["run_up"] = {key: r[key] for key in ("omega_profile", "t_end", "theta0", "final_theta", "equilibrium", "settled",
                                             "on_tracked_branch", "branch_lost_speed", "overshoot", "settling_time",
                                             "status")}
    if inputs.tolerance is not None:
        t = inputs.tolerance.as_dict()
        out["tolerance"] = {"samples": t["samples"], "seed": t["seed"], "failures": t["failures"],
                            "fail_fraction": t["fail_fraction"], "fail_ci": t["fail_ci"],
                            "ranking": [row["field"] for row in t["sensitivity"]]}
    out["commands"] = {key: command.line for key, command in inputs.commands.items()}
    return out
