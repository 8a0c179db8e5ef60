"""`swash cycle`: one revolution at a fixed swash angle, each number against an independent value.

The oracles are written here from the model notes' formulas (gas section), not taken from
swash.model.gas: the ideal cycle p(ψ) in a few lines of numpy, the closed forms of the mean
torque, displacement and volumetric efficiency, dense brute-force sampling for the extremes
and an FFT of a sample whose count is a multiple of n for the harmonics (swash computes them
by exact piecewise quadrature).
"""

from __future__ import annotations

import json
import math
import subprocess
import sys
from dataclasses import replace

import numpy as np
import pytest
from typer.testing import CliRunner

from swash.analyses.cycle import HARMONIC_MULTIPLES, sample_count
from swash.api.cycle import cycle
from swash.cli import make_app
from swash.io.spec_files import load_spec

from support import CONFIGS, ROOT

COMPRESSOR = CONFIGS / "compressor.toml"
RPM = math.pi / 30.0
BAR = 1e5
app = make_app(("cycle",))


def run(*args: str):
    return CliRunner().invoke(app, ["cycle", *args])


@pytest.fixture(scope="module")
def spec():
    return load_spec(COMPRESSOR)


@pytest.fixture(scope="module")
def design(spec):
    return spec.to_design()


# -- an independent reference of the model notes' cycle -------------------------------------

def reference_pressure(psi, theta, d, kappa=None):
    """p(ψ) of the ideal cycle, written from the model notes (not from swash.model.gas)."""
    kap = d.kappa if kappa is None else kappa
    a = math.pi * d.bore**2 / 4.0
    V0, Ps, Pd = d.clearance, d.suction, d.discharge
    V1 = V0 + 2.0 * a * d.r * math.tan(theta)
    psi = np.mod(np.asarray(psi) + math.pi / 2.0, 2.0 * math.pi) - math.pi / 2.0  # ψ in [−π/2, 3π/2)
    V = V0 + a * d.r * math.tan(theta) * (1.0 + np.sin(psi))
    p_b = max(Ps, Pd * (V0 / V1) ** kap)
    growing = psi <= math.pi / 2.0
    return np.where(growing, np.maximum(Ps, Pd * (V0 / V) ** kap), np.minimum(Pd, p_b * (V1 / V) ** kap))


def reference_load(phi, theta, d, pc, kappa=None):
    """Fθ(φ) and T(φ) summed over the n cylinders (model notes' formulas)."""
    a = math.pi * d.bore**2 / 4.0
    F = np.zeros_like(phi)
    T = np.zeros_like(phi)
    for i in range(d.n):
        psi = phi - 2.0 * math.pi * i / d.n
        excess = reference_pressure(psi, theta, d, kappa) - pc
        F += a * d.r / math.cos(theta) ** 2 * excess * (1.0 + np.sin(psi))
        T += -a * d.r * math.tan(theta) * excess * np.cos(psi)
    return F, T


def indicated_work(theta, d, kappa):
    """W of one cylinder per cycle, model notes (κ = 1: the isothermal form)."""
    a = math.pi * d.bore**2 / 4.0
    V0, Ps, Pd = d.clearance, d.suction, d.discharge
    V1 = V0 + 2.0 * a * d.r * math.tan(theta)
    V4 = V0 * (Pd / Ps) ** (1.0 / kappa)
    if V4 >= V1:
        return 0.0
    if kappa == 1.0:
        return Ps * (V1 - V4) * math.log(Pd / Ps)
    return kappa / (kappa - 1.0) * Ps * (V1 - V4) * ((Pd / Ps) ** ((kappa - 1.0) / kappa) - 1.0)


def periodic_grid(n, per_period=2**14):
    """A periodic grid over one revolution (no repeated end point), a multiple of n long."""
    N = n * per_period
    return np.arange(N) * (2.0 * math.pi / N)


# -- the numbers --------------------------------------------------------------------------------

@pytest.mark.parametrize("kappa, sanity", [(1.13, 8.3385), (1.0, 7.3630)])
def test_mean_torque_is_n_W_over_2pi_and_the_mean_of_the_sampled_torque(design, kappa, sanity):
    d = replace(design, kappa=kappa)
    theta = math.radians(20.0)
    (r,) = cycle(d, theta)
    closed = d.n * indicated_work(theta, d, kappa) / (2.0 * math.pi)
    assert r.mean_torque == pytest.approx(closed, rel=1e-12)
    assert r.mean_torque == pytest.approx(sanity, abs=5e-5)  # the model notes' sanity figures
    phi = periodic_grid(d.n)
    _, T = reference_load(phi, theta, d, d.crankcase, kappa)
    assert float(np.mean(T)) == pytest.approx(closed, rel=1e-9)  # the periodic trapezoid rule
    assert r.indicated_power == pytest.approx(closed * r.omega, rel=1e-12)


