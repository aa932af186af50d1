"""Blade structural dynamics (thesis ch. 3): Hermite-cubic Euler-Bernoulli FEM of flapwise and
edgewise bending, rotor/blade assembly with the azimuth DOF, rotating modal analysis,
Campbell diagrams, modal (Ritz) reduction, the assumed-mode model, and blade faults.

Layout: ``elements`` (shape functions, element matrices) -> ``assembly`` (operators,
equations of motion, loads, energies) -> ``modal`` (eigen-analysis, Campbell) ->
``reduced`` (Ritz and assumed-mode models); ``faults`` changes element properties.
"""

from .assembly import (
    BladeOperators,
    RotorModel,
    StructureOptions,
    accelerations,
    blade_fem_operators,
    blade_azimuths,
    build_rotor_model,
    effective_stiffness,
    element_shape_at,
    energies,
    fem_operators,
    project_distributed_loads,
    rayleigh_coefficients,
    rotor_dynamics,
    tip_deflection,
    with_rayleigh_damping,
)
from .elements import ElementProperties, element_properties, hermite
from .faults import BilinearCrack, IceAccretion, StiffnessLoss
from .modal import (
    CampbellData,
    ModalResult,
    blade_modes,
    blade_modes_summary,
    campbell,
    generalized_eigh,
    modal_damping_ratios,
    plot_campbell,
    rotor_blade_modes,
)
from .reduced import assumed_mode_model, compare_reduction, modal_basis, modal_reduction, static_deflection

__all__ = [
    "BilinearCrack", "BladeOperators", "CampbellData", "ElementProperties", "IceAccretion",
    "ModalResult", "RotorModel", "StiffnessLoss", "StructureOptions", "accelerations",
    "assumed_mode_model", "blade_azimuths", "blade_fem_operators", "blade_modes", "blade_modes_summary",
    "build_rotor_model", "campbell", "compare_reduction", "effective_stiffness", "element_shape_at",
    "element_properties", "energies", "fem_operators", "generalized_eigh", "hermite",
    "modal_basis", "modal_damping_ratios", "modal_reduction", "plot_campbell", "project_distributed_loads",
    "rayleigh_coefficients", "rotor_blade_modes", "rotor_dynamics", "static_deflection",
    "tip_deflection", "with_rayleigh_damping",
]
