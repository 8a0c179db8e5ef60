"""One regression test per failure a hostile trial found (values silently wrong, tracebacks,
hangs, misleading results, files and messages), each against what the input means."""

from __future__ import annotations

import json
import math
import os
import signal
import subprocess
import sys
import time
import tracemalloc
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from swash import api
from swash.cli import make_app
from swash.io.spec_files import load_spec

from support import CONFIGS, ROOT, table1

APP = make_app()
RPM = math.pi / 30.0
DELTA0 = str(CONFIGS / "table1_delta0.toml")
DELTA1 = str(CONFIGS / "table1_delta1.yaml")
FOLLOWERS = str(CONFIGS / "table1_followers.toml")
BASE = ('name = "t"\nmG = 0.5\nrho = 1.5e-4\nr = 0.035\nlambda = 1.0\ndelta = 0\nc = 0.2\nk = 2\n'
        'theta_bar = "20 deg"\n')


def run(*args: str, input: str | None = None):
    return CliRunner().invoke(APP, list(args), input=input)


def spec_file(tmp_path, text: str, name: str = "s.toml") -> str:
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return str(path)


def refused(result, *needles: str) -> None:
    assert result.exit_code == 2, result.output
    assert "Traceback" not in result.output and result.stdout == ""
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and all(n in lines[0] for n in needles), lines


# -- 1. values that were silently wrong -------------------------------------------------

def test_a_typographic_minus_is_a_minus(tmp_path):
    spec = load_spec(spec_file(tmp_path, BASE.replace('"20 deg"', '"\u221220 deg"')))
    assert spec.theta_bar == pytest.approx(-math.radians(20), rel=1e-15)
    done = run("simulate", DELTA0, "--omega", "300rpm", "--theta0", "\u221210deg", "--t-end", "0.01", "--json")
    assert json.loads(done.stdout)[0]["theta0"] == pytest.approx(-math.radians(10), rel=1e-15)


@pytest.mark.parametrize("line, field", [('r = "3,5 cm"', "`r`"), ('c = "0,2 N*m*s/rad"', "`c`")])
def test_decimal_commas_are_refused(tmp_path, line, field):
    key = line.split(" ")[0]
    text = "\n".join(ln for ln in BASE.splitlines() if not ln.startswith(key + " ")) + "\n" + line + "\n"
    refused(run("dal", spec_file(tmp_path, text)), field, "comma")


def test_yaml_decimal_comma_and_duplicate_keys_are_refused(tmp_path):
    yaml_base = "mG: 0.5\nrho: 1.5e-4\nr: 0.035\ndelta: 0\nc: 0.2\nk: 2\ntheta_bar: 20 deg\n"
    refused(run("dal", spec_file(tmp_path, yaml_base + "lambda: 1,2\n", "a.yaml")), "`lambda`", "comma")
    refused(run("dal", spec_file(tmp_path, yaml_base + "lambda: 1\nmG: 50\n", "b.yaml")), "'mG'", "twice", "line 9")


def test_every_bare_frequency_is_revolutions(tmp_path):
    for text in ("3000 1/min", "3000 min^-1", "3000 rev/min", "50 Hz", "50 1/s"):
        spec = load_spec(spec_file(tmp_path, BASE + f'[operating]\nomega_max = "{text}"\n'))
        assert spec.operating.omega_max == pytest.approx(3000 * RPM, rel=1e-14), text


@pytest.mark.parametrize("line, field", [
    ('lambda = "20 deg"', "`lambda`"), ('theta_bar = "5 %"', "`theta_bar`"), ("mG = true", "`mG`"),
])
def test_dimensionless_fields_refuse_angles_and_angles_refuse_percent(tmp_path, line, field):
    key = line.split(" ")[0]
    text = "\n".join(ln for ln in BASE.splitlines() if not ln.startswith(key + " ")) + "\n" + line + "\n"
    refused(run("dal", spec_file(tmp_path, text)), field)


def test_booleans_are_never_numbers(tmp_path):
    for table in ("[followers]\nn = true\nmP = 0.02\n", "[stops]\nrestitution = true\n", "[load]\nmoment = false\n"):
        refused(run("dal", spec_file(tmp_path, BASE + table)), "boolean")


def test_user_strings_are_shown_verbatim(tmp_path):
    path = spec_file(tmp_path, BASE.replace('name = "t"', 'name = "Compressor [rev B] a [/b] c"'))
    for args in (["dal", path], ["check", path]):
        done = run(*args)
        assert done.exit_code == 0 and "Compressor [rev B] a [/b] c" in done.stdout


