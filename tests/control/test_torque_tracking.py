"""ROSCO's TSR-tracking torque control, peak shaving and the wind-speed estimate
(jaxrotor.control._tracking) in the baseline controller: the laws against their equations,
the tuning's torque-loop poles and peak-shaving table against the steady BEM, and closed-loop
runs: the optimum tip-speed ratio held exactly below rated, the thrust capped near rated.
(Against ROSCO's compiled controller: tests/control/test_rosco_compiled.py.)

One tuning and one compiled simulation serve both runs."""

import dataclasses

import jax.numpy as jnp
import numpy as np
import pytest

import jaxrotor as jr
from jaxrotor import control as ct
from jaxrotor import system as sy

RPM = 30.0 / np.pi


@pytest.fixture(scope="module")
def tuned(windpact):
    """The tuned controller with TSR tracking on the wind and peak shaving at 80 % (ROSCO's
    example), and its schedule."""
    system, _, _ = sy.system_from_case(sy.Case(wind_speed=12.0), windpact)
    return sy.tune_baseline_controller(system, region2="tsr-wind", peak_shaving=0.8)


def _tracking(reference="wind"):
    return ct.TorqueTracking(reference, kp=200.0, ki=50.0, tsr=7.0, radius=35.0, gearbox_ratio=88.0,
                             min_speed=40.0, min_torque=0.0, reference_frequency=0.3)


def test_tracking_law_estimate_and_rates(windpact):
    """The references: lambda V N / R from the estimate; on the k w^2 curve the power and
    torque references give the speed itself. The torque: K_P (w_f - w*) + I, w* clipped to
    [w_min, w_rated], saturated at rated torque; the integral holds at the limit and is
    pulled back onto a limit it is beyond; the estimate's two filters."""
    law = windpact.controller
    k, w_r, t_r = float(law.region2_gain), float(law.rated_generator_speed), float(law.rated_generator_torque)
    tr = _tracking()
    assert float(ct.raw_reference_speed(tr, k, 8.0, 0.0, 0.0)) == pytest.approx(7.0 * 8.0 / 35.0 * 88.0, rel=1e-15)
    w = 0.8 * w_r
    for ref in ("power", "torque"):
        assert float(ct.raw_reference_speed(_tracking(ref), k, None, k * w * w, w)) == pytest.approx(w, rel=1e-12)
    assert float(ct.tracked_speed(tr, 1e4, w_r)) == w_r and float(ct.tracked_speed(tr, 1.0, w_r)) == 40.0
    pc = ct.PitchController(w_r, [0.0, 0.3], [0.01, 0.01], [0.002, 0.002], min_pitch=0.0)
    c = ct.BaselineController(law, pc, tracking=tr, wind_filter_frequency=0.5)
    assert ct.needs_wind_estimate(c)
    state = ct.ControllerState.settled(w, 0.0, c, hub_wind=9.0)
    assert float(state.torque_integral) == pytest.approx(k * w * w, rel=1e-15)  # the k w^2 law at the start
    ref = float(state.reference_speed)
    assert ref == pytest.approx(7.0 * 9.0 / 35.0 * 88.0, rel=1e-15)
    torque = float(ct.loop_torque(c, state, w))
    assert 0.0 < torque < t_r and torque == pytest.approx(200.0 * (w - ref) + k * w * w, rel=1e-12)
    rates = ct.controller_rates(c, state, w, hub_wind=11.0)
    assert float(rates.wind_estimate) == pytest.approx(0.05 * 2.0)  # (omega_we / 10) (V_hub - V)
    assert float(rates.filtered_wind_estimate) == 0.0
    assert float(rates.reference_speed) == 0.0  # the filter at its input
    assert float(rates.torque_integral) == pytest.approx(50.0 * (w - ref))
    # saturated at rated torque, where the integral holds; beyond a limit it is pulled back
    at_top = dataclasses.replace(state, torque_integral=jnp.asarray(t_r), filtered_speed=jnp.asarray(w_r))
    assert float(ct.loop_torque(c, at_top, w_r)) == t_r
    assert float(ct.controller_rates(c, at_top, w_r, 8.0).torque_integral) == 0.0
    beyond = dataclasses.replace(at_top, torque_integral=jnp.asarray(t_r + 100.0))
    assert float(ct.controller_rates(c, beyond, w_r, 8.0).torque_integral) == pytest.approx(-ct.CLAMP_RATE
                                                                                             * 100.0)
    with pytest.raises(jr.InputError, match="give the hub wind"):
        ct.controller_rates(c, state, w)


def test_peak_shaving_raises_the_lower_pitch_limit():
    """The lower limit is max(fine, table(V_f)), the command saturated on it."""
    table = ct.PeakShaving([5.0, 10.0, 15.0], [0.0, 0.05, 0.02])
    pc = ct.PitchController(100.0, [0.0, 0.3], [0.01, 0.01], [0.002, 0.002], min_pitch=0.01, peak_shaving=table)
    state = ct.ControllerState(filtered_speed=90.0, integral=0.0, pitch=0.0, schedule_pitch=0.0,
                               schedule_pitch_rate=0.0, wind_estimate=12.5, filtered_wind_estimate=12.5)
    assert float(ct.lower_pitch_limit(pc, state)) == pytest.approx(0.035)
    assert float(ct.pitch_command(pc, state)) == pytest.approx(0.035)
    low = dataclasses.replace(state, filtered_wind_estimate=jnp.asarray(4.0))
    assert float(ct.lower_pitch_limit(pc, low)) == 0.01  # fine pitch where the table is below it
    with pytest.raises(jr.InputError, match="PeakShaving.wind_speed: must increase"):
        ct.PeakShaving([5.0, 5.0], [0.0, 0.1])
    with pytest.raises(jr.InputError, match="PeakShaving.wind_speed: must be finite, got nan"):
        ct.PeakShaving([5.0, np.nan], [0.0, 0.1])


