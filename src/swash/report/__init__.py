"""Report pages: the analyses of a design rendered as one self-contained HTML file.

This layer sits beside ``io`` and ``plots`` (it imports them, the analyses and the model;
the API runs the analyses and resolves the defaults, :mod:`swash.api.report`). The page's
pieces and their rendering are in :mod:`.page`, its sections in :mod:`.build`; the
templates are the package's ``templates/report.html`` and ``templates/index.html``.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path

from ..analyses.results import Source

INDEX = "index.html"


def page_names(sources: list[str | None]) -> list[str]:
    """The file name of each spec's page: its file's stem made safe for any file system and URL
    (letters, digits, ``.``, ``-`` and ``_``), ``stdin`` for standard input, never the index's name."""
    from ..errors import InputError
    from ..io.paths import output_stems

    names = []
    for stem in output_stems(sources):
        safe = re.sub(r"[^A-Za-z0-9._-]+", "_", stem).strip("._") or "spec"
        names.append(("index_spec" if safe.lower() == "index" else safe) + ".html")
    twice = sorted({n for n in names if names.count(n) > 1})
    if twice:
        raise InputError(f"several specs would write the page {', '.join(twice)} (their file names differ only in "
                         "characters a page name cannot hold): rename them or run them one by one")
    return names


@dataclass
class Report:
    """The report of one spec: its page (HTML), the page's file name and the key numbers."""

    source: Source
    name: str
    """The page's file name, ``<spec stem>.html``."""
    html: str
    passed: bool
    document: dict = field(default_factory=dict)
    path: Path | None = None
    """Where the page was written (None when it was not)."""

    def as_dict(self) -> dict:
        """The `swash report --json` document of this spec."""
        return self.source.as_dict() | {"html": None if self.path is None else str(self.path)} | self.document
