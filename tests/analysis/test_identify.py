"""Gradient-based fault identification (jaxrotor.analysis.identify): a synthetic ice fault
made by ``simulate`` with a known :class:`IceAccretion` is found again (blade, element,
magnitude) without noise (the Python API) and with noise (the CLI's JSON), and so are a
pitch misalignment (with the mean wind identified jointly) and a point mass; the Jacobian
behind the Cramer-Rao bounds matches central differences; bad input is named.

The identifications run in one fresh interpreter pinned to one CPU
(:data:`jaxrotor.analysis.SINGLE_CPU_NOTE`: XLA's CPU runtime can deadlock on the vmapped
forward-mode solves otherwise), on one set-up (12 m/s, pitch 15 deg, from 16 rpm, reduced
model, 6 elements, a 2 s window), so that the residual-and-Jacobian solve compiles once."""

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from helpers import worker_cpu

import jaxrotor as jr
from jaxrotor import analysis as an
from jaxrotor import system as sy

N_ELEMENTS, T_FINAL, WINDOW = 6, 2.0, 2.0
BLADE, ELEMENT, FACTOR = 2, 4, 2.0  # 1-based, as the CLI's --ice 2:4:2
SIGNALS = ("RotSpeed", "OoPDefl1", "OoPDefl2", "OoPDefl3")

