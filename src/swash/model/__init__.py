"""The pure model core: equations, DAL, equilibria and equivalent designs (numpy only).

Names are imported from their modules on first use, so a command loads only the parts it needs.
No name here is also the name of one of its modules (import ``basis`` from
``swash.model.basis``): importing a module binds its name on the package.
"""

from __future__ import annotations

import importlib

_WHERE = {
    "acceleration": "equations",
    "acceleration_terms": "equations",
    "arm_lengths": "conversion",
    "centrifugal_B": "equations",
    "centrifugal_G": "equations",
    "centrifugal_G_jet": "equations",
    "centrifugal_G_slope": "equations",
    "centrifugal_H": "equations",
    "Coefficients": "coefficients",
    "Conversion": "conversion",
    "convert": "conversion",
    "dal_range": "conversion",
    "dal_value": "dal",
    "DalRange": "conversion",
    "Design": "design",
    "dimensionless_form": "dal",
    "DimensionlessForm": "dal",
    "EquilibriumProblem": "equilibrium",
    "follower_inertia": "equations",
    "gas_load": "equations",
    "follower_inertia_0": "equations",
    "inertia_A": "equations",
    "inertia_B": "equations",
    "inertia_J3": "equations",
    "inertia_M2": "equations",
    "inertia_terms": "coefficients",
    "moment_and_stiffness": "equations",
    "moment_rows": "coefficients",
    "Parameter": "parameters",
    "parameter": "parameters",
    "parameter_value": "equilibrium",
    "PARAMETERS": "parameters",
    "RPM": "units",
    "scaled_basis": "basis",
    "static_moment": "equations",
    "stiffness": "equations",
    "SWEEPABLE": "parameters",
    "trivial_stability": "dal",
}

__all__ = sorted(_WHERE)


def __getattr__(name: str):
    if name in _WHERE:
        value = getattr(importlib.import_module(f"{__name__}.{_WHERE[name]}"), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
