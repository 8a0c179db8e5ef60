"""What every analysis result shares: where its design came from, and its CSV tables.

An analysis result's ``as_dict()`` is exactly its `--json` document; ``tables()`` gives the
contents of its CSV files. Both are plain data: the writers of :mod:`swash.io.writers`
turn them into files.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass


@dataclass(frozen=True)
class Source:
    """The spec file (``<stdin>`` for standard input) and the design's name, when known."""

    file: str | None = None
    name: str | None = None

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
