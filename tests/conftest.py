"""Shared, session-scoped fixtures: the turbines and the compiled functions that many
tests call, so that each is compiled once per test session."""

import equinox as eqx
import pytest

import jaxrotor as jr


@pytest.fixture(scope="session")
def windpact():
    """The bundled WindPACT 1.5 MW, polars interpolated linearly (AeroDyn)."""
    return jr.windpact15()


@pytest.fixture(scope="session")
def windpact_ccblade():
    """The bundled WindPACT 1.5 MW with CCBlade's spline-smoothed polars."""
    return jr.windpact15("ccblade")


@pytest.fixture(scope="session")
def performance():
    """``rotor_performance`` under ``eqx.filter_jit`` (options and solver are static)."""
    return eqx.filter_jit(jr.rotor_performance)


@pytest.fixture(scope="session")
def sections():
    """``solve_sections`` under ``eqx.filter_jit``."""
    return eqx.filter_jit(jr.solve_sections)
