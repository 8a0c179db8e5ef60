"""Design specs: the pydantic models of a TOML or YAML spec, turned into a model Design.

Each quantity field reads its dimension, description and domain rule from the one
parameter registry (:mod:`swash.model.parameters`), so a rule is worded and enforced the
same way in every spec table, every option and every sweep. Loading files lives in
:mod:`swash.io.spec_files`; the fields' value types (quantities with units, spans) in
:mod:`swash.io.spec_fields`.
"""

# No `from __future__ import annotations` here: pydantic would then evaluate every field's
# annotation from a string when the models are built, at every start of the command line.
import math
from typing import Annotated, Any, Literal

from pydantic import BaseModel, BeforeValidator, ConfigDict, Field, PrivateAttr, model_validator

from ..errors import QuantityError
from ..model import Design
from ..model.parameters import FOLLOWER_COUNT, GAS_FIELDS, PARAMETERS, SWEEPABLE
from ..model.units import BAR, MM
from .spec_fields import Quantity, Span, as_fluid, as_integer, as_name
from .spec_loop import ECV_FIELDS, check_loop_tables, loop_design_fields
from .units import parse_span, to_si


class _Table(BaseModel):
    model_config = ConfigDict(extra="forbid", populate_by_name=True)


class Followers(_Table):
    """Cam followers (pistons) of eq. 10."""

    n: Annotated[int, Field(ge=FOLLOWER_COUNT[0], le=FOLLOWER_COUNT[1], description="number of cam followers (pistons)"),
                 BeforeValidator(as_integer)]
    mP: Quantity("mP")
    bore: Quantity("bore") | None = None


def _ordered(table: BaseModel, *pairs: tuple[str, str]) -> None:
    for lo, hi in pairs:
        a, b = getattr(table, lo), getattr(table, hi)
        if a is not None and b is not None and not a < b:
            raise ValueError(f"{lo} must be below {hi}; got {a:.6g} and {b:.6g}")


class Operating(_Table):
    """The operating envelope that check and map use by default."""

    omega_min: Quantity("omega", "lowest shaft speed") | None = None
    omega_max: Quantity("omega", "highest shaft speed") | None = None
    theta_min: Quantity("theta", "smallest allowed swash angle") | None = None
    theta_max: Quantity("theta", "largest allowed swash angle") | None = None

    @model_validator(mode="after")
    def _check_order(self) -> "Operating":
        _ordered(self, ("omega_min", "omega_max"), ("theta_min", "theta_max"))
        return self


class Load(_Table):
    """A constant external moment on θ (the cycle-averaged Fθ of eq. 10)."""

    moment: Quantity("moment") = 0.0


class Stops(_Table):
    """Mechanical stroke stops on θ."""

    theta_min: Quantity("theta", "lower stop") | None = None
    theta_max: Quantity("theta", "upper stop") | None = None
    restitution: Quantity("restitution") = 0.0

    @model_validator(mode="after")
    def _check_order(self) -> "Stops":
        _ordered(self, ("theta_min", "theta_max"))
        return self


class Friction(_Table):
    """Dry friction of the shoes and hinge on θ: the static and kinetic moments (docs/model.md#dry-friction)."""

    static: Quantity("friction_static")
    kinetic: Quantity("friction_kinetic")

    @model_validator(mode="after")
    def _kinetic_at_most_static(self) -> "Friction":
        if not self.kinetic <= self.static:
            raise ValueError(f"`kinetic` must be at most `static` (a sliding plate is held less than a resting one); "
                             f"got kinetic = {self.kinetic:g} N*m > static = {self.static:g} N*m")
        return self


