"""The stroke ripple (periodic orbits of eq. 10 under the cycle forcing) against independent values.

Oracles: the model notes written out again here (eq. 10, the ideal cycle, the cycle averages; none
of the package's model code), scipy's solve_ivp and brentq on them, Liouville's formula with the
trace of the Jacobian integrated along the orbit, the closed-form multipliers of a constant
forcing, the linear frequency response, the 1/ω² law of averaging, long `simulate` runs, the
Mathieu tongue of the first period doubling, and brute-force quadrature and sampling.
"""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import brentq
from support import CONFIGS

from swash.analyses.periodic import SWEEP_TOL, Plate, periodic_at, periodic_sweep
from swash.api import load_spec, simulate
from swash.numerics.periodic import TOL as SHOOTING_TOL
from swash.numerics.periodic import PeriodicProblem, periodic_orbit

RPM = math.pi / 30.0
GAUSS_X, GAUSS_W = np.polynomial.legendre.leggauss(20)


@pytest.fixture(scope="module")
def compressor():
    return load_spec(CONFIGS / "compressor.toml").to_design()


# -- the model notes, written out again (docs: MODEL.md, eq. 10 and the gas section) ----------------


class Notes:
    """Eq. 10 and the ideal compressor cycle of one design, straight from the model notes."""

    def __init__(self, d):
        self.d = d
        self.A = d.rho + d.mG * d.l**2
        self.B = d.mG * d.r * d.l
        self.J3 = 2.0 * d.rho
        self.P0 = d.n * d.mP * d.r**2 / 2.0
        self.a = math.pi * d.bore**2 / 4.0
        self.alpha = 2.0 * math.pi * np.arange(d.n) / d.n

    def MP(self, th):
        return self.P0 / np.cos(th) ** 4

    def M2(self, th):
        return self.A + 3.0 * self.MP(th)

    def centrifugal(self, th, w):
        """ω² [H(θ) − δ J3] sin θ with H = (A − MP) cos θ − B."""
        H = (self.A - self.MP(th)) * np.cos(th) - self.B
        return w * w * (H - self.d.delta * self.J3) * np.sin(th)

    def pressure(self, x, th):
        """p of one cylinder at x = ψ + π/2 past TDC (any real x), at swash angle θ."""
        d = self.d
        x = np.mod(x, 2.0 * np.pi)
        V0, kap, Ps, Pd = d.clearance, d.kappa, d.suction, d.discharge
        stroke = self.a * d.r * np.tan(th)
        V = V0 + stroke * (1.0 - np.cos(x))  # 1 + sin ψ = 1 − cos x
        V1 = V0 + 2.0 * stroke
        p_b = np.maximum(Ps, Pd * (V0 / V1) ** kap)
        grow = np.maximum(Ps, Pd * (V0 / V) ** kap)
        shrink = np.minimum(Pd, p_b * (V1 / V) ** kap)
        return np.where(x <= np.pi, grow, shrink)

    def load(self, phi, th, crankcase):
        """(Fθ, T) of the n cylinders at shaft angle φ (arrays broadcast)."""
        phi, th = np.broadcast_arrays(np.asarray(phi, float), np.asarray(th, float))
        x = phi[..., None] - self.alpha + np.pi / 2.0
        excess = self.pressure(x, th[..., None]) - crankcase
        ar = self.a * self.d.r
        F = ar / np.cos(th) ** 2 * np.sum(excess * (1.0 - np.cos(x)), axis=-1)
        T = -ar * np.tan(th) * np.sum(excess * np.sin(x), axis=-1)  # cos ψ = sin x
        return F, T

    def valve_angles(self, th):
        """x where suction and discharge open (closed forms of V4 and V2; π and 2π without flow)."""
        d = self.d
        V0, kap, Ps, Pd = d.clearance, d.kappa, d.suction, d.discharge
        stroke = self.a * d.r * math.tan(th)
        V1 = V0 + 2.0 * stroke
        V4 = V0 * (Pd / Ps) ** (1.0 / kap)
        p_b = max(Ps, Pd * (V0 / V1) ** kap)
        V2 = V1 * (p_b / Pd) ** (1.0 / kap)
        def arc(u):
            return math.acos(min(1.0, max(-1.0, 1.0 - u)))  # x in [0, π] where 1 − cos x = u

        x_s = arc((V4 - V0) / stroke) if V4 < V1 else math.pi
        x_d = 2.0 * math.pi - arc((V2 - V0) / stroke)
        return x_s, x_d

    def balance_pressure(self, th):
        """P*(θ) = ⟨p (1 + sin ψ)⟩ by Gauss on the four smooth pieces of one cycle (exact to rounding)."""
        x_s, x_d = self.valve_angles(th)
        total = 0.0
        for lo, hi in ((0.0, x_s), (x_s, math.pi), (math.pi, x_d), (x_d, 2.0 * math.pi)):
            for a, b in itertools.pairwise(np.linspace(lo, hi, 9)):
                x = (a + b) / 2 + (b - a) / 2 * GAUSS_X
                total += (b - a) / 2 * np.dot(GAUSS_W, self.pressure(x, th) * (1.0 - np.cos(x)))
        return total / (2.0 * math.pi)

    def gas_moment(self, th, crankcase):
        """M_gas(θ; Pc) = n a r sec²θ [P*(θ) − Pc]."""
        return self.d.n * self.a * self.d.r / math.cos(th) ** 2 * (self.balance_pressure(th) - crankcase)

    def averaged_moment(self, th, w, crankcase):
        """f(θ): the averaged equilibria are its roots."""
        d = self.d
        gas = self.gas_moment(th, crankcase) if d.suction is not None else 0.0
        return self.centrifugal(th, w) + d.k * (th - d.theta_bar) - d.moment - gas

    def averaged_equilibrium(self, w, crankcase, bracket):
        return brentq(lambda th: self.averaged_moment(th, w, crankcase), *bracket, xtol=1e-16, rtol=1e-15)

    def stiffness(self, th, w, crankcase, h=1e-5):
        """f_θ by a fourth-order central difference of f(θ)."""
        f = [self.averaged_moment(th + s * h, w, crankcase) for s in (-2, -1, 1, 2)]
        return (f[0] - 8 * f[1] + 8 * f[2] - f[3]) / (12 * h)

    def rhs(self, w, crankcase, held=None):
        """y' of eq. 10 with the cycle's Fθ(φ = ω t, θ):
        M2 θ'' = Fθ − c θ' − k(θ − θ̄) + M − 6 MP tanθ θ'² − ω²(H − δJ3) sinθ.
        ``held`` = (expanding, opened): Fθ with the valves held in those states (held_load)."""
        d = self.d

        def f(t, y):
            th, v = y
            F = float(self.load(w * t, th, crankcase)[0] if held is None
                      else self.held_load(w * t, th, crankcase, *held))
            acc = (F - d.c * v - d.k * (th - d.theta_bar) + d.moment - 6.0 * self.MP(th) * math.tan(th) * v * v
                   - self.centrifugal(th, w)) / self.M2(th)
            return [v, acc]

        return f

    def valve_volumes(self, th):
        """(V0, stroke, V1, V4, V2): clearance, stroke, volume at BDC, and where suction and discharge open."""
        d = self.d
        V0, kap, Ps, Pd = d.clearance, d.kappa, d.suction, d.discharge
        stroke = self.a * d.r * math.tan(th)
        V1 = V0 + 2.0 * stroke
        p_b = max(Ps, Pd * (V0 / V1) ** kap)
        return V0, stroke, V1, V0 * (Pd / Ps) ** (1.0 / kap), V1 * (p_b / Pd) ** (1.0 / kap)

    def valve_gap(self, phi, th, i, expanding):
        """How far cylinder i is past its valve's opening: V − V4 while expanding, V2(θ) − V compressing (≥ 0: open)."""
        V0, stroke, _, V4, V2 = self.valve_volumes(th)
        V = V0 + stroke * (1.0 - math.cos(phi - self.alpha[i] + math.pi / 2))
        return V - V4 if expanding else V2 - V

    def held_load(self, phi, th, crankcase, expanding, opened):
        """Fθ with each cylinder's valve state held: the polytrope (Pd (V0/V)^κ expanding, p_b (V1/V)^κ compressing)
        while closed, Ps or Pd once open. The smooth continuation of each branch past its valve's opening."""
        d = self.d
        V0, stroke, V1, _, _ = self.valve_volumes(th)
        x = phi - self.alpha + np.pi / 2
        V = V0 + stroke * (1.0 - np.cos(x))
        p_b = max(d.suction, d.discharge * (V0 / V1) ** d.kappa)
        closed = np.where(expanding, d.discharge * (V0 / V) ** d.kappa, p_b * (V1 / V) ** d.kappa)
        p = np.where(opened, np.where(expanding, d.suction, d.discharge), closed)
        return self.a * d.r / math.cos(th) ** 2 * np.sum((p - crankcase) * (1.0 - np.cos(x)))

    def trace_J(self, th, v):
        """tr J = ∂θ''/∂θ' = −(c + 12 MP(θ) tanθ θ')/M2(θ)."""
        return -(self.d.c + 12.0 * self.MP(th) * np.tan(th) * v) / self.M2(th)

    def period_map(self, y0, w, crankcase, rtol=1e-12):
        """y(T) from y0 by solve_ivp on the smooth pieces of eq. 10: cut at the dead centres and at each valve's
        opening (a terminal event of its valve_gap, moving with θ); on each piece the valves are held, so no
        step's stages see a kink."""
        T = 2.0 * math.pi / (self.d.n * w)
        cuts = np.union1d([0.0, T], dead_centres(self.d.n, w))
        y = np.array(y0, float)
        for a, b in itertools.pairwise(cuts):
            expanding = np.mod(w * (a + b) / 2 - self.alpha + np.pi / 2, 2.0 * np.pi) < np.pi
            opened = np.array([self.valve_gap(w * a, y[0], i, e) >= 0 for i, e in enumerate(expanding)])
            t = a
            while True:
                closed = np.flatnonzero(~opened)
                events = [self._opening(w, i, expanding[i]) for i in closed]
                sol = solve_ivp(self.rhs(w, crankcase, (expanding, opened.copy())), (t, b), y, method="DOP853",
                                rtol=rtol, atol=1e-14, events=events)
                assert sol.success, sol.message
                t, y = sol.t[-1], sol.y[:, -1]
                if sol.status == 0:
                    break
                opened[[i for i, hit in zip(closed, sol.t_events) if hit.size]] = True
        return y

    def _opening(self, w, i, expanding):
        def event(t, y):
            return self.valve_gap(w * t, y[0], i, expanding)

        event.terminal, event.direction = True, 1.0
        return event


