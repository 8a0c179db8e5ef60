"""Time simulation against conservation laws, the linearisation, closed forms and the other modules."""

from __future__ import annotations

import math

import numpy as np
import pytest

from swash.api import bifurcate
from swash.model import centrifugal_B, convert, follower_inertia_0, inertia_A, static_moment
from swash.analyses.equilibria import stable_equilibria
from swash.analyses.simulation import simulate
from swash.analyses.speed_profile import SpeedProfile
from swash.model import stiffness

from support import table1

RPM = math.pi / 30


def potential(theta, omega, d):
    """V with V' = f (static part of eq. 10): ∫(tan θ + tan³θ) dθ = tan²θ/2."""
    A, Bd, P0 = inertia_A(d), centrifugal_B(d), follower_inertia_0(d)
    return omega**2 * (A * np.sin(theta) ** 2 / 2 + Bd * np.cos(theta) - P0 * np.tan(theta) ** 2 / 2) + d.k * (
        theta - d.theta_bar
    ) ** 2 / 2


def energy(run, omega):
    d = run.design
    m2 = inertia_A(d) + 3 * follower_inertia_0(d) / np.cos(run.theta) ** 4
    kinetic = m2 * run.theta_dot**2 / 2
    return kinetic + potential(run.theta, omega, d), kinetic.max()


def test_potential_is_the_static_moment():
    d = table1(1.0, 1, n=7, mP=0.02)
    th, h = np.linspace(-1.2, 1.2, 9), 1e-6
    dv = (potential(th + h, 300.0, d) - potential(th - h, 300.0, d)) / (2 * h)
    np.testing.assert_allclose(dv, static_moment(th, 300.0, d), rtol=1e-7, atol=1e-9)


@pytest.mark.slow
@pytest.mark.parametrize("followers", [False, True], ids=["eq. 11", "eq. 10 with followers"])
def test_energy_is_conserved_without_damping(followers):
    """c = 0, constant ω, no moment: E = M2 θ'²/2 + V stays within 1e-9 of its start
    (relative to the largest kinetic energy) over 100 oscillations."""
    extra = dict(n=7, mP=0.02) if followers else {}
    d = table1(1.0, 0, c=0.0, **extra)
    w = 400 * RPM
    (eq,) = [e for e in stable_equilibria(d, w) if abs(e - 0.3) < 0.3]
    m2 = inertia_A(d) + 3 * follower_inertia_0(d) / math.cos(eq) ** 4
    period = 2 * math.pi * math.sqrt(m2 / stiffness(eq, w, d))
    (run,) = simulate([d], SpeedProfile.constant(w), theta0=[eq + 0.15], t_end=100 * period, rtol=1e-12, atol=1e-14,
                      samples=20001)
    e, kmax = energy(run, w)
    assert np.max(np.abs(e - e[0])) / kmax < 1e-9
    crossings = np.sum(np.diff(np.sign(run.theta - eq)) != 0)
    assert crossings >= 190  # 100 oscillations


def test_small_undamped_oscillation_frequency():
    """About a stable θ*, c = 0: angular frequency √(f'(θ*)/M2(θ*))."""
    d = table1(1.0, 0, c=0.0)
    w = 500 * RPM
    eq = stable_equilibria(d, w)[np.argmin(np.abs(stable_equilibria(d, w) - d.theta_bar))]
    freq = math.sqrt(stiffness(eq, w, d) / inertia_A(d))
    t_end = 20 * 2 * math.pi / freq
    (run,) = simulate([d], SpeedProfile.constant(w), theta0=[eq + 1e-4], t_end=t_end, rtol=1e-12, atol=1e-16,
                      samples=200001)
    x = run.theta - eq
    up = np.flatnonzero((x[:-1] < 0) & (x[1:] >= 0))
    times = run.t[up] - x[up] * (run.t[up + 1] - run.t[up]) / (x[up + 1] - x[up])
    measured = 2 * math.pi / np.mean(np.diff(times))
    assert measured == pytest.approx(freq, rel=1e-6)


