"""The ripple section: the periodic orbit of the plate at the operating point (`swash periodic`)."""

from __future__ import annotations

import math

from markupsafe import Markup

from .common import Inputs, bar, deg, rpm
from .page import Grid, Rows, Section, badge, join, num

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
    where = Markup("ω = {} rpm, Pc = {} bar").format(rpm(r["omega"], _src("omega")),
                                                      bar(r["crankcase"], _src("crankcase")))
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
        verdict, where, deg(r["ripple"], _src("ripple")), deg(r["theta_mean"], _src("theta_mean"), ".7g"),
        num(r["max_abs_multiplier"], "", ".4g", _src("max_abs_multiplier")))
    s = Section("ripple", title, lead)
    t = Rows("The periodic orbit", id="ripple-table")
    t.add("ripple of θ, peak to peak", deg(r["ripple"], _src("ripple")), "deg",
          f"max − min of θ over the orbit; {n} pulses per revolution")
    t.add("mean θ", deg(r["theta_mean"], _src("theta_mean"), ".7g"), "deg", "over one period")
    t.add("smallest / largest θ", join(deg(r["theta_min"], _src("theta_min"), ".7g"), "/",
                                       deg(r["theta_max"], _src("theta_max"), ".7g")), "deg",
          "located on the dense output")
    c = inputs.check.as_dict()
    t.add("averaged equilibrium", deg(r["averaged_equilibrium"], _src("averaged_equilibrium"), ".7g"), "deg",
          Markup("the orbit's start (the check's θ at ω_max: {}°)").format(
              deg(c["theta_at_max"], "check:theta_at_max", ".7g")) if c["theta_at_max"] is not None
          else "the orbit's start")
    t.add("averaging error", deg(r["averaging_error"], _src("averaging_error"), ".3g"), "deg",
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
            "–" if i is None else deg(r["theta_harmonics"][i]["amplitude"], _src(f"theta_harmonics.{i}.amplitude"),
                                       ".4g"),
            "–" if j is None else num(r["torque_harmonics"][j]["amplitude"], "", ".4g",
                                      _src(f"torque_harmonics.{j}.amplitude")),
        ])
    s.blocks.append(h)
    s.blocks.append(inputs.figures["ripple"])
    s.commands.append(inputs.commands["ripple"])
    return s
