"""Periodic orbits, Floquet multipliers and their continuation against independent values.

References: scipy's Mathieu characteristic values and a Hill (Fourier) eigenproblem for
the damped Mathieu equation, closed forms for the forced linear oscillator, solve_ivp at
rtol 1e-13 split at the kinks of the forcing, and long solve_ivp runs for the Duffing fold.
"""

import itertools
import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import brentq
from scipy.special import mathieu_a, mathieu_b

from swash.numerics.periodic import PeriodicProblem, periodic_orbit, trace_orbits
from swash.numerics.variational import integrate_variational

# -- problems ----------------------------------------------------------------------


def mathieu(a, q, c=0.0):
    """x'' + c x' + (a - 2 q cos 2t) x = 0, period pi."""

    def stiffness(t):
        return a - 2 * q * math.cos(2 * t)

    return PeriodicProblem(lambda t, y: (y[1], -c * y[1] - stiffness(t) * y[0]),
                           lambda t, y: ((0.0, 1.0), (-stiffness(t), -c)), math.pi)


def oscillator(c, k, F, w, F0=0.0):
    """x'' + c x' + k x = F0 + F cos(w t)."""
    return PeriodicProblem(lambda t, y: (y[1], F0 + F * math.cos(w * t) - c * y[1] - k * y[0]),
                           lambda t, y: ((0.0, 1.0), (-k, -c)), 2 * math.pi / w)


def kinked_force(t):
    """|sin(t - 0.4)| + max(0, cos 2t)/2: period pi, kinks at 0.4, pi/4 and 3pi/4."""
    return abs(math.sin(t - 0.4)) + 0.5 * max(0.0, math.cos(2 * t))


KINKS = [0.4, math.pi / 4, 3 * math.pi / 4]


def kinked(mu=0.3, beta=0.3, breakpoints=KINKS, F=1.0):
    """x'' + mu (1 + x^2) x' + x + beta x^3 = F kinked_force(t): tr J = -mu (1 + x^2)."""

    def fun(t, y):
        x, v = y
        return (v, F * kinked_force(t) - mu * (1 + x * x) * v - x - beta * x**3)

    def jac(t, y):
        x, v = y
        return ((0.0, 1.0), (-2 * mu * x * v - 1 - 3 * beta * x * x, -mu * (1 + x * x)))

    return PeriodicProblem(fun, jac, math.pi, breakpoints)


DUFFING = {"c": 0.1, "beta": 0.2, "F": 0.3}


def duffing(w, c=DUFFING["c"], beta=DUFFING["beta"], F=DUFFING["F"]):
    """x'' + c x' + x + beta x^3 = F cos(w t)."""

    def fun(t, y):
        return (y[1], F * math.cos(w * t) - c * y[1] - y[0] - beta * y[0] ** 3)

    return PeriodicProblem(fun, lambda t, y: ((0.0, 1.0), (-1.0 - 3 * beta * y[0] ** 2, -c)),
                           2 * math.pi / w)


def hill_pd_boundaries(q, c, modes=30):
    """Values of a where x'' + c x' + (a - 2q cos 2t) x = 0 has a multiplier -1.

    Such a solution is pi-antiperiodic, x = sum over odd k of c_k e^{ikt}, so
    (k^2 - i c k) c_k + q (c_{k-2} + c_{k+2}) = a c_k: a is a real eigenvalue of a
    Hill matrix. Substituting x = e^{-ct/2} y turns k into k - ic/2 and a into
    a - c^2/4: the exact relation to the undamped equation, in Fourier space.
    """
    k = np.arange(-2 * modes - 1, 2 * modes + 2, 2)
    H = np.diag(k**2 - 1j * c * k) + q * (np.eye(len(k), k=1) + np.eye(len(k), k=-1))
    ev = np.linalg.eigvals(H)
    return np.sort(ev[np.abs(ev.imag) < 1e-9].real)[:2]


