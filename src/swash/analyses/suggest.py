"""`check --suggest`: the smallest spring, the nearest λ and the nearest θ̄ that pass an envelope.

Each suggestion is located on the pass/fail boundary by repeated subdivision of the
bracket between a failing and a passing value (to about 1e-10 of the bracket).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..model import Coefficients, Design
from ..model.parameters import THETA_BAR_SWEEP
from .check import CheckResult, check, passes
from .envelope import Envelope

SUGGEST_SUBDIVISIONS = 32
SUGGEST_ROUNDS = 7
"""Boundary refinement: each round splits the bracket into 32 (32⁷ ≈ 3e10)."""


@dataclass(frozen=True)
class Suggestion:
    """A changed design that passes the envelope: ``field`` set to ``value``."""

    field: str
    value: float
    design: Design
    result: CheckResult


def _passes(designs: list[Design], env: Envelope) -> np.ndarray:
    return passes(Coefficients.of(designs), env)


def _refine(make, env: Envelope, fail_at: float, pass_at: float) -> float:
    """The boundary between a failing and a passing value, to ~1e-10 of the bracket: returns a passing value."""
    for _ in range(SUGGEST_ROUNDS):
        xs = np.linspace(fail_at, pass_at, SUGGEST_SUBDIVISIONS + 1)
        ok = _passes([make(x) for x in xs], env)
        first = int(np.argmax(ok))  # ok[-1] is the passing end
        fail_at, pass_at = xs[max(first - 1, 0)], xs[first]
        if first == 0:
            break
    return float(pass_at)


def _nearest_passing(make, env: Envelope, current: float, grid: np.ndarray) -> float | None:
    ok = _passes([make(x) for x in grid], env)
    if not ok.any():
        return None
    cands = []
    idx = np.flatnonzero(ok)
    for i in idx:
        # boundary between grid[i] (passing) and its failing neighbour towards the current value
        j = i - 1 if grid[i] > current else i + 1
        if 0 <= j < len(grid) and not ok[j]:
            cands.append(_refine(make, env, grid[j], grid[i]))
        elif (grid[i] - current) * (grid[j if 0 <= j < len(grid) else i] - current) <= 0:
            cands.append(float(grid[i]))
    if not cands:
        return None
    return min(cands, key=lambda x: abs(x - current))


def suggest(design: Design, env: Envelope) -> dict[str, Suggestion | None]:
    """For a failing design: the smallest spring k, the nearest λ and the nearest θ̄ that pass."""
    out: dict[str, Suggestion | None] = {}

    def done(field: str, value: float | None, make) -> None:
        if value is None:
            out[field] = None
            return
        d = make(value)
        out[field] = Suggestion(field, value, d, check([d], env)[0])

    k_make = lambda k: design.with_values(k=float(k))  # noqa: E731
    ks = design.k * np.geomspace(1.0, 1e4, 80)
    ok = _passes([k_make(k) for k in ks], env)
    if ok.any():
        i = int(np.argmax(ok))
        done("k", _refine(k_make, env, ks[i - 1], ks[i]) if i > 0 else float(ks[0]), k_make)
    else:
        done("k", None, k_make)

    lam_make = lambda lam: design.with_values(**{"lambda": float(lam)})  # noqa: E731
    done("lambda", _nearest_passing(lam_make, env, design.lam, design.lam * np.geomspace(0.25, 4.0, 241)), lam_make)

    tb_make = lambda tb: design.with_values(theta_bar=float(tb))  # noqa: E731
    grid = np.linspace(-THETA_BAR_SWEEP, THETA_BAR_SWEEP, 357)
    done("theta_bar", _nearest_passing(tb_make, env, design.theta_bar, grid), tb_make)
    return out