@pytest.mark.parametrize("theta_deg, pc_bar", [(20.0, 6.5), (5.0, 3.5), (1.0, 6.5), (45.0, 15.0)])
def test_mean_moment_is_n_a_r_sec2_times_balance_minus_crankcase(design, theta_deg, pc_bar):
    theta = math.radians(theta_deg)
    (r,) = cycle(design, theta, crankcase=pc_bar * BAR)
    a = math.pi * design.bore**2 / 4.0
    slope = design.n * a * design.r / math.cos(theta) ** 2
    assert r.mean_moment == pytest.approx(slope * (r.balance_pressure - pc_bar * BAR), rel=1e-12, abs=1e-12)
    assert r.moment_per_crankcase == pytest.approx(-slope, rel=1e-14)
    phi = periodic_grid(design.n)
    F, _ = reference_load(phi, theta, design, pc_bar * BAR)
    scale = float(np.max(np.abs(F)))
    assert float(np.mean(F)) == pytest.approx(r.mean_moment, abs=1e-9 * scale)
    # P* = ⟨p (1 + sin ψ)⟩ of one cylinder, by the same rule
    p_star = float(np.mean(reference_pressure(phi, theta, design) * (1.0 + np.sin(phi))))
    assert r.balance_pressure == pytest.approx(p_star, rel=1e-9)


def test_displacement_and_volumetric_efficiency_closed_forms(design):
    for theta_deg in (3.0, 20.0, 26.5):
        theta = math.radians(theta_deg)
        (r,) = cycle(design, f"{theta_deg}deg")
        a = math.pi * design.bore**2 / 4.0
        assert r.displacement == pytest.approx(design.n * a * 2.0 * design.r * math.tan(theta), rel=1e-14)
        V0 = design.clearance
        V1 = V0 + 2.0 * a * design.r * math.tan(theta)
        V4 = V0 * (design.discharge / design.suction) ** (1.0 / design.kappa)
        assert r.volumetric_efficiency == pytest.approx((V1 - V4) / (V1 - V0), rel=1e-12)
        assert r.volume_bdc == pytest.approx(V1, rel=1e-14)
    (r,) = cycle(design, "1deg")  # below the no-flow angle of 2.096°
    assert r.volumetric_efficiency == 0.0 and r.mean_torque == 0.0 and not r.flows
    assert math.degrees(r.no_flow_angle) == pytest.approx(2.096, abs=5e-4)


@pytest.mark.parametrize("theta_deg, pc_bar", [(20.0, 6.5), (8.0, 4.0), (1.5, 6.5), (26.5, 3.2)])
def test_peak_to_peak_is_exact_against_dense_sampling(design, theta_deg, pc_bar):
    theta = math.radians(theta_deg)
    (r,) = cycle(design, theta, crankcase=pc_bar * BAR)
    period = 2.0 * math.pi / design.n  # both signals repeat every 2π/n
    phi = np.linspace(0.0, period, 200_001)
    F, T = reference_load(phi, theta, design, pc_bar * BAR)
    for exact_lo, exact_hi, sampled in ((r.moment_min, r.moment_max, F), (r.torque_min, r.torque_max, T)):
        resolution = float(np.max(np.abs(np.diff(sampled))))  # the most a sample grid can miss
        slack = 1e-12 * float(np.max(np.abs(sampled))) + 1e-15
        assert exact_lo <= sampled.min() + slack and exact_hi >= sampled.max() - slack
        assert sampled.min() - exact_lo <= resolution and exact_hi - sampled.max() <= resolution
        assert exact_hi - exact_lo >= np.ptp(sampled) - 2 * slack
    assert r.moment_peak_to_peak == r.moment_max - r.moment_min
    # the extremes' angles give the extreme values
    at = np.array([r.moment_min_phi, r.moment_max_phi, r.torque_min_phi, r.torque_max_phi])
    F_at, T_at = reference_load(at, theta, design, pc_bar * BAR)
    assert F_at[:2] == pytest.approx([r.moment_min, r.moment_max], abs=1e-9 * abs(r.moment_min))
    assert T_at[2:] == pytest.approx([r.torque_min, r.torque_max], abs=1e-9 * max(1.0, abs(r.torque_max)))


