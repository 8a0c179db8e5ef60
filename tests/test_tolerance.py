"""`swash tolerance`: Monte Carlo statistics, reproducibility across workers and Dask, the CLI contract."""

from __future__ import annotations

import csv
import json
import math
import sys

import numpy as np
import pytest
import typer
from typer.testing import CliRunner

from swash import api
from swash.analyses.check import check
from swash.analyses.reasons import NON_PHYSICAL_SAMPLE
from swash.analyses.tolerance import CSV_COLUMNS, Plan, draw, sample_columns, tolerance, wilson_interval
from swash.cli.tolerance import command as tolerance_command
from swash.io.options import variations as parse_variations
from swash.io.spec_files import load_spec
from swash.model import dal_value
from swash.model.dal import dal_of as dal_of_fields

from support import CONFIGS

DELTA0 = str(CONFIGS / "table1_delta0.toml")
DELTA1 = str(CONFIGS / "table1_delta1.yaml")
FOLLOWERS = str(CONFIGS / "table1_followers.toml")
RPM = math.pi / 30.0
NEAR_FOLD = ((0.0, 520 * RPM), (0.0, math.radians(60.0)))
"""The δ = 1 design (fold at 550 rpm, 42°) run up to 520 rpm in a 0-60° window: it passes, narrowly."""

app = typer.Typer(pretty_exceptions_enable=False)
app.command("tolerance")(tolerance_command)


@app.command()
def other() -> None:
    """A second command, so that `tolerance` is addressed by name as in the real app."""


def run_cli(*args: str):
    return CliRunner().invoke(app, ["tolerance", *args])


def case(path: str, texts: list[str], envelope=(None, None), distribution: str = "normal"):
    spec = load_spec(path)
    design = spec.to_design()
    return design, parse_variations(texts, design, distribution), api.envelope(spec, *envelope)


def all_columns(design, variations, samples: int, seed: int, block_size: int) -> dict:
    """Every sample at once, from the same streams (for oracles; the module never does this)."""
    plan = Plan(design, variations, None, samples, seed, block_size)
    parts = [draw(plan, b, plan.block_length(b)) for b in range(plan.blocks)]
    u = {name: np.concatenate([p[name] for p in parts]) for name in parts[0]}
    return sample_columns(design, variations, u, samples)


def dal_of(cols):
    return dal_of_fields(*(cols[k] for k in ("mG", "rho", "r", "l", "delta")))


def critical_k(design, env) -> float:
    """The spring below which the near-fold design fails, by bisection on the scalar check."""
    lo, hi = 1.0, design.k
    assert not check([design.with_values(k=lo)], env)[0].passed and check([design], env)[0].passed
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if check([design.with_values(k=mid)], env)[0].passed else (mid, hi)
    return 0.5 * (lo + hi)


def test_no_samples_is_an_error_naming_them():
    """No block to summarise: the run says so instead of failing on a missing accumulator."""
    design, variations, env = case(DELTA0, ["mG=1%"], (None, None))
    with pytest.raises(ValueError, match="samples must be at least 1; got 0"):
        tolerance(design, variations, env, 0)


@pytest.mark.parametrize("path, envelope", [(DELTA0, (None, None)), (DELTA1, (None, None)), (DELTA1, NEAR_FOLD)])
def test_zero_spread_is_the_nominal_design(path, envelope):
    design, variations, env = case(path, ["mG=0%", "k=0 N*m/rad", "theta_bar=0deg:uniform"], envelope)
    res = tolerance(design, variations, env, 3000, seed=5)
    verdict = check([design], env)[0]
    nominal = dal_value(design)
    assert res.dal["std"] == 0.0 and res.dal["count"] == 3000
    assert all(res.dal[k] == pytest.approx(nominal, rel=1e-15) for k in ("mean", "p01", "p50", "p99", "min", "max"))
    assert res.fail_fraction == (0.0 if verdict.passed else 1.0)
    assert res.nominal_passed == verdict.passed and res.nominal_reason == verdict.reason
    if not verdict.passed:
        assert res.reasons[verdict.reason] == 3000
    assert all(s.sensitivity == 0.0 for s in res.sensitivity)


@pytest.mark.slow
def test_failure_fraction_converges_to_the_exact_probability():
    # only k varies and failure is k < k_crit, so the exact fail probability is Φ((k_crit − k0)/s)
    design, variations, env = case(DELTA1, ["k=10%"], NEAR_FOLD)
    exact = 0.5 * math.erfc(-(critical_k(design, env) - design.k) / (0.1 * design.k) / math.sqrt(2.0))
    assert 0.1 < exact < 0.2
    widths = []
    for seed, n in ((11, 4_096), (12, 16_384), (13, 65_536)):
        res = tolerance(design, variations, env, n, seed=seed, block_size=8192)
        lo, hi = res.fail_ci
        assert lo <= exact <= hi, (n, res.fail_fraction, exact)
        assert res.reasons["fold"] == res.failures
        widths.append(hi - lo)
    assert widths[0] / widths[1] == pytest.approx(2.0, rel=0.1)
    assert widths[1] / widths[2] == pytest.approx(2.0, rel=0.1)


