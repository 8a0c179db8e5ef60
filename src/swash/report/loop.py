"""The crankcase loop's section: `swash loop`'s steady state at the operating speed with its eigenvalues, the
control characteristic at five speeds with its folds and Hopf points, and a destroke and an upstroke step of
the valve command (docs/model.md#the-crankcase-loop)."""

from __future__ import annotations

from markupsafe import Markup

from .common import Inputs, bar, deg, rpm
from .page import Grid, Rows, Section, badge, join, num, span

STATUS_WORDS = {"stable": "STABLE", "unstable": "UNSTABLE", "hunting": "HUNTING",
                "outside_window": "OUTSIDE THE WINDOW", "none": "NO STEADY STATE"}

VERDICT_NOTES = {"stable": "every eigenvalue of (θ, θ', Pc[, Ps]) in the left half-plane",
                 "hunting": "a complex pair in the right half-plane: the loop oscillates about it",
                 "unstable": "a real eigenvalue in the right half-plane: the loop runs away from it"}


def verdict_word(doc: dict) -> str:
    """The steady state's word: stable, hunting (a complex pair in the right half-plane), unstable (a real
    eigenvalue there), outside the window or none."""
    if doc["status"] == "unstable" and any(re > 0.0 and im != 0.0 for re, im in doc["eigenvalues"]):
        return "hunting"
    return doc["status"]


def command(name: str, value, src: str | None = None, fmt: str = ".6g") -> Markup:
    """A valve command with its unit: a current in A, an area in mm²."""
    return join(num(value, "" if name == "current" else "mm2", fmt, src), "A" if name == "current" else "mm²")


def loop_section(inputs: Inputs) -> Section:
    runs = inputs.loop
    doc = runs.steady.as_dict()
    name = doc["command_name"]
    word = verdict_word(doc)
    verdict = badge(doc["stable"], "STABLE", STATUS_WORDS[word])
    lead = Markup("{}: at the operating speed, {} rpm, and the spec's {} of {}, {}. Here Pc is no longer given: it "
                  "is the pressure the blow-by and the control valve feed into the crankcase and the bleed drains. "
                  "This verdict is the section's own: the page's, in its header, is the envelope check and "
                  "controllability.").format(verdict, rpm(doc["omega"], "loop:omega"), name,
                                             command(name, doc["command"], "loop:command"), doc["message"])
    s = Section("loop", "The crankcase loop", lead)
    s.blocks += _steady(doc, verdict)
    s.blocks += _characteristic(runs.sweep.as_dict(), name)
    s.blocks.append(inputs.figures["loop-sweep"])
    s.blocks += _steps(inputs, name)
    s.commands = loop_commands(inputs)
    s.notes += [Markup("<code>swash loop</code> notes: {}").format(n) for n in dict.fromkeys(runs.steady.notes)]
    s.notes += [Markup("The characteristic: {}").format(n) for n in runs.sweep.as_dict()["sweep"]["notes"]]
    return s


