"""Every failure reason swash writes is one code of one table, documented in the README, and each verdict
gives only its own codes."""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np

from swash.analyses import reasons
from swash.analyses.check import check, failure_words
from swash.analyses.envelope import Envelope
from swash.io.spec_files import load_spec
from swash.model.gas_load import GasLoad

from support import CONFIGS, table1

README = (Path(__file__).resolve().parents[1] / "README.md").read_text(encoding="utf-8")
RPM = math.pi / 30


def test_every_verdict_code_is_in_the_table_and_in_the_readme():
    documented = set(re.findall(r"`([a-z_-]+)`", README))
    for codes in (reasons.CHECK, reasons.CONTROL, reasons.SAMPLE, reasons.CELL):
        assert set(codes) <= set(reasons.REASONS)
        assert set(codes) <= documented, set(codes) - documented
    assert set(reasons.REASONS) == set(reasons.CHECK + reasons.CONTROL + reasons.SAMPLE + reasons.CELL)


def test_a_moment_that_outweighs_spring_and_gas_leaves_no_rest_angle():
    """At ω = 0 the net moment k (θ̄ − θ) + M_gas(θ) + F of the compressor with F = −1000 N·m is negative at
    every angle of 0-89.9° (the averaged gas moment on a fine grid): the plate rests nowhere."""
    d = load_spec(CONFIGS / "compressor.toml").to_design().with_values(moment=-1000.0)
    theta = np.linspace(0.0, math.radians(89.9), 2001)
    net = d.k * (d.theta_bar - theta) + GasLoad.of(d).moment(theta) + d.moment
    assert np.all(net < 0.0)
    assert np.any(net - d.moment < 0.0) and np.any(net - d.moment > 0.0)  # without F it rests (check passes it)
    (r,) = check([d], Envelope(0.0, 3000 * RPM, 0.0, math.radians(20)))
    assert not r.passed and r.reason == "no_rest" and r.fail_theta is None
    assert failure_words(r.as_dict() | {"envelope": {}}).startswith("no rest angle")


def test_check_gives_only_its_own_codes_over_random_designs():
    rng = np.random.default_rng(7)
    designs = [table1(lam, 1, k=k, theta_bar=tb, moment=m) for lam, k, tb, m in zip(
        rng.uniform(0.5, 1.5, 200), rng.uniform(0.5, 5.0, 200), rng.uniform(0.0, 0.6, 200), rng.uniform(-6.0, 6.0, 200))]
    got = {r.reason for r in check(designs, Envelope(0.0, 3000 * RPM, 0.0, math.radians(30)))}
    assert got - {None} <= set(reasons.CHECK) and len(got - {None}) >= 2
