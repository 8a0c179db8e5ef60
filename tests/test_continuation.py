"""Tests of swash.numerics.continuation on textbook plane curves f(x, p) = 0."""

import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from swash.numerics.continuation import (
    Branch,
    Diagram,
    SpecialPoint,
    Window,
    branch_tangents,
    locate_branch_point,
    locate_fold,
    scan_seeds,
    trace_all,
    trace_branch,
)


class Problem:
    """ScalarProblem from six callables (x, p) -> value."""

    def __init__(self, f, f_x, f_p, f_xx, f_xp, f_pp):
        self.f, self.f_x, self.f_p = f, f_x, f_p
        self.f_xx, self.f_xp, self.f_pp = f_xx, f_xp, f_pp


def fold_problem():                       # x^2 + p
    return Problem(lambda x, p: x * x + p, lambda x, p: 2 * x, lambda x, p: 1.0 + 0 * x,
                   lambda x, p: 2.0 + 0 * x, lambda x, p: 0 * x, lambda x, p: 0 * x)


def pitchfork(eps=0.0, P=1.0, X=1.0):     # (p/P)(x/X) - (x/X)^3 + eps
    return Problem(
        lambda x, p: (p / P) * (x / X) - (x / X) ** 3 + eps,
        lambda x, p: ((p / P) - 3 * (x / X) ** 2) / X,
        lambda x, p: (x / X) / P + 0 * p,
        lambda x, p: -6 * x / X ** 3 + 0 * p,
        lambda x, p: 1.0 / (P * X) + 0 * x * p,
        lambda x, p: 0 * x * p,
    )


def transcritical():                      # p x - x^2
    return Problem(lambda x, p: p * x - x * x, lambda x, p: p - 2 * x, lambda x, p: x + 0 * p,
                   lambda x, p: -2.0 + 0 * x, lambda x, p: 1.0 + 0 * x, lambda x, p: 0 * x)


def circle(cx=0.0, r=1.0):                # (x - cx)^2 + p^2 - r^2
    return Problem(lambda x, p: (x - cx) ** 2 + p * p - r * r, lambda x, p: 2 * (x - cx) + 0 * p,
                   lambda x, p: 2 * p + 0 * x, lambda x, p: 2.0 + 0 * x, lambda x, p: 0 * x,
                   lambda x, p: 2.0 + 0 * x)


def sin_times_circle():                   # sin(x) * ((x - 1.5)^2 + p^2 - 1)
    def c(x, p):
        return (x - 1.5) ** 2 + p * p - 1.0
    return Problem(
        lambda x, p: np.sin(x) * c(x, p),
        lambda x, p: np.cos(x) * c(x, p) + np.sin(x) * 2 * (x - 1.5),
        lambda x, p: np.sin(x) * 2 * p,
        lambda x, p: -np.sin(x) * c(x, p) + 4 * np.cos(x) * (x - 1.5) + 2 * np.sin(x),
        lambda x, p: np.cos(x) * 2 * p,
        lambda x, p: 2 * np.sin(x),
    )


def lemniscate():                         # (x^2 + p^2)^2 - (x^2 - p^2)
    return Problem(
        lambda x, p: (x * x + p * p) ** 2 - (x * x - p * p),
        lambda x, p: 4 * x * (x * x + p * p) - 2 * x,
        lambda x, p: 4 * p * (x * x + p * p) + 2 * p,
        lambda x, p: 12 * x * x + 4 * p * p - 2,
        lambda x, p: 8 * x * p,
        lambda x, p: 4 * x * x + 12 * p * p + 2,
    )


def egg_crate():                          # sin(3x) cos(2p): a grid of lines
    return Problem(
        lambda x, p: np.sin(3 * x) * np.cos(2 * p),
        lambda x, p: 3 * np.cos(3 * x) * np.cos(2 * p),
        lambda x, p: -2 * np.sin(3 * x) * np.sin(2 * p),
        lambda x, p: -9 * np.sin(3 * x) * np.cos(2 * p),
        lambda x, p: -6 * np.cos(3 * x) * np.sin(2 * p),
        lambda x, p: -4 * np.sin(3 * x) * np.cos(2 * p),
    )


