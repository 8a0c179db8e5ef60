"""A system with more states than its mechanical pair rests on a stop while its other states go on.

The toy: q'' = −w² (q − u) − c q', u' = a (u = u0 + a t exactly), a hi stop at q = 0. From rest on the stop
with u0 > 0 the plate is pressed into it (N = w² u > 0) until u reaches 0 at t* = u0/|a|, then leaves. Oracles:
the closed forms of u and t*, and solve_ivp from the release on. Then the crankcase loop on a stop of its
spec: θ held exactly while Pc follows its own equation at that θ (solve_ivp on the loop's Pc at fixed θ)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from swash import api
from swash.io.spec_files import load_spec
from swash.model.loop import LoopSystem
from swash.numerics.integrate import Stops, integrate_batch

from support import CONFIGS

W2, C, A, U0 = 40.0, 3.0, -0.2, 0.3
RELEASE = U0 / -A
T_END = 3.0


class Lagged:
    """The toy of the module doc (unit inertia)."""

    states = ("q", "q_dot", "u")
    autonomous = True

    def rhs(self, t, y, idx):
        return np.stack([y[:, 1], -W2 * (y[:, 0] - y[:, 2]) - C * y[:, 1], np.full(len(y), A)], axis=1)

    def jac(self, t, y, idx):
        J = np.zeros((len(y), 3, 3))
        J[:, 0, 1], J[:, 1, 0], J[:, 1, 1], J[:, 1, 2] = 1.0, -W2, -C, W2
        return J

    def inertia(self, t, y, idx):
        return np.ones(len(y)), np.zeros(len(y))


@pytest.mark.parametrize("method", ["dop853", "rodas"])
def test_the_plate_rests_on_the_stop_while_its_load_goes_on(method):
    """The rest from 0 to t* (located on the dense output: u is linear, so to a few ulps of the bracket), q and
    q' exactly 0 there, u = u0 + a t all along, and after the release the solve_ivp solution from (t*, 0, 0, 0)
    to the runs' tolerance."""
    rtol = 1e-10
    t_eval = np.linspace(0.0, T_END, 301)
    res = integrate_batch(Lagged(), (0.0, T_END), np.array([[0.0, 0.0, U0]]), t_eval, rtol=rtol, atol=1e-12,
                          stops=Stops(-np.inf, 0.0, 0.5), method=method)
    assert res.status[0] == 0
    ((row, start, end),) = res.sticking
    assert (row, start) == (0, 0.0) and end == pytest.approx(RELEASE, abs=1e-9)
    resting = t_eval < RELEASE
    assert np.all(res.y[0, 0, resting] == 0.0) and np.all(res.y[0, 1, resting] == 0.0)
    np.testing.assert_allclose(res.y[0, 2], U0 + A * t_eval, rtol=0, atol=1e-12)
    after = solve_ivp(lambda t, y: Lagged().rhs(t, y[None], None)[0], (RELEASE, T_END), [0.0, 0.0, 0.0],
                      method="DOP853", rtol=1e-13, atol=1e-15)
    np.testing.assert_allclose(res.y_final[0], after.y[:, -1], rtol=0, atol=1e-7)
    assert res.y_final[0, 0] < -0.1  # it left the stop and followed the load down


class Breaking(Lagged):
    """The toy whose load's rate is NaN from T_BREAK on: a run resting on the stop then fails there."""

    def rhs(self, t, y, idx):
        out = super().rhs(t, y, idx)
        out[np.asarray(t) >= T_BREAK, 2] = np.nan
        return out


T_BREAK = 0.5


@pytest.mark.parametrize("method", ["dop853", "rodas"])
def test_a_run_that_fails_while_resting_on_its_stop_logs_the_rest_up_to_where_it_stopped(method):
    res = integrate_batch(Breaking(), (0.0, T_END), np.array([[0.0, 0.0, U0]]), np.linspace(0.0, T_END, 31),
                          rtol=1e-10, atol=1e-12, stops=Stops(-np.inf, 0.0, 0.5), method=method)
    assert res.status[0] == -1 and "step size underflow" in res.message[0]
    assert res.t_final[0] == pytest.approx(T_BREAK, abs=1e-6)  # it stopped where the load broke (before t* = 1.5)
    assert res.sticking == [(0, 0.0, float(res.t_final[0]))]