@pytest.mark.parametrize("problem", [kinked(), duffing(1.3), mathieu(1.2, 0.3, 0.1)],
                         ids=["kinked", "duffing", "mathieu"])
def test_jacobians_of_the_test_problems(problem):
    """The references integrate the same J: check it against central differences."""
    rng = np.random.default_rng(3)
    for t, y in zip(rng.uniform(0, problem.period, 5), rng.normal(size=(5, 2))):
        h = 1e-6
        fd = [(np.array(problem.fun(t, y + h * e)) - np.array(problem.fun(t, y - h * e))) / (2 * h)
              for e in np.eye(2)]
        assert np.array(problem.jac(t, y)) == pytest.approx(np.array(fd).T, rel=0, abs=1e-8)


# -- damped Mathieu equation ---------------------------------------------------------


@pytest.mark.parametrize("q", [0.1, 0.3, 1.0])
def test_hill_reference_reproduces_scipy_characteristic_values(q):
    assert hill_pd_boundaries(q, 0.0) == pytest.approx([mathieu_b(1, q), mathieu_a(1, q)],
                                                       rel=0, abs=1e-12)


BOUNDARIES = [("a0", mathieu_a, 0, 1), ("b1", mathieu_b, 1, -1), ("a1", mathieu_a, 1, -1),
              ("b2", mathieu_b, 2, 1), ("a2", mathieu_a, 2, 1)]


@pytest.mark.parametrize("q", [0.3, 1.0])
@pytest.mark.parametrize("name, char, order, sign", BOUNDARIES, ids=[b[0] for b in BOUNDARIES])
def test_multipliers_on_the_tongue_boundaries(name, char, order, sign, q):
    """On a' = a - c^2/4 = char(q) the undamped multipliers are sign (double).

    So the damped ones are sign e^(-c pi/2), double.
    """
    c = 0.2
    orbit = periodic_orbit(mathieu(char(order, q) + c * c / 4, q, c), [0.0, 0.0])
    mu, expected = orbit.multipliers, sign * math.exp(-c * math.pi / 2)
    assert orbit.converged
    # the pair through its characteristic polynomial: smooth in M, so to the integration accuracy
    assert np.sum(mu).real / 2 == pytest.approx(expected, rel=0, abs=1e-10), f"trace at {name}({q})"
    assert np.prod(mu).real == pytest.approx(expected**2, rel=0, abs=1e-12), f"det at {name}({q})"
    # each multiplier: a Jordan block splits by the square root of the error in M
    assert np.max(np.abs(mu - expected)) < 1e-5, f"{name}({q}): {mu}"


@pytest.mark.parametrize("a, q", [(0.6, 0.3), (1.0, 0.3), (2.0, 1.0), (4.0, 0.4)])
def test_damping_scales_the_multipliers_by_exp_minus_c_pi_over_2(a, q):
    """x = e^{-ct/2} y: the damped multipliers are e^{-c pi/2} times those at a - c^2/4, c = 0."""
    c = 0.3
    damped = periodic_orbit(mathieu(a, q, c), [0.0, 0.0]).multipliers
    undamped = periodic_orbit(mathieu(a - c * c / 4, q), [0.0, 0.0]).multipliers
    expected = math.exp(-c * math.pi / 2) * undamped
    assert np.sort_complex(damped) == pytest.approx(np.sort_complex(expected), rel=0, abs=1e-10)


def test_continuation_in_a_locates_both_period_doublings_of_the_first_tongue():
    q, c = 0.3, 0.1
    branch = trace_orbits(lambda a: mathieu(a, q, c), (0.5, 1.6), [0.0, 0.0])
    assert branch.status == 0, branch.message
    found = [s for s in branch.special_points if s.type == "period_doubling"]
    assert [s.param for s in found] == pytest.approx(hill_pd_boundaries(q, c), rel=0, abs=1e-8)
    assert len(branch.special_points) == 2
    for s in found:
        assert np.min(np.abs(s.spectrum + 1)) < 1e-9
    inside = (branch.param > found[0].param) & (branch.param < found[1].param)
    assert not np.any(branch.stable[inside]) and np.all(branch.stable[~inside])


