"""What the lateral and vertical wind components change: one turbulent field run twice, with
all three components in the inflow (AeroDyn's, the default) and with the longitudinal one
alone (the thesis'). Prints a table of statistics over the run after a transient, and the
wall time of each run (warm).

    python benchmarks/bench_inflow_components.py [--wind 15] [--tmax 150] [--seed 1]

The set-up is the OpenFAST comparison's (fixed pitch 15 deg, ElastoDyn's blade model,
AeroDyn's end nodes, no drag in the induction, rotor-elastic coupling off), on a class A
Kaimal field of jaxrotor's generator (7 x 7 points over 84 m, dt 0.05 s).
"""

from __future__ import annotations

import argparse
import json
import os
import time

import equinox as eqx
import jax

import jaxrotor as jr
from jaxrotor import system as sy
from jaxrotor.sweeps import damage_equivalent_load


def _stats(ds, t0):
    keep = ds.Time.values >= t0
    dur = float(ds.Time.values[keep][-1] - ds.Time.values[keep][0])
    s = {name: ds[name].values[keep] for name in ("RotSpeed", "OoPDefl1", "IPDefl1", "RootMxb1", "RootMyb1",
                                                  "Wind1VelX", "Wind1VelY", "Wind1VelZ")}
    return {
        "RotSpeed mean (rpm)": s["RotSpeed"].mean(), "RotSpeed std (rpm)": s["RotSpeed"].std(),
        "OoPDefl1 mean (m)": s["OoPDefl1"].mean(), "OoPDefl1 std (m)": s["OoPDefl1"].std(),
        "IPDefl1 std (m)": s["IPDefl1"].std(),
        "RootMxb1 std (kN m)": s["RootMxb1"].std(), "RootMyb1 std (kN m)": s["RootMyb1"].std(),
        "RootMxb1 DEL m=10 (kN m)": damage_equivalent_load(s["RootMxb1"], dur, 10.0),
        "RootMyb1 DEL m=10 (kN m)": damage_equivalent_load(s["RootMyb1"], dur, 10.0),
        "hub v std (m/s)": s["Wind1VelY"].std(), "hub w std (m/s)": s["Wind1VelZ"].std(),
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--wind", type=float, default=15.0, help="mean wind, m/s")
    ap.add_argument("--tmax", type=float, default=150.0, help="run length, s")
    ap.add_argument("--transient", type=float, default=30.0, help="left out of the statistics, s")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--json", default=os.path.join(os.path.dirname(__file__), "results", "inflow_components.json"))
    args = ap.parse_args()
    os.sched_setaffinity(0, {min(os.sched_getaffinity(0))})  # one core: comparable, quiet
    case = sy.Case(wind_speed=args.wind, pitch=15.0, rpm=19.8, t_final=args.tmax, turbulence_seed=args.seed,
                   structural_model="elastodyn", end_nodes="aerodyn", drag_in_induction=False,
                   rotor_coupling=False)
    system, y0, solver = sy.system_from_case(case, jr.windpact15())
    u_only = eqx.tree_at(lambda s: s.wind.data, system, system.wind.data[:1])
    rows, walls = {}, {}
    for name, s in (("u, v, w", system), ("u only", u_only)):
        jax.block_until_ready(sy.simulate(s, args.tmax, y0, solver=solver).ts)  # compile: the same shapes
        t = time.perf_counter()
        sim = sy.simulate(s, args.tmax, y0, solver=solver)
        walls[name] = time.perf_counter() - t
        rows[name] = _stats(sy.to_dataset(s, sim), args.transient)
        rows[name]["steps (accepted + rejected)"] = int(sim.stats["num_steps"])
        rows[name]["wall (s), warm"] = walls[name]
    print(f"\n{args.tmax:g} s at {args.wind:g} m/s, class A, seed {args.seed}; statistics over "
          f"{args.transient:g}-{args.tmax:g} s")
    print(f"{'quantity':32s} {'u, v, w':>12s} {'u only':>12s} {'change':>9s}")
    for key in rows["u, v, w"]:
        a, b = rows["u, v, w"][key], rows["u only"][key]
        change = f"{100 * (a / b - 1):+.1f} %" if b else "-"
        print(f"{key:32s} {a:12.4g} {b:12.4g} {change:>9s}")
    os.makedirs(os.path.dirname(args.json), exist_ok=True)
    with open(args.json, "w") as f:
        json.dump({"settings": vars(args), "rows": {k: {q: float(v) for q, v in r.items()} for k, r in rows.items()}},
                  f, indent=1)
    print(f"\nwritten {args.json}")


if __name__ == "__main__":
    main()
