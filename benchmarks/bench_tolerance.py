"""The step control's tolerance against the load-case statistics: 150 s closed-loop runs in
seeded IEC class A turbulence (three components) at 5, 11 and 24 m/s (``--wind``), each at
a reference tolerance (rtol 1e-5, atol 1e-6), at :func:`jaxrotor.system.simulate`'s default
(1e-3, 1e-4) and at the load-case default (:data:`jaxrotor.sweeps.LOAD_CASE_TOLERANCES`):
steps, wall time, and the change of the statistics a load engineer reports (over t >= 30 s:
rotor speed mean and std, tip deflection mean and std, power, pitch std, blade-1 root
moment DELs with m = 10) against the reference.

Run: ``python benchmarks/bench_tolerance.py [--tmax 150] [--wind 5,11,24] [--tolerances 1e-2:1e-2,3e-2:3e-2]``
(``benchmarks/results/load_case_tolerance.txt``: its output, 2026-12-21, with 15 m/s from the
same script's earlier form).
"""

from __future__ import annotations

import os

os.sched_setaffinity(0, {min(os.sched_getaffinity(0))})  # one CPU, before JAX starts
import argparse  # noqa: E402
import time  # noqa: E402

import jax  # noqa: E402
import numpy as np  # noqa: E402

import jaxrotor as jr  # noqa: E402
from jaxrotor import sweeps  # noqa: E402
from jaxrotor import system as sy  # noqa: E402


def statistics(system, sim, tmax: float) -> dict:
    sel = sy.to_dataset(system, sim).sel(Time=slice(30.0, None))
    return dict(rpm_mean=float(sel.RotSpeed.mean()), rpm_std=float(sel.RotSpeed.std()),
                oop_mean=float(sel.OoPDefl1.mean()), oop_std=float(sel.OoPDefl1.std()),
                ip_std=float(sel.IPDefl1.std()),
                flap_del=sweeps.damage_equivalent_load(np.asarray(sel.RootMyb1), tmax - 30.0, 10.0),
                edge_del=sweeps.damage_equivalent_load(np.asarray(sel.RootMxb1), tmax - 30.0, 10.0),
                pwr=float(sel.GenPwr.mean()), pitch_std=float(sel.BldPitch1.std()))


def _change(value: float, reference: float) -> str:
    """The relative change in %, or the absolute one where the reference is 0 (the pitch's
    standard deviation below rated)."""
    return f"{(value / reference - 1) * 100:+.2f}%" if reference else f"{value - reference:+.2g} abs"


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--tmax", type=float, default=150.0)
    ap.add_argument("--wind", default="5,11,24")
    ap.add_argument("--tolerances", default=None,
                    help="rtol:atol pairs after the reference, comma-separated (default: simulate's 1e-3:1e-4 "
                         "and the load cases')")
    args = ap.parse_args()
    pairs = ([(1e-3, 1e-4), sweeps.LOAD_CASE_TOLERANCES] if args.tolerances is None
             else [tuple(float(x) for x in p.split(":")) for p in args.tolerances.split(",")])
    for wind in (float(v) for v in args.wind.split(",")):
        rpm = min(20.46, 7.26 * wind / 35.0 * 30.0 / np.pi)
        case = sy.Case(wind_speed=wind, rpm=rpm, t_final=args.tmax, turbulence_seed=3, controller="baseline")
        system, y0, _ = sy.system_from_case(case, jr.windpact15())
        print("wind", wind, flush=True)
        ref = None
        for rtol, atol in [(1e-5, 1e-6), *pairs]:
            t0 = time.perf_counter()
            sim = sy.simulate(system, args.tmax, y0, rtol=rtol, atol=atol)
            jax.block_until_ready(sim.ts)
            wall = time.perf_counter() - t0
            m = statistics(system, sim, args.tmax)
            ref = ref or m
            print(f"rtol {rtol:g} atol {atol:g}: steps {int(sim.stats['num_steps'])} "
                  f"(rej {int(sim.stats['num_rejected_steps'])}) {wall:.1f} s; "
                  + " ".join(f"{k} {v:.5g} ({_change(v, ref[k])})" for k, v in m.items()), flush=True)


if __name__ == "__main__":
    main()
