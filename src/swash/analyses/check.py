"""The operating-envelope check, vectorised over designs (closed form of ω² along a branch).

Along an equilibrium curve of eq. 10/11 the speed has a closed form: with the centrifugal
term G(θ) of :func:`swash.model.centrifugal_G` and the load N(θ) = M − k (θ − θ̄),

    ω²(θ) = N(θ) / G(θ)                                   (docs/model.md#equilibria)

The operating branch starts at rest at θs, where N(θs) = 0 (θs = θ̄ + M/k), and is followed
in θ in the direction in which ω² grows, up to the first of: a fold (dω²/dθ = 0, where
f_θ = −G dω²/dθ vanishes: the plate jumps), a pole (G = 0, ω → ∞) or the end of the
model's range. Before that event ω² grows monotonically, the branch is stable
(f_θ > 0) and θ moves monotonically, so the envelope test reduces to a few root
solves, done for many designs at once. When G(θs) = 0 the branch is θ ≡ θs (as θ = 0
for θ̄ = 0, M = 0), stable while f_θ = ω² G'(θs) + k > 0: it loses stability at a
branch point. This criterion is the project's own (docs/model.md#envelope-check).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..model import Coefficients, Design
from ..model.units import RPM
from .envelope import Envelope
from .operating_branch import OperatingBranch, return_speeds
from .results import Source

CHUNK = 2048
"""Designs per vectorised block (keeps the work arrays near a few MB)."""



@dataclass(frozen=True)
class CheckResult:
    """The verdict of one design over one envelope (SI units; None where it does not apply).

    ``fail_speed`` is the first speed at which the design fails and ``reason`` why; the
    operating branch ends at ``critical_speed`` (``critical_type`` "fold", or "branch_point"
    where θ ≡ θs loses stability), at any speed; ``margin`` = critical_speed − omega_max;
    ``return_speed`` is where a run back down returns to it, ``min_stiffness`` the least
    f_θ(θ*) along the operating branch inside the envelope.
    """

    passed: bool
    reason: str | None
    fail_speed: float | None
    fail_theta: float | None
    theta_at_min: float | None
    theta_at_max: float | None
    critical_type: str | None
    critical_speed: float | None
    critical_theta: float | None
    margin: float | None
    min_stiffness: float | None
    return_speed: float | None
    band_at_min: tuple[float, float] | None = None
    """With dry friction: [θ_lo, θ_hi] where the plate can rest at omega_min (the band |f| ≤ M_s about
    the operating branch), and at omega_max; None without friction (or where an edge has no angle)."""
    band_at_max: tuple[float, float] | None = None
    band_edge: int | None = None
    """Which edge of the friction band failed the check (−1: f = −M_s, +1: f = +M_s), None otherwise."""

    def as_dict(self) -> dict:
        out = dict(self.__dict__)
        for key in ("band_at_min", "band_at_max"):
            out[key] = None if out[key] is None else list(out[key])
        return out


@dataclass(frozen=True)
class CheckReport:
    """One design's check over its envelope, with the suggestions of ``--suggest`` if asked."""

    envelope: Envelope
    result: CheckResult
    suggestions: dict | None = None
    source: Source = field(default_factory=Source)

    @property
    def passed(self) -> bool:
        return self.result.passed

    def as_dict(self) -> dict:
        out = self.source.as_dict() | {"envelope": self.envelope.as_dict()} | self.result.as_dict()
        if self.suggestions is not None:
            out["suggestions"] = self.suggestions
        return out


