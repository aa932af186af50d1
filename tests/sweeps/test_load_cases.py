"""``jaxrotor sweep`` (jaxrotor.sweeps.run_load_cases): under steady wind the sweep's power
curve is the controller's steady schedule (rated power above rated, the optimum tip-speed
ratio and Cp below); under turbulence the seeds differ, the DELs come from the members'
damage rates and the bins' weights sum to one; the files and the JSON keys; bad input is
one line naming the flag.

The same steady sweep also runs on a real Dask cluster: a ``dask scheduler`` and two
``dask worker`` processes on localhost (no nanny: a killed worker stays dead). One worker
is killed while it runs a task; the sweep still completes with every member's result
exactly once, the numbers of the in-process sweep (whose compilation the workers load from
the persistent cache). An unreachable scheduler is a clear error within seconds."""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

import jaxrotor as jr
from jaxrotor import sweeps
from jaxrotor.system import read_netcdf

RATED_KW = 1500.0
STEADY = ["--wind", "8,14,18", "--seeds", "1", "--tmax", "10", "--transient", "5", "--chunk", "2",
          "--turbulence-class", "none", "--shear", "0"]


@pytest.fixture(scope="module")
def steady(tmp_path_factory):
    """Steady wind without shear at 8 m/s (region 2), 14 and 18 m/s (region 3): 10 s each
    from the bin's steady schedule, the first 5 s left out, through the CLI with --json, in
    this process."""
    out = tmp_path_factory.mktemp("sweep-steady")
    return _cli(["--workers", "1", *STEADY, "--out", str(out)], out)


def _cli(flags, out):
    import contextlib
    import io

    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        status = jr.cli.main(["sweep", *flags, "--json"])
    return status, json.loads(buf.getvalue().strip().splitlines()[-1]), out


def test_steady_power_curve_is_the_schedule(steady, windpact):
    status, res, out = steady
    assert status == 0 and res["members"] == 3 and res["failed"] == 0
    ds = read_netcdf(out / "sweep.nc")
    assert ds.attrs["pin_cores"] == 1 and ds.attrs["worker_placement"] == f"pid {os.getpid()}"  # never pinned
    by_wind = {b["wind"]: b for b in res["bins"]}
    for v in (14.0, 18.0):  # region 3: rated power and speed, the pitch increasing with the wind
        assert by_wind[v]["power_kW_mean"] == pytest.approx(RATED_KW, rel=0.01)
    assert by_wind[18.0]["pitch_deg_mean"] > by_wind[14.0]["pitch_deg_mean"] > by_wind[8.0]["pitch_deg_mean"]
    assert by_wind[14.0]["rotor_speed_rpm_mean"] == pytest.approx(by_wind[18.0]["rotor_speed_rpm_mean"], rel=0.01)
    # region 2: the optimum tip-speed ratio, and the power of Cp_max (less the generator losses)
    r_tip = float(windpact.rotor.tip_radius)
    tsr = by_wind[8.0]["rotor_speed_rpm_mean"] * np.pi / 30.0 * r_tip / 8.0
    assert tsr == pytest.approx(ds.attrs["tsr_opt"], rel=0.02)
    eff = float(windpact.controller.generator_efficiency)
    ideal = 0.5 * float(windpact.environment.air_density) * np.pi * r_tip**2 * ds.attrs["cp_max"] * 8.0**3 * eff
    assert by_wind[8.0]["power_kW_mean"] * 1e3 == pytest.approx(ideal, rel=0.03)


