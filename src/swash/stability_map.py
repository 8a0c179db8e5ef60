"""Two-parameter stability maps: the envelope verdict on a grid, and the exact fold curves.

A map spans two sweepable parameters P (the x axis) and Q (the y axis) of
:data:`swash.model.PARAMETERS`. It holds three things, all in SI units:

1. **The verdict grid**: the operating-envelope check of :mod:`swash.check` at every grid
   point, vectorised over the designs. With an ``omega`` axis the point (x, ω) is judged on
   the speed range [omega_min, ω] ("does the design with this x pass when run up to ω");
   below omega_min, on the single speed ω. Without one, each point is the design with those
   two values checked over the envelope's full speed range.
2. **The fold curves**: the bifurcation set f = f_θ = 0 of the equilibria (MODEL.md,
   "Equilibria and their stability") in the (P, Q) plane, traced by continuation, not read
   off the grid. The static moment of eq. 10/11 is a sum of fixed functions of θ,

       f(θ; x, y) = Σ_j a_j(x, y) g_j(θ),   g = (sin θ cos θ, sin θ, tan θ + tan³θ, θ, 1),

   whose coefficients are polynomials of degree ≤ 2 in each parameter
   (:func:`coefficients_2d`). When f is linear in a variable v of one axis q (v = q for k,
   θ̄, ρ, m_G, M, m_P, and r at fixed l without followers; v = q² for ω, and for r with λ),
   f = α(θ, p) + v β(θ, p) with p the other axis, and f = f_θ = 0 eliminate v:

       v = −α/β = −α_θ/β_θ,   h(θ, p) = α_θ β − α β_θ = 0,

   a plane curve in (θ, p) that :func:`swash.numerics.continuation.trace_all` traces exactly
   (with exact derivatives up to second order). Where f is quadratic in both axes (l and r
   with followers) v is eliminated by the resultant of f and f_θ in v. A fold of the
   h-curve in p (dp/ds = 0) is a **cusp** of the fold curves: there dq = 0 as well and
   f_θθ = 0 (the cusp conditions f = f_θ = f_θθ = 0).
3. **The Λδ = 1 line** (eq. 12, the proposition's neutral DAL) where an axis changes Λδ
   (λ, l, r, ρ, m_G): ρ(1 − 2δ) + m_G l (l − r) = 0, traced by the same continuation.

The cost of the fold curves grows with their length, not with the grid. Numpy only.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .bifurcation import FOLLOWER_THETA_MAX, LOWER_BOUNDS
from .check import DesignArrays, Envelope, check_arrays
from .model import PARAMETER_DIMENSIONS, PARAMETERS, Design
from .numerics.continuation import Window, trace_all

DEFAULT_GRID = 200
"""Grid points per axis of the verdict grid."""
MAX_GRID = 2000
FOLD_SCAN = (121, 61)
"""Seed-scan lines of the fold-curve continuation in θ (3° apart over a turn) and in p."""
FOLD_DS_MAX = 0.004
"""Largest continuation step (window-normalised) along the fold curves: smooth to draw."""
NEWTON_TOL = 1e-14
NEWTON_MAXIT = 40
"""Newton on a fold curve (edge points, crossings): relative step and iterations."""
CUSP_RTOL = 1e-6
"""|f_θθ| below this times the size of its terms at a fold of h in p: a cusp."""
DAL_PARAMETERS = ("lambda", "l", "r", "rho", "mG")
"""The parameters Λδ depends on (eq. 12); ω, k, θ̄, M and m_P leave it unchanged."""


class MapError(ValueError):
    """A map that cannot be made: the message names the option and the rule."""


# ---------------------------------------------------------------------------
# axes
# ---------------------------------------------------------------------------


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


def parse_axis(text: str, option: str) -> Axis:
    """Read ``P:LO:HI`` (LO and HI with optional units of P, e.g. ``omega:0rpm:1500rpm``)."""
    from .units import QuantityError, parse_span

    name, sep, span = text.partition(":")
    name = name.strip()
    if not sep:
        raise MapError(f"{option}: give P:LO:HI, e.g. lambda:0.5:1.5; got {text!r}")
    if name not in PARAMETERS:
        raise MapError(f"{option}: unknown parameter {name!r}; one of {', '.join(PARAMETERS)}")
    try:
        lo, hi = parse_span(span, PARAMETER_DIMENSIONS[name], step=False)
    except QuantityError as exc:
        raise MapError(f"{option}: {exc}") from None
    return Axis(name, lo, hi)


def check_axes(d: Design, x: Axis, y: Axis, options: tuple[str, str] = ("--x", "--y")) -> None:
    """Reject axes outside the model's domain or that do not make a plane (MapError)."""
    for axis, option in zip((x, y), options):
        name, lo, hi = axis.param, axis.lo, axis.hi
        if name not in PARAMETERS:
            raise MapError(f"{option}: unknown parameter {name!r}; one of {', '.join(PARAMETERS)}")
        if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
            raise MapError(f"{option}: {name} needs finite LO < HI; got {lo}:{hi}")
        if name == "k":
            if not lo > 0.0:
                raise MapError(f"{option}: k must be > 0 (the envelope check needs a bias spring); got LO = {lo}")
        elif name in LOWER_BOUNDS:
            bound, inclusive = LOWER_BOUNDS[name]
            if lo < bound or (lo == bound and not inclusive):
                rule = ">= 0" if inclusive else "> 0"
                raise MapError(f"{option}: {name} must be {rule}; got LO = {lo}")
        if name == "theta_bar" and not (-math.pi / 2 < lo and hi < math.pi / 2):
            raise MapError(f"{option}: theta_bar must lie strictly between -90 deg and 90 deg")
        if name == "mP" and d.n <= 0:
            raise MapError(f"{option}: mP needs a spec with a [followers] table")
    if x.param == y.param:
        raise MapError(f"{options[0]} and {options[1]} must name different parameters; both are {x.param!r}")
    if {x.param, y.param} == {"lambda", "l"}:
        raise MapError(f"{options[0]} and {options[1]}: lambda and l both set the arm length (l = λ r); "
                       "pair either of them with r instead")
    if "k" not in (x.param, y.param) and not d.k > 0.0:
        raise MapError(f"`k` must be positive for map (the envelope check needs a bias spring); got {d.k}")