def test_overdamped_table1_at_500rpm_decays_at_the_slow_root():
    """Table 1 at 500 rpm (c = 0.2) is overdamped: the late decay rate is the slow root of
    A s² + c s + f'(θ*) = 0."""
    d = table1(1.0, 0)
    w = 500 * RPM
    eq = stable_equilibria(d, w)[np.argmin(np.abs(stable_equilibria(d, w) - d.theta_bar))]
    a, c, kk = inertia_A(d), d.c, stiffness(eq, w, d)
    assert c * c > 4 * a * kk, "overdamped"
    slow = (-c + math.sqrt(c * c - 4 * a * kk)) / (2 * a)
    # atol well below the deviation (1e-5 decaying to 1e-10) but not at the floor of round-off
    (run,) = simulate([d], SpeedProfile.constant(w), theta0=[eq + 1e-5], t_end=1.0, rtol=1e-12, atol=1e-16, samples=1001)
    x = run.theta - eq
    i, j = 600, 900
    rate = math.log(x[j] / x[i]) / (run.t[j] - run.t[i])
    assert rate == pytest.approx(slow, rel=1e-6)


def test_underdamped_oscillation_matches_complex_roots():
    d = table1(1.0, 0, c=0.002)
    w = 500 * RPM
    eq = stable_equilibria(d, w)[np.argmin(np.abs(stable_equilibria(d, w) - d.theta_bar))]
    a, c, kk = inertia_A(d), d.c, stiffness(eq, w, d)
    wd = math.sqrt(4 * a * kk - c * c) / (2 * a)
    (run,) = simulate([d], SpeedProfile.constant(w), theta0=[eq + 1e-5], t_end=0.5, rtol=1e-12, atol=1e-18,
                      samples=100001)
    x = run.theta - eq
    up = np.flatnonzero((x[:-1] < 0) & (x[1:] >= 0))
    times = run.t[up] - x[up] * (run.t[up + 1] - run.t[up]) / (x[up + 1] - x[up])
    assert 2 * math.pi / np.mean(np.diff(times)) == pytest.approx(wd, rel=1e-5)


@pytest.mark.parametrize("delta", [0, 1])
def test_damped_run_ends_on_the_equilibrium(delta):
    """c > 0: the final state is the root of f near θ̄ to 1e-8 (the default t_end settles)."""
    d = table1(1.0, delta)
    w = 400 * RPM
    (run,) = simulate([d], SpeedProfile.constant(w))
    from scipy.optimize import brentq

    root = brentq(lambda t: static_moment(t, w, d), d.theta_bar - 0.3, d.theta_bar + 0.3, xtol=1e-15)
    assert abs(run.theta[-1] - root) < 1e-8
    assert run.summary.settled and run.summary.on_tracked_branch
    assert run.summary.equilibrium == pytest.approx(root, abs=1e-12)


@pytest.mark.parametrize("moment", [0.0, 0.05], ids=["no load", "with a moment"])
def test_converted_twin_has_the_same_trajectory(moment):
    d = table1(1.0, 0, moment=moment)
    twin = convert(d, 1).design
    profile = SpeedProfile.ramp(0.0, 900 * RPM, 1.0)
    a, b = simulate([d, twin], profile, theta0=[0.1], t_end=1.5)
    assert np.max(np.abs(a.theta - b.theta)) < 1e-8


def test_tightening_rtol_reduces_the_error_by_that_factor():
    d = table1(1.0, 1, c=0.01)
    profile = SpeedProfile.constant(450 * RPM)
    kw = dict(theta0=[0.6], t_end=0.3, samples=301)
    (ref,) = simulate([d], profile, rtol=1e-13, atol=1e-16, **kw)
    errors = []
    for rtol in (1e-6, 1e-8):
        (run,) = simulate([d], profile, rtol=rtol, atol=rtol * 1e-3, **kw)
        errors.append(np.max(np.abs(run.theta - ref.theta)))
    assert 20 < errors[0] / errors[1] < 500


def test_elastic_stops_keep_the_energy():
    """e = 1 and c = 0: the energy is kept through impacts."""
    d = table1(1.0, 0, c=0.0)
    w = 300 * RPM
    (run,) = simulate([d], SpeedProfile.constant(w), theta0=[0.1], theta_dot0=0.0, t_end=0.5, rtol=1e-12, atol=1e-14,
                      samples=10001, stops=[(0.05, 0.40, 1.0)])
    assert len(run.impacts) >= 4
    e, kmax = energy(run, w)
    assert np.max(np.abs(e - e[0])) / kmax < 1e-9
    assert run.theta.min() >= 0.05 - 1e-12 and run.theta.max() <= 0.40 + 1e-12
    for imp in run.impacts:
        assert imp.q_dot_after == pytest.approx(-imp.q_dot_before, rel=1e-12)