def _failures(b: OperatingBranch, env: Envelope, t_min: np.ndarray):
    """The first failure of each design: reason, speed and angle (the earliest candidate wins)."""
    n, ts, trivial, d = len(b.C), b.ts, b.trivial, b.d
    edge = np.where(d > 0, env.theta_max, env.theta_min)  # the window edge θ moves towards
    with np.errstate(invalid="ignore"):
        edge_w = np.sqrt(b.w2(edge))
    reaches_edge = ((edge - ts) * d >= 0) & ((b.reach_t - edge) * d > 0)
    edge_w = np.where(reaches_edge, edge_w, np.inf)
    dgs = b.G(ts, 1)  # trivial branch θ ≡ θs: loses stability where ω² G'(θs) + k = 0
    with np.errstate(invalid="ignore", divide="ignore"):
        bp_w = np.where(trivial & (dgs < 0), np.sqrt(-b.C.k / dgs), np.inf)

    def inside(t):
        return (t >= env.theta_min) & (t <= env.theta_max)

    cand_w = np.stack([
        np.where(trivial, np.inf, np.where(b.has_fold & (b.fold_w <= env.omega_max), b.fold_w, np.inf)),
        np.where(trivial & (bp_w <= env.omega_max), bp_w, np.inf),
        np.where(trivial, np.where(inside(ts), np.inf, env.omega_min), np.where(edge_w <= env.omega_max, edge_w, np.inf)),
    ])
    cand_t = np.stack([b.fold_t, ts, np.where(trivial, ts, edge)])
    start_out = np.where(trivial, ~inside(ts), ~np.isnan(t_min) & ~inside(np.where(np.isnan(t_min), ts, t_min)))
    first = np.argmin(cand_w, axis=0)
    w_first = cand_w[first, np.arange(n)]
    failed = np.isfinite(w_first) | start_out
    names = np.array(["fold", "loses_stability", "leaves_window"], dtype=object)
    reason = np.where(start_out, "outside_window", np.where(failed, names[first], None))
    fail_w = np.where(start_out, env.omega_min, np.where(failed, np.maximum(w_first, env.omega_min), np.nan))
    fail_t = np.where(start_out, np.where(trivial, ts, t_min), np.where(failed, cand_t[first, np.arange(n)], np.nan))
    no_rest = np.isnan(ts)
    reason, failed = np.where(no_rest, "no_rest", reason), failed | no_rest
    fail_w, fail_t = np.where(no_rest, env.omega_min, fail_w), np.where(no_rest, np.nan, fail_t)
    start_out = start_out & ~no_rest
    return reason, fail_w, fail_t, failed, start_out, bp_w, dgs


def _least_stiffness(b: OperatingBranch, env: Envelope, t_min, t_max, failed, start_out, fail_w, reason, dgs):
    """The smallest f_θ on the operating branch from omega_min up to the failure (or omega_max):
    at the grid points of the monotone part and at both ends."""
    k = b.C.k
    w_top = np.where(failed & ~start_out, np.minimum(fail_w, env.omega_max), env.omega_max)
    t_top = np.where(failed & ~start_out, b.theta_at(w_top), t_max)
    j_end = np.minimum(np.minimum(b.jf, b.jp), b.grid - 1)
    w2 = b.w2_grid
    on_way = (np.arange(b.grid)[None, :] <= j_end[:, None]) & (w2 >= env.omega_min**2) & (w2 <= w_top[:, None] ** 2)
    grid_stiff = np.where(on_way, w2 * b.G1_grid + k[:, None], np.inf)
    ends = [b.stiffness(env.omega_min, t_min), b.stiffness(w_top, t_top)]
    least = np.nanmin(np.stack([grid_stiff.min(axis=1), *[np.where(np.isnan(e), np.inf, e) for e in ends]]), axis=0)
    trivial_least = np.minimum(env.omega_min**2 * dgs, np.minimum(w_top, env.omega_max) ** 2 * dgs) + k
    least = np.where(b.trivial, trivial_least, least)
    least = np.where((reason == "fold") | (reason == "loses_stability"), 0.0, least)
    return np.where(np.isfinite(least) & ~start_out, least, np.nan)


NONE = np.array(None, dtype=object)
"""None as numpy's ``where`` takes it (its stubs want arrays): the label of a design without one."""


