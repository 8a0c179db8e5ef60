"""The figures show what the analyses computed: lines, markers and labels read back from the Figure."""

from __future__ import annotations

import io
import math

import numpy as np
import pytest

from swash import api, load_spec
from swash.analyses.simulation import simulate
from swash.analyses.speed_profile import SpeedProfile
from swash.plots.bifurcation import plot_bifurcation
from swash.plots.common import displacement_cc
from swash.plots.map import plot_map
from swash.plots.simulation import plot_trajectories
from swash.plots.tolerance import plot_histogram

from support import CONFIGS, table1

RPM = math.pi / 30.0


def rendered(fig) -> np.ndarray:
    """The figure as an RGBA image (rendered by Agg, as the PNG writer does)."""
    from matplotlib.image import imread

    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=50)
    buffer.seek(0)
    return imread(buffer)


def not_blank(image: np.ndarray) -> bool:
    return float(image[..., :3].std()) > 0.05


@pytest.fixture(scope="module")
def fig7():
    return api.bifurcate(load_spec(CONFIGS / "paper" / "fig7.toml"))


def test_bifurcation_figure_draws_every_branch_and_marks_every_fold(fig7):
    fig = plot_bifurcation(fig7, "Fig. 7")
    ax = fig.axes[0]
    assert ax.get_xlabel() == "ω [rpm]" and ax.get_ylabel() == "swash angle θ [deg]"
    curves = [line for line in ax.get_lines() if line.get_marker() in ("None", None, "")
              and line.get_transform() == ax.transData]  # not the reference lines (axvline) at the operating speeds
    drawn = {(round(float(x), 6), round(float(y), 6), line.get_linestyle() == "-")
             for line in curves for x, y in zip(line.get_xdata(), line.get_ydata())}
    computed = {(round(float(p) / RPM, 6), round(math.degrees(float(t)), 6))
                for b in fig7.branches for p, t in zip(b.param, b.y[:, 0])}
    assert {(x, y) for x, y, _ in drawn} == computed
    stable = {(round(float(p) / RPM, 6), round(math.degrees(float(t)), 6))
              for b in fig7.branches for p, t, s in zip(b.param, b.y[:, 0], b.stable) if s}
    # a solid segment joins stable points (its end may touch the first unstable one)
    solid_points = [(x, y) for x, y, solid in drawn if solid]
    assert sum(p in stable for p in solid_points) >= len(solid_points) - 2 * len(fig7.branches)
    marks = sorted((round(float(x), 3), round(float(y), 3))
                   for m in ax.get_lines() if m.get_marker() == "o" for x, y in zip(m.get_xdata(), m.get_ydata()))
    assert marks == sorted((round(s.param / RPM, 3), round(math.degrees(s.y[0]), 3)) for s in fig7.special_points)
    legend = [t.get_text() for t in fig.legends[0].get_texts()]
    assert legend[:3] == ["stable", "unstable", "default window θ 0°-30°"]
    assert legend[3].startswith("fold (saddle-node) at 494.114 rpm (") and "550.104 rpm" in legend[3]
    assert "608.817 rpm" in legend[3] and not ax.texts  # listed below the axes, not labelled on the curves
    assert not_blank(rendered(fig))


def test_bifurcation_figure_shows_displacement_with_a_bore():
    spec = load_spec(CONFIGS / "table1_followers.toml")
    fig = plot_bifurcation(api.bifurcate(spec, "omega", theta="-10deg:60deg"), "followers")
    ax = fig.axes[0]
    (secondary,) = ax.child_axes
    assert secondary.get_ylabel() == "displacement [cm³/rev]"
    d = spec.to_design()
    forward = secondary._functions[0]
    assert float(forward(30.0)) == pytest.approx(float(displacement_cc(math.radians(30), d.n, d.bore, d.r)), rel=1e-12)
    assert float(displacement_cc(math.radians(30), 7, 0.028, 0.035)) == pytest.approx(
        7 * math.pi * 0.028**2 / 4 * 2 * 0.035 * math.tan(math.radians(30)) * 1e6, rel=1e-12)


