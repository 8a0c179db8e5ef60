"""The value types of a spec's fields: quantities in SI from numbers or strings with units, checked against
the parameter registry's rules (:mod:`swash.model.parameters`), ranges "START:STOP", integers, names and
fluids. The tables that use them are :mod:`swash.io.spec`."""

# No `from __future__ import annotations` here, as in swash.io.spec: the annotations are built at import.
from functools import partial
from typing import Annotated, Any

from pydantic import WithJsonSchema

from ..errors import QuantityError
from ..model.parameters import PARAMETERS, SI_UNITS
from .units import to_si


def _quantity(name: str, value: Any) -> float:
    """The value in SI, checked against the registry's rule for ``name``."""
    p = PARAMETERS[name]
    try:
        number = to_si(value, p.dimension)
    except QuantityError as exc:
        raise ValueError(str(exc)) from None
    problem = p.problem(number)
    if problem is not None:
        raise ValueError(problem)
    return number


def _schema(name: str, description: str) -> dict:
    p = PARAMETERS[name]
    number: dict[str, Any] = {"type": "number"}
    number["exclusiveMinimum" if p.lo_open else "minimum"] = p.lo
    number["exclusiveMaximum" if p.hi_open else "maximum"] = p.hi
    return {
        "anyOf": [number, {"type": "string"}],
        "description": f"{description} [{SI_UNITS[p.dimension]}; a number in SI or a string with a unit]",
    }


class _QuantityField:
    """The validation and JSON schema of one :func:`Quantity` field, given to pydantic whole (a core schema
    of its own builds in half the time of a BeforeValidator, a WithJsonSchema and a Field together: the
    spec's models are most of a command's start-up)."""

    __slots__ = ("name", "text")

    def __init__(self, name: str, text: str) -> None:
        self.name, self.text = name, text

    def __get_pydantic_core_schema__(self, source: Any, handler: Any) -> Any:
        from pydantic_core import core_schema

        return core_schema.no_info_before_validator_function(partial(_quantity, self.name), core_schema.float_schema())

    def __get_pydantic_json_schema__(self, schema: Any, handler: Any) -> dict:
        return _schema(self.name, self.text)


def Quantity(name: str, description: str | None = None) -> Any:
    """A float field in SI, checked against the registry's rule for ``name``; units allowed."""
    return Annotated[float, _QuantityField(name, description or PARAMETERS[name].description)]


def as_integer(value: Any) -> Any:
    if isinstance(value, bool):
        raise ValueError(f"must be an integer, not a boolean; got {value!r}")
    if isinstance(value, str):
        try:
            return int(value.strip())
        except ValueError:
            return value
    return value


def as_name(value: Any) -> Any:
    """A name is text; a YAML `name: 2024` is read as a number and given back as written."""
    if isinstance(value, bool):
        raise ValueError(f"must be text, not a boolean; got {value!r}")
    return str(value) if isinstance(value, (int, float)) else value


def as_fluid(value: Any) -> Any:
    if not isinstance(value, str):
        raise ValueError(f"must be a fluid name such as 'R1234yf'; got {value!r}")
    return value


SPAN_SCHEMA = {"anyOf": [{"type": "string", "pattern": "^[^:]+:[^:]+$"},
                         {"type": "array", "items": {"type": ["number", "string"]}, "minItems": 2, "maxItems": 2}]}
"""A range in a spec: "START:STOP" with optional units (or a pair of values)."""


def Span(description: str) -> Any:
    return Annotated[tuple[float, float] | None, WithJsonSchema(SPAN_SCHEMA | {"description": description})]
