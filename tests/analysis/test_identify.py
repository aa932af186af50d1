"""Gradient-based fault identification (jaxrotor.analysis.identify): a synthetic ice fault
made by ``simulate`` with a known :class:`IceAccretion` is found again (blade, element,
magnitude) without and with noise; the Jacobian behind the Cramer-Rao bounds matches
central differences; bad input is named.

One set-up shared by every test (12 m/s, pitch 15 deg, from 16 rpm, reduced model, a
short window), so that the residual-and-Jacobian solve compiles once."""

import warnings

import numpy as np
import pytest

import jaxrotor as jr
from jaxrotor import analysis as an
from jaxrotor import system as sy

N_ELEMENTS, T_FINAL, WINDOW = 6, 2.0, 2.0
BLADE, ELEMENT, FACTOR = 2, 4, 2.0  # 1-based, as the CLI's --ice 2:4:2
SIGNALS = ("RotSpeed", "OoPDefl1", "OoPDefl2", "OoPDefl3")


def _record(turbine, faults):
    case = sy.Case(wind_speed=12.0, rpm=16.0, t_final=T_FINAL, dt_save=0.05, n_elements=N_ELEMENTS)
    case.faults = tuple(faults)
    system, y0, _ = sy.system_from_case(case, turbine)
    sim = sy.simulate(system, case.t_final, y0, dt_save=case.dt_save)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return sy.to_dataset(system, sim, attrs={k: v for k, v in vars(case).items()
                                                 if isinstance(v, (int, float, str))})


@pytest.fixture(scope="module")
def iced(windpact):
    return _record(windpact, [sy.FaultSetting("ice", BLADE, ELEMENT, factor=FACTOR)])


@pytest.fixture(scope="module")
def found(iced):
    return an.identify(iced, "ice", signals=SIGNALS, window=WINDOW, max_iterations=10)


def test_ice_without_noise(found):
    assert found.fault == "ice" and found.blade == BLADE
    assert abs(found.element - ELEMENT) <= 1
    assert found.element == ELEMENT
    assert found.mass_factor == pytest.approx(FACTOR, rel=0.03)
    assert found.converged, found.message
    assert found.simulations >= found.iterations >= 1 and found.wall_s > 0
    d = found.to_dict()
    for key in ("fault", "blade", "element", "mass_factor", "added_mass_kg", "cost", "iterations", "simulations",
                "wall_s", "converged", "crb"):
        assert key in d


def test_cramer_rao_bound_uses_the_exact_jacobian(found, iced):
    """The Fisher information behind the bounds comes from the forward-mode Jacobian; its
    column of the identified element matches central differences of the simulated signals."""
    import jax.numpy as jnp

    problem = an.identification_problem(iced, "ice", signals=SIGNALS, window=WINDOW)
    m = problem.model.n_elements
    x = np.zeros((3, m))
    x[found.blade - 1, found.element - 1] = found.mass_factor - 1.0
    from jaxrotor.analysis._identify import _value_and_jacobian  # the solve identify used

    zeros, ones = jnp.zeros((3, m)), jnp.ones((3, m))
    r, jac = (np.asarray(a) for a in _value_and_jacobian(jnp.asarray(x), (problem, zeros, ones, 0.0)))
    col = jac[:, (found.blade - 1) * m + found.element - 1]
    h = 1e-3
    xp, xm = x.copy(), x.copy()
    xp[found.blade - 1, found.element - 1] += h
    xm[found.blade - 1, found.element - 1] -= h
    rp = np.asarray(_value_and_jacobian(jnp.asarray(xp), (problem, zeros, ones, 0.0))[0])
    rm = np.asarray(_value_and_jacobian(jnp.asarray(xm), (problem, zeros, ones, 0.0))[0])
    fd = (rp - rm) / (2 * h)
    assert np.linalg.norm(col - fd) <= 2e-2 * np.linalg.norm(fd)
    # the bound of the magnitude alone is 1 / sqrt(F_ii), F = J^T J of the data rows
    n = int(problem.measured.size)
    assert found.crb["magnitude"] == pytest.approx(1.0 / np.linalg.norm(col[:n]), rel=1e-3)
    assert found.crb["added_mass_kg"] > 0
    assert found.poorly_determined and all(w["std"] > 0 for w in found.poorly_determined)