def test_wilson_interval():
    assert wilson_interval(5, 10) == pytest.approx((0.236593, 0.763407), abs=1e-6)
    lo, hi = wilson_interval(0, 10)
    assert lo == 0.0 and hi == pytest.approx(0.277533, abs=1e-6)


@pytest.mark.slow
def test_same_seed_same_numbers_whatever_the_arrangement():
    texts = ["k=10%", "mG=1%", "theta_bar=1deg:uniform", "rho=5%"]
    design, variations, env = case(DELTA1, texts, NEAR_FOLD)
    kw = dict(seed=7, block_size=1024)
    n = 9_000  # nine blocks, the last one short
    reference = tolerance(design, variations, env, n, **kw)
    assert 0 < reference.failures < n
    _, shuffled, _ = case(DELTA1, texts[::-1], NEAR_FOLD)
    for other in (
        tolerance(design, variations, env, n, blocks_per_task=3, **kw),
        tolerance(design, variations, env, n, workers=2, blocks_per_task=2, **kw),
        tolerance(design, shuffled, env, n, **kw),
    ):
        assert other.as_dict() == reference.as_dict()
        assert np.array_equal(other.hist_pass, reference.hist_pass) and np.array_equal(other.hist_fail, reference.hist_fail)
    assert tolerance(design, variations, env, n, seed=8, block_size=1024).as_dict() != reference.as_dict()


@pytest.mark.slow
def test_dask_cluster_gives_the_local_numbers():
    distributed = pytest.importorskip("dask.distributed")
    design, variations, env = case(DELTA1, ["k=10%", "mG=1%:uniform"], NEAR_FOLD)
    local = tolerance(design, variations, env, 12_000, seed=3, block_size=2048)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, host="127.0.0.1", processes=True,
                                  dashboard_address=None) as cluster:
        remote = tolerance(design, variations, env, 12_000, seed=3, block_size=2048, scheduler=cluster.scheduler_address)
    assert remote.as_dict() == local.as_dict() and 0 < local.failures
    assert np.array_equal(remote.hist_fail, local.hist_fail)


def test_streamed_statistics_match_the_whole_sample():
    design, variations, env = case(DELTA0, ["mG=5%", "l=0.5mm", "rho=10%:uniform"])
    n = 30_000
    res = tolerance(design, variations, env, n, seed=2, block_size=4096)
    dal = dal_of(all_columns(design, variations, n, 2, 4096))
    std = float(np.std(dal, ddof=1))
    assert res.dal["mean"] == pytest.approx(float(dal.mean()), rel=1e-12)
    assert res.dal["std"] == pytest.approx(std, rel=1e-9)
    assert (res.dal["min"], res.dal["max"]) == (float(dal.min()), float(dal.max()))
    for key, q in (("p01", 0.01), ("p50", 0.5), ("p99", 0.99)):
        assert res.dal[key] == pytest.approx(float(np.quantile(dal, q)), abs=3e-3 * std)


@pytest.mark.slow
def test_sensitivity_ranks_the_field_that_drives_failures_first():
    design, variations, env = case(DELTA1, ["mG=0.1%", "k=10%", "c=20%"], NEAR_FOLD)
    res = tolerance(design, variations, env, 20_000, seed=1, block_size=4096)
    first, *rest = res.sensitivity
    assert first.field == "k" and first.sensitivity < -0.5  # a softer spring folds earlier
    assert first.fail_fraction_low > 0.3 and first.fail_fraction_high < 0.01
    assert all(abs(s.sensitivity) < 0.05 for s in rest)
    # the ranking follows the spreads: make mG's spread large and k's tiny, and mG leads
    _, swapped, _ = case(DELTA1, ["mG=10%", "k=0.1%"], NEAR_FOLD)
    assert tolerance(design, swapped, env, 20_000, seed=1, block_size=4096).sensitivity[0].field == "mG"


def test_non_physical_samples_fail_and_are_counted():
    n, block = 20_000, 4096
    design, variations, env = case(DELTA0, ["mG=100%", "theta_bar=80deg:uniform"])
    res = tolerance(design, variations, env, n, seed=4, block_size=block)
    cols = all_columns(design, variations, n, 4, block)
    bad = (cols["mG"] <= 0) | (np.abs(cols["theta_bar"]) >= math.pi / 2)
    assert 0.2 < bad.mean() < 0.35
    assert res.reasons[NON_PHYSICAL_SAMPLE] == int(bad.sum()) and res.failures >= int(bad.sum())
    assert res.dal["count"] == n - int(bad.sum()) and res.dal["min"] > 0
    lo, hi = res.fail_ci
    assert lo <= res.fail_fraction <= hi


