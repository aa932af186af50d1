"""ROSCO's immersion-and-invariance wind-speed estimator (jaxrotor.control.WindSpeedEstimator,
``WE_Mode`` 1): the error dynamics the module docstring derives (a decay at
(gamma / J) dT_a/dv onto the wind that balances the shaft), the tuned gain giving the chosen
rate at rated wind, its table's torque being the rotor's, and in closed loop TSR tracking on
it putting the rotor on the optimum tip-speed ratio."""

import jax
import jax.numpy as jnp
import numpy as np
import pytest

import jaxrotor as jr
from jaxrotor import control as ct
from jaxrotor import system as sy


@pytest.fixture(scope="module")
def tuned(windpact):
    """The tuned WindPACT controller with TSR tracking on the immersion-and-invariance
    estimate, its schedule and its system."""
    case = sy.Case(wind_speed=7.0, controller="baseline", region2="tsr-wind", wind_estimator="immersion-invariance",
                   rpm=13.9, t_final=40.0, dt_save=0.5)
    system, y0, _ = sy.system_from_case(case, windpact)
    controller, schedule = sy.tune_baseline_controller(system, region2="tsr-wind", wind_estimator="immersion-invariance")
    return controller, schedule, system, y0


def _decay(est, omega, pitch, wind, start, t_end, dt=0.01):
    """v_hat(t) of the estimator on a steady shaft (the torque that balances ``wind``), RK4."""
    torque = float(ct.estimator_torque(est, omega, pitch, wind)) / float(est.gearbox_ratio)
    rate = lambda v_i: ct.estimator_rate(est, v_i, omega, pitch, torque)  # noqa: E731

    def step(v_i, _):
        k1 = rate(v_i)
        k2 = rate(v_i + 0.5 * dt * k1)
        k3 = rate(v_i + 0.5 * dt * k2)
        k4 = rate(v_i + dt * k3)
        v_i = v_i + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        return v_i, ct.estimated_wind(est, v_i, omega)

    v_i0 = start - est.gamma * omega
    _, v = jax.lax.scan(step, jnp.asarray(v_i0), None, length=int(round(t_end / dt)))
    return np.arange(1, v.shape[0] + 1) * dt, np.asarray(v)


def test_estimate_decays_onto_the_wind_at_the_predicted_rate(tuned):
    """On a steady shaft at rated wind (torque balancing the wind, fine pitch, rated rotor
    speed) the estimate starts 2 m/s high and decays onto the wind; near it the error
    falls at the rate (gamma / J) dT_a/dv, which the tuning set to 0.5 rad/s."""
    controller, schedule, _, _ = tuned
    est = controller.wind_estimator
    omega = float(controller.torque.rated_generator_speed) / float(est.gearbox_ratio)
    v, fine = float(schedule.rated_wind_speed), float(schedule.fine_pitch)
    t, vhat = _decay(est, omega, fine, v, v + 2.0, 20.0)
    assert abs(vhat[-1] - v) < 1e-3
    h = 1e-3
    slope = float(ct.estimator_torque(est, omega, fine, v + h) - ct.estimator_torque(est, omega, fine, v - h)) / (2 * h)
    predicted = float(est.gamma) / float(est.inertia) * slope
    assert predicted == pytest.approx(0.5, rel=0.05)  # the table against the tuning's spline
    late = (t > 5.0) & (t < 10.0)
    measured = -np.polyfit(t[late], np.log(np.abs(vhat[late] - v)), 1)[0]
    assert measured == pytest.approx(predicted, rel=0.02)


def test_table_torque_is_the_rotors(tuned, windpact):
    """The estimator's table gives the rigid rotor's steady torque (BEM, one point between
    the table's nodes) within 1 %."""
    controller, _, system, _ = tuned
    est = controller.wind_estimator
    rpm, pitch, wind = 15.3, np.deg2rad(1.7), 8.3
    op = jr.OperatingPoint(wind_speed=wind, rotor_speed=rpm * np.pi / 30, pitch=pitch)
    perf = jr.rotor_performance(windpact, op, options=system.bem_options, solver=system.bem_solver)
    ours = float(ct.estimator_torque(est, rpm * np.pi / 30, pitch, wind))
    assert ours == pytest.approx(float(perf.torque), rel=0.01)


def test_bad_estimator_is_named(tuned):
    est = tuned[0].wind_estimator
    with pytest.raises(jr.InputError, match="WindSpeedEstimator.gamma"):
        ct.WindSpeedEstimator(0.0, est.inertia, est.radius, est.air_density, est.gearbox_ratio, est.pitch, est.tsr,
                              est.power_coefficient)
    with pytest.raises(jr.InputError, match="WindSpeedEstimator: power_coefficient of shape"):
        ct.WindSpeedEstimator(est.gamma, est.inertia, est.radius, est.air_density, est.gearbox_ratio, est.pitch,
                              est.tsr, est.power_coefficient.T)
    with pytest.raises(jr.InputError, match="--wind-estimator is used by --region2 tsr-wind and --peak-shaving only"):
        sy.Case(controller="baseline", wind_estimator="immersion-invariance",
                sources={"wind_estimator": "--wind-estimator", "region2": "--region2",
                         "peak_shaving": "--peak-shaving"}).validate()


def test_closed_loop_tsr_on_the_estimate(tuned):
    """7 m/s steady, TSR tracking on the estimate: the rotor settles on the optimum TSR
    within 0.1 % (measured 0.006 %), and the estimate (its filtered value) on the wind
    within 1 % (the elastic rotor's torque against the rigid table's)."""
    controller, schedule, system, y0 = tuned
    sim = sy.simulate(system, 40.0, y0, dt_save=0.5)
    omega = float(sim.y_end.rotor_speed)
    tsr = omega * float(system.turbine.rotor.tip_radius) / 7.0
    assert tsr == pytest.approx(float(system.controller.tracking.tsr), rel=1e-3)
    state = sim.y_end.control
    assert float(ct.controller_wind_estimate(system.controller, state)) == pytest.approx(7.0, rel=0.01)
    assert float(state.filtered_wind_estimate) == pytest.approx(7.0, rel=0.01)
