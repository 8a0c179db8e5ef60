"""The system protocol: a toy 3-state system (a plate plus a first-order lag on its load) through every
numerics entry point — the batch integrator (DOP853 and RODAS), the continuation of steady states with
its folds and Hopf points, shooting with the variational flow, and linear models — without any of the
analyses. Oracles: solve_ivp, closed forms of the toy's steady states and folds, the Routh-Hurwitz
criterion of its cubic, and the exact periodic response of its linear case.

The toy, with load ℓ lagging a feedback g (θ_ref − θ) with time constant τ:

    J θ'' = −c θ' − k (θ − θ̄) − a sin θ cos θ + b sin θ + ℓ + F cos(Ω t)
    τ ℓ'  = g (θ_ref − θ) − ℓ

Steady states (F = 0): θ' = 0, ℓ = g (θ_ref − θ) and θ_ref = θ + N(θ)/g, N = k (θ − θ̄) + a sin θ cos θ − b sin θ:
explicit in θ. Folds in θ_ref where 1 + N'(θ)/g = 0. Linearised: (J s² + c s + K)(τ s + 1) + g = 0,
K = N'(θ*), stable iff every coefficient is positive and (J + cτ)(c + Kτ) > Jτ(K + g): a Hopf point where
that inequality becomes an equality.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from swash.numerics.integrate import integrate_batch
from swash.numerics.linear import linearize, modes
from swash.numerics.periodic import PeriodicProblem, periodic_orbit
from swash.numerics.steady import steady_state, trace_steady
from swash.numerics.system import System


@dataclass(frozen=True)
class Toy:
    """The toy system (module doc); ``theta_ref`` may be one value per row."""

    J: float = 1e-3
    c: float = 0.02
    k: float = 0.5
    theta_bar: float = 0.3
    a: float = 0.0
    b: float = 0.0
    tau: float = 0.5
    gain: float = 1.0
    theta_ref: float | np.ndarray = 0.4
    F: float = 0.0
    Omega: float = 10.0

    states = ("theta", "theta_dot", "load")
    inputs = ("theta_ref", "gain")
    mechanical = (0, 1)

    @property
    def autonomous(self) -> bool:
        return self.F == 0.0

    def with_inputs(self, **values) -> Toy:
        return replace(self, **values)

    def _ref(self, idx):
        return np.asarray(self.theta_ref, dtype=float)[idx] if np.ndim(self.theta_ref) else float(self.theta_ref)

    def N(self, th):
        return self.k * (th - self.theta_bar) + self.a * np.sin(th) * np.cos(th) - self.b * np.sin(th)

    def N1(self, th):
        return self.k + self.a * np.cos(2 * th) - self.b * np.cos(th)

    def rhs(self, t, y, idx):
        th, v, load = y[:, 0], y[:, 1], y[:, 2]
        acc = (-self.c * v - self.N(th) + load + self.F * np.cos(self.Omega * t)) / self.J
        return np.stack([v, acc, (self.gain * (self._ref(idx) - th) - load) / self.tau], axis=1)

    def jac(self, t, y, idx):
        th = y[:, 0]
        J = np.zeros((len(y), 3, 3))
        J[:, 0, 1] = 1.0
        J[:, 1, 0] = -self.N1(th) / self.J
        J[:, 1, 1] = -self.c / self.J
        J[:, 1, 2] = 1.0 / self.J
        J[:, 2, 0] = -self.gain / self.tau
        J[:, 2, 2] = -1.0 / self.tau
        return J

    def dfdt(self, t, y, idx):
        out = np.zeros_like(y)
        out[:, 1] = -self.F * self.Omega * np.sin(self.Omega * t) / self.J
        return out

    def dfdu(self, t, y, idx):
        out = np.zeros((len(y), 3, 2))
        out[:, 2, 0] = self.gain / self.tau
        out[:, 2, 1] = (self._ref(idx) - y[:, 0]) / self.tau
        return out

    def scipy_rhs(self, row=0):
        return lambda t, y: self.rhs(np.array([t]), np.asarray(y)[None], np.array([row]))[0]


SCALE = np.array([1.0, 10.0, 1.0])


def test_the_toy_is_a_system():
    assert isinstance(Toy(), System)


# -- the batch integrator ----------------------------------------------------------------------------

@pytest.mark.slow
@pytest.mark.parametrize("method", ["dop853", "rodas"])
def test_a_batch_of_toys_against_solve_ivp(method):
    toy = Toy(a=0.3, b=0.2, F=0.02, theta_ref=np.array([0.2, 0.4, 0.6]))
    y0 = np.array([[0.1, 0.0, 0.0], [0.5, 1.0, 0.1], [0.3, -0.5, -0.2]])
    t = np.linspace(0.0, 2.0, 11)
    res = integrate_batch(toy, (0.0, 2.0), y0, t, rtol=1e-10, atol=1e-12, method=method)
    assert res.success
    for row in range(3):
        ref = solve_ivp(toy.scipy_rhs(row), (0.0, 2.0), y0[row], method="DOP853", t_eval=t, rtol=1e-13, atol=1e-15)
        # the global error of both methods at rtol 1e-10 over ~100 steps stays below 1e-8 of the states' size
        np.testing.assert_allclose(res.y[row], ref.y, rtol=0, atol=1e-8)


# -- continuation of steady states ---------------------------------------------------------------------

def test_an_s_curve_traced_through_both_folds():
    """In θ_ref the steady θ is an S-curve (a soft spring): every point on the closed form, both folds
    where 1 + N'(θ)/g = 0 (brentq), stability by Routh-Hurwitz."""
    toy = Toy(k=0.05, theta_bar=0.0, a=0.0, b=0.6, gain=0.3, tau=0.05, c=0.05)
    lo, hi = -3.0, 3.0
    branch = trace_steady(toy, "theta_ref", [-2.4, 0.0, 0.3], (-1.5, 1.5), scale=SCALE, box=(
        np.array([lo, -np.inf, -np.inf]), np.array([hi, np.inf, np.inf])), tol=1e-12)
    assert branch.status == 0, branch.message
    th, ref = branch.y[:, 0], branch.param
    assert ref[0] == -1.5 and ref[-1] == 1.5
    np.testing.assert_allclose(ref, th + toy.N(th) / toy.gain, rtol=0, atol=1e-11)
    np.testing.assert_allclose(branch.y[:, 2], toy.gain * (ref - th), rtol=0, atol=1e-11)
    np.testing.assert_allclose(branch.y[:, 1], 0.0, atol=1e-12)

    def turning(x):
        return 1.0 + toy.N1(x) / toy.gain

    grid = np.linspace(lo, hi, 2001)
    signs = np.flatnonzero(np.diff(np.sign(turning(grid))))
    folds = [brentq(turning, grid[i], grid[i + 1], xtol=1e-15) for i in signs]
    found = [s for s in branch.special_points if s.type == "fold"]
    assert len(folds) == 2 and len(found) == 2
    for exact, sp in zip(sorted(folds), sorted(found, key=lambda s: s.y[0])):
        assert sp.y[0] == pytest.approx(exact, abs=1e-9)
        assert sp.param == pytest.approx(exact + toy.N(exact) / toy.gain, rel=1e-12)
    K = toy.N1(th)
    routh = (K + toy.gain > 0) & ((toy.J + toy.c * toy.tau) * (toy.c + K * toy.tau) > toy.J * toy.tau * (K + toy.gain))
    margin = np.abs(turning(th)) > 1e-6  # away from the folds
    assert np.array_equal(branch.stable[margin], routh[margin])


