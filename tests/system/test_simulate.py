"""Coupled aeroelastic simulation (thesis ch. 3.3.4, 4.1-4.6): steady state against the
steady BEM equilibrium and OpenFAST, the thesis' qualitative findings for the gravity,
coupling and FSI switches, energy balance, gradients, bad input.

All runs in this module share one set-up (15 m/s, pitch 15 deg, 40 s from 10 rpm, reduced
structure) so that each variant compiles once."""

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
import pytest
import scipy.optimize

import jaxrotor as jr
from helpers import central_difference
from jaxrotor import structure as st
from jaxrotor import system as sy
from jaxrotor.plots import amplitude_spectrum

T_FINAL, RPM0, WIND, PITCH = 40.0, 10.0, 15.0, np.radians(15.0)
STATS_FROM = 25.0  # s: statistics over 25-40 s (the rotor speed settles in ~12 s)


def _run(turbine, options=st.StructureOptions(rotor_coupling=False), coupling=sy.CouplingOptions(), **kw):
    system = sy.build_system(turbine, wind=WIND, pitch=PITCH, structure_options=options, coupling=coupling, **kw)
    sim = sy.simulate(system, T_FINAL, sy.initial_state(system, jr.units.rpm_to_rad_s(RPM0)))
    return system, sim, sy.to_dataset(system, sim)


@pytest.fixture(scope="module")
def base(windpact):
    """Coupling terms off, as the thesis' comparisons with FAST."""
    return _run(windpact)


def _late(ds, name):
    return ds[name].values[ds["Time"].values >= STATS_FROM]


def test_steady_state_is_the_bem_torque_balance(base, windpact):
    """Mean rotor speed where steady BEM torque equals the generator torque N^3 k Omega^2."""
    _, _, ds = base
    n = float(windpact.drivetrain.gearbox_ratio)
    k = float(windpact.controller.region2_gain)
    q = jax.jit(lambda w: jr.rotor_performance(windpact, jr.OperatingPoint(WIND, w, PITCH)).torque)
    omega_eq = scipy.optimize.brentq(lambda w: float(q(w)) - n**3 * k * w**2, 1.5, 2.5, xtol=1e-12)
    rpm = _late(ds, "RotSpeed")
    assert rpm.mean() == pytest.approx(jr.units.rad_s_to_rpm(omega_eq), rel=2e-4)
    # torque balance of the means: aerodynamic = N x generator
    assert _late(ds, "RotTorq").mean() == pytest.approx(n * _late(ds, "GenTq").mean(), rel=2e-3)
    # GenPwr = 95 % of the shaft power
    assert _late(ds, "GenPwr").mean() == pytest.approx(
        0.95 * (_late(ds, "GenTq") * _late(ds, "GenSpeed") * np.pi / 30).mean(), rel=1e-9)


def test_against_openfast_steady(base):
    """The default set-up (CCBlade's end nodes, 2 + 1 FEM modes) against OpenFAST v5: 19.831
    rpm, OoPDefl1 0.6287 / 0.1041 m, IPDefl1 -0.2009 / 0.3766 m, 1P dominant.

    Measured: 20.10 rpm (+1.4 %), OoP mean 0.735 m (+17 %), IP p2p 0.362 m (-3.9 %). The
    offsets are AeroDyn's tip node (a = 1: negative loads at the tip), which CCBlade's
    convention does not have: see :func:`test_openfast_like_setup_against_openfast`."""
    _, _, ds = base
    assert _late(ds, "RotSpeed").mean() == pytest.approx(19.831, rel=0.015)
    assert np.ptp(_late(ds, "IPDefl1")) == pytest.approx(0.3766, rel=0.10)
    assert _late(ds, "IPDefl1").mean() == pytest.approx(-0.2009, rel=0.20)
    assert _late(ds, "OoPDefl1").mean() == pytest.approx(0.6287, rel=0.20)
    t = ds["Time"].values[ds["Time"].values >= STATS_FROM]
    f, a = amplitude_spectrum(t, _late(ds, "OoPDefl1"))
    one_p = _late(ds, "RotSpeed").mean() / 60
    assert abs(f[np.argmax(a[1:]) + 1] - one_p) < 1.5 / (t[-1] - t[0])


@pytest.fixture(scope="module")
def openfast_like(windpact):
    """The OpenFAST reference set-up replicated: ElastoDyn's blade model (2 flap + 1 edge
    twisted polynomial modes, midpoint-sampled properties), AeroDyn's end-node treatment and
    the deck's AIDrag = TIDrag = False; coupling terms off, tilt 0."""
    return _run(windpact, structural_model="elastodyn",
                bem_options=jr.BEMOptions(end_nodes="aerodyn", drag_in_induction=False))