def test_continuation_in_q_locates_the_period_doubling():
    a, c = 1.1, 0.15

    def upper_boundary(q):  # q at which the tongue's upper edge passes through a
        return hill_pd_boundaries(q, c)[1] - a

    expected = brentq(upper_boundary, 0.16, 0.3, xtol=1e-15)
    branch = trace_orbits(lambda q: mathieu(a, q, c), (0.1, 0.6), [0.0, 0.0])
    assert [(s.type, s.param) for s in branch.special_points] == [
        ("period_doubling", pytest.approx(expected, rel=0, abs=1e-8))]


@pytest.mark.parametrize("q", [0.05, 0.1, 0.2])
@pytest.mark.parametrize("sign", [1, -1], ids=["a1", "b1"])
def test_tongue_boundaries_follow_the_perturbation_series(q, sign):
    """a = 1 ± q - q^2/8 ∓ q^3/64 - q^4/1536 ± 11 q^5/36864 + 49 q^6/589824 (undamped)."""
    c = 0.2
    series4 = 1 + sign * q - q**2 / 8 - sign * q**3 / 64 - q**4 / 1536
    q5, q6 = sign * 11 * q**5 / 36864, 49 * q**6 / 589824

    def excess(a_undamped):  # trace of M, damped, against its value on a boundary
        mu = periodic_orbit(mathieu(a_undamped + c * c / 4, q, c), [0.0, 0.0]).multipliers
        return np.sum(mu).real + 2 * math.exp(-c * math.pi / 2)

    inside = 1 + sign * q / 2  # the tongue lies between its edges
    boundary = brentq(excess, inside, inside + sign * q, xtol=1e-14)
    # the truncation error is the first omitted term, to within the second one
    assert abs(boundary - series4 - q5) <= 2 * q6 + 1e-11


# -- forced linear oscillator -------------------------------------------------------


@pytest.mark.parametrize("c, k, F, w", [(0.3, 2.0, 0.7, 1.3), (0.05, 1.0, 1.0, 0.9),
                                        (1.0, 4.0, 2.0, 3.0)])
def test_forced_linear_oscillator_closed_form(c, k, F, w):
    F0 = 0.2
    orbit = periodic_orbit(oscillator(c, k, F, w, F0), [0.0, 0.0])
    T = 2 * math.pi / w
    Z = F / (k - w * w + 1j * c * w)  # x = F0/k + Re(Z e^{iwt})
    assert orbit.converged, orbit.message
    assert orbit.y0 == pytest.approx([F0 / k + Z.real, -w * Z.imag], rel=0, abs=5e-12 * abs(Z))
    mu = np.sort_complex(np.exp(np.roots([1.0, c, k]) * T))
    assert np.sort_complex(orbit.multipliers) == pytest.approx(mu, rel=0, abs=1e-10)
    assert orbit.stable
    assert np.linalg.det(orbit.monodromy) == pytest.approx(math.exp(-c * T), rel=0, abs=1e-12)
    assert orbit.trace_integral == pytest.approx(-c * T, rel=1e-13, abs=0)
    assert orbit.mean[0] == pytest.approx(F0 / k, rel=1e-12, abs=0)
    assert abs(orbit.mean[1]) < 1e-12 * abs(w * Z)
    t = np.linspace(-T, 2 * T, 301)  # periodic beyond [0, T)
    x = F0 / k + (Z * np.exp(1j * w * t)).real
    assert orbit.sol(t)[0] == pytest.approx(x, rel=0, abs=1e-10)
    t_min, x_min, t_max, x_max = orbit.extrema(0)
    assert (x_min, x_max) == pytest.approx((F0 / k - abs(Z), F0 / k + abs(Z)), rel=0,
                                           abs=1e-11 * max(1.0, abs(Z)))
    assert t_max == pytest.approx((-np.angle(Z) / w) % T, rel=0, abs=1e-9)
    assert t_min == pytest.approx((t_max + T / 2) % T, rel=0, abs=1e-9)