def test_convert_says_that_it_scales_the_moment(tmp_path):
    path = spec_file(tmp_path, BASE + "[load]\nmoment = 0.1\n")
    (design,) = [d for d in json.loads(run("convert", path, "--to-delta", "1", "--json").stdout)["designs"] if d["chosen"]]
    source = load_spec(path).to_design()
    a_old = source.rho + source.mG * source.l**2
    a_new = source.rho + source.mG * design["l"] ** 2
    assert design["scale"] == pytest.approx(a_new / a_old, rel=1e-14)
    assert design["moment"] == pytest.approx(0.1 * a_new / a_old, rel=1e-14)
    assert "external moment are scaled by A_new/A_old" in run("convert", path, "--to-delta", "1", "-o",
                                                              str(tmp_path / "t.toml")).stdout


# -- 2. tracebacks ---------------------------------------------------------------------

def test_tolerance_varying_damping_alone():
    done = run("tolerance", DELTA0, "--vary", "c=10%", "--samples", "500", "--json")
    assert done.exit_code == 0, done.output
    (doc,) = json.loads(done.stdout)
    assert doc["sensitivity"][0]["field"] == "c" and doc["failures"] == 0


@pytest.mark.parametrize("change, needle", [
    (("lambda = 1.0", "lambda = 1e300"), "`lambda`"),
    (("r = 0.035", "r = 1e-320"), "`r`"),
    (("theta_bar = \"20 deg\"\n", "theta_bar = \"20 deg\"\n[followers]\nn = 7\nmP = 0.02\nbore = 1e200\n"),
     "`followers.bore`"),
])
def test_magnitudes_outside_the_physical_domain_are_refused(tmp_path, change, needle):
    text = BASE.replace(*change)
    assert text != BASE
    refused(run("check", spec_file(tmp_path, text)), needle, "must be")


def test_option_magnitudes_outside_the_domain_are_refused(tmp_path):
    refused(run("dal", DELTA0, "--lambda", "0.5:1e300:1e299"), "--lambda")
    profile = tmp_path / "p.csv"
    profile.write_text("t,rpm\n0,0\n1,1e300\n")
    refused(run("simulate", DELTA0, "--omega-profile", str(profile)), "line 3")
    refused(run("simulate", DELTA0, "--omega", "1e300rpm"), "--omega")


def test_wrong_types_and_deep_nesting_in_specs(tmp_path):
    refused(run("bifurcate", spec_file(tmp_path, BASE + '[sweep]\nparam = ["omega"]\n')), "`sweep.param`")
    refused(run("dal", spec_file(tmp_path, "a = " + "[" * 3000 + "]" * 3000 + "\n")), "nested too deeply")


def test_an_unexpected_error_is_reported_as_a_bug(monkeypatch):
    def broken(*args, **kwargs):
        raise ZeroDivisionError("an invented bug")

    monkeypatch.setattr(api, "dal", broken)
    done = run("dal", DELTA0)
    assert done.exit_code == 3 and "Traceback" not in done.output
    assert "bug" in done.stderr and "swash dal" in done.stderr and "ZeroDivisionError" in done.stderr


# -- 3. hangs and blow-ups ------------------------------------------------------------

def test_heavy_damping_runs_on_the_stiff_method_and_is_right():
    from scipy.integrate import solve_ivp

    from swash.analyses.simulation import simulate
    from swash.model.plate import PlateSystem
    from swash.analyses.speed_profile import SpeedProfile

    d = table1(1.0, 0, c=20.0)
    t0 = time.perf_counter()
    (r,) = simulate([d], SpeedProfile.constant(1000 * RPM), theta0=[0.1], t_end=5.0, samples=51)
    assert time.perf_counter() - t0 < 5.0 and r.integrator == "rodas"
    b, zero = PlateSystem([d], np.array([0]), SpeedProfile.constant(1000 * RPM)), np.zeros(1, dtype=int)
    ref = solve_ivp(lambda t, y: b.rhs(np.array([t]), y[None], zero)[0], (0, 5.0), [0.1, 0.0], method="Radau",
                    t_eval=r.t, rtol=1e-12, atol=1e-14, jac=lambda t, y: b.jac(np.array([t]), y[None], zero)[0])
    assert np.max(np.abs(r.theta - ref.y[0])) < 1e-6  # rtol 1e-8 on angles of 0.1-0.2 rad


@pytest.mark.parametrize("args, needle", [
    (["--rtol", "0.9"], "--rtol"), (["--atol", "1"], "--atol"), (["--t-end", "1e300"], "--t-end"),
    (["--t-end", "2 kg"], "--t-end"), (["--ramp-time", "2"], "--ramp-time"), (["--theta0", "5e5"], "--theta0"),
])
def test_simulation_options_are_bounded(args, needle):
    refused(run("simulate", DELTA0, "--omega", "300rpm", *args), needle)


def test_starting_outside_the_model_with_followers_is_refused():
    refused(run("simulate", FOLLOWERS, "--omega", "300rpm", "--theta0", "50rad"), "--theta0", "89.9")


