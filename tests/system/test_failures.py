"""Runs that cannot go on stop at once and say why; batches keep their good members; save
times never pass the end; runs outside the model's validity are flagged (not stopped).

The issue's probes (main at f6f0dea): a NaN pitch or an inf initial rotor speed burned
400,000 steps (~94 s) before a 'raise max_steps' message; a NaN member lost a whole
``lax.map`` batch; ``simulate(system, 0.3, y0)`` failed on a save time past the end; a
free rotor reached 97 rpm and a 99.9999 % stiffness loss a 41.8 m tip deflection, without
a word."""

import time
import warnings

import equinox as eqx
import jax.numpy as jnp
import numpy as np
import pytest

import jaxrotor as jr
from jaxrotor import structure as st
from jaxrotor import system as sy
from jaxrotor.system import RunStatus
from jaxrotor.system import save_times
from jaxrotor.wind import AbstractWindField

PITCH = np.radians(15.0)
NO_COUPLING = st.StructureOptions(rotor_coupling=False)


class _NaNAfter(AbstractWindField):
    """15 m/s until ``t_bad``, NaN after: a failure that only the running solve can see."""

    t_bad: float = 0.5

    def velocity(self, t, y, z):
        return jnp.where(t > self.t_bad, jnp.nan, 15.0) + 0.0 * y

    def mean_hub_speed(self):
        return jnp.asarray(15.0)


@pytest.fixture(scope="module")
def nan_wind_system(windpact):
    return sy.build_system(windpact, wind=_NaNAfter(), pitch=PITCH, structure_options=NO_COUPLING)


def test_save_times_never_pass_the_final_time():
    """Every t_final on a 0.1 s grid up to 600 s, with dt_save 0.05 and 0.1 (the issue: a
    third of them failed, e.g. 0.3, 0.35, 1.2, 18.4): the last save time is t_final or
    within one interval below it, and the times are strictly increasing."""
    for dt_save in (0.05, 0.1):
        for k in range(1, 6001):
            t_final = round(0.1 * k, 10)
            ts = save_times(0.0, t_final, dt_save)
            assert ts[-1] <= t_final and t_final - ts[-1] < dt_save * (1 - 1e-6)
            assert np.all(np.diff(ts) > 0)
    assert save_times(0.0, 0.3, 0.05)[-1] == 0.3


def test_short_run_ending_between_round_off_save_times(nan_wind_system):
    """The issue's example: ``simulate(system, 0.3, y0)`` with the default dt_save = 0.05."""
    sim = sy.simulate(nan_wind_system, 0.3, sy.initial_state(nan_wind_system, 2.0))
    assert float(sim.ts[-1]) == 0.3 and sim.ts.shape == (7,)
    assert int(sim.status) == RunStatus.successful


def test_non_finite_derivative_stops_at_once_and_names_the_cause(nan_wind_system):
    """The wind turns NaN at 0.5 s: the step size collapses to DT_MIN within a few dozen
    steps (not 400,000) and the message says when, how far the step size shrank, and that
    the wind field is the cause."""
    y0 = sy.initial_state(nan_wind_system, 2.0)
    start = time.perf_counter()
    with pytest.raises(jr.SimulationError) as err:
        sy.simulate(nan_wind_system, 2.0, y0)
    wall = time.perf_counter() - start
    msg = str(err.value)
    assert "\n" not in msg
    assert "stopped at t = 0.5 s of 2 s" in msg
    assert "the time derivative of the state is not finite" in msg
    assert "wind field gives a non-finite speed at t = 0.5" in msg
    steps = int(msg.split(" after ")[1].split(" steps")[0])
    assert steps < 200
    assert wall < 120.0  # compile included; the issue measured 94 s of stepping alone


def test_non_finite_state_with_constant_steps_stops_at_once(nan_wind_system):
    """Constant steps accept whatever they compute: the non-finite-state event ends the run
    on the first NaN step."""
    y0 = sy.initial_state(nan_wind_system, 2.0)
    sim = sy.simulate(nan_wind_system, 2.0, y0, fixed_step=0.01, check_result=False)
    assert int(sim.status) == RunStatus.non_finite_state
    assert float(sim.t_end) == pytest.approx(0.51, abs=1e-9)
    assert int(sim.stats["num_steps"]) == 51
    assert "the state became non-finite" in sim.messages()[0]


