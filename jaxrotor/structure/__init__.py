"""Blade structural dynamics (thesis ch. 3): Hermite-cubic Euler-Bernoulli FEM of flapwise and
edgewise bending, rotor/blade assembly with the azimuth DOF, rotating modal analysis,
Campbell diagrams, modal (Ritz) reduction, the assumed-mode model, and blade faults.

Layout (each module imports only those before it): ``elements`` (shape functions, element
matrices; a public namespace) -> ``_operators`` (options, blade operators, rotor model, FEM
assembly, Rayleigh damping) -> ``_dynamics`` (equations of motion, energies) and ``_loads``
(load projection, tip deflection) -> ``_modal`` (eigen-analysis, Campbell) -> ``_build``
(the rotor model of a turbine: faults applied, damping fitted to the first modes) ->
``_reduced`` (Ritz and assumed-mode models); ``_faults`` changes element properties; ``_break`` (after ``_modal``) makes the model of a
broken blade. The
public API is what this package exports.
"""

from . import elements
from ._break import BrokenBlade, break_blade, break_radius, broken_fem_blade
from ._build import blade_modes_summary, build_rotor_model
from ._dynamics import accelerations, blade_azimuths, energies, rotor_dynamics
from ._faults import BilinearCrack, IceAccretion, PointMass, StiffnessLoss
from ._loads import element_shape_at, project_distributed_loads, root_moments, tip_deflection
from ._modal import (
    CampbellData,
    ModalResult,
    blade_modes,
    campbell,
    generalized_eigh,
    modal_damping_ratios,
    plot_campbell,
    rotor_blade_modes,
)
from ._operators import (
    BladeOperators,
    RotorModel,
    StructureOptions,
    blade_fem_operators,
    effective_stiffness,
    fem_operators,
    point_mass_operators,
    rayleigh_coefficients,
    with_rayleigh_damping,
)
from ._reduced import ASSUMED_MODE_DAMPING, assumed_mode_model, compare_reduction, elastodyn_damping, modal_basis, modal_reduction, static_deflection
from .elements import ElementProperties, element_properties, hermite

__all__ = [
    "BilinearCrack", "BladeOperators", "BrokenBlade", "CampbellData", "ElementProperties", "IceAccretion",
    "ModalResult", "PointMass", "RotorModel", "StiffnessLoss", "StructureOptions", "accelerations",
    "break_blade", "break_radius", "broken_fem_blade",
    "ASSUMED_MODE_DAMPING", "assumed_mode_model", "elastodyn_damping", "blade_azimuths", "blade_fem_operators", "blade_modes", "blade_modes_summary",
    "build_rotor_model", "campbell", "compare_reduction", "effective_stiffness", "element_shape_at",
    "element_properties", "elements", "energies", "fem_operators", "generalized_eigh", "hermite",
    "modal_basis", "modal_damping_ratios", "modal_reduction", "plot_campbell", "point_mass_operators",
    "project_distributed_loads", "rayleigh_coefficients", "root_moments", "rotor_blade_modes", "rotor_dynamics",
    "static_deflection",
    "tip_deflection", "with_rayleigh_damping",
]
