"""The GDW inflow in the coupled simulation (proposed with the coupling patch)."""

import numpy as np
import pytest

import jaxrotor as jr
from jaxrotor import system as sy
from jaxrotor._validate import InputError
from jaxrotor.system.case import Case


def test_gdw_inflow_in_simulation():
    turbine = jr.windpact15()
    rpm = 16.24
    out = {}
    for model in ("bemt", "gdw"):
        system = sy.build_system(turbine, wind=12.0, pitch=np.radians(15.0), inflow_model=model)
        y0 = sy.initial_state(system, rpm * np.pi / 30.0)
        assert (y0.inflow is None) == (model == "bemt")
        sim = sy.simulate(system, 2.0, y0, dt_save=0.5)
        out[model] = np.asarray(sim.loads.blade_thrust).sum(-1)
        assert np.all(np.isfinite(out[model]))
    # the BEMT start of the wake states: the same rotor thrust within 1 %
    np.testing.assert_allclose(out["gdw"], out["bemt"], rtol=0.01)


def test_case_inflow_option():
    with pytest.raises(InputError, match="inflow"):
        Case(inflow="dynamic").validate()
    assert Case(inflow="gdw").validate().inflow == "gdw"