EPS = 0.05
X_FOLD = -((EPS / 2) ** (1 / 3))
P_FOLD = 3 * (EPS / 2) ** (2 / 3)


def assert_on_curve(problem, diagram_or_branches, tol=1e-12):
    branches = getattr(diagram_or_branches, "branches", diagram_or_branches)
    for b in branches:
        assert b.param.ndim == 1 and b.y.shape == (len(b.param), 1) and len(b.param) >= 2
        assert np.all(np.abs(problem.f(b.y[:, 0], b.param)) < tol)


def assert_in_window(window, branches, tol=1e-9):
    for b in branches:
        assert np.all(b.y[:, 0] >= window.x_lo - tol * window.sx) and np.all(b.y[:, 0] <= window.x_hi + tol * window.sx)
        assert np.all(b.param >= window.p_lo - tol * window.sp) and np.all(b.param <= window.p_hi + tol * window.sp)


def on_edge(window, x, p):
    return x in (window.x_lo, window.x_hi) or p in (window.p_lo, window.p_hi)


def of_type(diagram, typ):
    return [s for s in diagram.special_points if s.type == typ]


def contains_point(branch, x, p, tol=1e-14):
    return bool(np.any((np.abs(branch.y[:, 0] - x) <= tol) & (np.abs(branch.param - p) <= tol)))


# ---------------------------------------------------------------------------
# fold


def test_fold_parabola():
    prob, w = fold_problem(), Window(-1.0, 1.0, -2.0, 1.0)
    d = trace_all(prob, w)
    assert isinstance(d, Diagram) and len(d.branches) == 1
    b = d.branches[0]
    assert_on_curve(prob, d)
    assert not of_type(d, "branch_point")
    (fold,) = of_type(d, "fold")
    assert isinstance(fold, SpecialPoint) and fold.branch == 0
    assert abs(fold.y[0]) < 1e-12 and abs(fold.param) < 1e-12
    assert contains_point(b, fold.y[0], fold.param)
    # curve order: x is monotonic along p = -x^2; both ends clipped onto x = -1, 1
    assert np.all(np.diff(b.y[:, 0]) > 0) or np.all(np.diff(b.y[:, 0]) < 0)
    assert sorted([b.y[0, 0], b.y[-1, 0]]) == [-1.0, 1.0]
    assert b.ends == ("edge", "edge") and not b.closed
    assert abs(b.param[0] + 1) < 1e-12 and abs(b.param[-1] + 1) < 1e-12


def test_trace_branch_from_a_point_finds_fold_and_both_ends():
    prob, w = fold_problem(), Window(-1.0, 1.0, -2.0, 1.0)
    b, sps = trace_branch(prob, 0.5, -0.2, w)       # start is corrected onto the curve
    assert isinstance(b, Branch)
    assert_on_curve(prob, [b])
    assert [s.type for s in sps] == ["fold"]
    assert abs(sps[0].y[0]) < 1e-12 and abs(sps[0].param) < 1e-12
    assert sorted([b.y[0, 0], b.y[-1, 0]]) == [-1.0, 1.0]
    # smooth: successive points closer than the default ds_max (normalised)
    step = np.hypot(np.diff(b.y[:, 0]) / w.sx, np.diff(b.param) / w.sp)
    assert step.max() <= 0.01 * math.sqrt(2) * 1.01
    assert 50 < len(b.y[:, 0]) < 500


def test_corner_exit_is_exact():
    prob, w = fold_problem(), Window(-1.0, 1.0, -1.0, 1.0)   # p = -x^2 meets the corners
    d = trace_all(prob, w)
    assert len(d.branches) == 1
    b = d.branches[0]
    assert_on_curve(prob, d)
    for i in (0, -1):
        assert abs(abs(b.y[:, 0][i]) - 1) < 1e-12 and abs(b.param[i] + 1) < 1e-12


# ---------------------------------------------------------------------------
# branch points


def classify_pitchfork(d):
    line, parabola = [], []
    for b in d.branches:
        if np.all(b.y[:, 0] == 0.0):
            line.append(b)
        elif np.allclose(b.param, b.y[:, 0] ** 2, atol=1e-12):
            parabola.append(b)
        else:
            raise AssertionError(f"unexpected branch {b}")
    return line, parabola