def test_a_hopf_point_in_the_gain_against_routh_hurwitz():
    """A linear spring: K = k, and the Hopf gain is g_H = (J + cτ)(c + kτ)/(Jτ) − k exactly."""
    toy = Toy()
    exact = (toy.J + toy.c * toy.tau) * (toy.c + toy.k * toy.tau) / (toy.J * toy.tau) - toy.k
    start = steady_state(toy.with_inputs(gain=0.1), [0.3, 0.0, 0.0], scale=SCALE)
    assert start.converged and start.stable
    branch = trace_steady(toy, "gain", start.y, (0.1, 3 * exact), scale=SCALE)
    assert branch.status == 0, branch.message
    (hopf,) = [s for s in branch.special_points if s.type == "hopf"]
    assert hopf.param == pytest.approx(exact, rel=1e-9)
    pair = hopf.spectrum[np.argsort(np.abs(hopf.spectrum.real))[:2]]
    assert np.all(np.abs(pair.real) < 1e-9 * np.abs(pair.imag))
    assert branch.stable[0] and not branch.stable[-1]


# -- shooting ---------------------------------------------------------------------------------------------

def test_the_periodic_response_of_the_linear_toy():
    """F cos Ωt on the linear toy: the orbit is the frequency response, its multipliers exp(λ T)."""
    toy = Toy(F=0.01, Omega=20.0)
    T = 2 * math.pi / toy.Omega
    orbit = periodic_orbit(PeriodicProblem.of(toy, T), [0.3, 0.0, 0.0], scale=SCALE)
    assert orbit.converged, orbit.message
    lin = linearize(toy.with_inputs(), [0.0, 0.0, 0.0])  # A does not depend on the state
    steady = (toy.k * toy.theta_bar + toy.gain * toy.theta_ref) / (toy.k + toy.gain)
    forcing = np.array([0.0, toy.F / toy.J, 0.0])
    x = np.linalg.solve(1j * toy.Omega * np.eye(3) - lin.A, forcing)  # the response to e^{iΩt}
    t = np.linspace(0.0, T, 7)
    expected = np.array([steady, 0.0, toy.gain * (toy.theta_ref - steady)])[:, None] + np.real(
        x[:, None] * np.exp(1j * toy.Omega * t))
    np.testing.assert_allclose(orbit.sol(t), expected, rtol=0, atol=1e-10)
    mu = np.sort_complex(np.exp(np.linalg.eigvals(lin.A) * T))
    np.testing.assert_allclose(np.sort_complex(orbit.multipliers), mu, rtol=0, atol=1e-10)


