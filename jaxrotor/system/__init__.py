"""The coupled rotor-blade system: state, right-hand side, time integration, outputs."""

from ..errors import SimulationError
from ._build import STRUCTURAL_MODELS, build_system
from ._case import (FAULT_FLAGS, GDW_SETTINGS, INDUCTION_SOLVERS, REGION3_MODES, Case, FaultSetting, case_settings, fault_from_text, model_faults, read_case,
                    system_from_case)
from ._integrate import (DT_MIN, STEP_ICOEFF, STEP_PCOEFF, STIFF_FREQUENCY_HZ, Run, RunStatus, Simulation, SolveSettings, default_solver,
                         break_state, explain_failure, highest_frequency_hz, initial_state, loads_at, refine_status, save_times,
                         simulate, solve)
from ._outputs import (SENSOR_NOISE, VALIDITY_LIMITS, add_sensor_noise, channel_names, resolve_noise,
                       energy_balance, parse_noise, read_netcdf, summary,
                       to_dataset, validity, write_netcdf)
from ._rotor_system import (INFLOW_MODELS, BladeBreak, CouplingOptions, Loads, PreparedSystem, RotorSystem, after_break, before_break,
                            blade_pitch, evaluate, hub_wind, prepare, section_shapes, section_wind, torque_law,
                            vector_field)
from ._state import SystemState
from ._structural_jacobian import StructuralJacobian
from ._tuning import (REGION2_MODES, WIND_ESTIMATORS, OperatingSchedule, discon_controller, performance_splines, rotor_inertia,
                      tune_baseline_controller)

__all__ = [
    "STRUCTURAL_MODELS", "VALIDITY_LIMITS", "validity", "build_system", "energy_balance", "read_netcdf", "summary", "to_dataset", "write_netcdf",
    "CouplingOptions", "Loads", "RotorSystem", "Simulation", "SimulationError", "StructuralJacobian", "SystemState",
    "DT_MIN", "STEP_PCOEFF", "STEP_ICOEFF", "STIFF_FREQUENCY_HZ", "highest_frequency_hz", "RunStatus", "SolveSettings", "explain_failure",
    "default_solver", "evaluate", "initial_state", "loads_at", "PreparedSystem", "prepare", "section_shapes",
    "hub_wind", "section_wind",
    "simulate", "vector_field",
    "Run", "refine_status", "save_times", "solve",
    "BladeBreak", "after_break", "before_break", "break_state",
    "SENSOR_NOISE", "add_sensor_noise", "channel_names", "parse_noise", "resolve_noise",
    "Case", "FAULT_FLAGS", "GDW_SETTINGS", "INDUCTION_SOLVERS", "INFLOW_MODELS", "REGION2_MODES", "REGION3_MODES", "FaultSetting", "case_settings", "fault_from_text", "model_faults", "read_case",
    "system_from_case",
    "OperatingSchedule", "blade_pitch", "discon_controller", "performance_splines", "WIND_ESTIMATORS", "rotor_inertia", "torque_law", "tune_baseline_controller",
]
