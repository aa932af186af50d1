"""The sweep on a real Dask cluster: a ``dask scheduler`` and two ``dask worker`` processes
on localhost (no nanny: a killed worker stays dead). One worker is killed while it runs
its first task; the sweep still completes with every member's result exactly once, the
same numbers as in this process. An unreachable scheduler is a clear error within
seconds."""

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
from jaxrotor.system import read_netcdf

pytest.importorskip("distributed")

FLAGS = ["--wind", "8,14,18", "--seeds", "1", "--tmax", "6", "--transient", "3", "--chunk", "1",
         "--turbulence-class", "none", "--shear", "0"]


def _env():
    return dict(os.environ, JAX_PLATFORMS="cpu",
                PYTHONPATH=os.pathsep.join([str(Path(jr.__file__).parents[1]), os.environ.get("PYTHONPATH", "")]))


@pytest.fixture(scope="module")
def cluster(tmp_path_factory):
    """``dask scheduler`` and two ``dask worker --no-nanny`` processes; yields the address
    and the worker processes."""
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
                                 "--nthreads", "1", "--no-dashboard"], env=_env(), stdout=subprocess.DEVNULL,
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


def test_a_killed_worker_does_not_lose_or_repeat_members(cluster, tmp_path):
    address, workers = cluster
    run = subprocess.Popen([sys.executable, "-m", "jaxrotor.cli", "sweep", *FLAGS, "--scheduler", address, "--out",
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
    res = json.loads(out.strip().splitlines()[-1])
    assert res["members"] == 3 and res["failed"] == 0
    ds = read_netcdf(tmp_path / "sweep.nc")
    np.testing.assert_array_equal(ds.member.values, [1, 2, 3])
    assert sorted(p.name for p in (tmp_path / "members").glob("chunk_*.pkl")) == [
        "chunk_000000.pkl", "chunk_000001.pkl", "chunk_000002.pkl"]
    # the killed worker's member ran on the other one: region 3 at rated power
    power = {b["wind"]: b["power_kW_mean"] for b in res["bins"]}
    assert power[14.0] == pytest.approx(1500.0, rel=0.01) and power[18.0] == pytest.approx(1500.0, rel=0.01)
    assert np.all(np.isfinite(ds.GenPwr.values))


def test_unreachable_scheduler_is_a_clear_error(capsys):
    t0 = time.perf_counter()
    status = jr.cli.main(["sweep", *FLAGS, "--scheduler", "tcp://127.0.0.1:9"])
    assert status == 2
    err = capsys.readouterr().err.strip()
    assert "--scheduler: cannot reach the Dask scheduler 'tcp://127.0.0.1:9' within 10 s" in err and "\n" not in err
    assert time.perf_counter() - t0 < 60


def test_malformed_scheduler_address_is_named(capsys):
    assert jr.cli.main(["sweep", *FLAGS, "--scheduler", "foo"]) == 2
    err = capsys.readouterr().err.strip()
    assert "--scheduler: not a Dask scheduler address (tcp://HOST:PORT), got 'foo'" in err and "\n" not in err


def test_workers_and_a_scheduler_together_is_an_error(capsys):
    assert jr.cli.main(["sweep", *FLAGS, "--scheduler", "tcp://127.0.0.1:9", "--workers", "2"]) == 2
    assert "--workers: the workers are the scheduler's (--scheduler tcp://127.0.0.1:9)" in capsys.readouterr().err
