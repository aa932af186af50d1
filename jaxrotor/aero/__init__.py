"""Aerodynamics: steady BEM (losses, induction solvers, rotor performance, Cp surfaces) and
the generalized dynamic wake (:mod:`jaxrotor.aero.gdw`)."""

from ._bem import (
    AbstractInductionSolver,
    BEMOptions,
    END_NODES,
    FixedPointInduction,
    InflowAngleBracket,
    InflowAngleTable,
    INDUCED_VELOCITY_LIMIT,
    SectionSolution,
    SectionStatus,
    blade_element_loads,
    inflow_angle_table,
    load_radii,
    loads_at_load_radii,
    section_radius,
    solve_sections,
)
from ._losses import (
    BUHL_SWITCH_K,
    axial_induction,
    axial_induction_from_thrust,
    buhl_thrust_coefficient,
    prandtl_hub_loss,
    prandtl_tip_loss,
)
from . import gdw
from .gdw import GDW_SWIRLS, GDWOptions, gdw_section_loads
from ._rotor import CpOptimum, CpSurface, RotorPerformance, blade_thrust_torque, cp_surface, optimum_cp, rotor_performance

__all__ = [
    "AbstractInductionSolver",
    "BEMOptions",
    "BUHL_SWITCH_K",
    "CpOptimum",
    "CpSurface",
    "END_NODES",
    "FixedPointInduction",
    "GDWOptions",
    "GDW_SWIRLS",
    "INDUCED_VELOCITY_LIMIT",
    "InflowAngleBracket",
    "InflowAngleTable",
    "RotorPerformance",
    "SectionSolution",
    "SectionStatus",
    "axial_induction",
    "blade_element_loads",
    "inflow_angle_table",
    "load_radii",
    "loads_at_load_radii",
    "axial_induction_from_thrust",
    "blade_thrust_torque",
    "buhl_thrust_coefficient",
    "cp_surface",
    "gdw",
    "gdw_section_loads",
    "optimum_cp",
    "prandtl_hub_loss",
    "prandtl_tip_loss",
    "rotor_performance",
    "section_radius",
    "solve_sections",
]
