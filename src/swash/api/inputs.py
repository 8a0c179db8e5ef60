"""The inputs of every API function: specs and Designs, option values, and the envelope.

Each helper reads one kind of input (SI numbers, or strings with units through the one option
parser, :mod:`swash.io.options`), checks it against the parameter registry and names the
option or spec table it came from in its message. The analyses' own modules of this package
import these at their top.
"""

from __future__ import annotations

import contextlib
import functools
import math

from ..analyses.envelope import DEFAULT_ENVELOPE, Envelope
from ..analyses.results import Source
from ..errors import InputError
from ..io import options
from ..io.spec import Spec
from ..model import Design
from ..model.domain import cut
from ..model.parameters import DEFAULT_OMEGA_MAX, PARAMETERS, theta_limit

NEEDS_SPRING = "`k` must be positive for {command}: the envelope check follows the branch the bias spring sets; got k = {k:g}"


# -- specs and designs -------------------------------------------------------------------

def listed(specs) -> list:
    """One spec or Design, or a list of them, as a list."""
    return list(specs) if isinstance(specs, (list, tuple)) else [specs]


@contextlib.contextmanager
def about(spec):
    """Errors about one spec name its file."""
    try:
        yield
    except InputError as exc:
        where = spec.source if isinstance(spec, Spec) else None
        if where and not str(exc).startswith(where):
            raise InputError(f"{where}: {exc}") from None
        raise


def one_spec(function):
    """The analysis of one spec: its input errors name the spec's file."""

    @functools.wraps(function)
    def run(spec, *args, **kwargs):
        with about(spec):
            return function(spec, *args, **kwargs)

    return run


def design_of(item: Spec | Design) -> Design:
    if not isinstance(item, (Spec, Design)):
        raise InputError(f"expected a loaded spec or a Design; got {type(item).__name__}")
    return item.to_design() if isinstance(item, Spec) else item


def source_of(item: Spec | Design) -> Source:
    """Where the design came from, with the spec's operating envelope for the figures to mark."""
    if not isinstance(item, Spec):
        return Source()
    w_lo, w_hi, t_lo, t_hi = DEFAULT_ENVELOPE
    (w_lo, w_hi), src_w = bounds(None, item.operating, "omega", (w_lo, w_hi))
    (t_lo, t_hi), src_t = bounds(None, item.operating, "theta", (t_lo, t_hi))
    return Source(item.source, item.name, Envelope(w_lo, w_hi, t_lo, t_hi, f"omega: {src_w}, theta: {src_t}"))


def operating_of(item: Spec | Design):
    """The spec's [operating] table (None for a Design or a spec without one)."""
    return item.operating if isinstance(item, Spec) else None


def gas_design(item, needs_gas: str) -> Design:
    """The Design of a loaded spec or Design that has a [gas] table (else ``needs_gas`` is the error)."""
    d = design_of(item)
    if not d.has_gas:
        raise InputError(needs_gas)
    return d


# -- option values -----------------------------------------------------------------------

def given(value, default):
    """An option's value, or its default when it is not given (None)."""
    return default if value is None else value


def value(x, option: str, dimension: str, example: str | None = None) -> float | None:
    """An option's value in SI: None, a number, or a string with a unit (``example``: the unit its
    hint names, see :func:`swash.io.options.quantity`)."""
    if x is None:
        return None
    if isinstance(x, str):
        return options.quantity(option, x, dimension, example)
    if isinstance(x, bool) or not isinstance(x, (int, float)) or not math.isfinite(x):
        raise InputError(f"{option} must be a finite number; got {x!r}")
    return float(x)


def span(x, option: str, dimension: str) -> tuple[float, float] | None:
    """A range ``LO:HI`` in SI: None, a string, or a pair of numbers or strings."""
    if x is None:
        return None
    if isinstance(x, str):
        return options.span(option, x, dimension)
    try:
        lo, hi = x
    except (TypeError, ValueError):
        raise InputError(f"{option} must be a string LO:HI or a pair of values; got {x!r}") from None
    return value(lo, option, dimension), value(hi, option, dimension)


def count(number, option: str, low: int, high: int | None = None) -> int:
    """An integer option from ``low`` (to ``high``)."""
    if isinstance(number, bool) or not isinstance(number, int) or number < low or (high is not None and number > high):
        allowed = f">= {low}" if high is None else f"from {low} to {high}"
        raise InputError(f"{option} must be an integer {allowed}; got {number!r}")
    return number


def in_domain(option: str, name: str, lo: float, hi: float) -> tuple[float, float]:
    """A range of parameter ``name`` that lies in its physical domain (registry), LO < HI."""
    if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
        raise InputError(f"{option} must be finite with START < STOP; got {lo:.6g}:{hi:.6g}")
    for end, v in (("START", lo), ("STOP", hi)):
        problem = PARAMETERS[name].problem(v)
        if problem is not None:
            raise InputError(f"{option}: {name} {problem} ({end})")
    return lo, hi


def in_design(d, option: str, name: str, lo: float, hi: float, free: tuple[str, ...] = ()):
    """The range of ``name`` cut to where the design with its other fields stays physical
    (:func:`swash.model.domain.cut`: Ps < Pd, the bores on the pitch circle, l = λ r; a rule with a field
    in ``free`` is judged per point instead); refused when nothing of it is."""
    try:
        return cut(d, name, lo, hi, free)
    except ValueError as exc:
        raise InputError(f"{option}: {exc}") from None


def cut_note(option: str, name: str, bounded) -> str | None:
    """The note of a range that was cut to the physical domain (None when it was not)."""
    if bounded.reason is None:
        return None
    p = PARAMETERS[name]
    a, b = bounded.requested
    return (f"{option}: the range of {name} was cut from {p.display(a)}..{p.display(b)} to "
            f"{p.display(bounded.lo)}..{p.display(bounded.hi)}: {bounded.reason}")