def dead_centres(n, omega):
    """Times in [0, T) at which some cylinder is at TDC or BDC (ψ_i = ∓π/2, φ = ω t)."""
    P = 2.0 * math.pi / n
    T = P / omega
    return sorted({(math.fmod(psi + 4 * math.pi, P)) / omega % T for psi in (-math.pi / 2, math.pi / 2)})


def gauss_periodic(fun, T, pieces=2000):
    """∫₀ᵀ fun(t) dt by 20-point Gauss on equal pieces (fun vectorised)."""
    edges = np.linspace(0.0, T, pieces + 1)
    lo, hi = edges[:-1, None], edges[1:, None]
    t = ((lo + hi) / 2 + (hi - lo) / 2 * GAUSS_X).ravel()
    w = ((hi - lo) / 2 * GAUSS_W).ravel()
    return float(np.dot(w, fun(t)))


@pytest.fixture(scope="module")
def orbits(compressor):
    """The compressor's orbits at 600 and 3000 rpm (its own crankcase pressure)."""
    return {rpm: periodic_at(compressor, rpm * RPM, compressor.crankcase) for rpm in (600, 3000)}


def _dense(orbit_point, d, omega):
    """The converged orbit itself (PeriodicOrbit), shot again from the reported start at 1e-12."""
    plate = Plate.of(d)
    return periodic_orbit(plate.problem(omega, d.crankcase), (orbit_point.theta0, orbit_point.theta_dot0))


