"""Spec files: units, validation and the messages for bad input."""

from __future__ import annotations

import math

import pytest

from swash.errors import SpecError
from swash.io.spec_files import load_spec, spec_from_dict
from swash.io.units import FAST_UNITS, OFFSET_UNITS, PINT_UNITS, _fast, grid, normalise, to_si, unit_registry

from support import CONFIGS

BASE = dict(mG=0.5, rho=1.5e-4, r=0.035, l=0.035, delta=0, c=0.2, k=2.0, theta_bar=0.349)


def problems(data: dict) -> list[str]:
    with pytest.raises(SpecError) as info:
        spec_from_dict(data, "t.toml")
    return info.value.problems


@pytest.mark.parametrize(
    "text, dimension, si",
    [
        ("35 mm", "length", 0.035),
        ("500 g", "mass", 0.5),
        ("20 deg", "angle", math.pi / 9),
        ("3000 rpm", "angular_speed", 100 * math.pi),
        ("50 Hz", "angular_speed", 100 * math.pi),  # revolutions per second, not rad/s
        ("0.05 kHz", "angular_speed", 100 * math.pi),
        ("2 N*m/rad", "stiffness", 2.0),
        ("0.2 N*m*s/rad", "damping", 0.2),
        ("1.5e-4 kg*m^2", "inertia", 1.5e-4),
        ("150 g*cm^2", "inertia", 1.5e-5),
        ("1e-4", "inertia", 1e-4),
        (0.25, "length", 0.25),
    ],
)
def test_units_convert_to_si(text, dimension, si):
    assert to_si(text, dimension) == pytest.approx(si, rel=1e-12)


@pytest.mark.parametrize("dimension", sorted(FAST_UNITS))
def test_the_common_units_read_without_pint_as_pint_reads_them(dimension):
    ureg = unit_registry()
    for unit in list(FAST_UNITS[dimension]) + list(OFFSET_UNITS.get(dimension, {})):
        for x in (1.0, 35.0, 0.5, 1.5e-4, 3000.0, -20.0):
            text = normalise(f"{x} {unit}")
            q = ureg.Quantity(text)
            if dimension == "angular_speed" and unit == "Hz":  # a bare frequency: revolutions per second
                q = q * ureg.Quantity(1.0, "turn")
            assert _fast(text, dimension) == pytest.approx(float(q.to(PINT_UNITS[dimension]).magnitude), rel=4e-16)
    assert _fast("3 bar", "length") is None and _fast("3 furlong", "length") is None  # pint reads, or refuses, those


def test_bundled_configs_agree():
    """The TOML (SI numbers) and YAML (unit strings) Table 1 specs are the same design but for δ."""
    a = load_spec(CONFIGS / "table1_delta0.toml").to_design()
    b = load_spec(CONFIGS / "table1_delta1.yaml").to_design()
    assert b.delta == 1 and a.delta == 0
    for field in ("mG", "rho", "r", "l", "c", "k", "theta_bar"):
        assert getattr(a, field) == pytest.approx(getattr(b, field), rel=1e-12), field


def test_yaml_exponent_number_is_a_number(tmp_path):
    path = tmp_path / "a.yaml"
    path.write_text("mG: 0.5\nrho: 1e-4\nr: 0.035\nlambda: 1\ndelta: 0\nc: 0\nk: 0\ntheta_bar: 0\n")
    assert load_spec(path).rho == 1e-4


def test_lambda_sets_arm_length():
    spec = spec_from_dict({**{k: v for k, v in BASE.items() if k != "l"}, "lambda": 0.9})
    assert spec.to_design().l == pytest.approx(0.9 * 0.035, rel=1e-15)


@pytest.mark.parametrize(
    "change, field, allowed",
    [
        ({"mG": -1.0}, "mG", "must be from 1e-09 to 1e+06 kg; got -1"),
        ({"r": 0.0}, "r", "must be from 1e-06 to 100 m; got 0"),
        ({"rho": -1e-5}, "rho", "must be >= 0 and at most 1e+06 kg*m^2"),
        ({"c": -0.1}, "c", "must be >= 0 and at most 1e+09 N*m*s/rad"),
        ({"k": -2}, "k", "must be >= 0 and at most 1e+09 N*m/rad"),
        ({"l": -0.01}, "l", "must be from 1e-09 to 1000 m"),
        ({"delta": 2}, "delta", "0 or 1"),
        ({"theta_bar": "95 deg"}, "theta_bar", "90 deg"),
        ({"r": "3 kg"}, "r", "not a length"),
        ({"mG": "nan"}, "mG", "finite"),
        ({"mG": "inf"}, "mG", "finite"),
        ({"k": "2 blorps"}, "k", "cannot read"),
        ({"stifness": 3.0}, "stifness", "not a known key"),
        ({"followers": {"n": 2, "mP": 0.05}}, "followers.n", "greater than or equal to 3"),
        ({"followers": {"n": 7, "mP": 0.05, "bores": 0.03}}, "followers.bores", "not a known key"),
        ({"operating": {"omega_min": "2000 rpm", "omega_max": "1000 rpm"}}, "operating", "below"),
        ({"stops": {"restitution": 1.5}}, "stops.restitution", "must be >= 0 and at most 1; got 1.5"),
        ({"load": {"moment": "1 kg"}}, "load.moment", "not a moment"),
    ],
)
def test_bad_values_name_the_field(change, field, allowed):
    msgs = problems(dict(BASE, **change))
    assert any(f"`{field}`" in m and allowed in m and m.startswith("t.toml:") for m in msgs), msgs


def test_missing_key_and_both_arm_lengths():
    data = dict(BASE)
    del data["c"]
    assert any("`c` is missing" in m for m in problems(data))
    assert any("exactly one of `lambda` or `l`" in m for m in problems(dict(BASE, **{"lambda": 1.0})))
    no_arm = {k: v for k, v in BASE.items() if k != "l"}
    assert any("exactly one of `lambda` or `l`" in m for m in problems(no_arm))


def test_every_problem_is_listed():
    msgs = problems(dict(BASE, mG=-1, r="3 kg", delta=3))
    assert len(msgs) == 3


@pytest.mark.parametrize(
    "name, text, expect",
    [
        ("bad.toml", "mG = 0.5\nrho = [", "not valid TOML"),
        ("bad.yaml", "mG: [0.5\n", "not valid YAML"),
        ("list.yaml", "- 1\n- 2\n", "expected a table"),
        ("empty.toml", "", "empty"),
    ],
)
def test_malformed_files(tmp_path, name, text, expect):
    path = tmp_path / name
    path.write_text(text)
    with pytest.raises(SpecError) as info:
        load_spec(path)
    assert expect in str(info.value) and str(path) in str(info.value)


def test_missing_file():
    with pytest.raises(SpecError, match="no such file"):
        load_spec("/nonexistent/spec.toml")


def test_grid_includes_stop_to_rounding():
    assert grid(0.9, 1.1, 0.1) == pytest.approx([0.9, 1.0, 1.1])
    assert grid(0.9, 1.1, 0.1)[-1] == 1.1
    assert grid(0.0, 1.0, 0.3) == pytest.approx([0.0, 0.3, 0.6, 0.9])


def test_name_stays_a_string_and_delta_is_no_boolean():
    assert spec_from_dict(dict(BASE, name="2024")).name == "2024"
    assert any("`delta`" in m and "boolean" in m for m in problems(dict(BASE, delta=True)))