class Gas(_Table):
    """The ideal compressor cycle in the cylinders (docs/model.md#gas-forces); absolute pressures.

    Either ``suction`` and ``discharge``, or a ``refrigerant`` with its ``evaporating`` and
    ``condensing`` temperatures (saturation pressures from CoolProp, the extra swash[refrigerant]).
    """

    suction: Quantity("suction") | None = None
    discharge: Quantity("discharge") | None = None
    crankcase: Quantity("crankcase") | None = None
    kappa: Quantity("kappa")
    clearance: Quantity("clearance")
    refrigerant: Annotated[str | None, BeforeValidator(as_fluid)] = Field(
        None, description="a CoolProp fluid name (R1234yf, R134a, R744) instead of suction and discharge")
    evaporating: Quantity("evaporating") | None = None
    condensing: Quantity("condensing") | None = None

    @model_validator(mode="after")
    def _pressures(self) -> "Gas":
        given = {key: getattr(self, key) is not None for key in ("suction", "discharge")}
        named = {key: getattr(self, key) is not None for key in ("refrigerant", "evaporating", "condensing")}
        if any(named.values()):
            if any(given.values()):
                raise ValueError("give either `suction` and `discharge` or `refrigerant` with `evaporating` and "
                                 "`condensing`, not both")
            missing = [key for key, ok in named.items() if not ok]
            if missing:
                raise ValueError(f"`refrigerant` needs `evaporating` and `condensing`; `{missing[0]}` is missing")
            from .refrigerant import saturation_pressures

            self.suction, self.discharge = saturation_pressures(self.refrigerant, self.evaporating, self.condensing)
        elif not all(given.values()):
            missing = next(key for key, ok in given.items() if not ok)
            raise ValueError(f"`{missing}` is missing (give `suction` and `discharge`, or a `refrigerant` with "
                             "`evaporating` and `condensing`)")
        if not self.discharge > self.suction:
            raise ValueError(f"`discharge` must be above `suction`; got {self.discharge / BAR:.6g} bar and "
                             f"{self.suction / BAR:.6g} bar")
        return self


class Crankcase(_Table):
    """The crankcase gas that sets Pc in a running compressor (docs/model.md#the-crankcase-loop)."""

    volume: Quantity("crankcase_volume", "crankcase gas volume at zero stroke (must exceed what the pistons sweep)")
    temperature: Quantity("crankcase_temperature")
    gas_constant: Quantity("gas_constant", "specific gas constant R (or from the [gas] refrigerant)") | None = None
    viscosity: Quantity("viscosity")
    piston_gap: Quantity("piston_gap")
    seal_length: Quantity("seal_length")
    bleed_diameter: Quantity("bleed_diameter", "bleed orifice diameter (give it or bleed_area)") | None = None
    bleed_area: Quantity("bleed_area", "bleed orifice area (give it or bleed_diameter)") | None = None
    discharge_coefficient: Quantity("discharge_coefficient") = 0.7

    @model_validator(mode="after")
    def _one_bleed(self) -> "Crankcase":
        if (self.bleed_diameter is None) == (self.bleed_area is None):
            raise ValueError("give exactly one of `bleed_diameter` or `bleed_area`")
        return self

    @property
    def bleed(self) -> float:
        """The bleed area [m²]."""
        return self.bleed_area if self.bleed_area is not None else math.pi * self.bleed_diameter**2 / 4.0


class Valve(_Table):
    """The control valve from discharge to the crankcase: an orifice, or a suction-sensing ECV."""

    kind: Literal["orifice", "ecv"] = Field(description='"orifice" (a fixed area) or "ecv" (a current-set valve)')
    area: Quantity("valve_area") | None = None
    set_point: Quantity("set_point") | None = None
    set_point_per_ampere: Quantity("set_point_per_ampere") | None = None
    band: Quantity("band") | None = None
    max_area: Quantity("max_area") | None = None
    current: Quantity("current") | None = None

    @model_validator(mode="after")
    def _fields_of_kind(self) -> "Valve":
        own = ("area",) if self.kind == "orifice" else ECV_FIELDS
        for key in own:
            if getattr(self, key) is None:
                raise ValueError(f"`{key}`: required by kind = {self.kind!r}, which takes {', '.join(own)}")
        for key in ("area", *ECV_FIELDS):
            if key not in own and getattr(self, key) is not None:
                raise ValueError(f"`{key}`: not used by kind = {self.kind!r}, which takes {', '.join(own)}")
        return self


class SuctionLine(_Table):
    """The suction volume between evaporator and cylinders: Ps becomes a state of the loop."""

    volume: Quantity("suction_volume")
    temperature: Quantity("suction_temperature")
    inflow: Quantity("inflow")