# -- Liouville and breakpoints on a nonlinear system with kinks ----------------------


def reference_period(problem, y0, rtol=1e-13):
    """solve_ivp DOP853 piece by piece between the kinks: y, Phi, int tr J, int y, dense pieces."""

    def rhs(t, z):
        f, J = problem.fun(t, z[:2]), np.array(problem.jac(t, z[:2]))
        return np.concatenate([f, (J @ z[2:6].reshape(2, 2)).ravel(), [np.trace(J)], z[:2]])

    edges = [0.0, *problem.breakpoints, problem.period]
    z, pieces = np.concatenate([y0, np.eye(2).ravel(), np.zeros(3)]), []
    for lo, hi in itertools.pairwise(edges):
        r = solve_ivp(rhs, (lo, hi), z, method="DOP853", rtol=rtol, atol=1e-15, dense_output=True)
        z = r.y[:, -1]
        pieces.append(r.sol)
    return z, edges, pieces


def test_liouville_and_trace_integral_on_a_nonlinear_orbit():
    orbit = periodic_orbit(kinked(), [0.0, 0.0])
    assert orbit.converged, orbit.message
    liouville = math.exp(orbit.trace_integral)
    assert np.linalg.det(orbit.monodromy) == pytest.approx(liouville, rel=1e-10, abs=0)
    z, _, _ = reference_period(kinked(), orbit.y0)
    assert z[:2] == pytest.approx(orbit.y0, rel=0, abs=1e-11)  # periodic for solve_ivp too
    assert orbit.mean == pytest.approx(z[7:9] / math.pi, rel=1e-11, abs=1e-13)
    # M and int tr J are those of the last integrated start, within 1e-9 of y0
    assert np.all(np.abs(orbit.flow.y0 - orbit.y0) < 1e-9 * (1 + np.abs(orbit.y0)))
    z, _, _ = reference_period(kinked(), orbit.flow.y0)
    assert orbit.monodromy.ravel() == pytest.approx(z[2:6], rel=0, abs=1e-11)
    # tr J = -mu (1 + x^2) varies along the orbit
    assert orbit.trace_integral == pytest.approx(z[6], rel=1e-11, abs=0)
    assert orbit.stable == bool(np.all(np.abs(np.linalg.eigvals(z[2:6].reshape(2, 2))) < 1))


def test_branch_orbits_carry_the_monodromy_of_their_own_start():
    """Each point's M, mean and dense output come from a start within 1e3 tol of its y0."""
    branch = trace_orbits(lambda F: kinked(F=F), (0.0, 3.0), [0.0, 0.0], dp_max=0.2)
    assert branch.status == 0, branch.message
    for o in branch.orbits:
        assert np.all(np.abs(o.flow.y0 - o.y0) <= 1e-9 * (1 + np.abs(o.y0)))