def _steady(doc: dict, verdict: Markup) -> list:
    t = Rows("The steady state at the operating speed", id="loop-steady")
    t.add("verdict", verdict, "", VERDICT_NOTES.get(verdict_word(doc), doc["message"]))
    if doc["theta"] is not None:
        w = doc["window"]
        t.add("swash angle θ", deg(doc["theta"], "loop:theta", ".6g"), "deg",
              Markup("window {}° to {}°").format(deg(w["theta_min"], "loop:window.theta_min"),
                                                  deg(w["theta_max"], "loop:window.theta_max")))
        t.add("crankcase Pc", bar(doc["crankcase"], "loop:crankcase"), "bar", "a state of the loop")
        t.add("suction Ps", bar(doc["suction"], "loop:suction"), "bar",
              "a state of the loop" if "inflow" in doc["inputs"] else "given")
        t.add("displacement", num(doc["displacement"], "cm3", ".6g", "loop:displacement"), "cm³/rev", "")
        t.add("mean shaft torque", num(doc["mean_torque"], "", ".6g", "loop:mean_torque"), "N·m",
              Markup("indicated power {} kW").format(num(doc["power"], "kW", ".4g", "loop:power")))
        f = doc["flows"]
        t.add("blow-by / valve / bleed", join(*(num(f[k], "g/s", ".5g", f"loop:flows.{k}") for k in
                                                ("blow_by", "valve", "bleed")), sep=" / "), "g/s",
              "into the crankcase, into it, out of it")
    blocks: list = [t]
    if doc["modes"]:
        g = Grid("Its eigenvalues (slowest first)", ["Re λ [1/s]", "Im λ [1/s]", "damping ratio ζ",
                                                     "natural frequency [rad/s]", "time constant [s]"],
                 id="loop-eigenvalues", left=0)
        for i, m in enumerate(doc["modes"]):
            src = f"loop:modes.{i}"
            g.rows.append([num(m["eigenvalue"][0], "", ".5g", f"{src}.eigenvalue.0"),
                           num(m["eigenvalue"][1], "", ".5g", f"{src}.eigenvalue.1"),
                           num(m["damping_ratio"], "", ".3g", f"{src}.damping_ratio"),
                           num(m["natural_frequency"], "", ".4g", f"{src}.natural_frequency"),
                           num(m["time_constant"], "", ".4g", f"{src}.time_constant")])
        blocks.append(g)
    if len(doc["steady_states"]) > 1:
        g = Grid("Every steady state found at this command (over the model's whole stroke)",
                 ["θ [deg]", "Pc [bar]", "displacement [cm³/rev]", "stable", "in the window"], id="loop-states",
                 left=0)
        for i, x in enumerate(doc["steady_states"]):
            src = f"loop:steady_states.{i}"
            g.rows.append([deg(x["theta"], f"{src}.theta", ".6g"), bar(x["crankcase"], f"{src}.crankcase"),
                           num(x["displacement"], "cm3", ".5g", f"{src}.displacement"),
                           "yes" if x["stable"] else "no", "yes" if x["in_window"] else "no"])
        blocks.append(g)
    return blocks


def _in_window(doc: dict, omega: float) -> list[int]:
    w = doc["window"]
    return [i for i, p in enumerate(doc["points"]) if p["omega"] == omega and p["stable"]
            and w["theta_min"] <= p["theta"] <= w["theta_max"]]


def _specials(doc: dict, kind: str, omega: float, name: str) -> Markup | str:
    key = "folds" if kind == "fold" else "hopf"
    parts = []
    for k, x in enumerate(doc[key]):
        if x["omega"] != omega:
            continue
        src = f"loop-sweep:{key}.{k}"
        text = Markup("{} at {}°").format(command(name, x["param"], f"{src}.param"), deg(x["theta"], f"{src}.theta"))
        if kind == "hopf":
            text += Markup(", {} Hz").format(num(x["frequency"], "Hz", ".4g", f"{src}.frequency"))
        else:
            text += Markup(", {} cm³/rev").format(num(x["displacement"], "cm3", ".5g", f"{src}.displacement"))
        parts.append(text)
    return Markup("; ").join(parts) or "–"


def _characteristic(doc: dict, name: str) -> list:
    g = Grid("The control characteristic per speed (displacement against the " + name + ")",
             ["speed [rpm]", "branches", "stable displacement in the window [cm³/rev]", f"its {name}s",
              "folds (two strokes for one command)", "Hopf points (the loop starts to hunt)"],
             id="loop-characteristic", left=0)
    for j, w in enumerate(doc["sweep"]["speeds"]):
        inside = _in_window(doc, w)
        branches = len({p["branch"] for p in doc["points"] if p["omega"] == w})
        if inside:
            lo = min(inside, key=lambda i: doc["points"][i]["displacement"])
            hi = max(inside, key=lambda i: doc["points"][i]["displacement"])
            shown = span(num(doc["points"][lo]["displacement"], "cm3", ".4g", f"loop-sweep:points.{lo}.displacement"),
                         num(doc["points"][hi]["displacement"], "cm3", ".4g", f"loop-sweep:points.{hi}.displacement"))
            first = min(inside, key=lambda i: doc["points"][i]["param"])
            last = max(inside, key=lambda i: doc["points"][i]["param"])
            commands = join(command(name, doc["points"][first]["param"], f"loop-sweep:points.{first}.param", ".4g"),
                            "to", command(name, doc["points"][last]["param"], f"loop-sweep:points.{last}.param", ".4g"))
        else:
            shown, commands = "none", "–"
        g.rows.append([rpm(w, f"loop-sweep:sweep.speeds.{j}"), num(branches, "", "d"), shown, commands,
                       _specials(doc, "fold", w, name), _specials(doc, "hopf", w, name)])
    return [g]