def test_a_pair_alone_still_rests_frozen_and_a_system_without_stops_is_not_wrapped():
    """A row of the pair alone on the same stop is frozen (its probes find the release of a fixed u = u0:
    none); without stops the 3-state system runs as before."""
    class Pair:
        states = ("q", "q_dot")
        autonomous = True

        def rhs(self, t, y, idx):
            return np.stack([y[:, 1], -W2 * (y[:, 0] - U0) - C * y[:, 1]], axis=1)

    res = integrate_batch(Pair(), (0.0, 1.0), np.array([[0.0, 0.0]]), np.linspace(0.0, 1.0, 11),
                          stops=Stops(-np.inf, 0.0, 0.5))
    assert res.sticking == [(0, 0.0, 1.0)] and np.all(res.y[0, :2] == 0.0)
    free = integrate_batch(Lagged(), (0.0, 1.0), np.array([[0.0, 0.0, U0]]), np.linspace(0.0, 1.0, 11))
    assert free.sticking == [] and free.y_final[0, 0] > 0.0


def test_the_crankcase_loop_rests_on_a_stop_while_pc_goes_on(tmp_path):
    """compressor_loop.toml with a 10° upper stop below its 12.08° steady state at 6000 rpm: the run starts on
    the stop (its steady state kept inside, and said), θ stays at 10° exactly, and Pc(t) is the loop's own Pc
    equation integrated at θ = 10°, θ' = 0 by solve_ivp (Radau), to the run's tolerance."""
    spec_file = tmp_path / "loop_stops.toml"
    spec_file.write_text((CONFIGS / "compressor_loop.toml").read_text() + '\n[stops]\ntheta_max = "10 deg"\n')
    spec = load_spec(spec_file)
    (run,) = api.simulate(spec, omega="6000rpm", t_end=1.0, samples=201)
    stop = spec.stop_limits()[1]
    assert stop == pytest.approx(math.radians(10.0), rel=1e-15)
    assert "kept inside the stops" in run.theta0_source
    assert np.all(run.theta == stop) and run.sticking == [(0.0, 1.0)]
    d = spec.to_design()
    system = LoopSystem(d, 6000 * math.pi / 30)

    def pc_rate(t, pc):
        return system.rhs(np.array([t]), np.array([[stop, 0.0, pc[0]]]), np.zeros(1, dtype=int))[0, 2:]

    oracle = solve_ivp(pc_rate, (0.0, 1.0), [run.crankcase[0]], method="Radau", t_eval=run.t, rtol=1e-11, atol=1e-3)
    np.testing.assert_allclose(run.crankcase, oracle.y[0], rtol=1e-6)
    assert run.crankcase[-1] - run.crankcase[0] > 1e3  # Pc moved while the plate rested
    # it comes to rest on the stop, but after 1 s (the pressures' slow time constant is about 2 s) Pc is still
    # outside the settling band about where it rests: the run has not settled, though θ has not moved
    rest = solve_ivp(pc_rate, (0.0, 60.0), [run.crankcase[0]], method="Radau", rtol=1e-11, atol=1e-3).y[0, -1]
    band = 0.02 * max(abs(rest - run.crankcase[0]), 0.01 * rest)
    assert abs(run.crankcase[-1] - rest) > band
    assert run.summary.equilibrium == stop and not run.summary.settled and run.summary.settling_time is None


def test_a_loop_resting_on_a_stop_settles_when_its_pc_does(tmp_path):
    """The same loop over 25 s: settled, at the time Pc enters and stays in 2 % of its change about the pressure it
    rests at; the oracle is the Pc equation at θ = 10° by solve_ivp, its time read on the run's samples (to one)."""
    spec_file = tmp_path / "loop_stops.toml"
    spec_file.write_text((CONFIGS / "compressor_loop.toml").read_text() + '\n[stops]\ntheta_max = "10 deg"\n')
    spec = load_spec(spec_file)
    (run,) = api.simulate(spec, omega="6000rpm", t_end=25.0, samples=2501)
    stop = spec.stop_limits()[1]
    system = LoopSystem(spec.to_design(), 6000 * math.pi / 30)

    def pc_rate(t, pc):
        return system.rhs(np.array([t]), np.array([[stop, 0.0, pc[0]]]), np.zeros(1, dtype=int))[0, 2:]

    rest = solve_ivp(pc_rate, (0.0, 80.0), [run.crankcase[0]], method="Radau", rtol=1e-11, atol=1e-3).y[0, -1]
    oracle = solve_ivp(pc_rate, (0.0, 25.0), [run.crankcase[0]], method="Radau", t_eval=run.t, rtol=1e-11,
                       atol=1e-3).y[0]
    band = 0.02 * max(abs(rest - run.crankcase[0]), 0.01 * rest)
    outside = np.flatnonzero(np.abs(oracle - rest) > band)
    assert 0 < len(outside) < len(run.t) - 100  # it enters the band well before the end
    assert run.summary.equilibrium == stop and run.summary.settled
    # near the band's edge Pc moves by about what the run and the oracle may differ (rtol 1e-6 of 6.8 bar, as
    # the test above holds them) in one sample: the time agrees to that sample
    assert abs(run.summary.settling_time - run.t[outside[-1] + 1]) <= 1.0001 * (run.t[1] - run.t[0])