SCRIPT = r"""
import os, sys, json
os.sched_setaffinity(0, {int(os.environ['JAXROTOR_TEST_CPU'])})
import warnings
import numpy as np
import jax.numpy as jnp
import jaxrotor as jr
from jaxrotor import analysis as an, system as sy
from jaxrotor.analysis._forward import value_and_jacobian

out = sys.argv[1]
N_ELEMENTS, T_FINAL, WINDOW, BLADE, ELEMENT, FACTOR, SIGNALS = json.loads(sys.argv[2])
case = sy.Case(wind_speed=12.0, rpm=16.0, t_final=T_FINAL, dt_save=0.05, n_elements=N_ELEMENTS)
case.faults = (sy.FaultSetting("ice", BLADE, ELEMENT, factor=FACTOR),)
system, y0, _ = sy.system_from_case(case, jr.windpact15())
sim = sy.simulate(system, case.t_final, y0, dt_save=case.dt_save)
with warnings.catch_warnings():
    warnings.simplefilter("ignore")
    ds = sy.to_dataset(system, sim, attrs={k: v for k, v in vars(case).items() if isinstance(v, (int, float, str))})
path = sy.write_netcdf(ds, os.path.join(out, "measured.nc"))
res = {}
kw = dict(signals=SIGNALS, window=WINDOW, max_iterations=6)
res["clean"] = an.identify(ds, "ice", **kw).to_dict()
# the long window's rescreening (identify with a refine_window) from a fit at a wrong element
# of the right blade: element 1 instead of 4
from types import SimpleNamespace
from jaxrotor.analysis._identify import _rescreened
from jaxrotor.analysis._least_squares import levenberg_marquardt
problem = an.identification_problem(ds, "ice", signals=SIGNALS, window=WINDOW)
m = N_ELEMENTS
def masks_at(i):
    sq = np.zeros(problem.n_parameters)
    sq[i] = 1.0
    return sq, np.zeros(problem.n_parameters), 0.0
wrong = (BLADE - 1) * m
theta = np.zeros(problem.n_parameters)
theta[wrong] = np.sqrt(0.5)
start = levenberg_marquardt((problem, *masks_at(wrong)), theta, np.array([wrong]), 6)
note, fit, _, i, _, _ = _rescreened(problem, start, wrong, BLADE - 1, m, [], SimpleNamespace(max_iterations=6), masks_at)
res["rescreen"] = dict(note=note, element=i - (BLADE - 1) * m + 1, factor=1.0 + float(fit.theta[i]) ** 2,
                       cost=float(fit.cost), wrong_cost=float(start.cost))
# the long window's walk to a neighbour, from a fit on the element inboard of the fault's
from jaxrotor.analysis._identify import _walked_to_neighbour
inboard = (BLADE - 1) * m + ELEMENT - 2
theta = np.zeros(problem.n_parameters)
theta[inboard] = np.sqrt(FACTOR - 1.0)
start = levenberg_marquardt((problem, *masks_at(inboard)), theta, np.array([inboard]), 6)
note, fit, _, i, _, _ = _walked_to_neighbour(problem, start, inboard, m, [], SimpleNamespace(max_iterations=6), masks_at,
                                             True)
res["walk"] = dict(note=note, element=i - (BLADE - 1) * m + 1, factor=1.0 + float(fit.theta[i]) ** 2,
                   cost=float(fit.cost), start_cost=float(start.cost))
rng = np.random.default_rng(1)
noisy = ds.copy()
for name in SIGNALS:
    noisy[name] = noisy[name] + rng.normal(0.0, an.DEFAULT_NOISE_STD[name], noisy[name].shape)
noisy_path = sy.write_netcdf(noisy, os.path.join(out, "noisy.nc"))
# the Jacobian of the identified element against central differences
c = res["clean"]
problem = an.identification_problem(ds, "ice", signals=SIGNALS, window=WINDOW)
m = N_ELEMENTS
i = (c["blade"] - 1) * m + c["element"] - 1
x = np.zeros(3 * m)
x[i] = c["mass_factor"] - 1.0
args = (problem, np.zeros((3, m)), np.ones((3, m)), 0.0)
r, jac = value_and_jacobian(x.reshape(3, m), args)
h = 1e-3
rp = value_and_jacobian((x + h * np.eye(3 * m)[i]).reshape(3, m), args)[0]
rm = value_and_jacobian((x - h * np.eye(3 * m)[i]).reshape(3, m), args)[0]
n = int(problem.measured.size)
res["jacobian"] = dict(ad=jac[:n, i].tolist(), fd=((rp - rm)[:n] / (2 * h)).tolist())
code = jr.cli.main(["identify", str(noisy_path), "--signals", ",".join(SIGNALS), "--window", str(WINDOW),
                    "--max-iterations", "6", "--json"])
res["cli_status"] = code

def record(fault, wind_speed, t_final=T_FINAL):
    # a noisy record of the fault made at wind_speed (its attributes say 12 m/s)
    c = sy.Case(**{k: v for k, v in vars(case).items() if k not in ("faults", "sources")})
    c.wind_speed, c.faults, c.t_final = wind_speed, (fault,), t_final
    s, y, _ = sy.system_from_case(c, jr.windpact15())
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        d = sy.to_dataset(s, sy.simulate(s, c.t_final, y, dt_save=c.dt_save),
                          attrs={k: v for k, v in vars(case).items() if isinstance(v, (int, float, str))})
    for name in SIGNALS:
        d[name] = d[name] + rng.normal(0.0, an.DEFAULT_NOISE_STD[name], d[name].shape)
    return d

# a pitch misalignment with the mean wind 0.3 m/s off the record's attribute, found jointly:
# located on the first window, the offset and the wind refined on all of the record
pitch_record = record(sy.FaultSetting("pitch_offset", 3, offset=1.5), 12.3, 2 * T_FINAL)
res["pitch"] = an.identify(pitch_record, "pitch-offset", fit_wind=True, refine_window=2 * WINDOW, **kw).to_dict()
res["point_mass"] = an.identify(record(sy.FaultSetting("point_mass", 1, radius=25.0, mass=300.0), 12.0),
                                "point-mass", **kw).to_dict()
json.dump(res, open(os.path.join(out, "results.json"), "w"))
"""


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """The record (written by ``simulate``) and the identifications, from the pinned
    interpreter; its stdout is the CLI's JSON line."""
    out = tmp_path_factory.mktemp("identify")
    params = json.dumps([N_ELEMENTS, T_FINAL, WINDOW, BLADE, ELEMENT, FACTOR, SIGNALS])
    env = dict(os.environ, JAX_PLATFORMS="cpu", JAXROTOR_TEST_CPU=str(worker_cpu()),
               PYTHONPATH=os.pathsep.join([str(Path(jr.__file__).parents[1]), os.environ.get("PYTHONPATH", "")]))
    run = subprocess.run([sys.executable, "-c", SCRIPT, str(out), params], capture_output=True, text=True,
                         timeout=900, env=env)
    assert run.returncode == 0, run.stderr[-3000:]
    res = json.loads((out / "results.json").read_text())
    res["noisy"] = json.loads(run.stdout.strip().splitlines()[-1])  # the CLI's JSON line
    res["path"] = out / "measured.nc"
    return res


