"""ShiftedWind: a field plus a uniform longitudinal shift, the other components kept."""

import numpy as np
import pytest

import jaxrotor as jr
from jaxrotor.wind import PowerLawShear, ShiftedWind, SteadyWind


def test_shift_adds_to_the_longitudinal_component_only():
    base = PowerLawShear(SteadyWind(10.0), hub_height=80.0, exponent=0.2)
    field = ShiftedWind(base, -0.7)
    z = np.array([40.0, 80.0, 120.0])
    assert np.allclose(field.velocity(0.0, 0.0, z), base.velocity(0.0, 0.0, z) - 0.7)
    u, v, w = field.velocity_uvw(1.0, 5.0, z)
    u0, v0, w0 = base.velocity_uvw(1.0, 5.0, z)
    assert np.allclose(u, u0 - 0.7) and np.allclose(v, v0) and np.allclose(w, w0)


def test_bad_shift_is_named():
    with pytest.raises(jr.InputError, match="ShiftedWind.*shift"):
        ShiftedWind(SteadyWind(10.0), float("nan"))
