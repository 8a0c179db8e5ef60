"""Design specs: TOML or YAML files validated by pydantic, turned into a model Design."""

from __future__ import annotations

import math
import sys
import tomllib
from functools import partial
from pathlib import Path
from typing import Annotated, Any, Literal

from pydantic import (
    AfterValidator,
    BaseModel,
    BeforeValidator,
    ConfigDict,
    Field,
    ValidationError,
    WithJsonSchema,
    model_validator,
)

from .model import PARAMETER_DIMENSIONS, PARAMETERS, Design
from .units import DIMENSIONS, QuantityError, parse_span, to_si

STDIN = "-"


class SpecError(ValueError):
    """Bad input: one message per problem, each naming the file and the field."""

    def __init__(self, problems: list[str]):
        self.problems = problems
        super().__init__("\n".join(problems))


def _quantity(dimension: str, value: Any) -> float:
    try:
        number = to_si(value, dimension)
    except QuantityError as exc:
        raise ValueError(str(exc)) from None
    if not math.isfinite(number):
        raise ValueError("must be finite")
    return number


def _within_right_angle(value: float) -> float:
    if not abs(value) < math.pi / 2:
        raise ValueError(f"must lie strictly between -90 deg and 90 deg; got {math.degrees(value):.6g} deg")
    return value


def Quantity(dimension: str, description: str, **constraints: Any) -> Any:
    """A float field in SI that may be written with a unit of the given dimension.

    Angles are checked to lie strictly inside ±90 degrees.
    """
    si = DIMENSIONS[dimension][1]
    after = [AfterValidator(_within_right_angle)] if dimension == "angle" else []
    number: dict[str, Any] = {"type": "number"}
    if "gt" in constraints:
        number["exclusiveMinimum"] = constraints["gt"]
    if "ge" in constraints:
        number["minimum"] = constraints["ge"]
    if dimension == "angle":
        number |= {"exclusiveMinimum": -math.pi / 2, "exclusiveMaximum": math.pi / 2}
    schema = {
        "anyOf": [number, {"type": "string"}],
        "description": f"{description} [{si}; a number in SI or a string with a unit]",
    }
    return Annotated[
        float,
        BeforeValidator(partial(_quantity, dimension)),
        *after,
        WithJsonSchema(schema),
        Field(description=description, **constraints),
    ]


def _integer(value: Any) -> Any:
    if isinstance(value, bool):
        raise ValueError(f"must be an integer, not a boolean; got {value!r}")
    if isinstance(value, str):
        try:
            return int(value.strip())
        except ValueError:
            return value
    return value


class _Table(BaseModel):
    model_config = ConfigDict(extra="forbid", populate_by_name=True)


class Followers(_Table):
    """Cam followers (pistons) of eq. 10."""

    n: Annotated[int, Field(ge=3, description="number of cam followers (pistons)"), BeforeValidator(_integer)]
    mP: Quantity("mass", "mass of one follower", ge=0)
    bore: Quantity("length", "piston bore, for stroke and displacement", gt=0) | None = None


class Operating(_Table):
    """The operating envelope that check and map use by default."""

    omega_min: Quantity("angular_speed", "lowest shaft speed", ge=0) | None = None
    omega_max: Quantity("angular_speed", "highest shaft speed", gt=0) | None = None
    theta_min: Quantity("angle", "smallest allowed swash angle") | None = None
    theta_max: Quantity("angle", "largest allowed swash angle") | None = None

    @model_validator(mode="after")
    def _ordered(self) -> Operating:
        for lo, hi in (("omega_min", "omega_max"), ("theta_min", "theta_max")):
            a, b = getattr(self, lo), getattr(self, hi)
            if a is not None and b is not None and not a < b:
                raise ValueError(f"{lo} must be below {hi}; got {a} and {b}")
        return self


class Load(_Table):
    """A constant external moment on θ (the cycle-averaged Fθ of eq. 10)."""

    moment: Quantity("moment", "constant external moment on theta", allow_inf_nan=False) = 0.0


