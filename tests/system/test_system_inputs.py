"""The system is a function of its primary inputs only: what the right-hand side derives
from them (section radii, shape and load matrices, mass inverses, the drivetrain inertia on
the rotor) is derived per solve, so no change of an input can leave it stale and the
generator inertia is counted once; the default solver follows the structure's stiffness.

The traps of main at f6f0dea: ``make_system`` added ``N^2 J_gen`` to the structure's hub
inertia (passing ``system.structure`` back counted it twice); a sweep over the radii kept the
old load matrices; a sweep over ``generator_inertia`` did nothing; a FEM built another way
got the explicit Tsit5."""

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
import pytest

import jaxrotor as jr
from jaxrotor import structure as st
from jaxrotor import system as sy
from jaxrotor.numerics import RosenbrockW
from jaxrotor.sweeps import sweep
from jaxrotor.sweeps._batch import _map_jit

PITCH = np.radians(15.0)
NO_COUPLING = st.StructureOptions(rotor_coupling=False)


@pytest.fixture(scope="module")
def base(windpact):
    return sy.build_system(windpact, wind=12.0, pitch=PITCH, structure_options=NO_COUPLING)


def test_generator_inertia_is_counted_once(windpact, base):
    """The structure holds the hub alone; the rotor sees hub + N^2 J_gen, also for a system
    rebuilt from another system's structure."""
    n, j_gen = float(windpact.drivetrain.gearbox_ratio), float(windpact.drivetrain.generator_inertia)
    assert float(base.structure.hub_inertia) == pytest.approx(34600.0)
    again = sy.RotorSystem(windpact, base.structure, base.wind, base.pitch)
    for s in (base, again):
        assert float(sy.prepare(s).structure.hub_inertia) == pytest.approx(34600.0 + n**2 * j_gen, rel=1e-12)


def test_a_changed_input_is_never_stale(windpact, base):
    """``tree_at`` on a primary input (here the section radii, shifted 5 cm outboard except at
    the ends, and the hub inertia) gives the right-hand side of a system built from scratch
    with that input: the load matrices and radii follow."""
    y = sy.initial_state(base, 2.0)
    y = eqx.tree_at(lambda s: s.q, y, jnp.full_like(y.q, 0.01))
    r = windpact.aero_blade.radius
    shifted = r.at[1:-1].add(0.05)
    edited = eqx.tree_at(lambda s: s.turbine.aero_blade.radius, base, shifted)
    fresh_turbine = eqx.tree_at(lambda t: t.aero_blade.radius, windpact, shifted)
    fresh = sy.RotorSystem(fresh_turbine, base.structure, base.wind, base.pitch, coupling=base.coupling)
    f = jax.jit(lambda s: sy.evaluate(s, 0.3, y))
    d_edit, l_edit = f(edited)
    d_fresh, l_fresh = f(fresh)
    d_base, _ = f(base)
    np.testing.assert_allclose(d_edit.qdot, d_fresh.qdot, rtol=1e-12)
    np.testing.assert_allclose(l_edit.blade_torque, l_fresh.blade_torque, rtol=1e-12)
    assert not np.allclose(d_edit.qdot, d_base.qdot, rtol=1e-6)  # the radii do matter


def _GENERATOR_INERTIA(s):
    return s.turbine.drivetrain.generator_inertia


def test_sweeping_the_generator_inertia_changes_the_spin_up(base):
    """At t = 0 from rest relative to the rotor the rotor acceleration is the net torque over
    the total inertia: doubling J_gen lowers it by exactly that ratio."""
    y0 = sy.initial_state(base, 1.0)
    dt = base.turbine.drivetrain
    j_gen = float(dt.generator_inertia)
    batch = sweep(base, y0, [j_gen, 2 * j_gen], 0.5, where=_GENERATOR_INERTIA, dt_save=0.25)
    assert np.all(np.asarray(batch.status) == sy.RunStatus.successful)
    w = np.asarray(batch.states.rotor_speed)[:, -1] - 1.0
    assert w[1] < w[0]

    @jax.jit
    def acc(j):
        s = eqx.tree_at(lambda s: s.turbine.drivetrain.generator_inertia, base, j)
        return sy.evaluate(s, 0.0, y0)[0].rotor_speed

    j_rotor = float(sy.prepare(base).structure.hub_inertia) - float(dt.gearbox_ratio) ** 2 * j_gen \
        + float(jnp.sum(base.structure.blades.inertia))
    n2 = float(dt.gearbox_ratio) ** 2
    assert float(acc(2 * j_gen)) / float(acc(j_gen)) == pytest.approx((j_rotor + n2 * j_gen) / (j_rotor + 2 * n2 * j_gen), rel=1e-9)


