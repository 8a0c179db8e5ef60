"""swash: dynamics of the variable-stroke swash plate mechanism.

The API is imported lazily so that ``import swash.model`` stays numpy-only.
"""

from __future__ import annotations

__version__ = "0.1.0"

_API = {
    "load_spec": "swash.io.spec_files",
    "Spec": "swash.io.spec",
    "SpecError": "swash.errors",
    "InputError": "swash.errors",
    "Design": "swash.model",
    "dal": "swash.api",
    "convert": "swash.api",
    "simulate": "swash.api",
    "bifurcate": "swash.api",
    "check": "swash.api",
    "stability_map": "swash.api",
    "tolerance": "swash.api",
    "cycle": "swash.api",
    "control": "swash.api",
    "periodic": "swash.api",
    "loop": "swash.api",
    "report": "swash.api",
}

__all__ = sorted(_API)


def __getattr__(name: str):
    if name in _API:
        import importlib

        return getattr(importlib.import_module(_API[name]), name)
    raise AttributeError(f"module 'swash' has no attribute {name!r}")
