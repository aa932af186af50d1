"""Load-case sweep benchmark (``jaxrotor.sweeps.run_load_cases``): (a) one turbulent
closed-loop run of ``--tmax`` s (class A, 15 m/s, baseline controller), warm, against
OpenFAST's wall time per simulated second for this turbine (``OPENFAST_S_PER_S``: 0.129 s,
re-measured on this machine; the issue's 0.27 s was an earlier machine's); (b) a DLC-1.2-like sweep (``--bins`` wind bins from 4 to 24 m/s x
``--seeds`` seeds x ``--tmax`` s) on 1 and 2 workers: total wall, throughput (simulated s per
wall s, compilation excluded), scaling; (c) the same through a real ``dask scheduler`` with
worker processes (``--cluster``).

``--inflow bemt,gdw`` runs each case with each inflow model (the quasi-steady BEMT of every
evaluation, ``bemt:bracket`` the same solved by the bracketed root find instead of Newton's
method from the tabulated root, the generalized dynamic wake with the BEMT below the rated
wind, ``gdw:8`` the same with AeroDyn 14's 8 m/s threshold) side by side and prints their
per-bin statistics, lifetime DELs and AEP against each other (from the first worker count's
sweep: the same members, seeds and controller).

``--pin on,off`` runs (b) and (c) with each worker process on a core of its own
(``pin_cores``, the default) and unpinned, side by side (one worker is this process: never
pinned).

Run: ``python benchmarks/bench_sweep.py [--tmax 600] [--bins 11] [--seeds 2] [--workers 1,2]
[--cluster] [--inflow bemt[,bemt:bracket[,gdw[,gdw:8]]]] [--pin on,off]``; ``--tmax 60 --bins 3 --seeds 1`` for a quick look.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time

import jaxrotor as jr
from jaxrotor import sweeps

#: OpenFAST v5 (Release, double) on the 15 m/s class A 600 s run with ROSCO, wall s per simulated
#: s on one core of this machine: 2026-12-24, the deck of bench_openfast_turbulence.py --rosco
#: --tmax 600 run again on core 0 beside jaxrotor on core 1, 77.9 and 77.7 s, later 77.0 and
#: 76.9 s (2026-12-23: 87.0 and 85.7 s, 0.144; results/openfast_rosco_15mps_600s.json). The
#: issue's 0.27 was measured on an earlier, slower machine (jaxrotor's same runs took 2-3 x
#: longer there).
OPENFAST_S_PER_S = 0.129


def _inflow(spec: str) -> tuple[str, dict]:
    """``bemt`` (the tabulated induction, the default), ``bemt:bracket`` (the bracketed root
    find at every evaluation), ``gdw`` (the load cases' default threshold: the rated wind) or
    ``gdw:W`` (``gdw_min_wind = W`` m/s, e.g. ``gdw:8``: AeroDyn 14's rule)."""
    name, _, suffix = spec.partition(":")
    if name == "bemt" and suffix in ("", *jr.system.INDUCTION_SOLVERS):
        return name, (dict(induction_solver=suffix) if suffix else {})
    if name != "gdw":
        raise SystemExit(f"bench_sweep.py: --inflow: {spec!r} is not bemt, bemt:bracket, gdw or gdw:W")
    try:
        return name, (dict(gdw_min_wind=float(suffix)) if suffix else {})
    except ValueError:
        raise SystemExit(f"bench_sweep.py: --inflow: the threshold of {spec!r} must be a number (m/s)") from None


def one_run(tmax: float, inflow: str) -> dict:
    """(a): two members of one chunk each at 15 m/s (the second warm)."""
    name, extra = _inflow(inflow)
    s = sweeps.LoadCaseSettings(wind=[15.0], seeds=2, tmax=tmax, transient=min(30.0, tmax / 2), chunk=1, workers=1,
                                inflow_model=name, **extra)
    ds = sweeps.run_load_cases(jr.windpact15(), s)
    warm = tmax / ds.attrs["throughput_per_worker"]
    steps, rejected = float(ds.solver_steps.values[-1]), float(ds.solver_rejected_steps.values[-1])
    return dict(tmax=tmax, compile_s=ds.attrs["compile_s"], warm_s=warm, s_per_s=warm / tmax,
                ratio=OPENFAST_S_PER_S * tmax / warm, failed=ds.attrs["failed"], steps=steps, rejected=rejected,
                us_per_step=warm / steps * 1e6)


def dlc(bins: int, seeds: int, tmax: float, workers: int, inflow: str, scheduler: str | None = None,
        pin: bool = True):
    """(b), (c): the sweep on ``workers`` workers (or the scheduler's), each process on a core
    of its own (``pin``) or not; its timings and dataset. ``wall_throughput``: simulated s per
    s of the whole sweep's wall time less its longest compile (what the user waits for)."""
    kw = dict(scheduler=scheduler) if scheduler else dict(workers=workers)
    name, extra = _inflow(inflow)
    s = sweeps.LoadCaseSettings(wind=f"4:24:{bins}", seeds=seeds, tmax=tmax, transient=min(30.0, tmax / 2),
                                chunk=1, inflow_model=name, pin_cores=pin, **extra, **kw)
    t0 = time.perf_counter()
    ds = sweeps.run_load_cases(jr.windpact15(), s)
    wall = time.perf_counter() - t0
    return dict(workers=int(ds.attrs["workers"]), pinned=pin, members=int(ds.attrs["members"]),
                failed=int(ds.attrs["failed"]), wall_s=wall, compile_s=float(ds.attrs["compile_s"]),
                throughput=float(ds.attrs["throughput"]), simulated_s=float(ds.attrs["simulated_s"]),
                wall_throughput=float(ds.attrs["simulated_s"]) / (wall - float(ds.attrs["compile_s"])),
                placement=ds.attrs["worker_placement"]), ds


#: the per-bin columns compared between inflow models
COMPARED = ("power_kW_mean", "rotor_speed_rpm_mean", "pitch_deg_mean", "RootMyb1_DEL", "RootMxb1_DEL", "RotTorq_DEL",
            "RotThrust_DEL")


def compare(results: dict) -> None:
    """Print the inflow models' per-bin statistics, lifetime DELs and AEP against the first's."""
    (ref_name, ref), *others = results.items()
    for name, res in others:
        print(f"\n{name} against {ref_name} (per bin, the seeds' mean; DELs at 1 Hz, m = 10 blades, 4 steel):")
        print("wind m/s | " + " | ".join(COMPARED))
        for a, b in zip(ref["bins"], res["bins"]):
            cells = [f"{b[k]:.4g} ({100 * (b[k] / a[k] - 1):+.1f} %)" if a[k] else f"{b[k]:.4g}" for k in COMPARED]
            print(f"{a['wind']:g} | " + " | ".join(cells))
        la, lb = ref["lifetime"], res["lifetime"]
        print(f"AEP {lb['aep_MWh']:.0f} MWh ({100 * (lb['aep_MWh'] / la['aep_MWh'] - 1):+.2f} %); lifetime DELs: "
              + ", ".join(f"{k} {lb['lifetime_DEL'][k]:.4g} ({100 * (lb['lifetime_DEL'][k] / la['lifetime_DEL'][k] - 1):+.1f} %)"
                          for k in la["lifetime_DEL"]))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--tmax", type=float, default=600.0)
    ap.add_argument("--bins", type=int, default=11)
    ap.add_argument("--seeds", type=int, default=2)
    ap.add_argument("--workers", default="1,2", help="worker counts of (b), comma separated ('' skips (b))")
    ap.add_argument("--cluster", action="store_true", help="also through a dask scheduler and 2 worker processes")
    ap.add_argument("--inflow", default="bemt", help="inflow models, comma separated (bemt, bemt:bracket, gdw, "
                                                        "gdw:W with --gdw-min-wind W, e.g. gdw:8)")
    ap.add_argument("--pin", default="on", help="worker placement of (b) and (c), comma separated: on (each process "
                                                  "on a core of its own, the default), off (unpinned)")
    ap.add_argument("--json", default=None)
    args = ap.parse_args()
    for spec in args.inflow.split(","):  # every one checked before any work
        _inflow(spec)
    if not set(p.strip() for p in args.pin.split(",")) <= {"on", "off"}:
        raise SystemExit(f"bench_sweep.py: --pin: each of {args.pin!r} must be on or off")
    pins = [p.strip() == "on" for p in args.pin.split(",")]
    out = {}
    for inflow in args.inflow.split(","):
        out[inflow] = res = {"one_run": one_run(args.tmax, inflow), "sweeps": []}
        a = res["one_run"]
        print(f"[{inflow}] (a) one {args.tmax:g} s turbulent closed-loop run: {a['warm_s']:.1f} s warm "
              f"({a['s_per_s']:.4f} s per simulated s; compile {a['compile_s']:.1f} s); OpenFAST {OPENFAST_S_PER_S} s "
              f"per s: {a['ratio']:.1f} x; {a['steps']:.0f} steps ({a['steps'] / args.tmax:.1f} per simulated s, "
              f"{a['rejected']:.0f} rejected), {a['us_per_step']:.0f} us per step with the loads at the save times",
              flush=True)
        for pin in pins:
            for n in (int(w) for w in args.workers.split(",") if w.strip()):
                r, ds = dlc(args.bins, args.seeds, args.tmax, n, inflow, pin=pin)
                res["sweeps"].append(r)
                if "bins" not in res:
                    res["bins"] = sweeps.bin_table(ds)
                    res["lifetime"] = sweeps.lifetime_summary(ds)
                print(f"[{inflow}] (b) {r['members']} members x {args.tmax:g} s on {r['workers']} workers "
                      f"({'this process, never pinned' if n == 1 else 'pinned' if pin else 'unpinned'}: "
                      f"{r['placement']}): {r['wall_s']:.0f} s wall, throughput "
                      f"{r['throughput']:.1f} simulated s per wall s of the warm chunks, {r['wall_throughput']:.1f} "
                      f"over the wall less the compile ({r['compile_s']:.0f} s), {r['failed']} failed", flush=True)
        if args.cluster:
            res["cluster"] = [cluster(args, inflow, pin) for pin in pins]
        for pin in pins:
            base, *more = [r for r in res["sweeps"] if r["pinned"] == pin] or [None]
            for r in more:
                print(f"[{inflow}] scaling {base['workers']} -> {r['workers']} workers "
                      f"({'pinned' if pin else 'unpinned'}): throughput x {r['throughput'] / base['throughput']:.2f}, "
                      f"wall less compile x {r['wall_throughput'] / base['wall_throughput']:.2f}, "
                      f"wall x {base['wall_s'] / r['wall_s']:.2f}")
    with_bins = {k: v for k, v in out.items() if "bins" in v}
    if len(with_bins) > 1:
        compare(with_bins)
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(out, fh, indent=1, default=float)


def cluster(args, inflow: str, pin: bool = True) -> dict:
    """(c): through a real ``dask scheduler`` and two ``dask worker`` processes."""
    with tempfile.TemporaryDirectory() as d:
        f = os.path.join(d, "scheduler.json")
        procs = [subprocess.Popen([sys.executable, "-m", "distributed.cli.dask_scheduler", "--scheduler-file", f,
                                   "--no-dashboard"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)]
        while not os.path.exists(f):
            time.sleep(0.2)
        address = json.load(open(f))["address"]
        procs += [subprocess.Popen([sys.executable, "-m", "distributed.cli.dask_worker", address, "--nthreads", "1",
                                    "--no-dashboard"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
                  for _ in range(2)]
        try:
            from distributed import Client

            with Client(address) as c:
                c.wait_for_workers(2, timeout=120)
            r, _ = dlc(args.bins, args.seeds, args.tmax, 2, inflow, scheduler=address, pin=pin)
            print(f"[{inflow}] (c) through dask scheduler {address}, 2 worker processes "
                  f"({'pinned' if pin else 'unpinned'}: {r['placement']}): {r['wall_s']:.0f} s wall, "
                  f"throughput {r['throughput']:.1f}, {r['wall_throughput']:.1f} over the wall less the compile",
                  flush=True)
            return r
        finally:
            for p in procs:
                p.kill()


if __name__ == "__main__":
    main()