def test_ice_with_noise_within_its_bound(iced, found):
    rng = np.random.default_rng(1)
    noisy = iced.copy()
    for name in SIGNALS:
        noisy[name] = noisy[name] + rng.normal(0.0, an.DEFAULT_NOISE_STD[name], noisy[name].shape)
    res = an.identify(noisy, "ice", signals=SIGNALS, window=WINDOW, max_iterations=10)
    assert res.blade == BLADE and abs(res.element - ELEMENT) <= 1
    if res.element == ELEMENT:
        assert abs(res.mass_factor - FACTOR) <= max(0.05 * FACTOR, 4 * res.crb["magnitude"])
    assert res.converged, res.message
    assert res.cost == pytest.approx(res.expected_cost, rel=0.5)  # noise-consistent fit


def test_cli_json(iced, tmp_path, capsys):
    import json

    path = sy.write_netcdf(iced, tmp_path / "measured.nc")
    status = jr.cli.main(["identify", str(path), "--fault", "ice", "--signals", ",".join(SIGNALS), "--window",
                          str(WINDOW), "--max-iterations", "10", "--json"])
    out = json.loads(capsys.readouterr().out)
    assert status == 0
    assert (out["fault"], out["blade"], out["element"]) == ("ice", BLADE, ELEMENT)
    assert out["mass_factor"] == pytest.approx(FACTOR, rel=0.03)
    for key in ("cost", "iterations", "simulations", "wall_s", "added_mass_kg"):
        assert key in out


@pytest.mark.parametrize("flags, message", [
    (["--signals", "RotSpeed,Foo"], "--signals: unknown channel 'Foo'"),
    (["--signals", "RotSpeed,RootMyc1"], "--signals: unknown channel 'RootMyc1'"),
    (["--noise-std", "0.01,0.002"], "--noise-std: one value, or one per signal"),
    (["--onset", "99"], "--onset: the fault onset 99 s must lie in the record's Time 0-2 s"),
    (["--fault", "crack"], "--fault: must be one of"),
])
def test_cli_bad_input_is_one_line(iced, tmp_path, capsys, flags, message):
    path = sy.write_netcdf(iced, tmp_path / "measured.nc")
    try:
        status = jr.cli.main(["identify", str(path), *flags])
    except SystemExit as exc:  # a flag's value rejected while parsing
        status = exc.code
    assert status == 2
    err = capsys.readouterr().err.strip()
    assert message in err and "\n" not in err


def test_bad_records_are_named(iced):
    with pytest.raises(jr.InputError, match="channel 'GenPwr' is not in the record"):
        an.identify(iced.drop_vars("GenPwr"), signals=("RotSpeed", "GenPwr"), window=WINDOW)
    bad = iced.copy()
    bad["OoPDefl2"] = bad["OoPDefl2"].copy(data=np.where(np.arange(bad.sizes["Time"]) == 7, np.nan,
                                                         bad["OoPDefl2"].values))
    with pytest.raises(jr.InputError, match=r"OoPDefl2 at Time = 0.35 s must be finite, got nan"):
        an.identify(bad, signals=SIGNALS, window=WINDOW)
    shuffled = iced.assign_coords(Time=iced["Time"].values[::-1].copy())
    with pytest.raises(jr.InputError, match="Time must increase"):
        an.identify(shuffled, signals=SIGNALS, window=WINDOW)
    uneven = iced.assign_coords(Time=iced["Time"].values ** 1.01)
    with pytest.raises(jr.InputError, match="Time must be uniformly sampled"):
        an.identify(uneven, signals=SIGNALS, window=WINDOW)
    with pytest.raises(jr.InputError, match="file not found"):
        an.identify("/nonexistent/measured.nc")