# -- 1. Liouville, and the orbit is one of the equation written out again ---------------------------


@pytest.mark.parametrize("rpm", [600, 3000])
def test_liouville_with_the_trace_integrated_along_the_orbit(compressor, orbits, rpm):
    """det M = exp(∫ tr J dt), tr J = −(c + 12 MP tanθ θ')/M2 by Gauss along the dense orbit (= −c ∫ dt/M2)."""
    d, w = compressor, rpm * RPM
    res = orbits[rpm]
    assert res.status == "stable", res.message
    point, orbit, notes = res.orbit, _dense(res.orbit, compressor, w), Notes(compressor)
    T = point.period
    assert T == pytest.approx(2 * math.pi / (d.n * w), rel=1e-15)
    assert orbit.y0 == pytest.approx([point.theta0, point.theta_dot0], rel=0, abs=1e-12)
    trace = gauss_periodic(lambda t: notes.trace_J(*orbit.sol(t)), T)
    damping_only = -d.c * gauss_periodic(lambda t: 1.0 / notes.M2(orbit.sol(t)[0]), T)
    assert trace == pytest.approx(damping_only, rel=1e-12)
    assert np.linalg.det(orbit.monodromy) == pytest.approx(math.exp(trace), rel=1e-10)
    assert np.prod(point.multipliers).real == pytest.approx(math.exp(trace), rel=1e-10)
    assert point.trace_integral == pytest.approx(trace, rel=1e-10)
    # the constant-M2 estimate |μ| = exp(−c T / 2 M2) at the mean angle, to the ripple's order
    assert point.max_abs_multiplier == pytest.approx(math.exp(-d.c * T / (2 * notes.M2(point.theta_mean))), rel=1e-4)


ORACLE_RTOL = 1e-13  # the notes' period map for multipliers by differences (scipy's floor is 100 eps ≈ 2.2e-14)


