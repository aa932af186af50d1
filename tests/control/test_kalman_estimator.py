"""ROSCO's extended-Kalman-filter wind-speed estimator (jaxrotor.control.KalmanWindEstimator,
``WE_Mode`` 2) in continuous time: against ROSCO's own discrete filter (its Fortran's steps
written out below) on one input series, its estimate on the wind that balances a steady shaft,
and in closed loop TSR tracking on it putting the rotor on the optimum tip-speed ratio.
(Against ROSCO's compiled controller: tests/control/test_rosco_compiled.py.)"""

import jax
import jax.numpy as jnp
import numpy as np
import pytest

import jaxrotor as jr
from jaxrotor import control as ct
from jaxrotor import system as sy
from jaxrotor.control import _kalman as K


@pytest.fixture(scope="module")
def tuned(windpact):
    """The tuned WindPACT controller with TSR tracking on the Kalman estimate, and its
    system from 13.9 rpm at 7 m/s."""
    case = sy.Case(wind_speed=7.0, controller="baseline", region2="tsr-wind", wind_estimator="kalman", rpm=13.9,
                   t_final=40.0, dt_save=0.5)
    system, y0, _ = sy.system_from_case(case, windpact)
    return system.controller, system, y0


def _rosco_discrete(est, ts, omega, pitch, torque, start_wind):
    """ROSCO's WE_Mode 2 (ControllerBlocks.f90, WindSpeedEstimator), one step per sample:
    prediction with the previous gain, measurement update; the torque input is the series
    itself (ROSCO's VS_LastGenTrqF after its filter). The estimate v_m + v_t per sample."""
    dt = ts[1] - ts[0]
    R, J, N, rho = (float(getattr(est, n)) for n in ("radius", "inertia", "gearbox_ratio", "air_density"))
    L, Ti, Rm = 6.0 * R, 0.18, 0.02
    cp_at = jax.jit(lambda b, lam: ct.power_coefficient_at(est, b, lam))
    aero = jax.jit(lambda w, b, v: ct.estimator_torque(est, w, b, v))
    x = np.array([omega[0], 0.0, max(start_wind, 3.0)])
    P = np.diag([0.01, 0.01, 1.0])
    k = np.zeros(3)
    out = []
    for i in range(len(ts)):
        om_r, v_t, v_m = x
        v_h = v_m + v_t
        a_op = np.interp(v_h, np.asarray(est.pole_wind_speed), np.asarray(est.poles))
        cp = max(0.0, float(cp_at(pitch[i], omega[i] * R / v_h)))
        c = 1.0 / (2.0 * J) * rho * np.pi * R**2 / om_r * 3.0 * cp * v_h**2
        F = np.array([[a_op, c, c], [0.0, -np.pi * v_m / (2 * L), -np.pi * v_t / (2 * L)], [0.0, 0.0, 0.0]])
        Q = np.diag([1e-5, np.pi * v_m**3 * Ti**2 / L, 4.0 / 600.0])
        dx = np.array([(float(aero(omega[i], pitch[i], v_h)) - N * torque[i]) / J, -np.pi * v_m / (2 * L) * v_t, 0.0])
        x = x + dt * dx
        P = P + dt * (F @ P + P @ F.T + Q - np.outer(k * Rm, k))
        k = P[:, 0] / (P[0, 0] + Rm)
        x = x + k * (omega[i] - x[0])
        P = (np.eye(3) - np.outer(k, [1.0, 0.0, 0.0])) @ P
        out.append(x[1] + x[2])
    return np.array(out)