@pytest.mark.parametrize("rtol", [1e-6, 1e-8, 1e-10, 1e-12])
def test_breakpoints_keep_the_error_at_the_tolerance(rtol):
    y0 = [0.3, -0.2]
    z, edges, pieces = reference_period(kinked(), y0)
    t = np.linspace(0.0, math.pi, 1001)[1:-1]
    piece = np.searchsorted(edges, t) - 1
    y_ref = np.array([pieces[i](s)[:2] for i, s in zip(piece, t)]).T

    def run(breakpoints):
        p = kinked(breakpoints=breakpoints)
        return integrate_variational(p.fun, p.jac, (0.0, math.pi), y0, breakpoints=breakpoints,
                                     rtol=rtol, atol=rtol)

    flow, blind = run(KINKS), run(())
    assert set(KINKS) <= set(flow.t)  # steps end exactly on the kinks
    errors = {"end": np.max(np.abs(flow.y - z[:2])),
              "monodromy": np.max(np.abs(flow.monodromy.ravel() - z[2:6])),
              "trace integral": abs(flow.trace_integral - z[6]),
              "integral of y": np.max(np.abs(flow.y_integral - z[7:9])),
              "dense output": np.max(np.abs(flow.sol(t) - y_ref))}
    for what, err in errors.items():  # in units of the tolerance: flat in rtol
        assert err < 5 * rtol, f"{what}: error {err / rtol:.3g} rtol"
    # stepping blindly across the kinks costs more and is less accurate
    assert blind.nfev > 2 * flow.nfev
    assert np.max(np.abs(blind.y - z[:2])) > 2 * np.max(np.abs(flow.y - z[:2]))


# -- failures are reported -------------------------------------------------------------


def test_too_few_iterations_is_not_converged():
    orbit = periodic_orbit(kinked(), [0.0, 0.0], maxiter=2)
    assert not orbit.converged
    assert "no convergence in 2 Newton iterations" in orbit.message
    assert orbit.iterations == 2


def test_resonance_has_no_isolated_orbit():
    orbit = periodic_orbit(oscillator(0.0, 1.0, 1.0, 1.0), [0.0, 0.0])  # M = I
    assert not orbit.converged
    assert "singular" in orbit.message


def test_no_orbit_near_the_guess():
    """y' = 1 + y^2 + cos(2 pi t) / 2 grows through every period: there is no periodic orbit."""
    problem = PeriodicProblem(lambda t, y: (1 + y[0] ** 2 + 0.5 * math.cos(2 * math.pi * t),),
                              lambda t, y: ((2 * y[0],),), 1.0)
    orbit = periodic_orbit(problem, [0.0])
    assert not orbit.converged
    assert orbit.message
    branch = trace_orbits(lambda p: problem, (0.0, 1.0), [0.0])
    assert branch.status == -1 and "no periodic orbit" in branch.message


def test_blow_up_is_an_integration_failure():
    problem = PeriodicProblem(lambda t, y: (1 + y[0] ** 2,), lambda t, y: ((2 * y[0],),), 2.0)
    orbit = periodic_orbit(problem, [0.0])  # tan t: infinite at t = pi / 2
    assert not orbit.converged
    assert "integration failed" in orbit.message


def test_bad_input_raises():
    with pytest.raises(ValueError, match="period"):
        PeriodicProblem(lambda t, y: y, lambda t, y: y, -1.0)
    with pytest.raises(ValueError, match="breakpoints"):
        PeriodicProblem(lambda t, y: y, lambda t, y: y, 1.0, [1.5])
    with pytest.raises(ValueError, match="p_span"):
        trace_orbits(lambda p: kinked(), (1.0, 1.0), [0.0, 0.0])


# -- folds and tori -------------------------------------------------------------------------


def harmonic_balance_state(w, c=DUFFING["c"], beta=DUFFING["beta"], F=DUFFING["F"]):
    """Largest harmonic-balance response x = A cos(w t - phi) of the Duffing oscillator."""
    u = np.roots([9 / 16 * beta**2, 1.5 * beta * (1 - w * w), (1 - w * w) ** 2 + (c * w) ** 2,
                  -F * F])  # for A^2
    A = math.sqrt(max(r.real for r in u if abs(r.imag) < 1e-12))
    phi = math.atan2(c * w, 1 - w * w + 0.75 * beta * A * A)
    return [A * math.cos(phi), A * w * math.sin(phi)]