def oracle_multipliers(notes, y0, w, crankcase, h):
    """Eigenvalues λ of the monodromy M by central differences of the notes' period map at the scaled steps h
    and 2h (θ by h, θ' by h n ω), with a bound on the error of λ_h that follows from the method:

    - truncation: λ_h = λ + C h² + …, so λ_2h − λ_h ≈ 3 C h²; the bound takes |λ_h − λ_2h|, three times the
      Richardson estimate of λ_h's error;
    - integration noise: each period map is off by ε ≤ ORACLE_RTOL |y| in scaled units (checked here against one
      at 2.5e-14), so each entry of the scaled M by at most ε/h, ‖ΔM‖₂ by 2ε/h, and λ by s_λ 2ε/h to first order,
      s_λ = ‖u‖‖v‖/|u*v| the eigenvalue's condition number (u, v its left and right eigenvectors).

    Returns (λ_h sorted, the bound for each, the scaled M at h)."""
    scale = np.array([1.0, notes.d.n * w])

    def period_map(y, rtol=ORACLE_RTOL):
        return notes.period_map(y, w, crankcase, rtol) / scale

    def eig(step):
        Ms = np.column_stack([(period_map(y0 + step * s * e) - period_map(y0 - step * s * e)) / (2 * step)
                              for s, e in zip(scale, np.eye(2))])
        lam, right = np.linalg.eig(Ms)
        order = np.lexsort((lam.imag, lam.real))  # as np.sort_complex
        return lam[order], right[:, order], Ms

    lam, right, Ms = eig(h)
    lam2, _, _ = eig(2 * h)
    end, exact = period_map(y0), period_map(y0, 2.5e-14)
    eps = ORACLE_RTOL * np.max(np.abs(exact))
    assert np.max(np.abs(end - exact)) <= eps, (end - exact, eps)
    left = np.linalg.inv(right).conj().T  # columns: left eigenvectors with u*v = 1
    s_lam = np.linalg.norm(left, axis=0) * np.linalg.norm(right, axis=0)
    return lam, np.abs(lam - lam2) + s_lam * 2 * eps / h, Ms


def assert_closes(notes, y0, w, crankcase, tol, monodromy):
    """The notes' y(T) = y0 to what the method allows: the reported start is within tol (1 + |y0|) of the orbit's
    (the shooting's own convergence test), so y(T) − y0 within (1 + ‖M‖) of that (M scaled), plus the map's
    own error ORACLE_RTOL |y| (scaled units: θ, θ'/n ω)."""
    scale = np.array([1.0, notes.d.n * w])
    off = np.abs(notes.period_map(y0, w, crankcase, ORACLE_RTOL) - y0) / scale
    bound = ((1 + np.linalg.norm(monodromy, 2)) * tol * (1 + np.abs(y0)) / scale
             + ORACLE_RTOL * np.max(np.abs(y0 / scale)))
    assert np.all(off <= bound), (off, bound)


@pytest.mark.parametrize("rpm", [600, 3000])
def test_the_orbit_is_periodic_for_solve_ivp_on_the_notes_equation(compressor, orbits, rpm):
    """y(T) = y0 by solve_ivp on eq. 10 and the ideal cycle written out here; the multipliers by differences of it."""
    w, point, notes = rpm * RPM, orbits[rpm].orbit, Notes(compressor)
    y0 = np.array([point.theta0, point.theta_dot0])
    # h = 2e-5 balances the two parts of the bound (C h² against s_λ ε/h, C ≈ 1.2 here)
    lam, bound, M = oracle_multipliers(notes, y0, w, compressor.crankcase, 2e-5)
    assert np.all(np.abs(lam - np.sort_complex(point.multipliers)) <= bound), (lam, point.multipliers, bound)
    assert_closes(notes, y0, w, compressor.crankcase, SHOOTING_TOL, M)


# -- 2. no pressure difference: a constant forcing ----------------------------------------------------


@pytest.mark.parametrize("rpm", [600, 3000])
def test_no_pressure_difference_gives_the_equilibrium_and_its_linear_multipliers(compressor, rpm):
    """Ps = Pd = Pc (Fθ ≡ 0): the rest point of the notes' moment, μ = exp(λT) for M2 λ² + c λ + f_θ = 0."""
    P = 4e5
    d, w = compressor.with_values(suction=P, discharge=P, crankcase=P, theta_bar=math.radians(20)), rpm * RPM
    notes = Notes(d)
    assert np.all(notes.load(np.linspace(0, 2 * np.pi, 97), 0.3, P)[0] == 0.0)
    res = periodic_at(d, w, P)
    assert res.status == "stable", res.message
    o = res.orbit
    rest = notes.averaged_equilibrium(w, P, (0.05, 0.6))
    assert (o.theta0, o.theta_dot0) == pytest.approx((rest, 0.0), rel=0, abs=1e-12)
    assert (o.theta_min, o.theta_mean, o.theta_max) == pytest.approx((rest,) * 3, rel=0, abs=1e-12)
    lam = np.roots([notes.M2(rest), d.c, notes.stiffness(rest, w, P)])
    assert np.sort_complex(o.multipliers) == pytest.approx(np.sort_complex(np.exp(lam * o.period)), rel=0, abs=1e-10)
    assert o.natural_frequency == pytest.approx(abs(lam[0]), rel=1e-8)  # |λ|² = f_θ / M2
    assert abs(o.mean_torque) < 1e-12 and all(h.amplitude < 1e-12 for h in o.theta_harmonics + o.torque_harmonics)


# -- 3. small forcing: the linear frequency response ---------------------------------------------


def scaled_pistons(d, s, omega):
    """The design with the forcing scaled by s at a fixed shape: piston area and clearance both times s
    (p(ψ) depends on V/V0 only), and Pc = P*(θ*) at the gas-free rest point θ*, so θ* stays the
    averaged equilibrium for every s. Returns (design, θ*)."""
    free = Notes(d.with_values(suction=None))
    rest = brentq(lambda th: free.centrifugal(th, omega) + d.k * (th - d.theta_bar), 0.01, 1.0, xtol=1e-16)
    scaled = d.with_values(bore=d.bore * math.sqrt(s), clearance=d.clearance * s)
    return scaled.with_values(crankcase=Notes(scaled).balance_pressure(rest)), rest