def test_the_dynamic_wake_sweep(steady, tmp_path, windpact):
    """``--inflow gdw`` (the dynamic wake, momentum swirl, the BEMT for the members below the
    rated wind speed by default): at 6 m/s the fallback's BEMT puts the rotor on the optimum
    tip-speed ratio; at 14 m/s the wake's own loads hold rated power at a pitch near, but not
    equal to, the BEMT sweep's (the two models' steady loads differ: a few tenths of a
    degree)."""
    status, res, out = _cli(["--workers", "1", "--wind", "6,14", "--seeds", "1", "--tmax", "10", "--transient", "5",
                             "--chunk", "2", "--turbulence-class", "none", "--shear", "0", "--inflow", "gdw",
                             "--no-pin-cores", "--out", str(tmp_path)], tmp_path)
    assert status == 0 and res["failed"] == 0
    ds = read_netcdf(tmp_path / "sweep.nc")
    assert ds.attrs["inflow_model"] == "gdw"
    assert ds.attrs["pin_cores"] == 0 and ds.attrs["worker_placement"] == f"pid {os.getpid()}"
    assert ds.attrs["gdw_min_wind_speed"] == ds.attrs["rated_wind_speed"]  # the default: the BEMT below rated
    by_wind = {b["wind"]: b for b in res["bins"]}
    r_tip = float(windpact.rotor.tip_radius)
    tsr = by_wind[6.0]["rotor_speed_rpm_mean"] * np.pi / 30.0 * r_tip / 6.0
    assert tsr == pytest.approx(ds.attrs["tsr_opt"], rel=0.02)
    assert by_wind[14.0]["power_kW_mean"] == pytest.approx(RATED_KW, rel=0.01)
    bemt = {b["wind"]: b for b in steady[1]["bins"]}[14.0]["pitch_deg_mean"]
    print(f"\n14 m/s pitch: GDW {by_wind[14.0]['pitch_deg_mean']:.3f} deg, BEMT {bemt:.3f} deg")
    assert 0.01 < abs(by_wind[14.0]["pitch_deg_mean"] - bemt) < 1.0


def test_files_and_json_keys(steady):
    _, res, out = steady
    for name in ("sweep.nc", "bins.csv", "power_curve.png", "del.png"):
        assert (out / name).stat().st_size > 0
    for key in ("members", "failed", "wall_s", "simulated_s", "throughput", "compile_s", "bins", "aep_MWh",
                "lifetime_DEL", "window_s"):
        assert key in res
    assert res["simulated_s"] == 3 * 10.0 and res["window_s"] == [5.0, 10.0]
    for key in ("wind", "power_kW_mean", "rotor_speed_rpm_mean", "pitch_deg_mean", "RootMyb1_DEL_kNm"):
        assert all(key in b for b in res["bins"])
    ds = read_netcdf(out / "sweep.nc")
    assert ds.RootMyb1.dims == ("member", "Time") and list(ds.wind_speed.values) == [8.0, 14.0, 18.0]
    rows = sweeps.bin_table(ds)
    assert sum(r["weight"] for r in rows) == pytest.approx(1.0, abs=1e-12)
    # a bin's DEL is the 1 Hz DEL of its members' damage rate (one member: its own DEL)
    assert rows[0]["RootMyb1_DEL"] == pytest.approx(float(ds.RootMyb1_DEL.values[0]), rel=1e-12)


def test_a_sweep_started_again_resumes(steady):
    """The same sweep into the same directory: every member from the stored chunks, none
    run again, the controller not tuned again, the same numbers; another sweep there (other
    settings, or another turbine: the CCBlade polars) is refused, naming the difference."""
    _, first, out = steady
    import contextlib
    import io

    flags = ["--workers", "1", *STEADY, "--out", str(out)]
    err = io.StringIO()
    with contextlib.redirect_stderr(err):
        status, again, _ = _cli(flags, out)
    assert status == 0 and again["resumed_members"] == 3
    assert [b["power_kW_mean"] for b in again["bins"]] == [b["power_kW_mean"] for b in first["bins"]]
    assert "the stored sweep's controller" in err.getvalue()  # not tuned again
    for changed, what in ((["sweep", *[f if f != "10" else "12" for f in flags]], "tmax"),
                          (["sweep", *flags, "--polars", "ccblade"], "turbine")):  # another turbine model
        err = io.StringIO()
        with contextlib.redirect_stderr(err):
            assert jr.cli.main(changed) == 2
        assert f"holds the chunks of another sweep (settings differ in: {what})" in err.getvalue()


