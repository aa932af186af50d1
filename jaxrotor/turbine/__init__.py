"""Turbine data: validated pytrees, polars, OpenFAST loading, the bundled WindPACT 1.5 MW."""

from . import plausibility
from ._airfoil import Airfoil, PolarTable, spline_smoothed, wrap_angle
from ._bundled import windpact15, windpact15_path
from ._model import (
    AeroBlade,
    Drivetrain,
    Environment,
    OperatingPoint,
    Rotor,
    StructuralBlade,
    TorqueController,
    Turbine,
)
from ._openfast import FastFile, load_openfast, read_aerodyn_blade, read_airfoil, read_elastodyn_blade

__all__ = [
    "AeroBlade",
    "Airfoil",
    "Drivetrain",
    "Environment",
    "FastFile",
    "OperatingPoint",
    "PolarTable",
    "Rotor",
    "StructuralBlade",
    "TorqueController",
    "Turbine",
    "load_openfast",
    "plausibility",
    "read_aerodyn_blade",
    "read_airfoil",
    "read_elastodyn_blade",
    "spline_smoothed",
    "windpact15",
    "windpact15_path",
    "wrap_angle",
]