def test_pitchfork():
    prob, w = pitchfork(), Window(-1.5, 1.5, -1.0, 1.0)
    d = trace_all(prob, w)
    assert_on_curve(prob, d)
    line, parabola = classify_pitchfork(d)
    assert len(line) == 1 and len(parabola) == 1        # nothing traced twice
    assert line[0].param.min() == -1.0 and line[0].param.max() == 1.0
    par = parabola[0]
    assert abs(par.y[:, 0].min() + 1) < 1e-12 and abs(par.y[:, 0].max() - 1) < 1e-12
    assert par.ends == ("edge", "edge")
    (bp,) = d.special_points                            # listed once, no fold
    assert bp.type == "branch_point"
    assert abs(bp.y[0]) < 1e-12 and abs(bp.param) < 1e-12
    assert contains_point(line[0], bp.y[0], bp.param) and contains_point(par, bp.y[0], bp.param)
    # x = 0 has both stabilities (sign of f_x = p), the parabola both signs of x
    assert np.any(prob.f_x(line[0].y[:, 0], line[0].param) > 0) and np.any(prob.f_x(line[0].y[:, 0], line[0].param) < 0)
    assert np.any(par.y[:, 0] > 0.5) and np.any(par.y[:, 0] < -0.5)


@pytest.mark.parametrize("window", [Window(-1.5, 1.5, -1.0, 1.0), Window(-1.3, 1.7, -0.9, 1.0)])
def test_pitchfork_grid_with_and_without_the_branch_point(window):
    # first window: the scan grid hits (0, 0) and the whole line x = 0 exactly
    prob = pitchfork()
    d = trace_all(prob, window)
    assert_on_curve(prob, d)
    line, parabola = classify_pitchfork(d)
    assert len(line) == 1 and len(parabola) == 1
    assert [s.type for s in d.special_points] == ["branch_point"]


def test_trace_branch_starting_at_the_branch_point():
    prob, w = pitchfork(), Window(-1.5, 1.5, -1.0, 1.0)
    b, sps = trace_branch(prob, 0.0, 0.0, w)
    assert_on_curve(prob, [b])
    assert any(s.type == "branch_point" and abs(s.y[0]) < 1e-12 and abs(s.param) < 1e-12 for s in sps)
    assert len(b.y[:, 0]) > 20 and b.ends == ("edge", "edge")


def test_one_way_trace_with_tangent():
    prob, w = pitchfork(), Window(-1.5, 1.5, -1.0, 1.0)
    b, sps = trace_branch(prob, 0.0, -0.5, w, tangent=(0.0, 1.0))
    assert b.ends == ("start", "edge")
    assert b.param[0] == -0.5 and b.param[-1] == 1.0 and np.all(np.diff(b.param) > 0)
    assert np.all(b.y[:, 0] == 0.0)
    (bp,) = sps
    assert bp.type == "branch_point" and abs(bp.param) < 1e-12
    b2, _ = trace_branch(prob, 0.0, -0.5, w, tangent=(0.0, -1.0))
    assert b2.param[-1] == -1.0 and np.all(np.diff(b2.param) < 0)


@pytest.mark.parametrize("seed", [(0.0, -0.5), (0.0, 0.7), (-0.5, 0.25)])
def test_branch_switching_from_a_single_seed(seed):
    prob, w = pitchfork(), Window(-1.5, 1.5, -1.0, 1.0)
    d = trace_all(prob, w, seeds=[seed])
    assert_on_curve(prob, d)
    line, parabola = classify_pitchfork(d)
    assert len(line) == 1 and len(parabola) == 1
    assert line[0].param.min() == -1.0 and line[0].param.max() == 1.0
    assert abs(parabola[0].y[:, 0].min() + 1) < 1e-12 and abs(parabola[0].y[:, 0].max() - 1) < 1e-12
    assert [s.type for s in d.special_points] == ["branch_point"]