def _check_block(C: Coefficients, env: Envelope) -> dict[str, np.ndarray]:
    b = OperatingBranch(C)
    ts, trivial = b.ts, b.trivial
    t_min, t_max = b.theta_at(env.omega_min), b.theta_at(env.omega_max)
    reason, fail_w, fail_t, failed, start_out, bp_w, dgs = _failures(b, env, t_min)
    folded = b.has_fold & (b.fold_w <= env.omega_max)
    return {
        "passed": ~failed,
        "reason": reason,
        "fail_speed": fail_w,
        "fail_theta": fail_t,
        "theta_at_min": np.where(trivial, ts, t_min),
        "theta_at_max": np.where(trivial, np.where(bp_w > env.omega_max, ts, np.nan), t_max),
        "critical_type": np.where(trivial, np.where(np.isfinite(bp_w), "branch_point", NONE),
                                  np.where(b.has_fold, "fold", NONE)),
        "critical_speed": np.where(trivial, np.where(np.isfinite(bp_w), bp_w, np.nan), b.fold_w),
        "critical_theta": np.where(trivial, np.where(np.isfinite(bp_w), ts, np.nan), b.fold_t),
        "margin": np.where(trivial, bp_w, b.fold_w) - env.omega_max,
        "min_stiffness": _least_stiffness(b, env, t_min, t_max, failed, start_out, fail_w, reason, dgs),
        "return_speed": return_speeds(b, folded),
    }


SMOOTH_FIELDS = ("passed", "reason", "fail_speed", "fail_theta", "theta_at_min", "theta_at_max", "critical_type",
                 "critical_speed", "critical_theta", "margin", "min_stiffness", "return_speed")
"""The fields of :class:`CheckResult` that every design has (the friction band's come after them)."""


def _smooth_arrays(C: Coefficients, env: Envelope) -> dict[str, np.ndarray]:
    out: dict[str, list] = {key: [] for key in SMOOTH_FIELDS}
    for start in range(0, len(C), CHUNK):
        part = _check_block(C.take(slice(start, start + CHUNK)), env)
        for key in out:
            out[key].append(part[key])
    return {key: np.concatenate(v) for key, v in out.items()}


def check_arrays(C: Coefficients, env: Envelope) -> dict[str, np.ndarray]:
    """The envelope check for every design in C (see module doc); arrays of results.

    With dry friction the plate rests anywhere in the band |f| ≤ M_s about the operating branch: the
    band's edges are the operating branches of the designs with the moment M ∓ M_s (f = ±M_s), checked
    the same way. A design passes when its branch and both edges pass (the whole band inside the
    window); the band at omega_min and omega_max is [θ_lo, θ_hi] of the edges; the hysteresis widens
    to the earliest fold (``critical_speed``) and the lowest return of the three
    (docs/model.md#dry-friction)."""
    res = _smooth_arrays(C, env)
    nan = np.full(len(C), np.nan)
    res |= {"band_at_min_lo": nan, "band_at_min_hi": nan, "band_at_max_lo": nan, "band_at_max_hi": nan,
            "band_edge": np.zeros(len(C), dtype=int)}
    if C.Ms is None:
        return res
    rubbing = C.Ms > 0.0
    lo, hi = (_smooth_arrays(C.band_edge(sign), env) for sign in (-1, 1))
    for key in ("min", "max"):
        a, b = lo[f"theta_at_{key}"], hi[f"theta_at_{key}"]
        with np.errstate(invalid="ignore"):
            res[f"band_at_{key}_lo"] = np.where(rubbing, np.minimum(a, b), np.nan)
            res[f"band_at_{key}_hi"] = np.where(rubbing, np.maximum(a, b), np.nan)
    # the first failure of the three (the smooth branch on ties): the design fails where its band first does
    fails = np.stack([np.where(r["passed"], np.inf, np.nan_to_num(r["fail_speed"], nan=np.inf)) for r in (res, lo, hi)])
    pick = np.where(rubbing, np.argmin(fails, axis=0), 0)
    for key in ("reason", "fail_speed", "fail_theta"):
        res[key] = np.choose(pick, [res[key], lo[key], hi[key]])
    res["passed"] = res["passed"] & (~rubbing | (lo["passed"] & hi["passed"]))
    res["band_edge"] = np.choose(pick, [0, -1, 1])
    crit = np.stack([np.nan_to_num(r["critical_speed"], nan=np.inf) for r in (res, lo, hi)])
    pick = np.argmin(crit, axis=0)
    for key in ("critical_type", "critical_speed", "critical_theta", "margin"):
        choice = np.choose(pick, [res[key], lo[key], hi[key]])
        res[key] = np.where(rubbing, choice, res[key])
    res["return_speed"] = np.where(rubbing, np.fmin(np.fmin(res["return_speed"], lo["return_speed"]),
                                                    hi["return_speed"]), res["return_speed"])
    return res


