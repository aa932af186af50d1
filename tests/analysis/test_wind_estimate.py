"""The rotor-effective wind of a record (jaxrotor.analysis.rotor_effective_wind) and the
identification that runs on it when the turbulent field is unknown (identify's
``inflow="estimated"``).

The estimate inverts the shaft's torque balance, so the checks are the balance's: a record
made in a known uniform wind gives that wind back while the rotor accelerates (where the
inertia term carries a large part of the torque) and across a step; the correlation time
of the residual's whitening filter has its analytic values; and a pitch misalignment in a turbulent
field the model never sees is still found, with bounds that say how much less certain it is.
"""

import json
import os
import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest

from helpers import worker_cpu

import jaxrotor as jr
from jaxrotor import analysis as an
from jaxrotor import system as sy

STEP_TIME, BEFORE, AFTER = 15.0, 10.0, 13.0  # s, m/s: the step record's wind


@pytest.fixture(scope="module")
def step_record():
    """A record from 10 rpm in 10 m/s uniform wind, stepping to 13 m/s at 15 s (pitch
    15 deg, reduced model on 6 elements), and its system."""
    case = sy.Case(wind_step=(STEP_TIME, BEFORE, AFTER), rpm=10.0, t_final=35.0, dt_save=0.05, n_elements=6)
    system, y0, _ = sy.system_from_case(case, jr.windpact15())
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ds = sy.to_dataset(system, sy.simulate(system, case.t_final, y0, dt_save=case.dt_save))
    return system, ds


def _estimate(system, ds, **kw):
    pitch = np.deg2rad(np.mean([ds[f"BldPitch{b}"].values for b in (1, 2, 3)], axis=0))
    return an.rotor_effective_wind(system, ds.Time.values, ds.RotSpeed.values * np.pi / 30.0,
                                   ds.GenTq.values * 1e3, pitch, **kw)


def test_uniform_wind_is_recovered_while_the_rotor_accelerates(step_record):
    """From 10 rpm the rotor accelerates (the inertia term J dOmega/dt is a large part of the
    aerodynamic torque, 46 % at 2 s: checked here, so that the test would fail without it);
    the estimate is the uniform wind within 0.5 % before the step and after it (measured:
    0.05 %; what is left is the elastic blades' torque against the rigid rotor's C_Q)."""
    system, ds = step_record
    wind = _estimate(system, ds, cutoff=0.4, azimuth_average=False)  # Hz: the step resolved in ~1 s
    t, v = np.asarray(wind.times), np.asarray(wind.speeds)
    omega = ds.RotSpeed.values * np.pi / 30.0
    inertia_torque = sy.rotor_inertia(system) * np.gradient(omega, ds.Time.values)
    early = (ds.Time.values > 1.5) & (ds.Time.values < 8.0)
    assert np.mean(inertia_torque[early]) > 0.2 * np.mean(ds.RotTorq.values[early] * 1e3)
    before = (t > 1.5) & (t < 13.0)
    after = (t > 17.0) & (t < 33.0)
    np.testing.assert_allclose(v[before], BEFORE, rtol=0.005)
    np.testing.assert_allclose(v[after], AFTER, rtol=0.005)
    assert np.interp(STEP_TIME + 2.0, t, v) > BEFORE + 0.8 * (AFTER - BEFORE)
    assert t[1] - t[0] == pytest.approx(1.0 / (an._wind_estimate.SAMPLES_PER_CUTOFF * 0.4), rel=0.1)
    # the default low-pass: half the mean rotor frequency (below a blade fault's 1P), which
    # smooths the step over a few seconds but keeps the levels
    wind = _estimate(system, ds)
    t, v = np.asarray(wind.times), np.asarray(wind.speeds)
    cutoff = an._wind_estimate.CUTOFF_PER_ROTOR_FREQUENCY * np.mean(omega) / (2 * np.pi)
    assert t[1] - t[0] == pytest.approx(1.0 / (an._wind_estimate.SAMPLES_PER_CUTOFF * cutoff), rel=0.1)
    np.testing.assert_allclose(v[(t > 4.0) & (t < 10.0)], BEFORE, rtol=0.01)
    np.testing.assert_allclose(v[(t > 24.0) & (t < 32.0)], AFTER, rtol=0.01)


