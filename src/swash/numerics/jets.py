"""Second-order jets in two variables: a value with its first and second derivatives.

Arithmetic on jets propagates exact derivatives through sums, products and quotients, so
a function built from jets of its parts has exact first and second derivatives in (x, p),
as continuation of plane curves needs.
"""

from __future__ import annotations

import numpy as np


class Jet:
    """A value with its first and second derivatives in (x, p): v, x, p, xx, xp, pp."""

    __slots__ = ("v", "x", "p", "xx", "xp", "pp")

    def __init__(self, v, x, p, xx, xp, pp):
        self.v, self.x, self.p, self.xx, self.xp, self.pp = v, x, p, xx, xp, pp

    @staticmethod
    def where(mask, a: Jet, b: Jet) -> Jet:
        """Elementwise a where mask, else b."""
        return Jet(*(np.where(mask, getattr(a, k), getattr(b, k)) for k in ("v", "x", "p", "xx", "xp", "pp")))

    def __add__(self, o):
        return Jet(self.v + o.v, self.x + o.x, self.p + o.p, self.xx + o.xx, self.xp + o.xp, self.pp + o.pp)

    def __sub__(self, o):
        return Jet(self.v - o.v, self.x - o.x, self.p - o.p, self.xx - o.xx, self.xp - o.xp, self.pp - o.pp)

    def __neg__(self):
        return Jet(-self.v, -self.x, -self.p, -self.xx, -self.xp, -self.pp)

    def __mul__(self, o):
        a, b = self, o
        return Jet(
            a.v * b.v,
            a.x * b.v + a.v * b.x,
            a.p * b.v + a.v * b.p,
            a.xx * b.v + 2.0 * a.x * b.x + a.v * b.xx,
            a.xp * b.v + a.x * b.p + a.p * b.x + a.v * b.xp,
            a.pp * b.v + 2.0 * a.p * b.p + a.v * b.pp,
        )

    def __truediv__(self, o):
        u, b = self, o
        w = u.v / b.v
        wx = (u.x - w * b.x) / b.v
        wp = (u.p - w * b.p) / b.v
        return Jet(
            w, wx, wp,
            (u.xx - 2.0 * wx * b.x - w * b.xx) / b.v,
            (u.xp - wx * b.p - wp * b.x - w * b.xp) / b.v,
            (u.pp - 2.0 * wp * b.p - w * b.pp) / b.v,
        )