def _columns(d: Design, values: dict[str, np.ndarray]) -> dict[str, np.ndarray | float]:
    """The Design fields (DesignArrays.from_columns) with some parameters set to arrays.

    λ is swept at the (possibly swept) r, so l = λ r; r alone is swept at fixed l.
    """
    cols = {name: getattr(d, name) for name in ("mG", "rho", "r", "l", "delta", "k", "theta_bar", "n", "mP", "moment")}
    for name, v in values.items():
        if name not in ("omega", "lambda"):
            cols[name] = v
    if "lambda" in values:
        cols["l"] = values["lambda"] * cols["r"]
    return cols


def design_at(d: Design, x: str, xv: float, y: str, yv: float) -> tuple[Design, float | None]:
    """The design at one map point, and the point's speed (None without an ω axis)."""
    values = {x: float(xv), y: float(yv)}
    omega = values.pop("omega", None)
    return d.with_values(**values), omega


# ---------------------------------------------------------------------------
# the verdict grid
# ---------------------------------------------------------------------------


@dataclass(frozen=True)
class VerdictGrid:
    """The envelope verdict at every grid point; ``passed[j, i]`` is the point (x[i], y[j])."""

    x: np.ndarray
    y: np.ndarray
    passed: np.ndarray
    reason: np.ndarray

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
        D = DesignArrays.from_columns(**_columns(d, {x.param: X.ravel(), y.param: Y.ravel()}))
        res = check_arrays(D, env)
        return VerdictGrid(xs, ys, res["passed"].reshape(n, n), res["reason"].reshape(n, n))
    other, other_vals, speeds = (y, ys, xs) if x.param == "omega" else (x, xs, ys)
    D = DesignArrays.from_columns(**_columns(d, {other.param: other_vals}))
    top = max(float(speeds[-1]), env.omega_min)
    res = check_arrays(D, Envelope(env.omega_min, top, env.theta_min, env.theta_max, env.source))
    ok = np.empty((n, n), dtype=bool)  # ok[speed index, other index]
    why = np.full((n, n), None, dtype=object)
    for j, w in enumerate(speeds):
        if w >= env.omega_min:
            fails = ~res["passed"] & (res["fail_speed"] <= w)
            ok[j] = ~fails
            why[j] = np.where(fails, res["reason"], None)
        else:  # below the envelope: the single speed w
            low = check_arrays(D, Envelope(float(w), float(w), env.theta_min, env.theta_max, env.source))
            ok[j], why[j] = low["passed"], low["reason"]
    if x.param == "omega":
        ok, why = ok.T, why.T
    passed[:], reason[:] = ok, why
    return VerdictGrid(xs, ys, passed, reason)