@pytest.mark.parametrize("degrees, side", [(10.0, -1.0), (14.0, -1.0), (14.0, 1.0), (10.0, 1.0)])
def test_the_loop_rests_on_a_stop_where_its_held_steady_state_presses_into_it(degrees, side):
    """At 6000 rpm (free steady state 12.08°): an upper stop at 10° and a lower one at 14° hold the plate, an
    upper one at 14° and a lower one at 10° do not. Oracle: the Pc equation at fixed θ integrated by solve_ivp
    for 20 slow time constants (τ ≈ 2 s), and the sign of the moment at rest there."""
    from swash.analyses.simulation_loop import held_rest

    d = load_spec(CONFIGS / "compressor_loop.toml").to_design()
    system = LoopSystem(d, 6000 * math.pi / 30)
    theta = math.radians(degrees)

    def pc_rate(t, pc):
        return system.rhs(np.array([t]), np.array([[theta, 0.0, pc[0]]]), np.zeros(1, dtype=int))[0, 2:]

    settled = solve_ivp(pc_rate, (0.0, 40.0), [6.8e5], method="Radau", rtol=1e-10, atol=1e-3).y[0, -1]
    accel = system.rhs(np.zeros(1), np.array([[theta, 0.0, settled]]), np.zeros(1, dtype=int))[0, 1]
    assert abs(pc_rate(0.0, [settled])[0]) < 1e-6 * abs(pc_rate(0.0, [6.8e5])[0])  # it did settle
    rests = held_rest(d, 6000 * math.pi / 30, theta, side) is not None
    assert rests == bool(side * accel < 0.0)
    assert rests == ((degrees < 12.08) == (side < 0))


def test_a_row_that_starts_on_its_stop_with_friction_stays_a_rest_on_the_stop():
    """Pressed ever harder into the hi stop (u grows) with M_s far above N: the rest that began at t = 0 on
    the stop lasts the run, logged with the stops' rests, not as a friction hold, and without an impact."""
    from swash.numerics.friction import Friction

    class Pressing(Lagged):
        def rhs(self, t, y, idx):
            out = super().rhs(t, y, idx)
            out[:, 2] = -A  # u grows from u0
            return out

    res = integrate_batch(Pressing(), (0.0, 1.0), np.array([[0.0, 0.0, U0]]), np.linspace(0.0, 1.0, 11),
                          stops=Stops(-np.inf, 0.0, 0.3), friction=Friction(15.0, 0.0))
    assert res.sticking == [(0, 0.0, 1.0)] and res.holds == [] and res.impacts == []
    np.testing.assert_allclose(res.y_final[0], [0.0, 0.0, U0 - A], rtol=0, atol=1e-12)


def test_a_friction_batch_with_a_row_that_starts_at_its_limit_runs():
    """θ(0) = 0 with gas is the model's limit (zero stroke): that row ends at once, the others run."""
    runs = api.simulate(load_spec(CONFIGS / "compressor_friction.toml"), omega="3000rpm", t_end=0.01,
                        theta0=["0deg", "10deg"], forcing="averaged")
    assert runs[0].summary.status == "model limit" and runs[1].summary.status == "finished"


@pytest.mark.parametrize("degrees", [12.5, 13.0, 14.0, 16.0])
def test_with_friction_a_stop_holds_the_plate_unless_it_is_pulled_off_by_more_than_ms(degrees):
    """compressor_loop_friction.toml (M_s = 3 N·m) at 6000 rpm, an upper stop above the 12.08° steady state:
    the moment at rest pulls the plate off it, by N = M2 θ'' at the Pc that solve_ivp settles with the plate
    held there; the stop holds while |N| ≤ M_s (12.5° and 13°), not beyond (14°, 16°), and never without
    friction."""
    from dataclasses import replace

    from swash.analyses.simulation_loop import held_rest

    d = load_spec(CONFIGS / "compressor_loop_friction.toml").to_design()
    w, theta = 6000 * math.pi / 30, math.radians(degrees)
    system = LoopSystem(d, w)
    row = np.zeros(1, dtype=int)

    def pc_rate(t, pc):
        return system.rhs(np.array([t]), np.array([[theta, 0.0, pc[0]]]), row)[0, 2:]

    settled = solve_ivp(pc_rate, (0.0, 40.0), [6.8e5], method="Radau", rtol=1e-10, atol=1e-3).y[0, -1]
    y = np.array([[theta, 0.0, settled]])
    N = float(system.inertia(np.zeros(1), y, row)[0][0] * system.rhs(np.zeros(1), y, row)[0, 1])
    assert N < 0.0  # the plate is pulled off the upper stop
    assert (held_rest(d, w, theta, -1.0) is not None) == (-N <= d.friction_static) == (degrees < 13.5)
    assert held_rest(replace(d, friction_static=0.0, friction_kinetic=0.0), w, theta, -1.0) is None