def linear_response(d, omega, rest, orders):
    """θ_k = F_k / (f_θ − M2 Ω² + i c Ω), Ω = k ω, with F_k the FFT of Fθ(φ, θ*) over one pulse: complex
    amplitudes of A cos(kφ + phase), as A e^{i phase}."""
    notes = Notes(d)
    phi = np.linspace(0.0, 2 * np.pi / d.n, 2**16, endpoint=False)
    F = notes.load(phi, rest, d.crankcase)[0]
    f_theta, M2 = notes.stiffness(rest, omega, d.crankcase), notes.M2(rest)
    out = []
    for k in orders:
        c_k, Om = np.mean(F * np.exp(-1j * k * phi)), k * omega
        out.append(2 * c_k / (f_theta - M2 * Om**2 + 1j * d.c * Om))
    return np.array(out)


def test_small_forcing_follows_the_linear_frequency_response(compressor):
    """θ harmonics n…4n = the linear response to Fθ(φ, θ*); the relative error falls like the forcing."""
    w, d = 1500 * RPM, compressor.with_values(theta_bar=math.radians(15))
    errors, means = [], []
    for s in (1 / 4, 1 / 16):
        ds, rest = scaled_pistons(d, s, w)
        assert Notes(ds).averaged_equilibrium(w, ds.crankcase, (rest - 0.01, rest + 0.01)) == pytest.approx(rest, abs=1e-14)
        res = periodic_at(ds, w, ds.crankcase)
        assert res.status == "stable", res.message
        o = res.orbit
        assert [h.order for h in o.theta_harmonics] == [7, 14, 21, 28]
        reported = np.array([h.amplitude * np.exp(1j * h.phase) for h in o.theta_harmonics])
        errors.append(np.abs(reported / linear_response(ds, w, rest, [7, 14, 21, 28]) - 1))
        means.append(o.theta_mean - rest)
    assert np.all(errors[1] < [1e-4, 5e-4, 1e-3, 1e-3]), errors[1]
    assert errors[0] / errors[1] == pytest.approx([4.0] * 4, rel=0.02)  # first order in the forcing
    assert means[0] / means[1] == pytest.approx(16.0, rel=0.02)  # the mean moves at second order


# -- 4. averaging: θ_mean − θ_avg ~ 1/ω² ---------------------------------------------------------


@pytest.fixture(scope="module")
def averaging(compressor):
    """rpm -> (θ_mean − the averaged equilibrium of the notes, the reported averaged equilibrium − it)."""
    d, notes, out = compressor, Notes(compressor), {}
    for rpm in (1500, 2000, 3000, 4000, 6000):
        w = rpm * RPM
        o = periodic_at(d, w, d.crankcase).orbit
        avg = notes.averaged_equilibrium(w, d.crankcase, (0.2, 0.3))
        out[rpm] = (o.theta_mean - avg, o.averaged_equilibrium - avg, o.ripple)
    return out


def test_the_averaging_error_falls_like_one_over_omega_squared(averaging):
    """e(ω)/e(2ω) ≈ 4 where n ω ≥ 3 ω_n (±10 %: θ* and f_θ drift with ω²), and |e| ≪ the ripple."""
    for e, reported, ripple in averaging.values():
        assert abs(reported) < 1e-13  # the reported averaged equilibrium is the notes' root
        assert 0 < -e < 0.01 * ripple
    for lo in (1500, 2000, 3000):
        assert averaging[lo][0] / averaging[2 * lo][0] == pytest.approx(4.0, rel=0.1)
    scaled = [e * (rpm * RPM) ** 2 for rpm, (e, _, _) in averaging.items()]
    assert max(scaled) / min(scaled) < 1.2


# -- 7. what the orbit reports: the shaft torque, its harmonics and the extremes -----------------


def indicated_torque(notes, th):
    """n W / 2π, W = κ/(κ−1) Ps (V1 − V4) [(Pd/Ps)^((κ−1)/κ) − 1]: the p-V work of the ideal cycle at θ."""
    d = notes.d
    V0, kap, Ps, Pd = d.clearance, d.kappa, d.suction, d.discharge
    V1, V4 = V0 + 2 * notes.a * d.r * math.tan(th), V0 * (Pd / Ps) ** (1 / kap)
    return d.n / (2 * math.pi) * kap / (kap - 1) * Ps * (V1 - V4) * ((Pd / Ps) ** ((kap - 1) / kap) - 1)


def refined_extreme(fun, t, values, sign):
    """The largest (sign +1) or least (−1) of fun: the best of a fine grid, then 100001 points over
    its neighbouring cells (an extreme at a kink is found to a small part of a cell)."""
    i = int(np.argmax(sign * values))
    tt = np.linspace(t[max(i - 2, 0)], t[min(i + 2, len(t) - 1)], 100001)
    v = fun(tt)
    j = int(np.argmax(sign * v))
    return float(v[j]), float(tt[j])