def settled_amplitude(w, y0, periods=200):
    """max |x| over the last period of a long solve_ivp run."""
    c, beta, F = DUFFING["c"], DUFFING["beta"], DUFFING["F"]
    T = 2 * math.pi / w
    r = solve_ivp(lambda t, y: [y[1], F * math.cos(w * t) - c * y[1] - y[0] - beta * y[0] ** 3],
                  (0.0, periods * T), y0, method="DOP853", rtol=1e-8, atol=1e-10, dense_output=True)
    return np.max(np.abs(r.sol(np.linspace((periods - 1) * T, periods * T, 100))[0]))


@pytest.mark.slow
def test_duffing_resonance_ends_at_a_fold_where_the_response_jumps():
    branch = trace_orbits(duffing, (1.2, 2.0), harmonic_balance_state(1.2))
    assert branch.status == 1 and "fold" in branch.message
    (fold,) = branch.special_points
    assert fold.type == "fold"
    assert np.min(np.abs(fold.spectrum - 1)) < 1e-8
    assert branch.param[-1] < fold.param and np.all(branch.stable)
    # brute force: bistable just below the fold, one small response just above it
    w_below, w_above = fold.param * (1 - 0.005), fold.param * (1 + 0.005)
    large, rest = fold.y, [0.0, 0.0]
    assert settled_amplitude(w_below, large) > 2.0  # the resonant orbit persists
    assert settled_amplitude(w_below, rest) < 0.5  # beside the small one
    assert settled_amplitude(w_above, large) < 0.5  # gone: the response has jumped down


def test_fold_point_is_a_periodic_orbit_with_a_multiplier_at_one():
    """Checked with solve_ivp: y(T) = y0 and det(M - I) = 0 at the located (y0, w).

    p is stationary along the branch at a fold, so an error e along the branch
    moves p by O(e^2) only: these two residuals pin the fold parameter down.
    """
    fold = trace_orbits(duffing, (1.2, 2.0), harmonic_balance_state(1.2)).special_points[0]
    z, _, _ = reference_period(duffing(fold.param), fold.y)
    assert z[:2] == pytest.approx(fold.y, rel=0, abs=1e-10)
    assert abs(np.linalg.det(z[2:6].reshape(2, 2) - np.eye(2))) < 1e-9


def test_neimark_sacker_where_the_damping_changes_sign():
    """Forced linear oscillator: |mu| = exp(-c T / 2) crosses 1 as a complex pair at c = 0."""
    branch = trace_orbits(lambda c: oscillator(c, 2.0, 0.5, 1.3), (0.1, -0.1), [0.0, 0.0])
    assert branch.status == 0, branch.message
    (ns,) = branch.special_points
    assert ns.type == "neimark_sacker"
    assert ns.param == pytest.approx(0.0, rel=0, abs=1e-12)
    assert np.abs(ns.spectrum) == pytest.approx([1.0, 1.0], rel=0, abs=1e-12)
    off = np.abs(branch.param) > 1e-12  # the sum of the steps passes c = 0 within roundoff
    assert np.all(branch.stable[off] == (branch.param[off] > 0))


# -- kinks that move with the state: switch functions --------------------------------------


BILINEAR = {"c": 0.2, "k2": 3.0, "a": 0.4, "F": 1.2, "w": 1.1}


def bilinear(switched=True, c=BILINEAR["c"], k2=BILINEAR["k2"], a=BILINEAR["a"], F=BILINEAR["F"],
             w=BILINEAR["w"]):
    """x'' + c x' + x + k2 max(0, x - a) = F cos(w t): a spring that stiffens at x = a (f has a
    kink there and J a jump, where the orbit happens to be: a switch g = x - a)."""

    def fun(t, y):
        x, v = y
        return v, F * math.cos(w * t) - c * v - x - k2 * max(0.0, x - a)

    def jac(t, y):
        return (0.0, 1.0), (-1.0 - (k2 if y[0] > a else 0.0), -c)

    return PeriodicProblem(fun, jac, 2 * math.pi / w, switches=(lambda t, y: (y[0] - a,)) if switched else None)