def test_ice_without_noise(runs):
    found = runs["clean"]
    assert (found["fault"], found["blade"], found["element"]) == ("ice", BLADE, ELEMENT)
    assert found["mass_factor"] == pytest.approx(FACTOR, rel=0.03)
    assert found["converged"], found["message"]
    assert found["simulations"] >= found["iterations"] >= 1 and found["wall_s"] > 0


def test_refinement_window_rescreens_the_blade(runs):
    """The long window's rescreening (identify with a refine_window, which an unknown field's
    60 s localisation needs: it took a mid-span mass for a lighter one at the tip) moves a
    fit at a wrong element of the right blade to the fault's: from element 1 to 4, the
    magnitude within 3 %, the cost down by more than RESCREEN_COST_DROP, and says so."""
    res = runs["rescreen"]
    assert res["element"] == ELEMENT and res["factor"] == pytest.approx(FACTOR, rel=0.03)
    assert res["cost"] < res["wrong_cost"] - an._identify.RESCREEN_COST_DROP
    assert res["note"].startswith(f"; moved from element 1 to {ELEMENT} on the refinement window")


def test_refinement_window_walks_to_the_neighbour(runs):
    """The long window's walk (identify with a refine_window): a fit on the element inboard
    of the fault's, whose factor makes up the moment, moves to the fault's element, the
    magnitude within 3 %, at a lower cost, and says so."""
    res = runs["walk"]
    assert res["element"] == ELEMENT and res["factor"] == pytest.approx(FACTOR, rel=0.03)
    assert res["cost"] < res["start_cost"]
    assert res["note"].startswith(f"; moved from element {ELEMENT - 1} to its neighbour {ELEMENT} on the refinement")


def test_ice_with_noise_within_its_bound(runs):
    res = runs["noisy"]
    assert res["blade"] == BLADE and abs(res["element"] - ELEMENT) <= 1
    if res["element"] == ELEMENT:
        assert abs(res["mass_factor"] - FACTOR) <= max(0.05 * FACTOR, 4 * res["crb"]["magnitude"])
    assert res["converged"], res["message"]
    assert res["cost"] == pytest.approx(res["expected_cost"], rel=0.5)  # a noise-consistent fit


def test_cramer_rao_bound_uses_the_exact_jacobian(runs):
    """The bound of the magnitude alone is 1 / sqrt(F_ii), F = J^T J, with the forward-mode
    column of J, which matches central differences of the simulated signals."""
    ad, fd = np.asarray(runs["jacobian"]["ad"]), np.asarray(runs["jacobian"]["fd"])
    assert np.linalg.norm(ad - fd) <= 2e-2 * np.linalg.norm(fd)
    found = runs["clean"]
    assert found["crb"]["magnitude"] == pytest.approx(1.0 / np.linalg.norm(ad), rel=1e-3)
    assert found["crb"]["added_mass_kg"] > 0
    assert found["poorly_determined"] and all(w["std"] > 0 for w in found["poorly_determined"])


def test_cli_json(runs):
    """``jaxrotor identify noisy.nc --json`` (the noisy record): status 0 and the keys."""
    out = runs["noisy"]
    assert runs["cli_status"] == 0
    assert (out["fault"], out["blade"]) == ("ice", BLADE)
    for key in ("element", "mass_factor", "cost", "iterations", "simulations", "wall_s", "added_mass_kg", "converged",
                "crb"):
        assert key in out


