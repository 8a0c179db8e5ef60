"""Quantities in specs and options: SI numbers, or strings with a unit ("35 mm").

pint is imported only when a string holds a unit, so SI-only specs start fast.
"""

from __future__ import annotations

import functools
import math

from ..errors import QuantityError
from ..model.parameters import SI_UNITS

PINT_UNITS = {
    "mass": "kg",
    "length": "m",
    "inertia": "kg * m**2",
    "angle": "rad",
    "angular_speed": "rad / s",
    "stiffness": "N * m / rad",
    "damping": "N * m * s / rad",
    "moment": "N * m",
    "time": "s",
    "dimensionless": "dimensionless",
}
"""The SI unit of each dimension in pint's spelling."""
MAX_GRID = 100_000
"""The most values a START:STOP:STEP grid may have."""


@functools.lru_cache(maxsize=1)
def unit_registry():
    import pint

    return pint.UnitRegistry(autoconvert_offset_to_baseunit=True)


def to_si(value: object, dimension: str) -> float:
    """Convert a number (already SI) or a string such as "3000 rpm" to a finite SI float.

    Angular speed in Hz (kHz, ...) means revolutions per second (50 Hz = 3000 rpm).
    """
    number = _to_si(value, dimension)
    if not math.isfinite(number):
        raise QuantityError(f"must be finite; got {value!r}")
    return number


def _to_si(value: object, dimension: str) -> float:
    if isinstance(value, bool):
        raise QuantityError("expected a number, not a boolean")
    if isinstance(value, (int, float)):
        return float(value)
    if not isinstance(value, str):
        raise QuantityError(f"expected a number or a string with a unit, got {type(value).__name__}")
    text = value.strip()
    try:
        return float(text)
    except ValueError:
        pass
    target, si = PINT_UNITS[dimension], SI_UNITS[dimension]
    ureg = unit_registry()
    try:
        q = ureg.Quantity(text)
    except Exception as exc:  # pint raises several unrelated types for bad text
        raise QuantityError(f"cannot read {text!r} as a quantity ({exc})") from None
    if not hasattr(q, "units"):
        return float(q)
    if dimension == "angular_speed" and any("hertz" in name for name in q.units._units):
        q = q * ureg.Quantity(2.0 * math.pi, "rad")
    try:
        return float(q.to(target).magnitude)
    except Exception:
        kind = dimension.replace("_", " ")
        article = "an" if kind[0] in "aeiou" else "a"
        raise QuantityError(f"{text!r} is not {article} {kind} (expected {si})") from None


def parse_span(text: str, dimension: str, *, step: bool) -> tuple[float, ...]:
    """Read "START:STOP" (step=False) or "START:STOP:STEP" (step=True), each with optional units."""
    parts = [p for p in text.split(":")]
    want = 3 if step else 2
    form = "START:STOP:STEP" if step else "START:STOP"
    if len(parts) != want or any(not p.strip() for p in parts):
        raise QuantityError(f"{text!r} is not of the form {form}")
    return tuple(to_si(p, dimension) for p in parts)


def grid(start: float, stop: float, step: float) -> list[float]:
    """Values START, START+STEP, ... up to STOP, STOP included when reached to rounding."""
    if not step > 0.0 or not math.isfinite(step):
        raise QuantityError(f"STEP must be positive; got {step}")
    if stop < start:
        raise QuantityError(f"STOP must not be below START; got {start}:{stop}")
    count = math.floor((stop - start) / step * (1.0 + 1e-12) + 1e-9) + 1
    if count > MAX_GRID:
        raise QuantityError(f"the grid {start:g}:{stop:g}:{step:g} has {count} values; at most {MAX_GRID} are allowed")
    values = [float(f"{start + i * step:.15g}") for i in range(count)]  # 0.9, not 0.9000000000000001
    if abs(values[-1] - stop) <= 1e-9 * step:
        values[-1] = stop
    return values
