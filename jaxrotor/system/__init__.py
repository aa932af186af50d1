"""The coupled rotor-blade system: state, right-hand side, time integration, outputs."""

from .rotor_system import (CouplingOptions, Loads, PreparedSystem, RotorSystem, evaluate, prepare, section_shapes,
                           vector_field)
from .integrate import (DT_MIN, STIFF_FREQUENCY_HZ, RunStatus, highest_frequency_hz, Simulation, SolveSettings, default_solver, explain_failure, initial_state,
                        loads_at, simulate)
from ..errors import SimulationError
from .state import SystemState
from .structural_jacobian import StructuralJacobian
from .build import STRUCTURAL_MODELS, build_system
from .outputs import VALIDITY_LIMITS, energy_balance, read_netcdf, summary, to_dataset, validity, write_netcdf

__all__ = [
    "STRUCTURAL_MODELS", "VALIDITY_LIMITS", "validity", "build_system", "energy_balance", "read_netcdf", "summary", "to_dataset", "write_netcdf",
    "CouplingOptions", "Loads", "RotorSystem", "Simulation", "SimulationError", "StructuralJacobian", "SystemState",
    "DT_MIN", "STIFF_FREQUENCY_HZ", "highest_frequency_hz", "RunStatus", "SolveSettings", "explain_failure",
    "default_solver", "evaluate", "initial_state", "loads_at", "PreparedSystem", "prepare", "section_shapes",
    "simulate", "vector_field",
]