def test_openfast_like_setup_against_openfast(openfast_like):
    """Issue targets against OpenFAST v5 (15 m/s, pitch 15 deg): mean rotor speed within 1 %
    (19.831 rpm), mean OoPDefl1 within 5 % (0.6287 m), IPDefl1 peak-to-peak within 10 %
    (0.3766 m), 1P dominant; also OoP peak-to-peak (0.1041 m) and mean IPDefl1 (-0.2009 m).
    Measured over 120-150 s of a 150 s run: 19.84 rpm (+0.0 %), 0.621 m (-1.2 %), 0.371 m
    (-1.6 %), 0.105 m (+0.8 %), -0.193 m (-3.9 %)."""
    _, _, ds = openfast_like
    assert _late(ds, "RotSpeed").mean() == pytest.approx(19.831, rel=0.01)
    assert _late(ds, "OoPDefl1").mean() == pytest.approx(0.6287, rel=0.05)
    assert np.ptp(_late(ds, "IPDefl1")) == pytest.approx(0.3766, rel=0.10)
    assert np.ptp(_late(ds, "OoPDefl1")) == pytest.approx(0.1041, rel=0.05)
    assert _late(ds, "IPDefl1").mean() == pytest.approx(-0.2009, rel=0.10)
    assert _late(ds, "RotTorq").mean() == pytest.approx(692.0, rel=0.01)  # kN m
    assert _late(ds, "RotThrust").mean() == pytest.approx(114.49, rel=0.01)  # kN
    t = ds["Time"].values[ds["Time"].values >= STATS_FROM]
    f, a = amplitude_spectrum(t, _late(ds, "OoPDefl1"))
    one_p = _late(ds, "RotSpeed").mean() / 60
    assert abs(f[np.argmax(a[1:]) + 1] - one_p) < 1.5 / (t[-1] - t[0])


def test_rotor_speed_transient_like_openfast(base):
    """From 10 rpm: OpenFAST 17.813, 19.520, 19.824 rpm at 5, 10, 20 s. Same inertia and
    torque laws: the spin-up follows within the steady offset (1.4 %) plus 2 %."""
    _, _, ds = base
    rpm = ds["RotSpeed"].interp(Time=[5.0, 10.0, 20.0]).values
    np.testing.assert_allclose(rpm, [17.813, 19.520, 19.824], rtol=0.035)
    assert np.all(np.diff(rpm) > 0)


def test_gravity_drives_the_in_plane_vibration(base, windpact):
    _, _, ds = base
    _, _, ds_g0 = _run(windpact, st.StructureOptions(rotor_coupling=False, gravity=False))
    p2p_g, p2p_0 = np.ptp(_late(ds, "IPDefl1")), np.ptp(_late(ds_g0, "IPDefl1"))
    assert p2p_0 < 0.02 * p2p_g
    # the means do not depend on gravity (no tilt, no cone)
    assert _late(ds_g0, "RotSpeed").mean() == pytest.approx(_late(ds, "RotSpeed").mean(), rel=1e-4)


def test_angle_of_attack_oscillates_only_with_fsi(base, windpact):
    _, _, ds = base
    _, _, ds_nofsi = _run(windpact, coupling=sy.CouplingOptions(fsi=False))
    node = "AB1N012Alpha"
    std_fsi, std_nofsi = _late(ds, node).std(), _late(ds_nofsi, node).std()
    assert std_fsi > 1e-3  # deg: the blade's 1P in-plane vibration changes the inflow
    # without FSI only the last of the slow spin-up drift remains (no 1P)
    assert std_nofsi < 1e-2 * std_fsi


def test_coupling_puts_a_3p_line_on_the_rotor(base, windpact):
    """Thesis ch. 4.4-4.5: with the rotor-elastic coupling terms the rotor speed carries a
    3P line (the three blades' gravity-driven edge motion no longer cancels)."""
    _, _, ds = base
    _, _, ds_c = _run(windpact, st.StructureOptions(rotor_coupling=True))
    t = ds["Time"].values[ds["Time"].values >= STATS_FROM]

    def amp_3p(d):
        f, a = amplitude_spectrum(t, _late(d, "RotSpeed"))
        three_p = 3 * _late(d, "RotSpeed").mean() / 60
        return a[np.argmin(np.abs(f - three_p))]

    assert amp_3p(ds_c) > 3 * amp_3p(ds)