def _steps(inputs: Inputs, name: str) -> list:
    runs = inputs.loop
    if runs.levels is None:
        return [Markup("No step of the command: at the operating speed the characteristic's stable steady states "
                       "inside the window span less than 1 % of the window's displacements (none, or the valve "
                       "saturated), so no command steps the stroke.")]
    sweep = runs.sweep.as_dict()
    small, large = runs.levels
    p, q = sweep["points"][small], sweep["points"][large]
    docs = {"loop-destroke": runs.destroke.as_dict(), "loop-upstroke": runs.upstroke.as_dict()}
    both = all(d.get("step") is not None and d["initial"]["stable"] and d["initial"]["in_window"]
               and d["final"]["steady"] is not None and d["final"]["steady"]["stable"]
               and d["final"]["steady"]["in_window"] for d in docs.values())
    up = docs["loop-upstroke"].get("step") or {}
    levels = Markup("The step levels, {} and {}, are the commands of the characteristic at the operating speed whose "
                    "steady displacements, {} and {} cm³/rev (its points at {} and {}), lie nearest 25 % and 75 % of "
                    "its stable displacements inside the window, to three digits. {}: a stable steady state in the "
                    "window at each, as both steps find.").format(
        *(command(name, up.get(k), f"loop-upstroke:step.{k}", ".4g") for k in ("start", "stop")),
        num(p["displacement"], "cm3", ".5g", f"loop-sweep:points.{small}.displacement"),
        num(q["displacement"], "cm3", ".5g", f"loop-sweep:points.{large}.displacement"),
        command(name, p["param"], f"loop-sweep:points.{small}.param"),
        command(name, q["param"], f"loop-sweep:points.{large}.param"),
        badge(both, "BOTH EXIST", "NOT BOTH FOUND"))
    g = Grid("Two steps of the command at the operating speed (the displacement's figures)",
             ["step", f"{name}", "θ: from, to [deg]", "rise time 10–90 % [s]", "settling time 2 % [s]",
              "overshoot [%]", "final − steady θ [deg]", "final − steady displacement [cm³/rev]"],
             id="loop-steps")
    blocks: list = [levels, g]
    for key, d in docs.items():
        what = key.removeprefix("loop-")
        if d.get("step") is None:
            g.rows.append([what, "not run"] + ["–"] * 6)
            blocks.append(Markup("The {}: {}").format(what, "; ".join(d["notes"])))
            continue
        st, final = d["step"], d["final"]
        diff = final.get("difference") or {}
        g.rows.append([
            what,
            join(command(name, st["start"], f"{key}:step.start", ".4g"), "→",
                 command(name, st["stop"], f"{key}:step.stop", ".4g")),
            join(deg(d["initial"]["theta"], f"{key}:initial.theta", ".5g"), "→",
                 deg(final["theta"], f"{key}:final.theta", ".5g")),
            num(d["rise_time"], "", ".4g", f"{key}:rise_time"),
            num(d["settling_time"], "", ".4g", f"{key}:settling_time"),
            num(d["overshoot"], "%", ".3g", f"{key}:overshoot"),
            num(diff.get("theta"), "deg", ".2g", f"{key}:final.difference.theta"),
            num(diff.get("displacement"), "cm3", ".2g", f"{key}:final.difference.displacement"),
        ])
        if st["status"] != "ok":
            blocks.append(Markup("The {}: {}.").format(what, st["message"]))
    for key in docs:
        if key in inputs.figures:
            blocks.append(inputs.figures[key])
    return blocks


def loop_commands(inputs: Inputs) -> list:
    """The section's command lines, in order."""
    keys = ("loop", "loop-sweep", "loop-destroke", "loop-upstroke")
    return [inputs.commands[k] for k in keys if k in inputs.commands]
