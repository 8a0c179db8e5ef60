"""The crankcase-loop tables of a spec: [crankcase], [valve], [suction_line] (docs/model.md#the-crankcase-loop)."""

from __future__ import annotations

import copy
import math
import tomllib
from dataclasses import fields

import pytest
from typer.testing import CliRunner

from swash.cli import app
from swash.errors import SpecError
from swash.io.spec_files import dump_spec, load_spec, spec_from_dict
from swash.io.units import to_si
from swash.model.crankcase import command_of, loop_of

from support import CONFIGS

LOOP = CONFIGS / "compressor_loop.toml"
SUCTION = CONFIGS / "compressor_loop_suction.toml"
LOOP_FIELDS = ("crankcase_volume", "crankcase_temperature", "gas_constant", "viscosity", "piston_gap", "seal_length",
               "bleed_area", "discharge_coefficient", "valve", "valve_area", "set_point", "set_point_per_ampere",
               "band", "max_area", "current", "suction_volume", "suction_temperature", "inflow")


def base() -> dict:
    return tomllib.loads(LOOP.read_text(encoding="utf-8"))


def problems(data: dict) -> list[str]:
    with pytest.raises(SpecError) as info:
        spec_from_dict(data, "t.toml")
    return info.value.problems


def test_the_bundled_loop_configs_read_as_written():
    d = load_spec(LOOP).to_design()
    assert (d.crankcase_volume, d.crankcase_temperature, d.gas_constant, d.viscosity) == (500e-6, 320.0, 72.908, 12e-6)
    assert d.piston_gap == pytest.approx(10e-6, rel=1e-15, abs=0.0)
    assert d.seal_length == pytest.approx(15e-3, rel=1e-15, abs=0.0)
    assert d.bleed_area == pytest.approx(math.pi * 1.4e-3**2 / 4.0, rel=1e-15, abs=0.0)
    assert (d.valve, d.set_point, d.set_point_per_ampere, d.band, d.current) == ("ecv", 5e5, 2e5, 1e5, 0.8)
    assert d.max_area == pytest.approx(1.2e-6, rel=1e-15, abs=0.0) and d.valve_area is None
    assert d.has_loop and not d.has_suction_line and d.discharge_coefficient == 0.7
    assert loop_of(d).valve == "ecv" and command_of(d) == 0.8
    s = load_spec(SUCTION).to_design()
    assert s.has_suction_line and (s.suction_volume, s.suction_temperature, s.inflow) == (1.5e-3, 280.0, 0.06)
    assert loop_of(s).suction_volume == 1.5e-3


@pytest.mark.parametrize("path", sorted(p.name for p in CONFIGS.rglob("*") if p.suffix in (".toml", ".yaml")
                                        and not p.name.startswith("compressor_loop")))
def test_specs_without_the_loop_tables_leave_its_fields_empty(path):
    (match,) = CONFIGS.rglob(path)
    d = load_spec(match).to_design()
    assert not d.has_loop and all(getattr(d, key) is None for key in LOOP_FIELDS)
    assert set(LOOP_FIELDS) <= {f.name for f in fields(d)}


@pytest.mark.parametrize("text, dimension, si", [
    ("500 cm^3", "volume", 500e-6), ("10 um", "length", 10e-6), ("10 µm", "length", 10e-6), ("1 mm", "length", 1e-3),
    ("0.8 A", "current", 0.8), ("800 mA", "current", 0.8), ("60 g/s", "mass_flow", 0.06),
    ("216 kg/h", "mass_flow", 0.06), ("12 uPa*s", "viscosity", 12e-6), ("0.012 mPa*s", "viscosity", 12e-6),
    ("72.908 J/(kg*K)", "gas_constant", 72.908), ("72.908 J/(kg·K)", "gas_constant", 72.908),
    ("2 bar/A", "pressure_per_current", 2e5), ("1.2 mm^2", "area", 1.2e-6), ("1.2 mm²", "area", 1.2e-6),
    ("50 degC", "temperature", 323.15), ("1 in^2", "area", 0.0254**2),
])
def test_loop_units(text, dimension, si):
    assert to_si(text, dimension) == pytest.approx(si, rel=1e-12, abs=0.0)


def test_gas_constant_from_the_refrigerants_molar_mass():
    """R1234yf, M = 0.11404 kg/mol: R = 72.908 J/(kg K) (MODEL.md)."""
    data = base()
    del data["crankcase"]["gas_constant"]
    data["gas"] = {key: value for key, value in data["gas"].items() if key not in ("suction", "discharge")}
    data["gas"].update(refrigerant="R1234yf", evaporating="0 degC", condensing="50 degC")
    assert spec_from_dict(data).to_design().gas_constant == pytest.approx(72.908, abs=2e-3)
    data["crankcase"]["gas_constant"] = 80.0  # a given R is used as given
    assert spec_from_dict(data).to_design().gas_constant == 80.0