# ---------------------------------------------------------------------------
# the two-parameter static moment
# ---------------------------------------------------------------------------

_DEG = 5  # room for products before truncating to degree 2 in each variable


class _Poly:
    """A polynomial in (x, y): c[i, m] is the coefficient of x^i y^m (exact arithmetic on floats)."""

    def __init__(self, c):
        self.c = c

    @classmethod
    def const(cls, v: float) -> _Poly:
        c = np.zeros((_DEG, _DEG))
        c[0, 0] = v
        return cls(c)

    @classmethod
    def var(cls, axis: int) -> _Poly:
        c = np.zeros((_DEG, _DEG))
        c[(1, 0) if axis == 0 else (0, 1)] = 1.0
        return cls(c)

    @staticmethod
    def of(v) -> _Poly:
        return v if isinstance(v, _Poly) else _Poly.const(float(v))

    def __add__(self, o):
        return _Poly(self.c + _Poly.of(o).c)

    __radd__ = __add__

    def __neg__(self):
        return _Poly(-self.c)

    def __sub__(self, o):
        return self + (-_Poly.of(o))

    def __rsub__(self, o):
        return _Poly.of(o) - self

    def __mul__(self, o):
        b = _Poly.of(o).c
        out = np.zeros((_DEG, _DEG))
        for i, m in zip(*np.nonzero(self.c)):
            out[i:, m:] += self.c[i, m] * b[: _DEG - i, : _DEG - m]
        if np.any(b[_DEG - 1 :, :]) or np.any(b[:, _DEG - 1 :]):
            raise AssertionError("polynomial degree overflow")
        return _Poly(out)

    __rmul__ = __mul__


def _symbols(d: Design, omega: float | None, x: str, y: str) -> dict[str, _Poly]:
    """Each design quantity as a polynomial in the two axes (λ axis: l = λ r)."""
    axes = {x: _Poly.var(0), y: _Poly.var(1)}

    def val(name, default):
        return axes.get(name, _Poly.const(default))

    s = {name: val(name, getattr(d, name)) for name in ("mG", "rho", "r", "k", "theta_bar", "moment", "mP")}
    s["l"] = val("lambda", d.lam) * s["r"] if "lambda" in axes else val("l", d.l)
    w = axes["omega"] * axes["omega"] if "omega" in axes else _Poly.const((omega or 0.0) ** 2)
    s["w"] = w
    return s


def _truncate(p: _Poly) -> np.ndarray:
    if np.any(p.c[3:, :]) or np.any(p.c[:, 3:]):
        raise AssertionError("a coefficient of f is more than quadratic in a parameter")
    return p.c[:3, :3].copy()


def coefficients_2d(d: Design, omega: float | None, x: str, y: str) -> np.ndarray:
    """The (5, 3, 3) array a[j, i, m]: f(θ; x, y) = Σ_j Σ_im a[j, i, m] x^i y^m g_j(θ) (eq. 10).

    The two-parameter version of :func:`swash.model.equilibrium.coefficients`;
    ``omega`` is the fixed speed when neither axis is ω.
    """
    s = _symbols(d, omega, x, y)
    A = s["rho"] + s["mG"] * s["l"] * s["l"]
    Bd = s["mG"] * s["r"] * s["l"] + 2.0 * d.delta * s["rho"]
    P0 = (d.n / 2.0) * s["mP"] * s["r"] * s["r"] if d.n > 0 else _Poly.const(0.0)
    w = s["w"]
    rows = [w * A, -(w * Bd), -(w * P0), s["k"], -(s["k"] * s["theta_bar"]) - s["moment"]]
    return np.array([_truncate(r) for r in rows])


def dal_one_polynomial(d: Design, x: str, y: str) -> np.ndarray:
    """(3, 3) coefficients of A − (B + δJ3) = ρ(1 − 2δ) + m_G l (l − r): zero where Λδ = 1 (eq. 12)."""
    s = _symbols(d, None, x, y)
    return _truncate(s["rho"] * (1.0 - 2.0 * d.delta) + s["mG"] * s["l"] * (s["l"] - s["r"]))


# ---------------------------------------------------------------------------
# exact second-order derivatives in (θ, p)
# ---------------------------------------------------------------------------