# -- linear models ----------------------------------------------------------------------------------------

def test_the_linear_model_against_central_differences():
    toy = Toy(a=0.3, b=0.2)
    y = np.array([0.35, 0.2, 0.05])
    lin = linearize(toy, y)
    f = toy.scipy_rhs()
    h = 1e-6
    A = np.column_stack([(f(0, y + h * e) - f(0, y - h * e)) / (2 * h) for e in np.eye(3)])
    np.testing.assert_allclose(lin.A, A, rtol=1e-8, atol=1e-6)
    B = np.column_stack([(toy.with_inputs(**{u: getattr(toy, u) + h}).scipy_rhs()(0, y)
                          - toy.with_inputs(**{u: getattr(toy, u) - h}).scipy_rhs()(0, y)) / (2 * h)
                         for u in toy.inputs])
    np.testing.assert_allclose(lin.B, B, rtol=1e-8, atol=1e-8)
    assert lin.states == toy.states and lin.inputs == toy.inputs and lin.outputs == toy.states
    slowest = modes(lin.A)[0]
    assert slowest.eigenvalue == max(np.linalg.eigvals(lin.A), key=lambda v: v.real)
    assert slowest.damping_ratio == pytest.approx(-slowest.eigenvalue.real / abs(slowest.eigenvalue), rel=1e-15)


# -- dry friction on a system with more states than its mechanical pair ------------------------------

@dataclass(frozen=True)
class RubbingToy(Toy):
    """The toy with dry friction on θ: its inertia J for the friction term; while the plate sticks, the load
    ℓ goes on lagging."""

    def inertia(self, t, y, idx):
        return np.full(len(y), self.J), np.zeros(len(y))


