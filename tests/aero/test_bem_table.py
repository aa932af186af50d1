"""The tabulated induction solver (:class:`jaxrotor.aero.InflowAngleTable`): the bracket's
root, status and loads over the operating envelope and at its edges (parked, reversed flow,
a pitch beyond the table, non-finite input), its gradient (the implicit function theorem in
its last Newton step) against the bracket's and finite differences, a table built for other
sections left unused, and the coupled system's right-hand side with either solver."""

import dataclasses
import warnings

import equinox as eqx
import jax
import jax.numpy as jnp
import numpy as np
import pytest

import jaxrotor as jr
from helpers import central_difference
from jaxrotor.aero import InflowAngleBracket, InflowAngleTable, SectionStatus, inflow_angle_table, section_radius


@pytest.fixture(scope="module")
def table(windpact):
    return inflow_angle_table(windpact)


@pytest.fixture(scope="module")
def solve():
    return eqx.filter_jit(lambda turbine, vx, vy, pitch, solver: jr.aero.solve_sections(turbine, vx, vy, pitch,
                                                                                       solver=solver))


def _envelope(turbine, m=600, seed=0):
    """Blade inflows of a turning rotor in turbulence: wind 3-25 m/s with 15 % section-to-
    section scatter, the rotor speed of TSR 5-10 capped at 21 rpm, blade motion +-1.5 m/s in
    plane, the pitch of the schedule +-2 deg: (vx, vy) shape (m, n) and pitch (m,)."""
    rng = np.random.default_rng(seed)
    r = np.asarray(section_radius(turbine))
    wind = rng.uniform(3.0, 25.0, (m, 1))
    omega = np.minimum(rng.uniform(5.0, 10.0, (m, 1)) * wind / float(turbine.rotor.tip_radius), 2.2)
    vx = wind * (1.0 + rng.normal(0.0, 0.15, (m, r.size)))
    vy = omega * r[None] + rng.normal(0.0, 1.5, (m, r.size))
    pitch = np.radians(np.clip((wind[:, 0] - 11.5) * 1.8, 0.0, 30.0) + rng.normal(0.0, 2.0, m))
    return jnp.asarray(vx), jnp.asarray(vy), jnp.asarray(pitch)


def _agree(a, b, phi_tol=1e-10, load_rtol=1e-9):
    assert np.array_equal(np.asarray(a.status), np.asarray(b.status))
    ok = np.asarray(a.status) == SectionStatus.successful
    np.testing.assert_allclose(np.asarray(a.inflow_angle)[ok], np.asarray(b.inflow_angle)[ok], rtol=0, atol=phi_tol)
    for field in ("normal_load", "tangential_load"):
        x, y = np.asarray(getattr(a, field)), np.asarray(getattr(b, field))
        np.testing.assert_allclose(x, y, rtol=0, atol=load_rtol * np.max(np.abs(y)))


def test_the_bracket_root_over_the_operating_envelope(windpact, table, solve):
    vx, vy, pitch = _envelope(windpact)
    a = solve(windpact, vx, vy, pitch, table)
    b = solve(windpact, vx, vy, pitch, InflowAngleBracket())
    assert np.mean(np.asarray(b.status) == SectionStatus.successful) > 0.99  # the envelope is solvable
    _agree(a, b)
    # the table's guesses are what carries it: Newton from them converges (no fallback) on
    # most of these blades (a blade: 17 sections, its own pitch)
    assert float(jnp.mean(table.usable)) > 0.98


def test_the_edges_of_the_envelope_fall_back_to_the_bracket(windpact, table, solve):
    """Parked (no rotation), reversed flow, idling backwards, a pitch beyond the table's
    range, no wind and a NaN: the bracket's root and status, section by section."""
    r = section_radius(windpact)
    ones = jnp.ones_like(r)
    cases = [
        (10.0 * ones, 0.0 * r, jnp.radians(85.0)),   # parked, feathered (pitch beyond the table)
        (10.0 * ones, 0.0 * r, jnp.radians(0.0)),    # parked, fine pitch
        (-8.0 * ones, 2.0 * r, jnp.radians(5.0)),    # reversed flow
        (12.0 * ones, -0.3 * r, jnp.radians(20.0)),  # turning backwards
        (0.0 * ones, 2.0 * r, jnp.radians(2.0)),     # no wind
        (12.0 * ones, 2.0 * r, jnp.radians(60.0)),   # pitch beyond the table, turning
        (jnp.where(r > 20.0, jnp.nan, 12.0), 2.0 * r, jnp.radians(3.0)),  # a NaN
    ]
    vx, vy, pitch = (jnp.stack(c) for c in zip(*cases))
    a = solve(windpact, vx, vy, pitch, table)
    b = solve(windpact, vx, vy, pitch, InflowAngleBracket())
    assert np.array_equal(np.asarray(a.status), np.asarray(b.status))
    finite = np.isfinite(np.asarray(b.normal_load))
    assert np.array_equal(finite, np.isfinite(np.asarray(a.normal_load)))
    assert not finite.all()  # the NaN section says so, in both
    np.testing.assert_allclose(np.asarray(a.normal_load)[finite], np.asarray(b.normal_load)[finite], rtol=1e-9,
                               atol=1e-6)