class Sweep(_Table):
    """The default sweep of `swash bifurcate` for this design (its options override it)."""

    param: Literal[SWEEPABLE] = Field(description="the parameter to sweep")
    range: Span('"START:STOP" in the parameter\'s units') = None
    theta: Span('"START:STOP" angles, e.g. "-90 deg:90 deg"') = Field(None, alias="theta_range")
    omega: Quantity("omega", "fixed shaft speed of a non-omega sweep") | None = None

    @model_validator(mode="before")
    @classmethod
    def _read_spans(cls, data: Any) -> Any:
        if not isinstance(data, dict):
            return data
        data = dict(data)
        param = data.get("param")
        dims = {"range": PARAMETERS[param].dimension if param in SWEEPABLE else "dimensionless",
                "theta_range": "angle", "theta": "angle"}
        for key, dimension in dims.items():
            value = data.get(key)
            try:
                if isinstance(value, str):
                    data[key] = parse_span(value, dimension, step=False)
                elif isinstance(value, (list, tuple)) and len(value) == 2:
                    data[key] = tuple(to_si(v, dimension) for v in value)
            except QuantityError as exc:
                raise ValueError(f"{key}: {exc}") from None
        return data


class Spec(_Table):
    """A swash plate design (paper Table 1 and eqs. 10-12)."""

    name: Annotated[str | None, BeforeValidator(as_name)] = Field(None, description="a label for outputs")
    mG: Quantity("mG")
    rho: Quantity("rho")
    r: Quantity("r")
    lam: Quantity("lambda", "geometric ratio l/r (give lambda or l)") | None = Field(None, alias="lambda")
    l: Quantity("l", "arm length of the swing component (give l or lambda)") | None = None
    delta: Annotated[
        Literal[0, 1], BeforeValidator(as_integer), Field(description="0 fixed plate, 1 frictionless plate")
    ]
    c: Quantity("c")
    k: Quantity("k")
    theta_bar: Quantity("theta_bar")
    followers: Followers | None = None
    operating: Operating | None = None
    load: Load | None = None
    stops: Stops | None = None
    friction: Friction | None = None
    sweep: Sweep | None = None
    gas: Gas | None = None
    crankcase: Crankcase | None = None
    valve: Valve | None = None
    suction_line: SuctionLine | None = None
    _source: str | None = PrivateAttr(None)
    _written: dict | None = PrivateAttr(None)

    @model_validator(mode="after")
    def _one_arm(self) -> "Spec":
        if (self.lam is None) == (self.l is None):
            raise ValueError("give exactly one of `lambda` or `l`")
        problem = PARAMETERS["l"].problem(self.arm_length)
        if problem is not None:
            raise ValueError(f"the arm length l = lambda r {problem}")
        return self

    @model_validator(mode="after")
    def _gas_needs_pistons(self) -> "Spec":
        if self.gas is None:
            return self
        f = self.followers
        if f is None or f.bore is None:
            raise ValueError("[gas] needs a [followers] table with `bore`: the gas acts on the pistons")
        pitch = 2.0 * self.r * math.sin(math.pi / f.n)
        if not f.bore < pitch:
            raise ValueError(f"`followers.bore` must fit on the pitch circle, below 2 r sin(pi/n) = {pitch / MM:.6g} mm "
                             f"for n = {f.n} and r = {self.r / MM:.6g} mm; got {f.bore / MM:.6g} mm")
        for table, key in (("operating", "theta_min"), ("operating", "theta_max"), ("stops", "theta_min"),
                           ("stops", "theta_max")):
            value = getattr(getattr(self, table), key) if getattr(self, table) is not None else None
            if value is not None and value < 0.0:
                raise ValueError(f"`{table}.{key}` must be >= 0 deg with [gas] (the cycle holds for 0 <= theta < 90 deg); "
                                 f"got {math.degrees(value):.6g} deg")
        return self

    @model_validator(mode="after")
    def _loop_tables(self) -> "Spec":
        check_loop_tables(self)
        return self

    @property
    def source(self) -> str | None:
        """The file the spec was read from (``<stdin>`` for standard input), if any."""
        return self._source

    @property
    def written(self) -> dict | None:
        """The mapping as the file wrote it (numbers and unit strings, before conversion), if read from one."""
        return self._written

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
            friction_static=self.friction.static if self.friction else 0.0,
            friction_kinetic=self.friction.kinetic if self.friction else 0.0,
            bore=f.bore if f else None,
            **({key: getattr(self.gas, key) for key in GAS_FIELDS} if self.gas else {}),
            **loop_design_fields(self),
        )


def json_schema() -> dict:
    """The JSON Schema of a spec file, for editors."""
    schema = Spec.model_json_schema(by_alias=True)
    schema["title"] = "swash design spec"
    return schema
