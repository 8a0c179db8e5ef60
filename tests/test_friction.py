"""Dry friction on θ (docs/model.md#dry-friction) against independent values: the band edges where the
static moment is ±M_s by brentq on f(θ) written here (eq. 11 with a moment), and M_s → 0 giving the smooth
results.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import brentq
from support import CONFIGS, table1

from swash.api import bifurcate

RPM = math.pi / 30


def static_moment(d, theta, omega):
    """f(θ) = ω² (A cos θ − B − δJ3) sin θ + k (θ − θ̄) − M, eq. 11 written out."""
    A, Bd = d.rho + d.mG * d.l**2, d.mG * d.r * d.l + 2 * d.delta * d.rho
    return omega**2 * (A * np.cos(theta) - Bd) * np.sin(theta) + d.k * (theta - d.theta_bar) - d.moment


@pytest.mark.parametrize("delta", [0, 1])
def test_band_edges_against_brentq(delta):
    d = table1(1.0, delta, friction_static=0.3, friction_kinetic=0.2)
    diagram = bifurcate(d, "omega", (0.0, 1500 * RPM), (math.radians(-10), math.radians(60)))
    assert {e.sign for e in diagram.band_edges} == {-1, 1}
    for e, b in ((e, b) for e in diagram.band_edges for b in e.branches):
        theta = b.y[:, 0]
        inside = (b.param > 1.0) & (theta > math.radians(-9.9)) & (theta < math.radians(59.9))
        for w, th in zip(b.param[inside][::7], theta[inside][::7]):
            def g(t):
                return static_moment(d, t, w) - e.sign * d.friction_static
            root = brentq(g, th - 0.02, th + 0.02, xtol=1e-15) if g(th - 0.02) * g(th + 0.02) < 0 else None
            if root is not None:
                assert th == pytest.approx(root, abs=1e-10)
            assert abs(g(th)) <= 1e-10 * (1.0 + abs(d.k))
    # the smooth curve lies between the edges: at 300 rpm, θ(−M_s) < θ* < θ(+M_s)
    w = 300 * RPM
    star = brentq(lambda t: static_moment(d, t, w), 0.0, 1.0)
    lo = brentq(lambda t: static_moment(d, t, w) + d.friction_static, -0.5, star)
    hi = brentq(lambda t: static_moment(d, t, w) - d.friction_static, star, 1.0)
    assert lo < star < hi


def test_without_friction_no_band_and_the_same_diagram():
    plain = bifurcate(table1(1.0, 1), "omega", (0.0, 1500 * RPM), (math.radians(-10), math.radians(60)))
    zero = bifurcate(table1(1.0, 1, friction_static=0.0, friction_kinetic=0.0), "omega", (0.0, 1500 * RPM),
                     (math.radians(-10), math.radians(60)))
    assert plain.band_edges == () and zero.band_edges == ()
    assert plain.as_dict() == zero.as_dict()


def test_a_tiny_static_moment_gives_edges_on_the_smooth_curve():
    """M_s → 0: every point of both edges is an equilibrium of the smooth f to M_s plus the corrector's
    tolerance (1e-12 of the window's scale of f)."""
    d = table1(1.0, 0, friction_static=1e-12, friction_kinetic=0.0)
    diagram = bifurcate(d, "omega", (0.0, 1000 * RPM), (math.radians(0), math.radians(40)))
    assert sorted(e.sign for e in diagram.band_edges) == [-1, 1]
    for e in diagram.band_edges:
        assert len(e.branches) == 1
        b = e.branches[0]
        assert np.max(np.abs(static_moment(d, b.y[:, 0], b.param))) < 1e-11


def test_sweeping_the_static_moment():
    """In M_s the equilibrium does not move, the edges open as f(θ) = ±M_s: M_s = ±f(θ) on each edge."""
    d = table1(1.0, 0, friction_static=0.2, friction_kinetic=0.1)
    w = 500 * RPM
    diagram = bifurcate(d, "friction_static", (0.0, 1.0), (math.radians(-10), math.radians(60)), w)
    for b in diagram.branches:
        assert np.ptp(b.y[:, 0]) < 1e-12
    for e, b in ((e, b) for e in diagram.band_edges for b in e.branches):
        np.testing.assert_allclose(b.param, e.sign * static_moment(d, b.y[:, 0], w), rtol=0, atol=1e-10)


# -- check and control: the band ---------------------------------------------------------------------

def test_the_check_band_against_brentq_and_its_verdict():
    from swash.api import check

    d = table1(1.0, 0, friction_static=0.05, friction_kinetic=0.03)
    (rep,) = check(d, omega="0rpm:400rpm", theta="0deg:40deg")
    doc = rep.as_dict()
    for key, w in (("band_at_min", 0.0), ("band_at_max", 400 * RPM)):
        star = doc["theta_at_" + key[-3:]]
        lo = brentq(lambda t: static_moment(d, t, w) + d.friction_static, star - 0.3, star, xtol=1e-15)
        hi = brentq(lambda t: static_moment(d, t, w) - d.friction_static, star, star + 0.3, xtol=1e-15)
        assert doc[key] == pytest.approx([lo, hi], abs=1e-10)
    assert doc["passed"]
    # the band's upper edge leaves a window the smooth branch stays in: the design fails on that edge
    top = math.degrees(0.5 * (doc["band_at_min"][1] + doc["theta_at_min"]))  # θ falls with ω: the top at ω_min
    (tight,) = check(d, omega="0rpm:400rpm", theta=f"0deg:{top!r}deg")
    assert not tight.passed and tight.result.band_edge == 1 and tight.result.reason == "outside_window"
    (smooth,) = check(table1(1.0, 0), omega="0rpm:400rpm", theta=f"0deg:{top!r}deg")
    assert smooth.passed


def test_a_tiny_friction_reproduces_the_smooth_check():
    from swash.api import check

    (smooth,) = check(table1(1.0, 1), omega="0rpm:500rpm", theta="0deg:40deg")
    (tiny,) = check(table1(1.0, 1, friction_static=1e-14, friction_kinetic=0.0), omega="0rpm:500rpm",
                    theta="0deg:40deg")
    a, b = smooth.as_dict(), tiny.as_dict()
    for key in ("theta_at_min", "theta_at_max", "critical_speed", "critical_theta", "min_stiffness"):
        assert b[key] == pytest.approx(a[key], rel=1e-12, abs=1e-12), key
    assert b["passed"] == a["passed"] and b["reason"] == a["reason"]
    assert b["band_at_max"][1] - b["band_at_max"][0] < 1e-13


def test_the_control_band_half_width_is_the_closed_form():
    from support import CONFIGS

    from swash.analyses.control import Plant
    from swash.api import control, load_spec

    d = load_spec(CONFIGS / "compressor.toml").to_design().with_values(friction_static=0.5, friction_kinetic=0.3)
    (res,) = control(d, speeds="600rpm,6000rpm")
    nar = d.n * math.pi * d.bore**2 / 4 * d.r
    for curve in res.curves:
        np.testing.assert_allclose(curve.band_half_width, 0.5 * np.cos(curve.theta) ** 2 / nar, rtol=1e-14)
        # the band's edges are the control curves of the design with the moment M ± M_s
        for sign in (-1, 1):
            c, e = Plant.of(d).band_edge(sign).jets(curve.theta, 0)
            edge = c[0] + curve.omega**2 * e[0]
            np.testing.assert_allclose(edge, curve.crankcase + sign * curve.band_half_width, rtol=1e-12)
    doc = res.as_dict()
    assert doc["curves"][0]["band_half_width"] is not None and doc["band_width"][0].keys() == {
        "omega", "at_theta_min", "at_theta_max"}
    (plain,) = control(load_spec(CONFIGS / "compressor.toml"), speeds="600rpm,6000rpm")
    assert plain.as_dict()["curves"][0]["band_half_width"] is None and plain.as_dict()["band_width"] is None


def test_a_band_edge_outside_the_pressures_is_unreachable():
    from support import CONFIGS

    from swash.api import control, load_spec

    d = load_spec(CONFIGS / "compressor.toml").to_design()
    envelope = dict(omega="600rpm:6000rpm", theta="3deg:26.5deg")
    (plain,) = control(d, **envelope)
    assert plain.controllable
    # a band wide enough that its upper edge needs more than Pd somewhere in the window
    nar = d.n * math.pi * d.bore**2 / 4 * d.r
    top = max(c.crankcase.max() for c in plain.curves)
    ms = 1.05 * (d.discharge - top) * nar / math.cos(math.radians(3)) ** 2
    (wide,) = control(d.with_values(friction_static=ms, friction_kinetic=0.0), **envelope)
    assert not wide.controllable and wide.failure.reason == "band_unreachable"


# -- simulate: stick-slip of the plate ------------------------------------------------------------------

def test_a_plate_inside_the_band_stays_put_and_one_outside_slides_into_it():
    from swash.api import simulate

    d = table1(1.0, 0, friction_static=0.3, friction_kinetic=0.2)
    w = 300 * RPM
    star = brentq(lambda t: static_moment(d, t, w), 0.0, 1.0)
    hi = brentq(lambda t: static_moment(d, t, w) - d.friction_static, star, star + 0.5)
    inside = 0.5 * (star + hi)
    (run,) = simulate(d, omega="300rpm", theta0=f"{math.degrees(inside)!r}deg", t_end=2.0)
    assert np.all(run.theta == run.theta[0]) and np.all(run.theta_dot == 0.0)
    assert run.holds == [(0.0, 2.0, run.theta[0])] and run.stuck_time == 2.0
    outside = hi + 0.2
    (run,) = simulate(d, omega="300rpm", theta0=f"{math.degrees(outside)!r}deg", t_end=20.0)
    (*_, last) = run.holds
    assert last[1] == 20.0 and abs(static_moment(d, last[2], w)) <= d.friction_static
    assert run.summary.final_theta == last[2]


@pytest.mark.slow
def test_a_slow_triangular_speed_sweep_switches_on_the_band_edges():
    """A plate dragged through the speeds sticks and slips: every release sits on an edge |f| = M_s at the
    speed of that moment (to 1e-6 of M_s), and the run traces a hysteresis loop (up and down differ)."""
    from swash.analyses.simulation import simulate as run_batch
    from swash.analyses.speed_profile import SpeedProfile

    d = table1(1.0, 0, friction_static=0.05, friction_kinetic=0.03, c=2.0)
    profile = SpeedProfile.table([0.0, 20.0, 40.0], [0.0, 700 * RPM, 0.0], "triangle")
    (run,) = run_batch([d], profile, theta0=[d.theta_bar], t_end=40.0, samples=801)
    releases = [(b, q) for a, b, q in run.holds if b < 40.0]
    assert len(releases) >= 2
    for t, q in releases:
        assert abs(abs(static_moment(d, q, float(profile(t)))) - d.friction_static) <= 1e-6 * d.friction_static
    up, down = run.theta[run.t <= 20.0], run.theta[run.t >= 20.0][::-1]
    assert np.max(np.abs(up - down)) > 1e-3  # the hysteresis loop


@pytest.mark.slow
def test_under_the_cycle_forcing_the_plate_slips_on_every_pulse():
    """The gas pulses swing the moment on the plate by a few N·m a pulse, several times a static friction
    of 0.3 N·m: the plate never sticks for a whole pulse, and θ' reverses at least once a pulse."""
    from support import CONFIGS

    from swash.api import load_spec, simulate

    d = load_spec(CONFIGS / "compressor.toml").to_design().with_values(friction_static=0.3, friction_kinetic=0.2)
    w, revolutions = 3000 * RPM, 4
    (run,) = simulate(d, omega="3000rpm", theta0="15.28deg", t_end=revolutions * 2 * math.pi / w, forcing="cycle")
    pulse = 2 * math.pi / (d.n * w)
    assert all(b - a < pulse for a, b, _ in run.holds)
    assert len(run.reversals) + len(run.holds) >= d.n * revolutions - 1


def test_a_map_in_the_static_moment_fails_where_the_band_leaves_the_window():
    """At rest the band is θ̄ ± M_s/k: with the window 0°-30° and θ̄ = 20°, the design fails at ω = 0 exactly
    for M_s > k (30° − θ̄) (closed form)."""
    from swash.api import stability_map

    d = table1(1.0, 1, friction_static=0.1, friction_kinetic=0.05)
    m = stability_map(d, "friction_static:0:0.6", "omega:0rpm:300rpm", grid=61, theta="0deg:30deg")
    at_rest = m.grid.passed[0] if m.x.param == "friction_static" else m.grid.passed[:, 0]
    limit = d.k * (math.radians(30) - d.theta_bar)
    xs = m.grid.x
    assert np.array_equal(at_rest, xs <= limit)


def test_a_window_wholly_inside_the_band_has_no_band_edge_and_no_shading(tmp_path):
    """M_s = 500 N·m against a net moment of a few N·m over 10-11°: f = ±M_s has no solution in the window, so the
    diagram has no band edge (and the figure neither shades a band nor lists an edge it does not draw)."""
    from swash import api
    from swash.io.spec_files import load_spec

    spec_file = tmp_path / "big.toml"
    spec_file.write_text((CONFIGS / "compressor_friction.toml").read_text().replace('static = "3 N*m"',
                                                                                    'static = "500 N*m"'))
    from swash.model.equations import static_moment as net_moment  # with the gas moment

    d = load_spec(spec_file).to_design()
    for th in np.radians(np.linspace(10.0, 11.0, 11)):
        for w in np.linspace(0.0, 100 * RPM, 21):
            assert abs(float(net_moment(th, w, d))) < 0.1 * d.friction_static
    diagram = api.bifurcate(load_spec(spec_file), "omega", range="0rpm:100rpm", theta="10deg:11deg")
    assert diagram.band_edges == () and diagram.as_dict()["band_edges"] == []
