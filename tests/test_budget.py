"""Work that would run for hours is refused before it starts, with the estimate and the option that makes
it smaller; the work that had no need to be dear is cheap (`swash.api.budget`)."""

from __future__ import annotations

import numpy as np
import pytest
from typer.testing import CliRunner

from swash import api
from swash.analyses import equilibria
from swash.cli import make_app
from swash.io.spec_files import load_spec, spec_from_dict
from swash.model import gas_ripple as gr
from swash.model.gas_load import cycle_of

from support import CONFIGS

COMPRESSOR = load_spec(CONFIGS / "compressor.toml")


def run(*args):
    return CliRunner().invoke(make_app(), [str(a) for a in args])


def test_harmonics_of_many_pistons_are_the_multiples_of_n_alone():
    """n = 200: the orders that are not multiples of n are exactly 0 (Σ_i e^{−ikα_i} = 0), and the others are
    the one-cylinder quadrature's, so only those are computed (the cost was n² in the orders)."""
    written = dict(COMPRESSOR.written)
    many = spec_from_dict(written | {"followers": {"n": 200, "mP": "1 g", "bore": "1 mm"},
                                     "gas": written["gas"] | {"clearance": "0.0005 cm^3"}})
    (rev,) = api.cycle(many, theta="20deg", omega="3000rpm")
    d = many.to_design()
    orders = np.arange(1, 4 * 200 + 1)
    full = gr.harmonics(0.3490658503988659, cycle_of(d), d.crankcase, orders)
    got = rev.as_dict()["harmonics"]
    assert [h["order"] for h in got] == orders.tolist()
    assert all(h["moment"] == 0.0 and h["torque"] == 0.0 for h in got if h["order"] % 200)
    assert all(h["moment"] > 0.0 for h in got if not h["order"] % 200)
    for h, fa, ta in zip(got, full.moment_amplitude, full.torque_amplitude):
        assert h["moment"] == pytest.approx(float(fa), rel=1e-12, abs=0) and h["torque"] == pytest.approx(
            float(ta), rel=1e-12, abs=0)


@pytest.mark.parametrize("args, needle", [
    (["simulate", CONFIGS / "compressor.toml", "--omega", "6000rpm", "--t-end", "100"],
     "pulses of the cylinders"),
    (["tolerance", CONFIGS / "compressor.toml", "--vary", "clearance=1%", "--samples", "1000000000000"],
     "make --samples smaller"),
    (["report", CONFIGS / "table1_delta0.toml", "--vary", "l=1%", "--samples", "1000000000000"],
     "make --samples smaller"),
    (["map", CONFIGS / "compressor.toml", "--x", "crankcase:4bar:9bar", "--y", "omega:0rpm:9000rpm", "--grid", "2000"],
     "make --grid smaller"),
])
def test_work_of_hours_is_refused_with_its_estimate(args, needle, tmp_path):
    res = run(*args, "--out", tmp_path / "o")
    assert res.exit_code == 2 and needle in res.stderr and " min" in res.stderr, res.output
    assert not (tmp_path / "o").exists()


def test_a_grid_of_initial_angles_finds_the_equilibria_once(monkeypatch):
    """8,000 starts asked the same question 8,000 times (10 ms each): the roots at a speed are found once."""
    calls = []
    real = equilibria.stable_equilibria
    monkeypatch.setattr(equilibria, "stable_equilibria", lambda *a, **k: calls.append(a) or real(*a, **k))
    equilibria._stable_roots.cache_clear()
    runs = api.simulate(load_spec(CONFIGS / "table1_delta0.toml"), omega="800rpm", theta0="-10deg:30deg:0.05deg",
                        t_end=0.01, samples=3)
    assert len(runs) == 801 and len(calls) <= 10  # per speed and scan window, not per start
