"""jaxrotor: a differentiable aeroelastic solver for wind-turbine rotor-blade systems.

Float64 is switched on here, once, for the whole package: every physics function in
jaxrotor expects double precision (the blade finite-element model spans eight orders of
magnitude in stiffness, and finite-difference gradient checks need it).
"""

import jax

jax.config.update("jax_enable_x64", True)

from . import errors, units  # noqa: E402
from .errors import InputError, JaxrotorError, JaxrotorWarning, SimulationError  # noqa: E402
from .turbine import (  # noqa: E402
    AeroBlade,
    Airfoil,
    Drivetrain,
    Environment,
    OperatingPoint,
    PolarTable,
    Rotor,
    StructuralBlade,
    TorqueController,
    Turbine,
    load_openfast,
    windpact15,
)
from .aero import (  # noqa: E402
    BEMOptions,
    FixedPointInduction,
    InflowAngleBracket,
    InflowAngleTable,
    RotorPerformance,
    SectionSolution,
    cp_surface,
    optimum_cp,
    rotor_performance,
    solve_sections,
)

# every subpackage and public module is an attribute after ``import jaxrotor``; imported
# eagerly: those that nothing above imports add ~20 ms (1-2 %, python -X importtime)
from . import aero, analysis, cli, control, io, numerics, plots, structure, sweeps, system, turbine, wind  # noqa: E402
from .analysis import Identification, identify  # noqa: E402
from .structure import StructureOptions, blade_modes_summary, build_rotor_model  # noqa: E402

__version__ = "0.1.0"

__all__ = [
    "AeroBlade",
    "Airfoil",
    "BEMOptions",
    "Drivetrain",
    "Environment",
    "FixedPointInduction",
    "InputError",
    "JaxrotorError",
    "JaxrotorWarning",
    "SimulationError",
    "errors",
    "InflowAngleBracket",
    "InflowAngleTable",
    "OperatingPoint",
    "PolarTable",
    "Rotor",
    "RotorPerformance",
    "SectionSolution",
    "StructuralBlade",
    "StructureOptions",
    "TorqueController",
    "Turbine",
    "blade_modes_summary",
    "build_rotor_model",
    "cp_surface",
    "load_openfast",
    "optimum_cp",
    "rotor_performance",
    "solve_sections",
    "aero",
    "analysis",
    "Identification",
    "identify",
    "cli",
    "control",
    "io",
    "numerics",
    "plots",
    "structure",
    "sweeps",
    "system",
    "turbine",
    "wind",
    "units",
    "windpact15",
]