def reference_switched(y0, t_end, c=BILINEAR["c"], k2=BILINEAR["k2"], a=BILINEAR["a"], F=BILINEAR["F"],
                       w=BILINEAR["w"], rtol=1e-13):
    """solve_ivp DOP853 of y and Phi on one branch of the spring at a time, switched at the crossings
    of x = a (terminal events): y(t_end), Phi(t_end) and the crossing times."""

    def rhs(t, z, stiff):
        k = 1.0 + (k2 if stiff else 0.0)
        J = np.array([[0.0, 1.0], [-k, -c]])
        force = F * math.cos(w * t) - c * z[1] - z[0] - (k2 * (z[0] - a) if stiff else 0.0)
        return np.concatenate([[z[1], force], (J @ z[2:6].reshape(2, 2)).ravel()])

    def up(t, z, stiff):
        return z[0] - a

    def down(t, z, stiff):
        return z[0] - a

    up.terminal = down.terminal = True
    up.direction, down.direction = 1.0, -1.0  # the crossing the current branch ends with
    t, z, stiff, crossings = 0.0, np.concatenate([y0, np.eye(2).ravel()]), y0[0] > a, []
    while t < t_end:
        r = solve_ivp(rhs, (t, t_end), z, method="DOP853", rtol=rtol, atol=1e-15, events=down if stiff else up,
                      args=(stiff,))
        t, z = r.t[-1], r.y[:, -1]
        if r.status == 1:
            crossings.append(t)
            stiff = not stiff
    return z, crossings


@pytest.mark.parametrize("rtol", [1e-6, 1e-9, 1e-12])
def test_switches_place_steps_on_kinks_that_move_with_the_state(rtol):
    problem = bilinear()
    y0 = [0.9, 0.0]
    T = 2 * problem.period
    z, crossings = reference_switched(y0, T)
    assert len(crossings) == 4  # it leaves the stiff side, and enters and leaves it twice more
    flow = integrate_variational(problem.fun, problem.jac, (0.0, T), y0, rtol=rtol, atol=rtol,
                                 switches=problem.switches)
    blind = integrate_variational(problem.fun, problem.jac, (0.0, T), y0, rtol=rtol, atol=rtol)
    for t_c in crossings:  # a step ends just short of each crossing
        assert np.min(np.abs(flow.t - t_c)) < 1e-9 * T + 10 * rtol * T
    assert np.max(np.abs(flow.y - z[:2])) < 20 * rtol
    assert np.max(np.abs(flow.monodromy.ravel() - z[2:6])) < 20 * rtol * (1 + np.max(np.abs(z[2:6])))
    # stepping blindly across the jumps of J is less accurate at the same tolerance
    assert np.max(np.abs(blind.y - z[:2])) + np.max(np.abs(blind.monodromy.ravel() - z[2:6])) > \
        2 * (np.max(np.abs(flow.y - z[:2])) + np.max(np.abs(flow.monodromy.ravel() - z[2:6])))


def test_orbit_with_switches_is_that_of_the_blind_integration():
    """Same orbit and multipliers: the switches change how, not what."""
    fast, slow = periodic_orbit(bilinear(), [0.9, 0.0]), periodic_orbit(bilinear(False), [0.9, 0.0])
    assert fast.converged and slow.converged
    assert fast.y0 == pytest.approx(slow.y0, rel=0, abs=1e-11)
    assert np.sort_complex(fast.multipliers) == pytest.approx(np.sort_complex(slow.multipliers), rel=0, abs=1e-9)
    assert np.linalg.det(fast.monodromy) == pytest.approx(math.exp(fast.trace_integral), rel=1e-12)
    z, _ = reference_switched(fast.y0, fast.period)
    assert z[:2] == pytest.approx(fast.y0, rel=0, abs=1e-10)
