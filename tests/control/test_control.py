"""Generator torque law (ServoDyn simple variable-speed control) and pitch schedules."""

import jax
import jax.numpy as jnp
import numpy as np
import pytest

import jaxrotor as jr
from jaxrotor.control import PitchSchedule, generator_torque


def test_torque_law_regions(windpact):
    c = windpact.controller
    k, w_rated, t_rated = float(c.region2_gain), float(c.rated_generator_speed), float(c.rated_generator_torque)
    w = jnp.linspace(0.0, 0.99 * w_rated, 50)
    np.testing.assert_allclose(generator_torque(c, w), k * w**2, rtol=1e-12)  # region 2
    assert float(generator_torque(c, 1.01 * w_rated)) == t_rated  # region 3
    assert float(generator_torque(c, -10.0)) == pytest.approx(-k * 100.0)  # opposes reverse rotation
    # a controller with a real region 2 1/2: continuous at both ends of it
    c2 = jr.TorqueController(k, w_rated, t_rated, slip=0.1)
    w_sync = w_rated / 1.1
    slope = t_rated / (w_rated - w_sync)
    w_tr = (slope - np.sqrt(slope * (slope - 4 * k * w_sync))) / (2 * k)
    for w0 in (w_tr, w_rated):
        lo, hi = generator_torque(c2, w0 - 1e-7), generator_torque(c2, w0 + 1e-7)
        assert float(hi) == pytest.approx(float(lo), rel=1e-5)


def test_pitch_schedule():
    step = PitchSchedule.step(10.0, 0.1, 0.3, duration=0.5)
    assert float(step(0.0)) == 0.1 and float(step(20.0)) == pytest.approx(0.3)
    assert float(step(10.25)) == pytest.approx(0.2)  # linear ramp
    assert float(jax.grad(step)(10.25)) == pytest.approx(0.4)  # rad/s
    assert float(PitchSchedule.constant(0.2)(123.0)) == 0.2
    np.testing.assert_allclose(PitchSchedule.from_deg([0, 1], [0, 90])(0.5), np.pi / 4)
    with pytest.raises(jr.InputError, match="PitchSchedule.times"):
        PitchSchedule([1.0, 0.0], [0.0, 0.1])
    with pytest.raises(jr.InputError, match="duration"):
        PitchSchedule.step(1.0, 0.0, 0.1, duration=0.0)