def test_energy_is_conserved_without_loads_and_damping(windpact):
    """Free rotor in vacuum with gravity, all coupling terms on, no damping: the mechanical
    energy is constant (the equations come from one Lagrangian)."""
    system = sy.build_system(windpact, wind=WIND, pitch=PITCH,
                             structure_options=st.StructureOptions(damping=False),
                             coupling=sy.CouplingOptions(aerodynamics=False, generator=False))
    y0 = sy.initial_state(system, jr.units.rpm_to_rad_s(20.0))
    y0 = eqx.tree_at(lambda y: y.qdot, y0, y0.qdot.at[0, 0].set(0.5))  # a blade vibrating
    sim = sy.simulate(system, 5.0, y0, rtol=1e-10, atol=1e-10, dt_save=0.05)
    eb = sy.energy_balance(system, sim)
    assert np.max(np.abs(eb["residual"])) < 1e-7 * eb["mechanical"][0]
    assert np.all(eb["work"] == 0.0)


def test_energy_balance_with_loads(base):
    """Work of aerodynamic and generator loads = change of mechanical energy + dissipation,
    to the integration accuracy and the (non-Lagrangian) uncoupled model's inconsistency."""
    system, sim, ds = base
    resid = ds["EnergyResid"].values
    scale = np.max(np.abs(ds["WorkExt"].values)) + np.max(ds["EnergyMech"].values) - ds["EnergyMech"].values[0]
    assert np.max(np.abs(resid)) < 0.01 * scale


def test_dataset_channels_and_netcdf_roundtrip(base, tmp_path):
    _, _, ds = base
    for name, unit in (("RotSpeed", "rpm"), ("OoPDefl1", "m"), ("IPDefl3", "m"), ("RotTorq", "kN m"),
                       ("RotThrust", "kN"), ("GenPwr", "kW"), ("Azimuth", "deg"), ("AB1N008Alpha", "deg"),
                       ("AB3N017AxInd", "-"), ("BldPitch2", "deg"), ("GenSpeed", "rpm"), ("GenTq", "kN m"),
                       ("RootMxb1", "kN m"), ("RootMyb3", "kN m")):
        assert ds[name].attrs["units"] == unit
    _, sim, _ = base
    for j in range(3):  # the root moments in kN m (tests/system/test_root_moments.py checks their values)
        np.testing.assert_allclose(ds[f"RootMxb{j + 1}"].values, np.asarray(sim.loads.root_edge_moment)[:, j] / 1e3)
        np.testing.assert_allclose(ds[f"RootMyb{j + 1}"].values, np.asarray(sim.loads.root_flap_moment)[:, j] / 1e3)
    assert np.all((ds["Azimuth"].values >= 0) & (ds["Azimuth"].values < 360))
    np.testing.assert_allclose(ds["BldPitch1"].values, 15.0)
    np.testing.assert_allclose(ds["GenSpeed"].values, 87.965 * ds["RotSpeed"].values, rtol=1e-12)
    path = sy.write_netcdf(ds, tmp_path / "run.nc")
    back = sy.read_netcdf(path)
    np.testing.assert_allclose(back["OoPDefl2"].values, ds["OoPDefl2"].values)
    assert back["RotTorq"].attrs["units"] == "kN m"


def test_blades_are_120_degrees_apart(base):
    _, _, ds = base
    t = ds["Time"].values
    one_rev = 60.0 / _late(ds, "RotSpeed").mean()
    # blade 2 leads blade 1 by 120 deg: blade 1 reaches blade 2's state a third of a turn later
    later = ds["OoPDefl1"].interp(Time=t[t >= STATS_FROM][:50] + one_rev / 3).values
    np.testing.assert_allclose(later, _late(ds, "OoPDefl2")[:50], atol=2e-3)


# --- gradients through the simulation vs finite differences (fixed step: the discrete
# solution is then smooth in the parameters)
def test_gradient_of_mean_rotor_speed(windpact):
    base_sys = sy.build_system(windpact, wind=12.0, pitch=PITCH, structure_options=st.StructureOptions(rotor_coupling=False))
    y0 = sy.initial_state(base_sys, jr.units.rpm_to_rad_s(16.0))

    def mean_speed(pitch, ice):
        fem = st.build_rotor_model(windpact, n_elements=8, options=base_sys.structure.options,
                                   faults=(st.IceAccretion(2, (5,), mass_factor=ice),))
        red = st.modal_reduction(fem, 2, 1, rotor_speed=1.9, pitch=PITCH)
        system = sy.RotorSystem(windpact, red, base_sys.wind, jr.control.PitchSchedule([0.0], jnp.reshape(pitch, (1,))))
        sim = sy.simulate(system, 8.0, y0, dt_save=0.5, fixed_step=0.02, max_steps=2000, check_result=False)
        return jnp.mean(sim.states.rotor_speed)

    f = jax.jit(mean_speed)
    g = jax.jit(jax.grad(mean_speed, argnums=(0, 1)))(PITCH, 2.0)
    fd_p = central_difference(lambda p: f(p, 2.0), PITCH, 1e-5)
    fd_i = central_difference(lambda i: f(PITCH, i), 2.0, 1e-4)
    assert float(g[0]) == pytest.approx(float(fd_p), rel=1e-5)
    assert float(g[1]) == pytest.approx(float(fd_i), rel=1e-4)
    assert float(g[0]) < 0  # more pitch, less torque, slower rotor