def test_transcritical():
    prob, w = transcritical(), Window(-1.0, 1.0, -1.5, 1.5)
    d = trace_all(prob, w)
    assert_on_curve(prob, d)
    assert len(d.branches) == 2
    (bp,) = d.special_points
    assert bp.type == "branch_point" and abs(bp.y[0]) < 1e-12 and abs(bp.param) < 1e-12
    zero = [b for b in d.branches if np.all(b.y[:, 0] == 0)]
    diag = [b for b in d.branches if np.allclose(b.y[:, 0], b.param, atol=1e-12)]
    assert len(zero) == 1 and len(diag) == 1
    assert sorted([zero[0].param[0], zero[0].param[-1]]) == [-1.5, 1.5]
    assert sorted([diag[0].y[:, 0][0], diag[0].y[:, 0][-1]]) == [-1.0, 1.0]


def test_branch_points_on_a_grid_of_lines_no_spurious_folds():
    # horizontal branches p = +-pi/4 (dp/ds = 0 to roundoff) must not give folds
    prob, w = egg_crate(), Window(-2.0, 2.0, -2.0, 2.0)
    d = trace_all(prob, w)
    assert_on_curve(prob, d, tol=1e-12)
    assert len(d.branches) == 5                 # x = 0, +-pi/3; p = +-pi/4
    assert not of_type(d, "fold")
    got = sorted((round(s.y[0], 9), round(s.param, 9)) for s in of_type(d, "branch_point"))
    want = sorted((round(x, 9), round(p, 9)) for x in (-math.pi / 3, 0.0, math.pi / 3)
                  for p in (-math.pi / 4, math.pi / 4))
    assert got == want
    for s in d.special_points:
        assert abs(s.y[0] - round(s.y[0] / (math.pi / 3)) * math.pi / 3) < 1e-12
        assert abs(abs(s.param) - math.pi / 4) < 1e-12


# ---------------------------------------------------------------------------
# imperfect pitchfork, isolas, window edges


def test_imperfect_pitchfork():
    prob, w = pitchfork(EPS), Window(-1.5, 1.5, -1.0, 1.0)
    d = trace_all(prob, w)
    assert_on_curve(prob, d)
    assert not of_type(d, "branch_point")
    (fold,) = of_type(d, "fold")
    assert abs(fold.param - P_FOLD) < 1e-12 * P_FOLD
    assert abs(fold.y[0] - X_FOLD) < 1e-12 * abs(X_FOLD)
    assert abs(prob.f(fold.y[0], fold.param)) < 1e-14 and abs(prob.f_x(fold.y[0], fold.param)) < 1e-13
    assert len(d.branches) == 2
    lower = [b for b in d.branches if np.all(b.y[:, 0] < 0)]
    assert len(lower) == 1                     # the disconnected branch ...
    b = lower[0]
    assert b.param.min() >= fold.param and b.param[0] == b.param[-1] == 1.0   # ... never reaches p_lo
    assert contains_point(b, fold.y[0], fold.param)


def test_imperfect_pitchfork_seed_at_p_lo_misses_disconnected_branch():
    prob, w = pitchfork(EPS), Window(-1.5, 1.5, -1.0, 1.0)
    d = trace_all(prob, w, seeds=[(0.05, -1.0)])
    assert len(d.branches) == 1 and not d.special_points
    assert np.all(d.branches[0].y[:, 0] > 0)


def test_isola():
    prob, w = circle(), Window(-2.0, 2.0, -2.0, 2.0)
    d = trace_all(prob, w)
    assert_on_curve(prob, d)
    (b,) = d.branches
    assert b.closed and b.ends == ("closed", "closed")
    assert b.y[:, 0][0] == b.y[:, 0][-1] and b.param[0] == b.param[-1]
    folds = sorted(of_type(d, "fold"), key=lambda s: s.param)
    assert len(folds) == 2 and not of_type(d, "branch_point")
    for s, p in zip(folds, (-1.0, 1.0)):
        assert abs(s.param - p) < 1e-12 and abs(s.y[0]) < 1e-12
        assert contains_point(b, s.y[0], s.param)
    # goes around once: total turning of the polyline is 2 pi
    ang = np.unwrap(np.arctan2(b.param - 0.0, b.y[:, 0] - 0.0))
    assert abs(abs(ang[-1] - ang[0]) - 2 * math.pi) < 1e-9


@pytest.mark.parametrize("window", [Window(-1.5, 1.4, -1.0, 1.1),    # seeds off the crossing
                                    Window(-1.5, 1.5, -1.0, 1.0)])   # a seed exactly on it