@pytest.mark.parametrize("theta_deg, pc_bar", [(20.0, 6.5), (6.0, 4.0), (26.5, 5.0)])
def test_harmonics_against_an_fft_of_the_sampled_signals(design, theta_deg, pc_bar):
    theta = math.radians(theta_deg)
    (r,) = cycle(design, theta, crankcase=pc_bar * BAR)
    n = design.n
    for harmonics in (r.moment_harmonics, r.torque_harmonics):
        assert [h.order for h in harmonics] == list(range(1, HARMONIC_MULTIPLES * n + 1))
    phi = periodic_grid(n, 2**12)
    F, T = reference_load(phi, theta, design, pc_bar * BAR)
    for which, signal, p2p in (("moment", F, r.moment_peak_to_peak), ("torque", T, r.torque_peak_to_peak)):
        c = np.fft.rfft(signal) / signal.size  # f = c0 + Σ 2|c_k| cos(kφ + arg c_k)
        for h in getattr(r, f"{which}_harmonics"):
            amplitude, phase = h.amplitude, h.phase
            fft_amplitude = 2.0 * abs(c[h.order])
            if h.order % n:
                assert amplitude <= 1e-9 * p2p and fft_amplitude <= 1e-9 * p2p
            else:
                assert amplitude == pytest.approx(fft_amplitude, abs=1e-7 * p2p)
                if amplitude > 1e-3 * p2p:
                    assert math.remainder(phase - np.angle(c[h.order]), 2 * math.pi) == pytest.approx(0.0, abs=1e-6)
        # the mean is the FFT's order 0 too (the trapezoid rule's O(h²) at the kinks, on this coarser grid)
        assert getattr(r, f"mean_{which}") == pytest.approx(c[0].real, abs=1e-7 * p2p)


def test_the_first_harmonic_dominates_and_rebuilds_the_signal(design):
    (r,) = cycle(design, "20deg")
    phi = r.phi
    rebuilt = r.mean_torque + sum(h.amplitude * np.cos(h.order * phi + h.phase) for h in r.torque_harmonics)
    # orders up to 4n of a kinked wave (amplitudes fall like k^-1.5 here): a few % of the ripple left
    assert np.max(np.abs(rebuilt - r.torque)) < 0.1 * r.torque_peak_to_peak
    assert r.harmonic(design.n)[1].amplitude > r.harmonic(2 * design.n)[1].amplitude > r.harmonic(3 * design.n)[1].amplitude


def test_no_load_when_crankcase_suction_and_discharge_are_equal(design):
    same = replace(design, discharge=design.suction, crankcase=design.suction)
    (r,) = cycle(same, "20deg")
    assert r.mean_moment == 0.0 and r.mean_torque == 0.0 and r.indicated_power == 0.0
    assert r.moment_peak_to_peak == 0.0 and r.torque_peak_to_peak == 0.0
    assert np.all(r.moment == 0.0) and np.all(r.torque == 0.0)
    assert all(h.amplitude == 0.0 for h in r.moment_harmonics + r.torque_harmonics)
    assert r.balance_pressure == pytest.approx(design.suction, rel=1e-14)
    assert np.all(r.pressure == design.suction)


def test_zero_stroke_is_defined(design):
    (r,) = cycle(design, 0.0)
    a = math.pi * design.bore**2 / 4.0
    assert r.mean_moment == pytest.approx(design.n * a * design.r * (design.discharge - design.crankcase), rel=1e-14)
    assert r.moment_peak_to_peak == 0.0 and r.torque_peak_to_peak == 0.0
    assert r.mean_torque == 0.0 and r.indicated_power == 0.0 and r.displacement == 0.0
    assert r.volumetric_efficiency == 0.0 and not r.flows and r.suction_opens is None
    assert all(h.amplitude == 0.0 for h in r.moment_harmonics + r.torque_harmonics)
    assert r.balance_pressure == pytest.approx(design.discharge, rel=1e-14) and np.all(r.pressure == design.discharge)
    json.dumps(r.as_dict(), allow_nan=False)


def test_defaults_balance_pressure_and_speed(spec, design):
    (r,) = cycle(replace(design, crankcase=None), "15deg")
    assert r.crankcase_source == "balance" and r.crankcase == r.balance_pressure and r.mean_moment == 0.0
    assert r.omega_source == "default" and r.omega == pytest.approx(1500 * RPM)  # a Design has no [operating]
    (r,) = cycle(spec, "15deg")
    assert (r.crankcase_source, r.crankcase) == ("spec", 6.5e5)
    assert r.omega_source == "spec" and r.omega == pytest.approx(6000 * RPM)
    (r,) = cycle([spec], "15deg", crankcase="5 bar", omega="3000rpm")
    assert (r.crankcase_source, r.crankcase, r.omega_source) == ("option", 5e5, "option")
    assert r.omega == pytest.approx(100 * math.pi)


