"""Writers: one per format, and a command's outputs written whole or not at all.

Each output is first written to a temporary file beside its target; only when every
output of the command has been written are they all moved into place. A failure (a full
disk, a figure that cannot be drawn, an interrupt) leaves no partial file and no
temporary one behind.
"""

from __future__ import annotations

import errno
import json
import os
from collections.abc import Callable
from pathlib import Path
from typing import Any


def to_json(data: Any) -> str:
    """JSON text; a NaN or infinity is a bug, never an output."""
    return json.dumps(data, indent=2, allow_nan=False, ensure_ascii=False)


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def csv_writer(table) -> Callable[[Path], None]:
    """A :class:`swash.analyses.results.Table` as CSV with a one-line header.

    Cells are numbers and strings (floats are written as repr, which round-trips exactly).
    """
    import csv

    def write(tmp: Path) -> None:
        with tmp.open("w", newline="", encoding="utf-8") as fh:
            w = csv.writer(fh)
            w.writerow(table.columns)
            w.writerows(table.rows)

    return write


def text_writer(text: str) -> Callable[[Path], None]:
    return lambda tmp: tmp.write_text(text, encoding="utf-8")


def mat_writer(arrays: dict) -> Callable[[Path], None]:
    """Named arrays as a MATLAB .mat file (scipy.io.savemat; lists of names as cell arrays)."""

    def write(tmp: Path) -> None:
        from scipy.io import savemat

        with tmp.open("wb") as fh:
            savemat(fh, arrays, oned_as="column")

    return write


def npz_writer(arrays: dict) -> Callable[[Path], None]:
    """Named arrays as a numpy .npz file (names as string arrays, readable without pickle)."""

    def write(tmp: Path) -> None:
        import numpy as np

        plain = {k: (np.asarray(v, dtype=str) if np.asarray(v).dtype == object else v) for k, v in arrays.items()}
        with tmp.open("wb") as fh:
            np.savez(fh, **plain)

    return write


def png_writer(fig) -> Callable[[Path], None]:
    """A matplotlib Figure rendered to PNG (zlib level 1: the same pixels, a sixth less time to save
    than the default level 6, some 7 % larger files)."""
    return lambda tmp: fig.savefig(tmp, format="png", dpi=130, pil_kwargs={"compress_level": 1})


def write_outputs(outputs: dict[Path, Callable[[Path], None]]) -> None:
    """Write every output to a temporary file beside it, then move all into place.

    A failure in any writer removes every temporary file and leaves the targets as they were.
    """
    import tempfile  # pulls in random and hashlib: only when a file is written

    temps: list[tuple[Path, Path]] = []
    path = None
    try:
        for path, write in outputs.items():
            path = Path(path)
            _folder_for(path)
            path.parent.mkdir(parents=True, exist_ok=True)
            fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=path.suffix, dir=path.parent)
            os.close(fd)
            temps.append((Path(tmp), path))
            write(Path(tmp))
            os.chmod(tmp, 0o666 & ~_umask())
        for tmp, path in temps:  # what would stop a move, found before any target is touched
            if path.is_dir():
                raise IsADirectoryError(errno.EISDIR, "a folder is in the way", str(path))
        for tmp, path in temps:
            os.replace(tmp, path)
    except OSError as exc:  # name the output the user asked for, not its temporary twin
        _remove(temps)
        raise OSError(exc.errno, exc.strerror or str(exc), str(path)) from None
    except BaseException:
        _remove(temps)
        raise


def _folder_for(path: Path) -> None:
    """Refuse a file where a folder of the path must be (``--out`` naming a file), naming it."""
    for folder in path.parents:
        if folder.exists() or folder.is_symlink():
            if not folder.is_dir():
                raise NotADirectoryError(errno.ENOTDIR, f"{folder} is a file, not a folder", str(path))
            return


def _remove(temps: list[tuple[Path, Path]]) -> None:
    for tmp, _ in temps:
        tmp.unlink(missing_ok=True)


def write_text_atomic(path: str | Path, text: str) -> None:
    write_outputs({Path(path): text_writer(text)})
