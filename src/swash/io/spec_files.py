"""Reading and writing spec files: TOML or YAML, validated into a :class:`Spec`.

Every problem of every file is collected and reported at once, one line each, naming
the file and the field.
"""

from __future__ import annotations

import sys
import tomllib
from pathlib import Path
from typing import Any

from pydantic import ValidationError

from ..errors import SpecError
from ..model import Design
from .spec import Spec

STDIN = "-"


def _describe(error: dict) -> str:
    loc = ".".join(str(p) for p in error["loc"]) or "(top level)"
    kind, msg = error["type"], error["msg"]
    if kind == "missing":
        return f"`{loc}` is missing"
    if kind == "extra_forbidden":
        return f"`{loc}` is not a known key (got {error['input']!r}); see `swash schema`"
    if kind == "value_error":
        msg = msg.removeprefix("Value error, ")
    elif kind == "literal_error":
        msg = f"must be one of {error.get('ctx', {}).get('expected', '')}"
    else:
        msg = msg.replace("Input should be", "must be")
    text = f"`{loc}`: {msg}" if loc != "(top level)" else msg
    shows_input = kind == "value_error" or isinstance(error.get("input"), dict)
    if "input" in error and not shows_input:
        text += f"; got {error['input']!r}"
    return text


def _parse(text: str, label: str, suffix: str) -> dict:
    if suffix in (".yaml", ".yml"):
        import yaml

        try:
            data = yaml.safe_load(text)
        except yaml.YAMLError as exc:
            raise SpecError([f"{label}: not valid YAML: {exc}".replace("\n", " ")]) from None
    else:
        try:
            data = tomllib.loads(text)
        except tomllib.TOMLDecodeError as exc:
            data = None
            if suffix != ".toml":  # standard input or an unknown suffix: YAML is the other format
                import yaml

                try:
                    data = yaml.safe_load(text)
                except yaml.YAMLError:
                    pass
            if not isinstance(data, dict):
                other = "" if suffix == ".toml" else " (nor YAML)"
                raise SpecError([f"{label}: not valid TOML{other}: {exc}"]) from None
    if not isinstance(data, dict):
        raise SpecError([f"{label}: expected a table of keys such as `mG = 0.5`, got {type(data).__name__}"])
    return data


def _yaml_numbers(data: Any) -> Any:
    """PyYAML reads `1e-4` as a string: a string that is a plain number becomes one (not `name`)."""
    if isinstance(data, dict):
        return {k: v if k == "name" else _yaml_numbers(v) for k, v in data.items()}
    if isinstance(data, str):
        try:
            return float(data)
        except ValueError:
            return data
    return data


def spec_from_dict(data: dict, label: str = "spec") -> Spec:
    """Validate a mapping as a spec; raise SpecError with one message per problem."""
    try:
        spec = Spec.model_validate(_yaml_numbers(data))
    except ValidationError as exc:
        raise SpecError([f"{label}: {_describe(e)}" for e in exc.errors()]) from None
    spec._source = label
    return spec


def load_spec(path: str | Path) -> Spec:
    """Read and validate a TOML or YAML spec; ``-`` reads standard input."""
    label = str(path)
    if label == STDIN:
        text, label, suffix = sys.stdin.read(), "<stdin>", ""
    else:
        p = Path(path)
        try:
            text = p.read_text(encoding="utf-8")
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


def design_to_dict(d: Design, name: str | None, template: Spec | None = None) -> dict:
    """A spec mapping (SI numbers) for a design, keeping the template's other tables."""
    out: dict[str, Any] = {}
    if name:
        out["name"] = name
    out.update(mG=d.mG, rho=d.rho, r=d.r, l=d.l, delta=d.delta, c=d.c, k=d.k, theta_bar=d.theta_bar)
    if d.has_followers or (template and template.followers):
        out["followers"] = {"n": d.n, "mP": d.mP} | ({"bore": d.bore} if d.bore is not None else {})
    if template is not None:
        for table in ("operating", "stops", "sweep"):
            value = getattr(template, table)
            if value is not None:
                out[table] = value.model_dump(mode="json", exclude_none=True, by_alias=True)
    if d.moment:
        out["load"] = {"moment": d.moment}
    return out


def dump_spec(data: dict, suffix: str) -> str:
    """Serialise a spec mapping as TOML (default) or YAML (suffix .yaml/.yml)."""
    if suffix.lower() in (".yaml", ".yml"):
        import yaml

        return yaml.safe_dump(data, sort_keys=False)
    import tomli_w

    return tomli_w.dumps(data)