def test_valve_events_sit_on_the_pressure_kinks(design):
    (r,) = cycle(design, "20deg")
    p_s = reference_pressure(np.array([r.suction_opens]), r.theta, design)
    p_d = reference_pressure(np.array([r.discharge_opens]), r.theta, design)
    assert p_s[0] == pytest.approx(design.suction, rel=1e-12)
    assert p_d[0] == pytest.approx(design.discharge, rel=1e-12)
    assert 3 * math.pi / 2 < r.suction_opens < 2 * math.pi and math.pi / 2 < r.discharge_opens < 3 * math.pi / 2


# -- the command line ---------------------------------------------------------------------------

def test_cli_json_csv_and_png(tmp_path, design):
    result = run(str(COMPRESSOR), "--theta", "20deg", "--omega", "3000rpm", "--out", str(tmp_path), "--json")
    assert result.exit_code == 0, result.stderr
    (doc,) = json.loads(result.stdout)
    keys = {"file", "name", "theta", "crankcase", "crankcase_source", "omega", "omega_source", "suction", "discharge",
            "balance_pressure", "mean_moment", "mean_torque", "indicated_power", "volumetric_efficiency",
            "displacement", "moment_peak_to_peak", "torque_peak_to_peak", "harmonics"}
    assert keys <= set(doc)
    assert doc["theta"] == pytest.approx(math.radians(20.0)) and doc["omega"] == pytest.approx(100 * math.pi)
    assert (doc["crankcase"], doc["crankcase_source"], doc["omega_source"]) == (6.5e5, "spec", "option")
    assert (doc["suction"], doc["discharge"]) == (3e5, 15e5)
    assert doc["mean_torque"] == pytest.approx(8.3385, abs=5e-5)
    assert doc["indicated_power"] == pytest.approx(doc["mean_torque"] * 100 * math.pi, rel=1e-12)
    assert doc["displacement"] == pytest.approx(109.8166e-6, rel=1e-6)
    assert 3.9e5 < doc["balance_pressure"] < 4.1e5
    assert [h["order"] for h in doc["harmonics"]] == list(range(1, 29))
    assert {"order", "moment", "torque"} <= set(doc["harmonics"][0])
    assert sorted(p.name for p in tmp_path.iterdir()) == ["cycle.csv", "cycle.png"]
    lines = (tmp_path / "cycle.csv").read_text().splitlines()
    assert lines[0] == "phi,pressure,volume,moment,torque"
    rows = np.array([[float(v) for v in line.split(",")] for line in lines[1:]])
    assert len(rows) == sample_count(design.n) + 1 == 3606
    assert rows[0, 0] == 0.0 and rows[-1, 0] == pytest.approx(2 * math.pi, rel=1e-15)
    assert rows[:, 1].min() == pytest.approx(3e5) and rows[:, 1].max() == pytest.approx(15e5)  # Pa
    # m³: the sample nearest TDC is at most half a grid step off it, V − V0 = δ (1 − cos x) ≤ δ Δφ²/8
    stroke = math.pi * design.bore**2 / 4 * design.r * math.tan(math.radians(20.0))
    assert 0.0 <= rows[:, 2].min() - design.clearance <= stroke * np.max(np.diff(rows[:, 0])) ** 2 / 8
    F, T = reference_load(rows[:, 0], math.radians(20.0), design, 6.5e5)
    assert rows[:, 3] == pytest.approx(F, rel=1e-12) and rows[:, 4] == pytest.approx(T, rel=1e-12)
    from matplotlib.image import imread

    image = imread(tmp_path / "cycle.png")
    assert image.shape[:2] == (845, 1560)  # 12 x 6.5 in at 130 dpi
    assert float(image[..., :3].std()) > 0.05  # not blank


def test_cli_table_names_the_defaults(tmp_path):
    result = run(str(COMPRESSOR), "--theta", "20deg", "--out", str(tmp_path), "--no-plot")
    assert result.exit_code == 0, result.stderr
    assert "4.00663" in result.stdout and "8.33848" in result.stdout and "6000 rpm" in result.stdout
    assert "omega_max" in result.stdout and "harmonic order 7 (n)" in result.stdout
    assert sorted(p.name for p in tmp_path.iterdir()) == ["cycle.csv"]  # --no-plot