def test_a_run_that_would_never_finish_is_refused():
    refused(run("simulate", DELTA0, "--omega", "6000rpm", "--t-end", "1e5"), "integration steps")


def test_t_end_takes_units():
    done = run("simulate", DELTA0, "--omega", "300rpm", "--t-end", "20 ms", "--json")
    assert done.exit_code == 0 and json.loads(done.stdout)[0]["t_end"] == pytest.approx(0.02, rel=1e-15)


def test_a_large_grid_draws_a_summary_and_no_plot_draws_nothing(tmp_path):
    done = run("simulate", DELTA0, "--omega", "300rpm", "--theta0", "0deg:30deg:0.5deg", "--t-end", "0.02",
               "--no-plot", "--out", str(tmp_path))
    assert done.exit_code == 0 and sorted(p.name for p in tmp_path.iterdir()) == ["trajectory.csv"]
    from swash.plots.simulation import MAX_LINES, drawn_runs

    assert len(drawn_runs(list(range(61)))) == MAX_LINES


def test_a_huge_tolerance_study_streams_in_flat_memory():
    """10^12 samples in blocks of 4096: the tasks are made one at a time (never a list of 2.4e8) and three
    blocks run in the memory of one (the blocks' size does not change what streaming proves: less is quicker)."""
    from swash.analyses.tolerance import tolerance
    from swash.analyses.tolerance.runner import _tasks
    from swash.analyses.tolerance.sampling import Plan
    from swash.io.options import variations

    block = 4096
    plan = Plan(table1(), (), None, 10**12, 0, block)
    tasks = _tasks(plan, 1)
    assert next(tasks) == (0,) and next(tasks) == (1,)

    class Enough(Exception):
        pass

    def stop_after_three_blocks(done, total):
        if done >= 3 * block:
            raise Enough

    spec = load_spec(DELTA0)
    design = spec.to_design()
    tracemalloc.start()
    with pytest.raises(Enough):
        tolerance(design, variations(["k=5%"], design, "normal"), api.envelope(spec), 10**12,
                  progress=stop_after_three_blocks, block_size=block)
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    assert peak < 200e6, peak


# -- 4. wrong or misleading results -------------------------------------------------

def test_equilibria_beyond_half_a_turn_are_found(tmp_path):
    (r,) = api.simulate(load_spec(spec_file(tmp_path, BASE + "[load]\nmoment = 10\n")), "1000rpm")
    assert r.summary.settled and math.degrees(r.summary.equilibrium) == pytest.approx(195.23, abs=0.01)


def test_a_fold_below_the_envelope_is_reported_as_such():
    done = run("check", DELTA1, "--omega", "600rpm:1500rpm", "--theta", "0deg:60deg", "--json")
    (doc,) = json.loads(done.stdout)
    assert doc["reason"] == "fold" and doc["critical_speed"] / RPM == pytest.approx(550.104, abs=1e-3)
    table = run("check", DELTA1, "--omega", "600rpm:1500rpm", "--theta", "0deg:60deg").stdout
    assert "no operating" in table and "550.104" in table
    narrow = run("check", DELTA1, "--omega", "600rpm:1500rpm").stdout  # it also left 0-30° below 600 rpm
    assert "no operating" in narrow and "550.104" in narrow and "42.27" in narrow


def test_every_angle_an_equilibrium_is_one_line_not_a_scan_of_branch_points(tmp_path):
    diagram = api.bifurcate(load_spec(spec_file(tmp_path, BASE.replace("k = 2", "k = 0"))), "omega")
    assert diagram.degenerate == (0.0,) and diagram.special_points == ()
    lam = 1.0 / (diagram.design.rho + diagram.design.mG * diagram.design.l**2) * (diagram.design.mG * diagram.design.r
                                                                                  * diagram.design.l)
    thetas = sorted(round(float(np.mean(b.y[:, 0])), 9) for b in diagram.branches)
    assert thetas == pytest.approx(sorted([-math.pi, math.pi, 0.0, math.acos(lam), -math.acos(lam)]), abs=1e-9)


def test_an_empty_diagram_says_so(tmp_path):
    path = spec_file(tmp_path, BASE.replace("k = 2", "k = 1e-3") + "[load]\nmoment = 100\n")
    done = run("bifurcate", path, "--param", "omega", "--out", str(tmp_path / "o"))
    assert done.exit_code == 0 and "no equilibrium found" in done.stderr


def test_grids_and_round_trips_print_as_written(tmp_path):
    rows = json.loads(run("dal", DELTA0, "--lambda", "0.9:1.1:0.1", "--json").stdout)
    assert [r["lambda"] for r in rows] == [0.9, 1.0, 1.1]
    there, back = tmp_path / "one.toml", tmp_path / "two.toml"
    assert run("convert", DELTA0, "--to-delta", "1", "-o", str(there)).exit_code == 0
    assert run("convert", str(there), "--to-delta", "0", "-o", str(back)).exit_code == 0
    assert "c = 0.2\n" in back.read_text() and "k = 2.0\n" in back.read_text()