# --- bad input
def test_bad_input_is_rejected(windpact):
    with pytest.raises(jr.InputError, match="SteadyWind.speed"):
        sy.build_system(windpact, wind=-3.0)
    with pytest.raises(jr.InputError, match="SteadyWind.speed"):
        sy.build_system(windpact, wind=float("nan"))
    with pytest.raises(jr.InputError, match="structural_model"):
        sy.build_system(windpact, structural_model="beam")
    system = sy.build_system(windpact)
    with pytest.raises(jr.InputError, match="t_final"):
        sy.simulate(system, -1.0, sy.initial_state(system, 1.0))


def test_running_out_of_steps_says_so(base):
    """The step-limit message says how far the run got, what the step size was, and about
    how many steps it would need."""
    system, _, _ = base
    with pytest.raises(sy.SimulationError, match="max_steps=20") as err:
        sy.simulate(system, T_FINAL, sy.initial_state(system, jr.units.rpm_to_rad_s(RPM0)), max_steps=20)
    msg = str(err.value)
    assert "the solver used up max_steps" in msg and "after 20 steps" in msg
    assert "stopped at t = " in msg and "last step size" in msg and "needs about" in msg


@pytest.mark.parametrize("rpm0", [0.0, -2.0])
def test_start_from_rest_or_turning_backwards(base, rpm0):
    """Zero (parked start-up) and negative initial rotor speed are handled (the BEM and the
    generator law are defined for any sign): finite, and the rotor spins up forwards."""
    system, _, _ = base
    sim = sy.simulate(system, T_FINAL, sy.initial_state(system, jr.units.rpm_to_rad_s(rpm0)))
    rpm = jr.units.rad_s_to_rpm(np.asarray(sim.states.rotor_speed))
    assert np.all(np.isfinite(rpm)) and np.all(np.isfinite(np.asarray(sim.loads.tip_oop)))
    assert np.all(np.isfinite(np.asarray(sim.loads.angle_of_attack)))
    assert rpm[-1] > 15.0


def test_sweep_over_wind_speeds(windpact):
    """``sweeps.sweep``: map and loop give the same members as single runs; more wind, a
    faster rotor. The end time need not be a multiple of the output interval. A bad member
    (a NaN wind) comes back flagged with its reason, the others intact (the issue: it lost
    the whole ``lax.map`` batch)."""
    from jaxrotor.sweeps import sweep

    system = sy.build_system(windpact, wind=12.0, pitch=PITCH, structure_options=st.StructureOptions(rotor_coupling=False))
    y0 = sy.initial_state(system, jr.units.rpm_to_rad_s(16.0))
    where = lambda s: s.wind.speed  # noqa: E731
    speeds = np.array([11.0, 13.0, np.nan])
    batch = sweep(system, y0, speeds, 2.1, where=where, dt_save=0.4, method="map")
    loop = sweep(system, y0, speeds, 2.1, where=where, dt_save=0.4, method="loop")
    np.testing.assert_allclose(batch.ts, [[0.0, 0.4, 0.8, 1.2, 1.6, 2.0]] * 3)
    ok = [sy.RunStatus.successful] * 2 + [sy.RunStatus.non_finite_derivative]
    np.testing.assert_array_equal(np.asarray(batch.status), ok)
    np.testing.assert_array_equal(np.asarray(loop.status), ok)
    messages = batch.messages()
    assert messages[0].startswith("reached the final time")
    assert "stopped at t = 0 s" in messages[2] and "not finite" in messages[2]
    np.testing.assert_allclose(batch.states.rotor_speed[:2], loop.states.rotor_speed[:2], rtol=1e-10)
    single = sy.simulate(eqx.tree_at(where, system, jnp.asarray(13.0)), 2.1, y0, dt_save=0.4)
    np.testing.assert_allclose(batch.states.rotor_speed[1], single.states.rotor_speed, rtol=1e-10)
    assert float(batch.states.rotor_speed[1, -1]) > float(batch.states.rotor_speed[0, -1])