def test_cli_balance_pressure_is_said(tmp_path):
    text = COMPRESSOR.read_text().replace('crankcase = "6.5 bar"', "")
    spec = tmp_path / "free.toml"
    spec.write_text(text)
    result = run(str(spec), "--theta", "15deg", "--json")
    (doc,) = json.loads(result.stdout)
    assert doc["crankcase_source"] == "balance" and doc["mean_moment"] == 0.0
    assert doc["crankcase"] == doc["balance_pressure"]


def test_cli_json_without_out_writes_no_files(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    result = run(str(COMPRESSOR), "--theta", "20deg", "--json")
    assert result.exit_code == 0 and json.loads(result.stdout)
    assert list(tmp_path.iterdir()) == []


def test_cli_notes_when_no_gas_flows():
    result = run(str(COMPRESSOR), "--theta", "0deg", "--json")
    assert result.exit_code == 0
    (doc,) = json.loads(result.stdout)
    assert doc["moment_peak_to_peak"] == 0.0 and doc["flows"] is False and doc["suction_opens"] is None
    assert "no gas flows" in result.stderr


def test_cli_many_specs_prefix_their_files(tmp_path):
    other = tmp_path / "other.toml"
    other.write_text(COMPRESSOR.read_text())
    result = run(str(COMPRESSOR), str(other), "--theta", "10deg", "--out", str(tmp_path / "out"), "--no-plot", "--json")
    assert result.exit_code == 0, result.stderr
    assert len(json.loads(result.stdout)) == 2
    assert sorted(p.name for p in (tmp_path / "out").iterdir()) == ["compressor_cycle.csv", "other_cycle.csv"]


@pytest.mark.parametrize("args, needle", [
    ([], "--theta is needed"),
    (["--theta", "-1deg"], "--theta must be from 0 deg"),
    (["--theta", "90deg"], "--theta must be from 0 deg"),
    (["--theta", "89.9deg"], "got 89.9 deg"),
    (["--theta", "3 bar"], "--theta"),
    (["--theta", "20deg", "--crankcase", "3 kg"], "--crankcase"),
    (["--theta", "20deg", "--crankcase", "-1bar"], "--crankcase must be positive"),
    (["--theta", "20deg", "--crankcase", "0bar"], "--crankcase must be positive"),
    (["--theta", "20deg", "--crankcase", "2e4bar"], "--crankcase must be positive and at most"),
    (["--theta", "20deg", "--omega", "-5rpm"], "--omega"),
])
def test_cli_bad_input_exits_2_with_one_line(tmp_path, args, needle):
    result = run(str(COMPRESSOR), *args, "--out", str(tmp_path))
    assert result.exit_code == 2, result.output
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and needle in lines[0] and lines[0].startswith("error:"), result.stderr
    assert "Traceback" not in result.output and result.stdout == ""
    assert list(tmp_path.iterdir()) == []


def test_cli_spec_without_gas_is_named(tmp_path):
    spec = str(CONFIGS / "table1_delta0.toml")
    result = run(spec, "--theta", "20deg", "--out", str(tmp_path))
    assert result.exit_code == 2
    (line,) = result.stderr.strip().splitlines()
    assert line.startswith(f"error: {spec}: ") and "[gas] table" in line
    assert list(tmp_path.iterdir()) == []


def test_cli_json_run_does_not_load_matplotlib():
    code = ("import sys; from swash.cli import make_app\n"
            f"sys.argv = ['swash', 'cycle', {str(COMPRESSOR)!r}, '--theta', '20deg', '--json']\n"
            "try:\n    make_app(('cycle',))()\nexcept SystemExit:\n    pass\n"
            "print('MODULES', 'matplotlib' in sys.modules)")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT, check=False)
    assert done.stdout.strip().splitlines()[-1] == "MODULES False", done.stderr


def test_figure_shows_the_loop_and_the_means(design):
    from swash.plots.cycle import figure

    (r,) = cycle(design, "20deg")
    fig = figure(r, "test design")
    pv, moment, torque = fig.axes
    assert pv.get_xlabel() == "cylinder volume V [cm³]" and "[bar]" in pv.get_ylabel()
    loop = pv.get_lines()[0]
    assert np.allclose(loop.get_xdata(), r.volume * 1e6) and np.allclose(loop.get_ydata(), r.pressure / 1e5)
    for ax, mean in ((moment, r.mean_moment), (torque, r.mean_torque)):
        dashed = [line for line in ax.get_lines() if line.get_linestyle() == "--"]
        assert len(dashed) == 1 and np.allclose(dashed[0].get_ydata(), mean)
        assert ax.get_xlim() == (0.0, 360.0)
    assert "test design" in fig._suptitle.get_text() and "6.5 bar" in fig._suptitle.get_text()