@pytest.mark.parametrize("rpm", [600, 3000])
def test_torque_harmonics_and_extremes_by_brute_force(compressor, orbits, rpm):
    """Mean torque, harmonics and extremes = trapezoid, FFT and fine sampling on 2^17 points; p-V work at θ_mean."""
    d, w, notes = compressor, rpm * RPM, Notes(compressor)
    p = orbits[rpm].orbit
    orbit = _dense(p, d, w)
    T = p.period
    t = np.linspace(0.0, T, 2**17, endpoint=False)
    th = orbit.sol(t)[0]
    torque = notes.load(w * t, th, d.crankcase)[1]
    assert p.mean_torque == pytest.approx(np.mean(torque), rel=1e-10)
    slope = (indicated_torque(notes, p.theta_mean + 1e-6) - indicated_torque(notes, p.theta_mean - 1e-6)) / 2e-6
    assert abs(p.mean_torque - indicated_torque(notes, p.theta_mean)) < 0.1 * slope * p.ripple
    assert p.indicated_power == pytest.approx(p.mean_torque * w, rel=1e-15)
    wave = np.exp(-1j * d.n * w * np.outer(np.arange(1, 5), t))
    for harmonics, values, scale in ((p.torque_harmonics, torque, p.mean_torque), (p.theta_harmonics, th, p.ripple)):
        reported = np.array([h.amplitude * np.exp(1j * h.phase) for h in harmonics])
        assert reported == pytest.approx(2 * wave @ values / len(t), rel=0, abs=1e-10 * scale)

    def theta(s):
        return orbit.sol(s)[0]

    def shaft_torque(s):
        return notes.load(w * s, theta(s), d.crankcase)[1]

    P = 2 * math.pi / d.n
    for sign, reported, at, values, fun in ((-1, p.theta_min, p.theta_min_phi, th, theta),
                                            (1, p.theta_max, p.theta_max_phi, th, theta),
                                            (-1, p.torque_min, None, torque, shaft_torque),
                                            (1, p.torque_max, None, torque, shaft_torque)):
        best, t_best = refined_extreme(fun, t, values, sign)
        scale = abs(best) + abs(values).max()
        assert sign * (reported - best) >= -1e-14 * scale  # nothing sampled is beyond the reported extreme
        assert sign * (reported - best) < 1e-10 * scale  # which the samples reach
        if at is not None:
            assert (at - w * t_best + P / 2) % P - P / 2 == pytest.approx(0.0, abs=1e-5)


# -- 5. a long simulation under the cycle forcing settles onto the orbit ---------------------------


def at_period_ends(run, T, count):
    """(θ, θ') of a simulate run at t = jT, j = 0..count (samples placed there)."""
    idx = [int(np.argmin(np.abs(run.t - j * T))) for j in range(count + 1)]
    assert np.max(np.abs(run.t[idx] - T * np.arange(count + 1))) <= 1e-12 * count * T
    return np.array([run.theta[idx], run.theta_dot[idx]]).T


@pytest.mark.slow
def test_simulation_settles_onto_the_orbit_at_the_rate_of_its_multipliers(compressor):
    """simulate (cycle forcing) settles onto the orbit; its transient's fitted period map has the orbit's multipliers."""
    d, w, count = compressor, 1500 * RPM, 34
    p = periodic_at(d, w, d.crankcase).orbit
    T = p.period
    (run,) = simulate(d, omega=w, t_end=count * T, theta0=[p.averaged_equilibrium], rtol=1e-12, atol=1e-14,
                      samples=count + 1, forcing="cycle")
    assert run.summary.status == "finished"
    scale = np.array([1.0, d.n * w])
    e = (at_period_ends(run, T, count) - [p.theta0, p.theta_dot0]) / scale
    size = np.linalg.norm(e, axis=1)
    assert size[0] > 1e-4 and np.all(size[-3:] < 1e-9)  # θ to 1e-9 rad at the end
    linear = np.flatnonzero((size[:-1] < 1e-4) & (size[:-1] > 1e-8))  # beyond the nonlinear start, above noise
    assert len(linear) >= 12
    fitted = e[linear + 1].T @ np.linalg.pinv(e[linear].T)  # e_{j+1} = M e_j, least squares
    assert np.sort_complex(np.linalg.eigvals(fitted)) == pytest.approx(np.sort_complex(p.multipliers), rel=0, abs=1e-4)
    slope = np.polyfit(linear, np.log(size[linear]), 1)[0]
    assert slope == pytest.approx(math.log(p.max_abs_multiplier), rel=0.03)


# -- 6. period doubling near n ω = 2 ω_n -------------------------------------------------------------

SOFT = {"k": 80.0, "c": 0.02, "crankcase": 6.75e5}
"""A soft spring and a tenth of the compressor's damping, Pc set for θ* ≈ 4.7° (strong gas stiffness
ripple near the no-flow stroke): the Mathieu tongue at n ω ≈ 2 ω_n opens between about 745 and 880 rpm."""