def test_pitch_offset_with_the_mean_wind(runs):
    """1.5 deg on blade 3 at 12.3 m/s, the record saying 12 m/s: both found within their
    bounds, the other blades at the collective pitch."""
    res = runs["pitch"]
    assert (res["fault"], res["blade"], res["element"]) == ("pitch-offset", 3, None)
    assert res["converged"], res["message"]
    assert abs(res["pitch_offset_deg"] - 1.5) <= max(0.05, 4 * res["crb"]["pitch_offset_deg"])
    assert abs(res["wind_speed"] - 12.3) <= max(0.01, 4 * res["crb"]["wind_speed"])
    assert res["crb"]["pitch_offset_deg"] < 0.1 and res["crb"]["wind_speed"] < 0.05
    others = [abs(v) for b, _e, _c, v in res["candidates"] if b != 3]
    assert max(others) < 0.1  # every blade fitted together: only blade 3 is misaligned


def test_refinement_on_a_longer_window(runs):
    """``refine_window``: the blade located on the first 2 s, the offset and the wind
    refined on all 4 s of the record. The bounds shrink about as 1 / sqrt(samples) (twice
    the samples: a factor near 1.4) from the localisation window's (reported beside), and
    the cost is the noise's on the 4 s (N / 2 for N samples of the 4 signals at the
    fitting rate)."""
    res = runs["pitch"]
    assert res["window_s"] == [0.0, 2 * WINDOW] and res["localisation_window_s"] == [0.0, WINDOW]
    short = res["crb"]["localisation_window"]
    for key in ("pitch_offset_deg", "wind_speed"):
        assert 1.15 < short[key] / res["crb"][key] < 2.5, key
    assert "located on 0-2 s, refined on 0-4 s" in res["message"]
    rate = an.IdentifySettings().sample_rate  # Hz, the fitted samples
    n_samples = len(SIGNALS) * (round(2 * WINDOW * rate) + 1)
    assert res["expected_cost"] == 0.5 * n_samples
    assert res["cost"] == pytest.approx(res["expected_cost"], rel=0.5)