def test_an_orifice_valve():
    data = base()
    data["valve"] = {"kind": "orifice", "area": "0.5 mm^2"}
    d = spec_from_dict(data).to_design()
    assert (d.valve, d.valve_area, d.current) == ("orifice", pytest.approx(0.5e-6, rel=1e-15, abs=0.0), None)
    assert command_of(d) == d.valve_area


def _with(change) -> dict:
    data = copy.deepcopy(base())
    change(data)
    return data


BAD = [
    (lambda d: d["valve"].pop("current"), "`valve.current`: required by kind = 'ecv', which takes set_point"),
    (lambda d: d["valve"].update(kind="bellows"), "`valve.kind`: must be one of 'orifice' or 'ecv'; got 'bellows'"),
    (lambda d: d["valve"].update(kind="orifice"), "`valve.area`: required by kind = 'orifice'"),
    (lambda d: d["valve"].update(area="1 mm^2"), "`valve.area`: not used by kind = 'ecv'"),
    (lambda d: d["valve"].update(current="-0.1 A"), "`valve.current`: must be >= 0 and at most 100 A"),
    (lambda d: d["valve"].update(band=0), "`valve.band`: must be positive"),
    (lambda d: d["crankcase"].update(piston_gap="-10 um"), "`crankcase.piston_gap`: must be >= 0 and at most 0.01 m"),
    (lambda d: d["crankcase"].update(viscosity="1 kg"),
     "`crankcase.viscosity`: '1 kg' is not a viscosity (expected Pa*s)"),
    (lambda d: d["crankcase"].update(volume="70 cm^3"),
     "`crankcase.volume` must exceed the n a r tan(theta) = 75.2"),
    (lambda d: d["crankcase"].update(bleed_area="1 mm^2"), "give exactly one of `bleed_diameter` or `bleed_area`"),
    (lambda d: d["crankcase"].pop("bleed_diameter"), "give exactly one of `bleed_diameter` or `bleed_area`"),
    (lambda d: d["crankcase"].pop("gas_constant"), "`crankcase.gas_constant` is missing"),
    (lambda d: d["crankcase"].update(discharge_coefficient=1.2), "`crankcase.discharge_coefficient`: must be positive"),
    (lambda d: d.pop("valve"), "[crankcase] needs a [valve] table"),
    (lambda d: d.pop("gas"), "[crankcase] needs a [gas] table"),
    (lambda d: d.pop("operating"), "give `operating.theta_max` or `stops.theta_max`"),
    (lambda d: d.update(suction_line={"volume": "1 L", "temperature": "280 K"}), "`suction_line.inflow` is missing"),
    (lambda d: d["crankcase"].update(seal="15 mm"), "`crankcase.seal` is not a known key"),
]


@pytest.mark.parametrize("change, message", BAD)
def test_bad_loop_tables_name_the_field(change, message):
    msgs = problems(_with(change))
    assert any(message in m and m.startswith("t.toml:") for m in msgs), msgs


def test_valve_and_suction_line_need_a_crankcase():
    data = base()
    del data["crankcase"]
    assert any("[valve] needs a [crankcase] table" in m for m in problems(data))
    data = base()
    del data["crankcase"], data["valve"]
    data["suction_line"] = {"volume": "1 L", "temperature": "280 K", "inflow": "60 g/s"}
    assert any("[suction_line] needs a [crankcase] table" in m for m in problems(data))


def test_the_stroke_stop_also_bounds_the_crankcase_volume():
    data = base()
    data["crankcase"]["volume"] = "100 cm^3"  # more than 75.2 cm^3 at 26.5 deg, less than 116.1 at 37.6 deg
    data["stops"] = {"theta_max": "37.6 deg"}
    assert any("at `stops.theta_max` = 37.6 deg" in m for m in problems(data))


@pytest.mark.parametrize("change, message", [BAD[0], BAD[1], BAD[6], BAD[8]])
def test_the_command_line_refuses_a_bad_loop_table_with_exit_2(tmp_path, change, message):
    path = tmp_path / "bad.toml"
    path.write_text(dump_spec(_with(change), ".toml"), encoding="utf-8")
    result = CliRunner().invoke(app, ["check", str(path)])
    assert result.exit_code == 2, result.output
    assert message in result.output and "Traceback" not in result.output
