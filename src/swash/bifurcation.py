"""Bifurcation diagrams of the equilibria of eq. 10/11 in one design parameter.

The swash plate layer over :mod:`swash.numerics.continuation`: it builds the
equilibrium problem f(θ, p) = 0 of :mod:`swash.model.equilibrium`, traces every
branch in the (θ, p) window, and labels each point stable (f_θ > 0) or unstable.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .model import PARAMETERS, Design, EquilibriumProblem, parameter_value
from .numerics.continuation import Window, trace_all
from .units import RPM

DEFAULT_OMEGA_MAX = 1500.0 * RPM
"""ω range without an operating table: 0 to 1,500 rpm."""
FOLLOWER_THETA_MAX = math.radians(89.9)
"""θ window with followers: sec θ is singular at ±90°, where eq. 10 no longer holds."""

LOWER_BOUNDS = {
    "omega": (0.0, True),
    "lambda": (0.0, False),
    "l": (0.0, False),
    "k": (0.0, True),
    "rho": (0.0, True),
    "mG": (0.0, False),
    "r": (0.0, False),
    "mP": (0.0, True),
}
"""Physical lower bound of a parameter and whether the bound itself is allowed."""


class SweepError(ValueError):
    """A sweep that cannot be made: the message names the option and what is allowed."""


@dataclass(frozen=True)
class Branch:
    """One equilibrium curve: parameter values, angles (rad) and stability, in order."""

    param: np.ndarray
    theta: np.ndarray
    stable: np.ndarray


@dataclass(frozen=True)
class SpecialPoint:
    """A fold (saddle-node) or branch point (pitchfork) located on the diagram."""

    type: str
    param: float
    theta: float


@dataclass(frozen=True)
class BifurcationDiagram:
    """The equilibria of one design over a parameter range (SI units)."""

    param: str
    design: Design
    omega: float | None
    param_range: tuple[float, float]
    theta_range: tuple[float, float]
    branches: tuple[Branch, ...]
    special_points: tuple[SpecialPoint, ...]

    def as_dict(self) -> dict:
        return {
            "param": self.param,
            "omega": self.omega,
            "param_range": list(self.param_range),
            "theta_range": list(self.theta_range),
            "branches": [
                {"param": b.param.tolist(), "theta": b.theta.tolist(), "stable": b.stable.tolist()}
                for b in self.branches
            ],
            "special_points": [{"type": s.type, "param": s.param, "theta": s.theta} for s in self.special_points],
        }


def default_theta_range(d: Design) -> tuple[float, float]:
    """The whole circle, or ±89.9° with followers (sec θ singular at ±90°)."""
    if d.has_followers:
        return (-FOLLOWER_THETA_MAX, FOLLOWER_THETA_MAX)
    return (-math.pi, math.pi)


def default_param_range(d: Design, name: str, omega_max: float | None = None) -> tuple[float, float]:
    """ω: 0 to omega_max (1,500 rpm without one); θ̄: ±89°; others: 0 to twice the design's value."""
    if name == "omega":
        return (0.0, omega_max if omega_max else DEFAULT_OMEGA_MAX)
    if name == "theta_bar":
        return (-math.radians(89.0), math.radians(89.0))
    value = parameter_value(d, 0.0, name)
    if value == 0.0:
        raise SweepError(f"--range is needed to sweep {name}: the design's {name} is 0")
    if name == "moment":
        return (-2.0 * abs(value), 2.0 * abs(value))
    lo, inclusive = LOWER_BOUNDS[name]
    return (lo if inclusive else 0.01 * value, 2.0 * value)


def check_param(d: Design, name: str) -> None:
    if name not in PARAMETERS:
        raise SweepError(f"--param must be one of {', '.join(PARAMETERS)}; got {name!r}")
    if name == "mP" and not d.has_followers:
        raise SweepError("--param mP needs a spec with a [followers] table")


def check_sweep(d: Design, name: str, p_range: tuple[float, float], theta_range: tuple[float, float]) -> None:
    """Reject ranges outside the model's domain."""
    lo, hi = p_range
    if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
        raise SweepError(f"--range must be finite with START < STOP; got {lo}:{hi}")
    if name in LOWER_BOUNDS:
        bound, inclusive = LOWER_BOUNDS[name]
        if lo < bound or (lo == bound and not inclusive):
            rule = ">= 0" if inclusive else "> 0"
            raise SweepError(f"--range: {name} must be {rule}; got START = {lo}")
    if name == "theta_bar" and not (-math.pi / 2 < lo and hi < math.pi / 2):
        raise SweepError("--range: theta_bar must lie strictly between -90 deg and 90 deg")
    t_lo, t_hi = theta_range
    if not (math.isfinite(t_lo) and math.isfinite(t_hi) and t_lo < t_hi):
        raise SweepError(f"--theta-range must have START < STOP; got {t_lo}:{t_hi}")
    limit = FOLLOWER_THETA_MAX if d.has_followers else math.pi
    if t_lo < -limit - 1e-12 or t_hi > limit + 1e-12:
        allowed = "-89.9 deg..89.9 deg with followers" if d.has_followers else "-180 deg..180 deg"
        raise SweepError(f"--theta-range must lie within {allowed}; got {math.degrees(t_lo):g}:{math.degrees(t_hi):g} deg")


def bifurcate(
    d: Design,
    param: str,
    param_range: tuple[float, float] | None = None,
    theta_range: tuple[float, float] | None = None,
    omega: float | None = None,
    omega_max: float | None = None,
) -> BifurcationDiagram:
    """All equilibrium branches of eq. 10/11 in the window, by pseudo-arclength continuation.

    ``omega`` is the fixed shaft speed of a non-ω sweep (rad/s). Stability comes from the
    linearisation M2 ξ'' + c ξ' + f_θ ξ = 0: stable where f_θ > 0.
    """
    check_param(d, param)
    if param != "omega" and omega is None:
        raise SweepError(f"--omega is needed to sweep {param} (the fixed shaft speed)")
    if omega is not None and not (omega >= 0 and math.isfinite(omega)):
        raise SweepError(f"--omega must be a finite speed >= 0; got {omega}")
    p_range = param_range or default_param_range(d, param, omega_max)
    t_range = theta_range or default_theta_range(d)
    check_sweep(d, param, p_range, t_range)
    problem = EquilibriumProblem.for_design(d, 0.0 if omega is None else omega, param)
    result = trace_all(problem, Window(t_range[0], t_range[1], p_range[0], p_range[1]))
    branches = []
    for b in result.branches:
        slope = np.asarray(problem.f_x(b.x, b.p), dtype=float)
        branches.append(Branch(param=np.asarray(b.p, float), theta=np.asarray(b.x, float), stable=slope > 0.0))
    specials = sorted(
        (SpecialPoint(s.type, float(s.p), float(s.x)) for s in result.special_points),
        key=lambda s: (s.param, s.theta),
    )
    return BifurcationDiagram(
        param=param,
        design=d,
        omega=None if param == "omega" else omega,
        param_range=(float(p_range[0]), float(p_range[1])),
        theta_range=(float(t_range[0]), float(t_range[1])),
        branches=tuple(branches),
        special_points=tuple(specials),
    )
