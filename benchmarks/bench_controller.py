"""Controller variants in turbulence, side by side: the baseline controller's torque law
``k w^2`` (``--region2 kw2``) against ROSCO's TSR tracking on the estimated wind
(``tsr-wind``, with its set-point smoothing) and TSR tracking with peak shaving at 80 % of
the unshaved steady thrust (``--peak-shaving 0.8``) and TSR tracking on ROSCO's
immersion-and-invariance estimate (``--wind-estimator immersion-invariance``) or its extended
Kalman filter (``--wind-estimator kalman``), on one DLC-1.2-like set of wind bins and
seeds (the same turbulence for every variant). Per bin: mean power, mean and peak rotor
thrust, the flapwise root-moment and thrust DELs; over the bins: the AEP (IEC class I).

Run: ``python benchmarks/bench_controller.py [--tmax 300] [--wind 6,8,10,11,12,14]
[--seeds 1] [--json FILE]``.
"""

from __future__ import annotations

import argparse
import json
import time

import numpy as np

import jaxrotor as jr
from jaxrotor import sweeps

VARIANTS = {"kw2": {}, "tsr-wind": {"region2": "tsr-wind"},
            "tsr-wind + peak shaving 0.8": {"region2": "tsr-wind", "peak_shaving": 0.8},
            "tsr-wind + immersion-invariance": {"region2": "tsr-wind", "wind_estimator": "immersion-invariance"},
            "tsr-wind + kalman": {"region2": "tsr-wind", "wind_estimator": "kalman"}}


def run(variant: dict, wind: str, seeds: int, tmax: float) -> dict:
    """One sweep of a variant: per-bin rows and the lifetime summary."""
    s = sweeps.LoadCaseSettings(wind=wind, seeds=seeds, tmax=tmax, transient=min(60.0, tmax / 3), chunk=1,
                                workers=1, **variant)
    t0 = time.perf_counter()
    ds = sweeps.run_load_cases(jr.windpact15(), s)
    rows = sweeps.bin_table(ds)
    keep = ds.Time.values >= s.transient
    for r in rows:
        sel = (ds.wind_speed.values == r["wind"]) & (ds.status.values == "ok")
        thrust = ds["RotThrust"].values[sel][:, keep]  # kN
        r["thrust_kN_mean"], r["thrust_kN_max"] = float(thrust.mean()), float(thrust.max())
    return dict(rows=rows, lifetime=sweeps.lifetime_summary(ds), wall_s=time.perf_counter() - t0,
                failed=int(ds.attrs["failed"]))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--tmax", type=float, default=300.0)
    ap.add_argument("--wind", default="6,8,10,11,12,14")
    ap.add_argument("--seeds", type=int, default=1)
    ap.add_argument("--json", default=None)
    ap.add_argument("--variants", default=",".join(VARIANTS), help="comma-separated names of VARIANTS")
    args = ap.parse_args()
    chosen = [v.strip() for v in args.variants.split(",")]
    unknown = [v for v in chosen if v not in VARIANTS]
    if unknown:
        ap.error(f"--variants: unknown {unknown}; one of {list(VARIANTS)}")
    out = {name: run(VARIANTS[name], args.wind, args.seeds, args.tmax) for name in chosen}
    first = next(iter(out.values()))
    transient = min(60.0, args.tmax / 3)
    print(f"\nclass A turbulence, {args.seeds} seed(s) x {args.tmax:g} s per bin, statistics over "
          f"{transient:g}-{args.tmax:g} s; DELs 1 Hz (m = 10 blade root, 4 thrust)")
    print(f"{'wind m/s':>8}  {'variant':<28} {'power kW':>9} {'thrust kN':>10} {'peak kN':>8} "
          f"{'RootMyb1 DEL':>13} {'thrust DEL':>11}")
    for i, r0 in enumerate(first["rows"]):
        for name, res in out.items():
            r = res["rows"][i]
            print(f"{r0['wind']:8.1f}  {name:<28} {r['power_kW_mean']:9.1f} {r['thrust_kN_mean']:10.1f} "
                  f"{r['thrust_kN_max']:8.1f} {r['RootMyb1_DEL']:13.1f} {r['RotThrust_DEL']:11.2f}")
    print(f"\n{'variant':<28} {'AEP MWh':>9} {'lifetime RootMyb1 DEL':>22} {'thrust DEL':>11} {'failed':>7} "
          f"{'wall s':>7}")
    for name, res in out.items():
        life = res["lifetime"]
        print(f"{name:<28} {life['aep_MWh']:9.0f} {life['lifetime_DEL']['RootMyb1']:22.1f} "
              f"{life['lifetime_DEL']['RotThrust']:11.2f} {res['failed']:7d} {res['wall_s']:7.0f}")
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(dict(args=vars(args), results=out), fh, indent=1, default=float)


if __name__ == "__main__":
    np.set_printoptions(precision=4)
    main()