def test_turbulent_seeds(tmp_path, windpact):
    """Two seeds in one bin (12 s, class A): different fields, each a finite run; the bin's
    DEL lies between the members' (the mean damage rate's)."""
    status, res, out = _cli(["--workers", "1", "--wind", "13", "--seeds", "2", "--tmax", "12", "--transient", "2", "--chunk", "1",
                             "--out", str(tmp_path)], tmp_path)
    assert status == 0 and res["failed"] == 0 and res["throughput"] > 0
    ds = read_netcdf(tmp_path / "sweep.nc")
    u = ds.Wind1VelX.values
    assert list(ds.seed.values) == [1, 2] and not np.allclose(u[0], u[1])
    assert 0.3 < np.std(u[0]) < 4.0  # turbulent: class A's sigma at 13 m/s is 2.5 m/s, less over 12 s
    dels = ds.RootMyb1_DEL.values
    assert dels.min() <= res["bins"][0]["RootMyb1_DEL_kNm"] <= dels.max()
    # the integrator's work per member: the explicit Tsit5 cannot step past its stability
    # limit on the 3.9 Hz second flap mode (|lambda h| < ~3.5: h < 0.14 s), and rejects few
    steps, rejected = ds.solver_steps.values, ds.solver_rejected_steps.values
    assert np.all(steps >= 12.0 / 0.14) and np.all(steps < 12.0 / 0.01)
    assert np.all((0 <= rejected) & (rejected < 0.3 * steps))


@pytest.mark.parametrize("flags, message", [
    (["--wind", "2:10:3"], "--wind: the wind bin 2 m/s is outside the turbine's operating range, cut-in 3 to "
                           "cut-out 25 m/s"),
    (["--wind", "8,30"], "--wind: the wind bin 30 m/s is outside"),
    (["--seeds", "0"], "--seeds"),
    (["--shear", "0,1.5"], "--shear: a shear exponent must lie in [0, 1], got 1.5"),
    (["--turbulence-class", "none", "--seeds", "2"], "--seeds: steady wind (--turbulence-class none) has no seeds"),
    (["--tmax", "20", "--transient", "30"], "--transient: the transient 30 s must be shorter than the run (--tmax "
                                            "20 s)"),
    (["--wind", "8:x:3"], "--wind: must be start:stop:count or a comma list of numbers"),
])
def test_bad_input_is_one_line(capsys, flags, message):
    try:
        status = jr.cli.main(["sweep", *flags])
    except SystemExit as exc:
        status = exc.code
    assert status == 2
    err = capsys.readouterr().err.strip()
    assert message in err and "\n" not in err


# --- a real Dask cluster

def _env():
    return dict(os.environ, JAX_PLATFORMS="cpu",
                PYTHONPATH=os.pathsep.join([str(Path(jr.__file__).parents[1]), os.environ.get("PYTHONPATH", "")]))


@pytest.fixture(scope="module")
def cluster(tmp_path_factory, steady):
    """``dask scheduler`` and two ``dask worker --no-nanny`` processes, started after the
    in-process sweep (``steady``) has filled the compilation cache; yields the address and
    the worker processes."""
    pytest.importorskip("distributed")
    from distributed import Client

    d = tmp_path_factory.mktemp("dask")
    sched_file = d / "scheduler.json"
    dask = [sys.executable, "-m", "distributed.cli.dask_scheduler"]
    procs = [subprocess.Popen([*dask, "--scheduler-file", str(sched_file), "--port", "0", "--no-dashboard"],
                              env=_env(), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)]
    deadline = time.time() + 60
    while not sched_file.exists() and time.time() < deadline:
        time.sleep(0.2)
    address = json.loads(sched_file.read_text())["address"]
    workers = [subprocess.Popen([sys.executable, "-m", "distributed.cli.dask_worker", address, "--no-nanny",
                                 "--nthreads", "1", "--no-dashboard"],
                                env=dict(_env(), JAXROTOR_CORE_LOCKS=str(d / "cores")), stdout=subprocess.DEVNULL,
                                stderr=subprocess.DEVNULL) for _ in range(2)]
    procs += workers
    try:
        with Client(address, timeout=30) as client:
            client.wait_for_workers(2, timeout=120)
        yield address, workers
    finally:
        for p in procs:
            p.kill()
            p.wait()