class Stops(_Table):
    """Mechanical stroke stops on θ."""

    theta_min: Quantity("angle", "lower stop") | None = None
    theta_max: Quantity("angle", "upper stop") | None = None
    restitution: Annotated[float, Field(ge=0, le=1, description="coefficient of restitution e")] = 0.0

    @model_validator(mode="after")
    def _ordered(self) -> Stops:
        if self.theta_min is not None and self.theta_max is not None and not self.theta_min < self.theta_max:
            raise ValueError(f"theta_min must be below theta_max; got {self.theta_min} and {self.theta_max}")
        return self


class Sweep(_Table):
    """The default sweep of `swash bifurcate` for this design (its options override it)."""

    param: Literal[PARAMETERS] = Field(description="the parameter to sweep")
    range: tuple[float, float] | None = Field(None, description='"START:STOP" in the parameter\'s units')
    theta_range: tuple[float, float] | None = Field(None, description='"START:STOP" angles, e.g. "-90 deg:90 deg"')
    omega: Quantity("angular_speed", "fixed shaft speed of a non-omega sweep", ge=0) | None = None

    @model_validator(mode="before")
    @classmethod
    def _read_spans(cls, data: Any) -> Any:
        if not isinstance(data, dict):
            return data
        data = dict(data)
        dims = {"range": PARAMETER_DIMENSIONS.get(data.get("param"), "dimensionless"), "theta_range": "angle"}
        for key, dimension in dims.items():
            if isinstance(data.get(key), str):
                try:
                    data[key] = parse_span(data[key], dimension, step=False)
                except QuantityError as exc:
                    raise ValueError(f"{key}: {exc}") from None
        return data


class Spec(_Table):
    """A swash plate design (paper Table 1 and eqs. 10-12)."""

    name: str | None = Field(None, description="a label for outputs")
    mG: Quantity("mass", "mass of the swing component", gt=0)
    rho: Quantity("inertia", "plate inertia scale, J = rho diag(1, 1, 2)", ge=0)
    r: Quantity("length", "radius of the cam-follower circle", gt=0)
    lam: Quantity("dimensionless", "geometric ratio l/r (give lambda or l)", gt=0) | None = Field(
        None, alias="lambda"
    )
    l: Quantity("length", "arm length of the swing component (give l or lambda)", gt=0) | None = None
    delta: Annotated[
        Literal[0, 1], BeforeValidator(_integer), Field(description="0 fixed plate, 1 frictionless plate")
    ]
    c: Quantity("damping", "linear damping on theta", ge=0)
    k: Quantity("stiffness", "bias spring on theta", ge=0)
    theta_bar: Quantity("angle", "neutral angle of the bias spring")
    followers: Followers | None = None
    operating: Operating | None = None
    load: Load | None = None
    stops: Stops | None = None
    sweep: Sweep | None = None

    @model_validator(mode="after")
    def _one_arm(self) -> Spec:
        if (self.lam is None) == (self.l is None):
            raise ValueError("give exactly one of `lambda` or `l`")
        return self

    @property
    def arm_length(self) -> float:
        return self.l if self.l is not None else self.lam * self.r

    def stop_limits(self) -> tuple[float, float, float] | None:
        """(θ_min, θ_max, e) of the [stops] table, ±inf for a missing stop; None without one."""
        if self.stops is None:
            return None
        lo, hi = self.stops.theta_min, self.stops.theta_max
        return (-math.inf if lo is None else lo, math.inf if hi is None else hi, self.stops.restitution)

    def to_design(self) -> Design:
        f = self.followers
        return Design(
            mG=self.mG,
            rho=self.rho,
            r=self.r,
            l=self.arm_length,
            delta=int(self.delta),
            c=self.c,
            k=self.k,
            theta_bar=self.theta_bar,
            n=f.n if f else 0,
            mP=f.mP if f else 0.0,
            moment=self.load.moment if self.load else 0.0,
            bore=f.bore if f else None,
        )


def json_schema() -> dict:
    """The JSON Schema of a spec file, for editors."""
    schema = Spec.model_json_schema(by_alias=True)
    schema["title"] = "swash design spec"
    return schema