def test_a_sweep_into_the_structural_blade_is_refused(base):
    y0 = sy.initial_state(base, 1.0)
    with pytest.raises(jr.InputError, match=r"sweep.where: points into turbine.structural_blade.*build="):
        sweep(base, y0, [1.0, 2.0], 0.5, where=lambda s: s.turbine.structural_blade.flap_damping)
    with pytest.raises(jr.InputError, match="exactly one of where="):
        sweep(base, y0, [1.0], 0.5)


def test_sweep_with_a_build_function_matches_single_runs(windpact, base):
    """``build(value) -> RotorSystem``: an ice mass factor on element 6 of blade 3, traced
    through the FEM build and its modal reduction."""
    y0 = sy.initial_state(base, 1.8)

    def build(factor):
        return sy.build_system(windpact, wind=12.0, pitch=PITCH, structure_options=NO_COUPLING,
                               faults=(st.IceAccretion(2, (5,), mass_factor=factor),))

    batch = sweep(build(1.0), y0, [1.0, 3.0], 1.0, build=build, dt_save=0.5)
    single = sy.simulate(build(3.0), 1.0, y0, dt_save=0.5)
    # the traced build rounds its eigen-decomposition differently (4e-9 relative here)
    np.testing.assert_allclose(batch.states.q[1], single.states.q, rtol=1e-7, atol=1e-12)
    assert not np.allclose(batch.states.q[0], batch.states.q[1])


def test_sweep_tolerances_do_not_recompile(base):
    """(The set-up of the generator-inertia sweep above: its compilation is reused.)"""
    y0 = sy.initial_state(base, 1.0)
    j_gen = float(base.turbine.drivetrain.generator_inertia)
    sweep(base, y0, [j_gen, 2 * j_gen], 0.5, where=_GENERATOR_INERTIA, dt_save=0.25, rtol=1e-3)
    before = _map_jit._cached._cache_size()
    sweep(base, y0, [j_gen, 2 * j_gen], 0.5, where=_GENERATOR_INERTIA, dt_save=0.25, rtol=1e-4, atol=1e-6)
    assert _map_jit._cached._cache_size() == before


def test_default_solver_follows_the_stiffness(windpact, base):
    """A full FEM wrapped by hand (label "custom") is stiff: Rosenbrock-W; the default and a
    4 + 4 mode reduction (highest mode 26 Hz) are not: Tsit5."""
    import diffrax

    fem = st.build_rotor_model(windpact, 15, NO_COUPLING)
    custom = sy.RotorSystem(windpact, fem, base.wind, base.pitch)
    assert custom.structural_model == "custom"
    assert sy.highest_frequency_hz(custom) > 1000.0
    assert isinstance(sy.default_solver(custom), RosenbrockW)
    assert sy.highest_frequency_hz(base) < 10.0
    assert isinstance(sy.default_solver(base), diffrax.Tsit5)
    red = sy.RotorSystem(windpact, st.modal_reduction(fem, 4, 4, rotor_speed=2.0, pitch=PITCH), base.wind, base.pitch)
    assert 20.0 < sy.highest_frequency_hz(red) < sy.STIFF_FREQUENCY_HZ
    assert isinstance(sy.default_solver(red), diffrax.Tsit5)


def test_the_system_checks_its_inputs(windpact, base):
    with pytest.raises(jr.InputError, match="RotorSystem.inflow_model: must be one of 'bemt', 'gdw'"):
        sy.RotorSystem(windpact, base.structure, base.wind, base.pitch, inflow_model="wake")
    no_ctrl = eqx.tree_at(lambda t: t.controller, windpact, None, is_leaf=lambda x: x is None)
    with pytest.raises(jr.InputError, match="controller: required with the generator on"):
        sy.RotorSystem(no_ctrl, base.structure, base.wind, base.pitch)