def test_point_mass_radius_and_moment(runs):
    """300 kg at r = 25 m on blade 1: the mass within 5 %, the radius within 1 m, the first
    moment m r better determined than the mass alone (relative bounds)."""
    res = runs["point_mass"]
    assert (res["fault"], res["blade"]) == ("point-mass", 1)
    assert res["converged"], res["message"]
    assert res["added_mass_kg"] == pytest.approx(300.0, rel=0.05)
    assert res["radius_m"] == pytest.approx(25.0, abs=1.0)
    assert res["mass_moment_kgm"] == pytest.approx(res["added_mass_kg"] * res["radius_m"])
    assert res["crb"]["mass_moment_kgm"] / res["mass_moment_kgm"] < res["crb"]["added_mass_kg"] / res["added_mass_kg"]
    # the element it is on: 6 elements of (35 - 1.75) m / 6 from the hub radius (1.75 m)
    assert res["element"] == int((25.0 - 1.75) // (33.25 / 6.0)) + 1 == 5


@pytest.mark.parametrize("flags, message", [
    (["--signals", "RotSpeed,Foo"], "--signals: unknown channel 'Foo'"),
    (["--signals", "RotSpeed,RootMyc1"], "--signals: unknown channel 'RootMyc1'"),
    (["--noise-std", "0.01,0.002"], "--noise-std: one value, or one per signal"),
    (["--onset", "99"], "--onset: the fault onset 99 s must lie in the record's Time 0-2 s"),
    (["--fault", "crack"], "--fault: must be one of"),
    (["--window", "2", "--refine-window", "1"], "--refine-window: the refinement's window 1 s must be at least the "
                                                "localisation's window (2 s)"),
    (["--window", "2", "--refine-window", "5"], "--refine-window: the refinement's window 5 s from the onset 0 s "
                                                "ends after the record's Time 0-2 s"),
    (["--inflow", "anemometer"], "--inflow: must be one of"),
])
def test_cli_bad_input_is_one_line(runs, capsys, flags, message):
    try:
        status = jr.cli.main(["identify", str(runs["path"]), *flags])
    except SystemExit as exc:  # a flag's value rejected while parsing
        status = exc.code
    assert status == 2
    err = capsys.readouterr().err.strip()
    assert message in err and "\n" not in err


def test_bad_records_are_named(runs):
    rec = sy.read_netcdf(runs["path"])
    with pytest.raises(jr.InputError, match="channel 'GenPwr' is not in the record"):
        an.identify(rec.drop_vars("GenPwr"), signals=("RotSpeed", "GenPwr"), window=WINDOW)
    bad = rec.copy()
    bad["OoPDefl2"] = bad["OoPDefl2"].copy(data=np.where(np.arange(bad.sizes["Time"]) == 8, np.nan,
                                                         bad["OoPDefl2"].values))
    with pytest.raises(jr.InputError, match=r"OoPDefl2 at Time = 0.4 s must be finite, got nan"):
        an.identify(bad, signals=SIGNALS, window=WINDOW)
    with pytest.raises(jr.InputError, match="Time must increase"):
        an.identify(rec.assign_coords(Time=rec["Time"].values[::-1].copy()), signals=SIGNALS, window=WINDOW)
    with pytest.raises(jr.InputError, match="Time must be uniformly sampled"):
        an.identify(rec.assign_coords(Time=rec["Time"].values ** 1.01), signals=SIGNALS, window=WINDOW)
    with pytest.raises(jr.InputError, match="file not found"):
        an.identify("/nonexistent/measured.nc")
    # the estimated inflow needs the torque balance's channels, checked before anything compiles
    with pytest.raises(jr.InputError, match="the estimated inflow needs the channel GenTq, which the record lacks"):
        an.identify(rec.drop_vars("GenTq"), signals=SIGNALS, window=WINDOW, inflow="estimated")
    with pytest.raises(jr.InputError, match="identify.inflow"):
        an.identify(rec, signals=SIGNALS, window=WINDOW, inflow="anemometer")


def test_auto_ranks_estimated_inflow_fits_by_their_likelihood():
    """With an estimated inflow each fit whitens its own residual, so every cost is about N/2:
    ``auto`` ranks the kinds by cost + n sum_k log s_k (the negative log-likelihood under each
    fit's own noise model), which prefers the kind whose innovations are smaller even at a
    slightly higher cost; the cost alone would have picked the other."""
    import dataclasses

    from jaxrotor.analysis._identify import Identification, _negative_log_likelihood

    base = Identification(fault="ice", blade=1, element=3, magnitude_name="mass_factor", magnitude=2.0,
                          mass_factor=2.0, added_mass_kg=100.0, stiffness_fraction=None, cost=1000.0,
                          expected_cost=1000.0, iterations=1, simulations=1, jacobian_columns=1, wall_s=0.0,
                          converged=True, message="", crb={}, poorly_determined=[], localisation=np.zeros((3, 1)),
                          candidates=[], signals=("RotSpeed", "OoPDefl1"), noise_std=(0.010, 0.020),
                          window_s=(0.0, 10.0))
    other = dataclasses.replace(base, fault="pitch-offset", cost=995.0, noise_std=(0.011, 0.020))
    n = 1000.0  # samples per signal: N = 2 x expected_cost = 2000 over 2 signals
    assert _negative_log_likelihood(base) == pytest.approx(1000.0 + n * (np.log(0.010) + np.log(0.020)))
    assert _negative_log_likelihood(base) < _negative_log_likelihood(other)  # 10 % larger innovations: +95
    assert other.cost < base.cost


@pytest.mark.parametrize("inflow, swirl, min_wind", [("bemt", "bem", 8.0), ("gdw", "momentum", 11.0)])
def test_a_record_of_every_setting_reads_back_as_its_case(inflow, swirl, min_wind):
    """A record carries every scalar setting of its case, used or not (as simulate writes it):
    those its case does not use (here the GDW's swirl and threshold under the BEMT) are not
    read as the user's choice, and those it uses come back."""
    from jaxrotor.analysis._record import case_from_attrs

    case = sy.Case(wind_speed=12.0, inflow_model=inflow, gdw_swirl=swirl, gdw_min_wind=min_wind).validate()
    attrs = {k: v for k, v in vars(case).items() if isinstance(v, (int, float, str))}
    assert (attrs["gdw_swirl"], attrs["gdw_min_wind"]) == (swirl, min_wind)
    back = case_from_attrs(attrs, "measured.nc", None)
    assert (back.inflow_model, back.gdw_swirl, back.gdw_min_wind, back.wind_speed) == (inflow, swirl, min_wind, 12.0)