@pytest.mark.slow
def test_cli_json_and_files(tmp_path):
    result = run_cli(DELTA1, "--vary", "k=10%", "--vary", "mG=0.5 %", "--vary", "l=0.2mm:uniform", "--samples", "3000",
                     "--seed", "9", "--omega", "0rpm:520rpm", "--theta", "0deg:60deg", "--out", str(tmp_path), "--json")
    assert result.exit_code == 0, result.output
    assert result.stderr == ""  # no progress bar off a terminal
    (doc,) = json.loads(result.stdout)
    assert {"file", "name", "samples", "seed", "envelope", "dal", "fail_fraction", "fail_ci", "reasons", "sensitivity"} <= set(doc)
    assert set(doc["envelope"]) == {"omega_min", "omega_max", "theta_min", "theta_max", "source"}
    assert doc["envelope"]["omega_max"] == pytest.approx(520 * RPM) and "options" in doc["envelope"]["source"]
    assert {"mean", "std", "p01", "p50", "p99", "min", "max"} <= set(doc["dal"])
    assert doc["samples"] == 3000 and doc["seed"] == 9 and 0 < doc["fail_fraction"] < 1
    assert sum(doc["reasons"].values()) == round(doc["fail_fraction"] * 3000)
    assert [s["field"] for s in doc["sensitivity"]][0] == "k"
    with (tmp_path / "tolerance.csv").open() as fh:
        rows = list(csv.reader(fh))
    assert rows[0] == CSV_COLUMNS and [r[0] for r in rows[1:]] == [s["field"] for s in doc["sensitivity"]]
    assert float(rows[1][2]) == pytest.approx(0.2) and rows[3][4] == "uniform"
    assert (tmp_path / "tolerance.png").read_bytes()[:4] == b"\x89PNG"
    again = run_cli(DELTA1, "--vary", "k=10%", "--vary", "mG=0.5 %", "--vary", "l=0.2mm:uniform", "--samples", "3000",
                    "--seed", "9", "--omega", "0rpm:520rpm", "--theta", "0deg:60deg", "--out", str(tmp_path), "--json",
                    "--workers", "2")
    assert json.loads(again.stdout) == [doc]


def test_cli_table_and_default_envelope(tmp_path):
    result = run_cli(FOLLOWERS, "--vary", "mP=2g", "--vary", "moment=0.05 N*m", "--samples", "500", "--out", str(tmp_path))
    assert result.exit_code == 0, result.output
    assert "omega: spec, theta: spec" in result.stdout and "What drives the failures" in result.stdout


@pytest.mark.parametrize(
    "args, needle",
    [
        ([DELTA0, "--vary", "k"], "--vary"),
        ([DELTA0, "--vary", "stiffness=1%"], "allowed: mG, rho, r, l, lambda"),
        ([DELTA0, "--vary", "l=3kg"], "not a length"),
        ([DELTA0, "--vary", "l=abc%"], "--vary"),
        ([DELTA0, "--vary", "mP=1g"], "[followers]"),
        ([DELTA0, "--vary", "k=1%:gauss"], "allowed: normal, uniform"),
        ([DELTA0, "--vary", "k=-1"], "--vary"),
        ([DELTA0, "--vary", "k=1%", "--vary", "k=2%"], "more than once"),
        ([DELTA0, "--vary", "l=1mm", "--vary", "lambda=1%"], "not both"),
        ([DELTA0, "--vary", "moment=5%"], "--vary"),
        ([DELTA0, "--vary", "k=1%", "--samples", "0"], "--samples"),
        ([DELTA0, "--vary", "k=1%", "--workers", "0"], "--workers"),
        ([DELTA0, "--vary", "k=1%", "--seed", "-1"], "--seed"),
        ([DELTA0, "--vary", "k=1%", "--distribution", "lognormal"], "--distribution"),
        ([DELTA0, "--vary", "k=1%", "--omega", "1500rpm:0rpm"], "--omega"),
        ([DELTA0, "--vary", "k=1%", "--theta", "0deg"], "--theta"),
        ([DELTA0, "--vary", "k=1%", "--workers", "2", "--scheduler", "tcp://127.0.0.1:1"], "--scheduler"),
        ([DELTA0], "--vary"),
    ],
)
def test_bad_input_exits_2_naming_the_option(args, needle, tmp_path):
    result = run_cli(*args, "--out", str(tmp_path))
    assert result.exit_code == 2, result.output
    assert needle in result.stderr and "Traceback" not in result.output
    assert result.stdout == "" and not any(tmp_path.iterdir())


def test_scheduler_without_dask_exits_2(monkeypatch, tmp_path):
    monkeypatch.setitem(sys.modules, "dask.distributed", None)
    result = run_cli(DELTA0, "--vary", "k=1%", "--scheduler", "tcp://127.0.0.1:8786", "--out", str(tmp_path))
    assert result.exit_code == 2 and "swash[dask]" in result.stderr and "--scheduler" in result.stderr