@pytest.fixture(scope="module")
def doubling(compressor):
    d = compressor.with_values(**SOFT)
    return d, periodic_sweep(d, "omega", (860 * RPM, 900 * RPM), 860 * RPM, d.crankcase, points=9)


def mathieu_tongue(d, omega):
    """First-order harmonic balance of M2 ξ'' + c ξ' + (f_θ − F̃θ,θ(φ)) ξ = 0 at the averaged equilibrium
    θ*: with h = |n-th harmonic of ∂Fθ/∂θ| / f_θ, ζ = c / (2 M2 ω_n), ν = Ω/2ω_n, the edges of the tongue
    solve (1 − ν²)² = (h/2)² − (2ζν)². Returns (n ω/ω_n, lower edge, upper edge)."""
    notes = Notes(d)
    rest = notes.averaged_equilibrium(omega, d.crankcase, (0.05, 0.11))
    f_theta, M2 = notes.stiffness(rest, omega, d.crankcase), notes.M2(rest)
    wn = math.sqrt(f_theta / M2)
    phi = np.linspace(0.0, 2 * np.pi / d.n, 2**14, endpoint=False)
    dF = (notes.load(phi, rest + 1e-6, d.crankcase)[0] - notes.load(phi, rest - 1e-6, d.crankcase)[0]) / 2e-6
    h = 2 * abs(np.mean(dF * np.exp(-1j * d.n * phi))) / f_theta
    zeta = d.c / (2 * M2 * wn)

    def edge(r):
        nu = r / 2
        return (1 - nu * nu) ** 2 - (h / 2) ** 2 + (2 * zeta * nu) ** 2

    return d.n * omega / wn, brentq(edge, 1.0, 2.0), brentq(edge, 2.0, 3.0)


def test_period_doubling_where_n_omega_is_twice_the_natural_frequency(doubling):
    """The sweep's μ = −1 (also by differences of the notes' period map) sits on the Mathieu tongue's upper edge."""
    d, res = doubling
    assert res.sweep.complete, res.sweep.message
    (pd,) = res.sweep.special_points
    assert pd.type == "period_doubling"
    assert np.min(np.abs(pd.spectrum + 1)) < 1e-8
    ratio, _, upper = mathieu_tongue(d, pd.values["omega"])
    assert pd.values["frequency_ratio"] == pytest.approx(ratio, rel=1e-8)
    assert abs(pd.values["frequency_ratio"] - upper) < 0.03 < upper - 2 - 0.03  # on the edge, well off 2 itself
    stable = [p.stable for p in res.sweep.points]
    assert stable == [p.omega > pd.values["omega"] for p in res.sweep.points]  # unstable inside the tongue
    # the notes' own period map at the located orbit: periodic, with the multipliers reported (one −1)
    y0 = pd.y
    # a smaller h than at the compressor's orbits: the h² term is some 400 times larger at the doubling
    lam, bound, M = oracle_multipliers(Notes(d), y0, pd.values["omega"], d.crankcase, 3e-6)
    assert np.all(np.abs(lam - np.sort_complex(pd.spectrum)) <= bound), (lam, pd.spectrum, bound)
    assert_closes(Notes(d), y0, pd.values["omega"], d.crankcase, SWEEP_TOL, M)


def doubled(problem):
    """The same equation over two periods (for the period-2 orbit)."""
    T = problem.period
    return PeriodicProblem(problem.fun, problem.jac, 2 * T, [*problem.breakpoints, *(b + T for b in problem.breakpoints)],
                           problem.switches)


@pytest.mark.slow
def test_past_the_doubling_the_simulation_has_twice_the_period(doubling):
    """Inside the tongue: a stable 2T-orbit, size ~ sqrt(distance to the doubling); simulate repeats after 2T, not T."""
    d, res = doubling
    (pd,) = res.sweep.special_points
    plate, scale = Plate.of(d), np.array([1.0, d.n * pd.values["omega"]])
    sizes, guess = {}, None
    for past in (1.3, 2.3):  # rpm below the doubling
        w = pd.values["omega"] - past * RPM
        one = periodic_orbit(plate.problem(w, d.crankcase), (pd.y[0], pd.y[1]))
        assert one.converged and not one.stable and np.min(np.abs(one.multipliers + 1)) < 0.05
        if guess is None:  # off the unstable orbit along the eigenvector of its multiplier near −1
            mu, vec = np.linalg.eig(one.monodromy)
            v = vec[:, int(np.argmin(mu.real))].real
            guess = one.y0 + 0.01 * v / np.linalg.norm(v / scale)
        two = periodic_orbit(doubled(plate.problem(w, d.crankcase)), guess)
        assert two.converged and two.stable, two.message
        sizes[past] = np.linalg.norm((two.sol(one.period) - two.y0) / scale)
        guess = two.y0
        if past == 1.3:
            T, y2 = one.period, two.y0
            (run,) = simulate(d, omega=w, t_end=8 * T, theta0=[y2[0]], theta_dot0=y2[1], rtol=1e-12, atol=1e-14,
                              samples=9, forcing="cycle")
            ends = (at_period_ends(run, T, 8) - y2) / scale
            size = np.linalg.norm(ends, axis=1)
            assert np.all(size[1::2] > 0.5 * sizes[past]) and np.all(size[2::2] < 1e-10), size
    assert sizes[1.3] > 1e-3
    assert sizes[2.3] / sizes[1.3] == pytest.approx(math.sqrt(2.3 / 1.3), rel=0.05)


