"""`swash schema`: the JSON Schema of spec files, for editors that validate TOML or YAML."""

from __future__ import annotations

from .common import JsonOpt, guarded

NAME = "schema"


@guarded(NAME)
def command(json_out: JsonOpt = False) -> None:
    """Print the JSON Schema of spec files (for editors; it is JSON with or without --json)."""
    from ..io.spec import json_schema
    from ..io.writers import to_json

    print(to_json(json_schema()))