def test_revolution_average_removes_every_harmonic_of_the_rotor_frequency():
    """x = 3 + sin(psi) + 0.5 cos(2 psi) + 0.2 sin(3 psi + 1), with the rotor speed ramping
    from 1 to 2 rad/s: the revolution average is 3 to round-off wherever a whole revolution
    fits (an average in time over the mean period leaves several per cent), and a
    slow ramp in x (linear in psi) is kept."""
    t = np.linspace(0.0, 60.0, 6001)
    omega = 1.0 + t / 60.0
    psi = t + t**2 / 120.0
    x = 3.0 + np.sin(psi) + 0.5 * np.cos(2 * psi) + 0.2 * np.sin(3 * psi + 1.0)
    out = an.revolution_average(t, omega, np.c_[x, psi])
    inside = (psi > np.pi + 0.1) & (psi < psi[-1] - np.pi - 0.1)
    np.testing.assert_allclose(out[inside, 0], 3.0, atol=2e-5)
    np.testing.assert_allclose(out[inside, 1], psi[inside], atol=2e-5)
    period = int(round(2 * np.pi / np.mean(omega) / (t[1] - t[0])))
    boxcar = np.convolve(x, np.ones(period) / period, mode="same")
    assert np.max(np.abs(boxcar[inside] - 3.0)) > 0.02


def test_a_one_per_rev_torque_is_not_taken_for_wind(step_record):
    """A 1P generator torque of 10 % of the mean (what a mass imbalance does to the shaft)
    added to the record before the step moves the estimate by less than 0.02 %; the
    Butterworth alone (its 1/17 at 1P) moves it by more than 0.1 %."""
    system, ds = step_record
    t = ds.Time.values
    omega = ds.RotSpeed.values * np.pi / 30.0
    from scipy.integrate import cumulative_trapezoid
    psi = cumulative_trapezoid(omega, t, initial=0.0)
    plain = ds.copy()
    ripple = ds.copy()
    ripple["GenTq"] = ds.GenTq + 0.1 * float(ds.GenTq.sel(Time=slice(8.0, 14.0)).mean()) * np.sin(psi)
    window = lambda w: (np.asarray(w.times) > 8.0) & (np.asarray(w.times) < 13.0)  # noqa: E731
    for average, bound in ((True, 2e-4), (False, None)):
        a, b = _estimate(system, plain, azimuth_average=average), _estimate(system, ripple, azimuth_average=average)
        change = np.max(np.abs(np.asarray(b.speeds) / np.asarray(a.speeds) - 1.0)[window(a)])
        if bound is not None:
            assert change < bound
        else:
            assert change > 1e-3


def test_bad_signals_are_named(step_record):
    system, ds = step_record
    t = ds.Time.values
    omega, tg = ds.RotSpeed.values * np.pi / 30.0, ds.GenTq.values * 1e3
    pitch = np.deg2rad(ds.BldPitch1.values)
    bad = omega.copy()
    bad[40] = np.nan
    with pytest.raises(jr.InputError, match=r"rec.nc: rotor_speed at Time = 2 s must be finite"):
        an.rotor_effective_wind(system, t, bad, tg, pitch, where="rec.nc")
    with pytest.raises(jr.InputError, match="uniformly spaced"):
        an.rotor_effective_wind(system, np.r_[t[:10], t[10:] + 0.01], omega, tg, pitch)
    parked = omega.copy()
    parked[60:] = 0.0  # the rotor stops at 3 s
    with pytest.raises(jr.InputError, match=r"rec.nc: rotor_speed at Time = 3 s must be positive \(a parked"):
        an.rotor_effective_wind(system, t, parked, tg, pitch, where="rec.nc")
    with pytest.raises(jr.InputError, match=r"rotor_speed at Time = 0 s must be positive"):
        an.rotor_effective_wind(system, t, -omega, tg, pitch)  # reversing: not a cutoff complaint
    with pytest.raises(jr.InputError, match=r"cutoff 15 Hz must lie in \(0, 10\) Hz"):
        an.rotor_effective_wind(system, t, omega, tg, pitch, cutoff=15.0)
    with pytest.raises(jr.InputError, match=r"at Time = 0 s no wind speed of 1-40 m/s gives the aerodynamic torque"):
        an.rotor_effective_wind(system, t, omega, tg * 100.0, pitch)


def test_whitening_filter_of_an_autoregressive_sequence():
    """An AR(1) sequence e_i = 0.8 e_{i-1} + w_i (w white, unit variance): the filter's first
    coefficient is -0.8, the others 0, the innovations' scale 1, and the filtered sequence is
    white (lag-1 autocorrelation 0, against 0.8 before); white noise is left as it is."""
    rng = np.random.default_rng(3)
    n, phi = 20000, 0.8
    w = rng.normal(size=n)
    ar = np.zeros(n)
    for i in range(1, n):
        ar[i] = phi * ar[i - 1] + w[i]
    white = 0.3 * rng.normal(size=n)
    c, s = an.whitening_filter(np.c_[ar, white], order=5)
    assert c.shape == (2, 6) and c[0, 0] == c[1, 0] == 1.0
    assert c[0, 1] == pytest.approx(-phi, abs=0.02)
    assert np.max(np.abs(c[0, 2:])) < 0.03 and np.max(np.abs(c[1, 1:])) < 0.03
    assert s[0] == pytest.approx(1.0, rel=0.03) and s[1] == pytest.approx(0.3, rel=0.03)
    out = np.asarray(an._whitening.whiten(np.c_[ar, white], c))
    lag1 = lambda x: np.corrcoef(x[:-1], x[1:])[0, 1]  # noqa: E731
    assert lag1(ar) > 0.75 and abs(lag1(out[:, 0])) < 0.03
    np.testing.assert_allclose(out[5:, 0], w[5:], atol=0.1)