class _Jet:
    """A value with its first and second derivatives in (θ, p): v, θ, p, θθ, θp, pp."""

    __slots__ = ("v", "x", "p", "xx", "xp", "pp")

    def __init__(self, v, x, p, xx, xp, pp):
        self.v, self.x, self.p, self.xx, self.xp, self.pp = v, x, p, xx, xp, pp

    @staticmethod
    def where(mask, a: _Jet, b: _Jet) -> _Jet:
        """Elementwise a where mask, else b."""
        return _Jet(*(np.where(mask, getattr(a, k), getattr(b, k)) for k in ("v", "x", "p", "xx", "xp", "pp")))

    def __add__(self, o):
        return _Jet(self.v + o.v, self.x + o.x, self.p + o.p, self.xx + o.xx, self.xp + o.xp, self.pp + o.pp)

    def __sub__(self, o):
        return _Jet(self.v - o.v, self.x - o.x, self.p - o.p, self.xx - o.xx, self.xp - o.xp, self.pp - o.pp)

    def __neg__(self):
        return _Jet(-self.v, -self.x, -self.p, -self.xx, -self.xp, -self.pp)

    def __mul__(self, o):
        a, b = self, o
        return _Jet(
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
        return _Jet(
            w, wx, wp,
            (u.xx - 2.0 * wx * b.x - w * b.xx) / b.v,
            (u.xp - wx * b.p - wp * b.x - w * b.xp) / b.v,
            (u.pp - 2.0 * wp * b.p - w * b.pp) / b.v,
        )


def _leibniz(u, v):
    """The product of two Taylor jets (value and three θ-derivatives)."""
    return (
        u[0] * v[0],
        u[1] * v[0] + u[0] * v[1],
        u[2] * v[0] + 2.0 * u[1] * v[1] + u[0] * v[2],
        u[3] * v[0] + 3.0 * (u[2] * v[1] + u[1] * v[2]) + u[0] * v[3],
    )


def _basis(theta, tan_terms: bool):
    """g_j(θ) and its first three derivatives: four tuples of five values (floats or arrays).

    With followers the basis is cos³θ g_j = (sin θ cos⁴θ, sin θ cos³θ, sin θ, θ cos³θ, cos³θ):
    f is multiplied by cos³θ > 0 (inside ±90°), which keeps its zeros and its folds (where f = 0,
    (cos³θ f)_θ = cos³θ f_θ, and likewise f_θθ) but not the growth of tan³θ, which would swamp
    the continuation's seed scan.
    """
    if isinstance(theta, float):
        s, c = math.sin(theta), math.cos(theta)
        one, zero = 1.0, 0.0
    else:
        s, c = np.sin(theta), np.cos(theta)
        one, zero = np.ones_like(theta), np.zeros_like(theta)
    if tan_terms:
        S, C = (s, c, -s, -c), (c, -s, -c, s)
        C3 = _leibniz(_leibniz(C, C), C)
        cols = (_leibniz(_leibniz(S, C), C3), _leibniz(S, C3), S, _leibniz((theta * one, one, zero, zero), C3), C3)
        return tuple(tuple(col[a] for col in cols) for a in range(4))
    s2, c2 = 2.0 * s * c, c * c - s * s
    return (
        (0.5 * s2, s, zero, theta * one, one),
        (c2, c, zero, one, zero),
        (-2.0 * s2, -s, zero, zero, zero),
        (-4.0 * c2, -c, zero, zero, zero),
    )


# ---------------------------------------------------------------------------
# the fold system: f = f_θ = 0 with one axis eliminated
# ---------------------------------------------------------------------------


def _elimination(coeffs: np.ndarray, names: tuple[str, str]) -> tuple[int, str, np.ndarray]:
    """Which axis to eliminate (0 x, 1 y), how, and the coefficients T[j, p power, v power].

    A linear axis first, then one that enters as q² only, else the resultant (quadratic).
    ω is always the one eliminated: β = ∂f/∂ω² = G(θ) then has no factor ω² that would make
    h vanish on the whole line ω = 0.
    """
    order = [names.index("omega")] if "omega" in names else [1, 0]
    for form in ("linear", "square"):
        for qi in order:
            T = coeffs if qi == 1 else coeffs.transpose(0, 2, 1)
            if form == "linear" and not np.any(T[:, :, 2]) and np.any(T[:, :, 1]):
                return qi, form, T[:, :, :2]
            if form == "square" and not np.any(T[:, :, 1]) and np.any(T[:, :, 2]):
                return qi, form, T[:, :, [0, 2]]
    qi = order[0]
    T = coeffs if qi == 1 else coeffs.transpose(0, 2, 1)
    if not np.any(T[:, :, 1:]):
        raise MapError(f"the equilibria do not depend on {names[qi]} with this design")
    return qi, "quadratic", T


class FoldSystem:
    """The fold curves of f(θ; x, y) as the plane curve h(θ, p) = 0 and v(θ, p) (module doc).

    ``p`` is one axis; the other axis q is eliminated through v (v = q, or v = q² when only
    even powers of q occur, as for ω). A ScalarProblem for the continuation: ``f`` is h.
    """

    def __init__(self, coeffs: np.ndarray, x: Axis, y: Axis):
        self.x, self.y = x, y
        qi, self.form, T = _elimination(coeffs, (x.param, y.param))
        self.q_is_y = qi == 1
        self.p_axis, self.q_axis = (x, y) if self.q_is_y else (y, x)
        self.tan_terms = bool(np.any(coeffs[2]))
        self._rows = [
            [(j, float(T[j, 0, m]), float(T[j, 1, m]), float(T[j, 2, m])) for j in range(5) if np.any(T[j, :, m])]
            for m in range(T.shape[2])
        ]
        lo, hi = self.q_axis.lo, self.q_axis.hi
        self.v_window = (lo * lo, hi * hi) if self.form == "square" else (lo, hi)
        self._key = None
        self._val = None

    # -- jets of the coefficient functions ---------------------------------
    def _parts(self, th, p):
        """Jets of α_m(θ, p) = Σ_j c_jm(p) g_j(θ) and of ∂α_m/∂θ, for each power m of v."""
        G = _basis(th, self.tan_terms)
        out = []
        for rows in self._rows:
            d = [[0.0] * 3 for _ in range(4)]
            for j, c0, c1, c2 in rows:
                cp = (c0 + p * (c1 + p * c2), c1 + 2.0 * p * c2, 2.0 * c2)
                for a in range(4):
                    g = G[a][j]
                    row = d[a]
                    row[0] = row[0] + cp[0] * g
                    row[1] = row[1] + cp[1] * g
                    row[2] = row[2] + cp[2] * g
            out.append((
                _Jet(d[0][0], d[1][0], d[0][1], d[2][0], d[1][1], d[0][2]),
                _Jet(d[1][0], d[2][0], d[1][1], d[3][0], d[2][1], d[1][2]),
            ))
        return out

    def _jets(self, th, p):
        """The jet of h at (θ, p) and the parts it was made of.

        Cached for the last float point: the tracer asks f, f_x and f_p there in turn.
        """
        scalar = isinstance(th, float) and isinstance(p, float)
        if scalar and self._key == (th, p):
            return self._val
        if not scalar:
            th, p = np.broadcast_arrays(np.asarray(th, dtype=float), np.asarray(p, dtype=float))
        parts = self._parts(th, p)
        with np.errstate(all="ignore"):
            if self.form == "quadratic":
                (A0, B0), (A1, B1), (A2, B2) = parts
                # the resultant of f and f_θ in q: zero where they share a root
                h = (A0 * B2 - A2 * B0) * (A0 * B2 - A2 * B0) + (A1 * B2 - A2 * B1) * (A1 * B0 - A0 * B1)
            else:
                (a, a_t), (b, b_t) = parts
                h = a_t * b - a * b_t
        if scalar:
            self._key, self._val = (th, p), (h, parts)
        return h, parts

    def _v_jet(self, th, p) -> _Jet:
        """The jet of v at (θ, p): v = −α/β or, where β is the smaller, −α_θ/β_θ (equal on h = 0;
        β vanishes at θ = 0 when θ̄ = 0 and M = 0, where the folds become pitchforks)."""
        parts = self._jets(th, p)[1]
        if self.form == "quadratic":
            (A0, B0), (A1, B1), (A2, B2) = parts
            num, den = A0 * B2 - A2 * B0, A1 * B2 - A2 * B1
        else:
            (a, a_t), (b, b_t) = parts
            use = np.abs(b.v) >= np.abs(b_t.v)
            if np.ndim(use) == 0:
                num, den = (a, b) if use else (a_t, b_t)
            else:
                num, den = _Jet.where(use, a, a_t), _Jet.where(use, b, b_t)
        if np.ndim(den.v) == 0 and den.v == 0.0:
            nan = math.nan
            return _Jet(nan, nan, nan, nan, nan, nan)
        with np.errstate(all="ignore"):
            return -num / den

    # -- ScalarProblem ----------------------------------------------------------
    def f(self, x, p):
        return self._jets(x, p)[0].v

    def f_x(self, x, p):
        return self._jets(x, p)[0].x

    def f_p(self, x, p):
        return self._jets(x, p)[0].p

    def f_xx(self, x, p):
        return self._jets(x, p)[0].xx

    def f_xp(self, x, p):
        return self._jets(x, p)[0].xp

    def f_pp(self, x, p):
        return self._jets(x, p)[0].pp

    # -- from (θ, p) to the map plane ---------------------------------------------
    def v(self, th, p):
        return self._v_jet(th, p).v

    def q_of_v(self, v):
        return np.sqrt(v) if self.form == "square" else v

    def v_of_q(self, q: float) -> float:
        return q * q if self.form == "square" else q

    def to_xy(self, p, q):
        return (p, q) if self.q_is_y else (q, p)

    def inside(self, v) -> np.ndarray:
        lo, hi = self.v_window
        v = np.asarray(v, dtype=float)
        return np.isfinite(v) & (v >= lo) & (v <= hi)

    def f_thetatheta(self, th: float, p: float) -> tuple[float, float]:
        """f_θθ at (θ, p) with v = v(θ, p), and the sum of the sizes of its terms."""
        g2 = _basis(float(th), self.tan_terms)[2]
        v = float(self.v(th, p))
        terms = [(c0 + p * (c1 + p * c2)) * v**m * g2[j]
                 for m, rows in enumerate(self._rows) for j, c0, c1, c2 in rows]
        return float(sum(terms)), float(sum(abs(t) for t in terms))

    def is_cusp(self, th: float, p: float) -> bool:
        value, size = self.f_thetatheta(th, p)
        return math.isfinite(value) and abs(value) <= CUSP_RTOL * size

    def solve(self, th: float, p: float, target: str, value: float) -> tuple[float, float] | None:
        """Newton on h = 0 with p = value (target "p") or v = value (target "v"), from (θ, p)."""
        sx = 1.0
        sp = (self.p_axis.hi - self.p_axis.lo) or 1.0
        for _ in range(NEWTON_MAXIT):
            th, p = float(th), float(p)
            h, v = self._jets(th, p)[0], self._v_jet(th, p)
            g = (p - value, 0.0, 1.0) if target == "p" else (v.v - value, v.x, v.p)
            det = h.x * g[2] - h.p * g[1]
            if det == 0.0 or not math.isfinite(det):
                return None
            dth = (-h.v * g[2] + h.p * g[0]) / det
            dp = (-h.x * g[0] + g[1] * h.v) / det
            th, p = th + dth, p + dp
            if not (math.isfinite(th) and math.isfinite(p)):
                return None
            if abs(dth) / sx + abs(dp) / sp <= NEWTON_TOL * (1.0 + abs(th) + abs(p) / sp):
                return float(th), float(p)
        return None


# ---------------------------------------------------------------------------
# fold curves and cusps
# ---------------------------------------------------------------------------


@dataclass(frozen=True)
class FoldCurve:
    """Points of one fold curve (f = f_θ = 0) in order: x, y (SI) and the fold angle θ (rad)."""

    x: np.ndarray
    y: np.ndarray
    theta: np.ndarray


@dataclass(frozen=True)
class Cusp:
    """A cusp of the fold curves (f = f_θ = f_θθ = 0)."""

    x: float
    y: float
    theta: float
    type: str = "cusp"


@dataclass(frozen=True)
class Curve:
    """A plane curve in the map (the Λδ = 1 line)."""

    x: np.ndarray
    y: np.ndarray


@dataclass(frozen=True)
class FoldSet:
    """The fold curves and cusps in the map window, with the system that traced them."""

    curves: tuple[FoldCurve, ...]
    cusps: tuple[Cusp, ...]
    omega: float | None
    theta_range: tuple[float, float]
    system: FoldSystem = field(repr=False, compare=False)

    def crossings(self, axis: str, value: float) -> list[tuple[float, float, float]]:
        """Exact points (x, y, θ) where the fold curves cross the line ``axis`` = value.

        ``axis`` is "x" or "y". For a λ-ω map, ``crossings("x", 1.1)`` gives the fold speeds
        of the design at λ = 1.1, as :func:`swash.bifurcation.bifurcate` would.
        """
        s = self.system
        on_p = (axis == "x") == s.q_is_y  # the line is p = value
        target, tv = ("p", value) if on_p else ("v", s.v_of_q(value))
        sp = (s.p_axis.hi - s.p_axis.lo) or 1.0
        out, seen = [], []
        for c in self.curves:
            coord = c.x if axis == "x" else c.y
            r = coord - value
            p = c.x if s.q_is_y else c.y
            for k in np.flatnonzero(np.sign(r[:-1]) * np.sign(r[1:]) <= 0):
                lam = 0.0 if r[k] == r[k + 1] else r[k] / (r[k] - r[k + 1])
                th0 = c.theta[k] + lam * (c.theta[k + 1] - c.theta[k])
                p0 = p[k] + lam * (p[k + 1] - p[k])
                sol = s.solve(float(th0), float(p0), target, tv)
                if sol is None:
                    continue
                th, pp = sol
                if any(abs(th - t0) <= 1e-9 and abs(pp - q0) <= 1e-9 * sp for t0, q0 in seen):
                    continue  # the same crossing from a shared end point
                seen.append((th, pp))
                xy = s.to_xy(pp, float(s.q_of_v(s.v(th, pp))))
                out.append((float(xy[0]), float(xy[1]), th))
        return sorted(out, key=lambda o: (o[1], o[0]) if axis == "x" else (o[0], o[1]))


def fold_theta_range(coeffs: np.ndarray) -> tuple[float, float]:
    """The whole turn, or ±89.9° with followers (sec θ singular at ±90°), as for bifurcate."""
    return (-FOLLOWER_THETA_MAX, FOLLOWER_THETA_MAX) if np.any(coeffs[2]) else (-math.pi, math.pi)


def fold_curves(d: Design, x: Axis, y: Axis, omega: float | None = None,
                theta_range: tuple[float, float] | None = None) -> FoldSet:
    """Every fold curve f = f_θ = 0 of the equilibria in the window, and its cusps (module doc).

    ``omega`` is the shaft speed when neither axis is ω (rad/s, > 0).
    """
    has_omega = "omega" in (x.param, y.param)
    if not has_omega and not (omega is not None and omega > 0.0 and math.isfinite(omega)):
        raise MapError(f"--fold-speed: a map without an omega axis needs a positive shaft speed for its folds; got {omega}")
    coeffs = coefficients_2d(d, None if has_omega else omega, x.param, y.param)
    system = FoldSystem(coeffs, x, y)
    t_range = theta_range or fold_theta_range(coeffs)
    pa = system.p_axis
    diagram = trace_all(system, Window(t_range[0], t_range[1], pa.lo, pa.hi),
                        nx=FOLD_SCAN[0], np_=FOLD_SCAN[1], ds_max=FOLD_DS_MAX)
    curves = []
    for b in diagram.branches:
        for th, p in _inside_runs(system, np.asarray(b.x, float), np.asarray(b.p, float)):
            q = system.q_of_v(system.v(th, p))
            cx, cy = system.to_xy(p, q)
            curves.append(FoldCurve(np.asarray(cx, float), np.asarray(cy, float), th))
    cusps = []
    for sp in diagram.special_points:
        # a fold of h in p where f_θθ ≠ 0 is no cusp: there f_q = 0 (a transcritical point, as
        # where G(θ̄) = 0 makes θ̄ an equilibrium at every speed) and the fold curve is smooth
        if sp.type != "fold" or not system.is_cusp(float(sp.x), float(sp.p)):
            continue
        v = float(system.v(float(sp.x), float(sp.p)))
        if system.inside(v):
            cx, cy = system.to_xy(float(sp.p), float(system.q_of_v(v)))
            cusps.append(Cusp(float(cx), float(cy), float(sp.x)))
    cusps.sort(key=lambda c: (c.x, c.y))
    return FoldSet(tuple(curves), tuple(cusps), None if has_omega else omega, t_range, system)


def _inside_runs(system: FoldSystem, th: np.ndarray, p: np.ndarray):
    """The pieces of a traced h-curve whose q lies in the window, ended exactly on its edges."""
    v = np.asarray(system.v(th, p), dtype=float)
    ok = system.inside(v)
    lo, hi = system.v_window
    idx = np.flatnonzero(ok)
    if not idx.size:
        return
    breaks = np.flatnonzero(np.diff(idx) > 1)
    for run in np.split(idx, breaks + 1):
        i0, i1 = int(run[0]), int(run[-1])
        t_run, p_run = list(th[i0:i1 + 1]), list(p[i0:i1 + 1])
        for inner, outer, at_start in ((i0, i0 - 1, True), (i1, i1 + 1, False)):
            if not 0 <= outer < len(th) or not np.isfinite(v[outer]):
                continue
            edge = hi if v[outer] > hi else lo
            lam = (edge - v[inner]) / (v[outer] - v[inner])
            sol = system.solve(float(th[inner] + lam * (th[outer] - th[inner])),
                               float(p[inner] + lam * (p[outer] - p[inner])), "v", edge)
            if sol is None or not _between(sol, (th[inner], p[inner]), (th[outer], p[outer]), system):
                continue
            if at_start:
                t_run.insert(0, sol[0])
                p_run.insert(0, sol[1])
            else:
                t_run.append(sol[0])
                p_run.append(sol[1])
        if len(t_run) >= 2:
            yield np.array(t_run), np.array(p_run)


def _between(sol, a, b, system: FoldSystem) -> bool:
    """True if the refined edge point lies near the segment a-b (the Newton did not wander)."""
    sp = (system.p_axis.hi - system.p_axis.lo) or 1.0
    d_ab = math.hypot(b[0] - a[0], (b[1] - a[1]) / sp)
    d = math.hypot(sol[0] - a[0], (sol[1] - a[1]) / sp) + math.hypot(sol[0] - b[0], (sol[1] - b[1]) / sp)
    return d <= 1.5 * d_ab + 1e-12


# ---------------------------------------------------------------------------
# the Λδ = 1 line
# ---------------------------------------------------------------------------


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
    c = dal_one_polynomial(d, x.param, y.param)
    if not np.any(c[1:, :]) and not np.any(c[:, 1:]):
        return ()  # Λδ does not change over the window (e.g. m_G at λ = 1)
    diagram = trace_all(_PlaneProblem(c), Window(x.lo, x.hi, y.lo, y.hi), ds_max=FOLD_DS_MAX)
    return tuple(Curve(np.asarray(b.x, float), np.asarray(b.p, float)) for b in diagram.branches if len(b.x) >= 2)


# ---------------------------------------------------------------------------
# the whole map
# ---------------------------------------------------------------------------


@dataclass(frozen=True)
class StabilityMap:
    """A two-parameter map of one design (SI units): verdict grid, fold curves, cusps, Λδ = 1."""

    design: Design
    x: Axis
    y: Axis
    envelope: Envelope
    grid: VerdictGrid
    folds: FoldSet
    dal_one: tuple[Curve, ...]

    def as_dict(self) -> dict:
        env = self.envelope
        return {
            "x": self.x.as_dict(),
            "y": self.y.as_dict(),
            "envelope": {"omega_min": env.omega_min, "omega_max": env.omega_max,
                         "theta_min": env.theta_min, "theta_max": env.theta_max, "source": env.source},
            "omega": self.folds.omega,
            "grid": {"n": len(self.grid.x), "passed_fraction": self.grid.passed_fraction},
            "folds": [
                {"curve": i, "x": c.x.tolist(), "y": c.y.tolist(), "theta": c.theta.tolist()}
                for i, c in enumerate(self.folds.curves)
            ],
            "cusps": [{"type": c.type, "x": c.x, "y": c.y, "theta": c.theta} for c in self.folds.cusps],
            "dal_one": [{"x": c.x.tolist(), "y": c.y.tolist()} for c in self.dal_one],
        }


def stability_map(d: Design, x: Axis, y: Axis, envelope: Envelope, *, n: int = DEFAULT_GRID,
                  omega: float | None = None) -> StabilityMap:
    """The map of design ``d`` over axes x, y (module doc).

    ``omega`` is the shaft speed of the fold curves when neither axis is ω (default: the
    envelope's omega_max); ``n`` the grid points per axis.
    """
    check_axes(d, x, y)
    if not (isinstance(n, int) and 2 <= n <= MAX_GRID):
        raise MapError(f"--grid must be an integer from 2 to {MAX_GRID}; got {n}")
    has_omega = "omega" in (x.param, y.param)
    if has_omega and omega is not None:
        raise MapError("--fold-speed sets the speed of a map without an omega axis; this map has one")
    if not has_omega:
        omega = envelope.omega_max if omega is None else omega
        if not (omega > 0.0 and math.isfinite(omega)):
            raise MapError(f"--fold-speed must be positive (there are no folds at rest); got {omega}")
    return StabilityMap(
        design=d,
        x=x,
        y=y,
        envelope=envelope,
        grid=verdict_grid(d, x, y, envelope, n),
        folds=fold_curves(d, x, y, omega),
        dal_one=dal_one_curves(d, x, y),
    )
