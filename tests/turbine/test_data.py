"""Turbine data: the bundled WindPACT 1.5 MW, validation on construction, OpenFAST
loading errors that name the file, line and field."""

import shutil

import jax
import jax.numpy as jnp
import numpy as np
import pytest

import jaxrotor as jr
from jaxrotor.turbine import windpact15_path

DECK = "openfast/WP_VSP_WTurb"


def test_windpact_geometry_and_drivetrain(windpact):
    t = windpact
    assert t.rotor.n_blades == 3
    assert float(t.rotor.tip_radius) == 35.0 and float(t.rotor.hub_radius) == 1.75
    assert t.aero_blade.radius.shape == (17,)
    assert float(t.aero_blade.radius[0]) == pytest.approx(1.75)
    assert float(t.aero_blade.radius[-1]) == pytest.approx(35.0)
    assert t.aero_blade.polars.names[0].lower().startswith("cylinder")
    assert float(t.rotor.hub_inertia) == pytest.approx(34600.0)
    assert float(t.drivetrain.gearbox_ratio) == pytest.approx(87.965)
    assert float(t.drivetrain.generator_inertia) == pytest.approx(53.036)
    # ServoDyn: 0.002585 N m / rpm^2 on the generator, rated 1800 rpm, 8376.58 N m, 95 %
    c = t.controller
    assert float(c.region2_gain) == pytest.approx(0.002585 * (30 / np.pi) ** 2, rel=1e-12)
    assert jr.units.rad_s_to_rpm(float(c.rated_generator_speed)) == pytest.approx(1800.0)
    assert float(c.rated_generator_torque) == pytest.approx(8376.58)
    assert float(c.generator_efficiency) == pytest.approx(0.95)


def test_windpact_blade_mass_and_damping(windpact):
    s = windpact.structural_blade
    length = 35.0 - 1.75
    mass = np.trapezoid(np.asarray(s.mass_density), np.asarray(s.span_fraction) * length)
    assert mass == pytest.approx(4355.90, abs=0.01)
    assert float(s.flap_damping[0]) == pytest.approx(0.03882)
    assert float(s.edge_damping[0]) == pytest.approx(0.059)
    # ElastoDyn mode shapes are normalised: the coefficients of x^2..x^6 sum to 1
    for shape in (s.flap_mode_1, s.flap_mode_2, s.edge_mode_1):
        assert float(jnp.sum(shape)) == pytest.approx(1.0, abs=1e-3)


def test_polars_cover_full_circle_and_interpolate_periodically(windpact):
    pol = windpact.aero_blade.polars
    assert float(pol.alpha[0]) == pytest.approx(-np.pi) and float(pol.alpha[-1]) == pytest.approx(np.pi)
    a = jnp.linspace(-3.0, 3.0, 17)
    for shift in (2 * np.pi, -4 * np.pi):
        np.testing.assert_allclose(pol.coefficients(a + shift)[0], pol.coefficients(a)[0], atol=1e-12)
    # interpolation reproduces the table at its breakpoints, and is continuous across +-pi
    j = 100
    cl, _, _ = pol.coefficients(jnp.full((17,), pol.alpha[j]))
    np.testing.assert_allclose(cl, pol.cl[:, j], atol=1e-12)
    lo = pol.coefficients(jnp.full((17,), np.pi - 1e-9))[0]
    hi = pol.coefficients(jnp.full((17,), -np.pi + 1e-9))[0]
    np.testing.assert_allclose(lo, hi, atol=1e-6)
    # differentiable in alpha: the slope of a linear segment
    g = jax.grad(lambda x: pol.coefficients(jnp.full((17,), x))[0][10])(jnp.radians(3.0))
    assert np.isfinite(float(g)) and float(g) > 4.0  # attached flow: ~2 pi per rad


def test_ccblade_smoothing_is_close_to_linear(windpact, windpact_ccblade):
    a = jnp.radians(jnp.linspace(-10, 10, 41))
    for x in a:
        lin = windpact.aero_blade.polars.coefficients(jnp.full((17,), x))[0]
        spl = windpact_ccblade.aero_blade.polars.coefficients(jnp.full((17,), x))[0]
        np.testing.assert_allclose(spl[2:], lin[2:], atol=0.05)


def test_validation_names_the_field(windpact):
    pol = windpact.aero_blade.polars
    r = windpact.aero_blade.radius
    with pytest.raises(jr.InputError, match=r"AeroBlade.chord.*-0.5"):
        jr.AeroBlade(r, jnp.full_like(r, 1.0).at[3].set(-0.5), jnp.zeros_like(r), pol)
    with pytest.raises(jr.InputError, match=r"AeroBlade.radius"):
        jr.AeroBlade(r[::-1], jnp.ones_like(r), jnp.zeros_like(r), pol)
    with pytest.raises(jr.InputError, match=r"AeroBlade"):
        jr.AeroBlade(r, jnp.ones(16), jnp.zeros_like(r), pol)
    with pytest.raises(jr.InputError, match=r"-180..180"):
        jr.Airfoil("half", jnp.linspace(-1.0, 1.0, 5), jnp.zeros(5), jnp.zeros(5))
    with pytest.raises(jr.InputError, match=r"cd"):
        jr.Airfoil("nan", jnp.linspace(-np.pi, np.pi, 5), jnp.zeros(5), jnp.array([0, 0, np.nan, 0, 0]))
    with pytest.raises(jr.InputError, match=r"airfoil 5"):
        af = jr.Airfoil("a", jnp.linspace(-np.pi, np.pi, 5), jnp.zeros(5), jnp.zeros(5))
        jr.PolarTable.from_airfoils([af], [0, 4])
    s = windpact.structural_blade
    with pytest.raises(jr.InputError, match=r"StructuralBlade.flap_stiffness"):
        jr.StructuralBlade(s.span_fraction, s.mass_density, -s.flap_stiffness, s.edge_stiffness, s.structural_twist)
    with pytest.raises(jr.InputError, match=r"StructuralBlade.span_fraction"):
        jr.StructuralBlade(s.span_fraction * 0.5, s.mass_density, s.flap_stiffness, s.edge_stiffness,
                           s.structural_twist)
    with pytest.raises(jr.InputError, match=r"Rotor"):
        jr.Rotor(3, hub_radius=40.0, tip_radius=35.0)