def test_tuned_torque_loop_and_peak_shaving_table(windpact, tuned, performance):
    """The torque PI places s^2 + (N^2 Kp / J - A) s + N^2 Ki / J at 0.2 rad/s (ROSCO's
    omega_vs); the peak-shaving table is fine pitch at low wind, and where it is above, the
    BEM's steady thrust at its pitch is one cap (within 1 %), 80 % of the unshaved peak
    (within 2 %, the peak on another wind grid)."""
    controller, s = tuned
    tr = controller.tracking
    n, j = float(windpact.drivetrain.gearbox_ratio), s.inertia
    assert tr.reference == "wind" and float(tr.tsr) == pytest.approx(s.tsr_opt, rel=1e-12)
    c0 = n * n * float(tr.ki) / j
    assert np.sqrt(c0) == pytest.approx(0.2, rel=1e-9)
    table = controller.pitch.peak_shaving
    v, beta = np.asarray(table.wind_speed), np.asarray(table.min_pitch)
    assert np.all(beta[v < 8.0] == s.fine_pitch) and np.any(beta > s.fine_pitch + np.radians(1.0))
    omega_r = float(controller.pitch.reference_speed) / n
    radius = 35.0

    def thrust(x, b):
        omega = min(s.tsr_opt * x / radius, omega_r)
        return float(performance(windpact, jr.OperatingPoint(x, omega, b)).thrust)

    unshaved = max(thrust(x, s.pitch_at(x)) for x in np.linspace(9.0, 13.0, 17))
    shaved = [i for i in range(v.size) if beta[i] > s.fine_pitch + 1e-9 and v[i] <= s.rated_wind_speed + 1.0]
    assert len(shaved) >= 3
    caps = np.array([thrust(v[i], beta[i]) for i in shaved])
    np.testing.assert_allclose(caps, caps.mean(), rtol=0.01)
    assert caps.mean() == pytest.approx(0.8 * unshaved, rel=0.02)


@pytest.fixture(scope="module")
def run(windpact, tuned):
    """``run(wind, t_final, rpm)``: a closed-loop run in steady wind (one compiled solve)."""
    controller, schedule = tuned

    def go(wind, t_final, rpm):
        system = sy.build_system(windpact, wind=wind, pitch=schedule.pitch_at(wind), controller=controller)
        return sy.simulate(system, t_final, sy.initial_state(system, rpm / RPM), dt_save=0.25)

    return go


def test_tsr_tracking_holds_the_optimum_tip_speed_ratio(run, tuned):
    """At 7 m/s from 5 % below the optimum speed, the rotor settles on lambda_opt within
    0.1 % (the PI's integral removes the error; the k w^2 law lands within 2 %, the elastic
    rotor's optimum not the rigid one's), the wind estimate at the wind."""
    _, s = tuned
    sim = run(7.0, 60.0, 0.95 * s.tsr_opt * 7.0 / 35.0 * RPM)
    last = np.asarray(sim.ts) >= 50.0
    tsr = np.asarray(sim.states.rotor_speed)[last] * 35.0 / 7.0
    assert tsr.mean() == pytest.approx(s.tsr_opt, rel=1e-3)
    np.testing.assert_allclose(np.asarray(sim.states.control.wind_estimate), 7.0, rtol=1e-12)


def test_peak_shaving_caps_the_thrust_near_rated(run, tuned, windpact, performance):
    """Just below rated wind (region 2 1/2: the TSR reference is above rated speed) the torque
    loop holds rated speed and the pitch sits on the table's minimum, above fine pitch (the
    set-point smoother keeps the pitch loop off), and the rotor thrust is the BEM's there
    within 3 % (the elastic rotor)."""
    controller, s = tuned
    v = s.rated_wind_speed - 0.5
    sim = run(v, 40.0, min(s.tsr_opt * v / 35.0, float(controller.pitch.reference_speed) / 87.965) * RPM)
    last = np.asarray(sim.ts) >= 30.0
    beta = np.asarray(sim.states.control.pitch)[last]
    floor = float(ct.peak_shaving_pitch(controller.pitch.peak_shaving, v))
    assert floor > s.fine_pitch + np.radians(0.5)
    np.testing.assert_allclose(beta, floor, atol=np.radians(0.02))
    rated = float(controller.pitch.reference_speed) / 87.965
    np.testing.assert_allclose(np.asarray(sim.states.rotor_speed)[last], rated, rtol=5e-3)
    thrust = np.asarray(jnp.sum(sim.loads.blade_thrust, axis=-1))[last].mean()
    omega = float(np.asarray(sim.states.rotor_speed)[last].mean())
    assert thrust == pytest.approx(float(performance(windpact, jr.OperatingPoint(v, omega, floor)).thrust), rel=0.03)
