"""The rules that tie a spec's crankcase-loop tables to the rest of it (docs/model.md#the-crankcase-loop).

[crankcase] needs [gas] (whose pistons pump the blow-by) and a [valve]; [valve] and
[suction_line] need [crankcase]. The gas constant comes from the [gas] refrigerant when not
given, and the crankcase volume must exceed what the pistons take from it at the top of the
stroke. The tables themselves are pydantic models in :mod:`swash.io.spec`.
"""

from __future__ import annotations

import math

from ..model.units import CM3

ECV_FIELDS = ("set_point", "set_point_per_ampere", "band", "max_area", "current")
"""The fields of an electronic control valve; an orifice has `area` alone."""
REGISTRY_NAMES = {("crankcase", "volume"): "crankcase_volume", ("crankcase", "temperature"): "crankcase_temperature",
                  ("valve", "area"): "valve_area", ("suction_line", "volume"): "suction_volume",
                  ("suction_line", "temperature"): "suction_temperature"}
"""The registry parameter of each loop key not named like it (the others are: `viscosity`, `current`, …)."""
NEEDS = (("crankcase", "gas"), ("valve", "crankcase"), ("crankcase", "valve"), ("suction_line", "crankcase"))
"""(table, the table it needs)."""


def check_loop_tables(spec) -> None:
    """Raise ValueError naming the field when the loop tables do not fit the spec; fill in R."""
    for table, needs in NEEDS:
        if getattr(spec, table) is not None and getattr(spec, needs) is None:
            raise ValueError(f"[{table}] needs a [{needs}] table")
    c = spec.crankcase
    if c is None:
        return
    if c.gas_constant is None:
        if spec.gas.refrigerant is None:
            raise ValueError("`crankcase.gas_constant` is missing: give it, or name a `gas.refrigerant`")
        from .refrigerant import gas_constant

        c.gas_constant = gas_constant(spec.gas.refrigerant)
    tops = [(f"{table}.theta_max", getattr(spec, table).theta_max) for table in ("operating", "stops")
            if getattr(spec, table) is not None and getattr(spec, table).theta_max is not None]
    if not tops:
        raise ValueError("[crankcase] needs the top of the stroke to check its volume against: give "
                         "`operating.theta_max` or `stops.theta_max`")
    from ..model.gas_cycle import piston_area  # here, not at the top: a spec without [crankcase] never needs it

    f = spec.followers
    nar = f.n * piston_area(f.bore) * spec.r
    for where, top in tops:
        swept = nar * math.tan(top)
        if not c.volume > swept:
            raise ValueError(f"`crankcase.volume` must exceed the n a r tan(theta) = {swept / CM3:.6g} cm^3 the "
                             f"pistons take from the crankcase at `{where}` = {math.degrees(top):.6g} deg; "
                             f"got {c.volume / CM3:.6g} cm^3")


def loop_design_fields(spec) -> dict:
    """The Design fields of the [crankcase], [valve] and [suction_line] tables (none without them)."""
    c, v, s = spec.crankcase, spec.valve, spec.suction_line
    if c is None:
        return {}
    fields = dict(crankcase_volume=c.volume, crankcase_temperature=c.temperature, gas_constant=c.gas_constant,
                  viscosity=c.viscosity, piston_gap=c.piston_gap, seal_length=c.seal_length, bleed_area=c.bleed,
                  discharge_coefficient=c.discharge_coefficient, valve=v.kind, valve_area=v.area,
                  **{key: getattr(v, key) for key in ECV_FIELDS})
    if s is not None:
        fields.update(suction_volume=s.volume, suction_temperature=s.temperature, inflow=s.inflow)
    return fields


def loop_tables(d, written=None) -> dict:
    """The [crankcase], [valve] and [suction_line] tables of a design (the inverse of
    :func:`loop_design_fields`); the bleed as the template's [crankcase] gives it while its area is the design's."""
    if not d.has_loop:
        return {}
    crankcase = {"volume": d.crankcase_volume, "temperature": d.crankcase_temperature, "gas_constant": d.gas_constant,
                 "viscosity": d.viscosity, "piston_gap": d.piston_gap, "seal_length": d.seal_length}
    if written is not None and written.bleed_diameter is not None and written.bleed == d.bleed_area:
        crankcase["bleed_diameter"] = written.bleed_diameter
    else:
        crankcase["bleed_area"] = d.bleed_area
    crankcase["discharge_coefficient"] = d.discharge_coefficient
    own = ("area",) if d.valve == "orifice" else ECV_FIELDS
    valve = {"kind": d.valve} | {key: getattr(d, "valve_area" if key == "area" else key) for key in own}
    out = {"crankcase": crankcase, "valve": valve}
    if d.has_suction_line:
        out["suction_line"] = {"volume": d.suction_volume, "temperature": d.suction_temperature, "inflow": d.inflow}
    return out
