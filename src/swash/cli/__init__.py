"""The `swash` command line: a thin layer over the API, one module per command.

Every command module defines ``NAME`` and ``command``; all are registered the same way, by
:func:`make_app`. A run of one command builds (and imports) that command alone, so start-up
does not grow with the number of commands; `swash --help` builds them all.
Exit codes: 0 ok, 1 the design fails what was asked, 2 bad input or usage, 3 a bug.
"""

from __future__ import annotations

import importlib
import os
import sys
import types
from typing import Annotated


def _without_pydantic_plugins() -> None:
    """The command line uses no pydantic plugins: skip pydantic's search for them.

    pydantic imports importlib.metadata to read every installed package's entry points at
    the first model it builds (about 15 ms of every start). Unless the user asked for
    plugins (PYDANTIC_DISABLE_PLUGINS set to anything else), the loader is one that finds
    none, as PYDANTIC_DISABLE_PLUGINS=__all__ would after the import.
    """
    os.environ.setdefault("PYDANTIC_DISABLE_PLUGINS", "__all__")
    if os.environ["PYDANTIC_DISABLE_PLUGINS"] == "__all__" and "pydantic.plugin._loader" not in sys.modules:
        loader = types.ModuleType("pydantic.plugin._loader")
        loader.get_plugins = lambda: ()
        sys.modules["pydantic.plugin._loader"] = loader


_without_pydantic_plugins()

import typer  # noqa: E402

COMMANDS = ("dal", "convert", "simulate", "bifurcate", "check", "map", "tolerance", "cycle", "control", "periodic",
            "loop", "report", "schema")
"""The commands in the order `swash --help` lists them (each a module of this package)."""
HELP = ("Dynamics of the variable-stroke swash plate mechanism: DAL, equivalent designs, simulations, "
        "bifurcation diagrams, envelope checks and the gas cycle of the compressor.")


def _version(value: bool) -> None:
    if value:
        from .. import __version__

        print(f"swash {__version__}")
        raise typer.Exit()


def make_app(names: tuple[str, ...] = COMMANDS) -> typer.Typer:
    """The typer app with the commands ``names`` registered."""
    from .common import SwashCommand, SwashGroup

    app = typer.Typer(add_completion=False, no_args_is_help=True, pretty_exceptions_enable=False, help=HELP,
                      cls=SwashGroup)

    @app.callback()
    def swash(version: Annotated[bool, typer.Option("--version", is_eager=True, callback=_version,
                                                   help="print the version and exit")] = False) -> None:
        """A group even with one command registered."""

    for name in names:
        module = importlib.import_module(f"{__name__}.{name}")
        app.command(module.NAME, cls=SwashCommand)(module.command)
    return app


def __getattr__(name: str):
    if name == "app":  # the whole app, for tests and embedding
        return make_app()
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def main() -> None:
    """`swash` with ``sys.argv``: ends with SystemExit and the command's status (an embedding may catch it)."""
    import signal

    from .common import on_terminate

    signal.signal(signal.SIGTERM, on_terminate)
    args = sys.argv[1:]
    try:
        app = make_app((args[0],) if args and args[0] in COMMANDS else COMMANDS)
        app()
    except Exception as exc:  # noqa: BLE001 - the commands have their own guard; this is for the app itself
        from .common import EXIT_BUG, warn

        warn(f"error: swash failed unexpectedly ({type(exc).__name__}: {' '.join(str(exc).split())[:300]}); "
             "this is a bug in swash, please report it with the command line")
        sys.exit(EXIT_BUG)


def script() -> None:
    """The `swash` console script and `python -m swash`: :func:`main`, then the process ends (:func:`_leave`)."""
    try:
        main()
        code: object = 0
    except SystemExit as done:
        code = done.code
    _leave(code)


def _leave(code: object) -> None:
    """End the process with ``code`` as ``sys.exit`` would, without tearing the interpreter down.

    Everything a command writes is written and closed before it returns, and the exit handlers of the
    libraries (worker pools, Dask) run here; what is skipped is only the interpreter's own teardown (freeing
    every module and object one by one), a tenth of a short command's time.
    """
    import atexit

    from .common import EXIT_BROKEN_PIPE, EXIT_USAGE

    if code is None:
        status = 0
    elif isinstance(code, int):
        status = code
    else:  # sys.exit("message"): the message on stderr, status 1
        print(code, file=sys.stderr)
        status = 1
    atexit._run_exitfuncs()
    try:
        sys.stdout.flush()
    except BrokenPipeError:  # the reader went away after the last line: as a Unix filter does
        status = EXIT_BROKEN_PIPE if status == 0 else status
    except OSError as exc:  # a full disk, a closed descriptor: one line, as for any output that cannot be written
        status = EXIT_USAGE
        try:
            sys.stderr.write(f"error: cannot write the standard output: {exc.strerror or exc}\n")
        except OSError:
            pass
    try:
        sys.stderr.flush()
    except OSError:
        pass
    os._exit(status)
