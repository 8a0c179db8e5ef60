"""`python -m swash`: the same as the `swash` command."""

from .cli import script

script()
