"""The GDW inflow in the coupled simulation (proposed with the coupling patch)."""

import numpy as np
import pytest

import jaxrotor as jr
from jaxrotor import system as sy
from jaxrotor._validate import InputError
from jaxrotor.system import Case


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
    with pytest.raises(InputError, match="Case.inflow_model: must be one of 'bemt', 'gdw'"):
        Case(inflow_model="dynamic").validate()
    assert Case(inflow_model="gdw").validate().inflow_model == "gdw"


@pytest.mark.parametrize("kind", ["shear", "ramp"])
def test_gdw_runs_through_sheared_and_ramped_wind(kind):
    """Issue 5: a sheared (exponent 0.2) and a ramped wind case run to the end, finite."""
    from jaxrotor.wind import PowerLawShear, SteadyWind, WindTimeSeries

    turbine = jr.windpact15()
    if kind == "shear":
        wind = PowerLawShear(SteadyWind(12.0), hub_height=float(turbine.rotor.hub_height), exponent=0.2)
    else:
        wind = WindTimeSeries.ramp(0.5, 2.5, 12.0, 14.0)
    system = sy.build_system(turbine, wind=wind, pitch=np.radians(15.0), inflow_model="gdw")
    sim = sy.simulate(system, 4.0, sy.initial_state(system, 16.24 * np.pi / 30.0), dt_save=0.1)
    for leaf in (sim.states.inflow, sim.loads.blade_thrust, sim.loads.angle_of_attack, sim.states.q):
        assert np.all(np.isfinite(np.asarray(leaf)))
    thrust = np.asarray(sim.loads.blade_thrust)
    if kind == "shear":
        # the upper blade sees more wind: the blade thrusts differ at 1P
        assert np.ptp(thrust[-10:, 0]) > 0.01 * thrust[-10:, 0].mean()
    else:
        assert thrust[-1].sum() > thrust[0].sum()  # more wind, more thrust


def test_the_fallback_follows_the_run_mean_wind():
    """In the coupled system the GDW's 8 m/s test is made on the wind field's mean
    (``mean_hub_speed()``), not on the wind at the instant: at t = 0 both runs see 9 m/s,
    but the one falling to 5 m/s (mean 7 m/s) has the BEMT's loads and the steady 9 m/s one
    the wake's."""
    import equinox as eqx
    import jax.numpy as jnp

    from jaxrotor.aero import GDWOptions
    from jaxrotor.wind import WindTimeSeries

    turbine = jr.windpact15()
    om = 17.0 * np.pi / 30.0
    pitch = np.radians(1.0)
    falling = WindTimeSeries(jnp.array([0.0, 20.0]), jnp.array([9.0, 5.0]))
    induction = {}
    for name, wind, model in (("falling", falling, "gdw"), ("steady", 9.0, "gdw"), ("bemt", 9.0, "bemt")):
        system = sy.build_system(turbine, wind=wind, pitch=pitch, inflow_model=model,
                                 gdw_options=GDWOptions(swirl="momentum"))
        y0 = sy.initial_state(system, om)
        _, loads = eqx.filter_jit(sy.evaluate)(system, jnp.asarray(0.0), y0)
        induction[name] = np.asarray(loads.axial_induction)
    assert float(falling.mean_hub_speed()) == 7.0
    np.testing.assert_allclose(induction["falling"], induction["bemt"], rtol=1e-12)
    assert np.max(np.abs(induction["steady"] - induction["bemt"])) > 0.02