def test_the_compressor_damping_closes_the_tongue(compressor):
    """At the compressor's c = 0.2 the same design has ζ > h/4 (no real tongue edge) and no special point."""
    d = compressor.with_values(**(SOFT | {"c": 0.2}))
    with pytest.raises(ValueError):
        mathieu_tongue(d, 820 * RPM)  # (1 − ν²)² = (h/2)² − (2ζν)² has no root
    res = periodic_sweep(d, "omega", (700 * RPM, 950 * RPM), 700 * RPM, d.crankcase, points=11)
    assert res.sweep.complete and not res.sweep.special_points
    assert all(p.stable for p in res.sweep.points)
    assert max(p.max_abs_multiplier for p in res.sweep.points) < 0.9


# -- the valve openings and other numbers of pistons ----------------------------------------------


@pytest.mark.parametrize("n", [5, 6, 7])
def test_valve_openings_located_once_each_on_the_orbit(compressor, n):
    """n = 5, 6, 7: periodic for solve_ivp on the notes; each valve opening crossed once per pulse, where brentq puts it."""
    d = compressor.with_values(n=n)
    w = 800 * RPM
    res = periodic_at(d, w, d.crankcase)
    assert res.status == "stable", res.message
    point, notes = res.orbit, Notes(d)
    y0, scale = np.array([point.theta0, point.theta_dot0]), np.array([1.0, n * w])
    orbit = _dense(point, d, w)
    assert_closes(notes, y0, w, d.crankcase, SHOOTING_TOL, orbit.monodromy * scale / scale[:, None])
    T, P = orbit.period, 2 * math.pi / n
    expected = []
    def turns(t, v, m=0.0):  # (x_1(t) − x_v(θ(t))) / P − m: an integer where some cylinder's valve v opens
        return (w * t + math.pi / 2 - notes.valve_angles(float(orbit.sol(t)[0]))[v]) / P - m

    grid = np.linspace(0.0, T, 65)
    for v in (0, 1):
        k = np.floor([turns(t, v) for t in grid])
        (i,) = np.flatnonzero(np.diff(k))  # one opening of each valve per pulse
        expected.append(brentq(turns, grid[i], grid[i + 1], args=(v, k[i + 1]), xtol=1e-18, rtol=1e-15))
    assert sorted(orbit.flow.switch_times) == pytest.approx(sorted(expected), rel=0, abs=1e-12 * T)


def test_a_doubling_that_is_not_refined_is_listed_in_the_sweep(compressor, doubling, monkeypatch):
    """With the crossing's search refused, the sweep lists the doubling in people's units between the two orbits
    that bracket the located one, and its JSON carries the entry."""
    import swash.numerics.periodic as numerics_periodic
    from swash.numerics.roots import RootError

    def refuse(*_args, **_kwargs):
        raise RootError("refused by the test")

    d, located = doubling
    (pd,) = located.sweep.special_points
    monkeypatch.setattr(numerics_periodic, "illinois", refuse)
    res = periodic_sweep(d, "omega", (860 * RPM, 900 * RPM), 860 * RPM, d.crankcase, points=9)
    assert res.sweep.special_points == ()
    (said,) = res.sweep.unlocated
    assert said.startswith("period doubling near ") and said.endswith("rpm not refined: an orbit on the way did not "
                                                                       "converge (refused by the test)")
    estimate = float(said.split("near ")[1].split(" rpm")[0]) * RPM
    speeds = np.array([p.omega for p in res.sweep.points])
    k = np.searchsorted(speeds, estimate)
    assert speeds[k - 1] <= pd.param <= speeds[k]
    assert res.as_dict()["sweep"]["unlocated"] == [said]


def test_the_sweep_lists_only_the_unlocated_points_on_the_part_it_keeps(compressor, doubling, monkeypatch):
    """An unrefined crossing is listed only where the sweep's orbits are (as its special points are): one inside
    the range is, one past the last orbit kept is not."""
    from dataclasses import replace

    import swash.analyses.periodic.sweep as sweep_module
    from swash.numerics.branches import Unlocated

    d, _ = doubling
    traced = sweep_module.trace_orbits

    def with_two(*args, **kwargs):
        b = traced(*args, **kwargs)
        inside, beyond = (Unlocated("period_doubling", p, b.y[0], "injected") for p in (870 * RPM, 950 * RPM))
        return replace(b, unlocated=[inside, beyond])

    monkeypatch.setattr(sweep_module, "trace_orbits", with_two)
    res = periodic_sweep(d, "omega", (860 * RPM, 900 * RPM), 860 * RPM, d.crankcase, points=9)
    assert res.sweep.unlocated == ("period doubling near 870 rpm not refined: injected",)