def _describe(error: dict) -> str:
    loc = ".".join(str(p) for p in error["loc"]) or "(top level)"
    kind, msg = error["type"], error["msg"]
    if kind == "missing":
        return f"`{loc}` is missing"
    if kind == "extra_forbidden":
        return f"`{loc}` is not a known key (got {error['input']!r}); see `swash schema`"
    if kind == "value_error":
        msg = msg.removeprefix("Value error, ")
    elif kind == "literal_error":
        msg = f"must be one of {error.get('ctx', {}).get('expected', '')}"
    else:
        msg = msg.replace("Input should be", "must be")
    text = f"`{loc}`: {msg}" if loc != "(top level)" else msg
    shows_input = kind == "value_error" or isinstance(error.get("input"), dict)
    if "input" in error and not shows_input:
        text += f"; got {error['input']!r}"
    return text


def _parse(text: str, label: str, suffix: str) -> dict:
    if suffix in (".yaml", ".yml"):
        import yaml

        try:
            data = yaml.safe_load(text)
        except yaml.YAMLError as exc:
            raise SpecError([f"{label}: not valid YAML: {exc}".replace("\n", " ")]) from None
    else:
        try:
            data = tomllib.loads(text)
        except tomllib.TOMLDecodeError as exc:
            data = None
            if suffix != ".toml":  # standard input or an unknown suffix: YAML is the other format
                import yaml

                try:
                    data = yaml.safe_load(text)
                except yaml.YAMLError:
                    pass
            if not isinstance(data, dict):
                other = "" if suffix == ".toml" else " (nor YAML)"
                raise SpecError([f"{label}: not valid TOML{other}: {exc}"]) from None
    if not isinstance(data, dict):
        raise SpecError([f"{label}: expected a table of keys such as `mG = 0.5`, got {type(data).__name__}"])
    return data


def _yaml_numbers(data: Any) -> Any:
    """PyYAML reads `1e-4` as a string: a string that is a plain number becomes one (not `name`)."""
    if isinstance(data, dict):
        return {k: v if k == "name" else _yaml_numbers(v) for k, v in data.items()}
    if isinstance(data, str):
        try:
            return float(data)
        except ValueError:
            return data
    return data


def spec_from_dict(data: dict, label: str = "spec") -> Spec:
    """Validate a mapping as a spec; raise SpecError with one message per problem."""
    try:
        return Spec.model_validate(_yaml_numbers(data))
    except ValidationError as exc:
        raise SpecError([f"{label}: {_describe(e)}" for e in exc.errors()]) from None


def load_spec(path: str | Path) -> Spec:
    """Read and validate a TOML or YAML spec; ``-`` reads standard input."""
    label = str(path)
    if label == STDIN:
        text, label, suffix = sys.stdin.read(), "<stdin>", ""
    else:
        p = Path(path)
        try:
            text = p.read_text(encoding="utf-8")
        except FileNotFoundError:
            raise SpecError([f"{label}: no such file"]) from None
        except IsADirectoryError:
            raise SpecError([f"{label}: is a directory, not a spec file"]) from None
        except (OSError, UnicodeDecodeError) as exc:
            raise SpecError([f"{label}: cannot read ({exc})"]) from None
        suffix = p.suffix.lower()
    if not text.strip():
        raise SpecError([f"{label}: the spec is empty"])
    return spec_from_dict(_parse(text, label, suffix), label)


def design_to_dict(d: Design, name: str | None, template: Spec | None = None) -> dict:
    """A spec mapping (SI numbers) for a design, keeping the template's other tables."""
    out: dict[str, Any] = {}
    if name:
        out["name"] = name
    out.update(mG=d.mG, rho=d.rho, r=d.r, l=d.l, delta=d.delta, c=d.c, k=d.k, theta_bar=d.theta_bar)
    if d.has_followers or (template and template.followers):
        out["followers"] = {"n": d.n, "mP": d.mP} | ({"bore": d.bore} if d.bore is not None else {})
    if template is not None:
        for table in ("operating", "stops", "sweep"):
            value = getattr(template, table)
            if value is not None:
                out[table] = value.model_dump(mode="json", exclude_none=True)
    if d.moment:
        out["load"] = {"moment": d.moment}
    return out


def dump_spec(data: dict, suffix: str) -> str:
    """Serialise a spec mapping as TOML (default) or YAML (suffix .yaml/.yml)."""
    if suffix.lower() in (".yaml", ".yml"):
        import yaml

        return yaml.safe_dump(data, sort_keys=False)
    import tomli_w

    return tomli_w.dumps(data)