SCRIPT = r"""
import os, sys, json, warnings
os.sched_setaffinity(0, {int(os.environ['JAXROTOR_TEST_CPU'])})
import numpy as np
import jaxrotor as jr
from jaxrotor import analysis as an, system as sy

out = sys.argv[1]
case = sy.Case(wind_speed=12.0, rpm=16.0, t_final=20.0, dt_save=0.05, n_elements=6, turbulence_seed=11,
               turbulence_intensity=0.1)
faulty = sy.Case(**{k: v for k, v in vars(case).items() if k not in ("faults", "sources")})
faulty.faults = (sy.FaultSetting("pitch_offset", 1, offset=2.0),)
system, y0, _ = sy.system_from_case(faulty, jr.windpact15())
with warnings.catch_warnings():
    warnings.simplefilter("ignore")
    ds = sy.to_dataset(system, sy.simulate(system, case.t_final, y0, dt_save=case.dt_save),
                       attrs={k: v for k, v in vars(case).items() if isinstance(v, (int, float, str))})
rng = np.random.default_rng(2)
for name in an.DEFAULT_SIGNALS:
    ds[name] = ds[name] + rng.normal(0.0, an.DEFAULT_NOISE_STD[name], ds[name].shape)
path = sy.write_netcdf(ds, os.path.join(out, "turbulent.nc"))
code = jr.cli.main(["identify", str(path), "--fault", "pitch-offset", "--inflow", "estimated", "--window", "20",
                    "--max-iterations", "10", "--json"])
sys.exit(code)
"""


@pytest.fixture(scope="module")
def unknown_field(tmp_path_factory):
    """A 20 s record in a turbulent field (10 %, seeded) with blade 1 misaligned by 2 deg,
    noise added, identified by the CLI with ``--inflow estimated`` (pinned interpreter:
    :data:`jaxrotor.analysis.SINGLE_CPU_NOTE`); the CLI's JSON line."""
    out = tmp_path_factory.mktemp("unknown-field")
    env = dict(os.environ, JAX_PLATFORMS="cpu", JAXROTOR_TEST_CPU=str(worker_cpu()), EQX_ON_ERROR="raise",
               PYTHONPATH=os.pathsep.join([str(Path(jr.__file__).parents[1]), os.environ.get("PYTHONPATH", "")]))
    run = subprocess.run([sys.executable, "-c", SCRIPT, str(out)], capture_output=True, text=True, timeout=900,
                         env=env)
    assert run.returncode == 0, run.stdout[-2000:] + run.stderr[-3000:]
    return json.loads(run.stdout.strip().splitlines()[-1])


def test_pitch_offset_in_an_unknown_turbulent_field(unknown_field):
    """The model never sees the field, only the record's rotor-effective wind: the blade and
    the offset are found (within 0.15 deg and 3 bounds; measured: 1.91 +/- 0.094 deg), the
    fault lowers the intact model's cost by more than the detection margin, and the weights
    are the whitened residual's: the tip deflections' innovations are several times their
    5 mm sensors (what each blade's own turbulence does), the bound 10-100 times a known
    field's, and the whitened residual at the fit about white (its cost near N / 2)."""
    res = unknown_field
    assert res["inflow"] == "estimated"
    assert (res["fault"], res["blade"]) == ("pitch-offset", 1)
    assert res["converged"], res["message"]
    assert abs(res["pitch_offset_deg"] - 2.0) <= min(0.15, 3 * res["crb"]["pitch_offset_deg"])
    assert 0.2 > res["crb"]["pitch_offset_deg"] > 0.01  # a known field gives ~1e-3 deg here
    noise = dict(zip(res["signals"], res["noise_std"]))
    assert min(noise[f"OoPDefl{b}"] for b in (1, 2, 3)) > 2 * an.DEFAULT_NOISE_STD["OoPDefl1"]  # measured 3.5-5 x
    n = len(res["signals"]) * (round(20.0 * an.IdentifySettings().sample_rate) + 1)
    assert res["expected_cost"] == 0.5 * n
    assert 0.4 * res["expected_cost"] < res["cost"] < 1.5 * res["expected_cost"]
    assert "inflow estimated from the record" in res["message"]
    # every blade's offset fitted: the result relative to the others, their common part said
    assert "relative to the other blades' mean offset" in res["message"]
    assert abs(res["crb"]["collective_offset_deg"]) < 5 * res["crb"]["collective_offset_bound_deg"]
