"""Reading and writing spec files: TOML or YAML, validated into a :class:`Spec`.

Every problem of every file is collected and reported at once, one line each, naming
the file and the field.
"""

from __future__ import annotations

import math
import re
import reprlib
import sys
import tomllib
import typing
from pathlib import Path
from typing import Any

from pydantic import BaseModel, ValidationError

from ..errors import InputError, SpecError
from ..model import Design
from ..model.design import FIELD_NAMES
from .options import did_you_mean
from .spec import Spec
from .spec_loop import loop_tables

STDIN = "-"


MAX_DEPTH = 64
"""Tables and arrays nested deeper than this are refused (a spec needs two levels)."""
SHOWN = reprlib.Repr()
SHOWN.maxstring, SHOWN.maxother, SHOWN.maxlist, SHOWN.maxdict, SHOWN.maxlevel = 60, 60, 6, 6, 3


def _one_line(text: str) -> str:
    return " ".join(str(text).split())


def known_keys(path: tuple) -> list[str]:
    """The keys the spec table at ``path`` allows, as a spec writes them (``lambda``, not ``lam``)."""
    model: type[BaseModel] = Spec
    for part in path:
        field = next((f for name, f in model.model_fields.items() if (f.alias or name) == part), None)
        tables = [] if field is None else [a for a in typing.get_args(field.annotation) or (field.annotation,)
                                           if isinstance(a, type) and issubclass(a, BaseModel)]
        if not tables:
            return []
        model = tables[0]
    return [f.alias or name for name, f in model.model_fields.items()]


def _describe(error: dict) -> str:
    loc = ".".join(str(p) for p in error["loc"]) or "(top level)"
    kind, msg = error["type"], error["msg"]
    shown = SHOWN.repr(error.get("input"))
    if kind == "missing":
        return f"`{loc}` is missing"
    if kind == "extra_forbidden":
        hint = did_you_mean(error["loc"][-1], known_keys(tuple(error["loc"][:-1])))
        return f"`{loc}` is not a known key (got {shown}){hint}; see `swash schema`"
    if kind == "value_error":
        msg = msg.removeprefix("Value error, ")
    elif kind == "literal_error":
        msg = f"must be one of {error.get('ctx', {}).get('expected', '')}"
    else:
        msg = msg.replace("Input should be", "must be")
    inner = re.match(r"`(\w+)`: ", msg)
    if inner and loc != "(top level)":  # a table's rule about one of its keys: `gas.refrigerant`: ...
        loc, msg = f"{loc}.{inner[1]}", msg[inner.end():]
    text = f"`{loc}`: {msg}" if loc != "(top level)" else msg
    shows_input = kind == "value_error" or isinstance(error.get("input"), dict)
    if "input" in error and not shows_input:
        text += f"; got {shown}"
    return _one_line(text)


def _strict_yaml_loader():
    """PyYAML's safe loader with YAML 1.2's plain scalars, refusing duplicate keys.

    YAML 1.1 reads `1:30` as 90 (base 60), `yes` as true, `1_000` as 1000 and `1e-4` as a
    string; here only plain decimal numbers, true/false and null are resolved, every other
    scalar stays text for the one quantity parser, and a key given twice is an error.
    """
    import yaml

    class Loader(yaml.SafeLoader):
        pass

    Loader.yaml_implicit_resolvers = {
        k: [(tag, rx) for tag, rx in v if tag not in (
            "tag:yaml.org,2002:int", "tag:yaml.org,2002:float", "tag:yaml.org,2002:bool", "tag:yaml.org,2002:timestamp")]
        for k, v in yaml.SafeLoader.yaml_implicit_resolvers.items()
    }
    Loader.add_implicit_resolver("tag:yaml.org,2002:bool", re.compile(r"^(?:true|false|True|False|TRUE|FALSE)$"),
                                 list("tTfF"))
    Loader.add_implicit_resolver("tag:yaml.org,2002:int", re.compile(r"^[-+]?[0-9]+$"), list("-+0123456789"))
    Loader.add_implicit_resolver(
        "tag:yaml.org,2002:float",
        re.compile(r"^[-+]?(?:\.[0-9]+|[0-9]+(?:\.[0-9]*)?)(?:[eE][-+]?[0-9]+)?$"), list("-+0123456789."))

    def mapping(loader, node, deep=False):
        keys = []
        for key_node, _ in node.value:
            key = loader.construct_object(key_node, deep=deep)
            if key in keys:
                raise yaml.constructor.ConstructorError(None, None, f"the key {key!r} is given twice",
                                                        key_node.start_mark)
            keys.append(key)
        return yaml.SafeLoader.construct_mapping(loader, node, deep)

    Loader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG,
                           lambda loader, node: mapping(loader, node, deep=True))
    return Loader