def test_simulation_figure_draws_the_run_its_speed_and_the_lost_branch():
    d = table1(1.0, 1)
    (run,) = simulate([d], SpeedProfile.ramp(0.0, 700 * RPM, 2.0), t_end=2.5, samples=501)
    fig = plot_trajectories([run], "ramp")
    ax_t, ax_p, ax_w = fig.axes[:3]
    theta_line = ax_t.get_lines()[0]
    assert np.allclose(theta_line.get_ydata(), np.degrees(run.theta)) and np.allclose(theta_line.get_xdata(), run.t)
    assert np.allclose(ax_w.get_lines()[0].get_ydata(), run.omega / RPM)
    assert ax_w.get_ylabel() == "ω [rpm]" and ax_t.get_ylabel() == "θ [deg]" and ax_p.get_xlabel() == "θ [deg]"
    labels = [line.get_label() for line in ax_t.get_lines()]
    lost = [line for line in ax_t.get_lines() if line.get_label().startswith("equilibrium branch lost")]
    assert len(lost) == 1 and lost[0].get_xdata()[0] == pytest.approx(run.summary.branch_lost_time)
    (eq_line,) = [line for line in ax_t.get_lines() if line.get_label().startswith("predicted equilibrium at the final ω")]
    assert eq_line.get_label() in labels
    assert eq_line.get_ydata()[0] == pytest.approx(math.degrees(run.summary.equilibrium))
    assert not_blank(rendered(fig))


def test_simulation_figure_of_a_grid_has_a_colour_scale():
    d = table1(1.0, 0)
    runs = simulate([d], SpeedProfile.constant(300 * RPM), theta0=[0.1, 0.2, 0.3], t_end=0.2, samples=101)
    fig = plot_trajectories(runs, "grid")
    ax_t = fig.axes[0]
    run_lines = [line for line in ax_t.get_lines() if line.get_label().startswith("_")]
    assert len(run_lines) >= 3
    assert any(ax.get_ylabel() == "θ(0) [deg]" for ax in fig.axes)


def test_map_figure_shades_the_grid_and_draws_folds_cusps_and_the_dal_line():
    smap = api.stability_map(load_spec(CONFIGS / "table1_delta1.yaml"), "lambda:0.5:1.5", "omega:0rpm:1500rpm", grid=41)
    fig = plot_map(smap, "map")
    ax = fig.axes[0]
    from matplotlib.collections import QuadMesh

    from swash.plots.map import EDGE_COLOR

    (mesh,) = [c for c in ax.collections if isinstance(c, QuadMesh)]
    cells = np.ma.filled(np.asarray(mesh.get_array(), dtype=float).reshape(41, 41), np.nan)
    shown = np.isfinite(cells)  # below omega_min; above it the exact edge shades (omega_min = 0 here)
    assert np.array_equal(cells[shown], smap.grid.passed.astype(float)[shown])
    solid = [line for line in ax.get_lines() if line.get_linestyle() == "-" and line.get_marker() in ("None", None, "")
             and line.get_color() != EDGE_COLOR]
    assert len(solid) == len(smap.folds.curves) == 2
    dashed = [line for line in ax.get_lines() if line.get_linestyle() == "--"]
    assert len(dashed) == len(smap.dal_one) == 1
    assert np.allclose(dashed[0].get_xdata(), smap.dal_one[0].x)
    (cusp,) = [line for line in ax.get_lines() if line.get_marker() == "^"]
    assert cusp.get_xdata()[0] == pytest.approx(0.7416, abs=1e-4)
    assert cusp.get_ydata()[0] == pytest.approx(536.8, abs=0.05)
    assert ax.get_xlabel() == "λ" and ax.get_ylabel() == "ω [rpm]"
    assert not_blank(rendered(fig))


def test_tolerance_histogram_counts_every_sample_and_marks_the_nominal():
    spec = load_spec(CONFIGS / "table1_delta1.yaml")
    result = api.tolerance(spec, ["k=10%", "mG=2%"], samples=3000, seed=2, omega="0rpm:520rpm", theta="0deg:60deg")
    fig = plot_histogram(result, "tolerance")
    ax = fig.axes[0]
    heights = sum(p.get_height() for p in ax.patches)
    inside = int(result.hist_pass[1:-1].sum() + result.hist_fail[1:-1].sum())
    assert heights == inside and inside <= result.samples
    (nominal,) = [line for line in ax.get_lines() if line.get_label().startswith("nominal")]
    assert nominal.get_xdata()[0] == pytest.approx(result.nominal_dal)
    assert ax.get_xlabel() == "dimensionless arm length Λδ"
    assert not_blank(rendered(fig))


@pytest.mark.parametrize("name", ["$x_1$ pump", "$a__b$ rev", "50 $ per part $", r"$\frob$ {braces}"])
def test_names_are_shown_verbatim_in_figures(fig7, name):
    fig = plot_bifurcation(fig7, name)
    rendered(fig)  # mathtext would fail on "$a__b$" (double subscript) or "$\frob$" (unknown symbol)
    title = fig.axes[0].title
    shown, is_math = title._preprocess_math(title.get_text())
    assert not is_math and shown.startswith(name)
