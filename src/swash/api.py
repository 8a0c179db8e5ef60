"""The Python API: the CLI's operations as functions returning plain result objects."""

from __future__ import annotations

from dataclasses import dataclass

from .model import Conversion, Design, DimensionlessForm, dimensionless_form
from .model import convert as convert_design
from .spec import Spec, load_spec

__all__ = ["DalRow", "as_design", "bifurcate", "convert", "dal", "load_spec", "simulate"]


def as_design(design: Spec | Design) -> Design:
    """A model Design from a loaded Spec (or a Design as it is)."""
    return design.to_design() if isinstance(design, Spec) else design


@dataclass(frozen=True)
class DalRow:
    """The DAL of one design (eqs. 12-13): λ, l, δ and the dimensionless form."""

    design: Design
    form: DimensionlessForm

    def as_dict(self) -> dict:
        f = self.form
        return {
            "lambda": self.design.lam,
            "l": self.design.l,
            "delta": self.design.delta,
            "dal": f.dal,
            "dal0": f.dal0,
            "dal1": f.dal1,
            "C": f.C,
            "K": f.K,
            "nu": f.nu,
            "trivial_stable": f.trivial_stable,
            "verdict": f.verdict,
        }


def dal(design: Spec | Design, lambdas: list[float] | None = None) -> list[DalRow]:
    """Λ0, Λ1, Λδ, Cδ, Kδ, ν (eqs. 12-13) at the design's λ, or at each of ``lambdas``."""
    d = as_design(design)
    designs = [d] if lambdas is None else [d.with_values(**{"lambda": lam}) for lam in lambdas]
    return [DalRow(x, dimensionless_form(x)) for x in designs]


def convert(design: Spec | Design, to_delta: int, target_dal: float | None = None) -> Conversion:
    """Equivalent designs under constraint ``to_delta`` (eq. 18), with c and k scaled by A_new/A_old."""
    return convert_design(as_design(design), to_delta, target_dal)


def _quantity(value, dimension: str) -> float:
    from .units import to_si

    return to_si(value, dimension)


def _span(value, dimension: str) -> tuple[float, float] | None:
    from .units import parse_span

    if value is None:
        return None
    if isinstance(value, str):
        return parse_span(value, dimension, step=False)
    lo, hi = value
    return (_quantity(lo, dimension), _quantity(hi, dimension))


def bifurcate(design: Spec | Design, param: str, param_range=None, theta_range=None, omega=None):
    """The bifurcation diagram in ``param`` (see `swash bifurcate`); values in SI or unit strings."""
    from .bifurcation import bifurcate as trace
    from .model import PARAMETER_DIMENSIONS

    omega_max = None
    if isinstance(design, Spec):
        omega_max = design.operating.omega_max if design.operating else None
    return trace(
        as_design(design),
        param,
        _span(param_range, PARAMETER_DIMENSIONS.get(param, "dimensionless")),
        _span(theta_range, "angle"),
        None if omega is None else _quantity(omega, "angular_speed"),
        omega_max,
    )


def simulate(designs, omega=None, ramp_time: float | None = None, t_end: float | None = None, **options):
    """Time simulations (see `swash simulate`): ``omega`` a speed ("3000rpm") or a ramp ("0rpm:6000rpm")."""
    from .simulation import SpeedProfile, whole_run_ramp
    from .simulation import simulate as run

    items = designs if isinstance(designs, (list, tuple)) else [designs]
    if isinstance(omega, SpeedProfile):
        profile = omega
    elif isinstance(omega, str) and ":" in omega:
        w0, w1 = _span(omega, "angular_speed")
        duration = ramp_time if ramp_time is not None else t_end
        if duration is None:
            profile = whole_run_ramp([as_design(s) for s in items], w0, w1, options.get("theta0") or [None])
            t_end = profile.end
        else:
            profile = SpeedProfile.ramp(w0, w1, duration)
    else:
        profile = SpeedProfile.constant(_quantity(omega, "angular_speed"))
    if "stops" not in options:
        options["stops"] = [
            s.stop_limits() if isinstance(s, Spec) else None
            for s in items
        ]
    return run([as_design(s) for s in items], profile, t_end=t_end, **options)