def test_under_vmap_it_is_the_same_solve(windpact, table):
    vx, vy, pitch = _envelope(windpact, m=40, seed=1)
    one = jax.jit(lambda x, y, p: jr.aero.solve_sections(windpact, x, y, p, solver=table))
    batched = jax.jit(jax.vmap(lambda x, y, p: jr.aero.solve_sections(windpact, x, y, p, solver=table)))
    a, b = one(vx, vy, pitch), batched(vx, vy, pitch)
    np.testing.assert_allclose(np.asarray(a.normal_load), np.asarray(b.normal_load), rtol=1e-12, atol=1e-9)


def test_gradient_is_the_bracket_gradient_and_finite_differences(windpact, table):
    """d(rotor thrust)/d(chord, wind, pitch) through the table's last Newton step (implicit
    function theorem) against the bracket's ImplicitAdjoint and central differences."""
    r = section_radius(windpact)
    omega = 2.0

    def thrust(chord, wind, pitch, solver):
        turbine = eqx.tree_at(lambda t: t.aero_blade.chord, windpact, chord)
        sec = jr.aero.solve_sections(turbine, jnp.full((3, r.shape[0]), wind) + jnp.arange(3.0)[:, None],
                                     omega * jnp.broadcast_to(r, (3, r.shape[0])), pitch, solver=solver)
        return jnp.sum(sec.normal_load)

    chord = windpact.aero_blade.chord
    args = (chord, jnp.asarray(11.0), jnp.radians(3.0))
    # the table was built for the unperturbed chord: the gradient must come from the
    # Newton step, not from the table (which would not serve a perturbed turbine)
    g_table = jax.jit(jax.grad(lambda *a: thrust(*a, table), argnums=(0, 1, 2)))(*args)
    g_bracket = jax.jit(jax.grad(lambda *a: thrust(*a, InflowAngleBracket()), argnums=(0, 1, 2)))(*args)
    assert float(jnp.max(jnp.abs(g_table[0]))) > 0 and float(g_table[1]) > 0  # thrust rises with chord and wind
    for gt, gb in zip(g_table, g_bracket):
        np.testing.assert_allclose(np.asarray(gt), np.asarray(gb), rtol=1e-8, atol=1e-8 * float(jnp.max(jnp.abs(gb))))
    f = jax.jit(lambda w: thrust(chord, w, args[2], table))
    fd = central_difference(lambda w: float(f(jnp.asarray(w))), 11.0, 1e-4)
    np.testing.assert_allclose(float(g_table[1]), fd, rtol=1e-6)


def test_a_table_for_other_sections_is_not_used(windpact, table, solve):
    """A turbine with another chord: the table does not serve it (checked), so the result
    is the bracket's for that turbine, and a gradient through a traced chord still works."""
    other = eqx.tree_at(lambda t: t.aero_blade.chord, windpact, windpact.aero_blade.chord * 1.1)
    assert bool(table.checked(windpact).serves)
    # said, with what differs (outside jit, where it is known)
    with pytest.warns(jr.errors.PerformanceWarning, match=r"other sections than these \(chord differ\): every "
                                                          r"solve goes to the bracket"):
        checked_other = table.checked(other)
    assert not bool(checked_other.serves)
    vx, vy, pitch = _envelope(windpact, m=50, seed=2)
    a = solve(other, vx, vy, pitch, checked_other)
    b = solve(other, vx, vy, pitch, InflowAngleBracket())
    np.testing.assert_array_equal(np.asarray(a.inflow_angle), np.asarray(b.inflow_angle))
    # another twist: the same (the table's pitch is the section's angle less its own twist)
    twisted = eqx.tree_at(lambda t: t.aero_blade.twist, windpact, windpact.aero_blade.twist + 0.02)
    with pytest.warns(jr.errors.PerformanceWarning, match=r"\(twist differ\)"):
        assert not bool(table.checked(twisted).serves)
    np.testing.assert_array_equal(np.asarray(solve(twisted, vx, vy, pitch, table).inflow_angle),
                                  np.asarray(solve(twisted, vx, vy, pitch, InflowAngleBracket()).inflow_angle))
    # other BEM options: not served either (a static decision)
    options = jr.aero.BEMOptions(drag_in_induction=False)
    with pytest.warns(jr.errors.PerformanceWarning, match=r"\(BEM options or table shapes differ\)"):
        assert table.checked(windpact, options).serves.item() is False


def test_the_table_is_built_once_per_turbine_and_options(windpact):
    assert inflow_angle_table(windpact) is inflow_angle_table(windpact)
    assert inflow_angle_table(windpact, jr.aero.BEMOptions(end_nodes="aerodyn")) is not inflow_angle_table(windpact)
    fresh = jr.windpact15()  # equal data, another object: the same table
    assert inflow_angle_table(fresh) is inflow_angle_table(windpact)
    assert not InflowAngleTable().built and inflow_angle_table(windpact).built