def test_plastic_stop_holds_exactly_while_the_moment_presses():
    """e = 0: the plate rests on the upper stop at 10° while the spring (θ̄ = 20°) presses it
    there; as ω rises the centrifugal moment of the δ = 0 design reverses the net moment
    at ω1² = −k(θs − θ̄)/G(θs), and the plate leaves at exactly that time."""
    d = table1(1.0, 0)
    top = math.radians(10.0)
    rate = 2000 * RPM  # ω = rate · t
    A, Bd = inertia_A(d), centrifugal_B(d)
    g = (A * math.cos(top) - Bd) * math.sin(top)
    t1 = math.sqrt(-d.k * (top - d.theta_bar) / g) / rate
    profile = SpeedProfile.ramp(0.0, 2 * rate, 2.0)
    (run,) = simulate([d], profile, theta0=[top], t_end=2 * t1, stops=[(-1.0, top, 0.0)], samples=2001)
    ((start, end),) = run.sticking
    assert start == 0.0
    assert end == pytest.approx(t1, abs=1e-9)
    held = run.t <= end
    assert np.all(run.theta[held] == top)
    assert run.theta[-1] < top - 1e-3


def test_ramp_across_a_fold_jumps_and_says_so():
    """Fig. 7 design: ramping ω over the 550.1 rpm fold makes θ jump to the far stable branch."""
    d = table1(1.0, 1)
    fold = 550.1044491608533 * RPM
    (run,) = simulate([d], SpeedProfile.ramp(0.0, 700 * RPM, 2.0), t_end=3.0)
    s = run.summary
    assert s.tracked is None and s.branch_lost_speed == pytest.approx(fold, rel=2e-3)
    assert s.final_theta > math.radians(90) and s.settled
    before = run.omega < 0.99 * fold
    assert run.theta[before].max() < math.radians(43)


def test_followers_stop_at_the_model_limit_others_go_on():
    heavy = table1(1.0, 0, n=7, mP=0.06)
    light = table1(1.0, 0)
    runs = simulate([heavy, light], SpeedProfile.constant(3000 * RPM), t_end=0.5)
    assert runs[0].summary.status == "model limit" and "89.9°" in runs[0].summary.message
    assert math.radians(85) < abs(runs[0].theta[-1]) < math.radians(89.9) and runs[0].t[-1] < 0.5
    assert runs[1].summary.status == "finished" and runs[1].t[-1] == pytest.approx(0.5)


def test_stability_labels_agree_with_long_simulations():
    """Fig. 7 at 520 rpm has three equilibria near the operating range: `bifurcate`'s labels
    say which ones a long simulation from a small perturbation returns to."""
    d = table1(1.0, 1)
    w = 520 * RPM
    diagram = bifurcate(d, "omega")
    checked = 0
    for b in diagram.branches:
        cross = np.flatnonzero(np.sign(b.param[1:] - w) != np.sign(b.param[:-1] - w))
        for i in cross:
            frac = (w - b.param[i]) / (b.param[i + 1] - b.param[i])
            theta = b.y[:, 0][i] + frac * (b.y[:, 0][i + 1] - b.y[:, 0][i])
            if abs(theta) > 2.5:
                continue
            from scipy.optimize import brentq

            eq = brentq(lambda t: static_moment(t, w, d), theta - 0.02, theta + 0.02, xtol=1e-15)
            stable = bool(b.stable[i] and b.stable[i + 1])
            (run,) = simulate([d], SpeedProfile.constant(w), theta0=[eq + 1e-3], t_end=5.0)
            settled_back = bool(abs(run.theta[-1] - eq) < 1e-6)
            assert settled_back is stable
            checked += 1
    assert checked == 3


def test_followers_keep_the_model_limit_with_one_stop():
    heavy = table1(1.0, 0, n=7, mP=0.06)
    (run,) = simulate([heavy], SpeedProfile.constant(3000 * RPM), t_end=0.5, stops=[(0.0, math.inf, 0.0)])
    assert run.summary.status == "model limit" and "89.9°" in run.summary.message
