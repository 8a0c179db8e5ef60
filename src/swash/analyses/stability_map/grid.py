"""The verdict grid of a stability map: the envelope check at every point of a grid."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...model import Coefficients, Design
from ...model.coefficients import design_columns
from ...model.domain import physical
from ..check import NONE, check_arrays
from ..envelope import Envelope
from ..reasons import NON_PHYSICAL_CELL
from .edge import Edge, refine_edge

DEFAULT_GRID = 200
"""Grid points per axis of the verdict grid."""
MAX_GRID = 2000


@dataclass(frozen=True)
class Axis:
    """One map axis: a sweepable parameter from lo to hi (SI)."""

    param: str
    lo: float
    hi: float

    def values(self, n: int) -> np.ndarray:
        return np.linspace(self.lo, self.hi, n)

    def as_dict(self) -> dict:
        return {"param": self.param, "lo": self.lo, "hi": self.hi}




@dataclass(frozen=True)
class VerdictGrid:
    """The envelope verdict at every grid point; ``passed[j, i]`` is the point (x[i], y[j])."""

    x: np.ndarray
    y: np.ndarray
    passed: np.ndarray
    reason: np.ndarray
    edge: np.ndarray | None = None
    """With an ω axis: the first failure speed of each design along the other axis over the envelope's
    speeds (NaN where it passes up to the top), the exact pass/fail edge above omega_min that the grid's
    cells resolve only to a cell; None without one."""
    boundary: Edge | None = None
    """Without an ω axis: where the verdict changes along the grid lines, found by a root search on the
    designs' margin between the grid points (:mod:`.edge`); None with one."""

    @property
    def passed_fraction(self) -> float:
        return float(np.mean(self.passed))


def verdict_grid(d: Design, x: Axis, y: Axis, env: Envelope, n: int = DEFAULT_GRID) -> VerdictGrid:
    """The check of :mod:`swash.check` on an n × n grid (see the module doc for ω axes).

    With an ω axis only the n designs along the other axis are checked, once, up to the top
    speed: a point (x, ω ≥ omega_min) fails exactly when that check's first failure speed is
    ≤ ω (the failure candidates of [omega_min, ω] are those of the longer range below ω).
    """
    xs, ys = x.values(n), y.values(n)
    passed = np.ones((n, n), dtype=bool)
    reason = np.full((n, n), None, dtype=object)
    if "omega" not in (x.param, y.param):
        X, Y = np.meshgrid(xs, ys)
        passed, reason = _checked(d, {x.param: X.ravel(), y.param: Y.ravel()}, env, (n, n))
        boundary = refine_edge(d, (x.param, y.param), env, xs, ys, passed, reason != NON_PHYSICAL_CELL)
        return VerdictGrid(xs, ys, passed, reason, boundary=boundary)
    other, other_vals, speeds = (y, ys, xs) if x.param == "omega" else (x, xs, ys)
    D = Coefficients.from_columns(**design_columns(d, {other.param: other_vals}))
    top = max(float(speeds[-1]), env.omega_min)
    res = check_arrays(D, Envelope(env.omega_min, top, env.theta_min, env.theta_max, env.source))
    ok = np.empty((n, n), dtype=bool)  # ok[speed index, other index]
    why = np.full((n, n), None, dtype=object)
    for j, w in enumerate(speeds):
        if w >= env.omega_min:
            fails = ~res["passed"] & (res["fail_speed"] <= w)
            ok[j] = ~fails
            why[j] = np.where(fails, res["reason"], NONE)
        else:  # below the envelope: the single speed w
            low = check_arrays(D, Envelope(float(w), float(w), env.theta_min, env.theta_max, env.source))
            ok[j], why[j] = low["passed"], low["reason"]
    if x.param == "omega":
        ok, why = ok.T, why.T
    passed[:], reason[:] = ok, why
    edge = np.where(res["passed"], np.nan, np.asarray(res["fail_speed"], dtype=float))
    return VerdictGrid(xs, ys, passed, reason, edge)


def _checked(d: Design, values: dict, env: Envelope, shape) -> tuple[np.ndarray, np.ndarray]:
    """(passed, reason) of the designs with ``values``; a point outside the physical domain of the fields
    together (:func:`swash.model.domain.physical`: Ps < Pd, the bores on the pitch circle) is non-physical."""
    cols = design_columns(d, values)
    ok = np.broadcast_to(physical(cols | {"n": d.n, "bore": d.bore}), np.shape(next(iter(values.values()))))
    passed = np.zeros(ok.shape, dtype=bool)
    reason = np.full(ok.shape, NON_PHYSICAL_CELL, dtype=object)
    if ok.any():
        inside = {k: (np.asarray(v)[ok] if np.ndim(v) else v) for k, v in cols.items()}
        res = check_arrays(Coefficients.from_columns(**inside), env)
        passed[ok], reason[ok] = res["passed"], res["reason"]
    return passed.reshape(shape), reason.reshape(shape)


def design_at(d: Design, x: str, xv: float, y: str, yv: float) -> tuple[Design, float | None]:
    """The design at one map point, and the point's speed (None without an ω axis)."""
    values = {x: float(xv), y: float(yv)}
    omega = values.pop("omega", None)
    return d.with_values(**values), omega
