"""Writers: whole-or-nothing files, JSON on stdout, number formatting for tables."""

from __future__ import annotations

import json
import math
import os
from collections.abc import Callable
from pathlib import Path
from typing import Any


def write_atomic(path: str | Path, write: Callable[[Path], None]) -> None:
    """Call ``write(tmp)`` on a temporary file beside ``path``, then rename it into place.

    A failure leaves no partial file behind: outputs appear whole or not at all.
    """
    import tempfile  # pulls in random and hashlib: only when a file is written

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=path.suffix, dir=path.parent)
    os.close(fd)
    try:
        write(Path(tmp))
        os.chmod(tmp, 0o666 & ~_umask())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def write_text_atomic(path: str | Path, text: str) -> None:
    write_atomic(path, lambda tmp: tmp.write_text(text, encoding="utf-8"))


def to_json(data: Any) -> str:
    """JSON text; a NaN or infinity is a bug, never an output."""
    return json.dumps(data, indent=2, allow_nan=False)


def fmt(value: float | None, digits: int = 6) -> str:
    """A number for a table: significant digits, '-' for none."""
    if value is None:
        return "-"
    if isinstance(value, float) and not math.isfinite(value):
        return str(value)
    return f"{value:.{digits}g}"


def write_csv_atomic(path: str | Path, header: list[str], rows) -> None:
    """A CSV with a plain one-line header, written whole or not at all."""
    import csv

    def write(tmp: Path) -> None:
        with tmp.open("w", newline="", encoding="utf-8") as fh:
            w = csv.writer(fh)
            w.writerow(header)
            w.writerows(rows)

    write_atomic(path, write)
