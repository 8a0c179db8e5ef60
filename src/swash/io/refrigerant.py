"""Suction and discharge pressures from a refrigerant and its two saturation temperatures.

A spec's [gas] table may name a refrigerant (a CoolProp fluid such as "R1234yf", "R134a",
"R744") with the evaporating and condensing temperatures instead of the two pressures:
Ps is then the dew-point pressure at the evaporating temperature, Pd the bubble-point
pressure at the condensing one (equal for pure fluids). The same name gives the crankcase
loop its gas constant R = R_m/M from the fluid's molar mass. CoolProp is the optional extra
``swash[refrigerant]``, imported only here and only when a spec names a refrigerant.
"""

from __future__ import annotations

import difflib
import functools
import re

INSTALL = 'naming a refrigerant needs CoolProp: pip install "swash[refrigerant]" (or pip install CoolProp)'
NAME = re.compile(r"[A-Za-z0-9][A-Za-z0-9()\-]{0,39}")
"""What a pure-fluid name may look like: no backend prefixes ("HEOS::"), mixtures ("&") or paths."""


def _coolprop():
    try:
        from CoolProp import CoolProp
    except ImportError:
        raise ValueError(INSTALL) from None
    return CoolProp


@functools.lru_cache(maxsize=1)
def _names() -> dict[str, str]:
    """Every CoolProp pure-fluid name and alias, by its lower-case spelling."""
    cp = _coolprop()
    names: dict[str, str] = {}
    for fluid in cp.get_global_param_string("FluidsList").split(","):
        for alias in [fluid, *cp.get_fluid_param_string(fluid, "aliases").split(",")]:
            if alias.strip():
                names.setdefault(alias.strip().lower(), fluid)
    return names


def fluid_name(text: str) -> str:
    """CoolProp's name of the fluid written ``text`` (any case, any of its aliases)."""
    names = _names()
    if not isinstance(text, str) or not NAME.fullmatch(text.strip()) or text.strip().lower() not in names:
        near = difflib.get_close_matches(str(text).lower(), list(names), n=3, cutoff=0.7)
        hint = f"; did you mean {', '.join(repr(names[n]) for n in near)}?" if near else \
            " (a CoolProp pure fluid such as 'R1234yf', 'R134a' or 'R744')"
        raise ValueError(f"`refrigerant`: unknown fluid {text!r}{hint}")
    return names[text.strip().lower()]


def saturation_pressures(refrigerant: str, evaporating: float, condensing: float) -> tuple[float, float]:
    """(Ps, Pd) [Pa]: the dew-point pressure at ``evaporating`` and the bubble-point pressure at
    ``condensing`` [K]. Raises ValueError naming the field for temperatures outside the two-phase range."""
    cp = _coolprop()
    fluid = fluid_name(refrigerant)
    t_min, t_crit = cp.PropsSI("Ttriple", fluid), cp.PropsSI("Tcrit", fluid)
    for field, value in (("evaporating", evaporating), ("condensing", condensing)):
        if not t_min <= value < t_crit:
            raise ValueError(f"`{field}` must lie between the triple point {t_min:.6g} K and the critical point "
                             f"{t_crit:.6g} K of {fluid} ({t_min - 273.15:.4g} to {t_crit - 273.15:.4g} degC); "
                             f"got {value:.6g} K")
    if not condensing > evaporating:
        raise ValueError(f"`condensing` must be above `evaporating`; got {condensing:.6g} K and {evaporating:.6g} K")
    pressures = []
    for field, value, quality in (("evaporating", evaporating, 1.0), ("condensing", condensing, 0.0)):
        try:
            pressures.append(float(cp.PropsSI("P", "T", value, "Q", quality, fluid)))
        except ValueError as exc:  # CoolProp's flash can fail right at the ends of the range
            raise ValueError(f"`{field}`: no saturation pressure of {fluid} at {value:.6g} K "
                             f"({' '.join(str(exc).split())[:120]})") from None
    return pressures[0], pressures[1]


MOLAR_GAS_CONSTANT = 8.314462618
"""J/(mol·K), exact in the SI since 2019."""


def gas_constant(refrigerant: str) -> float:
    """The specific gas constant R = R_m / M [J/(kg·K)] of a CoolProp fluid, from its molar mass."""
    cp = _coolprop()
    return MOLAR_GAS_CONSTANT / float(cp.PropsSI("molar_mass", fluid_name(refrigerant)))