def test_non_finite_inputs_are_named_before_any_compilation(windpact, nan_wind_system):
    """A NaN pitch, an inf initial rotor speed: an InputError naming the entry, at once."""
    with pytest.raises(jr.InputError, match=r"PitchSchedule.pitch: must be finite, got nan"):
        sy.build_system(windpact, pitch=float("nan"))
    bad_pitch = eqx.tree_at(lambda s: s.pitch.pitch, nan_wind_system, jnp.array([jnp.nan]))
    y0 = sy.initial_state(nan_wind_system, 2.0)
    start = time.perf_counter()
    with pytest.raises(jr.InputError, match=r"simulate: system\.pitch\.pitch\[0\] must be finite, got nan"):
        sy.simulate(bad_pitch, 2.0, y0)
    with pytest.raises(jr.InputError, match=r"initial_state.rotor_speed: must be finite, got inf"):
        sy.initial_state(nan_wind_system, float("inf"))
    with pytest.raises(jr.InputError, match=r"simulate: y0\.rotor_speed must be finite, got nan"):
        sy.simulate(nan_wind_system, 2.0, eqx.tree_at(lambda y: y.rotor_speed, y0, jnp.asarray(jnp.nan)))
    assert time.perf_counter() - start < 1.0


@pytest.fixture(scope="module")
def free_rotor(windpact):
    """The generator off (a free-wheeling rotor) at 15 m/s, pitch 15 deg, from rated."""
    return sy.build_system(windpact, wind=15.0, pitch=PITCH, structure_options=NO_COUPLING,
                           coupling=sy.CouplingOptions(generator=False))


def test_overspeed_and_tip_mach_are_flagged_not_stopped(free_rotor):
    """A free rotor runs away (the issue: 97 rpm, tip speed 356 m/s): the run finishes, the
    dataset carries the monitors, and ValidityWarnings name the limits and when they were
    passed."""
    sim = sy.simulate(free_rotor, 12.0, sy.initial_state(free_rotor, jr.units.rpm_to_rad_s(20.0)), dt_save=0.1)
    assert int(sim.status) == RunStatus.successful
    with pytest.warns(jr.errors.ValidityWarning) as record:
        ds = sy.to_dataset(free_rotor, sim)
    notes = " ".join(str(w.message) for w in record)
    assert "rotor speed / rated" in notes and "tip Mach number" in notes
    assert ds.attrs["validity_rotor_speed_ratio_max"] > 1.25
    rpm = ds["RotSpeed"].values
    assert ds.attrs["validity_rotor_speed_ratio_max"] == pytest.approx(rpm.max() / (1800 / 87.965), rel=1e-9)
    assert ds.attrs["validity_tip_mach_max"] > 0.3
    t_over = ds["Time"].values[np.argmax(rpm > 1.25 * 1800 / 87.965)]
    assert f"first exceeded at t = {t_over:g} s" in notes
    stats = sy.summary(ds, window_s=5.0)
    assert stats["window_s"] == [pytest.approx(7.0), pytest.approx(12.0)]
    assert any("rotor speed / rated" in w for w in stats["validity_warnings"])


def test_extreme_stiffness_loss_is_flagged(windpact, free_rotor):
    """A 99.9999 % stiffness loss of every element of blade 1 (the issue: a 41.8 m in-plane
    tip deflection of a 33 m blade, silently): flagged as outside the linear beam model.
    (Same set-up and length as the free-rotor run: one compilation.)"""
    faults = (st.StiffnessLoss(0, tuple(range(15)), flap_fraction=0.999999, edge_fraction=0.999999),)
    system = sy.build_system(windpact, wind=15.0, pitch=PITCH, structure_options=NO_COUPLING,
                             coupling=sy.CouplingOptions(generator=False), faults=faults)
    sim = sy.simulate(system, 12.0, sy.initial_state(system, 1.0), dt_save=0.1, check_result=False)
    with pytest.warns(jr.errors.ValidityWarning) as record:
        ds = sy.to_dataset(system, sim)
    assert any("tip deflection / blade length" in str(w.message) and "small-deflection beam" in str(w.message)
               for w in record)
    assert ds.attrs["validity_tip_deflection_ratio_max"] > 0.1


def test_a_normal_run_has_no_validity_warning(nan_wind_system):
    """The first 0.3 s of the NaN-wind set-up are a normal 15 m/s run."""
    sim = sy.simulate(nan_wind_system, 0.3, sy.initial_state(nan_wind_system, 2.0))
    with warnings.catch_warnings():
        warnings.simplefilter("error", jr.errors.ValidityWarning)
        ds = sy.to_dataset(nan_wind_system, sim)
    assert ds.attrs["validity_warnings"] == ""
    assert 0.0 < ds.attrs["validity_tip_deflection_ratio_max"] < 0.1
    assert 0.0 < ds.attrs["validity_tip_mach_max"] < 0.3