def _held_oracle(toy: Toy, Ms: float, Mk: float, y0, t_end: float):
    """Stick intervals of the toy by solve_ivp with events, mode by mode, written independently: sliding with
    sign s (θ'' gets −s M_k/J, until θ' = 0), stuck (θ' = 0, θ held, ℓ integrated, until |N| = M_s, with
    N = −N(θ) + ℓ + F cos Ωt the moment at rest)."""
    t, y = 0.0, np.array(y0, dtype=float)
    s = math.copysign(1.0, y[1]) if y[1] else 0.0
    holds = []

    def net(tt, th, load):
        return -toy.N(th) + load + toy.F * np.cos(toy.Omega * tt)

    def lag(tt, th, load):
        return (toy.gain * (toy.theta_ref - th) - load) / toy.tau

    while t < t_end:
        if s == 0.0:
            th = y[0]
            if abs(net(t, th, y[2])) > Ms:
                s = math.copysign(1.0, net(t, th, y[2]))
                continue

            def loose(tt, z):
                return abs(net(tt, th, z[0])) - Ms

            loose.terminal, loose.direction = True, 1
            sol = solve_ivp(lambda tt, z: [lag(tt, th, z[0])], (t, t_end), [y[2]], method="DOP853", rtol=1e-13,
                            atol=1e-15, events=loose)
            t1 = sol.t_events[0][0] if sol.status == 1 else t_end
            load = sol.y_events[0][0][0] if sol.status == 1 else sol.y[0, -1]
            holds.append((t, t1, th))
            t, y = t1, np.array([th, 0.0, load])
            s = math.copysign(1.0, net(t, th, load)) if sol.status == 1 else 0.0
            if sol.status != 1:
                break
            continue

        def rhs(tt, z, s=s):
            return [z[1], (-toy.c * z[1] + net(tt, z[0], z[2]) - s * Mk) / toy.J, lag(tt, z[0], z[2])]

        def turn(tt, z, s=s):
            return z[1] if tt > t else s

        turn.terminal, turn.direction = True, -s
        sol = solve_ivp(rhs, (t, t_end), y, method="DOP853", rtol=1e-13, atol=1e-15, events=turn)
        if sol.status != 1:
            break
        t, y = sol.t_events[0][0], np.array(sol.y_events[0][0])
        y[1] = 0.0
        N = net(t, y[0], y[2])
        s = 0.0 if abs(N) <= Ms else math.copysign(1.0, N)
    return holds


@pytest.mark.slow
@pytest.mark.parametrize("method", ["dop853", "rodas"])
def test_a_held_plate_lets_its_load_go_on(method):
    """The plate sticks while ℓ lags on, and breaks loose where |N| reaches M_s: the holds of the batch
    integrator (both steppers) against the mode-by-mode solve_ivp above. A hold's end is an event located on
    the dense output at rtol 1e-10, so both ends agree to 1e-7 s (the load's rate times the error of ℓ)."""
    toy = RubbingToy(F=0.3, Omega=6.0, theta_ref=0.5)
    Ms, Mk, t_end = 0.12, 0.08, 2.5
    y0 = [0.35, 0.0, 0.0]
    expected = _held_oracle(toy, Ms, Mk, y0, t_end)
    assert len(expected) >= 3  # sticks, slips, sticks again: the case this test is about
    from swash.numerics.friction import Friction

    run = integrate_batch(toy, (0.0, t_end), np.array([y0]), np.linspace(0.0, t_end, 401), rtol=1e-10,
                          atol=1e-12, method=method, friction=Friction(Ms, Mk))
    got = [(a, b, q) for _, a, b, q in run.holds]
    assert len(got) == len(expected)
    for (a, b, q), (a0, b0, q0) in zip(got, expected):
        assert a == pytest.approx(a0, abs=1e-7) and b == pytest.approx(b0, abs=1e-7)
        assert q == pytest.approx(q0, abs=1e-8)
    # the load moved while the plate was held: the run's samples inside the first hold
    a, b, q = got[0]
    inside = (run.t > a + 1e-3) & (run.t < b - 1e-3)
    assert np.ptp(run.y[0, 0, inside]) == 0.0 and np.ptp(run.y[0, 2, inside]) > 1e-3