def test_figure_eight_through_a_branch_point(window):
    prob = lemniscate()
    d = trace_all(prob, window)
    assert_on_curve(prob, d)
    (b,) = d.branches
    assert b.closed
    (bp,) = of_type(d, "branch_point")
    assert abs(bp.y[0]) < 1e-12 and abs(bp.param) < 1e-12
    folds = of_type(d, "fold")
    assert len(folds) == 4
    for s in folds:
        assert abs(abs(s.y[0]) - math.sqrt(6) / 4) < 1e-12 and abs(abs(s.param) - math.sqrt(2) / 4) < 1e-12


def test_branches_on_the_window_edge():
    prob, w = sin_times_circle(), Window(-math.pi, math.pi, -2.0, 2.0)
    d = trace_all(prob, w)
    assert_on_curve(prob, d, tol=1e-14)
    assert_in_window(w, d.branches)
    lines = {}
    for b in d.branches:
        if np.all(b.y[:, 0] == b.y[:, 0][0]):
            lines[float(b.y[:, 0][0])] = b
    assert set(lines) == {-math.pi, 0.0, math.pi}
    for b in lines.values():
        assert sorted([b.param[0], b.param[-1]]) == [-2.0, 2.0] and b.ends == ("edge", "edge")
    isolas = [b for b in d.branches if b.closed]
    assert len(isolas) == 1 and len(d.branches) == 4
    folds = sorted(of_type(d, "fold"), key=lambda s: s.param)
    assert len(folds) == 2 and not of_type(d, "branch_point")
    for s, p in zip(folds, (-1.0, 1.0)):
        assert abs(s.y[0] - 1.5) < 1e-12 and abs(s.param - p) < 1e-12


# ---------------------------------------------------------------------------
# scaling


@pytest.mark.parametrize("P", [1e3, 1.0, 1e-3])
def test_scaled_parameter(P):
    prob, w = pitchfork(EPS, P=P), Window(-1.5, 1.5, -P, P)
    d = trace_all(prob, w)
    assert_on_curve(prob, d)
    (fold,) = d.special_points
    assert fold.type == "fold"
    assert abs(fold.param - P * P_FOLD) < 1e-12 * P * P_FOLD
    assert abs(fold.y[0] - X_FOLD) < 1e-12 * abs(X_FOLD)
    ref = trace_all(pitchfork(EPS), Window(-1.5, 1.5, -1.0, 1.0))
    # same curve in normalised coordinates -> same discretisation
    assert sorted(len(b.y[:, 0]) for b in d.branches) == sorted(len(b.y[:, 0]) for b in ref.branches)


@pytest.mark.parametrize("X", [1e3, 1e-3])
def test_scaled_state(X):
    prob, w = pitchfork(EPS, X=X), Window(-1.5 * X, 1.5 * X, -1.0, 1.0)
    d = trace_all(prob, w)
    assert_on_curve(prob, d)
    (fold,) = d.special_points
    assert abs(fold.param - P_FOLD) < 1e-12 * P_FOLD
    assert abs(fold.y[0] - X * X_FOLD) < 1e-12 * X * abs(X_FOLD)


@settings(max_examples=25, deadline=None)
@given(eps=st.floats(0.01, 0.3), logP=st.floats(-4, 4))
def test_imperfect_fold_closed_form_property(eps, logP):
    P = 10.0 ** logP
    prob = pitchfork(eps, P=P)
    w = Window(-1.5, 1.5, -P, P)
    d = trace_all(prob, w)
    assert_on_curve(prob, d)
    pf, xf = P * 3 * (eps / 2) ** (2 / 3), -((eps / 2) ** (1 / 3))
    (fold,) = d.special_points
    assert fold.type == "fold"
    assert abs(fold.param - pf) < 1e-12 * pf and abs(fold.y[0] - xf) < 1e-12 * abs(xf)


# ---------------------------------------------------------------------------
# building blocks


