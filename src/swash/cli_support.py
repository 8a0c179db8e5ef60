"""What every `swash` command shares: consoles, error handling, spec paths, option parsing."""

from __future__ import annotations

import functools
import sys
from pathlib import Path
from typing import Annotated, Optional

import typer
from rich.console import Console

from .spec import STDIN, SpecError
from .units import QuantityError

WIDE = 160
"""Table width when the output is not a terminal (logs, CI), so columns are not folded."""
out = Console(highlight=False, emoji=False, width=None if sys.stdout.isatty() else WIDE)
err = Console(stderr=True, highlight=False, emoji=False, width=None if sys.stderr.isatty() else WIDE)

EXIT_OK, EXIT_FAIL, EXIT_USAGE = 0, 1, 2


class UsageError(ValueError):
    """A bad option value: the message names the option."""


def guarded(command):
    """Report expected errors on stderr, one line per problem, and exit 2."""

    @functools.wraps(command)
    def run(*args, **kwargs):
        try:
            return command(*args, **kwargs)
        except SpecError as exc:
            for line in exc.problems:
                err.print(f"error: {line}", markup=False)
        except (UsageError, QuantityError) as exc:
            err.print(f"error: {exc}", markup=False)
        except OSError as exc:  # an output that cannot be written: a path in the way, no permission, a full disk
            where = f" {exc.filename}" if exc.filename else ""
            err.print(f"error: cannot write{where}: {exc.strerror or exc}", markup=False)
        raise typer.Exit(EXIT_USAGE)

    return run


def option_value(option: str, parse, *args, **kwargs):
    """Parse an option's text, naming the option in the message when it is bad."""
    try:
        return parse(*args, **kwargs)
    except QuantityError as exc:
        raise UsageError(f"{option}: {exc}") from None


def spec_paths(ctx: typer.Context, paths: list[str] | None) -> list[str]:
    """The specs to read: the paths given, else standard input when it is not a terminal."""
    if paths:
        if paths.count(STDIN) > 1:
            raise UsageError("standard input (-) can be read only once")
        return paths
    if sys.stdin is not None and not sys.stdin.isatty():
        return [STDIN]
    err.print(ctx.get_usage(), markup=False)
    err.print("error: give a spec file (or - to read one from standard input)", markup=False)
    raise typer.Exit(EXIT_USAGE)


def load_all(paths: list[str]):
    """Load every spec, collecting the problems of all of them before failing."""
    from .spec import load_spec

    specs, problems = [], []
    for path in paths:
        try:
            specs.append(load_spec(path))
        except SpecError as exc:
            problems.extend(exc.problems)
    if problems:
        raise SpecError(problems)
    return specs


def label(path: str) -> str:
    return "<stdin>" if path == STDIN else path


SpecArgs = Annotated[Optional[list[str]], typer.Argument(help="spec files (TOML or YAML); - for standard input", show_default=False)]
JsonOpt = Annotated[bool, typer.Option("--json", help="print only JSON on stdout")]


def output_paths(out_dir: Path, paths: list[str], names: list[str]) -> list[dict[str, Path]]:
    """One file set per spec: plain names with one spec, named after each spec with several."""
    if len(paths) == 1:
        return [{n: out_dir / n for n in names}]
    stems = [Path(p).stem if p != STDIN else "stdin" for p in paths]
    if len(set(stems)) != len(stems):
        raise UsageError("several specs share a file name; give them distinct names or run them one by one")
    return [{n: out_dir / f"{stem}_{n}" for n in names} for stem in stems]


OutOpt = Annotated[Path, typer.Option("--out", help="folder for the CSV and PNG outputs (created if missing)")]


def with_progress(count: int, work):
    """Run work(progress) with a progress bar on a terminal for long batches."""
    if count < 50 or not err.is_terminal:
        return work(None)
    from rich.progress import Progress

    with Progress(console=err, transient=True) as bar:
        task = bar.add_task(f"{count} trajectories", total=1.0)
        return work(lambda fraction: bar.update(task, completed=fraction))


def envelope_options(omega: str | None, theta: str | None):
    """The --omega and --theta ranges of check, map and tolerance (None where not given)."""
    from .units import parse_span

    w = option_value("--omega", parse_span, omega, "angular_speed", step=False) if omega else None
    t = option_value("--theta", parse_span, theta, "angle", step=False) if theta else None
    return w, t


def print_documents(results) -> None:
    """--json of the per-spec commands: one object for one spec, a list for several.

    ``results`` holds (path, spec, result) with ``result.as_dict()``.
    """
    from .output import to_json

    docs = [{"file": label(p), "name": s.name} | r.as_dict() for p, s, r in results]
    print(to_json(docs[0] if len(docs) == 1 else docs))
