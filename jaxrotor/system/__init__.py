"""The coupled rotor-blade system: state, right-hand side, time integration, outputs."""

from .rotor_system import CouplingOptions, Loads, RotorSystem, evaluate, make_system, section_shapes, vector_field
from .integrate import Simulation, SimulationError, default_solver, initial_state, loads_at, simulate
from .state import SystemState
from .structural_jacobian import StructuralJacobian
from .build import STRUCTURAL_MODELS, build_system
from .outputs import energy_balance, read_netcdf, summary, to_dataset, write_netcdf

__all__ = [
    "STRUCTURAL_MODELS", "build_system", "energy_balance", "read_netcdf", "summary", "to_dataset", "write_netcdf",
    "CouplingOptions", "Loads", "RotorSystem", "Simulation", "SimulationError", "StructuralJacobian", "SystemState",
    "default_solver", "evaluate", "initial_state", "loads_at", "make_system", "section_shapes",
    "simulate", "vector_field",
]
