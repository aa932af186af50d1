"""Module-scope fixtures for the structure tests: models and compiled functions built once."""

import equinox as eqx
import pytest

import jaxrotor as jr
from jaxrotor import structure as S


def uniform_blade(length=10.0, mass_density=5.0, stiffness=1.0e4, edge_stiffness=None):
    """A uniform untwisted cantilever (two stations) and its root/tip radii (hub radius 0)."""
    sb = jr.StructuralBlade(
        span_fraction=[0.0, 1.0],
        mass_density=[mass_density] * 2,
        flap_stiffness=[stiffness] * 2,
        edge_stiffness=[edge_stiffness or stiffness] * 2,
        structural_twist=[0.0, 0.0],
    )
    return sb


def uniform_ops(n_elements=15, hub_radius=0.0, length=10.0, options=S.StructureOptions(), **kw):
    sb = uniform_blade(length=length, **kw)
    return S.blade_fem_operators(sb, hub_radius, hub_radius + length, n_elements, options)


@pytest.fixture(scope="session")
def windpact():
    return jr.windpact15()


@pytest.fixture(scope="session")
def modes_fn():
    """``blade_modes`` compiled once (options and flags static)."""
    return eqx.filter_jit(S.blade_modes)


@pytest.fixture(scope="session")
def wp_model(windpact):
    """WindPACT FEM, 15 elements, default (mass-conserving) sampling, all terms on."""
    return S.build_rotor_model(windpact, 15)


@pytest.fixture(scope="session")
def wp_thesis(windpact):
    """WindPACT FEM as the thesis/probe: midpoint sampling, no in-plane softening."""
    return S.build_rotor_model(windpact, 15, S.StructureOptions.thesis(), sampling="midpoint", damping=None)


@pytest.fixture(scope="session")
def dyn_fn():
    """``rotor_dynamics`` compiled once per model structure."""
    return eqx.filter_jit(S.rotor_dynamics)


@pytest.fixture(scope="session")
def small(windpact):
    """WindPACT, 4 elements, every term on (incl. damping), blade 1 iced on element 2 (x3)."""
    return S.build_rotor_model(windpact, 4, faults=(S.IceAccretion(1, (2,), 3.0),))