def passes(C: Coefficients, env: Envelope) -> np.ndarray:
    """Whether each design passes (the verdict alone)."""
    return check_arrays(C, env)["passed"].astype(bool)


def check(designs: list[Design], env: Envelope) -> list[CheckResult]:
    """The envelope check of each design (vectorised; see :func:`check_arrays`). Needs k > 0 (callers check)."""
    res = check_arrays(Coefficients.of(designs), env)
    columns = []
    for key in SMOOTH_FIELDS:
        values = res[key].tolist()  # Python bools, strings (or None) and floats
        if key not in ("passed", "reason", "critical_type"):
            values = [v if math.isfinite(v) else None for v in values]
        columns.append(values)
    out = []
    for i, row in enumerate(zip(*columns)):
        bands = [_band(res[f"band_at_{key}_lo"][i], res[f"band_at_{key}_hi"][i]) for key in ("min", "max")]
        out.append(CheckResult(**dict(zip(SMOOTH_FIELDS, row)), band_at_min=bands[0], band_at_max=bands[1],
                               band_edge=int(res["band_edge"][i]) or None))
    return out


def _band(a: float, b: float) -> tuple[float, float] | None:
    return (float(a), float(b)) if math.isfinite(a) and math.isfinite(b) else None


def margin_words(doc: dict) -> str | None:
    """What a failing check's margin is measured from, in words: from ω_max to the end of the operating
    branch, not from the first failure (None when it passes, has no margin or fails where the branch ends)."""
    if doc["passed"] or doc["margin"] is None or doc["fail_speed"] == doc["critical_speed"]:
        return None
    end = f"{doc['critical_type'].replace('_', ' ')} at {doc['critical_speed'] / RPM:.6g} rpm"
    return (f"the margin {doc['margin'] / RPM:+.6g} rpm is measured from the top speed ω_max = "
            f"{doc['envelope']['omega_max'] / RPM:.6g} rpm to where the operating branch ends ({end}), not from the "
            f"first failure, where the check fails: {failure_words(doc)}")


def failure_words(doc: dict) -> str:
    """Why a check fails, in words and people's units, from its document (``as_dict()``)."""
    if doc["reason"] == "no_rest":
        return "no rest angle: the gas and the spring hold the plate at no angle of 0-89.9° at rest"
    at = f"{doc['fail_speed'] / RPM:.6g} rpm"
    angle = f"θ = {math.degrees(doc['fail_theta']):.4g}°"
    critical = doc["critical_speed"]
    if doc["critical_type"] == "fold" and critical is not None and critical < doc["envelope"]["omega_min"]:
        return (f"no operating equilibrium at {at}: the branch folded at {critical / RPM:.6g} rpm "
                f"(θ = {math.degrees(doc['critical_theta']):.4g}°), below the envelope")
    edge = (f" on the friction band's {'lower' if doc.get('band_edge') == -1 else 'upper'} edge (f = "
            f"{'-' if doc.get('band_edge') == -1 else '+'}M_s)") if doc.get("band_edge") else ""
    return {
        "fold": f"fold at {at} ({angle}){edge}: the plate jumps",
        "loses_stability": f"loses stability at {at} (branch point at {angle}){edge}",
        "leaves_window": f"leaves the window at {at} ({angle}){edge}",
    }.get(doc["reason"], f"outside the window at {at} ({angle}){edge}")
