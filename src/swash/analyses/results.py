"""What analysis results share: where the design came from and the CSV tables.

An analysis result's ``as_dict()`` is exactly its `--json` document; ``tables()`` gives the
contents of its CSV files. Both are plain data: the writers of :mod:`swash.io.writers`
turn them into files. Branches and special points are :mod:`swash.numerics.branches`'; the records
several analyses report besides are :mod:`.records`.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

from .envelope import Envelope

if TYPE_CHECKING:
    import numpy as np


@dataclass(frozen=True)
class Source:
    """The spec file (``<stdin>`` for standard input) and the design's name, when known."""

    file: str | None = None
    name: str | None = None
    operating: Envelope | None = None
    """The spec's [operating] envelope (each bound falling back to the default), which the figures
    mark; None for a Design given without a spec. Not part of ``as_dict``."""

    def as_dict(self) -> dict:
        return {"file": self.file, "name": self.name}

    @property
    def title(self) -> str:
        """How outputs name the design: its name, else its file."""
        return self.name or self.file or "design"


@dataclass(frozen=True)
class Table:
    """One CSV file: its column names and rows of numbers and strings (flags as 0 or 1, a value
    that does not apply as "")."""

    columns: list[str]
    rows: Iterable[Sequence]


def blank(value):
    """A value for a CSV cell: "" for None."""
    return "" if value is None else value