def test_a_killed_worker_does_not_lose_or_repeat_members(cluster, steady, tmp_path):
    """Two tasks (chunks of 2 members) on two workers; the other worker is killed when the
    first task is done. Every member once, each the in-process sweep's numbers."""
    address, workers = cluster
    run = subprocess.Popen([sys.executable, "-m", "jaxrotor.cli", "sweep", *STEADY, "--scheduler", address, "--out",
                            str(tmp_path), "--json"], env=_env(), stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                           text=True)
    killed = None
    log = []
    for line in run.stderr:  # the progress: kill the other worker when the first chunk is done
        log.append(line)
        if killed is None and "done (chunk" in line:
            pid = int(line.split("on pid ")[1].split(";")[0].split(",")[0])
            victim = next((w for w in workers if w.pid != pid and w.poll() is None), None)
            if victim is not None:
                victim.send_signal(signal.SIGKILL)
                killed = victim.pid
    out = run.stdout.read()
    assert run.wait(timeout=600) == 0, "".join(log)[-3000:]
    assert killed is not None
    done = [line for line in log if "done (chunk" in line]
    if sweeps.can_pin() and len(os.sched_getaffinity(0)) >= 2:  # each worker on a core of its own (their lock dir)
        assert done and all(", core " in line for line in done), done
    res = json.loads(out.strip().splitlines()[-1])
    assert res["members"] == 3 and res["failed"] == 0
    ds = read_netcdf(tmp_path / "sweep.nc")
    np.testing.assert_array_equal(ds.member.values, [1, 2, 3])
    _, here, here_out = steady
    chunks = sorted(p.name for p in (tmp_path / "members").glob("chunk_*.pkl"))
    assert len(chunks) == 2 and chunks == sorted(p.name for p in (here_out / "members").glob("chunk_*.pkl"))
    ref = read_netcdf(here_out / "sweep.nc")
    for name in ("GenPwr", "RotSpeed", "BldPitch1", "RootMyb1"):
        np.testing.assert_allclose(ds[name].values, ref[name].values, rtol=1e-9, err_msg=name)
    assert [b["power_kW_mean"] for b in res["bins"]] == pytest.approx([b["power_kW_mean"] for b in here["bins"]],
                                                                      rel=1e-9)


def test_unreachable_scheduler_is_a_clear_error(capsys, tmp_path):
    t0 = time.perf_counter()
    status = jr.cli.main(["sweep", *STEADY, "--scheduler", "tcp://127.0.0.1:9", "--out", str(tmp_path)])
    assert status == 2
    err = capsys.readouterr().err.strip()
    assert "--scheduler: cannot reach the Dask scheduler 'tcp://127.0.0.1:9' within 10 s" in err and "\n" not in err
    assert time.perf_counter() - t0 < 60


def test_malformed_scheduler_address_is_named(capsys, tmp_path):
    assert jr.cli.main(["sweep", *STEADY, "--scheduler", "foo", "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err.strip()
    assert "--scheduler: not a Dask scheduler address (tcp://HOST:PORT), got 'foo'" in err and "\n" not in err


def test_workers_and_a_scheduler_together_is_an_error(capsys):
    assert jr.cli.main(["sweep", *STEADY, "--scheduler", "tcp://127.0.0.1:9", "--workers", "2"]) == 2
    assert "--workers: the workers are the scheduler's (--scheduler tcp://127.0.0.1:9)" in capsys.readouterr().err