def _yaml_problem(exc) -> str:
    """A YAML error as "line N: what", on one line."""
    mark = getattr(exc, "problem_mark", None)
    problem = getattr(exc, "problem", None) or str(exc)
    where = f"line {mark.line + 1}: " if mark is not None else ""
    return _one_line(f"{where}{problem}")


def _yaml(text: str):
    import yaml

    return yaml.load(text, Loader=_strict_yaml_loader())


def _depth(data: Any, level: int = 0) -> int:
    if level > MAX_DEPTH:
        return level
    if isinstance(data, dict):
        return max([_depth(v, level + 1) for v in data.values()], default=level)
    if isinstance(data, list):
        return max([_depth(v, level + 1) for v in data], default=level)
    return level


def _parse_yaml(text: str, label: str) -> Any:
    import yaml

    try:
        return _yaml(text)
    except yaml.YAMLError as exc:
        raise SpecError([f"{label}: not valid YAML: {_yaml_problem(exc)}"]) from None


def _parse_toml(text: str, label: str, suffix: str) -> Any:
    """TOML; standard input or an unknown suffix may also be YAML, the other format."""
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        data = None
        if suffix != ".toml":
            try:
                data = _parse_yaml(text, label)
            except SpecError:
                pass
        if not isinstance(data, dict):
            other = "" if suffix == ".toml" else " (nor YAML)"
            raise SpecError([f"{label}: not valid TOML{other}: {_one_line(exc)}"]) from None
        return data


def _parse(text: str, label: str, suffix: str) -> dict:
    try:
        data = _parse_yaml(text, label) if suffix in (".yaml", ".yml") else _parse_toml(text, label, suffix)
    except RecursionError:
        raise SpecError([f"{label}: tables or arrays are nested too deeply"]) from None
    if not isinstance(data, dict):
        raise SpecError([f"{label}: expected a table of keys such as `mG = 0.5`, got {type(data).__name__}"])
    if _depth(data) > MAX_DEPTH:
        raise SpecError([f"{label}: tables or arrays are nested too deeply"])
    return data


def _key_problems(data: Any, where: tuple = ()) -> list[str]:
    """Keys that are not names: YAML reads `{kappa: 1,13}` as `kappa: 1` and a key 13 (a decimal comma)."""
    if not isinstance(data, dict):
        return []
    out, previous = [], None
    for key, value in data.items():
        here = ".".join(map(str, where + (key,)))
        if isinstance(key, str):
            out += _key_problems(value, where + (key,))
        elif isinstance(key, (int, float)) and not isinstance(key, bool) and value is None and previous is not None \
                and isinstance(data[previous], (int, float)) and not isinstance(data[previous], bool):
            written = f"{data[previous]},{key}"
            out.append(f"`{'.'.join(map(str, where + (previous,)))}`: {written} holds a decimal comma (in a YAML "
                       f"flow mapping {{...}} the comma separates entries, so it reads as {previous}: "
                       f"{data[previous]} and a key {key}); write decimals with a point")
        else:
            out.append(f"`{here}`: a key must be a name such as `kappa`; got {SHOWN.repr(key)}")
        previous = key if isinstance(key, str) else None
    return out


def spec_from_dict(data: dict, label: str = "spec") -> Spec:
    """Validate a mapping as a spec; raise SpecError with one message per problem."""
    keys = _key_problems(data)
    try:
        spec = Spec.model_validate(data)
    except ValidationError as exc:  # keys that are not names are told once, by _key_problems
        problems = keys + [_describe(e) for e in exc.errors() if e["type"] != "invalid_key"]
        raise SpecError([f"{label}: {p}" for p in problems]) from None
    if keys:
        raise SpecError([f"{label}: {p}" for p in keys])
    spec._source = label
    spec._written = data
    return spec