def test_locate_fold_and_branch_point():
    x, p = locate_fold(pitchfork(EPS), -0.25, 0.3)
    assert abs(x - X_FOLD) < 1e-12 * abs(X_FOLD) and abs(p - P_FOLD) < 1e-12 * P_FOLD
    x, p = locate_fold(fold_problem(), 0.1, -0.02)
    assert abs(x) < 1e-14 and abs(p) < 1e-14
    x, p = locate_branch_point(pitchfork(), 0.05, 0.03)
    assert abs(x) < 1e-14 and abs(p) < 1e-14
    x, p = locate_branch_point(egg_crate(), 1.0, 0.7)
    assert abs(x - math.pi / 3) < 1e-14 and abs(p - math.pi / 4) < 1e-14


def lines_of(tangents):
    """Tangents as sorted angles modulo pi."""
    return sorted(round(math.atan2(v, u) % math.pi, 12) % round(math.pi, 12) for u, v in tangents)


def test_branch_tangents():
    for u, v in branch_tangents(transcritical(), 0.0, 0.0):
        assert abs(math.hypot(u, v) - 1) < 1e-15
    assert lines_of(branch_tangents(transcritical(), 0.0, 0.0)) == lines_of([(1, 1), (0, 1)])
    assert lines_of(branch_tangents(pitchfork(), 0.0, 0.0)) == lines_of([(1, 0), (0, 1)])
    assert lines_of(branch_tangents(lemniscate(), 0.0, 0.0)) == lines_of([(1, 1), (1, -1)])
    assert branch_tangents(circle(r=0.0), 0.0, 0.0) == []       # isolated point


def test_scan_seeds():
    prob, w = pitchfork(EPS), Window(-1.5, 1.5, -1.0, 1.0)
    seeds = scan_seeds(prob, w, nx=21, np_=15)
    assert len(seeds) > 20
    xs, ps = np.array(seeds).T
    assert np.all(np.abs(prob.f(xs, ps)) < 1e-3)
    assert np.all((xs >= -1.5) & (xs <= 1.5) & (ps >= -1.0) & (ps <= 1.0))
    assert np.any(xs < 0) and np.any(xs > 0)        # both pieces are seeded
    # a branch f == 0 along a grid line has no sign changes, only exact zeros
    seeds = scan_seeds(pitchfork(), w, nx=21, np_=15)
    on_line = [s for s in seeds if s[0] == 0.0]
    assert len(on_line) >= 15
    # no roots -> no seeds
    assert scan_seeds(circle(r=0.5), Window(2.0, 3.0, 2.0, 3.0)) == []


def test_callback_reports_every_point():
    calls = []
    prob, w = transcritical(), Window(-1.0, 1.0, -1.5, 1.5)
    d = trace_all(prob, w, callback=lambda i, x, p: calls.append((i, x, p)))
    for i, b in enumerate(d.branches):
        mine = {(x, p) for j, x, p in calls if j == i}
        assert {(x, p) for x, p in zip(b.y[:, 0], b.param)} == mine
    assert {j for j, _, _ in calls} == set(range(len(d.branches)))


def test_max_steps_and_step_size():
    prob, w = fold_problem(), Window(-1.0, 1.0, -2.0, 1.0)
    b, _ = trace_branch(prob, 0.5, -0.25, w, max_steps=5)
    assert b.ends == ("max_steps", "max_steps") and len(b.y[:, 0]) == 11
    fine, _ = trace_branch(prob, 0.5, -0.25, w, ds_max=0.002)
    coarse, _ = trace_branch(prob, 0.5, -0.25, w, ds_max=0.05)
    assert len(fine.y[:, 0]) > 4 * len(coarse.y[:, 0])
    assert_on_curve(prob, [fine, coarse])


def test_start_at_saddle_off_the_curve_is_not_a_branch_point():
    from swash.numerics.continuation import ContinuationError
    prob, w = pitchfork(EPS), Window(-1.5, 1.5, -1.0, 1.0)
    with pytest.raises(ContinuationError):       # grad f = 0 at (0, 0) but f = EPS
        trace_branch(prob, 0.0, 0.0, w)
    d = trace_all(prob, w, seeds=[(0.0, 0.0), (0.05, -1.0)])
    assert len(d.branches) == 1 and not d.special_points


def test_start_outside_window_rejected():
    with pytest.raises(ValueError):
        trace_branch(fold_problem(), 3.0, -9.0, Window(-1.0, 1.0, -2.0, 1.0))
    with pytest.raises(ValueError):
        Window(1.0, 0.0, 0.0, 1.0)
