"""Session-scope fixtures for the structure tests: models and compiled functions built once
(the turbine itself is the suite-wide ``windpact`` fixture of ``tests/conftest.py``)."""

import equinox as eqx
import pytest

from jaxrotor import structure as S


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