def speed(x, option: str) -> float | None:
    """A shaft speed in SI, checked against the registry: None, a number [rad/s], or a string with a unit."""
    w = value(x, option, "angular_speed")
    if w is not None:
        problem = PARAMETERS["omega"].problem(w)
        if problem is not None:
            raise InputError(f"{option} {problem}")
    return w


def pressure(x, option: str) -> float | None:
    """A crankcase pressure in SI, checked against the registry: None, a number [Pa], or a string with a unit."""
    pc = value(x, option, "pressure")
    if pc is not None:
        problem = PARAMETERS["crankcase"].problem(pc)
        if problem is not None:
            raise InputError(f"{option} {problem} (an absolute pressure, e.g. 6.5bar, or a gauge one, 5.5barg)")
    return pc


def operating_speed(item, omega: float | None) -> tuple[float, str]:
    """The speed of one operating point and where it came from: the option, else the spec's
    [operating] omega_max, else 1,500 rpm."""
    operating = operating_of(item)
    if omega is not None:
        return omega, "option"
    if operating is not None and operating.omega_max is not None:
        return operating.omega_max, "spec"
    return DEFAULT_OMEGA_MAX, "default"


# -- what an analysis needs of a design --------------------------------------------------

def needs_crankcase(design: Design, command: str, swept: tuple[str, ...] = ()) -> None:
    """Every equilibrium with a gas cycle needs the crankcase pressure, unless it is swept."""
    if design.has_gas and design.crankcase is None and "crankcase" not in swept:
        raise InputError(f"`gas.crankcase` is needed for {command}: the crankcase pressure sets the gas moment on the "
                         "plate; give it in the spec's [gas] table" + (" or sweep it" if command in ("bifurcate", "map")
                                                                     else ""))


def in_model(design: Design, option: str, lo: float, hi: float) -> None:
    """An angle window inside the design's range (0 to 89.9° with a gas cycle)."""
    low, high = design.theta_range
    if design.has_gas and lo < low:
        raise InputError(f"{option} must not go below 0 deg with [gas]: the cycle holds for 0 <= theta < 90 deg "
                         f"(the pistons never pass top dead centre); got {math.degrees(lo):.6g} deg")


def needs_spring(design: Design, command: str, swept: tuple[str, ...] = ()) -> None:
    """The envelope check follows the branch from rest at θs: it needs a spring, and θs = θ̄ + M/k in the model
    (with a gas cycle θs solves N(θs) = 0, and a design without one fails the check with ``no_rest``)."""
    if not design.k > 0:
        raise InputError(NEEDS_SPRING.format(command=command, k=design.k))
    needs_crankcase(design, command, swept)
    if design.has_gas:
        return
    rest, limit = design.theta_bar + design.moment / design.k, theta_limit(design.has_followers)
    if not abs(rest) < limit:
        raise InputError(f"the moment M = {design.moment:g} N*m over the spring k = {design.k:g} N*m/rad puts the "
                         f"plate at rest at θ̄ + M/k = {math.degrees(rest):.4g} deg, beyond the model's "
                         f"±{math.degrees(limit):.4g} deg: no operating branch for {command} to follow")


# -- the envelope ------------------------------------------------------------------------

def bounds(option, operating, name: str, default: tuple[float, float]):
    """One pair of bounds: the option's, else the spec table's (each end falling back), else the default."""
    if option is not None:
        return tuple(option), "options"
    lo, hi = (getattr(operating, f"{name}_{end}", None) for end in ("min", "max"))
    if lo is None and hi is None:
        return default, "default"
    return (default[0] if lo is None else lo, default[1] if hi is None else hi), "spec"


def envelope(spec: Spec | Design, omega=None, theta=None) -> Envelope:
    """The operating envelope: each bound from the options, else the spec's [operating] table, else
    the defaults (0 to 1,500 rpm, 0° to 30°); ``source`` says which were used."""
    operating = operating_of(spec)
    w_lo, w_hi, t_lo, t_hi = DEFAULT_ENVELOPE
    (w_lo, w_hi), src_w = bounds(span(omega, "--omega", "angular_speed"), operating, "omega", (w_lo, w_hi))
    (t_lo, t_hi), src_t = bounds(span(theta, "--theta", "angle"), operating, "theta", (t_lo, t_hi))
    where = {"options": "--omega", "spec": "[operating] omega_min/omega_max"}.get(src_w, "the default speeds")
    if not (0.0 <= w_lo < w_hi and PARAMETERS["omega"].contains(w_hi)):
        raise InputError(f"{where}: the speed range must satisfy 0 <= omega_min < omega_max <= 1e6 rad/s; "
                         f"got {w_lo:.6g}:{w_hi:.6g} rad/s")
    where = {"options": "--theta", "spec": "[operating] theta_min/theta_max"}.get(src_t, "the default angles")
    if not (-math.pi / 2 < t_lo < t_hi < math.pi / 2):
        raise InputError(f"{where}: the angle window must lie strictly inside ±90 deg with theta_min < theta_max; "
                         f"got {math.degrees(t_lo):.6g}:{math.degrees(t_hi):.6g} deg")
    in_model(design_of(spec), where, t_lo, t_hi)
    return Envelope(w_lo, w_hi, t_lo, t_hi, f"omega: {src_w}, theta: {src_t}")


def stops_of(item) -> tuple[float, float] | None:
    """(θ_min, θ_max) of a spec's [stops] (±inf for a missing one), None without the table or for a Design."""
    limits = item.stop_limits() if isinstance(item, Spec) else None
    return None if limits is None else (limits[0], limits[1])
