"""Prandtl losses and the Buhl correction: limits and continuity (thesis Eqs. 2.39-2.44)."""

import jax
import jax.numpy as jnp
import numpy as np
import pytest

from jaxrotor.aero import (
    BUHL_SWITCH_K,
    axial_induction,
    axial_induction_from_thrust,
    buhl_thrust_coefficient,
    prandtl_hub_loss,
    prandtl_tip_loss,
)


def test_tip_loss_limits():
    r = jnp.linspace(1.75, 35.0, 200)
    f = prandtl_tip_loss(r, 35.0, jnp.full_like(r, 0.1), 3)
    assert float(f[-1]) == pytest.approx(0.0, abs=1e-7)
    assert np.all(np.diff(np.asarray(f)) <= 1e-15)  # decreasing towards the tip
    assert np.all((np.asarray(f) >= 0) & (np.asarray(f) <= 1))
    # far inboard with a small inflow angle the loss vanishes
    assert float(prandtl_tip_loss(5.0, 35.0, 0.05, 3)) == pytest.approx(1.0, abs=1e-12)
    # closed form at one point: f = B (R - r) / (2 r sin phi)
    r0, phi = 30.0, 0.2
    expo = 3 * (35.0 - r0) / (2 * r0 * np.sin(phi))
    assert float(prandtl_tip_loss(r0, 35.0, phi, 3)) == pytest.approx(2 / np.pi * np.arccos(np.exp(-expo)), rel=1e-14)


def test_hub_loss_limits_and_sign_of_phi():
    r = jnp.linspace(1.75, 35.0, 200)
    f = prandtl_hub_loss(r, 1.75, jnp.full_like(r, 0.3), 3)
    assert float(f[0]) == pytest.approx(0.0, abs=1e-7)
    assert np.all(np.diff(np.asarray(f)) >= -1e-15)
    # |sin(phi)|: the loss is even in phi (reversed flow gives the same loss, not NaN)
    assert float(prandtl_hub_loss(3.0, 1.75, -0.3, 3)) == pytest.approx(float(prandtl_hub_loss(3.0, 1.75, 0.3, 3)))


@pytest.mark.parametrize("loss", [0.2, 0.6, 1.0])
def test_buhl_meets_momentum_with_value_and_slope(loss):
    a0 = 0.4
    momentum = lambda a: 4 * loss * a * (1 - a)  # noqa: E731
    assert float(buhl_thrust_coefficient(a0, loss)) == pytest.approx(momentum(a0), rel=1e-13)
    assert float(jax.grad(buhl_thrust_coefficient)(a0, loss)) == pytest.approx(float(jax.grad(momentum)(a0)), rel=1e-12)
    # the switch C_T = 0.96 F is a = 0.4 on the momentum branch
    assert momentum(a0) == pytest.approx(0.96 * loss)


@pytest.mark.parametrize("loss", [0.3, 0.7, 1.0])
def test_induction_continuous_at_buhl_switch(loss):
    ct_switch = 0.96 * loss
    eps = 1e-9
    below = float(axial_induction_from_thrust(ct_switch - eps, loss))
    above = float(axial_induction_from_thrust(ct_switch + eps, loss))
    assert below == pytest.approx(0.4, abs=1e-6)
    assert above == pytest.approx(below, abs=1e-6)
    # kappa form (Ning): switch at kappa = 2/3 F, a = 0.4 on both sides
    k = BUHL_SWITCH_K * loss
    a_lo, a_hi = float(axial_induction(k - eps, loss)), float(axial_induction(k + eps, loss))
    assert a_lo == pytest.approx(0.4, abs=1e-8)
    assert a_hi == pytest.approx(a_lo, abs=1e-7)


@pytest.mark.parametrize("loss", [0.3, 1.0])
def test_buhl_inverse_roundtrip(loss):
    a = jnp.linspace(0.41, 0.95, 30)
    ct = buhl_thrust_coefficient(a, loss)
    np.testing.assert_allclose(axial_induction_from_thrust(ct, loss), a, rtol=1e-10)
    # kappa = C_T / (4 (1 - a)^2) gives back the same a
    np.testing.assert_allclose(axial_induction(ct / (4 * (1 - a) ** 2), loss), a, rtol=1e-9)