@pytest.fixture()
def deck_copy(tmp_path):
    """A writable copy of the bundled OpenFAST deck."""
    src = windpact15_path() / "openfast"
    shutil.copytree(src, tmp_path / "openfast")
    return tmp_path / "openfast"


def test_load_openfast_components_equal_fst(deck_copy, windpact):
    d = deck_copy / "WP_VSP_WTurb"
    t = jr.load_openfast(elastodyn=d / "WP_VSP_WTurb_ElastoDyn.dat", aerodyn=d / "WP_Baseline_AeroDyn15.dat",
                         servodyn=d / "WP_VSP_WTurb_ServoDyn.dat")
    np.testing.assert_array_equal(t.aero_blade.chord, windpact.aero_blade.chord)
    np.testing.assert_array_equal(t.structural_blade.flap_stiffness, windpact.structural_blade.flap_stiffness)


def _edit(path, old, new):
    text = path.read_text()
    assert old in text, f"{old!r} not in {path}"
    path.write_text(text.replace(old, new, 1))


def test_missing_file_is_named(deck_copy):
    (deck_copy / "WP_VSP_WTurb" / "WP_VSP_WTurb_ServoDyn.dat").unlink()
    with pytest.raises(jr.InputError, match=r"WP_VSP_WTurb.fst:40: ServoFile = \"WP_VSP_WTurb_ServoDyn.dat\": file not found"):
        jr.load_openfast(deck_copy / "WP_VSP_WTurb" / "WP_VSP_WTurb.fst")


def test_bad_number_names_file_and_line(deck_copy):
    ed = deck_copy / "WP_VSP_WTurb" / "WP_VSP_WTurb_ElastoDyn.dat"
    lines = ed.read_text().splitlines()
    n = next(i for i, line in enumerate(lines, start=1) if "HubRad" in line.split()[1:2])
    _edit(ed, lines[n - 1], lines[n - 1].replace(lines[n - 1].split()[0], "1.7x5", 1))
    with pytest.raises(jr.InputError, match=rf"ElastoDyn.dat:{n}: field 'HubRad' must be a number, got '1.7x5'"):
        jr.load_openfast(deck_copy / "WP_VSP_WTurb" / "WP_VSP_WTurb.fst")


def test_missing_field_is_named(deck_copy):
    ed = deck_copy / "WP_VSP_WTurb" / "WP_VSP_WTurb_ElastoDyn.dat"
    text = ed.read_text().replace("TipRad", "TipRadius_typo", 1)
    ed.write_text(text)
    with pytest.raises(jr.InputError, match=r"ElastoDyn.dat: required field 'TipRad' not found"):
        jr.load_openfast(deck_copy / "WP_VSP_WTurb" / "WP_VSP_WTurb.fst")


def test_truncated_blade_table_is_reported(deck_copy):
    blade = deck_copy / "WP_Baseline" / "WP_Baseline_AeroDyn_blade.dat"
    lines = blade.read_text().splitlines()
    blade.write_text("\n".join(lines[:-5]) + "\n")
    with pytest.raises(jr.InputError, match=r"WP_Baseline_AeroDyn_blade.dat:4: NumBlNds = 17 but the table has only 12 rows \(lines 7-18\)"):
        jr.load_openfast(deck_copy / "WP_VSP_WTurb" / "WP_VSP_WTurb.fst")


def test_negative_chord_in_file_is_reported(deck_copy):
    blade = deck_copy / "WP_Baseline" / "WP_Baseline_AeroDyn_blade.dat"
    lines = blade.read_text().splitlines()
    last = lines[-1].split()
    lines[-1] = lines[-1].replace(last[5], "-" + last[5], 1)
    blade.write_text("\n".join(lines) + "\n")
    with pytest.raises(jr.InputError, match=r"AeroDyn_blade.dat:23: BlChord \(row 17\) = -9.8000000E-01 m is impossible: expected 0 < BlChord"):
        jr.load_openfast(deck_copy / "WP_VSP_WTurb" / "WP_VSP_WTurb.fst")


def test_truncated_polar_file_is_reported(deck_copy):
    polar = deck_copy / "WP_Baseline" / "Airfoils" / "s818_2703.dat"
    lines = polar.read_text().splitlines()
    polar.write_text("\n".join(lines[:-20]) + "\n")
    with pytest.raises(jr.InputError, match=r"s818_2703.dat:52: NumAlf = 57 but the table has only 37 rows"):
        jr.load_openfast(deck_copy / "WP_VSP_WTurb" / "WP_VSP_WTurb.fst")
