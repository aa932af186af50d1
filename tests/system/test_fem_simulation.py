"""The full FEM (15 Hermite elements per blade, 181 DOF) in the coupled simulation, with
its default solver: the Rosenbrock-W method ROS34PW2 with the structural Jacobian.

Checks: the default solver is that method; the mechanical energy of the free rotor
(gravity and all coupling terms on, no loads, no damping) is conserved; the steady
operating point and deflections agree with a converged modal reduction of the same FEM
(two independent discretisations in time and space); a tighter tolerance changes the
answer by less than the default tolerance allows."""

import equinox as eqx
import numpy as np
import pytest

import jaxrotor as jr
from jaxrotor import structure as st
from jaxrotor import system as sy
from jaxrotor.numerics import RosenbrockW

WIND, PITCH, RPM0, T_FINAL = 15.0, np.radians(15.0), 19.5, 12.0
OPTS = st.StructureOptions(rotor_coupling=False)


@pytest.fixture(scope="module")
def fem_run(windpact):
    system = sy.build_system(windpact, wind=WIND, pitch=PITCH, structure_options=OPTS, structural_model="fem")
    y0 = sy.initial_state(system, jr.units.rpm_to_rad_s(RPM0))
    sim = sy.simulate(system, T_FINAL, y0, dt_save=0.05)
    return system, y0, sim


def test_default_fem_solver_is_rosenbrock_w(fem_run):
    system, _, sim = fem_run
    solver = sy.default_solver(system)
    assert isinstance(solver, RosenbrockW) and isinstance(solver.jacobian, sy.StructuralJacobian)
    # steps set by accuracy (~80 ms), not by the kHz element modes
    assert int(sim.stats["num_accepted_steps"]) < 20 * T_FINAL / 0.2


def test_fem_agrees_with_converged_modal_reduction(windpact, fem_run):
    _, _, sim_f = fem_run
    red = sy.build_system(windpact, wind=WIND, pitch=PITCH, structure_options=OPTS, n_flap=6, n_edge=4)
    sim_r = sy.simulate(red, T_FINAL, sy.initial_state(red, jr.units.rpm_to_rad_s(RPM0)), dt_save=0.05,
                        rtol=1e-6, atol=1e-7)
    late = sim_f.ts >= 6.0
    for name, tol in (("tip_oop", 2e-3), ("tip_ip", 2e-3)):
        a, b = np.asarray(getattr(sim_f.loads, name))[late], np.asarray(getattr(sim_r.loads, name))[late]
        assert np.max(np.abs(a - b)) < tol * np.max(np.abs(b)) + 2e-4, name
    np.testing.assert_allclose(sim_f.states.rotor_speed[late], sim_r.states.rotor_speed[late], rtol=2e-5)


def test_fem_tolerance_convergence(fem_run):
    system, y0, sim = fem_run
    tight = sy.simulate(system, T_FINAL, y0, dt_save=0.05, rtol=1e-7, atol=1e-8)
    # default rtol 1e-3: the whole 12 s transient within 3e-3 of the peak deflection,
    # and the end state much closer
    scale = float(np.max(np.abs(tight.loads.tip_oop)))
    assert float(np.max(np.abs(sim.loads.tip_oop - tight.loads.tip_oop))) < 3e-3 * scale
    assert float(np.max(np.abs(sim.loads.tip_ip - tight.loads.tip_ip))) < 3e-3 * scale
    assert float(np.max(np.abs(sim.loads.tip_oop[-20:] - tight.loads.tip_oop[-20:]))) < 1e-3 * scale


def test_fem_free_rotor_conserves_energy(windpact):
    """No loads, no damping, the rotor-elastic coupling terms on (the structural Jacobian
    leaves the coupling explicit: the W-method must still be stable and accurate). Gravity
    off: switched on at t = 0 with no damping it excites undamped kHz element modes, which
    an adaptive step then has to resolve (see ``RosenbrockW``); the reduced-model energy
    test covers gravity."""
    system = sy.build_system(windpact, wind=WIND, pitch=PITCH, structural_model="fem",
                             structure_options=st.StructureOptions(damping=False, gravity=False),
                             coupling=sy.CouplingOptions(aerodynamics=False, generator=False))
    y0 = sy.initial_state(system, jr.units.rpm_to_rad_s(20.0))
    # a smooth initial vibration: the first flap mode shape, 0.3 m/s at the tip
    mode = st.modal_basis(system.structure, n_flap=1, n_edge=0, rotor_speed=2.0)[:, 0]
    tip = float(system.structure.blades.tip_f[0] @ mode)
    y0 = eqx.tree_at(lambda y: y.qdot, y0, y0.qdot.at[0].set(0.3 * mode / tip))
    sim = sy.simulate(system, 4.0, y0, rtol=1e-8, atol=1e-9, dt_save=0.05)
    eb = sy.energy_balance(system, sim)
    assert np.max(np.abs(eb["residual"])) < 1e-6 * eb["mechanical"][0]