def test_an_undamped_run_says_there_is_no_settling(tmp_path):
    done = run("simulate", spec_file(tmp_path, BASE.replace("c = 0.2", "c = 0")), "--omega", "300rpm", "--json")
    assert "undamped" in json.loads(done.stdout)[0]["t_end_source"]


def test_a_run_stopped_at_the_limit_ends_on_it(tmp_path):
    heavy = spec_file(tmp_path, Path(FOLLOWERS).read_text().replace('mP = "20 g"', 'mP = "60 g"'))
    (row,) = json.loads(run("simulate", heavy, "--omega", "3000rpm", "--t-end", "0.5", "--json").stdout)
    assert row["status"] == "model limit" and abs(row["final_theta"]) == pytest.approx(math.radians(89.9), rel=1e-12)


# -- 5. files and messages -------------------------------------------------------------

def test_two_specs_of_one_file_name_are_refused_everywhere(tmp_path):
    (tmp_path / "a").mkdir()
    (tmp_path / "b").mkdir()
    one = spec_file(tmp_path / "a", Path(DELTA1).read_text(), "x.yaml")
    two = spec_file(tmp_path / "b", Path(DELTA1).read_text(), "x.yaml")
    out = tmp_path / "out"
    refused(run("check", one, two, "--theta", "0deg:60deg", "--suggest", "--out", str(out)), "share the file name")
    refused(run("bifurcate", one, two, "--out", str(out)), "share the file name")
    assert not out.exists()


def test_a_failed_figure_leaves_no_table_and_names_the_output(tmp_path, monkeypatch):
    import swash.io.writers as writers

    def failing(fig):
        def write(tmp):
            raise OSError(28, "No space left on device", str(tmp))

        return write

    monkeypatch.setattr(writers, "png_writer", failing)
    out = tmp_path / "out"
    done = run("bifurcate", DELTA0, "--param", "omega", "--out", str(out))
    assert done.exit_code == 2 and "bifurcation.png" in done.stderr and ".bifurcation.png." not in done.stderr
    assert list(out.iterdir()) == []


@pytest.mark.slow
def test_sigterm_removes_half_written_files(tmp_path):
    env = dict(os.environ, PYTHONPATH=str(ROOT / "src"))
    out = tmp_path / "out"
    proc = subprocess.Popen([sys.executable, "-m", "swash", "simulate", DELTA0, "--omega", "800rpm", "--theta0",
                             "-40deg:60deg:0.1deg", "--t-end", "0.3", "--out", str(out)],
                            env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.time() + 30
    while time.time() < deadline and not (out.exists() and any(out.iterdir())):
        time.sleep(0.05)
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=30)
    assert proc.returncode == 143 and "terminated" in err
    assert not out.exists() or list(out.iterdir()) == []


def test_byte_order_marks_are_no_part_of_a_key(tmp_path):
    spec = tmp_path / "bom.toml"
    spec.write_bytes(b"\xef\xbb\xbf" + BASE.encode())
    assert run("dal", str(spec)).exit_code == 0
    profile = tmp_path / "p.csv"
    profile.write_bytes(b"\xef\xbb\xbft,rpm\r\n0,0\r\n0.5,300\r\n")
    done = run("simulate", DELTA0, "--omega-profile", str(profile), "--t-end", "0.6", "--json")
    assert done.exit_code == 0 and json.loads(done.stdout)[0]["omega_final"] == pytest.approx(300 * RPM)


def test_sweep_table_errors_name_the_table(tmp_path):
    path = spec_file(tmp_path, BASE + '[sweep]\nparam = "omega"\nrange = "10 rpm:5 rpm"\n')
    refused(run("bifurcate", path), "[sweep] range")
    assert "--range" not in run("bifurcate", path).stderr


def test_version_and_ignored_options():
    done = run("--version")
    assert done.exit_code == 0 and done.stdout.startswith("swash ")
    refused(run("bifurcate", DELTA0, "--param", "omega", "--omega", "300rpm"), "--omega")
    refused(run("simulate", DELTA0, "--omega", "300rpm", "--ramp-time", "1"), "--ramp-time")


def test_no_numerical_warning_reaches_the_user(tmp_path):
    path = spec_file(tmp_path, BASE.replace("k = 2", "k = 1e-3"))
    for args in (["check", path, "--omega", "0rpm:6000rpm"], ["bifurcate", path, "--param", "omega", "--out",
                                                              str(tmp_path / "o")]):
        done = run(*args)
        assert "Warning" not in done.stderr, done.stderr
