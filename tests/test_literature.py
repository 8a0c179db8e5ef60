"""Against the paper: Table 1 and the stated results of sec. 4."""

from __future__ import annotations

import math

import pytest

from swash.model import arm_lengths, dal_range, dal_value, dimensionless_form

from support import TABLE1, table1

# Table 1 prints three digits: Λ0 = 1.172 to 1.323, Λ1 = 0.759 to 0.915 for λ = 0.9 to 1.1.
TABLE1_DAL = [
    pytest.param(0.9, 0, 1.172, id="Table 1, lambda=0.9, Lambda0"),
    pytest.param(1.1, 0, 1.323, id="Table 1, lambda=1.1, Lambda0"),
    pytest.param(0.9, 1, 0.759, id="Table 1, lambda=0.9, Lambda1"),
    pytest.param(1.1, 1, 0.915, id="Table 1, lambda=1.1, Lambda1"),
]


@pytest.mark.parametrize("lam, delta, printed", TABLE1_DAL)
def test_table1_dal_range(lam, delta, printed):
    assert dal_value(table1(lam), delta) == pytest.approx(printed, abs=5e-4), "paper Table 1"


def test_table1_dal_monotone_between_ends():
    """Λ0 and Λ1 grow with λ over 0.9..1.1, so the printed ends are the range."""
    lams = [0.9 + 0.01 * i for i in range(21)]
    for delta in (0, 1):
        values = [dal_value(table1(lam), delta) for lam in lams]
        assert values == sorted(values)


def lambda_where_dal0_is_one() -> tuple[float, float]:
    """Closed form: m_G r² λ² − m_G r² λ + ρ = 0 ⇒ λ = (1 ± √(1 − 4ρ/(m_G r²)))/2.

    For Table 1, 4ρ/(m_G r²) = 48/49 exactly, so λ = 3/7 and 4/7.
    """
    mG, rho, r = TABLE1["mG"], TABLE1["rho"], TABLE1["r"]
    root = math.sqrt(1.0 - 4.0 * rho / (mG * r * r))
    return (1.0 - root) / 2.0, (1.0 + root) / 2.0


def test_dal0_equals_one_at_paper_lambdas():
    """Sec. 4.3: Λ0 < 1 for λ between about 0.429 and 0.572 (Fig. 3's two pitchforks)."""
    lo, hi = (l / TABLE1["r"] for l in arm_lengths(**TABLE1, delta=0, target=1.0))
    c_lo, c_hi = lambda_where_dal0_is_one()
    assert lo == pytest.approx(c_lo, rel=1e-12, abs=0) and hi == pytest.approx(c_hi, rel=1e-12, abs=0)
    assert lo == pytest.approx(3 / 7, rel=1e-12) and hi == pytest.approx(4 / 7, rel=1e-12)
    # The paper prints "λ ≈ 0.429, 0.572" for 3/7 = 0.42857 and 4/7 = 0.57143: within 1e-3.
    assert lo == pytest.approx(0.429, abs=1e-3) and hi == pytest.approx(0.572, abs=1e-3), "paper sec. 4.3"
    assert dal_value(table1(0.5 * (lo + hi))) < 1.0 < dal_value(table1(hi + 0.01))


def test_dal0_minimum_at_paper_lambda():
    """Sec. 4.3: Λ0 is minimal at λ ≈ 0.495; closed form λ = √(ρ/m_G)/r, Λ0 = 2√(ρ/m_G)/r."""
    rng = dal_range(**TABLE1, delta=0)
    closed = math.sqrt(TABLE1["rho"] / TABLE1["mG"]) / TABLE1["r"]
    assert rng.l_at_minimum / TABLE1["r"] == pytest.approx(closed, rel=1e-12, abs=0)
    assert rng.minimum == pytest.approx(2.0 * closed, rel=1e-12, abs=0)
    assert closed == pytest.approx(0.495, abs=5e-4), "paper sec. 4.3"
    assert rng.minimum == pytest.approx(0.98974, abs=5e-6), "model notes (docs/model.md#equivalent-designs): Λ0 ≥ 0.98974"


def test_dal1_minimum_matches_model_md():
    """docs/model.md#equivalent-designs: under δ = 1 the DAL is least at l = 7.2267 mm, Λ1 = 0.41296."""
    rng = dal_range(**TABLE1, delta=1)
    assert rng.l_at_minimum == pytest.approx(7.2267e-3, abs=5e-8)
    assert rng.minimum == pytest.approx(0.41296, abs=5e-6)


@pytest.mark.parametrize("delta, expect", [(0, True), (1, False)])
def test_constraint_changes_trivial_stability(delta, expect):
    """Eqs. 16-17: at λ = 1 with ρ > 0, Λ0 > 1 (stable) and Λ1 < 1 (unstable)."""
    assert dimensionless_form(table1(1.0, delta)).trivial_stable is expect


def test_point_mass_unit_design_is_neutral():
    """Eq. 15: ρ = 0, m_G = r = 1, l = 1 gives Λδ = 1 for both constraints."""
    for delta in (0, 1):
        d = table1(1.0, delta, mG=1.0, rho=0.0, r=1.0, l=1.0)
        assert dal_value(d) == 1.0
        assert dimensionless_form(d).trivial_stable is None