def test_continuous_filter_follows_roscos_discrete_one(tuned):
    """One input series: a one-mass rotor on the filter's own table under the k w^2 law, in a
    wind ramping 8 -> 10 m/s over 30 s with +-0.5 m/s at 0.2 Hz on top (RK4 at 0.01 s).
    ROSCO's discrete filter at its 0.01 s sample time and jaxrotor's continuous one (RK4 at
    the same step, the torque input held per sample as ROSCO's): the estimates within
    0.02 m/s of each other throughout (measured 0.0072 m/s: the O(K) of the module
    docstring), and over the last period, after the ramp, both within 2 % of the wind's
    mean (measured -0.78 % and -0.77 %: the random-walk mean wind still catching up)."""
    controller, _, _ = tuned
    est = controller.wind_estimator
    assert isinstance(est, ct.KalmanWindEstimator) and float(est.sample_time) == ct.DEFAULT_SAMPLE_TIME
    dt = float(est.sample_time)
    ts = np.arange(0.0, 40.0, dt)
    k, n, inertia = float(controller.torque.region2_gain), float(est.gearbox_ratio), float(est.inertia)
    pitch = np.full_like(ts, float(controller.pitch.min_pitch))
    wind = 8.0 + 2.0 * np.clip(ts / 30.0, 0.0, 1.0) + 0.5 * np.sin(2 * np.pi * 0.2 * ts)
    aero = jax.jit(lambda w, v: ct.estimator_torque(est, w, pitch[0], v))

    def shaft(w, v):  # rad/s^2
        return (float(aero(w, v)) - n * k * (n * w) ** 2) / inertia

    omega = np.zeros_like(ts)
    omega[0] = float(controller.tracking.tsr) * 8.0 / float(est.radius)
    for i in range(ts.size - 1):
        w, v0, v1 = omega[i], wind[i], wind[i + 1]
        a = shaft(w, v0)
        b = shaft(w + 0.5 * dt * a, 0.5 * (v0 + v1))
        c = shaft(w + 0.5 * dt * b, 0.5 * (v0 + v1))
        d = shaft(w + dt * c, v1)
        omega[i + 1] = w + dt / 6 * (a + 2 * b + 2 * c + d)
    torque = k * (n * omega) ** 2
    rosco = _rosco_discrete(est, ts, omega, pitch, torque, 8.0)

    def rate(s, i):  # the torque filter at rest: its input the held sample
        return ct.kalman_rates(est, s, omega[i], pitch[i], s.torque, 1.0)

    def step(s, i):
        k1 = rate(s, i)
        k2 = rate(jax.tree_util.tree_map(lambda u, d: u + 0.5 * dt * d, s, k1), i)
        k3 = rate(jax.tree_util.tree_map(lambda u, d: u + 0.5 * dt * d, s, k2), i)
        k4 = rate(jax.tree_util.tree_map(lambda u, d: u + dt * d, s, k3), i)
        s = jax.tree_util.tree_map(lambda u, a, b, c, d: u + dt / 6 * (a + 2 * b + 2 * c + d), s, k1, k2, k3, k4)
        s = K.KalmanState(s.rotor_speed, s.turbulent_wind, s.mean_wind, s.covariance, torque[i], s.torque_rate)
        return s, ct.kalman_wind(s)

    omega, pitch, torque = jnp.asarray(omega), jnp.asarray(pitch), jnp.asarray(torque)
    s0 = ct.kalman_initial_state(est, omega[0], 8.0, torque[0])
    _, ours = jax.jit(lambda: jax.lax.scan(step, s0, jnp.arange(ts.size)))()
    ours = np.asarray(ours)
    assert np.abs(ours - rosco).max() < 0.02
    last = ts > ts[-1] - 5.0
    for estimate in (ours, rosco):
        assert np.mean(estimate[last]) == pytest.approx(np.mean(wind[last]), rel=0.02)
    assert np.ptp(ours) > 1.5  # the estimate followed the ramp


def test_closed_loop_tsr_on_the_kalman_estimate(tuned):
    """7 m/s steady, TSR tracking on the Kalman estimate (jaxrotor's tuned pole schedule):
    the rotor settles on the optimum TSR within 0.5 % and the estimate on the wind within
    1 % (the elastic rotor's torque against the rigid table's; measured at 8 m/s 0.2 %)."""
    controller, system, y0 = tuned
    sim = sy.simulate(system, 40.0, y0, dt_save=0.5)
    omega = float(sim.y_end.rotor_speed)
    tsr = omega * float(system.turbine.rotor.tip_radius) / 7.0
    assert tsr == pytest.approx(float(controller.tracking.tsr), rel=5e-3)
    state = sim.y_end.control
    assert float(ct.controller_wind_estimate(controller, state)) == pytest.approx(7.0, rel=0.01)
    assert float(state.filtered_wind_estimate) == pytest.approx(7.0, rel=0.01)
    p = np.asarray(state.kalman.covariance)
    np.testing.assert_allclose(p, p.T, atol=1e-12)  # symmetric, and the speed's variance settled small
    assert 0.0 < p[0, 0] < 1e-3


def test_bad_kalman_estimator_is_named(tuned):
    est = tuned[0].wind_estimator
    args = dict(inertia=est.inertia, radius=est.radius, air_density=est.air_density, gearbox_ratio=est.gearbox_ratio,
                pitch=est.pitch, tsr=est.tsr, power_coefficient=est.power_coefficient,
                pole_wind_speed=est.pole_wind_speed, poles=est.poles, sample_time=est.sample_time)
    with pytest.raises(jr.InputError, match="KalmanWindEstimator.sample_time: must be > 0"):
        ct.KalmanWindEstimator(**{**args, "sample_time": 0.0})
    from helpers import ROSCO_NREL5_DISCON

    for value, message in ((float("nan"), "read_discon.sample_time: must be finite, got nan"),
                           ("fast", "read_discon.sample_time: must be a number, got 'fast'")):
        with pytest.raises(jr.InputError, match=message):
            ct.read_discon(ROSCO_NREL5_DISCON, sample_time=value)
    with pytest.raises(jr.InputError, match="KalmanWindEstimator: poles and pole_wind_speed of one length"):
        ct.KalmanWindEstimator(**{**args, "poles": est.poles[:-1]})
    with pytest.raises(jr.InputError, match="KalmanWindEstimator: power_coefficient of shape"):
        ct.KalmanWindEstimator(**{**args, "power_coefficient": est.power_coefficient.T})
