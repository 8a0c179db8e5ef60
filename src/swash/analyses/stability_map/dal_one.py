"""The Λδ = 1 line of a stability map (eq. 12, the proposition's neutral DAL).

Where an axis changes Λδ (λ, l, r, ρ, m_G), A − (B + δJ3) = ρ(1 − 2δ) + m_G l (l − r) = 0 is
a polynomial curve in the two axes, traced by the same continuation as the fold curves.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ...model import Design
from ...model.parameters import DAL_PARAMETERS
from ...model.polynomial import dal_one_polynomial
from ...numerics.continuation import Window, trace_all
from .folds import FOLD_DS_MAX
from .grid import Axis


@dataclass(frozen=True)
class Curve:
    """A plane curve in the map (the Λδ = 1 line)."""

    x: np.ndarray
    y: np.ndarray


class _PlaneProblem:
    """f(x, p) = Σ c[i, m] x^i p^m with exact derivatives (a ScalarProblem)."""

    def __init__(self, c: np.ndarray):
        self.c = np.asarray(c, dtype=float)

    def _d(self, x, p, a: int, b: int):
        out = 0.0
        for i in range(a, 3):
            for m in range(b, 3):
                if self.c[i, m]:
                    fi = math.factorial(i) / math.factorial(i - a)
                    fm = math.factorial(m) / math.factorial(m - b)
                    out = out + self.c[i, m] * fi * fm * x ** (i - a) * p ** (m - b)
        return out + 0.0 * x + 0.0 * p

    def f(self, x, p):
        return self._d(x, p, 0, 0)

    def f_x(self, x, p):
        return self._d(x, p, 1, 0)

    def f_p(self, x, p):
        return self._d(x, p, 0, 1)

    def f_xx(self, x, p):
        return self._d(x, p, 2, 0)

    def f_xp(self, x, p):
        return self._d(x, p, 1, 1)

    def f_pp(self, x, p):
        return self._d(x, p, 0, 2)


def dal_one_curves(d: Design, x: Axis, y: Axis) -> tuple[Curve, ...]:
    """The curves in the window where Λδ = 1 (eq. 12), when an axis is λ, l, r, ρ or m_G."""
    if not {x.param, y.param} & set(DAL_PARAMETERS):
        return ()
    c = dal_one_polynomial(d, (x.param, y.param))
    if not np.any(c[1:, :]) and not np.any(c[:, 1:]):
        return ()  # Λδ does not change over the window (e.g. m_G at λ = 1)
    diagram = trace_all(_PlaneProblem(c), Window(x.lo, x.hi, y.lo, y.hi), ds_max=FOLD_DS_MAX)
    return tuple(Curve(b.y[:, 0], b.param) for b in diagram.branches if len(b.param) >= 2)
