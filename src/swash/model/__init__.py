"""The pure model core: equations, DAL, equilibria and equivalent designs (numpy only)."""

from .conversion import Conversion, DalRange, arm_lengths, convert, dal_range
from .dal import DimensionlessForm, dal_value, dimensionless_form, trivial_stability
from .design import Design
from .equations import (
    acceleration,
    acceleration_terms,
    centrifugal_B,
    centrifugal_G,
    centrifugal_G_slope,
    centrifugal_H,
    follower_inertia,
    follower_inertia_0,
    inertia_A,
    inertia_B,
    inertia_J3,
    inertia_M2,
    static_moment,
)
from .equilibrium import PARAMETER_DIMENSIONS, PARAMETERS, EquilibriumProblem, coefficients, parameter_value

__all__ = [
    "PARAMETERS",
    "PARAMETER_DIMENSIONS",
    "Conversion",
    "DalRange",
    "Design",
    "DimensionlessForm",
    "EquilibriumProblem",
    "acceleration",
    "acceleration_terms",
    "centrifugal_G",
    "centrifugal_G_slope",
    "arm_lengths",
    "centrifugal_B",
    "centrifugal_H",
    "coefficients",
    "convert",
    "dal_range",
    "dal_value",
    "dimensionless_form",
    "follower_inertia",
    "follower_inertia_0",
    "inertia_A",
    "inertia_B",
    "inertia_J3",
    "inertia_M2",
    "parameter_value",
    "static_moment",
    "trivial_stability",
]
