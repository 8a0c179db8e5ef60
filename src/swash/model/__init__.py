"""The pure model core: equations, DAL, equilibria and equivalent designs (numpy only)."""

from .basis import basis, scaled_basis
from .coefficients import Coefficients, inertia_terms, moment_rows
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
    speed_squared,
    static_moment,
    stiffness,
)
from .equilibrium import EquilibriumProblem, coefficients, parameter_value
from .parameters import PARAMETERS, RPM, SWEEPABLE, Parameter, parameter

__all__ = [
    "PARAMETERS",
    "RPM",
    "SWEEPABLE",
    "Coefficients",
    "Conversion",
    "DalRange",
    "Design",
    "DimensionlessForm",
    "EquilibriumProblem",
    "Parameter",
    "acceleration",
    "acceleration_terms",
    "arm_lengths",
    "basis",
    "centrifugal_B",
    "centrifugal_G",
    "centrifugal_G_slope",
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
    "inertia_terms",
    "moment_rows",
    "parameter",
    "parameter_value",
    "scaled_basis",
    "speed_squared",
    "static_moment",
    "stiffness",
    "trivial_stability",
]
