"""The `swash` command line: a thin layer over the API, one module per command.

Every command module defines ``NAME`` and ``command``; all are registered the same way.
Exit codes: 0 ok, 1 the design fails what was asked, 2 bad input or usage, 3 a bug.
"""

from __future__ import annotations

import importlib
import os

# pydantic looks for plugins in every installed package's entry points (about 13 ms at each
# start); the command line uses none. A user who sets the variable keeps their setting.
os.environ.setdefault("PYDANTIC_DISABLE_PLUGINS", "__all__")

import typer  # noqa: E402

COMMANDS = ("dal", "convert", "simulate", "bifurcate", "check", "map", "tolerance", "schema")
"""The commands in the order `swash --help` lists them (each a module of this package)."""

app = typer.Typer(
    add_completion=False,
    no_args_is_help=True,
    pretty_exceptions_enable=False,
    help="Dynamics of the variable-stroke swash plate mechanism: DAL, equivalent designs, "
    "simulations and bifurcation diagrams.",
)

for _name in COMMANDS:
    _module = importlib.import_module(f"{__name__}.{_name}")
    app.command(_module.NAME)(_module.command)


def main() -> None:
    app()