def test_bad_table_settings_are_refused():
    with pytest.raises(jr.InputError, match="pitch_range_deg.*lower < upper"):
        InflowAngleTable(pitch_range_deg=(30.0, 10.0))
    with pytest.raises(jr.InputError, match=r"inflow_angles: must be an integer >= 2 \(nodes\), got 1"):
        InflowAngleTable(inflow_angles=1)
    with pytest.raises(jr.InputError, match="pitches: must be an integer >= 2 .*, got nan"):
        InflowAngleTable(pitches=float("nan"))
    with pytest.raises(jr.InputError, match="newton_steps: must be an integer >= 0, got -1"):
        InflowAngleTable(newton_steps=-1)
    with pytest.raises(jr.InputError, match="step_tol: must be > 0, got -1"):
        InflowAngleTable(step_tol=-1.0)
    with pytest.raises(jr.InputError, match="cell_spread: must be finite, got nan"):
        InflowAngleTable(cell_spread=float("nan"))
    with pytest.raises(jr.InputError, match="solver must be an unbuilt InflowAngleTable, got InflowAngleBracket"):
        inflow_angle_table(jr.windpact15(), solver=InflowAngleBracket())


def test_aerodyn_end_nodes(windpact, solve):
    """AeroDyn's fixed-induction nodes: the table is built with the same end nodes and
    gives the bracket's loads."""
    options = jr.aero.BEMOptions(end_nodes="aerodyn")
    tab = inflow_angle_table(windpact, options)
    vx, vy, pitch = _envelope(windpact, m=60, seed=3)
    f = eqx.filter_jit(lambda solver: jr.aero.solve_sections(windpact, vx, vy, pitch, options=options, solver=solver))
    _agree(f(tab), f(InflowAngleBracket()))


def test_the_coupled_right_hand_side_is_the_same(windpact):
    """The system's derivative in sheared wind, the blades moving, at three azimuths, with
    the table and with the bracket."""
    sy = jr.system
    wind = jr.wind.PowerLawShear(jr.wind.SteadyWind(15.0), hub_height=float(windpact.rotor.hub_height), exponent=0.3)
    base = sy.build_system(windpact, wind=wind, pitch=jr.control.PitchSchedule.constant(np.radians(10.0)),
                           structural_model="reduced")
    y = sy.initial_state(base, 2.0)
    rng = np.random.default_rng(5)
    y = eqx.tree_at(lambda s: (s.q, s.qdot), y, (jnp.asarray(rng.normal(0, 0.05, y.q.shape)),
                                                 jnp.asarray(rng.normal(0, 0.3, y.qdot.shape))))
    f = eqx.filter_jit(lambda system, psi: sy.evaluate(system, 0.0, eqx.tree_at(lambda s: s.azimuth, y, psi)))
    for psi in (0.3, 2.1, 4.0):
        da, la = f(dataclasses.replace(base, bem_solver=InflowAngleTable()), jnp.asarray(psi))
        db, lb = f(base, jnp.asarray(psi))
        for x, z in zip(jax.tree_util.tree_leaves(da), jax.tree_util.tree_leaves(db)):
            np.testing.assert_allclose(np.asarray(x), np.asarray(z), rtol=1e-9, atol=1e-9)


def test_a_prepared_system_uses_its_table(windpact):
    """The table serves the system it was built for, whether the system is prepared
    eagerly or under ``jit``: the sections' radii are derived, and a build under ``jit``
    and a check outside it differ by round-off (~1e-15 m), which an exact comparison took
    for other sections (every solve then went to the bracket: right, and twice as slow)."""
    sy = jr.system
    base = sy.build_system(windpact, wind=jr.wind.SteadyWind(12.0), pitch=jr.control.PitchSchedule.constant(0.0),
                           structural_model="reduced")
    base = dataclasses.replace(base, bem_solver=InflowAngleTable())
    with warnings.catch_warnings():
        warnings.simplefilter("error", jr.errors.PerformanceWarning)  # nothing to say: the table serves
        assert bool(sy.prepare(base).bem_solver.serves)
    assert bool(eqx.filter_jit(sy.prepare)(base).bem_solver.serves)
    # a radius off by round-off is the same section; one off by 1 mm is not (the inner
    # nodes: an end node on the hub or tip radius is moved inward, CCBlade's rule)
    r = windpact.aero_blade.radius
    moved = lambda dr: eqx.tree_at(lambda t: t.aero_blade.radius, windpact, r.at[1:-1].add(dr))  # noqa: E731
    assert bool(inflow_angle_table(windpact).checked(moved(1e-14 * r[1:-1])).serves)
    with pytest.warns(jr.errors.PerformanceWarning, match=r"\(radius differ\)"):
        assert not bool(inflow_angle_table(windpact).checked(moved(1e-3)).serves)