def load_spec(path: str | Path) -> Spec:
    """Read and validate a TOML or YAML spec; ``-`` reads standard input."""
    label = str(path)
    if label == STDIN:
        text, label, suffix = sys.stdin.read().removeprefix("\ufeff"), "<stdin>", ""
    else:
        p = Path(path)
        try:
            text = p.read_text(encoding="utf-8-sig")  # a byte-order mark (as Excel writes) is no key
        except FileNotFoundError:
            raise SpecError([f"{label}: no such file"]) from None
        except IsADirectoryError:
            raise SpecError([f"{label}: is a directory, not a spec file"]) from None
        except (OSError, UnicodeDecodeError) as exc:
            raise SpecError([f"{label}: cannot read ({exc})"]) from None
        suffix = p.suffix.lower()
    if not text.strip():
        raise SpecError([f"{label}: the spec is empty"])
    return spec_from_dict(_parse(text, label, suffix), label)


CARRIED = ("operating", "stops", "sweep")
"""Tables of a spec that no Design field holds: the writer copies them from the template as read."""


def design_to_dict(d: Design, name: str | None, template: Spec | None = None) -> dict:
    """The spec mapping (SI numbers) of a design: the one writer of every spec swash writes.

    Every table is carried: the design's own fields (the plate, [followers], [load], [gas],
    [crankcase], [valve], [suction_line], [friction]) from the design, the others ([operating], [stops],
    [sweep]) from the template. The mapping is read back and compared with the design and the
    template's tables; what would not survive the round trip is refused, naming it (InputError).
    """
    out: dict[str, Any] = {}
    if name:
        out["name"] = name
    out.update(mG=d.mG, rho=d.rho, r=d.r, l=d.l, delta=d.delta, c=d.c, k=d.k, theta_bar=d.theta_bar)
    if d.has_followers or (template and template.followers):
        out["followers"] = {"n": d.n, "mP": d.mP} | ({"bore": d.bore} if d.bore is not None else {})
    if d.moment or (template and template.load):
        out["load"] = {"moment": d.moment}
    if d.has_gas:
        out["gas"] = _gas_table(d, template.gas if template is not None else None)
    out |= loop_tables(d, template.crankcase if template is not None else None)
    if d.friction_static or d.friction_kinetic or (template and template.friction):
        out["friction"] = {"static": d.friction_static, "kinetic": d.friction_kinetic}
    if template is not None:
        for table in CARRIED:
            value = getattr(template, table)
            if value is not None:
                out[table] = value.model_dump(mode="json", exclude_none=True, by_alias=True)
    _check_round_trip(out, d, template)
    return out


def _gas_table(d: Design, written) -> dict:
    """[gas] of the design; a refrigerant as the template names it while the pressures are its own."""
    table: dict[str, Any] = {}
    if written is not None and written.refrigerant is not None and (written.suction, written.discharge) == (
            d.suction, d.discharge):
        table.update(refrigerant=written.refrigerant, evaporating=written.evaporating, condensing=written.condensing)
    else:
        table.update(suction=d.suction, discharge=d.discharge)
    if d.crankcase is not None:
        table["crankcase"] = d.crankcase
    return table | {"kappa": d.kappa, "clearance": d.clearance}


def _check_round_trip(data: dict, d: Design, template: Spec | None) -> None:
    """Refuse a written spec that does not read back as the design with the template's tables."""
    back = spec_from_dict(_rounded(data), "the written spec")
    lost = [f"[{t}]" for t in Spec.model_fields if template is not None and t not in data
            and isinstance(getattr(template, t), BaseModel)]
    again = back.to_design()
    for key in FIELD_NAMES:
        a, b = getattr(d, key), getattr(again, key)
        same = a == b or (isinstance(a, float) and isinstance(b, float) and math.isclose(a, b, rel_tol=1e-13))
        if not same:
            lost.append(key)
    if lost:
        raise InputError(f"the spec cannot be written whole: {', '.join(lost)} would not be carried")


def _rounded(data: Any) -> Any:
    """Floats to 15 significant digits: 0.2, not 0.19999999999999998 after a round trip."""
    if isinstance(data, dict):
        return {k: _rounded(v) for k, v in data.items()}
    if isinstance(data, (list, tuple)):
        return [_rounded(v) for v in data]
    if isinstance(data, float):
        return float(f"{data:.15g}")
    return data


def dump_spec(data: dict, suffix: str) -> str:
    """Serialise a spec mapping as TOML (default) or YAML (suffix .yaml/.yml), floats to 15 digits."""
    data = _rounded(data)
    if suffix.lower() in (".yaml", ".yml"):
        import yaml

        return yaml.safe_dump(data, sort_keys=False, allow_unicode=True)
    import tomli_w

    return tomli_w.dumps(data)
