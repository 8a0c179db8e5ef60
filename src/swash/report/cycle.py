"""The cycle section: one revolution of the gas cycle at the operating point."""

from __future__ import annotations

from markupsafe import Markup

from .common import Inputs, bar, deg, rpm
from .page import Rows, Section, join, num


def cycle_section(inputs: Inputs) -> Section:
    r, op = inputs.cycle.as_dict(), inputs.operating
    lead = Markup("One revolution of the ideal gas cycle at the operating point: θ = {}°, ω = {} rpm, Pc = {} bar "
                  "({}).").format(deg(r["theta"], "cycle:theta", ".4g"), rpm(r["omega"], "cycle:omega"),
                                  bar(r["crankcase"], "cycle:crankcase"), op.why)
    s = Section("cycle", "The cycle at the operating point", lead)
    t = Rows("One revolution", id="cycle-table")
    t.add("crankcase Pc", bar(r["crankcase"], "cycle:crankcase"), "bar", "the spec's [gas] crankcase")
    t.add("balance pressure P*(θ)", bar(r["balance_pressure"], "cycle:balance_pressure"), "bar",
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
          join("at", rpm(r["omega"], "cycle:omega"), "rpm"))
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
